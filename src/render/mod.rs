//! From a scene to pixels: the renderer, the offscreen targets, the GPU copy of a
//! scene, and frames in flight. The pixels come back as a [`crate::image::Image`].
//!
//! [`Renderer::prepare`] checks a scene, resolves its camera and lights, and puts it
//! on the GPU as [`Frames`]: a [`gpu_scene::GpuScene`] (buffers and a descriptor set
//! per frame in flight), [`textures::GpuTextures`], [`shadows::ShadowMaps`],
//! [`targets::RenderTargets`] and the pipelines. [`Frames::submit`] then records one
//! command buffer per frame — uploads (the first frame only), shadow passes, dynamic
//! rendering with one draw per object, the resolve, a copy into the frame's readback
//! buffer — and submits it without waiting; the frame's pixels are read back into an
//! [`Image`] when its slot comes round again. [`Renderer::render`] is one such frame.

pub mod frames;
pub mod gpu_scene;
pub mod gpu_types;
mod renderer;
pub mod shadows;
pub mod targets;
pub mod textures;
pub mod variant;
#[cfg(feature = "window")]
pub mod window;

#[cfg(test)]
mod interface_tests;

pub use frames::{
    FrameOptions, FrameResult, Frames, MAX_LENT_BYTES, MAX_SPARES, PassTimes, PipelineCounts,
};
pub use renderer::{Renderer, RendererOptions, WireframeMethod, default_cache_dir};
pub use targets::Picture;
