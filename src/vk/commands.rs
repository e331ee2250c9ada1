//! Command recording and submission: a ring of command buffers with a fence each
//! (frames in flight, every wait bounded by a timeout), and a [`Recorder`] whose
//! methods are the commands a frame records (rendering, drawing, copies,
//! synchronization2 barriers, queries).
//!
//! The lifetime rule — what a submission uses lives until it has completed — is kept
//! by the ring: each submission hands it the resources its commands use ([`InUse`]),
//! and its slot holds them until its fence has been waited on. An early return that
//! drops its owner's handles cannot free what the GPU still reads: the slot still
//! holds it, and the ring's drop waits first.

use std::any::Any;
use std::sync::Arc;
use std::time::Duration;

use ash::vk;

use super::VkResultExt;
use super::buffer::{GpuBuffer, IndexedGeometry};
use super::context::Context;
use super::descriptors::DescriptorSet;
use super::error::{Error, Result};
use super::image::{GpuImage, ImageState};
use super::pipeline::{ComputePipeline, GraphicsPipeline, PipelineLayout};
use super::query::QueryPool;

/// Command buffers recorded and submitted in turn, each with its own fence: while the
/// GPU runs one slot's submission the CPU records the next (frames in flight). A slot
/// is recorded again only after its previous submission has completed, and every wait
/// is bounded by a timeout: a hung device gives [`Error::Timeout`], not a hang.
pub struct SubmissionRing {
    slots: Vec<RingSlot>,
    pool: vk::CommandPool,
    timeout: Duration,
    ctx: Arc<Context>,
}

struct RingSlot {
    cmd: vk::CommandBuffer,
    fence: Fence,
    /// Submitted and not yet waited for.
    pending: bool,
    /// What the pending submission uses, released once it has completed.
    in_use: Vec<InUse>,
}

/// A resource a submission uses (a buffer, an image, a pool, or a struct holding
/// them), shared with its owner until the submission has completed.
pub type InUse = Arc<dyn Any + Send + Sync>;

impl SubmissionRing {
    /// A ring of `slots` command buffers (at least one) on the graphics queue.
    pub fn new(ctx: &Arc<Context>, slots: usize, timeout: Duration) -> Result<Self> {
        let info = vk::CommandPoolCreateInfo::default()
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER)
            .queue_family_index(ctx.queue_family());
        // SAFETY: a valid create info for this device.
        let pool = unsafe { ctx.device().create_command_pool(&info, None) }
            .on(ctx, "vkCreateCommandPool")?;
        let mut ring = SubmissionRing {
            slots: Vec::new(),
            pool,
            timeout,
            ctx: Arc::clone(ctx),
        };
        let info = vk::CommandBufferAllocateInfo::default()
            .command_pool(pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(slots.max(1) as u32);
        // SAFETY: the pool is alive and used from this thread only; the buffers are
        // freed with it when the ring drops.
        let buffers = unsafe { ctx.device().allocate_command_buffers(&info) }
            .on(ctx, "vkAllocateCommandBuffers")?;
        for cmd in buffers {
            ring.slots.push(RingSlot {
                cmd,
                fence: Fence::new(ctx)?,
                pending: false,
                in_use: Vec::new(),
            });
        }
        Ok(ring)
    }

    /// How many slots the ring has.
    pub fn len(&self) -> usize {
        self.slots.len()
    }

    /// Waits until `slot`'s submission has completed (at once when it has none), and
    /// releases what it used.
    pub fn wait(&mut self, slot: usize) -> Result<()> {
        let slot = &mut self.slots[slot];
        if slot.pending {
            slot.fence.wait(self.timeout)?;
            slot.pending = false;
        }
        slot.in_use.clear();
        Ok(())
    }

