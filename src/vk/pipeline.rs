//! Shader modules, pipeline layouts, graphics pipelines on dynamic rendering, and
//! compute pipelines.

use std::sync::Arc;

use ash::vk;

use super::VkResultExt;
use super::context::Context;
use super::descriptors::DescriptorSetLayout;
use super::error::Result;

/// A `VkShaderModule`, alive only while pipelines are built from it.
struct ShaderModule<'a> {
    module: vk::ShaderModule,
    ctx: &'a Context,
}

impl<'a> ShaderModule<'a> {
    fn new(ctx: &'a Context, spirv: &[u32]) -> Result<Self> {
        let info = vk::ShaderModuleCreateInfo::default().code(spirv);
        // SAFETY: `spirv` is SPIR-V compiled by build.rs for Vulkan 1.3.
        let module = unsafe { ctx.device().create_shader_module(&info, None) }
            .on(ctx, "vkCreateShaderModule")?;
        Ok(ShaderModule { module, ctx })
    }
}

impl Drop for ShaderModule<'_> {
    fn drop(&mut self) {
        // SAFETY: pipelines keep no reference to the modules they were built from.
        unsafe { self.ctx.device().destroy_shader_module(self.module, None) };
    }
}

/// A `VkPipelineLayout`: the descriptor set layouts and push-constant ranges a
/// pipeline's shaders see.
pub struct PipelineLayout {
    layout: vk::PipelineLayout,
    push_constant_size: u32,
    push_stages: vk::ShaderStageFlags,
    ctx: Arc<Context>,
}

impl PipelineLayout {
    /// A layout of `sets` and one push-constant block of `push_constant_size` bytes
    /// visible to `push_stages`.
    pub fn new(
        ctx: &Arc<Context>,
        sets: &[&DescriptorSetLayout],
        push_constant_size: u32,
        push_stages: vk::ShaderStageFlags,
    ) -> Result<Self> {
        let set_layouts: Vec<vk::DescriptorSetLayout> = sets.iter().map(|s| s.handle()).collect();
        let ranges = [vk::PushConstantRange {
            stage_flags: push_stages,
            offset: 0,
            size: push_constant_size,
        }];
        let info = vk::PipelineLayoutCreateInfo::default()
            .set_layouts(&set_layouts)
            .push_constant_ranges(if push_constant_size > 0 { &ranges } else { &[] });
        // SAFETY: `info` points at locals alive for the call.
        let layout = unsafe { ctx.device().create_pipeline_layout(&info, None) }
            .on(ctx, "vkCreatePipelineLayout")?;
        Ok(PipelineLayout {
            layout,
            push_constant_size,
            push_stages,
            ctx: Arc::clone(ctx),
        })
    }

    pub(crate) fn handle(&self) -> vk::PipelineLayout {
        self.layout
    }

    /// Bytes of its push-constant block.
    pub fn push_constant_size(&self) -> u32 {
        self.push_constant_size
    }

    /// The stages that see its push constants.
    pub fn push_stages(&self) -> vk::ShaderStageFlags {
        self.push_stages
    }
}

impl Drop for PipelineLayout {
    fn drop(&mut self) {
        // SAFETY: owned here; pipelines made with it are dropped before it by their owner.
        if let Some(device) = self.ctx.device_to_destroy_with() {
            unsafe { device.destroy_pipeline_layout(self.layout, None) };
        }
    }
}

/// How vertices are laid out in the single vertex buffer: stride and attributes
/// (location, format, offset).
#[derive(Debug, Clone)]
pub struct VertexLayout {
    /// Bytes from one vertex to the next.
    pub stride: u32,
    /// (location, format, byte offset) of each attribute.
    pub attributes: Vec<(u32, vk::Format, u32)>,
}

