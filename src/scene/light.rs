//! Light sources of the classic local lighting model.

use glam::Vec3;

use glam::Mat4;

use super::camera::Camera;
use super::error::InvalidValue;
use super::mesh::Aabb;

/// Where a light is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LightKind {
    /// A point light at a world position; its light is attenuated with distance.
    Point {
        /// World position.
        position: Vec3,
    },
    /// A light at infinity shining along `direction` (the way the light travels); no
    /// attenuation.
    Directional {
        /// World direction of travel.
        direction: Vec3,
    },
    /// A point light that shines into a cone, as OpenGL's spot lights: the spot factor
    /// is (cos γ)^exponent inside the cone and 0 outside, where γ is the angle between
    /// `direction` and the ray from the light to the lit point.
    Spot {
        /// World position.
        position: Vec3,
        /// The cone's axis, the way the light travels.
        direction: Vec3,
        /// Half the cone's opening angle, in degrees, in (0, 90].
        cutoff_degrees: f32,
        /// The falloff exponent towards the cone's edge, >= 0.
        exponent: f32,
    },
}

/// The attenuation `att = 1 / (k0 + k1·d + k2·d²)` of a point light at distance d.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Attenuation {
    /// Constant term.
    pub k0: f32,
    /// Linear term.
    pub k1: f32,
    /// Quadratic term.
    pub k2: f32,
}

impl Attenuation {
    /// No attenuation: OpenGL's default (1, 0, 0).
    pub const NONE: Attenuation = Attenuation {
        k0: 1.0,
        k1: 0.0,
        k2: 0.0,
    };

    /// The factor at distance `d`.
    pub fn at(&self, d: f32) -> f32 {
        1.0 / (self.k0 + self.k1 * d + self.k2 * d * d)
    }
}

/// One light: Lj = `color` × `intensity` in the lighting equation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Light {
    /// Point or directional.
    pub kind: LightKind,
    /// Linear RGB colour.
    pub color: Vec3,
    /// Scale of `color`.
    pub intensity: f32,
    /// Distance attenuation (point and spot lights).
    pub attenuation: Attenuation,
    /// Whether the light casts shadows (directional and spot lights, through a shadow map).
    pub shadows: bool,
}

/// The most lights a scene may have (`MAX_LIGHTS` in `shaders/include/scene.glsl`).
pub const MAX_LIGHTS: usize = crate::shader_interface::MAX_LIGHTS as usize;

impl Light {
    /// A white light of intensity 1, unattenuated, casting no shadows.
    pub fn new(kind: LightKind) -> Light {
        Light {
            kind,
            color: Vec3::ONE,
            intensity: 1.0,
            attenuation: Attenuation::NONE,
            shadows: false,
        }
    }

    /// The light moved by `transform`: its position as a point, its direction as a
    /// direction (renormalised; a spot's cone keeps its angle).
    pub fn transformed(&self, transform: &Mat4) -> Light {
        let direction = |d: Vec3| transform.transform_vector3(d).normalize_or(d);
        let kind = match self.kind {
            LightKind::Point { position } => LightKind::Point {
                position: transform.transform_point3(position),
            },
            LightKind::Directional { direction: d } => LightKind::Directional {
                direction: direction(d),
            },
            LightKind::Spot {
                position,
                direction: d,
                cutoff_degrees,
                exponent,
            } => LightKind::Spot {
                position: transform.transform_point3(position),
                direction: direction(d),
                cutoff_degrees,
                exponent,
            },
        };
        Light { kind, ..*self }
    }

    /// Lj: colour times intensity.
    pub fn radiance(&self) -> Vec3 {
        self.color * self.intensity
    }

    /// The light a scene without lights gets: a white point light above, to the right
    /// of and a little behind the camera (a photographer's key light), unattenuated.
    pub fn key_light(camera: &Camera) -> Light {
        let (right, up) = camera.image_axes();
        let to_camera = camera.position - camera.target;
        let d = to_camera.length();
        Light::new(LightKind::Point {
            position: camera.target + to_camera * 1.2 + (right * 0.6 + up * 0.8) * d,
        })
    }

