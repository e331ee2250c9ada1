//! The rendered picture on the CPU, and writing it as PNG or OpenEXR: a leaf module,
//! shared by the renderer that produces images and the CPU reference that checks them.

use std::borrow::Cow;
use std::fmt;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::str::FromStr;

use image::codecs::openexr::OpenExrEncoder;
use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use image::{ExtendedColorType, ImageEncoder};

use crate::color;

/// What can go wrong making an image or writing it out.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// A file could not be written. (The reason is in the message, and not also
    /// offered as a `source`, so that a report of the error chain says it once.)
    #[error("{}: {}", path.display(), crate::text::io_reason(reason))]
    Io {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        reason: std::io::Error,
    },

    /// An output file name whose format is not supported.
    #[error("{}: unsupported output format; use .png (sRGB, 8-bit) or .exr (linear float)", path.display())]
    Format {
        /// The requested output.
        path: PathBuf,
    },

    /// An image could not be encoded.
    #[error("{}: cannot encode the image: {message}", path.display())]
    Encode {
        /// The output file.
        path: PathBuf,
        /// What the encoder reported.
        message: String,
    },

    /// Pixels that do not make an image of the size given.
    #[error("{values} values cannot be a {width}x{height} RGBA image")]
    PixelCount {
        /// How many values there are.
        values: usize,
        /// The width asked for.
        width: u32,
        /// The height asked for.
        height: u32,
    },
}

impl OutputError {
    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, reason: std::io::Error) -> Self {
        OutputError::Io {
            path: path.into(),
            reason,
        }
    }
}

type Result<T, E = OutputError> = std::result::Result<T, E>;

/// How pixels are stored, which decides the colour attachment format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PixelFormat {
    /// 8-bit sRGB-encoded RGBA (`R8G8B8A8_SRGB`), for PNG.
    Srgb8,
    /// 32-bit float linear RGBA (`R32G32B32A32_SFLOAT`), for OpenEXR and for
    /// comparisons that 8-bit rounding must not blur.
    LinearF32,
}

impl PixelFormat {
    /// The format an output file's extension calls for: `.png` or `.exr`.
    pub fn for_path(path: &Path) -> Result<PixelFormat> {
        let extension = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match extension.as_deref() {
            Some("png") => Ok(PixelFormat::Srgb8),
            Some("exr") => Ok(PixelFormat::LinearF32),
            _ => Err(OutputError::Format {
                path: path.to_owned(),
            }),
        }
    }
}

/// How hard a PNG is compressed. PNG is lossless: every level decodes to the same
/// pixels, and they trade encoding time against file size. Measured on rendered
/// 1920×1080 frames in docs/png-output.md.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PngCompression {
    /// fdeflate with the Sub filter: about 4 ms a 1920×1080 frame, files about a
    /// tenth larger than the image crate's own default (fdeflate, adaptive filter,
    /// twice the time). For image sequences, where encoding shares the CPU with
    /// lavapipe and must keep up with it.
    Fast,
    /// zlib level 6 with an adaptive filter per row, what libpng and most tools write:
    /// files a quarter to a half smaller than `Fast`'s for about 100 ms a 1920×1080 frame,
    /// nothing beside the seconds a single render takes.
    #[default]
    Default,
    /// zlib level 9 with an adaptive filter per row: a few per cent smaller still, for
    /// two to three times `Default`'s time.
    Best,
}

impl PngCompression {
    /// Every level, fastest first.
    pub const ALL: [PngCompression; 3] = [
        PngCompression::Fast,
        PngCompression::Default,
        PngCompression::Best,
    ];

    /// What sequences (`render --frames`, the benchmark's `offscreen:output=png`) use:
    /// a sequence is bound by its slowest stage, and encoding must not be it.
    pub const SEQUENCE: PngCompression = PngCompression::Fast;

    /// The name `--png-compression` takes.
    pub fn name(self) -> &'static str {
        match self {
            PngCompression::Fast => "fast",
            PngCompression::Default => "default",
            PngCompression::Best => "best",
        }
    }

    /// The image crate's settings for this level. (Its `PngEncoder::new`, what
    /// shadelab used before the levels, is `CompressionType::Fast` with the adaptive
    /// filter: the crate's `CompressionType::Default` is not its default.)
    fn encoder_settings(self) -> (CompressionType, FilterType) {
        match self {
            // Sub was the fastest filter on every frame measured and, unlike NoFilter
            // (which fdeflate stores uncompressed), still compresses to 5-7% of raw.
            PngCompression::Fast => (CompressionType::Fast, FilterType::Sub),
            PngCompression::Default => (CompressionType::Default, FilterType::Adaptive),
            PngCompression::Best => (CompressionType::Best, FilterType::Adaptive),
        }
    }
}

