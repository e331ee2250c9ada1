//! Buffers with their device memory.

use std::sync::Arc;

use ash::vk;
use gpu_allocator::MemoryLocation;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};

use super::VkResultExt;
use super::context::Context;
use super::error::{Error, Result};

/// A `VkBuffer` bound to memory from the context's allocator; both freed on drop.
pub struct GpuBuffer {
    allocation: Option<Allocation>,
    buffer: vk::Buffer,
    size: u64,
    ctx: Arc<Context>,
}

impl GpuBuffer {
    /// A buffer of `size` bytes (at least 1) for `usage`, in memory `location`.
    pub fn new(
        ctx: &Arc<Context>,
        name: &str,
        size: u64,
        usage: vk::BufferUsageFlags,
        location: MemoryLocation,
    ) -> Result<Self> {
        let size = size.max(1);
        let device = ctx.device();
        let info = vk::BufferCreateInfo::default()
            .size(size)
            .usage(usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE);
        // SAFETY: `info` is a valid create info; the buffer is destroyed in `Drop`.
        let buffer = unsafe { device.create_buffer(&info, None) }.call("vkCreateBuffer")?;
        // SAFETY: `buffer` was just created from this device.
        let requirements = unsafe { device.get_buffer_memory_requirements(buffer) };
        let allocation = ctx.allocate(&AllocationCreateDesc {
            name,
            requirements,
            location,
            linear: true,
            allocation_scheme: AllocationScheme::GpuAllocatorManaged,
        });
        let allocation = match allocation {
            Ok(a) => a,
            Err(e) => {
                // SAFETY: the buffer is unused and owned here.
                unsafe { device.destroy_buffer(buffer, None) };
                return Err(e);
            }
        };
        // SAFETY: the memory is bound to the buffer below and freed only after the
        // buffer is destroyed (see `Drop`).
        let memory = unsafe { allocation.memory() };
        let offset = allocation.offset();
        // From here on `result` owns buffer and memory: an early return frees both.
        let result = GpuBuffer {
            allocation: Some(allocation),
            buffer,
            size,
            ctx: Arc::clone(ctx),
        };
        // SAFETY: the allocation satisfies the buffer's requirements and is unbound.
        unsafe { device.bind_buffer_memory(buffer, memory, offset) }.call("vkBindBufferMemory")?;
        Ok(result)
    }

    /// A host-visible buffer holding `bytes`, for uniforms and staging uploads.
    pub fn with_data(
        ctx: &Arc<Context>,
        name: &str,
        usage: vk::BufferUsageFlags,
        bytes: &[u8],
    ) -> Result<Self> {
        let mut buffer = Self::new(
            ctx,
            name,
            bytes.len() as u64,
            usage,
            MemoryLocation::CpuToGpu,
        )?;
        buffer.write(0, bytes)?;
        Ok(buffer)
    }

    /// Copies `bytes` into the mapped buffer at `offset`.
    pub fn write(&mut self, offset: usize, bytes: &[u8]) -> Result<()> {
        let mapped = self
            .allocation
            .as_mut()
            .and_then(|a| a.mapped_slice_mut())
            .ok_or(Error::Internal(
                "writing to a buffer that is not host-visible",
            ))?;
        let end = offset
            .checked_add(bytes.len())
            .filter(|&end| end <= mapped.len())
            .ok_or(Error::Internal("writing beyond the end of a buffer"))?;
        mapped[offset..end].copy_from_slice(bytes);
        Ok(())
    }

    /// The mapped contents of a host-visible buffer (memory from gpu-allocator is
    /// host-coherent, so no invalidation is needed after the GPU wrote it).
    pub fn mapped(&self) -> Result<&[u8]> {
        self.allocation
            .as_ref()
            .and_then(|a| a.mapped_slice())
            .map(|s| &s[..self.size as usize])
            .ok_or(Error::Internal("reading a buffer that is not host-visible"))
    }

    /// Size in bytes.
    pub fn size(&self) -> u64 {
        self.size
    }

    pub(crate) fn handle(&self) -> vk::Buffer {
        self.buffer
    }
}

impl Drop for GpuBuffer {
    fn drop(&mut self) {
        // The buffer is bound to the memory, so it goes first: gpu-allocator may hand the
        // memory out again the moment it is freed. SAFETY: the buffer is owned here and
        // no pending submission uses it (submissions are waited for before the
        // resources they use are dropped).
        if let Some(device) = self.ctx.device_to_destroy_with() {
            unsafe { device.destroy_buffer(self.buffer, None) };
        }
        if let Some(allocation) = self.allocation.take() {
            self.ctx.free(allocation);
        }
    }
}
