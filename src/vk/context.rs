//! The logical device, its graphics queue and the device-memory allocator: what every
//! other wrapper holds an `Arc` of.

use std::mem::ManuallyDrop;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};

use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, Allocator, AllocatorCreateDesc};
use gpu_allocator::{AllocationSizes, AllocatorDebugSettings};

use super::VkResultExt;
use super::adapter::{self, AdapterInfo, DeviceSelector};
use super::debug::ValidationLog;
use super::error::{Error, Result};
use super::instance::{Instance, Validation};

/// How to create a [`Context`].
#[derive(Debug, Clone, Default)]
pub struct ContextOptions {
    /// Which device to use.
    pub device: DeviceSelector,
    /// Whether to run under the validation layer.
    pub validation: Validation,
    /// The instance extensions presenting to a window takes (`VK_KHR_surface` and
    /// the window system's, as [`super::swapchain::surface_extensions`] lists them):
    /// when given, the device is opened with `VK_KHR_swapchain` too. Empty for
    /// offscreen work.
    pub surface_extensions: Vec<&'static std::ffi::CStr>,
}

/// A snapshot of the device memory gpu-allocator manages for one device: what a long
/// run watches to see that nothing is left behind frame after frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct DeviceMemoryStats {
    /// Allocations alive (buffers and images with memory bound).
    pub allocations: usize,
    /// Bytes those allocations take.
    pub allocated_bytes: u64,
    /// Bytes of device memory the allocator holds in its blocks, used or not.
    pub reserved_bytes: u64,
    /// `vkAllocateMemory` blocks the allocator holds.
    pub blocks: usize,
}

/// A Vulkan device ready to render: instance, device, graphics queue and allocator.
///
/// Resources hold an `Arc<Context>`, so the context outlives everything made from it.
/// Fields drop in the reverse order of their creation: the allocator (after every
/// allocation was freed by its owner) before the device, the device before the instance.
///
/// When the GPU stops answering (a submission times out, or the device is lost),
/// the context is marked lost and from then on nothing made from it is destroyed:
/// the GPU might still be using it, and leaking until the process exits is the only
/// safe choice.
pub struct Context {
    allocator: ManuallyDrop<Mutex<Allocator>>,
    queue: Mutex<vk::Queue>,
    queue_family: u32,
    lost: AtomicBool,
    /// The fence of the submission that timed out, if one did.
    stalled: Mutex<Option<vk::Fence>>,
    device: ash::Device,
    adapter: AdapterInfo,
    instance: ManuallyDrop<Instance>,
}

