//! Descriptor set layouts, pools and sets: how shaders find their buffers.

use std::sync::Arc;

use ash::vk;

use super::VkResultExt;
use super::buffer::GpuBuffer;
use super::context::Context;
use crate::error::Result;

/// A `VkDescriptorSetLayout`, destroyed on drop.
pub struct DescriptorSetLayout {
    layout: vk::DescriptorSetLayout,
    ctx: Arc<Context>,
}

impl DescriptorSetLayout {
    /// A layout of single-descriptor `bindings`: (binding, type, stages).
    pub fn new(
        ctx: &Arc<Context>,
        bindings: &[(u32, vk::DescriptorType, vk::ShaderStageFlags)],
    ) -> Result<Self> {
        let bindings: Vec<vk::DescriptorSetLayoutBinding<'_>> = bindings
            .iter()
            .map(|&(binding, kind, stages)| {
                vk::DescriptorSetLayoutBinding::default()
                    .binding(binding)
                    .descriptor_type(kind)
                    .descriptor_count(1)
                    .stage_flags(stages)
            })
            .collect();
        let info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings);
        // SAFETY: `info` points at `bindings`, alive for the call.
        let layout = unsafe { ctx.device().create_descriptor_set_layout(&info, None) }
            .call("vkCreateDescriptorSetLayout")?;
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
            .call("vkCreateDescriptorPool")?;
        Ok(DescriptorPool {
            pool,
            ctx: Arc::clone(ctx),
        })
    }

    /// Allocates a set of `layout` and points its bindings at `buffers`:
    /// (binding, type, buffer), each buffer bound whole.
    pub fn allocate(
        &self,
        layout: &DescriptorSetLayout,
        buffers: &[(u32, vk::DescriptorType, &GpuBuffer)],
    ) -> Result<DescriptorSet> {
        let layouts = [layout.handle()];
        let info = vk::DescriptorSetAllocateInfo::default()
            .descriptor_pool(self.pool)
            .set_layouts(&layouts);
        // SAFETY: pool and layout are alive; the set is freed with the pool.
        let set = unsafe { self.ctx.device().allocate_descriptor_sets(&info) }
            .call("vkAllocateDescriptorSets")?[0];
        let infos: Vec<[vk::DescriptorBufferInfo; 1]> = buffers
            .iter()
            .map(|(_, _, buffer)| {
                [vk::DescriptorBufferInfo {
                    buffer: buffer.handle(),
                    offset: 0,
                    range: vk::WHOLE_SIZE,
                }]
            })
            .collect();
        let writes: Vec<vk::WriteDescriptorSet<'_>> = buffers
            .iter()
            .zip(&infos)
            .map(|(&(binding, kind, _), info)| {
                vk::WriteDescriptorSet::default()
                    .dst_set(set)
                    .dst_binding(binding)
                    .descriptor_type(kind)
                    .buffer_info(info)
            })
            .collect();
        // SAFETY: the set and the buffers are alive; `writes` points at `infos`.
        unsafe { self.ctx.device().update_descriptor_sets(&writes, &[]) };
        Ok(DescriptorSet(set))
    }
}

impl Drop for DescriptorPool {
    fn drop(&mut self) {
        // SAFETY: owned here; no pending submission uses its sets.
        if let Some(device) = self.ctx.device_to_destroy_with() {
            unsafe { device.destroy_descriptor_pool(self.pool, None) };
        }
    }
}