impl fmt::Display for PngCompression {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for PngCompression {
    type Err = String;

    fn from_str(s: &str) -> std::result::Result<Self, String> {
        PngCompression::ALL
            .into_iter()
            .find(|level| level.name() == s)
            .ok_or_else(|| {
                format!("`{s}` is not a PNG compression; there are fast, default and best")
            })
    }
}

/// The pixels of an [`Image`], RGBA, row 0 at the top.
#[derive(Debug, Clone, PartialEq)]
pub enum Pixels {
    /// sRGB-encoded bytes, four per pixel.
    Srgb8(Vec<u8>),
    /// Linear floats, four per pixel.
    LinearF32(Vec<f32>),
}

/// A rendered image.
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    width: u32,
    height: u32,
    pixels: Pixels,
}

impl Image {
    /// An image from RGBA pixels; `pixels` must hold `4 × width × height` values.
    pub fn new(width: u32, height: u32, pixels: Pixels) -> Result<Image> {
        let len = match &pixels {
            Pixels::Srgb8(p) => p.len(),
            Pixels::LinearF32(p) => p.len(),
        };
        if len != 4 * width as usize * height as usize {
            return Err(OutputError::PixelCount {
                values: len,
                width,
                height,
            });
        }
        Ok(Image {
            width,
            height,
            pixels,
        })
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The pixels as stored.
    pub fn pixels(&self) -> &Pixels {
        &self.pixels
    }

    /// The format of the pixels.
    pub fn format(&self) -> PixelFormat {
        match self.pixels {
            Pixels::Srgb8(_) => PixelFormat::Srgb8,
            Pixels::LinearF32(_) => PixelFormat::LinearF32,
        }
    }

    /// Linear RGBA at (x, y), decoding sRGB when the image stores it.
    pub fn linear(&self, x: u32, y: u32) -> [f32; 4] {
        let i = 4 * (y as usize * self.width as usize + x as usize);
        match &self.pixels {
            Pixels::LinearF32(p) => [p[i], p[i + 1], p[i + 2], p[i + 3]],
            Pixels::Srgb8(p) => [
                color::srgb8_to_linear(p[i]),
                color::srgb8_to_linear(p[i + 1]),
                color::srgb8_to_linear(p[i + 2]),
                f32::from(p[i + 3]) / 255.0,
            ],
        }
    }

    /// 8-bit sRGB RGBA at (x, y), encoding linear values when the image stores them.
    pub fn srgb8(&self, x: u32, y: u32) -> [u8; 4] {
        let i = 4 * (y as usize * self.width as usize + x as usize);
        match &self.pixels {
            Pixels::Srgb8(p) => [p[i], p[i + 1], p[i + 2], p[i + 3]],
            Pixels::LinearF32(p) => [
                color::linear_to_srgb8(p[i]),
                color::linear_to_srgb8(p[i + 1]),
                color::linear_to_srgb8(p[i + 2]),
                (p[i + 3].clamp(0.0, 1.0) * 255.0).round() as u8,
            ],
        }
    }

    /// Writes the image as PNG (8-bit sRGB, [`PngCompression::Default`]) or OpenEXR
    /// (linear float) as the extension says, converting the pixels when they are stored
    /// the other way. The file is written under a temporary name and renamed, so no
    /// partial file is ever seen.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<()> {
        self.save_with(path, PngCompression::default())
    }

    /// [`Image::save`] with a PNG compression of its own (an EXR ignores it).
    pub fn save_with(&self, path: impl AsRef<Path>, png: PngCompression) -> Result<()> {
        let path = path.as_ref();
        let format = PixelFormat::for_path(path)?;
        write_encoded(path, |out| self.encode(out, format, png))
    }

