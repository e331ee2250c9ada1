//! A window on the renderer (the `window` feature): each frame is drawn offscreen by
//! [`Frames`] exactly as `shadelab render` draws it, then copied into an image of the
//! window's swapchain and presented. The window shows the very picture `render`
//! writes, and the presentation part stays one small step a learner can read alone.
//!
//! Per frame, in its own submission after the frame's: wait for a ring slot (its
//! previous submission done), acquire a swapchain image (a semaphore signalled when
//! the window system lets go of it), record the copy — the picture to TRANSFER_SRC,
//! the image to TRANSFER_DST (after the acquire semaphore, waited for at the transfer
//! stages), the blit, optionally a copy out for a screenshot, the image to
//! PRESENT_SRC — submit it signalling the image's own "drawn" semaphore, and present
//! the image once that is signalled. The acquire semaphores are one per ring slot
//! (reused once the slot's fence says its wait is done); the "drawn" semaphores are
//! one per swapchain image, as the presentation engine's waits are not fenced.

use std::sync::Arc;
use std::time::Duration;

use ash::vk;
use raw_window_handle::{HasDisplayHandle, HasWindowHandle};

use super::frames::Frames;
use super::renderer::{Renderer, RendererOptions};
use super::targets::{ChannelOrder, Readback};
use crate::error::{Error, Result};
use crate::image::{Image, PixelFormat};
use crate::vk::context::ContextOptions;
pub use crate::vk::swapchain::PresentMode;
use crate::vk::swapchain::{Acquired, Presented, Surface, Swapchain};
use crate::vk::{Context, ImageState, InUse, Semaphore, Semaphores, SubmissionRing};

/// A renderer whose device can present to windows of `window`'s display.
pub fn renderer_for_window(
    window: &impl HasDisplayHandle,
    options: &RendererOptions,
) -> Result<Renderer> {
    let display = window
        .display_handle()
        .map_err(|e| crate::vk::Error::NoPresentation(format!("the display: {e}")))?
        .as_raw();
    let ctx = Context::new(&ContextOptions {
        device: options.device.clone(),
        validation: options.validation,
        surface_extensions: crate::vk::swapchain::surface_extensions(display)?,
    })?;
    Renderer::with_context(ctx, options)
}

/// How a [`Presenter`] presents.
#[derive(Debug, Clone, Copy)]
pub struct PresentOptions {
    /// How presented images reach the screen.
    pub mode: PresentMode,
    /// Copies the GPU may have queued at once (at least 1).
    pub frames_in_flight: usize,
    /// Whether each presented image is also copied out, so that
    /// [`Presenter::screenshot`] can return the last one.
    pub screenshots: bool,
    /// How long to wait for a swapchain image or a copy before the GPU counts as hung.
    pub timeout: Duration,
}

/// What [`Presenter::present`] did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shown {
    /// The frame was queued for the window.
    Presented,
    /// Nothing to show into: the window has no area (minimised), or its swapchain
    /// was out of date and is made again for the next frame.
    Skipped,
}

/// A window's surface and swapchain, and the submissions that copy frames into it.
pub struct Presenter {
    // Dropped in this order, after `Drop` waited for the device: the ring (and what its
    // slots keep), the semaphores, the swapchain, the surface.
    ring: SubmissionRing,
    /// Per ring slot, the buffer its image is copied out into (with `screenshots`).
    screenshots: Vec<Arc<Readback>>,
    /// Per ring slot: signalled when its acquired image is free to draw into.
    acquired: Vec<Semaphore>,
    /// Per swapchain image: signalled when the copy into it is done.
    drawn: Vec<Semaphore>,
    swapchain: Option<Arc<Swapchain>>,
    /// The swapchain no longer fits the window: make it again before the next frame.
    stale: bool,
    surface: Arc<Surface>,
    options: PresentOptions,
    next: u64,
    /// The slot of the last frame presented, whose screenshot buffer holds it.
    last: Option<usize>,
    ctx: Arc<Context>,
}

impl Presenter {
    /// A presenter into `window`, on `renderer`'s device (made by
    /// [`renderer_for_window`] for the window's display).
    pub fn new<W>(renderer: &Renderer, window: Arc<W>, options: PresentOptions) -> Result<Self>
    where
        W: HasWindowHandle + HasDisplayHandle + Send + Sync + 'static,
    {
        let ctx = Arc::clone(renderer.context());
        let surface = Arc::new(Surface::new(&ctx, window)?);
        surface.require_present_mode(options.mode)?;
        let slots = options.frames_in_flight.max(1);
        Ok(Presenter {
            ring: SubmissionRing::new(&ctx, slots, options.timeout)?,
            screenshots: Vec::new(),
            acquired: Vec::new(),
            drawn: Vec::new(),
            swapchain: None,
            stale: true,
            surface,
            options,
            next: 0,
            last: None,
            ctx,
        })
    }

    /// The swapchain's size, once there is one.
    pub fn extent(&self) -> Option<(u32, u32)> {
        self.swapchain.as_ref().map(|s| {
            let e = s.extent();
            (e.width, e.height)
        })
    }

    /// The number of images the swapchain has (0 before the first frame).
    pub fn images(&self) -> usize {
        self.swapchain.as_ref().map_or(0, |s| s.image_count())
    }

