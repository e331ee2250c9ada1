//! Textures: images loaded with limits against decompression bombs, the mip chain the
//! GPU's linear blits make (computed here too, for the CPU reference), and how a
//! material samples them.

use std::path::Path;
use std::sync::Arc;

use super::error::{Result, SceneError};
use crate::color;

/// The largest width or height of a texture: larger ones are refused before decoding.
pub const MAX_TEXTURE_SIZE: u32 = 16384;
/// The most memory one decoded texture may take.
pub const MAX_TEXTURE_BYTES: u64 = 1 << 30;
/// Distinct (texture, sampling) pairs one scene's materials may use, on every backend.
/// Each material binds its own maps, so this bounds the scene's work, not a shader's
/// array.
pub const MAX_TEXTURES: usize = 16;
/// The largest finite half float: the most a float texture's texel may hold.
pub const MAX_HALF: f32 = 65504.0;

/// How the numbers of an 8-bit texture relate to light.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ColorSpace {
    /// sRGB-encoded colour (diffuse and specular maps, photos): decoded to linear
    /// before filtering, by the GPU (an `_SRGB` format) and by the CPU reference.
    Srgb,
    /// Plain numbers (masks, data).
    Linear,
}

/// The texels of level 0, RGBA, row 0 at the top of the image.
#[derive(Debug, Clone, PartialEq)]
pub enum Texels {
    /// Four bytes per texel (PNG, JPEG).
    Rgba8(Vec<u8>),
    /// Four linear floats per texel (EXR, Radiance HDR), each exactly representable as
    /// a 16-bit float: what the GPU stores (`R16G16B16A16_SFLOAT`) and the reference reads.
    RgbaF16(Vec<f32>),
}

/// An image to sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Texture {
    /// Where it came from, for messages.
    pub name: String,
    /// Width in texels.
    pub width: u32,
    /// Height in texels.
    pub height: u32,
    /// The texels.
    pub texels: Texels,
    /// How 8-bit texels encode their values.
    pub color_space: ColorSpace,
}

/// One level of a mip chain, as linear RGBA floats.
#[derive(Debug, Clone, PartialEq)]
pub struct MipLevel {
    /// Width in texels.
    pub width: u32,
    /// Height in texels.
    pub height: u32,
    /// Linear RGBA, row by row from the top.
    pub texels: Vec<[f32; 4]>,
}

impl Texture {
    /// Loads a PNG, JPEG, OpenEXR or Radiance HDR file. Its header is checked against
    /// [`MAX_TEXTURE_SIZE`] and [`MAX_TEXTURE_BYTES`] before anything is decoded.
    pub fn load(path: &Path, color_space: ColorSpace) -> Result<Texture> {
        let bytes = super::input::read_file(path, super::input::MAX_IMAGE_FILE_BYTES)
            .map_err(|e| SceneError::io(path, e))?;
        Texture::decode(&bytes, path, color_space)
    }

