//! Images with their memory and views: render targets, textures with mip chains, and
//! depth images (the shadow-map atlas).

use std::sync::{Arc, Mutex};

use ash::vk;
use gpu_allocator::MemoryLocation;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};

use super::VkResultExt;
use super::context::Context;
use super::error::{Error, Result};

/// What to create.
#[derive(Debug, Clone, Copy)]
pub struct ImageDesc {
    /// Pixel format.
    pub format: vk::Format,
    /// Width and height of level 0.
    pub extent: vk::Extent2D,
    /// Mip levels (1 for none).
    pub mip_levels: u32,
    /// Samples per pixel (1 unless multisampled).
    pub samples: u32,
    /// How the image will be used.
    pub usage: vk::ImageUsageFlags,
}

/// A 2D `VkImage` (possibly with mips), its memory and a view of all of it; freed on
/// drop.
pub struct GpuImage {
    /// The state the commands recorded so far leave it in (see
    /// [`Recorder::transition`](super::Recorder::transition)).
    state: Mutex<ImageState>,
    view: vk::ImageView,
    allocation: Option<Allocation>,
    image: vk::Image,
    /// False for a swapchain's image, which the swapchain destroys.
    owned: bool,
    /// Where a linear image in host-visible memory keeps its texels (see
    /// [`GpuImage::host_readable`]); `None` for an optimally tiled one.
    host_layout: Option<vk::SubresourceLayout>,
    desc: ImageDesc,
    aspect: vk::ImageAspectFlags,
    ctx: Arc<Context>,
}

impl GpuImage {
    /// Creates the image `desc` describes, in device-local memory.
    pub fn new(ctx: &Arc<Context>, name: &str, desc: ImageDesc) -> Result<Self> {
        Self::create(ctx, name, desc, vk::ImageTiling::OPTIMAL)
    }

    /// A single-sample, single-level colour image with linear tiling in host-visible
    /// memory, which the host can read once commands have left it in
    /// [`ImageState::HOST_READ`] ([`GpuImage::host_bytes`]): a picture drawn where it is
    /// read, with no copy. Only for a device and format
    /// [`Context::host_readable_attachment`] allows.
    pub fn host_readable(
        ctx: &Arc<Context>,
        name: &str,
        format: vk::Format,
        extent: vk::Extent2D,
        usage: vk::ImageUsageFlags,
    ) -> Result<Self> {
        let desc = ImageDesc {
            format,
            extent,
            mip_levels: 1,
            samples: 1,
            usage,
        };
        Self::create(ctx, name, desc, vk::ImageTiling::LINEAR)
    }

