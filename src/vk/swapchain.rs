//! Presentation: a window's surface, the swapchain of images the window shows, and
//! the two calls a frame meets them with — acquire an image to draw into, present
//! it once drawn. (The `window` feature; docs/tour/20-surface.md and on.)
//!
//! A swapchain belongs to one window size: when the window changes, or the window
//! system says the swapchain no longer fits (`ERROR_OUT_OF_DATE_KHR`, or a
//! suboptimal image), it is made again, the old one handed to the new as
//! `oldSwapchain` so the window system can move over without a gap.

use std::ffi::CStr;
use std::fmt;
use std::str::FromStr;
use std::sync::Arc;
use std::time::Duration;

use ash::vk;
use raw_window_handle::{HasDisplayHandle, HasWindowHandle, RawDisplayHandle};

use super::VkResultExt;
use super::commands::Semaphore;
use super::context::Context;
use super::error::{Error, Result};
use super::image::{GpuImage, ImageDesc};

/// The instance extensions presenting on `display`'s window system takes.
pub fn surface_extensions(display: RawDisplayHandle) -> Result<Vec<&'static CStr>> {
    let names = ash_window::enumerate_required_extensions(display).map_err(|_| {
        Error::NoPresentation(format!(
            "Vulkan cannot present on this window system ({display:?})"
        ))
    })?;
    // SAFETY: ash-window returns pointers to ash's `'static` extension-name constants.
    Ok(names
        .iter()
        .map(|&name| unsafe { CStr::from_ptr(name) })
        .collect())
}

/// How presented images reach the screen (`VkPresentModeKHR`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PresentMode {
    /// Each image waits for the display's vertical blank, in order: no tearing, the
    /// frame rate capped at the display's. Every device has it.
    #[default]
    Fifo,
    /// The newest image replaces a waiting one at the vertical blank: no tearing, no
    /// cap, only the latest frame shown.
    Mailbox,
    /// Shown at once, even mid-scan: no cap, may tear.
    Immediate,
}

impl PresentMode {
    /// Every mode, in the order `--present-mode` lists them.
    pub const ALL: [PresentMode; 3] = [
        PresentMode::Fifo,
        PresentMode::Mailbox,
        PresentMode::Immediate,
    ];

    /// The flag's name of the mode.
    pub fn name(self) -> &'static str {
        match self {
            PresentMode::Fifo => "fifo",
            PresentMode::Mailbox => "mailbox",
            PresentMode::Immediate => "immediate",
        }
    }

    fn to_vk(self) -> vk::PresentModeKHR {
        match self {
            PresentMode::Fifo => vk::PresentModeKHR::FIFO,
            PresentMode::Mailbox => vk::PresentModeKHR::MAILBOX,
            PresentMode::Immediate => vk::PresentModeKHR::IMMEDIATE,
        }
    }
}

impl fmt::Display for PresentMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for PresentMode {
    type Err = String;

    fn from_str(text: &str) -> std::result::Result<Self, String> {
        PresentMode::ALL
            .into_iter()
            .find(|m| m.name() == text)
            .ok_or_else(|| format!("unknown present mode `{text}`; use fifo, mailbox or immediate"))
    }
}

/// A window's `VkSurfaceKHR`. It keeps the window alive: a surface must not outlive
/// the window it draws into.
pub struct Surface {
    raw: vk::SurfaceKHR,
    loader: ash::khr::surface::Instance,
    _window: Arc<dyn std::any::Any + Send + Sync>,
    ctx: Arc<Context>,
}

