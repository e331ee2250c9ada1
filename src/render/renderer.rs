//! The renderer: turns a [`Scene`] into an [`Image`] with one submission per frame.

use std::collections::HashMap;
use std::mem::{offset_of, size_of};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use ash::vk;

use super::frames::{FrameOptions, FrameParts, FramePipelines, Frames};
use super::gpu_scene::{FrameInputs, GpuScene, MATERIAL_BINDINGS, SCENE_BINDINGS};
use super::gpu_types::{DrawConstants, FrameUniforms, GpuMaterial};
use super::shadows::{SHADOW_FORMAT, ShadowLayout, ShadowMaps};
use super::targets::{DEPTH_FORMAT, RenderTargets, color_format};
use super::textures::GpuTextures;
use super::variant::{
    DrawVariant, FixedEnvironment, FixedLights, FixedMaterial, MeshVariant, SceneVariant,
    background_pass_id,
};
use crate::error::{Error, OutputError, Result, SceneError};
use crate::image::{Image, PixelFormat, write_atomically};
use crate::scene::{Background, Light, Scene, Vertex};
use crate::shader_interface as si;
use crate::shaders;
use crate::vk::context::ContextOptions;
use crate::vk::{
    AdapterInfo, Context, DescriptorSetLayout, DeviceMemoryStats, DeviceSelector, GraphicsPipeline,
    GraphicsPipelineDesc, PipelineCache, PipelineLayout, SubmissionRing, Validation, ValidationLog,
    VertexLayout, Write,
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
    /// How `--wireframe` draws edges.
    pub wireframe: WireframeMethod,
}

/// How the triangles' edges are drawn over the picture.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum WireframeMethod {
    /// As lines where the device can draw polygons as lines (`fillModeNonSolid`), else
    /// from barycentric coordinates.
    #[default]
    Auto,
    /// The triangles drawn a second time as lines (`VK_POLYGON_MODE_LINE`).
    Lines,
    /// The faceted triangles drawn a second time; the fragment shader keeps the
    /// fragments within a pixel of an edge, found from barycentric coordinates.
    Barycentric,
}

impl Default for RendererOptions {
    fn default() -> Self {
        RendererOptions {
            device: DeviceSelector::Auto,
            validation: Validation::Off,
            timeout: Duration::from_secs(60),
            pipeline_cache_dir: default_cache_dir(),
            wireframe: WireframeMethod::Auto,
        }
    }
}

/// The largest pipeline-cache file read; a larger one is ignored.
const MAX_PIPELINE_CACHE_BYTES: u64 = 256 << 20;

/// `$XDG_CACHE_HOME/shadelab`, else `$HOME/.cache/shadelab`; `None` without either.
pub fn default_cache_dir() -> Option<PathBuf> {
    let base = std::env::var_os("XDG_CACHE_HOME")
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|home| PathBuf::from(home).join(".cache")))?;
    Some(base.join("shadelab"))
}

/// The file `adapter`'s pipeline cache is kept in: named by its cache UUID and its
/// driver's version, since a driver may not change its UUID between versions
/// (lavapipe's is the same `val-%s` in every Mesa release) and another version's
/// data, though its header matches, would be handed to a driver that cannot use it.
fn pipeline_cache_name(adapter: &AdapterInfo) -> String {
    let uuid = crate::vk::adapter::format_uuid(&adapter.pipeline_cache_uuid);
    format!("pipelines-{uuid}-{:08x}.bin", adapter.driver_version)
}

/// What distinguishes one graphics pipeline from another.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
struct PipelineKey {
    color_format: Option<vk::Format>,
    samples: u32,
    pass: Pass,
}