/// Everything that varies between the graphics pipelines shadelab builds.
#[derive(Debug, Clone)]
pub struct GraphicsPipelineDesc<'a> {
    /// Vertex shader SPIR-V.
    pub vertex_spirv: &'a [u32],
    /// Fragment shader SPIR-V; `None` for a depth-only pass.
    pub fragment_spirv: Option<&'a [u32]>,
    /// Vertex buffer layout; `None` for shaders that make their own vertices.
    pub vertex_layout: Option<VertexLayout>,
    /// Colour attachment format; `None` for a depth-only pass.
    pub color_format: Option<vk::Format>,
    /// Depth attachment format.
    pub depth_format: vk::Format,
    /// Samples per pixel.
    pub samples: u32,
    /// Which faces to cull.
    pub cull_mode: vk::CullModeFlags,
    /// Filled triangles, or their edges as lines.
    pub polygon_mode: vk::PolygonMode,
    /// The depth test (`None`: none) and whether fragments write depth.
    pub depth_test: Option<vk::CompareOp>,
    /// Whether fragments that pass write their depth.
    pub depth_write: bool,
    /// Constant and slope factors of the depth bias, if any.
    pub depth_bias: Option<(f32, f32)>,
    /// Whether the colour is laid over the target by its alpha (the over operator)
    /// instead of replacing it.
    pub blend: bool,
    /// Specialization constants (id, value), given to every stage.
    pub specialization: Vec<(u32, u32)>,
}

/// A graphics `VkPipeline` for dynamic rendering; viewport and scissor are dynamic.
pub struct GraphicsPipeline {
    pipeline: vk::Pipeline,
    feedback: vk::PipelineCreationFeedback,
    ctx: Arc<Context>,
}

impl GraphicsPipeline {
    /// Builds the pipeline `desc` describes with `layout`, through `cache`.
    pub fn new(
        ctx: &Arc<Context>,
        layout: &PipelineLayout,
        desc: &GraphicsPipelineDesc<'_>,
        cache: &PipelineCache,
    ) -> Result<Self> {
        let vertex = ShaderModule::new(ctx, desc.vertex_spirv)?;
        let fragment = desc
            .fragment_spirv
            .map(|spirv| ShaderModule::new(ctx, spirv))
            .transpose()?;

        let constants = SpecializationConstants::new(&desc.specialization);
        let specialization = constants.info();
        let mut stages = vec![
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::VERTEX)
                .module(vertex.module)
                .name(c"main")
                .specialization_info(&specialization),
        ];
        if let Some(fragment) = &fragment {
            stages.push(
                vk::PipelineShaderStageCreateInfo::default()
                    .stage(vk::ShaderStageFlags::FRAGMENT)
                    .module(fragment.module)
                    .name(c"main")
                    .specialization_info(&specialization),
            );
        }