    fn create(
        ctx: &Arc<Context>,
        name: &str,
        desc: ImageDesc,
        tiling: vk::ImageTiling,
    ) -> Result<Self> {
        let linear = tiling == vk::ImageTiling::LINEAR;
        let aspect = if is_depth_format(desc.format) {
            vk::ImageAspectFlags::DEPTH
        } else {
            vk::ImageAspectFlags::COLOR
        };
        let device = ctx.device();
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(desc.format)
            .extent(vk::Extent3D {
                width: desc.extent.width,
                height: desc.extent.height,
                depth: 1,
            })
            .mip_levels(desc.mip_levels)
            .array_layers(1)
            .samples(vk::SampleCountFlags::from_raw(desc.samples))
            .tiling(tiling)
            .usage(desc.usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        // SAFETY: `info` is valid for this device; the image is destroyed in `Drop`.
        let image = unsafe { device.create_image(&info, None) }.on(ctx, "vkCreateImage")?;
        // SAFETY: `image` was just created from this device.
        let requirements = unsafe { device.get_image_memory_requirements(image) };
        let allocation = ctx.allocate(&AllocationCreateDesc {
            name,
            requirements,
            location: if linear {
                MemoryLocation::GpuToCpu
            } else {
                MemoryLocation::GpuOnly
            },
            linear,
            allocation_scheme: AllocationScheme::GpuAllocatorManaged,
        });
        let allocation = match allocation {
            Ok(a) => a,
            Err(e) => {
                // SAFETY: the image is unused and owned here.
                unsafe { device.destroy_image(image, None) };
                return Err(e);
            }
        };
        let host_layout = linear.then(|| {
            let subresource = vk::ImageSubresource {
                aspect_mask: aspect,
                mip_level: 0,
                array_layer: 0,
            };
            // SAFETY: `image` is a live linear image of this device with that subresource.
            unsafe { device.get_image_subresource_layout(image, subresource) }
        });
        let mut result = GpuImage {
            state: Mutex::new(ImageState::UNDEFINED),
            view: vk::ImageView::null(),
            allocation: None,
            image,
            owned: true,
            host_layout,
            desc,
            aspect,
            ctx: Arc::clone(ctx),
        };
        // SAFETY: the memory is bound to the image below and freed only after the
        // image is destroyed (see `Drop`).
        let memory = unsafe { allocation.memory() };
        let offset = allocation.offset();
        // From here on `result` owns image and memory: an early return frees both.
        result.allocation = Some(allocation);
        // SAFETY: the allocation satisfies the image's requirements and is unbound.
        unsafe { device.bind_image_memory(image, memory, offset) }.on(ctx, "vkBindImageMemory")?;
        result.view = create_view(ctx, image, desc.format, result.full_range())?;
        Ok(result)
    }

    /// One of a swapchain's images, which the swapchain owns (with its memory), for
    /// copies in and out only: it has no view, and nothing is destroyed with this. The
    /// swapchain must outlive it.
    #[cfg_attr(not(feature = "window"), allow(dead_code))]
    pub(crate) fn presentable(ctx: &Arc<Context>, image: vk::Image, desc: ImageDesc) -> Self {
        GpuImage {
            state: Mutex::new(ImageState::UNDEFINED),
            view: vk::ImageView::null(),
            allocation: None,
            image,
            owned: false,
            host_layout: None,
            desc,
            aspect: vk::ImageAspectFlags::COLOR,
            ctx: Arc::clone(ctx),
        }
    }

    /// A render-target image: colour when `format` is a colour format, depth otherwise.
    pub fn attachment(
        ctx: &Arc<Context>,
        name: &str,
        format: vk::Format,
        extent: vk::Extent2D,
        samples: u32,
        usage: vk::ImageUsageFlags,
    ) -> Result<Self> {
        Self::new(
            ctx,
            name,
            ImageDesc {
                format,
                extent,
                mip_levels: 1,
                samples,
                usage,
            },
        )
    }

    /// The texels of a [`GpuImage::host_readable`] image, from its first row's start,
    /// and the bytes from one row's start to the next: what the commands submitted
    /// before left there, once they have completed with the image in
    /// [`ImageState::HOST_READ`] (host-visible memory from gpu-allocator is coherent, so
    /// nothing needs invalidating).
    pub fn host_bytes(&self) -> Result<(&[u8], usize)> {
        let not_host = || Error::Internal("reading an image that is not in host memory");
        let layout = self.host_layout.ok_or_else(not_host)?;
        let mapped = self
            .allocation
            .as_ref()
            .and_then(|a| a.mapped_slice())
            .ok_or_else(not_host)?;
        let (offset, size) = (layout.offset as usize, layout.size as usize);
        let bytes = offset
            .checked_add(size)
            .and_then(|end| mapped.get(offset..end))
            .ok_or(Error::Internal("an image's layout lies outside its memory"))?;
        Ok((bytes, layout.row_pitch as usize))
    }

    /// The bytes a [`GpuImage::host_readable`] image's texels take in its memory,
    /// padding included (0 for an optimally tiled one).
    pub fn host_size(&self) -> u64 {
        self.host_layout.map_or(0, |layout| layout.size)
    }

    /// The subresource range covering the whole image.
    pub fn full_range(&self) -> vk::ImageSubresourceRange {
        self.range(0, self.desc.mip_levels)
    }

    /// The mip levels `base..base + count`.
    pub fn range(&self, base: u32, count: u32) -> vk::ImageSubresourceRange {
        vk::ImageSubresourceRange {
            aspect_mask: self.aspect,
            base_mip_level: base,
            level_count: count,
            base_array_layer: 0,
            layer_count: 1,
        }
    }

    /// Pixel format.
    pub fn format(&self) -> vk::Format {
        self.desc.format
    }

    /// Width and height of level 0.
    pub fn extent(&self) -> vk::Extent2D {
        self.desc.extent
    }

    /// Mip levels.
    pub fn mip_levels(&self) -> u32 {
        self.desc.mip_levels
    }

    /// Samples per pixel.
    pub fn samples(&self) -> vk::SampleCountFlags {
        vk::SampleCountFlags::from_raw(self.desc.samples)
    }

    pub(crate) fn handle(&self) -> vk::Image {
        self.image
    }

    pub(crate) fn view(&self) -> vk::ImageView {
        self.view
    }

    pub(crate) fn aspect(&self) -> vk::ImageAspectFlags {
        self.aspect
    }

    /// The state recorded commands leave the image in.
    pub fn state(&self) -> ImageState {
        *self
            .state
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    /// Sets the tracked state to `to` and returns the one before.
    pub(crate) fn replace_state(&self, to: ImageState) -> ImageState {
        let mut state = self
            .state
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        std::mem::replace(&mut state, to)
    }
}

fn create_view(
    ctx: &Context,
    image: vk::Image,
    format: vk::Format,
    range: vk::ImageSubresourceRange,
) -> Result<vk::ImageView> {
    let info = vk::ImageViewCreateInfo::default()
        .image(image)
        .view_type(vk::ImageViewType::TYPE_2D)
        .format(format)
        .subresource_range(range);
    // SAFETY: the image is alive and bound to memory; the caller destroys the view
    // before the image.
    unsafe { ctx.device().create_image_view(&info, None) }.on(ctx, "vkCreateImageView")
}

impl Drop for GpuImage {
    fn drop(&mut self) {
        let Some(device) = self.ctx.device_to_destroy_with() else {
            return;
        };
        // The image is bound to the memory, so it goes first: gpu-allocator may hand the
        // memory out again the moment it is freed. SAFETY: view and image are owned
        // here and no pending submission uses them; a null view is a no-op.
        unsafe {
            device.destroy_image_view(self.view, None);
            if self.owned {
                device.destroy_image(self.image, None);
            }
        }
        if let Some(allocation) = self.allocation.take() {
            self.ctx.free(allocation);
        }
    }
}

/// True for depth (and depth-stencil) formats.
pub fn is_depth_format(format: vk::Format) -> bool {
    matches!(
        format,
        vk::Format::D16_UNORM
            | vk::Format::D32_SFLOAT
            | vk::Format::D24_UNORM_S8_UINT
            | vk::Format::D32_SFLOAT_S8_UINT
            | vk::Format::X8_D24_UNORM_PACK32
    )
}

/// Where an image is in its life: layout, and the stages and accesses that touch it
/// there. A barrier goes from one state to the next.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ImageState {
    /// The image layout.
    pub layout: vk::ImageLayout,
    /// The pipeline stages that use the image in this state.
    pub stages: vk::PipelineStageFlags2,
    /// The memory accesses those stages make.
    pub access: vk::AccessFlags2,
}

impl ImageState {
    /// Contents discarded after `previous` use: the layout becomes undefined once
    /// the stages of that use are done (an image reused frame after frame).
    pub const fn discarding(previous: ImageState) -> Self {
        ImageState {
            layout: vk::ImageLayout::UNDEFINED,
            ..previous
        }
    }