    /// Encodes the image in `format` into `out`.
    fn encode(
        &self,
        out: &mut (impl Write + std::io::Seek),
        format: PixelFormat,
        png: PngCompression,
    ) -> image::ImageResult<()> {
        let (w, h) = (self.width, self.height);
        match format {
            PixelFormat::Srgb8 => self.write_png(out, png),
            PixelFormat::LinearF32 => {
                let floats: Cow<'_, [f32]> = match &self.pixels {
                    Pixels::LinearF32(p) => Cow::Borrowed(p),
                    Pixels::Srgb8(_) => {
                        Cow::Owned(self.rows().flat_map(|(x, y)| self.linear(x, y)).collect())
                    }
                };
                OpenExrEncoder::new(out).write_image(
                    bytemuck::cast_slice(&floats),
                    w,
                    h,
                    ExtendedColorType::Rgba32F,
                )
            }
        }
    }

    /// Encodes the image as an 8-bit sRGB PNG into `out` (sRGB-encoding linear pixels
    /// first); [`Image::save_with`] is this into a file written atomically.
    fn write_png(
        &self,
        out: impl Write,
        compression: PngCompression,
    ) -> std::result::Result<(), image::ImageError> {
        let bytes: Cow<'_, [u8]> = match &self.pixels {
            Pixels::Srgb8(p) => Cow::Borrowed(p),
            Pixels::LinearF32(_) => {
                Cow::Owned(self.rows().flat_map(|(x, y)| self.srgb8(x, y)).collect())
            }
        };
        write_rgba8_png(out, self.width, self.height, &bytes, compression)
    }

    /// Every (x, y), row by row from the top.
    fn rows(&self) -> impl Iterator<Item = (u32, u32)> + '_ {
        (0..self.height).flat_map(move |y| (0..self.width).map(move |x| (x, y)))
    }
}

/// Saves `rgba` — `width × height` 8-bit sRGB pixels, row by row from the top, in
/// RGBA order — as a PNG at `path`, written atomically as [`Image::save_with`] writes
/// it: for pixels that live elsewhere than in an [`Image`] (a mapped readback buffer),
/// without copying them into one.
pub fn save_rgba8_png(
    path: &Path,
    width: u32,
    height: u32,
    rgba: &[u8],
    png: PngCompression,
) -> Result<()> {
    if rgba.len() as u64 != 4 * u64::from(width) * u64::from(height) {
        return Err(OutputError::PixelCount {
            values: rgba.len(),
            width,
            height,
        });
    }
    write_encoded(path, |out| write_rgba8_png(out, width, height, rgba, png))
}

/// Encodes `rgba` (as [`save_rgba8_png`] takes it) as a PNG into `out`.
fn write_rgba8_png(
    out: impl Write,
    width: u32,
    height: u32,
    rgba: &[u8],
    compression: PngCompression,
) -> std::result::Result<(), image::ImageError> {
    let (level, filter) = compression.encoder_settings();
    PngEncoder::new_with_quality(out, level, filter).write_image(
        rgba,
        width,
        height,
        ExtendedColorType::Rgba8,
    )
}

/// Writes the file at `path` atomically with what `encode` writes into it, an
/// encoder's failure reported with the disk's own reason where a write failed.
fn write_encoded(
    path: &Path,
    encode: impl FnOnce(&mut WriteFailure<'_, BufWriter<File>>) -> image::ImageResult<()>,
) -> Result<()> {
    write_atomically(path, |file| {
        let mut out = WriteFailure::watch(file);
        encode(&mut out).map_err(|e| match out.failure {
            // The encoders wrap a failed write in their own words ("decoding" while
            // encoding, for OpenEXR): the disk's own reason is the cause.
            Some((kind, message)) => OutputError::io(path, std::io::Error::new(kind, message)),
            None => OutputError::Encode {
                path: path.to_owned(),
                message: e.to_string(),
            },
        })
    })
}

/// A writer that remembers the first error of the one it wraps (a full disk, a file
/// size limit), which an encoder reports only in its own words.
struct WriteFailure<'a, W> {
    inner: &'a mut W,
    failure: Option<(std::io::ErrorKind, String)>,
}

impl<'a, W: Write> WriteFailure<'a, W> {
    fn watch(inner: &'a mut W) -> Self {
        WriteFailure {
            inner,
            failure: None,
        }
    }

    fn note<T>(&mut self, result: std::io::Result<T>) -> std::io::Result<T> {
        if let Err(e) = &result {
            self.failure
                .get_or_insert_with(|| (e.kind(), e.to_string()));
        }
        result
    }
}