impl Surface {
    /// The surface of `window`, on a context opened with [`surface_extensions`] of its
    /// display; refused where the context's queue cannot present to it.
    pub fn new<W>(ctx: &Arc<Context>, window: Arc<W>) -> Result<Self>
    where
        W: HasWindowHandle + HasDisplayHandle + Send + Sync + 'static,
    {
        let unavailable =
            |e: raw_window_handle::HandleError| Error::NoPresentation(format!("the window: {e}"));
        let display = window.display_handle().map_err(unavailable)?.as_raw();
        let handle = window.window_handle().map_err(unavailable)?.as_raw();
        let instance = ctx.instance();
        // SAFETY: the handles are of a live window, which `_window` keeps alive for as
        // long as the surface; the instance was created with the display's extensions.
        let raw = unsafe {
            ash_window::create_surface(instance.entry(), instance.raw(), display, handle, None)
        }
        .call("vkCreate*SurfaceKHR")?;
        let loader = ash::khr::surface::Instance::new(instance.entry(), instance.raw());
        let surface = Surface {
            raw,
            loader,
            _window: window,
            ctx: Arc::clone(ctx),
        };
        // SAFETY: a query on this instance's physical device and surface.
        let supported = unsafe {
            surface.loader.get_physical_device_surface_support(
                ctx.adapter().handle,
                ctx.queue_family(),
                surface.raw,
            )
        }
        .call("vkGetPhysicalDeviceSurfaceSupportKHR")?;
        if !supported {
            return Err(Error::NoPresentation(format!(
                "the graphics queue of {} cannot present to this window",
                ctx.adapter().name
            )));
        }
        Ok(surface)
    }

    fn capabilities(&self) -> Result<vk::SurfaceCapabilitiesKHR> {
        // SAFETY: a query on this instance's physical device and surface.
        unsafe {
            self.loader
                .get_physical_device_surface_capabilities(self.ctx.adapter().handle, self.raw)
        }
        .call("vkGetPhysicalDeviceSurfaceCapabilitiesKHR")
    }

    /// The present modes the window system offers for this surface.
    pub fn present_modes(&self) -> Result<Vec<PresentMode>> {
        // SAFETY: as above.
        let modes = unsafe {
            self.loader
                .get_physical_device_surface_present_modes(self.ctx.adapter().handle, self.raw)
        }
        .call("vkGetPhysicalDeviceSurfacePresentModesKHR")?;
        Ok(PresentMode::ALL
            .into_iter()
            .filter(|m| modes.contains(&m.to_vk()))
            .collect())
    }

    /// Refuses `mode` where the window system does not offer it, naming those it does.
    pub fn require_present_mode(&self, mode: PresentMode) -> Result<()> {
        let modes = self.present_modes()?;
        if modes.contains(&mode) {
            return Ok(());
        }
        let offered: Vec<&str> = modes.iter().map(|m| m.name()).collect();
        Err(Error::NoPresentation(format!(
            "the present mode {mode} is not offered here; use {}",
            offered.join(" or ")
        )))
    }

    /// The 8-bit sRGB format the swapchain's images get (what the renderer's pictures
    /// are), preferring the channel order window systems favour.
    fn format(&self) -> Result<vk::SurfaceFormatKHR> {
        // SAFETY: as above.
        let formats = unsafe {
            self.loader
                .get_physical_device_surface_formats(self.ctx.adapter().handle, self.raw)
        }
        .call("vkGetPhysicalDeviceSurfaceFormatsKHR")?;
        [vk::Format::B8G8R8A8_SRGB, vk::Format::R8G8B8A8_SRGB]
            .into_iter()
            .find_map(|wanted| {
                formats.iter().copied().find(|f| {
                    f.format == wanted && f.color_space == vk::ColorSpaceKHR::SRGB_NONLINEAR
                })
            })
            .ok_or_else(|| {
                Error::NoPresentation(format!(
                    "the window system offers no 8-bit sRGB format (it offers {:?})",
                    formats.iter().map(|f| f.format).collect::<Vec<_>>()
                ))
            })
    }
}

impl Drop for Surface {
    fn drop(&mut self) {
        // SAFETY: owned here; every swapchain made from it holds an Arc of it and is
        // gone. (A surface is an instance object: a lost device does not matter.)
        unsafe { self.loader.destroy_surface(self.raw, None) };
    }
}

/// What acquiring an image gave.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Acquired {
    /// Image `index` is the frame's to draw into once the semaphore is signalled;
    /// `suboptimal` says the swapchain should be made again after presenting it.
    Image {
        /// Which of the swapchain's images.
        index: u32,
        /// Still presentable, but no longer matching the window exactly.
        suboptimal: bool,
    },
    /// The swapchain no longer fits the window: nothing was acquired (and the
    /// semaphore will not be signalled); make it again.
    OutOfDate,
}

