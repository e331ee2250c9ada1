//! What surrounds the scene: the background behind the objects, which is also what an
//! ideal mirror reflects.

use glam::Vec3;

/// The environment: one colour in every direction, or a sky gradient.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Background {
    /// The same linear radiance in every direction.
    Color(Vec3),
    /// A procedural sky.
    Sky(Sky),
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
        }
    }

    /// The reason this background cannot be rendered, if any.
    pub fn check(&self) -> Result<(), String> {
        let colours: &[Vec3] = match self {
            Background::Color(c) => &[*c],
            Background::Sky(s) => &[s.zenith, s.horizon, s.ground],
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