/// The kinds of pipeline a frame uses.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
enum Pass {
    /// The background: a sky, an environment map or a backdrop image (its
    /// `BACKGROUND_*`), where no opaque mesh drew; with the environment fixed in the
    /// pipeline or read from the frame's block.
    Background(u32, Option<FixedEnvironment>),
    /// Meshes of one variant (boxed: with its fixed values it is a kilobyte and more).
    Mesh(Box<MeshVariant>),
    /// The triangles' edges, drawn over the picture.
    Wireframe(WireframeMethod),
    /// Depth alone, seen from a light, into a shadow map.
    Shadow,
    /// The benchmark's floor: transform, write the normal (`FrameOptions::floor`),
    /// with back faces culled or not.
    Floor {
        /// As the lit pipeline would.
        cull_back_faces: bool,
    },
}

/// Renders scenes offscreen on one Vulkan device. Pipelines are built the first time
/// a frame needs them, kept for the next, and their compiled form is kept on disk.
pub struct Renderer {
    pipelines: HashMap<PipelineKey, Arc<GraphicsPipeline>>,
    pipeline_cache: PipelineCache,
    pipeline_cache_file: Option<PathBuf>,
    /// True when pipelines were built since the cache was last saved.
    cache_dirty: bool,
    pipelines_built: usize,
    pipelines_from_cache: usize,
    // Shared with the prepared scenes, which may outlive the renderer.
    pipeline_layout: Arc<PipelineLayout>,
    /// Set 0, the scene's; set 1, a material's.
    set_layouts: [Arc<DescriptorSetLayout>; 2],
    timeout: Duration,
    wireframe: WireframeMethod,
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
            ..ContextOptions::default()
        })?;
        Self::with_context(ctx, options)
    }

    /// A renderer on an existing context; `options.device` and `options.validation`
    /// are those of the context.
    pub fn with_context(ctx: Arc<Context>, options: &RendererOptions) -> Result<Self> {
        let scene_layout = DescriptorSetLayout::new(&ctx, &SCENE_BINDINGS)?;
        let material_layout = DescriptorSetLayout::new(&ctx, &MATERIAL_BINDINGS)?;
        let pipeline_layout = PipelineLayout::new(
            &ctx,
            &[&scene_layout, &material_layout],
            size_of::<DrawConstants>() as u32,
            PUSH_STAGES,
        )?;
        let pipeline_cache_file = options
            .pipeline_cache_dir
            .as_ref()
            .map(|dir| dir.join(pipeline_cache_name(ctx.adapter())));
        // A missing, unreadable or oversized cache only costs compile time; a FIFO or a
        // device in its place is not read (it could block, or never end).
        let cached = match &pipeline_cache_file {
            Some(file) => {
                crate::scene::input::read_file(file, MAX_PIPELINE_CACHE_BYTES).unwrap_or_default()
            }
            None => Vec::new(),
        };
        Ok(Renderer {
            pipelines: HashMap::new(),
            pipeline_cache: PipelineCache::new(&ctx, &cached)?,
            pipeline_cache_file,
            cache_dirty: false,
            pipelines_built: 0,
            pipelines_from_cache: 0,
            pipeline_layout: Arc::new(pipeline_layout),
            set_layouts: [Arc::new(scene_layout), Arc::new(material_layout)],
            timeout: options.timeout,
            wireframe: match options.wireframe {
                WireframeMethod::Auto if ctx.adapter().features.fill_mode_non_solid => {
                    WireframeMethod::Lines
                }
                WireframeMethod::Auto => WireframeMethod::Barycentric,
                chosen => chosen,
            },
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

    /// The device memory allocated on this renderer's device now: by it, and by every
    /// [`Frames`] it prepared that is still alive.
    pub fn device_memory(&self) -> DeviceMemoryStats {
        self.ctx.device_memory()
    }

    /// How many pipelines this renderer has built so far.
    pub fn pipelines_built(&self) -> usize {
        self.pipelines_built
    }

    /// How many of those the driver reports it took from the pipeline cache.
    pub fn pipelines_from_cache(&self) -> usize {
        self.pipelines_from_cache
    }

    /// How many bytes of an earlier run's pipeline cache the driver was given: 0 when
    /// there was none, or when it came from another device or driver.
    pub fn pipeline_cache_primed_bytes(&self) -> usize {
        self.pipeline_cache.primed_bytes()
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
        let options = FrameOptions {
            frames_in_flight: 1,
            ..FrameOptions::default()
        };
        let mut frames = self.prepare(scene, format, options)?;
        frames.submit(&scene.resolved_camera())?;
        let frame = frames.finish()?.pop();
        frame
            .and_then(|f| f.picture)
            .ok_or(Error::Internal(
                "a frame rendered for its picture was not read back",
            ))?
            .into_image()
    }

    /// Puts `scene` on the GPU, ready to be drawn frame after frame into images of
    /// `format` from any camera (see [`Frames`]). The lights are placed once, for the
    /// scene's own camera.
    pub fn prepare(
        &mut self,
        scene: &Scene,
        format: PixelFormat,
        options: FrameOptions,
    ) -> Result<Frames> {
        let samples = self.check_for_device(scene, format)?;
        let settings = &scene.image;
        if samples != settings.msaa {
            log::warn!(
                "{}x MSAA is not supported here; rendering with {samples}x",
                settings.msaa
            );
        }
        let camera = scene.resolved_camera();
        camera.check().map_err(SceneError::from)?;
        let lights = scene.resolved_lights(&camera);
        let bounds = scene.bounds_or_unit_box();
        let slots = options.frames_in_flight.max(1);
        let shadows = ShadowMaps::new(&self.ctx, &lights, &bounds, settings.shadow_map_size)?;
        let shadow_layout = shadows.layout();
        let uniforms = FrameUniforms::new(scene, &camera, &lights, &shadow_layout);
        let textures = GpuTextures::new(&self.ctx, scene)?;
        let mut images: Vec<Write<'_>> = textures.scene_writes().into();
        images.push(shadows.write());
        let gpu_scene = GpuScene::new(
            &self.ctx,
            &self.set_layouts[0],
            &self.set_layouts[1],
            FrameInputs {
                scene,
                slots,
                textures: &textures,
                images,
                faceted_wireframe: settings.wireframe
                    && self.wireframe == WireframeMethod::Barycentric,
            },
        )?;
        let extent = vk::Extent2D {
            width: settings.width,
            height: settings.height,
        };
        let read_back = (options.readback, options.draw_into_readback);
        let targets = RenderTargets::new(&self.ctx, extent, format, samples, read_back)?;

        let (pipelines, clear) = self.frame_pipelines(
            scene,
            (format, samples),
            &options,
            (&lights, &shadow_layout, &uniforms),
            &gpu_scene,
        )?;
        let parts = FrameParts {
            ctx: Arc::clone(&self.ctx),
            ring: SubmissionRing::new(&self.ctx, slots, self.timeout)?,
            gpu_scene,
            shadows,
            textures,
            targets,
            pipelines,
            uniforms,
            aspect: settings.aspect(),
            clear,
        };
        Frames::new(parts, options)
    }

    /// Checks `scene` for this device (a lost device, the image's size) and returns
    /// the samples per pixel it gets in `format`, saying so when fewer than asked.
    fn check_for_device(&self, scene: &Scene, format: PixelFormat) -> Result<u32> {
        if self.ctx.is_lost() {
            return Err(crate::vk::Error::DeviceLost.into());
        }
        scene.check()?;
        let settings = &scene.image;
        let max = self.ctx.adapter().limits.max_image_dimension_2d;
        if settings.width > max || settings.height > max {
            return Err(SceneError::ImageSize {
                width: settings.width,
                height: settings.height,
                reason: format!("the device's maxImageDimension2D is {max}"),
            }
            .into());
        }
        Ok(self.effective_msaa(settings.msaa, format))
    }

    /// Refuses `scene`, before anything of it is put on the GPU, where this device
    /// cannot draw it (its size, its settings) or the machine's memory cannot hold its
    /// frame: what [`Renderer::prepare`] checks first, for a caller that prepares it
    /// later (a benchmark checks its largest sweep point before measuring the first).
    pub fn check_frame(&self, scene: &Scene, format: PixelFormat) -> Result<()> {
        let samples = self.check_for_device(scene, format)?;
        let extent = vk::Extent2D {
            width: scene.image.width,
            height: scene.image.height,
        };
        super::targets::reserve_host_memory(&self.ctx, extent, format, samples)
    }

    /// The pipelines a prepared scene's frames draw with (built now, or taken from
    /// those built before), into `target` (format and samples), and the clear colour.
    fn frame_pipelines(
        &mut self,
        scene: &Scene,
        target: (PixelFormat, u32),
        options: &FrameOptions,
        (lights, shadow_layout, uniforms): (&[Light], &ShadowLayout, &FrameUniforms),
        gpu_scene: &GpuScene,
    ) -> Result<(FramePipelines, glam::Vec3)> {
        let (format, samples) = target;
        let settings = &scene.image;
        // Debug views show their values over black; a colour is cleared to; a sky, an
        // environment map or a backdrop is drawn.
        let key = |pass| PipelineKey {
            color_format: Some(color_format(format)),
            samples,
            pass,
        };
        let drawn_background = !options.floor
            && !settings.component.is_debug_view()
            && (settings.backdrop.is_some()
                || !matches!(settings.background, Background::Color(_)));
        let clear = match &settings.background {
            Background::Color(c)
                if !options.floor && !settings.component.is_debug_view() && !drawn_background =>
            {
                *c * settings.exposure
            }
            _ => glam::Vec3::ZERO,
        };
        let shadow_key = PipelineKey {
            color_format: None,
            samples: 1,
            pass: Pass::Shadow,
        };
        let casts_shadows = !options.floor && shadow_layout.slots.iter().any(Option::is_some);
        let wireframe_key = key(Pass::Wireframe(self.wireframe));
        let fixed_environment = options
            .fixed_values
            .then(|| FixedEnvironment(uniforms.environment_words()));
        let background_key = key(Pass::Background(
            background_pass_id(&settings.background, settings.backdrop.is_some()),
            fixed_environment,
        ));
        let mut pipeline = |wanted: bool, key: PipelineKey| -> Result<_> {
            wanted.then(|| self.pipeline(key)).transpose()
        };
        let background = pipeline(drawn_background, background_key)?;
        let wireframe = pipeline(settings.wireframe && !options.floor, wireframe_key)?;
        let shadow = pipeline(casts_shadows, shadow_key)?;
        let scene_variant = SceneVariant {
            fixed_lights: options
                .fixed_values
                .then(|| FixedLights(uniforms.light_words())),
            ..SceneVariant::new(
                lights,
                |j| matches!(shadow_layout.slots.get(j), Some(Some(_))),
                &settings.background,
                settings.component,
                // Per-vertex colours are clamped only for a fixed-point target, as OpenGL
                // does by default (GL_FIXED_ONLY): a float target keeps the full range.
                format == PixelFormat::Srgb8,
            )
        };
        // The material each variant draws with, where one alone does: its pipeline
        // fixes that material's values (more materials keep one pipeline, reading
        // their blocks).
        let mut sole_material: HashMap<DrawVariant, Option<u32>> = HashMap::new();
        for draw in gpu_scene.draws() {
            let index = draw.constants.material_index;
            sole_material
                .entry(draw.variant)
                .and_modify(|sole| *sole = sole.filter(|&m| m == index))
                .or_insert(Some(index));
        }
        let fixed_material = |variant: &DrawVariant| {
            let index = (*sole_material.get(variant)?)?;
            let material = scene.materials.get(index as usize)?;
            options
                .fixed_values
                .then(|| FixedMaterial(GpuMaterial::in_scene(material, scene).words()))
        };
        let mut meshes: HashMap<DrawVariant, _> = HashMap::new();
        for draw in gpu_scene.draws() {
            if let std::collections::hash_map::Entry::Vacant(entry) = meshes.entry(draw.variant) {
                let pass = if options.floor {
                    Pass::Floor {
                        cull_back_faces: draw.variant.cull_back_faces,
                    }
                } else {
                    Pass::Mesh(Box::new(MeshVariant {
                        scene: SceneVariant {
                            fixed_environment: fixed_environment
                                .filter(|_| draw.variant.reads_environment()),
                            ..scene_variant
                        },
                        draw: draw.variant,
                        fixed_material: fixed_material(&draw.variant),
                    }))
                };
                entry.insert(self.pipeline(key(pass))?);
            }
        }
        let pipelines = FramePipelines {
            background,
            wireframe,
            shadow,
            meshes,
            layout: Arc::clone(&self.pipeline_layout),
            _set_layouts: self.set_layouts.clone(),
        };
        Ok((pipelines, clear))
    }

    /// Writes the pipeline cache to disk (as dropping the renderer also does).
    pub fn save_pipeline_cache(&mut self) -> Result<()> {
        let Some(file) = &self.pipeline_cache_file else {
            return Ok(());
        };
        let data = self.pipeline_cache.data()?;
        if let Some(dir) = file.parent() {
            std::fs::create_dir_all(dir).map_err(|e| OutputError::io(dir, e))?;
        }
        write_atomically(file, |out| {
            std::io::Write::write_all(out, &data).map_err(|e| OutputError::io(file, e))
        })?;
        self.cache_dirty = false;
        Ok(())
    }

    /// The pipeline for `key`, built the first time it is asked for.
    fn pipeline(&mut self, key: PipelineKey) -> Result<Arc<GraphicsPipeline>> {
        if let Some(pipeline) = self.pipelines.get(&key) {
            return Ok(Arc::clone(pipeline));
        }
        log::debug!("building the pipeline for {key:?}");
        // The first `count` of the vertex's attributes, at locations 0, 1, …: position,
        // normal, texture coordinates, tangent.
        let attributes = |count: usize| {
            let all = [
                (vk::Format::R32G32B32_SFLOAT, offset_of!(Vertex, position)),
                (vk::Format::R32G32B32_SFLOAT, offset_of!(Vertex, normal)),
                (vk::Format::R32G32_SFLOAT, offset_of!(Vertex, uv)),
                (vk::Format::R32G32B32A32_SFLOAT, offset_of!(Vertex, tangent)),
            ];
            Some(VertexLayout {
                stride: size_of::<Vertex>() as u32,
                attributes: (0..)
                    .zip(all)
                    .take(count)
                    .map(|(location, (format, offset))| (location, format, offset as u32))
                    .collect(),
            })
        };
        // What the passes share; each names its own shaders below.
        let base = GraphicsPipelineDesc {
            vertex_spirv: shaders::FLOOR_VERT,
            fragment_spirv: Some(shaders::FLOOR_FRAG),
            vertex_layout: attributes(4),
            color_format: key.color_format,
            depth_format: DEPTH_FORMAT,
            samples: key.samples,
            // Open meshes show their inside; a mesh pass culls where it can.
            cull_mode: vk::CullModeFlags::NONE,
            polygon_mode: vk::PolygonMode::FILL,
            depth_test: Some(vk::CompareOp::LESS),
            depth_write: true,
            depth_bias: None,
            blend: false,
            specialization: Vec::new(),
        };
        let desc = match &key.pass {
            // Drawn after the opaque meshes at the far plane, where the depth is still
            // the cleared 1: only pixels no mesh covers are shaded. It writes no depth.
            Pass::Background(background, environment) => GraphicsPipelineDesc {
                vertex_spirv: shaders::SKY_VERT,
                fragment_spirv: Some(shaders::SKY_FRAG),
                vertex_layout: None,
                depth_test: Some(vk::CompareOp::LESS_OR_EQUAL),
                depth_write: false,
                specialization: std::iter::once((si::SPEC_BACKGROUND, *background))
                    .chain(environment.iter().flat_map(FixedEnvironment::constants))
                    .collect(),
                ..base
            },
            Pass::Mesh(variant) => {
                let (vertex, fragment) =
                    shaders::mesh_modules(variant.varyings(), variant.light_slots()).ok_or(
                        Error::Internal(
                            "a mesh variant asks for varyings or light slots no shader pair has",
                        ),
                    )?;
                GraphicsPipelineDesc {
                    vertex_spirv: vertex,
                    fragment_spirv: Some(fragment),
                    // A transparent surface is laid over what is behind it and hides nothing.
                    blend: variant.draw.transparent,
                    depth_write: !variant.draw.transparent,
                    cull_mode: cull_mode(variant.draw.cull_back_faces),
                    specialization: variant.specialization(),
                    ..base
                }
            }
            // Over the picture, where the surface drew: the lines a little in front.
            &Pass::Wireframe(method) => GraphicsPipelineDesc {
                vertex_spirv: shaders::WIRE_VERT,
                fragment_spirv: Some(shaders::WIRE_FRAG),
                vertex_layout: attributes(1),
                polygon_mode: if method == WireframeMethod::Lines {
                    vk::PolygonMode::LINE
                } else {
                    vk::PolygonMode::FILL
                },
                depth_test: Some(vk::CompareOp::LESS_OR_EQUAL),
                depth_write: false,
                depth_bias: (method == WireframeMethod::Lines).then_some((-1.0, -1.0)),
                specialization: vec![(
                    si::SPEC_BARYCENTRIC,
                    u32::from(method == WireframeMethod::Barycentric),
                )],
                ..base
            },
            &Pass::Floor { cull_back_faces } => GraphicsPipelineDesc {
                vertex_spirv: shaders::FLOOR_VERT,
                fragment_spirv: Some(shaders::FLOOR_FRAG),
                vertex_layout: attributes(2),
                cull_mode: cull_mode(cull_back_faces),
                ..base
            },
            Pass::Shadow => GraphicsPipelineDesc {
                vertex_spirv: shaders::SHADOW_VERT,
                fragment_spirv: None,
                vertex_layout: attributes(1),
                color_format: None,
                depth_format: SHADOW_FORMAT,
                samples: 1,
                ..base
            },
        };
        let pipeline = GraphicsPipeline::new(
            &self.ctx,
            &self.pipeline_layout,
            &desc,
            &self.pipeline_cache,
        )?;
        self.pipelines_built += 1;
        self.pipelines_from_cache += usize::from(pipeline.came_from_cache());
        log::debug!(
            "built in {:?}{}",
            pipeline.creation_time().unwrap_or_default(),
            if pipeline.came_from_cache() {
                " from the cache"
            } else {
                ""
            }
        );
        let pipeline = Arc::new(pipeline);
        self.pipelines.insert(key, Arc::clone(&pipeline));
        self.cache_dirty = true;
        Ok(pipeline)
    }
}

/// Back faces culled, or none.
fn cull_mode(cull_back_faces: bool) -> vk::CullModeFlags {
    if cull_back_faces {
        vk::CullModeFlags::BACK
    } else {
        vk::CullModeFlags::NONE
    }
}

impl Drop for Renderer {
    fn drop(&mut self) {
        log::info!(
            "{} pipelines built ({} found in the driver's cache)",
            self.pipelines_built,
            self.pipelines_from_cache
        );
        if self.cache_dirty
            && !self.ctx.is_lost()
            && let Err(e) = self.save_pipeline_cache()
        {
            log::warn!("the pipeline cache was not saved: {e}");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vk::adapter::{DeviceKind, tests::adapter};

    #[test]
    fn each_driver_version_keeps_its_own_pipeline_cache_file() {
        // lavapipe's UUID, the same in every Mesa release: the bytes of "val-%s".
        let mut mesa_22 = adapter(0, "llvmpipe", DeviceKind::Cpu, None);
        mesa_22.pipeline_cache_uuid[..6].copy_from_slice(b"val-%s");
        mesa_22.driver_version = vk::make_api_version(0, 22, 3, 6);
        let mesa_23 = AdapterInfo {
            driver_version: vk::make_api_version(0, 23, 1, 0),
            ..mesa_22.clone()
        };
        assert_eq!(
            pipeline_cache_name(&mesa_22),
            "pipelines-76616c2d-2573-0000-0000-000000000000-05803006.bin"
        );
        assert_ne!(pipeline_cache_name(&mesa_22), pipeline_cache_name(&mesa_23));
    }
}