    /// Decodes the bytes of an image file as [`Texture::load`] does; `path` names it in
    /// messages, and its extension is the format's fallback when the content does not
    /// tell. The decoded size is also checked against [`crate::memory::limit`].
    pub fn decode(bytes: &[u8], path: &Path, color_space: ColorSpace) -> Result<Texture> {
        let bad = |message: String| SceneError::Texture {
            path: path.to_owned(),
            message,
        };
        let reader = || {
            let mut reader = image::ImageReader::new(std::io::Cursor::new(bytes));
            if let Ok(format) = image::ImageFormat::from_path(path) {
                reader.set_format(format);
            }
            reader
                .with_guessed_format()
                .map_err(|e| SceneError::io(path, e))
        };
        let header = reader()?;
        if header.format().is_none() {
            return Err(bad("not a PNG, JPEG, OpenEXR or Radiance HDR image".into()));
        }
        let header = header
            .into_decoder()
            .map_err(|e| bad(format!("not a readable image: {e}")))?;
        let (width, height) = image::ImageDecoder::dimensions(&header);
        if width > MAX_TEXTURE_SIZE || height > MAX_TEXTURE_SIZE || width == 0 || height == 0 {
            return Err(bad(format!(
                "the image declares {width}x{height} texels; textures may be at most \
                 {MAX_TEXTURE_SIZE}x{MAX_TEXTURE_SIZE}"
            )));
        }
        // What the decoder fills, and the RGBA copy made of it.
        let float = matches!(
            image::ImageDecoder::color_type(&header),
            image::ColorType::Rgb32F | image::ColorType::Rgba32F
        );
        let rgba = u64::from(width) * u64::from(height) * if float { 16 } else { 4 };
        crate::memory::reserve(
            || format!("the texture {} ({width}x{height})", path.display()),
            image::ImageDecoder::total_bytes(&header).saturating_add(rgba),
        )?;
        let mut reader = reader()?;
        let mut limits = image::Limits::default();
        limits.max_image_width = Some(MAX_TEXTURE_SIZE);
        limits.max_image_height = Some(MAX_TEXTURE_SIZE);
        limits.max_alloc = Some(MAX_TEXTURE_BYTES);
        reader.limits(limits);
        let decoded = reader
            .decode()
            .map_err(|e| bad(format!("cannot decode the image: {e}")))?;
        let name = path.display().to_string();
        // Float images hold linear radiance whatever the caller expects of 8-bit ones.
        let (texels, color_space) = if is_float(&decoded) {
            let rgba = decoded.into_rgba32f().into_raw();
            // What the GPU keeps as half floats must be one: not NaN, not infinite, not
            // negative (no radiance is), not beyond half's largest finite value.
            let bad = rgba
                .chunks_exact(4)
                .filter(|t| t.iter().any(|&v| !(0.0..=MAX_HALF).contains(&v)))
                .count();
            if bad > 0 {
                return Err(SceneError::Texture {
                    path: path.to_owned(),
                    message: format!(
                        "{bad} texel(s) are not finite numbers from 0 to {MAX_HALF} (the \
                         largest half float, as the GPU stores them)"
                    ),
                });
            }
            let halves = rgba.into_iter().map(round_to_half).collect();
            (Texels::RgbaF16(halves), ColorSpace::Linear)
        } else {
            (Texels::Rgba8(decoded.into_rgba8().into_raw()), color_space)
        };
        Ok(Texture {
            name,
            width,
            height,
            texels,
            color_space,
        })
    }

    /// A texture from 8-bit RGBA texels.
    pub fn from_rgba8(
        name: impl Into<String>,
        width: u32,
        height: u32,
        rgba: Vec<u8>,
        color_space: ColorSpace,
    ) -> Result<Texture> {
        if rgba.len() != 4 * width as usize * height as usize || width == 0 || height == 0 {
            return Err(SceneError::InvalidSetting(format!(
                "{} bytes cannot be a {width}x{height} RGBA texture",
                rgba.len()
            )));
        }
        Ok(Texture {
            name: name.into(),
            width,
            height,
            texels: Texels::Rgba8(rgba),
            color_space,
        })
    }

    /// Levels in a full mip chain: down to 1×1.
    pub fn mip_levels(&self) -> u32 {
        32 - self.width.max(self.height).leading_zeros()
    }

    /// Linear RGBA of texel (x, y) of level 0.
    pub fn texel(&self, x: u32, y: u32) -> [f32; 4] {
        let i = 4 * (y as usize * self.width as usize + x as usize);
        match &self.texels {
            Texels::RgbaF16(t) => [t[i], t[i + 1], t[i + 2], t[i + 3]],
            Texels::Rgba8(t) => {
                let decode = |b: u8| match self.color_space {
                    ColorSpace::Srgb => color::srgb8_to_linear(b),
                    ColorSpace::Linear => f32::from(b) / 255.0,
                };
                [
                    decode(t[i]),
                    decode(t[i + 1]),
                    decode(t[i + 2]),
                    f32::from(t[i + 3]) / 255.0,
                ]
            }
        }
    }

    /// True when some texel is not fully opaque.
    pub fn has_transparency(&self) -> bool {
        match &self.texels {
            Texels::Rgba8(t) => t.chunks_exact(4).any(|p| p[3] < 255),
            Texels::RgbaF16(t) => t.chunks_exact(4).any(|p| p[3] < 1.0),
        }
    }

    /// The full-size image as linear texels: level 0 of [`Texture::mip_chain`], alone.
    pub fn level_zero(&self) -> MipLevel {
        MipLevel {
            width: self.width,
            height: self.height,
            texels: (0..self.height)
                .flat_map(|y| (0..self.width).map(move |x| (x, y)))
                .map(|(x, y)| self.texel(x, y))
                .collect(),
        }
    }