        let (bindings, attributes) = match &desc.vertex_layout {
            None => (Vec::new(), Vec::new()),
            Some(layout) => (
                vec![vk::VertexInputBindingDescription {
                    binding: 0,
                    stride: layout.stride,
                    input_rate: vk::VertexInputRate::VERTEX,
                }],
                layout
                    .attributes
                    .iter()
                    .map(
                        |&(location, format, offset)| vk::VertexInputAttributeDescription {
                            location,
                            binding: 0,
                            format,
                            offset,
                        },
                    )
                    .collect::<Vec<_>>(),
            ),
        };
        let vertex_input = vk::PipelineVertexInputStateCreateInfo::default()
            .vertex_binding_descriptions(&bindings)
            .vertex_attribute_descriptions(&attributes);
        let input_assembly = vk::PipelineInputAssemblyStateCreateInfo::default()
            .topology(vk::PrimitiveTopology::TRIANGLE_LIST);
        let viewport = vk::PipelineViewportStateCreateInfo::default()
            .viewport_count(1)
            .scissor_count(1);
        let (bias_constant, bias_slope) = desc.depth_bias.unwrap_or((0.0, 0.0));
        let rasterization = vk::PipelineRasterizationStateCreateInfo::default()
            .polygon_mode(desc.polygon_mode)
            .cull_mode(desc.cull_mode)
            // The projection flips Y (Vulkan's framebuffer Y points down), which keeps a
            // triangle counter-clockwise on screen counter-clockwise in framebuffer terms.
            .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
            .depth_bias_enable(desc.depth_bias.is_some())
            .depth_bias_constant_factor(bias_constant)
            .depth_bias_slope_factor(bias_slope)
            .line_width(1.0);
        let multisample = vk::PipelineMultisampleStateCreateInfo::default()
            .rasterization_samples(vk::SampleCountFlags::from_raw(desc.samples));
        let depth_stencil = vk::PipelineDepthStencilStateCreateInfo::default()
            .depth_test_enable(desc.depth_test.is_some())
            .depth_write_enable(desc.depth_write)
            .depth_compare_op(desc.depth_test.unwrap_or(vk::CompareOp::ALWAYS));
        // The over operator: C = αf·Cf + (1 − αf)·Cb, and the same for alpha.
        let blend_attachments = [vk::PipelineColorBlendAttachmentState::default()
            .blend_enable(desc.blend)
            .src_color_blend_factor(vk::BlendFactor::SRC_ALPHA)
            .dst_color_blend_factor(vk::BlendFactor::ONE_MINUS_SRC_ALPHA)
            .color_blend_op(vk::BlendOp::ADD)
            .src_alpha_blend_factor(vk::BlendFactor::ONE)
            .dst_alpha_blend_factor(vk::BlendFactor::ONE_MINUS_SRC_ALPHA)
            .alpha_blend_op(vk::BlendOp::ADD)
            .color_write_mask(vk::ColorComponentFlags::RGBA)];
        let color_count = usize::from(desc.color_format.is_some());
        let color_blend = vk::PipelineColorBlendStateCreateInfo::default()
            .attachments(&blend_attachments[..color_count]);
        let dynamic_states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
        let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
        let color_formats: Vec<vk::Format> = desc.color_format.into_iter().collect();
        let mut rendering = vk::PipelineRenderingCreateInfo::default()
            .color_attachment_formats(&color_formats)
            .depth_attachment_format(desc.depth_format);
        // Creation feedback (core in 1.3) says whether the cache supplied the pipeline.
        let mut feedback = vk::PipelineCreationFeedback::default();
        let mut feedback_info = vk::PipelineCreationFeedbackCreateInfo::default()
            .pipeline_creation_feedback(&mut feedback);

        let info = vk::GraphicsPipelineCreateInfo::default()
            .stages(&stages)
            .vertex_input_state(&vertex_input)
            .input_assembly_state(&input_assembly)
            .viewport_state(&viewport)
            .rasterization_state(&rasterization)
            .multisample_state(&multisample)
            .depth_stencil_state(&depth_stencil)
            .color_blend_state(&color_blend)
            .dynamic_state(&dynamic)
            .layout(layout.handle())
            .push_next(&mut rendering)
            .push_next(&mut feedback_info);
        // SAFETY: every pointer in `info` refers to locals alive for the call, and the
        // modules are alive until after it.
        let pipelines = unsafe {
            ctx.device()
                .create_graphics_pipelines(cache.cache, &[info], None)
        }
        .map_err(|(_, result)| result)
        .on(ctx, "vkCreateGraphicsPipelines")?;
        Ok(GraphicsPipeline {
            pipeline: pipelines[0],
            feedback,
            ctx: Arc::clone(ctx),
        })
    }

    pub(crate) fn handle(&self) -> vk::Pipeline {
        self.pipeline
    }

    /// True when the driver reports it took the pipeline from the pipeline cache.
    pub fn came_from_cache(&self) -> bool {
        let flags = self.feedback.flags;
        flags.contains(vk::PipelineCreationFeedbackFlags::VALID)
            && flags.contains(vk::PipelineCreationFeedbackFlags::APPLICATION_PIPELINE_CACHE_HIT)
    }

    /// How long the driver took to build the pipeline, when it says.
    pub fn creation_time(&self) -> Option<std::time::Duration> {
        self.feedback
            .flags
            .contains(vk::PipelineCreationFeedbackFlags::VALID)
            .then(|| std::time::Duration::from_nanos(self.feedback.duration))
    }
}

