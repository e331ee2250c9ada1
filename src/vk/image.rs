//! Images with their memory and a view.

use std::sync::Arc;

use ash::vk;
use gpu_allocator::MemoryLocation;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};

use super::VkResultExt;
use super::context::Context;
use crate::error::Result;

/// A 2D `VkImage` with one mip level, its memory and a view of it; freed on drop.
pub struct GpuImage {
    view: vk::ImageView,
    allocation: Option<Allocation>,
    image: vk::Image,
    format: vk::Format,
    extent: vk::Extent2D,
    samples: vk::SampleCountFlags,
    aspect: vk::ImageAspectFlags,
    ctx: Arc<Context>,
}

impl GpuImage {
    /// A render-target image: colour when `format` is a colour format, depth otherwise.
    pub fn attachment(
        ctx: &Arc<Context>,
        name: &str,
        format: vk::Format,
        extent: vk::Extent2D,
        samples: u32,
        usage: vk::ImageUsageFlags,
    ) -> Result<Self> {
        let aspect = if is_depth_format(format) {
            vk::ImageAspectFlags::DEPTH
        } else {
            vk::ImageAspectFlags::COLOR
        };
        let samples = vk::SampleCountFlags::from_raw(samples);
        let device = ctx.device();
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(format)
            .extent(vk::Extent3D {
                width: extent.width,
                height: extent.height,
                depth: 1,
            })
            .mip_levels(1)
            .array_layers(1)
            .samples(samples)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        // SAFETY: `info` is valid for this device; the image is destroyed in `Drop`.
        let image = unsafe { device.create_image(&info, None) }.call("vkCreateImage")?;
        // SAFETY: `image` was just created from this device.
        let requirements = unsafe { device.get_image_memory_requirements(image) };
        let allocation = ctx.allocate(&AllocationCreateDesc {
            name,
            requirements,
            location: MemoryLocation::GpuOnly,
            linear: false,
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
        let mut result = GpuImage {
            view: vk::ImageView::null(),
            allocation: None,
            image,
            format,
            extent,
            samples,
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
        unsafe { device.bind_image_memory(image, memory, offset) }.call("vkBindImageMemory")?;
        let view_info = vk::ImageViewCreateInfo::default()
            .image(image)
            .view_type(vk::ImageViewType::TYPE_2D)
            .format(format)
            .subresource_range(result.full_range());
        // SAFETY: the image is bound to memory; the view is destroyed in `Drop`.
        result.view =
            unsafe { device.create_image_view(&view_info, None) }.call("vkCreateImageView")?;
        Ok(result)
    }

    /// The subresource range covering the whole image.
    pub fn full_range(&self) -> vk::ImageSubresourceRange {
        vk::ImageSubresourceRange {
            aspect_mask: self.aspect,
            base_mip_level: 0,
            level_count: 1,
            base_array_layer: 0,
            layer_count: 1,
        }
    }

    /// Pixel format.
    pub fn format(&self) -> vk::Format {
        self.format
    }

    /// Width and height.
    pub fn extent(&self) -> vk::Extent2D {
        self.extent
    }

    /// Samples per pixel.
    pub fn samples(&self) -> vk::SampleCountFlags {
        self.samples
    }

    pub(crate) fn handle(&self) -> vk::Image {
        self.image
    }

    pub(crate) fn view(&self) -> vk::ImageView {
        self.view
    }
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
            device.destroy_image(self.image, None);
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
