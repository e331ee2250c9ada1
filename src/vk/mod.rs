//! The only home of raw Vulkan calls. Every object is owned by a small RAII wrapper
//! whose `Drop` destroys it; nothing outside this module calls `vkDestroy*` or holds a
//! raw handle longer than a command recording.
//!
//! The order in which a frame creates them is the order of the modules below:
//! [`instance`] (loader, instance, validation messenger), [`adapter`] (physical
//! devices and the choice among them), [`context`] (logical device, queue, memory
//! allocator), [`buffer`] and [`image`] (memory-backed resources), [`descriptors`]
//! and [`pipeline`] (what shaders see and run as, graphics and compute), [`commands`] (recording,
//! submission, barriers), [`query`] (GPU timestamps and pipeline statistics), and,
//! with the `window` feature, `swapchain` (a window's surface, its swapchain,
//! acquiring and presenting).

pub mod adapter;
pub mod buffer;
pub mod commands;
pub mod context;
pub mod debug;
pub mod descriptors;
pub mod error;
pub mod image;
pub mod instance;
mod manifest;
pub mod pipeline;
pub mod query;
pub mod sampler;
#[cfg(feature = "window")]
pub mod swapchain;

pub use adapter::{AdapterInfo, DeviceSelector};
pub use buffer::{GpuBuffer, IndexedGeometry};
pub use commands::{ColorTarget, InUse, Recorder, SubmissionRing};
#[cfg(feature = "window")]
pub use commands::{Semaphore, Semaphores};
pub use context::{Context, DeviceMemoryStats};
pub use debug::{ValidationLog, ValidationReport};
pub use descriptors::{Binding, DescriptorPool, DescriptorSetLayout, Write};
pub use image::{GpuImage, ImageDesc, ImageState};
pub use instance::{Instance, Validation};
pub use pipeline::{
    ComputePipeline, GraphicsPipeline, GraphicsPipelineDesc, PipelineCache, PipelineLayout,
    VertexLayout,
};
pub use query::QueryPool;
pub use sampler::{Sampler, SamplerDesc};

use ash::vk;
pub use error::{Error, INSTALL_HINT, Result};

/// The one place a failed `vk::Result` becomes an [`Error`]: the name of the call is
/// attached, and a device call that reports `ERROR_DEVICE_LOST` marks its context lost
/// (from then on nothing made from it is destroyed, and the renderer says so).
pub(crate) trait VkResultExt<T> {
    /// A call made before there is a device (loader, instance, physical devices).
    fn call(self, call: &'static str) -> Result<T>;
    /// A call on the device of `ctx`.
    fn on(self, ctx: &context::Context, call: &'static str) -> Result<T>;
}

impl<T> VkResultExt<T> for std::result::Result<T, vk::Result> {
    fn call(self, call: &'static str) -> Result<T> {
        self.map_err(|result| Error::Call { call, result })
    }

    fn on(self, ctx: &context::Context, call: &'static str) -> Result<T> {
        self.map_err(|result| {
            if result == vk::Result::ERROR_DEVICE_LOST {
                ctx.mark_lost();
            }
            Error::Call { call, result }
        })
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::context::ContextOptions;
    use super::*;

    /// A context on the default device, under the validation layer when the suite
    /// requires it (`SHADELAB_REQUIRE_VALIDATION=1`, as `make test` sets).
    pub(crate) fn context() -> std::sync::Arc<Context> {
        let validation = if std::env::var_os("SHADELAB_REQUIRE_VALIDATION").is_some() {
            Validation::Required
        } else {
            Validation::Auto
        };
        Context::new(&ContextOptions {
            device: DeviceSelector::default(),
            validation,
            ..ContextOptions::default()
        })
        .expect("a Vulkan device (lavapipe in CI)")
    }

    #[test]
    fn a_lost_device_reported_by_any_device_call_marks_the_context_lost() {
        let ctx = context();
        let other: Result<()> =
            Err(vk::Result::ERROR_OUT_OF_DEVICE_MEMORY).on(&ctx, "vkCreateImage");
        assert!(!ctx.is_lost(), "{other:?} is not a lost device");

        let lost: Result<()> = Err(vk::Result::ERROR_DEVICE_LOST).on(&ctx, "vkQueueSubmit2");
        let message = lost.unwrap_err().to_string();
        assert!(
            message.starts_with("vkQueueSubmit2 failed: The logical device has been lost"),
            "{message}"
        );
        assert!(ctx.is_lost());
        // From here on nothing made from the context is destroyed.
        assert!(ctx.device_to_destroy_with().is_none());
        assert!(ctx.validation_log().report().is_clean());
    }

    /// A ring of one slot, and two host-visible buffers of 64 bytes to copy between.
    fn ring_and_buffers(
        ctx: &std::sync::Arc<Context>,
    ) -> (
        SubmissionRing,
        std::sync::Arc<GpuBuffer>,
        std::sync::Arc<GpuBuffer>,
    ) {
        let ring = SubmissionRing::new(ctx, 1, std::time::Duration::from_secs(30)).unwrap();
        let usage = vk::BufferUsageFlags::TRANSFER_SRC | vk::BufferUsageFlags::TRANSFER_DST;
        let buffer = |name, byte| {
            std::sync::Arc::new(GpuBuffer::with_data(ctx, name, usage, &[byte; 64]).unwrap())
        };
        (ring, buffer("source", 7), buffer("target", 0))
    }

    #[test]
    fn a_submission_keeps_what_it_uses_until_its_fence_is_waited_on() {
        let ctx = context();
        let (mut ring, source, target) = ring_and_buffers(&ctx);
        let watch = std::sync::Arc::downgrade(&source);
        let in_use: Vec<InUse> = vec![source.clone(), target.clone()];
        ring.submit(0, in_use, |rec| {
            rec.copy_buffer(&source, &target);
            Ok(())
        })
        .unwrap();
        // The owner lets go at once, as an early return would: the ring still holds it.
        drop(source);
        assert!(watch.upgrade().is_some(), "released while the copy may run");
        ring.wait(0).unwrap();
        assert!(
            watch.upgrade().is_none(),
            "kept after its submission completed"
        );
        assert!(ctx.validation_log().report().is_clean());
    }

    #[test]
    fn synchronization_validation_is_on_when_the_suite_requires_validation() {
        if std::env::var_os("SHADELAB_REQUIRE_VALIDATION").is_none() {
            eprintln!("skipped: SHADELAB_REQUIRE_VALIDATION is not set (make test sets it)");
            return;
        }
        // Two copies into one buffer with no barrier between them: a write-after-write
        // hazard that only synchronization validation reports.
        let ctx = context();
        let (mut ring, source, target) = ring_and_buffers(&ctx);
        let in_use: Vec<InUse> = vec![source.clone(), target.clone()];
        ring.submit(0, in_use, |rec| {
            rec.copy_buffer(&source, &target);
            rec.copy_buffer(&source, &target);
            Ok(())
        })
        .unwrap();
        ring.wait(0).unwrap();
        let report = ctx.validation_log().report();
        assert!(
            report
                .messages
                .iter()
                .any(|m| m.contains("SYNC-HAZARD-WRITE-AFTER-WRITE")),
            "the hazard went unreported: is synchronization validation on? {:?}",
            report.messages
        );
    }
}