    /// World to the light's clip space, for its shadow map, framing `bounds` (the
    /// objects that cast and receive shadows); `None` for lights without shadows.
    /// A directional light looks along its direction with an orthographic projection
    /// around the bounding sphere; a spot light looks down its cone with a perspective
    /// projection as wide as the cone. Both are Vulkan clip spaces (depth 0..1, Y down),
    /// so a shadow map's row 0 is at the top, as an image's.
    pub fn shadow_view_projection(&self, bounds: &Aabb) -> Option<Mat4> {
        if !self.shadows {
            return None;
        }
        let (center, radius) = (bounds.center(), bounds.radius().max(1e-4));
        let up_for = |d: Vec3| {
            if d.cross(Vec3::Y).length_squared() > 1e-6 {
                Vec3::Y
            } else {
                Vec3::Z
            }
        };
        match self.kind {
            LightKind::Point { .. } => None,
            LightKind::Directional { direction } => {
                let d = direction.normalize();
                let eye = center - d * (2.0 * radius);
                let view = glam::camera::rh::view::look_at_mat4(eye, center, up_for(d));
                let projection = glam::camera::rh::proj::vulkan::orthographic(
                    -radius,
                    radius,
                    -radius,
                    radius,
                    radius,
                    3.0 * radius,
                );
                Some(projection * view)
            }
            LightKind::Spot {
                position,
                direction,
                cutoff_degrees,
                ..
            } => {
                let d = direction.normalize();
                let distance = (center - position).length();
                let far = distance + radius;
                let near = (distance - radius).max(far * 1e-3);
                let view = glam::camera::rh::view::look_at_mat4(position, position + d, up_for(d));
                let fov = (2.0 * cutoff_degrees).min(170.0).to_radians();
                Some(glam::camera::rh::proj::vulkan::perspective(fov, 1.0, near, far) * view)
            }
        }
    }

    /// The reason this light cannot be rendered, if any.
    pub fn check(&self) -> Result<(), InvalidValue> {
        let Attenuation { k0, k1, k2 } = self.attenuation;
        let values = [k0, k1, k2, self.intensity];
        if !self.color.is_finite() || values.iter().any(|v| !v.is_finite()) {
            return Err("light values must be finite".into());
        }
        if self.color.min_element() < 0.0 || self.intensity < 0.0 {
            return Err("light colour and intensity must not be negative".into());
        }
        if self.shadows && matches!(self.kind, LightKind::Point { .. }) {
            return Err(
                "point lights cast no shadows here (that would take a cube map); use a spot light"
                    .into(),
            );
        }
        if k0 < 0.0 || k1 < 0.0 || k2 < 0.0 || k0 + k1 + k2 <= 0.0 {
            return Err(format!(
                "attenuation k0, k1, k2 must be >= 0 and not all zero, not [{k0}, {k1}, {k2}]"
            )
            .into());
        }
        let aimed = |d: Vec3| d.is_finite() && d.length_squared() > 0.0;
        match self.kind {
            LightKind::Point { position } if !position.is_finite() => {
                Err("light position must be finite".into())
            }
            LightKind::Directional { direction } if !aimed(direction) => {
                Err("a directional light needs a finite, non-zero direction".into())
            }
            LightKind::Spot {
                position,
                direction,
                cutoff_degrees,
                exponent,
            } => {
                if !position.is_finite() || !aimed(direction) {
                    Err(
                        "a spot light needs a finite position and a finite, non-zero direction"
                            .into(),
                    )
                } else if !(cutoff_degrees > 0.0 && cutoff_degrees <= 90.0) {
                    Err(
                        format!("spot cutoff must be in (0, 90] degrees, not {cutoff_degrees}")
                            .into(),
                    )
                } else if !(exponent.is_finite() && exponent >= 0.0) {
                    Err(
                        format!("spot exponent must be a finite number >= 0, not {exponent}")
                            .into(),
                    )
                } else {
                    Ok(())
                }
            }
            _ => Ok(()),
        }
    }
}
