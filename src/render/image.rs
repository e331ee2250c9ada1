//! The rendered picture on the CPU, and writing it as PNG or OpenEXR.

use std::borrow::Cow;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use image::codecs::openexr::OpenExrEncoder;
use image::codecs::png::PngEncoder;
use image::{ExtendedColorType, ImageEncoder};

use crate::color;
use crate::error::{Error, Result};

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
            _ => Err(Error::OutputFormat {
                path: path.to_owned(),
            }),
        }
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
            return Err(Error::InvalidSetting(format!(
                "{len} values cannot be a {width}x{height} RGBA image"
            )));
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

    /// Writes the image as PNG (8-bit sRGB) or OpenEXR (linear float) as the extension
    /// says, converting the pixels when they are stored the other way. The file is
    /// written under a temporary name and renamed, so no partial file is ever seen.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        let format = PixelFormat::for_path(path)?;
        let (w, h) = (self.width, self.height);
        let encode_error = |e: image::ImageError| Error::Encode {
            path: path.to_owned(),
            message: e.to_string(),
        };
        write_atomically(path, |out| match format {
            PixelFormat::Srgb8 => {
                let bytes: Cow<'_, [u8]> = match &self.pixels {
                    Pixels::Srgb8(p) => Cow::Borrowed(p),
                    Pixels::LinearF32(_) => {
                        Cow::Owned(self.rows().flat_map(|(x, y)| self.srgb8(x, y)).collect())
                    }
                };
                PngEncoder::new(out)
                    .write_image(&bytes, w, h, ExtendedColorType::Rgba8)
                    .map_err(encode_error)
            }
            PixelFormat::LinearF32 => {
                let floats: Cow<'_, [f32]> = match &self.pixels {
                    Pixels::LinearF32(p) => Cow::Borrowed(p),
                    Pixels::Srgb8(_) => {
                        Cow::Owned(self.rows().flat_map(|(x, y)| self.linear(x, y)).collect())
                    }
                };
                OpenExrEncoder::new(out)
                    .write_image(
                        bytemuck::cast_slice(&floats),
                        w,
                        h,
                        ExtendedColorType::Rgba32F,
                    )
                    .map_err(encode_error)
            }
        })
    }

    /// Every (x, y), row by row from the top.
    fn rows(&self) -> impl Iterator<Item = (u32, u32)> + '_ {
        (0..self.height).flat_map(move |y| (0..self.width).map(move |x| (x, y)))
    }
}

/// Runs `write` on a temporary file beside `path`, then renames it to `path`. On any
/// error the temporary file is removed and `path` is left as it was.
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<File>) -> Result<()>,
) -> Result<()> {
    let file_name = path
        .file_name()
        .ok_or_else(|| Error::io(path, std::io::Error::other("not a file name")))?;
    let mut temp_name = std::ffi::OsString::from(".");
    temp_name.push(file_name);
    temp_name.push(format!(".{}.tmp", std::process::id()));
    let temp: PathBuf = path.with_file_name(temp_name);

    let result = (|| {
        let file = File::create(&temp).map_err(|e| Error::io(path, e))?;
        let mut out = BufWriter::new(file);
        write(&mut out)?;
        let file = out
            .into_inner()
            .map_err(|e| Error::io(path, e.into_error()))?;
        file.sync_all().map_err(|e| Error::io(path, e))?;
        std::fs::rename(&temp, path).map_err(|e| Error::io(path, e))
    })();
    if result.is_err() {
        // Nothing else can be done about a temporary file that cannot be removed.
        let _ = std::fs::remove_file(&temp);
    }
    result
}