    /// Waits for `slot`, records its command buffer anew with `record`, and submits
    /// it without waiting. `in_use` is every resource the commands use that is not
    /// known to outlive the ring: the slot keeps it until the submission has completed.
    pub fn submit(
        &mut self,
        slot: usize,
        in_use: Vec<InUse>,
        record: impl FnOnce(&Recorder<'_>) -> Result<()>,
    ) -> Result<()> {
        self.submit_with(slot, in_use, &Semaphores::default(), record)
    }

    /// [`SubmissionRing::submit`], waiting for and signalling `semaphores` (what a
    /// frame shown in a window orders itself with against the presentation engine).
    pub fn submit_with(
        &mut self,
        slot: usize,
        in_use: Vec<InUse>,
        semaphores: &Semaphores<'_>,
        record: impl FnOnce(&Recorder<'_>) -> Result<()>,
    ) -> Result<()> {
        self.wait(slot)?;
        let device = self.ctx.device();
        let RingSlot {
            cmd,
            fence,
            pending,
            in_use: kept,
        } = &mut self.slots[slot];
        let begin = vk::CommandBufferBeginInfo::default()
            .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        // SAFETY: the buffer is not pending (waited above); beginning it resets it,
        // which its pool allows (RESET_COMMAND_BUFFER).
        unsafe { device.begin_command_buffer(*cmd, &begin) }
            .on(&self.ctx, "vkBeginCommandBuffer")?;
        let recorder = Recorder {
            device,
            cmd: *cmd,
            max_workgroups: self.ctx.adapter().limits.max_compute_work_group_count,
        };
        let recorded = record(&recorder).and_then(|()| {
            // SAFETY: recording was begun above.
            unsafe { device.end_command_buffer(*cmd) }.on(&self.ctx, "vkEndCommandBuffer")
        });
        if let Err(e) = recorded {
            // A buffer left recording cannot be begun again: back to the initial state.
            // SAFETY: not pending; its pool allows resetting it.
            let _ =
                unsafe { device.reset_command_buffer(*cmd, vk::CommandBufferResetFlags::empty()) };
            return Err(e);
        }
        // SAFETY: the fence is not in use by a pending submission.
        unsafe { device.reset_fences(&[fence.fence]) }.on(&self.ctx, "vkResetFences")?;
        let cmd_infos = [vk::CommandBufferSubmitInfo::default().command_buffer(*cmd)];
        let semaphore_infos = |list: &[(&Semaphore, vk::PipelineStageFlags2)]| -> Vec<_> {
            list.iter()
                .map(|(semaphore, stages)| {
                    vk::SemaphoreSubmitInfo::default()
                        .semaphore(semaphore.raw)
                        .stage_mask(*stages)
                })
                .collect()
        };
        let (waits, signals) = (
            semaphore_infos(semaphores.wait),
            semaphore_infos(semaphores.signal),
        );
        let submit = [vk::SubmitInfo2::default()
            .wait_semaphore_infos(&waits)
            .command_buffer_infos(&cmd_infos)
            .signal_semaphore_infos(&signals)];
        {
            let queue = self.ctx.queue();
            // SAFETY: the command buffer is executable; the queue is locked.
            unsafe { device.queue_submit2(*queue, &submit, fence.fence) }
                .on(&self.ctx, "vkQueueSubmit2")?;
        }
        *pending = true;
        *kept = in_use;
        Ok(())
    }
}

impl Drop for SubmissionRing {
    fn drop(&mut self) {
        // Let the pending submissions finish before what they use goes (what the slots
        // hold goes with them, after this; what their owners hold may go right after).
        // A wait that fails marks the context lost, and then nothing is destroyed.
        for slot in &mut self.slots {
            if self.ctx.is_lost() {
                break; // a wait already failed: nothing will be destroyed anyway
            }
            if slot.pending {
                let _ = slot.fence.wait(self.timeout);
            }
        }
        // SAFETY: owned here; no submission is pending (or the context is lost and this
        // is skipped); destroying the pool frees its command buffers.
        if let Some(device) = self.ctx.device_to_destroy_with() {
            unsafe { device.destroy_command_pool(self.pool, None) };
        }
    }
}

/// What a submission waits for before the given stages of its commands run, and what
/// it signals once the given stages of all of them are done.
#[derive(Default)]
pub struct Semaphores<'a> {
    /// Waited for: each before its stages.
    pub wait: &'a [(&'a Semaphore, vk::PipelineStageFlags2)],
    /// Signalled: each once its stages are done.
    pub signal: &'a [(&'a Semaphore, vk::PipelineStageFlags2)],
}

