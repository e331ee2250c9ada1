//! From a scene to pixels: the renderer, the offscreen targets, the GPU copy of a
//! scene, and the CPU-side image with its PNG and EXR output.
//!
//! One frame: [`Renderer::render`] checks the scene, resolves its camera and lights,
//! builds a [`gpu_scene::GpuScene`] (buffers and a descriptor set) and
//! [`targets::RenderTargets`] (attachments and a readback buffer), then records one
//! command buffer: staging copies, a barrier, dynamic rendering with one draw per
//! object, the resolve, a copy into the readback buffer. It submits it, waits on a
//! fence and reads the pixels back into an [`Image`].

pub mod gpu_scene;
pub mod gpu_types;
pub mod image;
mod renderer;
pub mod shadows;
pub mod targets;
pub mod textures;

pub use image::{Image, PixelFormat, Pixels};
pub use renderer::{Renderer, RendererOptions, WireframeMethod, default_cache_dir};