impl Context {
    /// Creates an instance, picks a device as `options` says and opens it.
    pub fn new(options: &ContextOptions) -> Result<Arc<Self>> {
        let instance = Instance::new(options.validation, &options.surface_extensions)?;
        let adapters = adapter::enumerate(&instance)?;
        let adapter = adapter::choose(&adapters, &options.device)?.clone();
        let queue_family = adapter.graphics_queue_family.ok_or_else(|| {
            Error::NoSuitableDevice(format!("{} has no graphics queue", adapter.name))
        })?;

        let priorities = [1.0f32];
        let queue_info = [vk::DeviceQueueCreateInfo::default()
            .queue_family_index(queue_family)
            .queue_priorities(&priorities)];
        // maintenance4 is required of every Vulkan 1.3 device; it is enabled because
        // glslang's SPIR-V 1.6 gives compute shaders their workgroup size as LocalSizeId.
        let mut features13 = vk::PhysicalDeviceVulkan13Features::default()
            .dynamic_rendering(true)
            .synchronization2(true)
            .maintenance4(true);
        let optional = adapter.features;
        let features = vk::PhysicalDeviceFeatures::default()
            .sampler_anisotropy(optional.sampler_anisotropy)
            .fill_mode_non_solid(optional.fill_mode_non_solid)
            .pipeline_statistics_query(optional.pipeline_statistics_query);
        let presents = !options.surface_extensions.is_empty();
        if presents
            && !adapter::has_device_extension(&instance, &adapter, ash::khr::swapchain::NAME)
        {
            return Err(Error::NoPresentation(format!(
                "{} has no VK_KHR_swapchain",
                adapter.name
            )));
        }
        let device_extensions = if presents {
            vec![ash::khr::swapchain::NAME.as_ptr()]
        } else {
            Vec::new()
        };
        let create_info = vk::DeviceCreateInfo::default()
            .queue_create_infos(&queue_info)
            .enabled_extension_names(&device_extensions)
            .enabled_features(&features)
            .push_next(&mut features13);
        // SAFETY: the physical device belongs to this instance; every pointer in
        // `create_info` refers to locals alive for the call; the features enabled were
        // checked as supported by `adapter::describe`.
        let device = unsafe {
            instance
                .raw()
                .create_device(adapter.handle, &create_info, None)
        }
        .call("vkCreateDevice")?;
        // SAFETY: queue 0 of this family was requested above.
        let queue = unsafe { device.get_device_queue(queue_family, 0) };

        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: instance.raw().clone(),
            device: device.clone(),
            physical_device: adapter.handle,
            // Logs any allocation still alive when the allocator drops.
            debug_settings: AllocatorDebugSettings::default(),
            buffer_device_address: false,
            allocation_sizes: AllocationSizes::default(),
        });
        let allocator = match allocator {
            Ok(allocator) => allocator,
            Err(e) => {
                // SAFETY: nothing was created from the device yet.
                unsafe { device.destroy_device(None) };
                return Err(Error::AllocatorSetup(e));
            }
        };
        log::info!(
            "using {} ({}, {} {})",
            adapter.name,
            adapter.kind,
            adapter.driver_name,
            adapter.driver_info
        );
        Ok(Arc::new(Context {
            allocator: ManuallyDrop::new(Mutex::new(allocator)),
            queue: Mutex::new(queue),
            queue_family,
            lost: AtomicBool::new(false),
            stalled: Mutex::new(None),
            device,
            adapter,
            instance: ManuallyDrop::new(instance),
        }))
    }

    /// The device in use.
    pub fn adapter(&self) -> &AdapterInfo {
        &self.adapter
    }

    /// Whether the validation layer is active.
    pub fn validation_enabled(&self) -> bool {
        self.instance.validation_enabled()
    }

    /// What the validation layer has reported on this context's instance.
    pub fn validation_log(&self) -> Arc<ValidationLog> {
        self.instance.validation_log()
    }

    /// Whether samplers may filter anisotropically.
    pub fn anisotropy_enabled(&self) -> bool {
        self.adapter.features.sampler_anisotropy
    }

    /// Whether the format's optimally tiled images support all of `features`.
    pub fn format_supports(&self, format: vk::Format, features: vk::FormatFeatureFlags) -> bool {
        self.format_properties(format)
            .optimal_tiling_features
            .contains(features)
    }

    /// What the device can do with `format`, by tiling.
    fn format_properties(&self, format: vk::Format) -> vk::FormatProperties {
        // SAFETY: a query on this instance's physical device.
        unsafe {
            self.instance
                .raw()
                .get_physical_device_format_properties(self.adapter.handle, format)
        }
    }

    /// The limits of a 2D image of `format` with `tiling` and `usage`; `None` where the
    /// device has no such image.
    fn image_format_properties(
        &self,
        format: vk::Format,
        tiling: vk::ImageTiling,
        usage: vk::ImageUsageFlags,
    ) -> Option<vk::ImageFormatProperties> {
        // SAFETY: a query on this instance's physical device.
        let properties = unsafe {
            self.instance
                .raw()
                .get_physical_device_image_format_properties(
                    self.adapter.handle,
                    format,
                    vk::ImageType::TYPE_2D,
                    tiling,
                    usage,
                    vk::ImageCreateFlags::empty(),
                )
        };
        properties.ok()
    }

    /// Whether a picture of `format` and `extent` is best drawn straight into host
    /// memory ([`GpuImage::host_readable`](super::GpuImage::host_readable)) with `usage`
    /// (colour attachment and more): on a device whose memory is the host's own (a CPU
    /// rasterizer such as lavapipe), where copying a finished picture into a readback
    /// buffer is a memcpy on the one thread that runs the queue, and where linear
    /// images take the format as a colour attachment, blended into, at that size. A GPU
    /// draws into its own tiled memory faster than into linear host memory, so it never
    /// does.
    pub fn host_readable_attachment(
        &self,
        format: vk::Format,
        extent: vk::Extent2D,
        usage: vk::ImageUsageFlags,
    ) -> bool {
        if self.adapter.kind != super::adapter::DeviceKind::Cpu {
            return false;
        }
        // Drawn into with blending too (transparent meshes, without MSAA).
        let attachment = self
            .format_properties(format)
            .linear_tiling_features
            .contains(
                vk::FormatFeatureFlags::COLOR_ATTACHMENT
                    | vk::FormatFeatureFlags::COLOR_ATTACHMENT_BLEND,
            );
        let properties = self.image_format_properties(format, vk::ImageTiling::LINEAR, usage);
        attachment
            && properties.is_some_and(|p| {
                p.max_extent.width >= extent.width && p.max_extent.height >= extent.height
            })
    }

    /// The sample counts an optimally tiled 2D image of `format` with `usage` supports
    /// as a framebuffer attachment (empty when the format is unsupported).
    pub fn sample_counts(
        &self,
        format: vk::Format,
        usage: vk::ImageUsageFlags,
    ) -> vk::SampleCountFlags {
        let properties = self.image_format_properties(format, vk::ImageTiling::OPTIMAL, usage);
        let limits = &self.adapter.limits;
        let framebuffer = if usage.contains(vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT) {
            limits.depth_sample_counts
        } else {
            limits.color_sample_counts
        };
        properties
            .map(|p| p.sample_counts & framebuffer)
            .unwrap_or_default()
    }

    /// How many device-memory allocations are alive: zero once every resource is gone.
    pub fn live_allocations(&self) -> usize {
        self.device_memory().allocations
    }

    /// What the allocator holds now (see [`DeviceMemoryStats`]).
    pub fn device_memory(&self) -> DeviceMemoryStats {
        // The report lists every allocation by name; only its totals are kept, so a
        // snapshot is a few integers however long a run samples.
        let report = self.lock_allocator().generate_report();
        DeviceMemoryStats {
            allocations: report.allocations.len(),
            allocated_bytes: report.total_allocated_bytes,
            reserved_bytes: report.total_capacity_bytes,
            blocks: report.blocks.len(),
        }
    }

    pub(crate) fn device(&self) -> &ash::Device {
        &self.device
    }

    /// The instance the device was opened on.
    #[cfg_attr(not(feature = "window"), allow(dead_code))]
    pub(crate) fn instance(&self) -> &Instance {
        &self.instance
    }

    /// The device for destroying objects, or `None` once the context is lost, when
    /// objects must be leaked instead.
    pub(crate) fn device_to_destroy_with(&self) -> Option<&ash::Device> {
        (!self.is_lost()).then_some(&self.device)
    }

    /// True once the GPU has stopped answering; see [`Context`].
    pub fn is_lost(&self) -> bool {
        self.lost.load(Ordering::SeqCst)
    }

    /// Records that the submission of `fence` did not finish in time: the context is
    /// lost, and when it is dropped it gives the submission a last chance to finish.
    pub(crate) fn mark_stalled(&self, fence: vk::Fence) {
        if let Ok(mut stalled) = self.stalled.lock() {
            *stalled = Some(fence);
        }
        self.mark_lost();
    }

    /// Records that the GPU stopped answering: nothing will be destroyed any more.
    pub(crate) fn mark_lost(&self) {
        if !self.lost.swap(true, Ordering::SeqCst) {
            log::warn!("the GPU stopped answering; its objects are leaked until the process exits");
        }
    }

    pub(crate) fn queue_family(&self) -> u32 {
        self.queue_family
    }

    /// The graphics queue, locked: Vulkan requires submissions to a queue to be
    /// externally synchronised.
    pub(crate) fn queue(&self) -> MutexGuard<'_, vk::Queue> {
        self.queue
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    pub(crate) fn allocate(&self, desc: &AllocationCreateDesc<'_>) -> Result<Allocation> {
        self.lock_allocator()
            .allocate(desc)
            .map_err(|reason| Error::Allocation {
                what: desc.name.to_owned(),
                bytes: desc.requirements.size,
                reason,
            })
    }

    pub(crate) fn free(&self, allocation: Allocation) {
        if self.is_lost() {
            return;
        }
        if let Err(e) = self.lock_allocator().free(allocation) {
            log::error!("freeing device memory failed: {e}");
        }
    }

    fn lock_allocator(&self) -> MutexGuard<'_, Allocator> {
        // A panic while the lock was held cannot leave the allocator half-updated in a
        // way that matters more than refusing to free memory would.
        self.allocator
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    /// Waits until the device has finished all work.
    pub fn wait_idle(&self) -> Result<()> {
        let _queue = self.queue();
        // SAFETY: the device is valid; holding the queue lock keeps submissions out.
        unsafe { self.device.device_wait_idle() }.on(self, "vkDeviceWaitIdle")
    }
}