/// A binary `VkSemaphore`: GPU-to-GPU ordering between a submission and the
/// presentation engine (an image acquired, a frame ready to show). Destroyed on drop,
/// which its owner does only once nothing pending waits for or signals it.
pub struct Semaphore {
    raw: vk::Semaphore,
    ctx: Arc<Context>,
}

impl Semaphore {
    /// An unsignalled semaphore.
    #[cfg_attr(not(feature = "window"), allow(dead_code))]
    pub fn new(ctx: &Arc<Context>) -> Result<Self> {
        // SAFETY: a default create info.
        let raw = unsafe {
            ctx.device()
                .create_semaphore(&vk::SemaphoreCreateInfo::default(), None)
        }
        .on(ctx, "vkCreateSemaphore")?;
        Ok(Semaphore {
            raw,
            ctx: Arc::clone(ctx),
        })
    }

    #[cfg_attr(not(feature = "window"), allow(dead_code))]
    pub(crate) fn raw(&self) -> vk::Semaphore {
        self.raw
    }
}

impl Drop for Semaphore {
    fn drop(&mut self) {
        // SAFETY: owned here; the owner keeps it until no operation on it is pending.
        if let Some(device) = self.ctx.device_to_destroy_with() {
            unsafe { device.destroy_semaphore(self.raw, None) };
        }
    }
}

/// A `VkFence`, destroyed on drop.
struct Fence {
    fence: vk::Fence,
    ctx: Arc<Context>,
}

impl Fence {
    fn new(ctx: &Arc<Context>) -> Result<Self> {
        // SAFETY: a default create info.
        let fence = unsafe {
            ctx.device()
                .create_fence(&vk::FenceCreateInfo::default(), None)
        }
        .on(ctx, "vkCreateFence")?;
        Ok(Fence {
            fence,
            ctx: Arc::clone(ctx),
        })
    }

    /// Waits for the submission that signals the fence, at most `timeout`. A timeout or
    /// a lost device marks the context lost.
    fn wait(&self, timeout: Duration) -> Result<()> {
        let nanos = u64::try_from(timeout.as_nanos()).unwrap_or(u64::MAX);
        // SAFETY: the fence was submitted (the caller tracks that).
        match unsafe {
            self.ctx
                .device()
                .wait_for_fences(&[self.fence], true, nanos)
        } {
            Ok(()) => Ok(()),
            Err(vk::Result::TIMEOUT) => {
                // The GPU may still be reading the command buffer and whatever it uses.
                self.ctx.mark_stalled(self.fence);
                Err(Error::Timeout(timeout))
            }
            Err(result) => Err(result).on(&self.ctx, "vkWaitForFences"),
        }
    }
}

impl Drop for Fence {
    fn drop(&mut self) {
        // SAFETY: not in use by a pending submission (the ring waited for it).
        if let Some(device) = self.ctx.device_to_destroy_with() {
            unsafe { device.destroy_fence(self.fence, None) };
        }
    }
}

/// A colour attachment of one rendering pass: what to draw into, what to clear it to,
/// and where to resolve it when it is multisampled.
pub struct ColorTarget<'a> {
    /// The image drawn into.
    pub image: &'a GpuImage,
    /// The single-sample image the samples are averaged into, if any.
    pub resolve: Option<&'a GpuImage>,
    /// Linear RGBA clear colour.
    pub clear: [f32; 4],
}

/// Records commands into one command buffer. What the commands use must live until
/// the submission completes: it is handed to [`SubmissionRing::submit`] as [`InUse`]
/// (or is owned by what owns the ring, declared before it).
pub struct Recorder<'a> {
    device: &'a ash::Device,
    cmd: vk::CommandBuffer,
    /// The device's maxComputeWorkGroupCount, which a dispatch must keep within.
    max_workgroups: [u32; 3],
}

