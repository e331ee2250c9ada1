//! SPIR-V of every shader under `shaders/`, compiled by `build.rs`.
include!(concat!(env!("OUT_DIR"), "/shaders.rs"));