/// What presenting an image gave.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Presented {
    /// Shown (or queued to be), and the swapchain still fits.
    Fits,
    /// Shown, but the swapchain should be made again before the next frame.
    Stale,
}

/// A `VkSwapchainKHR` and its images, of one size, format and present mode.
pub struct Swapchain {
    // Dropped before the swapchain that owns them (`Drop` destroys the swapchain).
    images: Vec<GpuImage>,
    raw: vk::SwapchainKHR,
    loader: ash::khr::swapchain::Device,
    extent: vk::Extent2D,
    present_mode: PresentMode,
    screenshots: bool,
    /// Kept alive: a surface must outlive its swapchains.
    _surface: Arc<Surface>,
    ctx: Arc<Context>,
}

impl Swapchain {
    /// A swapchain for `surface` the size of `window_size` (or the size the window
    /// system fixes), presenting in `mode`; `None` while the window has no area
    /// (minimised). `old` is the swapchain it replaces, which must not be presented
    /// from again.
    pub fn new(
        ctx: &Arc<Context>,
        surface: &Arc<Surface>,
        window_size: vk::Extent2D,
        mode: PresentMode,
        old: Option<&Swapchain>,
    ) -> Result<Option<Self>> {
        let capabilities = surface.capabilities()?;
        // u32::MAX: the window takes the swapchain's size, which is ours to choose.
        let extent = if capabilities.current_extent.width == u32::MAX {
            vk::Extent2D {
                width: window_size.width.clamp(
                    capabilities.min_image_extent.width,
                    capabilities.max_image_extent.width,
                ),
                height: window_size.height.clamp(
                    capabilities.min_image_extent.height,
                    capabilities.max_image_extent.height,
                ),
            }
        } else {
            capabilities.current_extent
        };
        if extent.width == 0 || extent.height == 0 {
            return Ok(None);
        }
        surface.require_present_mode(mode)?;
        let format = surface.format()?;
        // Frames are copied in (a blit); screenshots copy them out where allowed.
        let supported = capabilities.supported_usage_flags;
        if !supported.contains(vk::ImageUsageFlags::TRANSFER_DST) {
            return Err(Error::NoPresentation(
                "the window's images cannot be copied into (no TRANSFER_DST usage)".into(),
            ));
        }
        let screenshots = supported.contains(vk::ImageUsageFlags::TRANSFER_SRC);
        let usage = vk::ImageUsageFlags::TRANSFER_DST
            | if screenshots {
                vk::ImageUsageFlags::TRANSFER_SRC
            } else {
                vk::ImageUsageFlags::empty()
            };
        // One more than the least, so the CPU need not wait for the display to let go
        // of an image before it can acquire the next (0: no upper limit).
        let mut count = capabilities.min_image_count + 1;
        if capabilities.max_image_count > 0 {
            count = count.min(capabilities.max_image_count);
        }
        let alpha = [
            vk::CompositeAlphaFlagsKHR::OPAQUE,
            vk::CompositeAlphaFlagsKHR::INHERIT,
            vk::CompositeAlphaFlagsKHR::PRE_MULTIPLIED,
            vk::CompositeAlphaFlagsKHR::POST_MULTIPLIED,
        ]
        .into_iter()
        .find(|&a| capabilities.supported_composite_alpha.contains(a))
        .unwrap_or(vk::CompositeAlphaFlagsKHR::OPAQUE);
        let info = vk::SwapchainCreateInfoKHR::default()
            .surface(surface.raw)
            .min_image_count(count)
            .image_format(format.format)
            .image_color_space(format.color_space)
            .image_extent(extent)
            .image_array_layers(1)
            .image_usage(usage)
            .image_sharing_mode(vk::SharingMode::EXCLUSIVE)
            .pre_transform(capabilities.current_transform)
            .composite_alpha(alpha)
            .present_mode(mode.to_vk())
            .clipped(true)
            .old_swapchain(old.map_or(vk::SwapchainKHR::null(), |o| o.raw));
        let instance = ctx.instance();
        let loader = ash::khr::swapchain::Device::new(instance.raw(), ctx.device());
        // SAFETY: the surface is alive and supported by the queue (checked when it was
        // made); `old` is a swapchain of the same surface, retired by this call.
        let raw =
            unsafe { loader.create_swapchain(&info, None) }.on(ctx, "vkCreateSwapchainKHR")?;
        let mut swapchain = Swapchain {
            images: Vec::new(),
            raw,
            loader,
            extent,
            present_mode: mode,
            screenshots,
            _surface: Arc::clone(surface),
            ctx: Arc::clone(ctx),
        };
        // SAFETY: the swapchain was just created from this device.
        let handles = unsafe { swapchain.loader.get_swapchain_images(raw) }
            .on(ctx, "vkGetSwapchainImagesKHR")?;
        let desc = ImageDesc {
            format: format.format,
            extent,
            mip_levels: 1,
            samples: 1,
            usage,
        };
        for handle in handles {
            swapchain
                .images
                .push(GpuImage::presentable(ctx, handle, desc));
        }
        Ok(Some(swapchain))
    }