    /// The full mip chain, level 0 first, as the GPU makes it: each level from the one
    /// before by a linear blit (every texel the bilinear sample of the larger level at
    /// the point its centre maps to, clamped at the edges), in linear space, and stored
    /// in the texture's own format, so 8-bit levels are rounded (and sRGB re-encoded)
    /// before the next is made from them.
    pub fn mip_chain(&self) -> Vec<MipLevel> {
        let mut chain = vec![self.level_zero()];
        while let Some(last) = chain.last().filter(|l| l.width > 1 || l.height > 1) {
            let (w, h) = ((last.width / 2).max(1), (last.height / 2).max(1));
            let (sx, sy) = (last.width as f32 / w as f32, last.height as f32 / h as f32);
            let mut texels = Vec::with_capacity((w * h) as usize);
            for y in 0..h {
                for x in 0..w {
                    let texel = last.bilinear_clamped((x as f32 + 0.5) * sx, (y as f32 + 0.5) * sy);
                    texels.push(self.stored(texel));
                }
            }
            chain.push(MipLevel {
                width: w,
                height: h,
                texels,
            });
        }
        chain
    }

    /// A linear value as the texture's format would store it and give it back.
    fn stored(&self, texel: [f32; 4]) -> [f32; 4] {
        match (&self.texels, self.color_space) {
            (Texels::RgbaF16(_), _) => texel.map(round_to_half),
            (Texels::Rgba8(_), ColorSpace::Srgb) => {
                let srgb = |c: f32| color::srgb8_to_linear(color::linear_to_srgb8(c));
                [
                    srgb(texel[0]),
                    srgb(texel[1]),
                    srgb(texel[2]),
                    unorm8(texel[3]),
                ]
            }
            (Texels::Rgba8(_), ColorSpace::Linear) => texel.map(unorm8),
        }
    }
}

impl MipLevel {
    /// The texel at (x, y), clamped to the level.
    pub fn at(&self, x: i64, y: i64) -> [f32; 4] {
        let x = x.clamp(0, i64::from(self.width) - 1) as usize;
        let y = y.clamp(0, i64::from(self.height) - 1) as usize;
        self.texels[y * self.width as usize + x]
    }

    /// Bilinear sample at texture coordinates `uv` (0..1 across the level), folding
    /// coordinates outside the level back by `wrap_u` and `wrap_v`, as a sampler with
    /// linear filtering does; a border is transparent black.
    pub fn bilinear(&self, uv: glam::Vec2, wrap_u: Wrap, wrap_v: Wrap) -> [f32; 4] {
        let (x, y) = (
            uv.x * self.width as f32 - 0.5,
            uv.y * self.height as f32 - 0.5,
        );
        let (x0, y0) = (x.floor(), y.floor());
        let (tx, ty) = (x - x0, y - y0);
        let (x0, y0) = (x0 as i64, y0 as i64);
        let fetch = |x: i64, y: i64| match (wrap_u.fold(x, self.width), wrap_v.fold(y, self.height))
        {
            (Some(x), Some(y)) => self.texels[y * self.width as usize + x],
            _ => [0.0; 4],
        };
        let mix = |a: [f32; 4], b: [f32; 4], t: f32| [0, 1, 2, 3].map(|c| a[c] + (b[c] - a[c]) * t);
        let top = mix(fetch(x0, y0), fetch(x0 + 1, y0), tx);
        let bottom = mix(fetch(x0, y0 + 1), fetch(x0 + 1, y0 + 1), tx);
        mix(top, bottom, ty)
    }

    /// Bilinear sample at texel-space point (x, y) (texel centres at half-integers),
    /// clamped at the edges.
    pub fn bilinear_clamped(&self, x: f32, y: f32) -> [f32; 4] {
        let (fx, fy) = (x - 0.5, y - 0.5);
        let (x0, y0) = (fx.floor(), fy.floor());
        let (tx, ty) = (fx - x0, fy - y0);
        let (x0, y0) = (x0 as i64, y0 as i64);
        let mix = |a: [f32; 4], b: [f32; 4], t: f32| [0, 1, 2, 3].map(|c| a[c] + (b[c] - a[c]) * t);
        let top = mix(self.at(x0, y0), self.at(x0 + 1, y0), tx);
        let bottom = mix(self.at(x0, y0 + 1), self.at(x0 + 1, y0 + 1), tx);
        mix(top, bottom, ty)
    }
}

fn is_float(image: &image::DynamicImage) -> bool {
    matches!(
        image,
        image::DynamicImage::ImageRgb32F(_) | image::DynamicImage::ImageRgba32F(_)
    )
}

