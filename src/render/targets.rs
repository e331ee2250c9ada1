//! The offscreen frame: a colour attachment (multisampled when MSAA is on, resolved
//! into a single-sample image), a depth attachment, and host-visible buffers the
//! finished picture is copied into and read from (one per frame in flight).

use std::path::Path;
use std::sync::Arc;

use ash::vk;
use gpu_allocator::MemoryLocation;

use crate::error::Result;
use crate::image::{self, Image, PixelFormat, Pixels, PngCompression};
use crate::vk::adapter::DeviceKind;
use crate::vk::{ColorTarget, Context, GpuBuffer, GpuImage, ImageState, Recorder};

/// Depth attachment format: 32-bit float, which every Vulkan device supports.
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;

/// The colour attachment format for a pixel format.
pub fn color_format(format: PixelFormat) -> vk::Format {
    match format {
        PixelFormat::Srgb8 => vk::Format::R8G8B8A8_SRGB,
        PixelFormat::LinearF32 => vk::Format::R32G32B32A32_SFLOAT,
    }
}

/// The least row pitch alignment of the readback buffer, in bytes.
const ROW_ALIGNMENT: u64 = 256;

fn texel_size(format: PixelFormat) -> u32 {
    match format {
        PixelFormat::Srgb8 => 4,
        PixelFormat::LinearF32 => 16,
    }
}

/// Refuses a frame whose memory the machine has not (or `--max-memory` does not
/// allow), before anything is allocated: the attachments where the device's memory is
/// the host's (a software rasterizer such as lavapipe, an integrated GPU), and on any
/// device the picture read back, in its buffer and as an image. (A discrete GPU's own
/// memory is its driver's to refuse, which the allocation error then names.)
pub(crate) fn reserve_host_memory(
    ctx: &Context,
    extent: vk::Extent2D,
    format: PixelFormat,
    samples: u32,
) -> Result<()> {
    let pixels = u64::from(extent.width) * u64::from(extent.height);
    let (texel, samples64) = (u64::from(texel_size(format)), u64::from(samples));
    let resolve = if samples > 1 { texel } else { 0 };
    let attachments = pixels * (samples64 * (texel + 4) + resolve);
    let shares_host_memory = matches!(ctx.adapter().kind, DeviceKind::Cpu | DeviceKind::Integrated);
    let read_back = 2 * pixels * texel;
    let bytes = read_back + if shares_host_memory { attachments } else { 0 };
    crate::memory::reserve(
        || {
            format!(
                "a {}x{} picture at {samples} samples per pixel on {}",
                extent.width,
                extent.height,
                ctx.adapter().name
            )
        },
        bytes,
    )?;
    Ok(())
}

/// The attachments of one frame size and format, drawn into frame after frame.
pub struct RenderTargets {
    depth: GpuImage,
    resolve: Option<GpuImage>,
    color: GpuImage,
    format: PixelFormat,
}

impl RenderTargets {
    /// Targets of `extent` with `samples` per pixel (1 for no MSAA).
    pub fn new(
        ctx: &Arc<Context>,
        extent: vk::Extent2D,
        format: PixelFormat,
        samples: u32,
    ) -> Result<Self> {
        reserve_host_memory(ctx, extent, format, samples)?;
        let vk_format = color_format(format);
        let copy_source = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC;
        let (color, resolve) = if samples > 1 {
            let color = GpuImage::attachment(
                ctx,
                "colour (multisampled)",
                vk_format,
                extent,
                samples,
                vk::ImageUsageFlags::COLOR_ATTACHMENT,
            )?;
            let resolve =
                GpuImage::attachment(ctx, "colour (resolved)", vk_format, extent, 1, copy_source)?;
            (color, Some(resolve))
        } else {
            (
                GpuImage::attachment(ctx, "colour", vk_format, extent, 1, copy_source)?,
                None,
            )
        };
        let depth = GpuImage::attachment(
            ctx,
            "depth",
            DEPTH_FORMAT,
            extent,
            samples,
            vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
        )?;
        Ok(RenderTargets {
            depth,
            resolve,
            color,
            format,
        })
    }

    /// A host-visible buffer one frame's picture can be copied into.
    pub fn readback(&self, ctx: &Arc<Context>) -> Result<Readback> {
        Readback::new(ctx, self.color.extent(), self.format, ChannelOrder::Rgba)
    }

    /// The finished picture: the resolved image with MSAA, else the one drawn into.
    pub fn picture(&self) -> &GpuImage {
        self.resolve.as_ref().unwrap_or(&self.color)
    }

