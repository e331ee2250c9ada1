//! The only home of raw Vulkan calls. Every object is owned by a small RAII wrapper
//! whose `Drop` destroys it; nothing outside this module calls `vkDestroy*` or holds a
//! raw handle longer than a command recording.
//!
//! The order in which a frame creates them is the order of the modules below:
//! [`instance`] (loader, instance, validation messenger), [`adapter`] (physical
//! devices and the choice among them), [`context`] (logical device, queue, memory
//! allocator), [`buffer`] and [`image`] (memory-backed resources), [`descriptors`]
//! and [`pipeline`] (what shaders see and run as, graphics and compute), [`commands`] (recording,
//! submission, barriers), [`query`] (GPU timestamps and pipeline statistics).

pub mod adapter;
pub mod buffer;
pub mod commands;
pub mod context;
pub mod debug;
pub mod descriptors;
pub mod error;
pub mod image;
pub mod instance;
pub mod pipeline;
pub mod query;
pub mod sampler;

pub use adapter::{AdapterInfo, DeviceSelector};
pub use buffer::GpuBuffer;
pub use commands::{ColorTarget, ImageState, Recorder, SubmissionRing};
pub use context::Context;
pub use debug::{ValidationLog, ValidationReport};
pub use descriptors::{Binding, DescriptorPool, DescriptorSetLayout, Sampled, Write};
pub use image::{GpuImage, ImageDesc, ImageView};
pub use instance::{Instance, Validation};
pub use pipeline::{
    ComputePipeline, GraphicsPipeline, GraphicsPipelineDesc, PipelineCache, PipelineLayout,
    VertexLayout,
};
pub use query::QueryPool;
pub use sampler::{Sampler, SamplerDesc};

use ash::vk;
pub use error::{Error, INSTALL_HINT, Result};

/// Attaches the name of the Vulkan call to a failed `vk::Result`.
pub(crate) trait VkResultExt<T> {
    fn call(self, call: &'static str) -> Result<T>;
}

impl<T> VkResultExt<T> for std::result::Result<T, vk::Result> {
    fn call(self, call: &'static str) -> Result<T> {
        self.map_err(|result| Error::Call { call, result })
    }
}
