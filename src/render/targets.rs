//! The offscreen frame: a colour attachment (multisampled when MSAA is on, resolved
//! into a single-sample image), a depth attachment, and where the host reads the
//! finished picture (one per frame in flight): a buffer it is copied into, or, on a
//! device whose memory is the host's, a linear image it is drawn (or resolved)
//! straight into.

use std::path::Path;
use std::sync::Arc;

use ash::vk;
use gpu_allocator::MemoryLocation;

use crate::error::{Error, Result};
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
    /// The multisampled colour attachment, with MSAA.
    multisampled: Option<GpuImage>,
    /// The single-sample picture, drawn (or resolved) into: `None` where every frame
    /// draws into its own host-readable readback image instead
    /// ([`RenderTargets::readback`]).
    picture: Option<GpuImage>,
    format: PixelFormat,
}

impl RenderTargets {
    /// Targets of `extent` with `samples` per pixel (1 for no MSAA). With `read_back`
    /// each frame's picture is read back (into [`RenderTargets::readback`]'s); with
    /// `draw_into_host` as well, where the device allows it
    /// ([`Context::host_readable_attachment`]), every frame draws it straight into its
    /// readback image, and the targets keep no picture of their own.
    pub fn new(
        ctx: &Arc<Context>,
        extent: vk::Extent2D,
        format: PixelFormat,
        samples: u32,
        (read_back, draw_into_host): (bool, bool),
    ) -> Result<Self> {
        reserve_host_memory(ctx, extent, format, samples)?;
        let vk_format = color_format(format);
        let host_readable = read_back
            && draw_into_host
            && ctx.host_readable_attachment(vk_format, extent, HOST_READABLE_USAGE);
        let copy_source = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC;
        let multisampled = (samples > 1)
            .then(|| {
                GpuImage::attachment(
                    ctx,
                    "colour (multisampled)",
                    vk_format,
                    extent,
                    samples,
                    vk::ImageUsageFlags::COLOR_ATTACHMENT,
                )
            })
            .transpose()?;
        let name = if samples > 1 {
            "colour (resolved)"
        } else {
            "colour"
        };
        let picture = (!host_readable)
            .then(|| GpuImage::attachment(ctx, name, vk_format, extent, 1, copy_source))
            .transpose()?;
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
            multisampled,
            picture,
            format,
        })
    }

    /// Where one frame's picture is read back: a host-visible buffer it is copied
    /// into, or the host-readable image it is drawn into where the targets draw so.
    pub fn readback(&self, ctx: &Arc<Context>) -> Result<Readback> {
        let extent = self.depth.extent();
        if self.draws_into_readback() {
            Readback::drawn_into(ctx, extent, self.format)
        } else {
            Readback::new(ctx, extent, self.format, ChannelOrder::Rgba)
        }
    }

    /// Whether each frame draws its picture straight into its readback image.
    pub fn draws_into_readback(&self) -> bool {
        self.picture.is_none()
    }

    /// The finished picture: the resolved image with MSAA, else the one drawn into;
    /// `None` where each frame draws into its own readback image instead.
    pub fn picture(&self) -> Option<&GpuImage> {
        self.picture.as_ref()
    }

    /// The image a frame reading back into `readback` (if it does) draws its picture
    /// into: `readback`'s own where it is drawn into, else the targets'.
    pub fn picture_for<'a>(&'a self, readback: Option<&'a Readback>) -> Result<&'a GpuImage> {
        readback
            .and_then(Readback::drawn_into_image)
            .or(self.picture.as_ref())
            .ok_or(Error::Internal(
                "a frame has no picture to draw into: its targets draw into readback images",
            ))
    }

    /// Moves the attachments into their rendering layouts, discarding what the
    /// previous frame left once it is done with them, and begins rendering into
    /// `picture` (from [`RenderTargets::picture_for`]; resolved into it with MSAA),
    /// cleared to `clear`.
    pub fn begin(&self, rec: &Recorder<'_>, clear: [f32; 4], picture: &GpuImage) {
        rec.transition_discarding(picture, ImageState::COLOR_ATTACHMENT);
        if let Some(multisampled) = &self.multisampled {
            rec.transition_discarding(multisampled, ImageState::COLOR_ATTACHMENT);
        }
        rec.transition_discarding(&self.depth, ImageState::DEPTH_ATTACHMENT);
        let (image, resolve) = match &self.multisampled {
            Some(multisampled) => (multisampled, Some(picture)),
            None => (picture, None),
        };
        rec.begin_rendering(
            &ColorTarget {
                image,
                resolve,
                clear,
            },
            &self.depth,
        );
    }

    /// Ends rendering.
    pub fn end(&self, rec: &Recorder<'_>) {
        rec.end_rendering();
    }
}