impl Drop for GraphicsPipeline {
    fn drop(&mut self) {
        // SAFETY: owned here; no pending submission uses it.
        if let Some(device) = self.ctx.device_to_destroy_with() {
            unsafe { device.destroy_pipeline(self.pipeline, None) };
        }
    }
}

/// A compute `VkPipeline`: one shader, run by [`super::Recorder::dispatch`].
pub struct ComputePipeline {
    pipeline: vk::Pipeline,
    ctx: Arc<Context>,
}

impl ComputePipeline {
    /// Builds a pipeline of the compute shader `spirv` with `layout`, its
    /// specialization constants (id, value) set to `specialization`, through `cache`.
    pub fn new(
        ctx: &Arc<Context>,
        layout: &PipelineLayout,
        spirv: &[u32],
        specialization: &[(u32, u32)],
        cache: &PipelineCache,
    ) -> Result<Self> {
        let module = ShaderModule::new(ctx, spirv)?;
        let constants = SpecializationConstants::new(specialization);
        let specialization = constants.info();
        let stage = vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::COMPUTE)
            .module(module.module)
            .name(c"main")
            .specialization_info(&specialization);
        let info = vk::ComputePipelineCreateInfo::default()
            .stage(stage)
            .layout(layout.handle());
        // SAFETY: every pointer in `info` refers to locals alive for the call, and the
        // module is alive until after it.
        let pipelines = unsafe {
            ctx.device()
                .create_compute_pipelines(cache.cache, &[info], None)
        }
        .map_err(|(_, result)| result)
        .on(ctx, "vkCreateComputePipelines")?;
        Ok(ComputePipeline {
            pipeline: pipelines[0],
            ctx: Arc::clone(ctx),
        })
    }

    pub(crate) fn handle(&self) -> vk::Pipeline {
        self.pipeline
    }
}

impl Drop for ComputePipeline {
    fn drop(&mut self) {
        // SAFETY: owned here; no pending submission uses it.
        if let Some(device) = self.ctx.device_to_destroy_with() {
            unsafe { device.destroy_pipeline(self.pipeline, None) };
        }
    }
}

/// Specialization constants (id, 32-bit value) laid out for a
/// `VkSpecializationInfo`, which points into this.
struct SpecializationConstants {
    entries: Vec<vk::SpecializationMapEntry>,
    data: Vec<u8>,
}

impl SpecializationConstants {
    fn new(constants: &[(u32, u32)]) -> Self {
        let entries = constants
            .iter()
            .enumerate()
            .map(|(i, &(constant_id, _))| vk::SpecializationMapEntry {
                constant_id,
                offset: (i * 4) as u32,
                size: 4,
            })
            .collect();
        let data = constants
            .iter()
            .flat_map(|&(_, value)| value.to_ne_bytes())
            .collect();
        SpecializationConstants { entries, data }
    }

    fn info(&self) -> vk::SpecializationInfo<'_> {
        vk::SpecializationInfo::default()
            .map_entries(&self.entries)
            .data(&self.data)
    }
}

/// A `VkPipelineCache`: compiled pipelines the driver can reuse, kept on disk between
/// runs by the renderer so a second start compiles nothing.
pub struct PipelineCache {
    cache: vk::PipelineCache,
    /// Bytes of earlier data the cache was primed with (0 when it started empty).
    primed: usize,
    ctx: Arc<Context>,
}

/// Bytes of `VkPipelineCacheHeaderVersionOne`: size, version, vendor, device, UUID.
const CACHE_HEADER_LEN: usize = 16 + vk::UUID_SIZE;

impl PipelineCache {
    /// A cache primed with `data` from an earlier [`PipelineCache::data`]. Data written
    /// by another device or driver is ignored (the cache starts empty), as the header
    /// of the Vulkan cache format allows this to tell.
    pub fn new(ctx: &Arc<Context>, data: &[u8]) -> Result<Self> {
        let usable = cache_header_matches(data, ctx.adapter());
        if !data.is_empty() && !usable {
            log::info!(
                "the pipeline cache was written by another device or driver; starting afresh"
            );
        }
        let info =
            vk::PipelineCacheCreateInfo::default().initial_data(if usable { data } else { &[] });
        // SAFETY: the initial data, when given, carries this device's header (checked).
        let cache = unsafe { ctx.device().create_pipeline_cache(&info, None) }
            .on(ctx, "vkCreatePipelineCache")?;
        Ok(PipelineCache {
            cache,
            primed: if usable { data.len() } else { 0 },
            ctx: Arc::clone(ctx),
        })
    }

