//! What the Vulkan layer can fail with: no loader or device, a call that failed, a lost
//! or hung device, memory. Everything above turns it into the library's
//! [`crate::Error`].

use std::time::Duration;

use ash::vk;

macro_rules! install {
    () => {
        "install Mesa's CPU Vulkan driver (lavapipe) and the loader: \
         `sudo apt-get install mesa-vulkan-drivers libvulkan1` on Debian or Ubuntu"
    };
}

/// What to install when no Vulkan driver is found.
pub const INSTALL: &str = install!();

/// [`INSTALL`], and where else to look.
pub const INSTALL_HINT: &str = concat!(
    install!(),
    "; check VK_DRIVER_FILES / VK_ICD_FILENAMES if they are set"
);

/// Every error of the Vulkan layer.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// `libvulkan.so.1` could not be loaded.
    #[error("the Vulkan loader could not be loaded ({0}); {INSTALL_HINT}")]
    NoVulkanLoader(String),

    /// The loader found no driver, or no device a driver offers.
    #[error("no Vulkan driver or device was found; {INSTALL_HINT}")]
    NoVulkanDevice,

    /// A driver manifest the environment names is unusable (what the loader's own
    /// error would hide).
    #[error("Vulkan cannot start: {0}; unset it to use the drivers installed, or {INSTALL}")]
    DriverManifest(String),

    /// No device offers what the renderer needs.
    #[error("no Vulkan device is suitable: {0}")]
    NoSuitableDevice(String),

    /// `--device` matched nothing.
    #[error("no Vulkan device matches `{0}`; `shadelab info` lists the devices")]
    DeviceNotFound(String),

    /// `--device` matched a device that cannot run the renderer.
    #[error("device `{name}` cannot be used: {reason}")]
    DeviceUnsuitable {
        /// The device's name.
        name: String,
        /// What it lacks.
        reason: String,
    },

    /// The validation layer was required but is not installed.
    #[error(
        "VK_LAYER_KHRONOS_validation is not installed; \
         `sudo apt-get install vulkan-validationlayers`"
    )]
    ValidationLayerMissing,

    /// gpu-allocator could not start on the device.
    #[error("the device memory allocator could not start: {0}")]
    AllocatorSetup(gpu_allocator::AllocationError),

    /// A Vulkan call failed.
    #[error("{call} failed: {result}")]
    Call {
        /// The Vulkan entry point, e.g. `vkCreateDevice`.
        call: &'static str,
        /// What it returned.
        result: vk::Result,
    },

    /// Device memory could not be allocated: for what, how much, and why.
    #[error("the device has no memory for the {what} ({}): {reason}", crate::memory::human(*bytes))]
    Allocation {
        /// What the memory was for (`readback`, `texture staging`).
        what: String,
        /// How much was asked for.
        bytes: u64,
        /// What gpu-allocator reported.
        reason: gpu_allocator::AllocationError,
    },

    /// A window cannot be presented to: the driver, the device or the window system
    /// lacks what it takes.
    #[error("cannot show a window: {0}")]
    NoPresentation(String),

    /// The device lacks a feature the request needs.
    #[error("the device does not support {0}")]
    Unsupported(String),

    /// The device stopped answering during an earlier frame.
    #[error("the GPU stopped answering during an earlier frame; create a new renderer")]
    DeviceLost,

    /// The GPU did not finish a submission in time.
    #[error("the GPU did not finish within {0:?} (a hung or overloaded device)")]
    Timeout(Duration),

    /// A broken invariant of the Vulkan layer itself: a bug to report, not a user
    /// mistake.
    #[error("internal error: {0}")]
    Internal(&'static str),
}

/// The Vulkan layer's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;