    /// Copies the last frame `frames` drew into the window, whose drawable area is now
    /// `size` pixels, and presents it. Call it after each [`Frames::submit`]. Frames
    /// shown so are prepared without readback (on a CPU device, frames that read back
    /// draw each picture into its own readback image, and there is none to show).
    pub fn present(&mut self, frames: &Frames, size: (u32, u32)) -> Result<Shown> {
        if size.0 == 0 || size.1 == 0 {
            return Ok(Shown::Skipped);
        }
        let fits = self
            .swapchain
            .as_ref()
            .is_some_and(|s| s.extent() == extent(size));
        if self.stale || !fits {
            self.make_swapchain(size)?;
        }
        let Some(swapchain) = self.swapchain.clone() else {
            return Ok(Shown::Skipped);
        };
        let slot = (self.next % self.ring.len() as u64) as usize;
        // The slot's acquire semaphore is free once its last wait has run.
        self.ring.wait(slot)?;
        let (index, suboptimal) =
            match swapchain.acquire(&self.acquired[slot], self.options.timeout)? {
                Acquired::Image { index, suboptimal } => (index, suboptimal),
                Acquired::OutOfDate => {
                    self.stale = true;
                    return Ok(Shown::Skipped);
                }
            };
        let image = swapchain.image(index)?;
        let drawn = self
            .drawn
            .get(index as usize)
            .ok_or(Error::Internal("no semaphore for a swapchain image"))?;
        let (picture, frame_resources) = frames.picture()?;
        let screenshot = self.screenshots.get(slot).cloned();
        let mut in_use: Vec<InUse> = vec![Arc::clone(&swapchain) as InUse, frame_resources];
        if let Some(buffer) = &screenshot {
            in_use.push(Arc::clone(buffer) as InUse);
        }
        let semaphores = Semaphores {
            wait: &[(&self.acquired[slot], ImageState::ACQUIRED.stages)],
            signal: &[(drawn, vk::PipelineStageFlags2::ALL_COMMANDS)],
        };
        self.ring.submit_with(slot, in_use, &semaphores, |rec| {
            rec.transition(picture, ImageState::TRANSFER_SRC);
            rec.transition_discarding(image, ImageState::TRANSFER_DST);
            rec.blit(picture, image);
            if let Some(buffer) = &screenshot {
                buffer.record_read_back(rec, image);
            }
            rec.transition(image, ImageState::PRESENT);
            Ok(())
        })?;
        self.next += 1;
        self.last = Some(slot);
        if swapchain.present(index, drawn)? == Presented::Stale || suboptimal {
            self.stale = true;
        }
        Ok(Shown::Presented)
    }

    /// The last image presented, as the window got it (with
    /// [`PresentOptions::screenshots`]); waits for its copy.
    pub fn screenshot(&mut self) -> Result<Option<Image>> {
        let Some(slot) = self.last else {
            return Ok(None);
        };
        self.ring.wait(slot)?;
        self.screenshots
            .get(slot)
            .map(|buffer| buffer.read())
            .transpose()
    }

    /// Makes the swapchain again for a window of `size`, with what belongs to it.
    fn make_swapchain(&mut self, size: (u32, u32)) -> Result<()> {
        // Nothing may still use the old images or semaphores: the presentation engine's
        // work is not fenced, so the whole device is waited for.
        self.ctx.wait_idle()?;
        let old = self.swapchain.take();
        let swapchain = Swapchain::new(
            &self.ctx,
            &self.surface,
            extent(size),
            self.options.mode,
            old.as_deref(),
        )?;
        drop(old);
        self.stale = false;
        self.screenshots.clear();
        self.acquired.clear();
        self.drawn.clear();
        let Some(swapchain) = swapchain else {
            return Ok(());
        };
        for _ in 0..self.ring.len() {
            self.acquired.push(Semaphore::new(&self.ctx)?);
        }
        for _ in 0..swapchain.image_count() {
            self.drawn.push(Semaphore::new(&self.ctx)?);
        }
        if self.options.screenshots {
            if !swapchain.allows_screenshots() {
                return Err(crate::vk::Error::NoPresentation(
                    "this window system's images cannot be copied out for a screenshot".into(),
                )
                .into());
            }
            let order = if swapchain.format() == vk::Format::B8G8R8A8_SRGB {
                ChannelOrder::Bgra
            } else {
                ChannelOrder::Rgba
            };
            for _ in 0..self.ring.len() {
                self.screenshots.push(Arc::new(Readback::new(
                    &self.ctx,
                    swapchain.extent(),
                    PixelFormat::Srgb8,
                    order,
                )?));
            }
        }
        log::info!(
            "swapchain: {} images of {}x{} {:?}, {}",
            swapchain.image_count(),
            swapchain.extent().width,
            swapchain.extent().height,
            swapchain.format(),
            swapchain.present_mode()
        );
        self.last = None;
        self.swapchain = Some(Arc::new(swapchain));
        Ok(())
    }
}

impl Drop for Presenter {
    fn drop(&mut self) {
        // The presentation engine may still wait on a semaphore or show an image.
        if !self.ctx.is_lost()
            && let Err(e) = self.ctx.wait_idle()
        {
            log::error!("{e}");
        }
    }
}

fn extent((width, height): (u32, u32)) -> vk::Extent2D {
    vk::Extent2D { width, height }
}