    /// Contents undefined: before first use.
    pub const UNDEFINED: Self = ImageState {
        layout: vk::ImageLayout::UNDEFINED,
        stages: vk::PipelineStageFlags2::TOP_OF_PIPE,
        access: vk::AccessFlags2::NONE,
    };
    /// Written as a colour attachment (also as a resolve target).
    pub const COLOR_ATTACHMENT: Self = ImageState {
        layout: vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
        stages: vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT,
        access: vk::AccessFlags2::from_raw(
            vk::AccessFlags2::COLOR_ATTACHMENT_WRITE.as_raw()
                | vk::AccessFlags2::COLOR_ATTACHMENT_READ.as_raw(),
        ),
    };
    /// Tested and written as a depth attachment.
    pub const DEPTH_ATTACHMENT: Self = ImageState {
        layout: vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL,
        stages: vk::PipelineStageFlags2::from_raw(
            vk::PipelineStageFlags2::EARLY_FRAGMENT_TESTS.as_raw()
                | vk::PipelineStageFlags2::LATE_FRAGMENT_TESTS.as_raw(),
        ),
        access: vk::AccessFlags2::from_raw(
            vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_READ.as_raw()
                | vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_WRITE.as_raw(),
        ),
    };
    /// Read by a copy or a blit.
    pub const TRANSFER_SRC: Self = ImageState {
        layout: vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
        stages: vk::PipelineStageFlags2::from_raw(
            vk::PipelineStageFlags2::COPY.as_raw() | vk::PipelineStageFlags2::BLIT.as_raw(),
        ),
        access: vk::AccessFlags2::TRANSFER_READ,
    };
    /// Written by a copy or a blit.
    pub const TRANSFER_DST: Self = ImageState {
        layout: vk::ImageLayout::TRANSFER_DST_OPTIMAL,
        stages: vk::PipelineStageFlags2::from_raw(
            vk::PipelineStageFlags2::COPY.as_raw() | vk::PipelineStageFlags2::BLIT.as_raw(),
        ),
        access: vk::AccessFlags2::TRANSFER_WRITE,
    };
    /// A swapchain image just acquired: its contents are of no use, and nothing may
    /// touch it before the acquire semaphore, waited for at the transfer stages (where
    /// a frame is copied in), is signalled.
    pub const ACQUIRED: Self = ImageState {
        layout: vk::ImageLayout::UNDEFINED,
        stages: vk::PipelineStageFlags2::ALL_TRANSFER,
        access: vk::AccessFlags2::NONE,
    };
    /// Handed to the presentation engine, which the semaphore signalled after the last
    /// write orders itself after (no stage of this queue touches it any more).
    pub const PRESENT: Self = ImageState {
        layout: vk::ImageLayout::PRESENT_SRC_KHR,
        stages: vk::PipelineStageFlags2::NONE,
        access: vk::AccessFlags2::NONE,
    };
    /// Read by the host once the submission has completed (a linear image in host
    /// memory, [`GpuImage::host_readable`]).
    pub const HOST_READ: Self = ImageState {
        layout: vk::ImageLayout::GENERAL,
        stages: vk::PipelineStageFlags2::HOST,
        access: vk::AccessFlags2::HOST_READ,
    };
    /// Sampled by vertex and fragment shaders (textures, shadow maps).
    pub const SHADER_READ: Self = ImageState {
        layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
        stages: vk::PipelineStageFlags2::from_raw(
            vk::PipelineStageFlags2::VERTEX_SHADER.as_raw()
                | vk::PipelineStageFlags2::FRAGMENT_SHADER.as_raw(),
        ),
        access: vk::AccessFlags2::SHADER_SAMPLED_READ,
    };
}
