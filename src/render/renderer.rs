//! The renderer: turns a [`Scene`] into an [`Image`] with one submission per frame.

use std::collections::HashMap;
use std::mem::{offset_of, size_of};
use std::sync::Arc;
use std::time::Duration;

use ash::vk;
use glam::Vec3;

use super::gpu_scene::{GpuScene, SET_BINDINGS};
use super::gpu_types::{DrawConstants, FrameUniforms};
use super::image::{Image, PixelFormat};
use super::targets::{DEPTH_FORMAT, RenderTargets, color_format};
use crate::error::{Error, Result};
use crate::scene::{Scene, Vertex};
use crate::shaders;
use crate::vk::context::ContextOptions;
use crate::vk::{
    AdapterInfo, CommandPool, Context, DescriptorSetLayout, DeviceSelector, GraphicsPipeline,
    GraphicsPipelineDesc, PipelineLayout, Validation, ValidationLog, VertexLayout,
};

/// How to create a [`Renderer`].
#[derive(Debug, Clone)]
pub struct RendererOptions {
    /// Which Vulkan device to render on.
    pub device: DeviceSelector,
    /// Whether to run under the validation layer.
    pub validation: Validation,
    /// How long one frame may take on the GPU before it counts as hung.
    pub timeout: Duration,
}

impl Default for RendererOptions {
    fn default() -> Self {
        RendererOptions {
            device: DeviceSelector::Auto,
            validation: Validation::Off,
            timeout: Duration::from_secs(60),
        }
    }
}

/// What distinguishes one graphics pipeline from another.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
struct PipelineKey {
    color_format: vk::Format,
    samples: u32,
}

/// Renders scenes offscreen on one Vulkan device. Pipelines are built the first time
/// a frame needs them and kept for the next.
pub struct Renderer {
    pipelines: HashMap<PipelineKey, GraphicsPipeline>,
    pipeline_layout: PipelineLayout,
    set_layout: DescriptorSetLayout,
    commands: CommandPool,
    timeout: Duration,
    ctx: Arc<Context>,
}

const PUSH_STAGES: vk::ShaderStageFlags = vk::ShaderStageFlags::from_raw(
    vk::ShaderStageFlags::VERTEX.as_raw() | vk::ShaderStageFlags::FRAGMENT.as_raw(),
);

impl Renderer {
    /// Opens the device `options` names.
    pub fn new(options: &RendererOptions) -> Result<Self> {
        let ctx = Context::new(&ContextOptions {
            device: options.device.clone(),
            validation: options.validation,
        })?;
        Self::with_context(ctx, options.timeout)
    }

    /// A renderer on an existing context.
    pub fn with_context(ctx: Arc<Context>, timeout: Duration) -> Result<Self> {
        let set_layout = DescriptorSetLayout::new(&ctx, &SET_BINDINGS)?;
        let pipeline_layout = PipelineLayout::new(
            &ctx,
            &[&set_layout],
            size_of::<DrawConstants>() as u32,
            PUSH_STAGES,
        )?;
        Ok(Renderer {
            pipelines: HashMap::new(),
            pipeline_layout,
            set_layout,
            commands: CommandPool::new(&ctx)?,
            timeout,
            ctx,
        })
    }

    /// The device rendered on.
    pub fn adapter(&self) -> &AdapterInfo {
        self.ctx.adapter()
    }

    /// The Vulkan context.
    pub fn context(&self) -> &Arc<Context> {
        &self.ctx
    }

    /// What the validation layer has reported so far (empty when it is off).
    pub fn validation_log(&self) -> Arc<ValidationLog> {
        self.ctx.validation_log()
    }

