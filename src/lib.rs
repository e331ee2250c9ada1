//! shadelab: an explicit, headless Vulkan renderer for the lighting and shading models
//! of the classic rasterization lecture.
//!
//! ```no_run
//! use shadelab::{Renderer, RendererOptions, Scene};
//!
//! let scene = Scene::default_scene()?;
//! let mut renderer = Renderer::new(&RendererOptions::default())?;
//! let image = renderer.render(&scene, shadelab::PixelFormat::Srgb8)?;
//! image.save("render.png")?;
//! # Ok::<(), shadelab::Error>(())
//! ```
//!
//! The layers, from the bottom: `vk` (private to the crate: its users meet Vulkan
//! through the renderer) wraps raw Vulkan in RAII types; [`scene`] holds
//! what is drawn; [`image`] is the picture on the CPU and its files; [`error`] gathers
//! their errors; [`render`] turns a scene into an [`Image`], and [`reference`] draws
//! the same on the CPU to check it ([`raster_figure`] draws the reference's scanline
//! algorithm for the gallery); [`resources`] samples what a long run holds (the
//! process's memory and files, the device's memory); [`sequence`], [`bench`] and
//! [`brdf_analysis`] are built on them, and [`fuzzing`] hands the fuzzer's input to
//! all of them. `tests/layers.rs` checks that no module uses one above it.

#![warn(missing_docs)]

pub mod atomic;
pub mod bench;
pub mod brdf_analysis;
pub mod color;
pub mod csv;
pub mod error;
pub mod fuzzing;
pub mod image;
pub mod memory;
pub mod raster_figure;
pub mod reference;
pub mod render;
pub mod resources;
pub mod scene;
pub mod sequence;
pub mod shader_interface;
pub mod shaders;
pub mod spec;
pub mod text;
mod vk;

pub use error::{Error, Result};
pub use image::{Image, PixelFormat, Pixels};
pub use render::{FrameOptions, Frames, Renderer, RendererOptions};
pub use scene::Scene;
pub use vk::adapter::{AdapterFeatures, AdapterLimits, DeviceKind};
pub use vk::{
    AdapterInfo, DeviceMemoryStats, DeviceSelector, Validation, ValidationLog, ValidationReport,
};

/// Whether the Khronos validation layer is installed (what `--validation` needs).
pub fn validation_layer_available() -> bool {
    vk::Instance::new(Validation::Auto, &[]).is_ok_and(|i| i.validation_enabled())
}

/// The Vulkan devices of this machine, and the one a selector picks.
#[derive(Debug)]
pub struct DeviceList {
    /// The loader's Vulkan version.
    pub loader_version: u32,
    /// Every device, in the loader's order.
    pub adapters: Vec<AdapterInfo>,
    /// The index of the device the selector picks, or why none is picked.
    pub picked: Result<usize>,
}

/// Lists every Vulkan device and says which one `selector` picks.
pub fn list_devices(selector: &DeviceSelector) -> Result<DeviceList> {
    let instance = vk::Instance::new(Validation::Off, &[])?;
    let adapters = vk::adapter::enumerate(&instance)?;
    let picked = vk::adapter::choose(&adapters, selector)
        .map(|a| a.index)
        .map_err(Error::from);
    Ok(DeviceList {
        loader_version: instance.loader_version(),
        adapters,
        picked,
    })
}