/// What a host-readable picture image is used for: drawn or resolved into.
const HOST_READABLE_USAGE: vk::ImageUsageFlags = vk::ImageUsageFlags::COLOR_ATTACHMENT;

/// The order of an 8-bit image's channels in memory.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ChannelOrder {
    /// Red, green, blue, alpha: the renderer's own pictures.
    Rgba,
    /// Blue, green, red, alpha: what window systems' swapchain images often are.
    Bgra,
}

/// Where the host reads one frame's picture: a host-visible buffer it is copied into
/// (rows padded to the device's preferred pitch), or a linear image in host memory it
/// is drawn into.
pub struct Readback {
    storage: Storage,
    extent: vk::Extent2D,
    format: PixelFormat,
    order: ChannelOrder,
}

enum Storage {
    /// A buffer the picture is copied into, `row_length` texels from one row's start
    /// to the next (≥ the width).
    Buffer { buffer: GpuBuffer, row_length: u32 },
    /// A host-readable image the picture is drawn into ([`GpuImage::host_readable`]).
    Image(GpuImage),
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
            storage: Storage::Buffer {
                buffer,
                row_length: (pitch / texel) as u32,
            },
            extent,
            format,
            order,
        })
    }

    /// A host-readable image for a picture of `extent` in `format` (RGBA) to be drawn
    /// or resolved into, where [`Context::host_readable_attachment`] allows it.
    fn drawn_into(ctx: &Arc<Context>, extent: vk::Extent2D, format: PixelFormat) -> Result<Self> {
        let image = GpuImage::host_readable(
            ctx,
            "picture (host-readable)",
            color_format(format),
            extent,
            HOST_READABLE_USAGE,
        )?;
        Ok(Readback {
            storage: Storage::Image(image),
            extent,
            format,
            order: ChannelOrder::Rgba,
        })
    }

    /// The image a frame draws its picture into, for a readback that is one.
    fn drawn_into_image(&self) -> Option<&GpuImage> {
        match &self.storage {
            Storage::Image(image) => Some(image),
            Storage::Buffer { .. } => None,
        }
    }

    /// Records what makes `picture` (of this readback's size and format, drawn by the
    /// commands before) readable by the host here once the submission completes: its
    /// copy into the buffer, leaving it in TRANSFER_SRC; or, where the picture was
    /// drawn into this readback's own image, only the move into
    /// [`ImageState::HOST_READ`].
    pub fn record_read_back(&self, rec: &Recorder<'_>, picture: &GpuImage) {
        let (buffer, row_length) = match &self.storage {
            Storage::Buffer { buffer, row_length } => (buffer, *row_length),
            Storage::Image(image) => {
                debug_assert_eq!(
                    image.handle(),
                    picture.handle(),
                    "a readback drawn into reads back only its own image"
                );
                rec.transition(image, ImageState::HOST_READ);
                return;
            }
        };
        rec.transition(picture, ImageState::TRANSFER_SRC);
        rec.copy_image_to_buffer(picture, buffer, row_length);
        rec.memory_barrier(
            (
                vk::PipelineStageFlags2::COPY,
                vk::AccessFlags2::TRANSFER_WRITE,
            ),
            (vk::PipelineStageFlags2::HOST, vk::AccessFlags2::HOST_READ),
        );
    }

    /// The picture's bytes from its first row's start, through its last texel
    /// (nothing of the padding after), and the bytes from one row's start to the
    /// next; once the submission that wrote them has completed.
    fn rows(&self) -> Result<(&[u8], usize)> {
        let texel = texel_size(self.format) as usize;
        let (bytes, pitch) = match &self.storage {
            Storage::Buffer { buffer, row_length } => {
                (buffer.mapped()?, *row_length as usize * texel)
            }
            Storage::Image(image) => image.host_bytes()?,
        };
        let (width, height) = (self.extent.width as usize, self.extent.height as usize);
        let len = match height {
            0 => 0,
            rows => (rows - 1) * pitch + width * texel,
        };
        let bytes = bytes
            .get(..len)
            .ok_or(Error::Internal("a readback holds less than its picture"))?;
        Ok((bytes, pitch))
    }

    /// The bytes of an 8-bit picture whose rows are held packed (no padding between
    /// them) in RGBA order, once the submission that wrote it has completed; `None`
    /// for any other.
    fn packed_rgba8(&self) -> Result<Option<&[u8]>> {
        if self.format != PixelFormat::Srgb8 || self.order != ChannelOrder::Rgba {
            return Ok(None);
        }
        let (bytes, pitch) = self.rows()?;
        Ok((pitch == 4 * self.extent.width as usize).then_some(bytes))
    }

    /// The bytes of memory one picture takes here, padding included.
    pub fn bytes(&self) -> u64 {
        match &self.storage {
            Storage::Buffer { buffer, .. } => buffer.size(),
            Storage::Image(image) => image.host_size(),
        }
    }

    /// The picture, once the submission that wrote it has completed.
    pub fn read(&self) -> Result<Image> {
        let extent = self.extent;
        let (width, height) = (extent.width as usize, extent.height as usize);
        let (bytes, pitch) = self.rows()?;
        let texel = texel_size(self.format) as usize;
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

    /// A wrapping sum of the picture's bytes taken row by row as 8-byte native-endian
    /// words (a shorter tail of each row zero-padded), read where the picture is held
    /// (a lent one in its mapped rows, skipping the padding between them): every byte
    /// of the picture read, nothing copied. The benchmark's readback output reads each
    /// picture so, as the wgpu peer's `--readback` does. Where rows are 8-byte
    /// multiples it is the sum over the packed picture.
    pub fn word_sum(&self) -> Result<u64> {
        let (bytes, pitch, row) = match &self.0 {
            Kept::Copied(image) => {
                let bytes: &[u8] = match image.pixels() {
                    Pixels::Srgb8(bytes) => bytes,
                    Pixels::LinearF32(floats) => bytemuck::cast_slice(floats),
                };
                let row = bytes.len() / image.height().max(1) as usize;
                (bytes, row, row)
            }
            Kept::Lent(readback) => {
                let (bytes, pitch) = readback.rows()?;
                let texel = texel_size(readback.format) as usize;
                (bytes, pitch, readback.extent.width as usize * texel)
            }
        };
        let sum_row = |row: &[u8]| {
            let words = row.chunks_exact(8);
            let tail = words.remainder();
            let mut last = [0u8; 8];
            last[..tail.len()].copy_from_slice(tail);
            words
                .map(|w| u64::from_ne_bytes(w.try_into().unwrap_or_default()))
                .fold(u64::from_ne_bytes(last), u64::wrapping_add)
        };
        Ok((0..bytes.len().div_ceil(pitch.max(1)))
            .filter_map(|y| bytes.get(y * pitch..y * pitch + row))
            .map(sum_row)
            .fold(0, u64::wrapping_add))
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