/// How long a dropped context waits for a submission that timed out.
const STALL_GRACE_NANOS: u64 = 10_000_000_000;

impl Drop for Context {
    fn drop(&mut self) {
        if self.is_lost() {
            // Leave no work running when the process goes on to exit: a driver torn
            // down under a running submission (llvmpipe's worker threads) can crash.
            if let Some(fence) = self.stalled.lock().ok().and_then(|mut f| f.take()) {
                // SAFETY: the fence is alive (leaked with the lost context's objects).
                let waited = unsafe {
                    self.device
                        .wait_for_fences(&[fence], true, STALL_GRACE_NANOS)
                };
                if waited.is_err() {
                    log::warn!(
                        "the stalled submission did not finish in {} s either",
                        STALL_GRACE_NANOS / 1_000_000_000
                    );
                }
            }
            return;
        }
        if let Err(e) = self.wait_idle() {
            log::error!("{e}");
        }
        // SAFETY: every resource holds an Arc of this context, so all of them are gone
        // and their memory is back in the allocator; it is dropped before the device it
        // frees its blocks with. The device has no child objects left, and the instance
        // none once the device is gone.
        unsafe {
            ManuallyDrop::drop(&mut self.allocator);
            self.device.destroy_device(None);
            ManuallyDrop::drop(&mut self.instance);
        }
    }
}