    /// The samples per pixel a frame asking for `wanted` gets on this device.
    pub fn effective_msaa(&self, wanted: u32, format: PixelFormat) -> u32 {
        let supported = self
            .ctx
            .sample_counts(color_format(format), vk::ImageUsageFlags::COLOR_ATTACHMENT)
            & self
                .ctx
                .sample_counts(DEPTH_FORMAT, vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT);
        [8u32, 4, 2]
            .into_iter()
            .find(|&n| n <= wanted && supported.contains(vk::SampleCountFlags::from_raw(n)))
            .unwrap_or(1)
    }

    /// Renders `scene` into an image of `format`.
    pub fn render(&mut self, scene: &Scene, format: PixelFormat) -> Result<Image> {
        if self.ctx.is_lost() {
            return Err(Error::DeviceLost);
        }
        scene.check()?;
        let settings = scene.image;
        let max = self.ctx.adapter().limits.max_image_dimension_2d;
        if settings.width > max || settings.height > max {
            return Err(Error::ImageSize {
                width: settings.width,
                height: settings.height,
                reason: format!("the device's maxImageDimension2D is {max}"),
            });
        }
        let samples = self.effective_msaa(settings.msaa, format);
        if samples != settings.msaa {
            log::warn!(
                "{}x MSAA is not supported here; rendering with {samples}x",
                settings.msaa
            );
        }

        let camera = scene.resolved_camera();
        camera.check().map_err(Error::InvalidScene)?;
        let lights = scene.resolved_lights(&camera);
        let view_proj = camera.projection(settings.aspect()) * camera.view();
        let uniforms = FrameUniforms::new(
            view_proj,
            camera.position,
            settings.exposure,
            scene.ambient_light,
            &lights,
        );

        let gpu_scene = GpuScene::new(&self.ctx, &self.set_layout, scene, &uniforms)?;
        let extent = vk::Extent2D {
            width: settings.width,
            height: settings.height,
        };
        let targets = RenderTargets::new(&self.ctx, extent, format, samples)?;
        let key = PipelineKey {
            color_format: color_format(format),
            samples,
        };
        if !self.pipelines.contains_key(&key) {
            let pipeline = self.build_pipeline(key)?;
            self.pipelines.insert(key, pipeline);
        }
        let pipeline = &self.pipelines[&key];
        let layout = &self.pipeline_layout;
        let background: Vec3 = settings.background * settings.exposure;
        let clear = [background.x, background.y, background.z, 1.0];

        // After a timeout the context is lost, and the frame's objects are leaked rather
        // than destroyed as they go out of scope (see `vk::Context`).
        self.commands.run_once(self.timeout, |rec| {
            gpu_scene.record_uploads(rec);
            targets.begin(rec, clear);
            rec.bind_pipeline(pipeline, layout, gpu_scene.descriptor_set());
            gpu_scene.record_draws(rec, |constants| {
                rec.push_constants(layout, PUSH_STAGES, bytemuck::bytes_of(constants));
            });
            targets.end_and_copy(rec);
            Ok(())
        })?;
        targets.read()
    }

    fn build_pipeline(&self, key: PipelineKey) -> Result<GraphicsPipeline> {
        log::debug!("building the pipeline for {key:?}");
        GraphicsPipeline::new(
            &self.ctx,
            &self.pipeline_layout,
            &GraphicsPipelineDesc {
                vertex_spirv: shaders::MESH_VERT,
                fragment_spirv: shaders::MESH_FRAG,
                vertex_layout: VertexLayout {
                    stride: size_of::<Vertex>() as u32,
                    attributes: vec![
                        (
                            0,
                            vk::Format::R32G32B32_SFLOAT,
                            offset_of!(Vertex, position) as u32,
                        ),
                        (
                            1,
                            vk::Format::R32G32B32_SFLOAT,
                            offset_of!(Vertex, normal) as u32,
                        ),
                    ],
                },
                color_format: key.color_format,
                depth_format: DEPTH_FORMAT,
                samples: key.samples,
                // No culling: open meshes show their inside, lit two-sided by mesh.frag.
                cull_mode: vk::CullModeFlags::NONE,
                specialization: Vec::new(),
            },
        )
    }
}
