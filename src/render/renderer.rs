//! The renderer: turns a [`Scene`] into an [`Image`] with one submission per frame.

use std::collections::HashMap;
use std::mem::{offset_of, size_of};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use ash::vk;

use super::gpu_scene::{GpuScene, SET_BINDINGS, ShaderVariant};
use super::gpu_types::{DrawConstants, FrameUniforms};
use super::image::{Image, PixelFormat, write_atomically};
use super::targets::{DEPTH_FORMAT, RenderTargets, color_format};
use crate::error::{Error, Result};
use crate::scene::{Background, Component, Scene, Vertex};
use crate::shaders;
use crate::vk::context::ContextOptions;
use crate::vk::{
    AdapterInfo, CommandPool, Context, DescriptorSetLayout, DeviceSelector, GraphicsPipeline,
    GraphicsPipelineDesc, PipelineCache, PipelineLayout, Validation, ValidationLog, VertexLayout,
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
    /// Folder for the on-disk pipeline cache, or `None` to keep compiled pipelines in
    /// memory only. The default is [`default_cache_dir`].
    pub pipeline_cache_dir: Option<PathBuf>,
}

impl Default for RendererOptions {
    fn default() -> Self {
        RendererOptions {
            device: DeviceSelector::Auto,
            validation: Validation::Off,
            timeout: Duration::from_secs(60),
            pipeline_cache_dir: default_cache_dir(),
        }
    }
}

/// `$XDG_CACHE_HOME/shadelab`, else `$HOME/.cache/shadelab`; `None` without either.
pub fn default_cache_dir() -> Option<PathBuf> {
    let base = std::env::var_os("XDG_CACHE_HOME")
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|home| PathBuf::from(home).join(".cache")))?;
    Some(base.join("shadelab"))
}

/// What distinguishes one graphics pipeline from another.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
struct PipelineKey {
    color_format: vk::Format,
    samples: u32,
    pass: Pass,
}

/// The two kinds of pipeline a frame uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Pass {
    /// The background of a scene with a sky.
    Sky,
    /// Meshes, for one model, shading mode and component.
    Mesh(ShaderVariant, Component),
}

