//! What surrounds the scene: the background behind the objects, which is also what an
//! ideal mirror reflects and glass refracts.

use std::f32::consts::PI;
use std::sync::Arc;

use glam::{Vec2, Vec3};

use super::error::InvalidValue;
use super::texture::{MipLevel, Texture, Wrap};

/// The environment: one colour in every direction, a sky gradient, or an image.
#[derive(Debug, Clone, PartialEq)]
pub enum Background {
    /// The same linear radiance in every direction.
    Color(Vec3),
    /// A procedural sky.
    Sky(Sky),
    /// An equirectangular image of the surroundings.
    Map(EnvironmentMap),
}

/// A sky that depends on elevation only. With y the up component of the unit
/// direction: above the horizon horizon + (zenith − horizon)·y, below it
/// horizon + (ground − horizon)·(−y). `shaders/include/environment.glsl` computes the
/// same.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sky {
    /// Straight up.
    pub zenith: Vec3,
    /// At the horizon.
    pub horizon: Vec3,
    /// Straight down.
    pub ground: Vec3,
}

impl Default for Sky {
    /// A clear day: deep blue above, pale at the horizon, brown earth below.
    fn default() -> Self {
        Sky {
            zenith: Vec3::new(0.15, 0.3, 0.65),
            horizon: Vec3::new(0.75, 0.8, 0.85),
            ground: Vec3::new(0.2, 0.16, 0.12),
        }
    }
}

/// An equirectangular (latitude-longitude) image of everything around: u runs once
/// around the horizon, v from straight up (0) to straight down (1).
#[derive(Debug, Clone, PartialEq)]
pub struct EnvironmentMap {
    /// The image: EXR or Radiance HDR for real radiance, or an 8-bit sRGB PNG/JPEG.
    pub texture: Arc<Texture>,
    /// Scale of the image's values.
    pub intensity: f32,
    /// Level 0 as linear texels, for sampling on the CPU.
    level: Arc<MipLevel>,
}

impl EnvironmentMap {
    /// An environment from an equirectangular texture.
    pub fn new(texture: Arc<Texture>, intensity: f32) -> Self {
        // Only level 0 is sampled on the CPU: the rest of a chain would be built for nothing.
        let level = Arc::new(texture.level_zero());
        EnvironmentMap {
            texture,
            intensity,
            level,
        }
    }
}

/// Where direction `d` lands in an equirectangular image: u = 0.5 + atan2(x, −z)/2π
/// (the middle of the image looks along −Z, u growing towards +X), v = acos(y)/π.
pub fn equirect_uv(d: Vec3) -> Vec2 {
    let d = d.normalize_or_zero();
    Vec2::new(
        0.5 + d.x.atan2(-d.z) / (2.0 * PI),
        d.y.clamp(-1.0, 1.0).acos() / PI,
    )
}

impl Background {
    /// Linear radiance arriving from `direction` (any non-zero length).
    pub fn radiance(&self, direction: Vec3) -> Vec3 {
        match self {
            Background::Color(c) => *c,
            Background::Sky(sky) => {
                let y = direction.normalize_or_zero().y;
                if y >= 0.0 {
                    sky.horizon + (sky.zenith - sky.horizon) * y
                } else {
                    sky.horizon + (sky.ground - sky.horizon) * -y
                }
            }
            Background::Map(map) => {
                let uv = equirect_uv(direction);
                let [r, g, b, _] = map.level.bilinear(uv, Wrap::Repeat, Wrap::ClampToEdge);
                Vec3::new(r, g, b) * map.intensity
            }
        }
    }

    /// The reason this background cannot be rendered, if any.
    pub fn check(&self) -> Result<(), InvalidValue> {
        let colours: &[Vec3] = match self {
            Background::Color(c) => &[*c],
            Background::Sky(s) => &[s.zenith, s.horizon, s.ground],
            Background::Map(m) if m.intensity.is_finite() && m.intensity >= 0.0 => &[],
            Background::Map(_) => {
                return Err("the environment's intensity must be a finite number >= 0".into());
            }
        };
        if colours
            .iter()
            .all(|c| c.is_finite() && c.min_element() >= 0.0)
        {
            Ok(())
        } else {
            Err("background and sky colours must be finite and not negative".into())
        }
    }
}