/// `x` rounded to the nearest 16-bit float, as the GPU stores it.
pub fn round_to_half(x: f32) -> f32 {
    half::f16::from_f32(x).to_f32()
}

fn unorm8(x: f32) -> f32 {
    (x.clamp(0.0, 1.0) * 255.0).round() / 255.0
}

/// How texture coordinates outside [0, 1] are folded back.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Wrap {
    /// Tiled.
    #[default]
    Repeat,
    /// Tiled, every other tile mirrored.
    MirroredRepeat,
    /// The edge texels repeated outwards.
    ClampToEdge,
    /// Transparent black outside.
    ClampToBorder,
}

impl Wrap {
    /// Texel index `i` of a row or column of `n` texels folded back as this mode does;
    /// `None` for the border.
    pub fn fold(self, i: i64, n: u32) -> Option<usize> {
        let n = i64::from(n);
        let folded = match self {
            Wrap::Repeat => i.rem_euclid(n),
            Wrap::MirroredRepeat => {
                let period = i.rem_euclid(2 * n);
                if period < n {
                    period
                } else {
                    2 * n - 1 - period
                }
            }
            Wrap::ClampToEdge => i.clamp(0, n - 1),
            Wrap::ClampToBorder if (0..n).contains(&i) => i,
            Wrap::ClampToBorder => return None,
        };
        Some(folded as usize)
    }
}

/// How texels are filtered.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Filter {
    /// The nearest texel of level 0.
    Nearest,
    /// Bilinear filtering of level 0.
    Linear,
    /// Bilinear filtering of the two nearest mip levels, blended by the level of detail.
    #[default]
    Trilinear,
}

/// How a material samples its textures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sampling {
    /// Nearest, linear or trilinear.
    pub filter: Filter,
    /// What happens outside [0, 1].
    pub wrap: Wrap,
    /// Maximum anisotropy, 1 (off) to 16; capped at the device's limit, and 1 where
    /// the device has no anisotropic filtering.
    pub anisotropy: f32,
}

impl Default for Sampling {
    fn default() -> Self {
        Sampling {
            filter: Filter::Trilinear,
            wrap: Wrap::Repeat,
            anisotropy: 1.0,
        }
    }
}

/// A texture as a material uses it.
#[derive(Debug, Clone, PartialEq)]
pub struct TextureMap {
    /// The image, shared between materials that name the same file.
    pub texture: Arc<Texture>,
    /// How it is sampled.
    pub sampling: Sampling,
}

named!(Wrap, "wrap mode", Repeat => "repeat", MirroredRepeat => "mirrored-repeat", ClampToEdge => "clamp-to-edge", ClampToBorder => "clamp-to-border");
named!(Filter, "texture filter", Nearest => "nearest", Linear => "linear", Trilinear => "trilinear");

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("shadelab-texture-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }

    #[test]
    fn a_jpeg_loads_as_srgb_bytes() {
        // A flat colour survives JPEG's lossy coding to within a few codes.
        let path = scratch("flat.jpg");
        image::RgbImage::from_pixel(16, 8, image::Rgb([200, 120, 40]))
            .save(&path)
            .unwrap();
        let texture = Texture::load(&path, ColorSpace::Srgb).unwrap();
        assert_eq!((texture.width, texture.height), (16, 8));
        let Texels::Rgba8(bytes) = &texture.texels else {
            panic!("a JPEG is 8-bit")
        };
        for texel in bytes.chunks_exact(4) {
            let near = |a: u8, b: u8| a.abs_diff(b) <= 3;
            assert!(
                near(texel[0], 200) && near(texel[1], 120) && near(texel[2], 40),
                "{texel:?}"
            );
            assert_eq!(texel[3], 255);
        }
        // Decoded to linear light when sampled.
        let linear = texture.texel(3, 3);
        assert!((linear[0] - crate::color::srgb8_to_linear(200)).abs() < 0.02);
    }

    #[test]
    fn an_exr_is_linear_half_floats_above_one() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/environments/sky.exr");
        let texture = Texture::load(&path, ColorSpace::Srgb).unwrap();
        assert_eq!(texture.color_space, ColorSpace::Linear);
        let Texels::RgbaF16(texels) = &texture.texels else {
            panic!("an EXR is float")
        };
        // The sun is brighter than any 8-bit texture could hold.
        assert!(texels.iter().any(|&x| x > 10.0));
        assert!(texels.iter().all(|&x| x == round_to_half(x)));
    }
}
