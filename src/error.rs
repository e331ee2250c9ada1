//! The library's error type: every failure a user can cause or meet, with enough
//! context (a file, a device, a Vulkan call) to act on it.

use std::path::PathBuf;
use std::time::Duration;

use ash::vk;

use crate::scene::MeshError;

/// What to install when no Vulkan driver is found.
pub const INSTALL_HINT: &str = "install Mesa's CPU Vulkan driver (lavapipe) and the loader: \
     `sudo apt-get install mesa-vulkan-drivers libvulkan1` on Debian or Ubuntu; \
     check VK_DRIVER_FILES / VK_ICD_FILENAMES if they are set";

/// Every error the library returns.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// `libvulkan.so.1` could not be loaded.
    #[error("the Vulkan loader could not be loaded ({0}); {INSTALL_HINT}")]
    NoVulkanLoader(String),

    /// The loader found no driver, or no device a driver offers.
    #[error("no Vulkan driver or device was found; {INSTALL_HINT}")]
    NoVulkanDevice,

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

    /// A Vulkan call failed.
    #[error("{call} failed: {result}")]
    Vulkan {
        /// The Vulkan entry point, e.g. `vkCreateDevice`.
        call: &'static str,
        /// What it returned.
        result: vk::Result,
    },

    /// Device memory could not be allocated or freed.
    #[error("device memory: {0}")]
    Allocation(#[from] gpu_allocator::AllocationError),

    /// The device lacks a feature the request needs.
    #[error("the device does not support {0}")]
    Unsupported(String),

    /// The device stopped answering during an earlier frame.
    #[error("the GPU stopped answering during an earlier frame; create a new renderer")]
    DeviceLost,

    /// The GPU did not finish a submission in time.
    #[error("the GPU did not finish within {0:?} (a hung or overloaded device)")]
    Timeout(Duration),

    /// A file could not be read or written. (The reason is in the message, and not
    /// also offered as a `source`, so that a report of the error chain says it once.)
    #[error("{}: {reason}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        reason: std::io::Error,
    },

    /// An OBJ file could not be parsed.
    #[error("{}: not a valid OBJ file: {message}", path.display())]
    Obj {
        /// The file.
        path: PathBuf,
        /// What tobj reported.
        message: String,
    },

    /// A mesh is unusable: empty, out-of-range indices, non-finite coordinates.
    #[error("{source_name}: {error}")]
    Mesh {
        /// Where the mesh came from (a file or a shape).
        source_name: String,
        /// What is wrong with it.
        error: MeshError,
    },

    /// A texture could not be read or is unusable.
    #[error("{}: {message}", path.display())]
    Texture {
        /// The image file.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },

    /// A scene file could not be parsed, or names something that does not exist.
    #[error("{}: {message}", path.display())]
    SceneFile {
        /// The scene file.
        path: PathBuf,
        /// What is wrong, with the key or line where the parser knows it.
        message: String,
    },

    /// A scene is inconsistent (for example an object refers to a missing material).
    #[error("invalid scene: {0}")]
    InvalidScene(String),

    /// An image size the renderer or the device cannot produce.
    #[error("invalid image size {width}x{height}: {reason}")]
    ImageSize {
        /// Requested width in pixels.
        width: u32,
        /// Requested height in pixels.
        height: u32,
        /// Why it cannot be rendered.
        reason: String,
    },

    /// An output file name whose format is not supported.
    #[error("{}: unsupported output format; use .png (sRGB, 8-bit) or .exr (linear float)", path.display())]
    OutputFormat {
        /// The requested output.
        path: PathBuf,
    },

    /// An image could not be encoded.
    #[error("{}: cannot encode the image: {message}", path.display())]
    Encode {
        /// The output file.
        path: PathBuf,
        /// What the encoder reported.
        message: String,
    },

    /// A setting outside its range.
    #[error("{0}")]
    InvalidSetting(String),

    /// A broken invariant of shadelab itself: a bug to report, not a user mistake.
    #[error("internal error: {0}")]
    Internal(&'static str),
}

/// The library's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// An I/O error on `path`.
    pub(crate) fn io(path: impl Into<PathBuf>, reason: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            reason,
        }
    }
}
