//! The library's error type: the error of the layer that failed — the Vulkan layer
//! ([`crate::vk::Error`]), the scene ([`SceneError`]), an image's output
//! ([`OutputError`]), a spec on the command line ([`SpecError`]) — or a setting of the
//! commands built on them, each with enough context (a file, a device, a Vulkan call)
//! to act on it. It sits above the layers it gathers and below everything that
//! returns it.

pub use crate::image::OutputError;
pub use crate::scene::SceneError;
pub use crate::spec::SpecError;
pub use crate::vk::INSTALL_HINT;

/// Every error the library returns.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The Vulkan layer failed: no driver or device, a call, a lost or hung device.
    #[error(transparent)]
    Vulkan(#[from] crate::vk::Error),

    /// A scene could not be read or cannot be drawn.
    #[error(transparent)]
    Scene(#[from] SceneError),

    /// An image could not be made or written.
    #[error(transparent)]
    Output(#[from] OutputError),

    /// A request would take more memory than there is.
    #[error(transparent)]
    Memory(#[from] crate::memory::MemoryError),

    /// A `NAME:KEY=VALUE` spec does not parse.
    #[error(transparent)]
    Spec(#[from] SpecError),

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
    /// Whether the GPU was lost (the renderer must be created anew).
    pub fn is_device_lost(&self) -> bool {
        matches!(self, Error::Vulkan(crate::vk::Error::DeviceLost))
    }
}
