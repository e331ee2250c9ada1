//! Buffers with their device memory, and indexed geometry: vertices and indices
//! whose every index was checked to name a vertex, so a draw of it is safe.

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
        let buffer = unsafe { device.create_buffer(&info, None) }.on(ctx, "vkCreateBuffer")?;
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
        unsafe { device.bind_buffer_memory(buffer, memory, offset) }
            .on(ctx, "vkBindBufferMemory")?;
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

/// Vertices and 32-bit indices in device-local buffers, with the staging buffers their
/// data is copied from. Every index was checked against the vertex count when it was
/// made, so [`Recorder::draw_indexed`](super::Recorder::draw_indexed) of it reads no
/// vertex out of range. The staging buffers live as long as the geometry, and so
/// until any submission that copies from them has completed.
pub struct IndexedGeometry {
    pub(crate) vertices: GpuBuffer,
    pub(crate) indices: GpuBuffer,
    pub(crate) index_count: u32,
    pub(crate) staged_vertices: GpuBuffer,
    pub(crate) staged_indices: GpuBuffer,
}

impl IndexedGeometry {
    /// `vertex_bytes` holding vertices of `vertex_stride` bytes each, drawn as the
    /// triangles `indices` names; refused when an index names no vertex.
    pub fn new(
        ctx: &Arc<Context>,
        vertex_bytes: &[u8],
        vertex_stride: usize,
        indices: &[u32],
    ) -> Result<Self> {
        let vertex_count = vertex_bytes.len() / vertex_stride.max(1);
        if vertex_bytes.len() % vertex_stride.max(1) != 0 {
            return Err(Error::Internal("vertex data that is not whole vertices"));
        }
        if indices.iter().any(|&i| i as usize >= vertex_count) {
            return Err(Error::Internal("an index beyond the last vertex"));
        }
        let index_count = u32::try_from(indices.len())
            .map_err(|_| Error::Internal("more than 2^32 indices in one draw"))?;
        let index_bytes: &[u8] = bytemuck::cast_slice(indices);
        let device_local = |name, size: usize, usage| {
            GpuBuffer::new(ctx, name, size as u64, usage, MemoryLocation::GpuOnly)
        };
        let (dst, src) = (
            vk::BufferUsageFlags::TRANSFER_DST,
            vk::BufferUsageFlags::TRANSFER_SRC,
        );
        Ok(IndexedGeometry {
            vertices: device_local(
                "vertices",
                vertex_bytes.len(),
                vk::BufferUsageFlags::VERTEX_BUFFER | dst,
            )?,
            indices: device_local(
                "indices",
                index_bytes.len(),
                vk::BufferUsageFlags::INDEX_BUFFER | dst,
            )?,
            index_count,
            staged_vertices: GpuBuffer::with_data(ctx, "staging vertices", src, vertex_bytes)?,
            staged_indices: GpuBuffer::with_data(ctx, "staging indices", src, index_bytes)?,
        })
    }

    /// How many indices a draw of it reads (three a triangle).
    pub fn index_count(&self) -> u32 {
        self.index_count
    }
}