    /// The images' size.
    pub fn extent(&self) -> vk::Extent2D {
        self.extent
    }

    /// The images' format.
    pub fn format(&self) -> vk::Format {
        self.images
            .first()
            .map_or(vk::Format::UNDEFINED, GpuImage::format)
    }

    /// How presented images reach the screen.
    pub fn present_mode(&self) -> PresentMode {
        self.present_mode
    }

    /// Whether the images can be copied out (for a screenshot of what was presented).
    pub fn allows_screenshots(&self) -> bool {
        self.screenshots
    }

    /// How many images the swapchain has.
    pub fn image_count(&self) -> usize {
        self.images.len()
    }

    /// Image `index`, as [`Swapchain::acquire`] gave it.
    pub fn image(&self, index: u32) -> Result<&GpuImage> {
        self.images.get(index as usize).ok_or(Error::Internal(
            "the swapchain gave an image index it does not have",
        ))
    }

    /// The next image to draw into; `signal` is signalled once the window system has
    /// let go of it. Waits at most `timeout` for one to be free.
    pub fn acquire(&self, signal: &Semaphore, timeout: Duration) -> Result<Acquired> {
        let nanos = u64::try_from(timeout.as_nanos()).unwrap_or(u64::MAX);
        // SAFETY: the semaphore has no pending operation (its owner waited for the
        // submission that last waited on it).
        let acquired = unsafe {
            self.loader
                .acquire_next_image(self.raw, nanos, signal.raw(), vk::Fence::null())
        };
        match acquired {
            Ok((index, suboptimal)) => {
                self.image(index)?
                    .replace_state(super::ImageState::ACQUIRED);
                Ok(Acquired::Image { index, suboptimal })
            }
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => Ok(Acquired::OutOfDate),
            Err(vk::Result::TIMEOUT | vk::Result::NOT_READY) => Err(Error::Timeout(timeout)),
            Err(result) => Err(result).on(&self.ctx, "vkAcquireNextImageKHR"),
        }
    }

    /// Queues image `index` to be shown once `wait` is signalled (by the submission
    /// that drew it).
    pub fn present(&self, index: u32, wait: &Semaphore) -> Result<Presented> {
        let swapchains = [self.raw];
        let indices = [index];
        let waits = [wait.raw()];
        let info = vk::PresentInfoKHR::default()
            .wait_semaphores(&waits)
            .swapchains(&swapchains)
            .image_indices(&indices);
        let queue = self.ctx.queue();
        // SAFETY: the image was acquired and a submission that signals `wait` was
        // queued; the queue is locked.
        match unsafe { self.loader.queue_present(*queue, &info) } {
            Ok(false) => Ok(Presented::Fits),
            Ok(true) | Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => Ok(Presented::Stale),
            Err(result) => Err(result).on(&self.ctx, "vkQueuePresentKHR"),
        }
    }
}

impl Drop for Swapchain {
    fn drop(&mut self) {
        // The wrappers first (they destroy nothing), then the swapchain that owns the
        // images.
        self.images.clear();
        // SAFETY: owned here; its owner waited for the device to be idle, so no
        // submission or presentation uses its images.
        if self.ctx.device_to_destroy_with().is_some() {
            unsafe { self.loader.destroy_swapchain(self.raw, None) };
        }
    }
}