impl<W: Write> Write for WriteFailure<'_, W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let result = self.inner.write(buf);
        self.note(result)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        let result = self.inner.flush();
        self.note(result)
    }
}

impl<W: Write + std::io::Seek> std::io::Seek for WriteFailure<'_, W> {
    fn seek(&mut self, pos: std::io::SeekFrom) -> std::io::Result<u64> {
        let result = self.inner.seek(pos);
        self.note(result)
    }
}

/// Writes `text` to `path` through [`write_atomically`].
pub fn write_text<E: From<OutputError>>(path: &Path, text: &str) -> Result<(), E> {
    write_atomically(path, |out| {
        out.write_all(text.as_bytes())
            .map_err(|e| E::from(OutputError::io(path, e)))
    })
}

/// Runs `write` on a temporary file beside `path`, then renames it to `path`; on any
/// error (or a signal, see [`crate::atomic`]) the temporary file is removed and `path`
/// is left as it was. `write` fails with any error an [`OutputError`] converts into.
pub fn write_atomically<E: From<OutputError>>(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<File>) -> Result<(), E>,
) -> Result<(), E> {
    crate::atomic::write_file(path, |e| E::from(OutputError::io(path, e)), write)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A frame with what rendered frames hold: a flat background, smooth gradients,
    /// hard edges, and noise that no filter predicts, in every channel and alpha.
    fn frame(width: u32, height: u32) -> Image {
        let mut state = 0x2545_f491_u32;
        let mut pixels = Vec::with_capacity(4 * (width * height) as usize);
        for y in 0..height {
            for x in 0..width {
                state ^= state << 13;
                state ^= state >> 17;
                state ^= state << 5;
                let inside = (x as i32 - 40).pow(2) + (y as i32 - 30).pow(2) < 400;
                let pixel = if inside {
                    [(x * 3) as u8, (y * 5) as u8, (x + y) as u8, 255]
                } else if x > 70 {
                    state.to_le_bytes()
                } else {
                    [20, 22, 30, 255]
                };
                pixels.extend(pixel);
            }
        }
        Image::new(width, height, Pixels::Srgb8(pixels)).unwrap()
    }

    #[test]
    fn every_png_compression_decodes_to_the_same_pixels() {
        let image = frame(97, 61);
        let Pixels::Srgb8(expected) = image.pixels() else {
            unreachable!()
        };
        let mut sizes = Vec::new();
        for level in PngCompression::ALL {
            let mut png = Vec::new();
            image.write_png(&mut png, level).unwrap();
            let decoded = image::load_from_memory_with_format(&png, image::ImageFormat::Png)
                .unwrap()
                .into_rgba8();
            assert_eq!(decoded.dimensions(), (97, 61), "{level}");
            assert!(decoded.as_raw() == expected, "{level} changed pixels");
            sizes.push(png.len());
        }
        // The levels differ in what they write, or the setting would not reach the encoder.
        assert!(
            sizes[0] > sizes[1],
            "fast {} vs default {}",
            sizes[0],
            sizes[1]
        );
    }

    #[test]
    fn linear_pixels_are_written_as_their_srgb_encoding_at_every_level() {
        let floats: Vec<f32> = (0..4 * 16 * 8).map(|i| (i % 37) as f32 / 36.0).collect();
        let image = Image::new(16, 8, Pixels::LinearF32(floats)).unwrap();
        let expected: Vec<u8> = image.rows().flat_map(|(x, y)| image.srgb8(x, y)).collect();
        for level in PngCompression::ALL {
            let mut png = Vec::new();
            image.write_png(&mut png, level).unwrap();
            let decoded = image::load_from_memory(&png).unwrap().into_rgba8();
            assert!(decoded.as_raw() == &expected, "{level}");
        }
    }

    #[test]
    fn png_compression_names_round_trip_and_unknown_ones_are_refused() {
        for level in PngCompression::ALL {
            assert_eq!(level.name().parse::<PngCompression>(), Ok(level));
        }
        assert_eq!(PngCompression::default(), PngCompression::Default);
        let refused = "fastest".parse::<PngCompression>().unwrap_err();
        assert!(refused.contains("fast, default and best"), "{refused}");
    }
}