    /// Moves the attachments into their rendering layouts, discarding what the
    /// previous frame left once it is done with them, and begins rendering, cleared
    /// to `clear`.
    pub fn begin(&self, rec: &Recorder<'_>, clear: [f32; 4]) {
        rec.transition_discarding(&self.color, ImageState::COLOR_ATTACHMENT);
        if let Some(resolve) = &self.resolve {
            rec.transition_discarding(resolve, ImageState::COLOR_ATTACHMENT);
        }
        rec.transition_discarding(&self.depth, ImageState::DEPTH_ATTACHMENT);
        rec.begin_rendering(
            &ColorTarget {
                image: &self.color,
                resolve: self.resolve.as_ref(),
                clear,
            },
            &self.depth,
        );
    }

    /// Ends rendering.
    pub fn end(&self, rec: &Recorder<'_>) {
        rec.end_rendering();
    }

    /// Copies the (resolved) picture into `readback`, visible to the host once the
    /// submission completes.
    pub fn copy(&self, rec: &Recorder<'_>, readback: &Readback) {
        readback.record_copy(rec, self.picture());
    }
}

/// The order of an 8-bit image's channels in memory.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ChannelOrder {
    /// Red, green, blue, alpha: the renderer's own pictures.
    Rgba,
    /// Blue, green, red, alpha: what window systems' swapchain images often are.
    Bgra,
}

/// A host-visible buffer holding one frame's picture, rows padded to the device's
/// preferred pitch.
pub struct Readback {
    buffer: GpuBuffer,
    /// Texels from one row to the next (≥ width).
    row_length: u32,
    extent: vk::Extent2D,
    format: PixelFormat,
    order: ChannelOrder,
}

impl Readback {
    /// A buffer for a picture of `extent` in `format`, its 8-bit channels in `order`.
    pub fn new(
        ctx: &Arc<Context>,
        extent: vk::Extent2D,
        format: PixelFormat,
        order: ChannelOrder,
    ) -> Result<Self> {
        // Rows of the readback buffer start at multiples of 256 bytes (a common copy-engine
        // granularity) and of the device's preferred pitch alignment; the reader
        // skips the padding rather than assuming rows are packed.
        let texel = u64::from(texel_size(format));
        let preferred = ctx.adapter().limits.optimal_row_pitch_alignment.max(1);
        let alignment = lcm(lcm(preferred, ROW_ALIGNMENT), texel);
        let pitch = (u64::from(extent.width) * texel).div_ceil(alignment) * alignment;
        let buffer = GpuBuffer::new(
            ctx,
            "readback",
            pitch * u64::from(extent.height),
            vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuToCpu,
        )?;
        Ok(Readback {
            buffer,
            row_length: (pitch / texel) as u32,
            extent,
            format,
            order,
        })
    }

    /// Records the copy of `image` (of this buffer's size and format) into the buffer,
    /// visible to the host once the submission completes; `image` is left in
    /// TRANSFER_SRC.
    pub fn record_copy(&self, rec: &Recorder<'_>, image: &GpuImage) {
        rec.transition(image, ImageState::TRANSFER_SRC);
        rec.copy_image_to_buffer(image, &self.buffer, self.row_length);
        rec.memory_barrier(
            (
                vk::PipelineStageFlags2::COPY,
                vk::AccessFlags2::TRANSFER_WRITE,
            ),
            (vk::PipelineStageFlags2::HOST, vk::AccessFlags2::HOST_READ),
        );
    }

    /// The bytes of an 8-bit picture whose rows the buffer holds packed (no padding
    /// between them) in RGBA order, once the submission that copied it has completed;
    /// `None` for any other.
    fn packed_rgba8(&self) -> Result<Option<&[u8]>> {
        let packed = self.format == PixelFormat::Srgb8
            && self.order == ChannelOrder::Rgba
            && self.row_length == self.extent.width;
        if !packed {
            return Ok(None);
        }
        let len = 4 * self.extent.width as usize * self.extent.height as usize;
        Ok(self.buffer.mapped()?.get(..len))
    }

    /// The bytes of one picture in this buffer's size and format.
    pub fn bytes(&self) -> u64 {
        u64::from(self.row_length)
            * u64::from(texel_size(self.format))
            * u64::from(self.extent.height)
    }