impl Recorder<'_> {
    /// Moves `image` from the state the commands recorded so far leave it in (its
    /// tracked state) to `to`, keeping its contents, with a synchronization2 barrier.
    /// Recordings are submitted in the order they are recorded, so the tracked state
    /// is the state the image is in when the barrier runs.
    pub fn transition(&self, image: &GpuImage, to: ImageState) {
        let from = image.replace_state(to);
        self.image_barrier_range(image, image.full_range(), from, to);
    }

    /// [`Recorder::transition`], discarding the contents: what the commands before
    /// left is waited for, not kept (an attachment drawn anew each frame).
    pub fn transition_discarding(&self, image: &GpuImage, to: ImageState) {
        let from = ImageState::discarding(image.replace_state(to));
        self.image_barrier_range(image, image.full_range(), from, to);
    }

    /// A synchronization2 barrier on part of `image` (some of its mip levels).
    fn image_barrier_range(
        &self,
        image: &GpuImage,
        range: vk::ImageSubresourceRange,
        from: ImageState,
        to: ImageState,
    ) {
        let barriers = [vk::ImageMemoryBarrier2::default()
            .src_stage_mask(from.stages)
            .src_access_mask(from.access)
            .dst_stage_mask(to.stages)
            .dst_access_mask(to.access)
            .old_layout(from.layout)
            .new_layout(to.layout)
            .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .image(image.handle())
            .subresource_range(range)];
        let dependency = vk::DependencyInfo::default().image_memory_barriers(&barriers);
        // SAFETY: recording; the image is alive until the submission completes.
        unsafe { self.device.cmd_pipeline_barrier2(self.cmd, &dependency) };
    }

    /// Resets every query of `pool`, before any is written in this submission.
    pub fn reset_queries(&self, pool: &QueryPool) {
        // SAFETY: recording, outside rendering; the pool is alive until the
        // submission completes.
        unsafe {
            self.device
                .cmd_reset_query_pool(self.cmd, pool.handle(), 0, pool.count())
        };
    }

    /// Writes the GPU's clock into query `query` of `pool` once every earlier command
    /// has finished `stage`.
    pub fn write_timestamp(&self, pool: &QueryPool, query: u32, stage: vk::PipelineStageFlags2) {
        // SAFETY: recording; the query was reset earlier in this submission.
        unsafe {
            self.device
                .cmd_write_timestamp2(self.cmd, stage, pool.handle(), query)
        };
    }

    /// Starts counting into query `query` of `pool` (pipeline statistics).
    pub fn begin_query(&self, pool: &QueryPool, query: u32) {
        // SAFETY: recording; the query was reset earlier in this submission and is
        // ended in the same rendering (or outside any).
        unsafe {
            self.device.cmd_begin_query(
                self.cmd,
                pool.handle(),
                query,
                vk::QueryControlFlags::empty(),
            )
        };
    }

    /// Stops the count begun by [`Recorder::begin_query`].
    pub fn end_query(&self, pool: &QueryPool, query: u32) {
        // SAFETY: recording; the query was begun above.
        unsafe { self.device.cmd_end_query(self.cmd, pool.handle(), query) };
    }

    /// A global memory barrier: writes by `src` stages/accesses become visible to `dst`.
    pub fn memory_barrier(
        &self,
        src: (vk::PipelineStageFlags2, vk::AccessFlags2),
        dst: (vk::PipelineStageFlags2, vk::AccessFlags2),
    ) {
        let barriers = [vk::MemoryBarrier2::default()
            .src_stage_mask(src.0)
            .src_access_mask(src.1)
            .dst_stage_mask(dst.0)
            .dst_access_mask(dst.1)];
        let dependency = vk::DependencyInfo::default().memory_barriers(&barriers);
        // SAFETY: recording.
        unsafe { self.device.cmd_pipeline_barrier2(self.cmd, &dependency) };
    }

    /// Begins dynamic rendering into `color` and `depth` (cleared to 1.0), with the
    /// viewport and scissor covering the whole target.
    pub fn begin_rendering(&self, color: &ColorTarget<'_>, depth: &GpuImage) {
        let extent = color.image.extent();
        let mut color_attachment = vk::RenderingAttachmentInfo::default()
            .image_view(color.image.view())
            .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::CLEAR)
            .store_op(vk::AttachmentStoreOp::STORE)
            .clear_value(vk::ClearValue {
                color: vk::ClearColorValue {
                    float32: color.clear,
                },
            });
        if let Some(resolve) = color.resolve {
            color_attachment = color_attachment
                .resolve_mode(vk::ResolveModeFlags::AVERAGE)
                .resolve_image_view(resolve.view())
                .resolve_image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
                // The samples are not needed once averaged.
                .store_op(vk::AttachmentStoreOp::DONT_CARE);
        }
        // The depth is needed only while drawing.
        let depth_attachment = cleared_depth(depth.view(), vk::AttachmentStoreOp::DONT_CARE);
        let color_attachments = [color_attachment];
        let info = vk::RenderingInfo::default()
            .color_attachments(&color_attachments)
            .depth_attachment(&depth_attachment);
        self.begin(info, extent);
    }

    /// Ends the rendering begun by [`Recorder::begin_rendering`].
    pub fn end_rendering(&self) {
        // SAFETY: recording, inside a rendering begun by `begin_rendering`.
        unsafe { self.device.cmd_end_rendering(self.cmd) };
    }

    /// Binds a graphics pipeline.
    pub fn bind_pipeline(&self, pipeline: &GraphicsPipeline) {
        // SAFETY: recording; the pipeline is alive until the submission completes.
        unsafe {
            self.device.cmd_bind_pipeline(
                self.cmd,
                vk::PipelineBindPoint::GRAPHICS,
                pipeline.handle(),
            )
        };
    }

    /// Binds `set` as descriptor set number `index` of `layout` for graphics
    /// pipelines; it stays bound across pipelines of compatible layouts.
    pub fn bind_descriptor_set(&self, layout: &PipelineLayout, index: u32, set: DescriptorSet) {
        self.bind_set(vk::PipelineBindPoint::GRAPHICS, layout, index, set);
    }

    /// Binds a compute pipeline.
    pub fn bind_compute_pipeline(&self, pipeline: &ComputePipeline) {
        // SAFETY: recording; the pipeline is alive until the submission completes.
        unsafe {
            self.device.cmd_bind_pipeline(
                self.cmd,
                vk::PipelineBindPoint::COMPUTE,
                pipeline.handle(),
            )
        };
    }

    /// Binds `set` as descriptor set number `index` of `layout` for compute pipelines.
    pub fn bind_compute_descriptor_set(
        &self,
        layout: &PipelineLayout,
        index: u32,
        set: DescriptorSet,
    ) {
        self.bind_set(vk::PipelineBindPoint::COMPUTE, layout, index, set);
    }

    fn bind_set(
        &self,
        point: vk::PipelineBindPoint,
        layout: &PipelineLayout,
        index: u32,
        set: DescriptorSet,
    ) {
        // SAFETY: recording; layout and set are alive and compatible.
        unsafe {
            self.device.cmd_bind_descriptor_sets(
                self.cmd,
                point,
                layout.handle(),
                index,
                &[set.0],
                &[],
            )
        };
    }

    /// Runs the bound compute pipeline over `groups` workgroups (x, y, z); refused
    /// beyond the device's maxComputeWorkGroupCount.
    pub fn dispatch(&self, groups: [u32; 3]) -> Result<()> {
        if groups
            .iter()
            .zip(self.max_workgroups)
            .any(|(&g, max)| g > max)
        {
            return Err(Error::Unsupported(format!(
                "a dispatch of {groups:?} workgroups (maxComputeWorkGroupCount is {:?})",
                self.max_workgroups
            )));
        }
        // SAFETY: recording outside a rendering, with a compute pipeline bound and its
        // descriptor set and push constants set; the counts are within the limits.
        unsafe {
            self.device
                .cmd_dispatch(self.cmd, groups[0], groups[1], groups[2])
        };
        Ok(())
    }

    /// Draws `vertex_count` vertices that the vertex shader makes itself.
    pub fn draw(&self, vertex_count: u32) {
        // SAFETY: recording inside a rendering with a pipeline without vertex input bound.
        unsafe { self.device.cmd_draw(self.cmd, vertex_count, 1, 0, 0) };
    }

    /// Sets the push constants of `layout`, for the stages it gives them to, to
    /// `constants`.
    ///
    /// # Panics
    /// When `T` is larger than the layout's push-constant block: a struct and a layout
    /// out of step, a bug of the caller's (the first frame that records it shows it).
    pub fn push_constants<T: bytemuck::Pod>(&self, layout: &PipelineLayout, constants: &T) {
        let bytes = bytemuck::bytes_of(constants);
        assert!(
            bytes.len() <= layout.push_constant_size() as usize && bytes.len() % 4 == 0,
            "{} bytes of push constants for a block of {}",
            bytes.len(),
            layout.push_constant_size()
        );
        // SAFETY: recording; `bytes` fits the layout's push-constant range (checked
        // above), offset 0, for exactly the range's stages.
        unsafe {
            self.device.cmd_push_constants(
                self.cmd,
                layout.handle(),
                layout.push_stages(),
                0,
                bytes,
            )
        };
    }

    /// Draws the triangles of `geometry`.
    pub fn draw_indexed(&self, geometry: &IndexedGeometry) {
        self.draw_index_ranges(geometry, [(0, geometry.index_count)]);
    }

    /// Draws the triangles of `geometry` that `ranges` (first index, index count)
    /// take, one draw a range, binding its buffers once; a range past the end of the
    /// indices is drawn as far as they go.
    pub fn draw_index_ranges(
        &self,
        geometry: &IndexedGeometry,
        ranges: impl IntoIterator<Item = (u32, u32)>,
    ) {
        // SAFETY: recording inside a rendering with a pipeline bound; both buffers
        // are alive.
        unsafe {
            self.device
                .cmd_bind_vertex_buffers(self.cmd, 0, &[geometry.vertices.handle()], &[0]);
            self.device.cmd_bind_index_buffer(
                self.cmd,
                geometry.indices.handle(),
                0,
                vk::IndexType::UINT32,
            );
        }
        for (first, count) in ranges {
            let first = first.min(geometry.index_count);
            let count = count.min(geometry.index_count - first);
            if count == 0 {
                continue;
            }
            // SAFETY: the buffers bound above; indices `first..first + count` are
            // within the index buffer (clamped above), each naming a vertex of the
            // vertex buffer (checked by `IndexedGeometry::new`).
            unsafe {
                self.device
                    .cmd_draw_indexed(self.cmd, count, 1, first, 0, 0)
            };
        }
    }

    /// Copies `geometry`'s vertices and indices from its staging buffers into its
    /// device-local ones.
    pub fn upload_geometry(&self, geometry: &IndexedGeometry) {
        self.copy_buffer(&geometry.staged_vertices, &geometry.vertices);
        self.copy_buffer(&geometry.staged_indices, &geometry.indices);
    }

    /// Copies the whole of `src` to the start of `dst`.
    pub fn copy_buffer(&self, src: &GpuBuffer, dst: &GpuBuffer) {
        let region = [vk::BufferCopy {
            src_offset: 0,
            dst_offset: 0,
            size: src.size().min(dst.size()),
        }];
        // SAFETY: recording; both buffers are alive and large enough.
        unsafe {
            self.device
                .cmd_copy_buffer(self.cmd, src.handle(), dst.handle(), &region)
        };
    }

    /// Copies tightly packed texels from `buffer` into mip levels of `image` (in
    /// TRANSFER_DST layout): level `base + i` from byte offset `offsets[i]`.
    pub fn copy_buffer_to_image(
        &self,
        buffer: &GpuBuffer,
        image: &GpuImage,
        base: u32,
        offsets: &[u64],
    ) {
        let extent = image.extent();
        let regions: Vec<vk::BufferImageCopy> = offsets
            .iter()
            .enumerate()
            .map(|(i, &offset)| {
                let level = base + i as u32;
                vk::BufferImageCopy {
                    buffer_offset: offset,
                    buffer_row_length: 0,
                    buffer_image_height: 0,
                    image_subresource: vk::ImageSubresourceLayers {
                        aspect_mask: image.aspect(),
                        mip_level: level,
                        base_array_layer: 0,
                        layer_count: 1,
                    },
                    image_offset: vk::Offset3D { x: 0, y: 0, z: 0 },
                    image_extent: vk::Extent3D {
                        width: (extent.width >> level).max(1),
                        height: (extent.height >> level).max(1),
                        depth: 1,
                    },
                }
            })
            .collect();
        // SAFETY: recording; the image is in TRANSFER_DST_OPTIMAL (the caller's
        // barrier) and the buffer holds every level at its offset.
        unsafe {
            self.device.cmd_copy_buffer_to_image(
                self.cmd,
                buffer.handle(),
                image.handle(),
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &regions,
            )
        };
    }

    /// Makes every mip level of `image` past the first from the one before, by linear
    /// blits, and leaves the whole image as `then` (its level 0 written, and the image
    /// a copy destination: as `transition(image, ImageState::TRANSFER_DST)` and a copy
    /// leave it). The format must support linear blits (the caller checks).
    pub fn generate_mips(&self, image: &GpuImage, then: ImageState) {
        let levels = image.mip_levels();
        for level in 1..levels {
            // The level before becomes the blit's source.
            self.image_barrier_range(
                image,
                image.range(level - 1, 1),
                ImageState::TRANSFER_DST,
                ImageState::TRANSFER_SRC,
            );
            self.blit_mip(image, level);
        }
        self.image_barrier_range(
            image,
            image.range(0, levels - 1),
            ImageState::TRANSFER_SRC,
            then,
        );
        self.image_barrier_range(
            image,
            image.range(levels - 1, 1),
            ImageState::TRANSFER_DST,
            then,
        );
        image.replace_state(then);
    }

    /// Blits mip level `level - 1` (in TRANSFER_SRC layout) down into `level` (in
    /// TRANSFER_DST layout) with linear filtering: the next level of a mip chain.
    fn blit_mip(&self, image: &GpuImage, level: u32) {
        let extent = image.extent();
        let size = |l: u32| vk::Offset3D {
            x: (extent.width >> l).max(1) as i32,
            y: (extent.height >> l).max(1) as i32,
            z: 1,
        };
        let layers = |l: u32| vk::ImageSubresourceLayers {
            aspect_mask: image.aspect(),
            mip_level: l,
            base_array_layer: 0,
            layer_count: 1,
        };
        let origin = vk::Offset3D { x: 0, y: 0, z: 0 };
        let region = [vk::ImageBlit {
            src_subresource: layers(level - 1),
            src_offsets: [origin, size(level - 1)],
            dst_subresource: layers(level),
            dst_offsets: [origin, size(level)],
        }];
        // SAFETY: recording; the two levels are in the layouts named (the caller's
        // barriers), and the format supports linear blits (checked by the caller).
        unsafe {
            self.device.cmd_blit_image(
                self.cmd,
                image.handle(),
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                image.handle(),
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &region,
                vk::Filter::LINEAR,
            )
        };
    }

    /// Begins dynamic rendering into the `area` of a depth image alone (a shadow
    /// map's tile of an atlas), cleared there to 1.0, with the viewport and scissor
    /// covering the area.
    pub fn begin_depth_rendering(&self, depth: &GpuImage, area: vk::Rect2D) {
        // The depth is what the frame samples later.
        let depth_attachment = cleared_depth(depth.view(), vk::AttachmentStoreOp::STORE);
        let info = vk::RenderingInfo::default().depth_attachment(&depth_attachment);
        self.begin_area(info, area);
    }

    /// Begins `info`'s rendering over all of `extent`.
    fn begin(&self, info: vk::RenderingInfo<'_>, extent: vk::Extent2D) {
        let area = vk::Rect2D {
            offset: vk::Offset2D { x: 0, y: 0 },
            extent,
        };
        self.begin_area(info, area);
    }

    /// Begins `info`'s rendering over `area`, with the viewport and scissor covering it.
    fn begin_area(&self, info: vk::RenderingInfo<'_>, area: vk::Rect2D) {
        let info = info.render_area(area).layer_count(1);
        let viewport = vk::Viewport {
            x: area.offset.x as f32,
            y: area.offset.y as f32,
            width: area.extent.width as f32,
            height: area.extent.height as f32,
            min_depth: 0.0,
            max_depth: 1.0,
        };
        // SAFETY: recording; the attachments are in the layouts `info` names (the
        // caller's barriers put them there) and alive until the submission completes.
        unsafe {
            self.device.cmd_begin_rendering(self.cmd, &info);
            self.device.cmd_set_viewport(self.cmd, 0, &[viewport]);
            self.device.cmd_set_scissor(self.cmd, 0, &[area]);
        }
    }

    /// Copies all of `source` (in TRANSFER_SRC) over all of `target` (in TRANSFER_DST),
    /// converting between their formats (channel order, sRGB encoding) and scaling
    /// where their sizes differ: texel for texel where they are the same.
    pub fn blit(&self, source: &GpuImage, target: &GpuImage) {
        let corner = |extent: vk::Extent2D| vk::Offset3D {
            x: i32::try_from(extent.width).unwrap_or(i32::MAX),
            y: i32::try_from(extent.height).unwrap_or(i32::MAX),
            z: 1,
        };
        let layer = vk::ImageSubresourceLayers {
            aspect_mask: vk::ImageAspectFlags::COLOR,
            mip_level: 0,
            base_array_layer: 0,
            layer_count: 1,
        };
        let (from, to) = (source.extent(), target.extent());
        let region = [vk::ImageBlit {
            src_subresource: layer,
            src_offsets: [vk::Offset3D::default(), corner(from)],
            dst_subresource: layer,
            dst_offsets: [vk::Offset3D::default(), corner(to)],
        }];
        // Same size: each texel lands on its own; otherwise a smooth stretch.
        let filter = if from == to {
            vk::Filter::NEAREST
        } else {
            vk::Filter::LINEAR
        };
        // SAFETY: recording; the caller's barriers put the images in the layouts named.
        unsafe {
            self.device.cmd_blit_image(
                self.cmd,
                source.handle(),
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                target.handle(),
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &region,
                filter,
            )
        };
    }

    /// Copies `image` (in TRANSFER_SRC layout) into `buffer`, rows `row_length` texels
    /// apart.
    pub fn copy_image_to_buffer(&self, image: &GpuImage, buffer: &GpuBuffer, row_length: u32) {
        let extent = image.extent();
        let region = [vk::BufferImageCopy {
            buffer_offset: 0,
            buffer_row_length: row_length,
            buffer_image_height: 0,
            image_subresource: vk::ImageSubresourceLayers {
                aspect_mask: vk::ImageAspectFlags::COLOR,
                mip_level: 0,
                base_array_layer: 0,
                layer_count: 1,
            },
            image_offset: vk::Offset3D { x: 0, y: 0, z: 0 },
            image_extent: vk::Extent3D {
                width: extent.width,
                height: extent.height,
                depth: 1,
            },
        }];
        // SAFETY: recording; the image is in TRANSFER_SRC_OPTIMAL (the caller's
        // barrier) and the buffer holds `row_length × height` texels.
        unsafe {
            self.device.cmd_copy_image_to_buffer(
                self.cmd,
                image.handle(),
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                buffer.handle(),
                &region,
            )
        };
    }
}

/// A depth attachment cleared to 1.0 (the far plane) at the start of rendering.
fn cleared_depth(
    view: vk::ImageView,
    store: vk::AttachmentStoreOp,
) -> vk::RenderingAttachmentInfo<'static> {
    vk::RenderingAttachmentInfo::default()
        .image_view(view)
        .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
        .load_op(vk::AttachmentLoadOp::CLEAR)
        .store_op(store)
        .clear_value(vk::ClearValue {
            depth_stencil: vk::ClearDepthStencilValue {
                depth: 1.0,
                stencil: 0,
            },
        })
}