    /// How many bytes of earlier data the driver was given (0 when the cache started
    /// empty: no data, or another device's).
    pub fn primed_bytes(&self) -> usize {
        self.primed
    }

    /// The cache's contents, to be written to disk.
    pub fn data(&self) -> Result<Vec<u8>> {
        // SAFETY: the cache is alive; access is serialised by `&self` use in one thread.
        unsafe { self.ctx.device().get_pipeline_cache_data(self.cache) }
            .on(&self.ctx, "vkGetPipelineCacheData")
    }
}

/// The header `adapter` writes at the start of its cache data: size, version one,
/// vendor, device, cache UUID.
pub(crate) fn cache_header(adapter: &super::AdapterInfo) -> Vec<u8> {
    let mut data = Vec::with_capacity(CACHE_HEADER_LEN);
    data.extend((CACHE_HEADER_LEN as u32).to_le_bytes());
    data.extend((vk::PipelineCacheHeaderVersion::ONE.as_raw() as u32).to_le_bytes());
    data.extend(adapter.vendor_id.to_le_bytes());
    data.extend(adapter.device_id.to_le_bytes());
    data.extend(adapter.pipeline_cache_uuid);
    data
}

fn cache_header_matches(data: &[u8], adapter: &super::AdapterInfo) -> bool {
    if data.len() < CACHE_HEADER_LEN {
        return false;
    }
    let word = |i: usize| u32::from_le_bytes([data[i], data[i + 1], data[i + 2], data[i + 3]]);
    word(0) as usize >= CACHE_HEADER_LEN
        && word(4) == vk::PipelineCacheHeaderVersion::ONE.as_raw() as u32
        && word(8) == adapter.vendor_id
        && word(12) == adapter.device_id
        && data[16..CACHE_HEADER_LEN] == adapter.pipeline_cache_uuid
}

impl Drop for PipelineCache {
    fn drop(&mut self) {
        // SAFETY: owned here; pipelines built through it do not reference it.
        if let Some(device) = self.ctx.device_to_destroy_with() {
            unsafe { device.destroy_pipeline_cache(self.cache, None) };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vk::adapter::DeviceKind;
    use crate::vk::adapter::tests::adapter;

    /// The header `device` would write, and some of the driver's own data.
    fn header(device: &crate::vk::AdapterInfo) -> Vec<u8> {
        let mut data = cache_header(device);
        data.extend([0xab; 40]);
        data
    }

    #[test]
    fn a_cache_is_used_only_on_the_device_and_driver_that_wrote_it() {
        let mut device = adapter(0, "llvmpipe", DeviceKind::Cpu, None);
        device.vendor_id = 0x10005;
        device.device_id = 7;
        device.pipeline_cache_uuid = [3; 16];
        let data = header(&device);
        assert!(cache_header_matches(&data, &device));

        let mut other = device.clone();
        other.device_id = 8;
        assert!(!cache_header_matches(&data, &other), "another device");
        let mut other = device.clone();
        other.vendor_id = 0x1002;
        assert!(!cache_header_matches(&data, &other), "another vendor");
        let mut other = device.clone();
        other.pipeline_cache_uuid[15] = 4;
        assert!(!cache_header_matches(&data, &other), "another driver build");

        let mut wrong_version = data.clone();
        wrong_version[4] = 2;
        assert!(!cache_header_matches(&wrong_version, &device));
        let mut short_length = data.clone();
        short_length[0] = 16;
        assert!(!cache_header_matches(&short_length, &device));
        assert!(!cache_header_matches(
            &data[..CACHE_HEADER_LEN - 1],
            &device
        ));
        assert!(!cache_header_matches(&[], &device));
    }
}