/// Renders scenes offscreen on one Vulkan device. Pipelines are built the first time
/// a frame needs them, kept for the next, and their compiled form is kept on disk.
pub struct Renderer {
    pipelines: HashMap<PipelineKey, GraphicsPipeline>,
    pipeline_cache: PipelineCache,
    pipeline_cache_file: Option<PathBuf>,
    /// True when pipelines were built since the cache was last saved.
    cache_dirty: bool,
    pipelines_built: usize,
    pipelines_from_cache: usize,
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
        Self::with_context(ctx, options)
    }

    /// A renderer on an existing context; `options.device` and `options.validation`
    /// are those of the context.
    pub fn with_context(ctx: Arc<Context>, options: &RendererOptions) -> Result<Self> {
        let set_layout = DescriptorSetLayout::new(&ctx, &SET_BINDINGS)?;
        let pipeline_layout = PipelineLayout::new(
            &ctx,
            &[&set_layout],
            size_of::<DrawConstants>() as u32,
            PUSH_STAGES,
        )?;
        let pipeline_cache_file = options.pipeline_cache_dir.as_ref().map(|dir| {
            let uuid = crate::vk::adapter::format_uuid(&ctx.adapter().pipeline_cache_uuid);
            dir.join(format!("pipelines-{uuid}.bin"))
        });
        // A missing or unreadable cache only costs compile time.
        let cached = match &pipeline_cache_file {
            Some(file) => std::fs::read(file).unwrap_or_default(),
            None => Vec::new(),
        };
        Ok(Renderer {
            pipelines: HashMap::new(),
            pipeline_cache: PipelineCache::new(&ctx, &cached)?,
            pipeline_cache_file,
            cache_dirty: false,
            pipelines_built: 0,
            pipelines_from_cache: 0,
            pipeline_layout,
            set_layout,
            commands: CommandPool::new(&ctx)?,
            timeout: options.timeout,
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

    /// How many pipelines this renderer has built so far.
    pub fn pipelines_built(&self) -> usize {
        self.pipelines_built
    }

    /// How many of those the driver reports it took from the pipeline cache.
    pub fn pipelines_from_cache(&self) -> usize {
        self.pipelines_from_cache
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
        let uniforms = FrameUniforms::new(scene, &camera, &lights, format);
        let gpu_scene = GpuScene::new(&self.ctx, &self.set_layout, scene, &uniforms)?;
        let extent = vk::Extent2D {
            width: settings.width,
            height: settings.height,
        };
        let targets = RenderTargets::new(&self.ctx, extent, format, samples)?;

        // Debug views show their values over black; a sky is drawn, a colour cleared to.
        let key = |pass| PipelineKey {
            color_format: color_format(format),
            samples,
            pass,
        };
        let (clear, sky) = match settings.background {
            _ if settings.component.is_debug_view() => (glam::Vec3::ZERO, None),
            Background::Color(c) => (c * settings.exposure, None),
            Background::Sky(_) => (glam::Vec3::ZERO, Some(key(Pass::Sky))),
        };
        let passes: Vec<PipelineKey> = sky
            .into_iter()
            .chain(
                gpu_scene
                    .draws()
                    .iter()
                    .map(|d| key(Pass::Mesh(d.variant, settings.component))),
            )
            .collect();
        for &pass in &passes {
            self.prepare_pipeline(pass)?;
        }

        let pipelines = &self.pipelines;
        let layout = &self.pipeline_layout;
        // After a timeout the context is lost, and the frame's objects are leaked rather
        // than destroyed as they go out of scope (see `vk::Context`).
        self.commands.run_once(self.timeout, |rec| {
            gpu_scene.record_uploads(rec);
            targets.begin(rec, [clear.x, clear.y, clear.z, 1.0]);
            rec.bind_descriptor_set(layout, gpu_scene.descriptor_set());
            if let Some(sky) = sky {
                rec.bind_pipeline(&pipelines[&sky]);
                rec.draw(3);
            }
            let mut bound = None;
            for draw in gpu_scene.draws() {
                let pass = key(Pass::Mesh(draw.variant, settings.component));
                if bound != Some(pass) {
                    rec.bind_pipeline(&pipelines[&pass]);
                    bound = Some(pass);
                }
                rec.push_constants(layout, PUSH_STAGES, bytemuck::bytes_of(&draw.constants));
                gpu_scene.record_draw(rec, draw);
            }
            targets.end_and_copy(rec);
            Ok(())
        })?;
        targets.read()
    }

    /// Writes the pipeline cache to disk (as dropping the renderer also does).
    pub fn save_pipeline_cache(&mut self) -> Result<()> {
        let Some(file) = &self.pipeline_cache_file else {
            return Ok(());
        };
        let data = self.pipeline_cache.data()?;
        if let Some(dir) = file.parent() {
            std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        }
        write_atomically(file, |out| {
            std::io::Write::write_all(out, &data).map_err(|e| Error::io(file, e))
        })?;
        self.cache_dirty = false;
        Ok(())
    }

    fn prepare_pipeline(&mut self, key: PipelineKey) -> Result<()> {
        if self.pipelines.contains_key(&key) {
            return Ok(());
        }
        log::debug!("building the pipeline for {key:?}");
        let mesh_layout = VertexLayout {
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
                (2, vk::Format::R32G32_SFLOAT, offset_of!(Vertex, uv) as u32),
                (
                    3,
                    vk::Format::R32G32B32A32_SFLOAT,
                    offset_of!(Vertex, tangent) as u32,
                ),
            ],
        };
        let desc = match key.pass {
            Pass::Sky => GraphicsPipelineDesc {
                vertex_spirv: shaders::SKY_VERT,
                fragment_spirv: shaders::SKY_FRAG,
                vertex_layout: None,
                color_format: key.color_format,
                depth_format: DEPTH_FORMAT,
                samples: key.samples,
                cull_mode: vk::CullModeFlags::NONE,
                // Drawn first, behind everything: it neither tests nor writes depth.
                depth: false,
                specialization: Vec::new(),
            },
            Pass::Mesh(variant, component) => GraphicsPipelineDesc {
                vertex_spirv: shaders::MESH_VERT,
                fragment_spirv: shaders::MESH_FRAG,
                vertex_layout: Some(mesh_layout),
                color_format: key.color_format,
                depth_format: DEPTH_FORMAT,
                samples: key.samples,
                // No culling: open meshes show their inside.
                cull_mode: vk::CullModeFlags::NONE,
                depth: true,
                // constant_id 0, 1, 2 of shaders/include/variant.glsl.
                specialization: vec![
                    (0, variant.brdf.id()),
                    (1, variant.shading.id()),
                    (2, component.id()),
                ],
            },
        };
        let pipeline = GraphicsPipeline::new(
            &self.ctx,
            &self.pipeline_layout,
            &desc,
            &self.pipeline_cache,
        )?;
        self.pipelines_built += 1;
        self.pipelines_from_cache += usize::from(pipeline.from_cache());
        log::debug!(
            "built in {:?}{}",
            pipeline.creation_time().unwrap_or_default(),
            if pipeline.from_cache() {
                " from the cache"
            } else {
                ""
            }
        );
        self.pipelines.insert(key, pipeline);
        self.cache_dirty = true;
        Ok(())
    }
}

impl Drop for Renderer {
    fn drop(&mut self) {
        if self.cache_dirty
            && !self.ctx.is_lost()
            && let Err(e) = self.save_pipeline_cache()
        {
            log::warn!("the pipeline cache was not saved: {e}");
        }
    }
}
