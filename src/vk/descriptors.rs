//! Descriptor set layouts, pools and sets: how shaders find their buffers.

use std::sync::Arc;

use ash::vk;

use super::VkResultExt;
use super::buffer::GpuBuffer;
use super::context::Context;
use super::error::Result;
use super::image::GpuImage;
use super::sampler::Sampler;

/// A `VkDescriptorSetLayout`, destroyed on drop.
pub struct DescriptorSetLayout {
    layout: vk::DescriptorSetLayout,
    ctx: Arc<Context>,
}

/// One binding of a descriptor set layout.
#[derive(Debug, Clone, Copy)]
pub struct Binding {
    /// The binding number the shaders declare.
    pub binding: u32,
    /// What kind of descriptor.
    pub kind: vk::DescriptorType,
    /// How many (an array in the shader when more than 1).
    pub count: u32,
    /// Which stages read it.
    pub stages: vk::ShaderStageFlags,
}

impl DescriptorSetLayout {
    /// A layout of `bindings`.
    pub fn new(ctx: &Arc<Context>, bindings: &[Binding]) -> Result<Self> {
        let bindings: Vec<vk::DescriptorSetLayoutBinding<'_>> = bindings
            .iter()
            .map(|b| {
                vk::DescriptorSetLayoutBinding::default()
                    .binding(b.binding)
                    .descriptor_type(b.kind)
                    .descriptor_count(b.count)
                    .stage_flags(b.stages)
            })
            .collect();
        let info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings);
        // SAFETY: `info` points at `bindings`, alive for the call.
        let layout = unsafe { ctx.device().create_descriptor_set_layout(&info, None) }
            .on(ctx, "vkCreateDescriptorSetLayout")?;
        Ok(DescriptorSetLayout {
            layout,
            ctx: Arc::clone(ctx),
        })
    }

    pub(crate) fn handle(&self) -> vk::DescriptorSetLayout {
        self.layout
    }
}

impl Drop for DescriptorSetLayout {
    fn drop(&mut self) {
        // SAFETY: owned here; pipeline layouts made from it keep no reference to it.
        if let Some(device) = self.ctx.device_to_destroy_with() {
            unsafe { device.destroy_descriptor_set_layout(self.layout, None) };
        }
    }
}

/// A descriptor set, allocated from (and freed with) a [`DescriptorPool`].
#[derive(Debug, Clone, Copy)]
pub struct DescriptorSet(pub(crate) vk::DescriptorSet);

/// A `VkDescriptorPool`; its sets are freed with it on drop.
pub struct DescriptorPool {
    pool: vk::DescriptorPool,
    ctx: Arc<Context>,
}

impl DescriptorPool {
    /// A pool for `max_sets` sets drawing on `sizes`.
    pub fn new(
        ctx: &Arc<Context>,
        max_sets: u32,
        sizes: &[(vk::DescriptorType, u32)],
    ) -> Result<Self> {
        let sizes: Vec<vk::DescriptorPoolSize> = sizes
            .iter()
            .map(|&(ty, descriptor_count)| vk::DescriptorPoolSize {
                ty,
                descriptor_count,
            })
            .collect();
        let info = vk::DescriptorPoolCreateInfo::default()
            .max_sets(max_sets)
            .pool_sizes(&sizes);
        // SAFETY: `info` points at `sizes`, alive for the call.
        let pool = unsafe { ctx.device().create_descriptor_pool(&info, None) }
            .on(ctx, "vkCreateDescriptorPool")?;
        Ok(DescriptorPool {
            pool,
            ctx: Arc::clone(ctx),
        })
    }

    /// Allocates a set of `layout` and points its bindings at the resources of
    /// `writes`.
    pub fn allocate(
        &self,
        layout: &DescriptorSetLayout,
        writes: &[Write<'_>],
    ) -> Result<DescriptorSet> {
        let layouts = [layout.handle()];
        let info = vk::DescriptorSetAllocateInfo::default()
            .descriptor_pool(self.pool)
            .set_layouts(&layouts);
        // SAFETY: pool and layout are alive; the set is freed with the pool.
        let set = unsafe { self.ctx.device().allocate_descriptor_sets(&info) }
            .on(&self.ctx, "vkAllocateDescriptorSets")?[0];
        let buffer_infos: Vec<[vk::DescriptorBufferInfo; 1]> = writes
            .iter()
            .map(|w| match w {
                Write::Buffer { buffer, .. } => [vk::DescriptorBufferInfo {
                    buffer: buffer.handle(),
                    offset: 0,
                    range: vk::WHOLE_SIZE,
                }],
                Write::Images { .. } => [vk::DescriptorBufferInfo::default()],
            })
            .collect();
        let image_infos: Vec<Vec<vk::DescriptorImageInfo>> = writes
            .iter()
            .map(|w| match w {
                Write::Buffer { .. } => Vec::new(),
                Write::Images { images, .. } => images
                    .iter()
                    .map(|(image, sampler)| vk::DescriptorImageInfo {
                        sampler: sampler.handle(),
                        image_view: image.view(),
                        image_layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
                    })
                    .collect(),
            })
            .collect();
        let vk_writes: Vec<vk::WriteDescriptorSet<'_>> = writes
            .iter()
            .enumerate()
            .map(|(i, w)| match w {
                Write::Buffer { binding, kind, .. } => vk::WriteDescriptorSet::default()
                    .dst_set(set)
                    .dst_binding(*binding)
                    .descriptor_type(*kind)
                    .buffer_info(&buffer_infos[i]),
                Write::Images { binding, .. } => vk::WriteDescriptorSet::default()
                    .dst_set(set)
                    .dst_binding(*binding)
                    .descriptor_type(vk::DescriptorType::COMBINED_IMAGE_SAMPLER)
                    .image_info(&image_infos[i]),
            })
            .collect();
        // SAFETY: the set and the resources are alive; `vk_writes` points at the infos.
        unsafe { self.ctx.device().update_descriptor_sets(&vk_writes, &[]) };
        Ok(DescriptorSet(set))
    }
}

/// What one binding of a set points at.
#[derive(Clone)]
pub enum Write<'a> {
    /// A whole buffer.
    Buffer {
        /// The binding.
        binding: u32,
        /// Uniform or storage buffer.
        kind: vk::DescriptorType,
        /// The buffer.
        buffer: &'a GpuBuffer,
    },
    /// Combined image samplers, one per array element; the images are in
    /// `SHADER_READ_ONLY_OPTIMAL` when the set is used.
    Images {
        /// The binding.
        binding: u32,
        /// (image, sampler) per element.
        images: Vec<(&'a GpuImage, &'a Sampler)>,
    },
}

impl Drop for DescriptorPool {
    fn drop(&mut self) {
        // SAFETY: owned here; no pending submission uses its sets.
        if let Some(device) = self.ctx.device_to_destroy_with() {
            unsafe { device.destroy_descriptor_pool(self.pool, None) };
        }
    }
}