    /// The picture, once the submission that copied it has completed.
    pub fn read(&self) -> Result<Image> {
        let extent = self.extent;
        let (width, height) = (extent.width as usize, extent.height as usize);
        let bytes = self.buffer.mapped()?;
        let texel = texel_size(self.format) as usize;
        let pitch = self.row_length as usize * texel;
        let rows = (0..height).map(|y| &bytes[y * pitch..y * pitch + width * texel]);
        let pixels = match self.format {
            PixelFormat::Srgb8 => {
                let mut packed = Vec::with_capacity(width * height * 4);
                rows.for_each(|row| packed.extend_from_slice(row));
                if self.order == ChannelOrder::Bgra {
                    packed
                        .chunks_exact_mut(4)
                        .for_each(|texel| texel.swap(0, 2));
                }
                Pixels::Srgb8(packed)
            }
            PixelFormat::LinearF32 => {
                let mut floats = Vec::with_capacity(width * height * 4);
                for row in rows {
                    // The mapping is 4-byte aligned, but copy bytewise so no alignment is assumed.
                    floats.extend(
                        row.chunks_exact(4)
                            .map(|b| f32::from_ne_bytes([b[0], b[1], b[2], b[3]])),
                    );
                }
                Pixels::LinearF32(floats)
            }
        };
        Ok(Image::new(extent.width, extent.height, pixels)?)
    }
}

/// A finished frame's picture: copied into an [`Image`], or still in the host-visible
/// buffer it was read back into, lent by its [`Frames`](super::Frames) (which draws
/// into another buffer while it lives), so that saving it needs no copy.
pub struct Picture(Kept);

enum Kept {
    Copied(Image),
    Lent(Arc<Readback>),
}

impl From<Image> for Picture {
    fn from(image: Image) -> Self {
        Picture(Kept::Copied(image))
    }
}

impl std::fmt::Debug for Picture {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (lent, (width, height)) = match &self.0 {
            Kept::Copied(image) => (false, (image.width(), image.height())),
            Kept::Lent(r) => (true, (r.extent.width, r.extent.height)),
        };
        f.debug_struct("Picture")
            .field("width", &width)
            .field("height", &height)
            .field("lent", &lent)
            .finish()
    }
}

impl Picture {
    pub(crate) fn lent(readback: Arc<Readback>) -> Self {
        Picture(Kept::Lent(readback))
    }

    /// Whether the picture is still in its buffer (lent) rather than copied.
    pub fn is_lent(&self) -> bool {
        matches!(self.0, Kept::Lent(_))
    }

    /// A wrapping sum of the picture's bytes taken as 8-byte native-endian words (a
    /// shorter tail zero-padded), read where the picture is held (a lent one with any
    /// padding its buffer's rows have): every byte read, nothing copied. The
    /// benchmark's readback output reads each picture so, as the wgpu peer's
    /// `--readback` does.
    pub fn word_sum(&self) -> Result<u64> {
        let bytes: &[u8] = match &self.0 {
            Kept::Copied(image) => match image.pixels() {
                Pixels::Srgb8(bytes) => bytes,
                Pixels::LinearF32(floats) => bytemuck::cast_slice(floats),
            },
            Kept::Lent(readback) => {
                let mapped = readback.buffer.mapped()?;
                &mapped[..mapped.len().min(readback.bytes() as usize)]
            }
        };
        let words = bytes.chunks_exact(8);
        let tail = words.remainder();
        let mut last = [0u8; 8];
        last[..tail.len()].copy_from_slice(tail);
        Ok(words
            .map(|w| u64::from_ne_bytes(w.try_into().unwrap_or_default()))
            .fold(u64::from_ne_bytes(last), u64::wrapping_add))
    }

    /// The picture as an image (copied out of the buffer where it is lent).
    pub fn into_image(self) -> Result<Image> {
        match self.0 {
            Kept::Copied(image) => Ok(image),
            Kept::Lent(readback) => readback.read(),
        }
    }

    /// Saves the picture as [`Image::save_with`] does. A lent 8-bit picture whose rows
    /// the buffer holds packed, in RGBA order, is encoded as a PNG straight from the
    /// buffer; any other is copied into an image first.
    pub fn save_with(self, path: &Path, png: PngCompression) -> Result<()> {
        if let Kept::Lent(readback) = &self.0
            && PixelFormat::for_path(path)? == PixelFormat::Srgb8
            && let Some(rgba) = readback.packed_rgba8()?
        {
            let extent = readback.extent;
            return Ok(image::save_rgba8_png(
                path,
                extent.width,
                extent.height,
                rgba,
                png,
            )?);
        }
        Ok(self.into_image()?.save_with(path, png)?)
    }
}

fn lcm(a: u64, b: u64) -> u64 {
    fn gcd(a: u64, b: u64) -> u64 {
        if b == 0 { a } else { gcd(b, a % b) }
    }
    a / gcd(a, b) * b
}
