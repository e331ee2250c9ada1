//! The commands of the `shadelab` binary, one module each, over the library; what they
//! share is in [`common`].

pub mod common;

pub mod bench;
pub mod brdf;
pub mod gallery;
pub mod info;
pub mod render;
pub mod scene_args;
#[cfg(feature = "window")]
pub mod view;
