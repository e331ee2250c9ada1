//! `KHR_lights_punctual` lights and glTF cameras, placed by their nodes.
//!
//! Units: glTF gives point and spot intensities in candela and directional ones in lux,
//! with an inverse-square falloff. shadelab's physically based models sum
//! `f_r · Lj · (n·ωi) · att`, so with Lj = colour × intensity and att = 1/d²
//! (k0 = k1 = 0, k2 = 1) a point light's term is the illuminance glTF defines, and the
//! intensity is used as given. `range` is ignored (glTF lets a renderer do so).

use std::path::Path;

use glam::{Mat4, Vec3};

use super::element;
use crate::scene::camera::Camera;
use crate::scene::light::{Attenuation, Light, LightKind, MAX_LIGHTS};

/// glTF's inverse-square law.
const INVERSE_SQUARE: Attenuation = Attenuation {
    k0: 0.0,
    k1: 0.0,
    k2: 1.0,
};

/// The lights the scene's nodes place, in the order they are reached.
#[derive(Default)]
pub(super) struct Lights {
    lights: Vec<Light>,
    ranges_ignored: bool,
}

impl Lights {
    /// `light` at the node whose world transform is `world`: at its origin, shining
    /// along its −Z.
    pub(super) fn add(&mut self, light: &::gltf::khr_lights_punctual::Light<'_>, world: Mat4) {
        use ::gltf::khr_lights_punctual::Kind;
        let position = world.transform_point3(Vec3::ZERO);
        let direction = world
            .transform_vector3(Vec3::NEG_Z)
            .normalize_or(Vec3::NEG_Z);
        self.ranges_ignored |= light.range().is_some();
        let (kind, attenuation) = match light.kind() {
            Kind::Directional => (LightKind::Directional { direction }, Attenuation::NONE),
            Kind::Point => (LightKind::Point { position }, INVERSE_SQUARE),
            Kind::Spot {
                inner_cone_angle,
                outer_cone_angle,
            } => (
                LightKind::Spot {
                    position,
                    direction,
                    cutoff_degrees: outer_cone_angle.to_degrees(),
                    exponent: spot_exponent(inner_cone_angle, outer_cone_angle),
                },
                INVERSE_SQUARE,
            ),
        };
        self.lights.push(Light {
            kind,
            color: Vec3::from(light.color()),
            intensity: light.intensity(),
            attenuation,
            shadows: false,
        });
    }

    /// The lights, at most [`MAX_LIGHTS`] (the rest are dropped with a warning).
    pub(super) fn into_lights(mut self, path: &Path) -> Vec<Light> {
        if self.ranges_ignored {
            log::info!(
                "{}: the lights' `range` is ignored: shadelab's lights fall off with the \
                 inverse square of the distance alone",
                path.display()
            );
        }
        if self.lights.len() > MAX_LIGHTS {
            log::warn!(
                "{}: {} lights; shadelab draws at most {MAX_LIGHTS}, the first reached",
                path.display(),
                self.lights.len()
            );
            self.lights.truncate(MAX_LIGHTS);
        }
        self.lights
    }
}

/// The exponent of shadelab's (cos γ)^e spot falloff that stands for glTF's smooth
/// edge from `inner` to `outer` (radians): the one that halves the light halfway
/// between them. A cone with no soft edge (inner ≥ outer) gets 0: even light up to
/// the cutoff.
pub fn spot_exponent(inner: f32, outer: f32) -> f32 {
    let middle = 0.5 * (inner + outer);
    if inner >= outer || !(0.0..std::f32::consts::FRAC_PI_2).contains(&middle) || middle == 0.0 {
        return 0.0;
    }
    0.5f32.ln() / middle.cos().ln()
}

/// A glTF perspective camera placed by its node, in the file's space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GltfCamera {
    /// The eye.
    pub position: Vec3,
    /// The unit direction it looks along (its node's −Z).
    pub forward: Vec3,
    /// Its node's +Y.
    pub up: Vec3,
    /// `yfov`, in degrees.
    pub fov_y_degrees: f32,
    /// `znear`.
    pub near: f32,
    /// `zfar`; `None` for an infinite projection.
    pub far: Option<f32>,
}

impl GltfCamera {
    /// The camera moved by `transform` (the scene file's placement of the model).
    pub fn transformed(&self, transform: &Mat4) -> GltfCamera {
        GltfCamera {
            position: transform.transform_point3(self.position),
            forward: transform
                .transform_vector3(self.forward)
                .normalize_or(self.forward),
            up: transform.transform_vector3(self.up).normalize_or(self.up),
            ..*self
        }
    }

    /// The shadelab camera: looking at the point along its view nearest to `centre`
    /// (the scene's middle, what an orbit turns round), the far plane from
    /// `far_for(position)` where glTF gives none.
    pub fn camera(&self, centre: Vec3, far_for: impl FnOnce(Vec3) -> f32) -> Camera {
        let distance = (centre - self.position)
            .dot(self.forward)
            .max(self.near.max(1e-3));
        Camera {
            position: self.position,
            target: self.position + self.forward * distance,
            up: self.up,
            fov_y_degrees: self.fov_y_degrees,
            near: self.near,
            far: self.far.unwrap_or_else(|| far_for(self.position)),
        }
    }
}

/// The cameras the scene's nodes place: the first perspective one is kept.
#[derive(Default)]
pub(super) struct Cameras {
    first: Option<GltfCamera>,
}

impl Cameras {
    /// The camera of `node`, if it has one, at its world transform `world`. Read from
    /// the JSON itself: the gltf crate's `Camera::projection` panics on a camera whose
    /// `type` names the projection it lacks.
    pub(super) fn add(
        &mut self,
        document: &::gltf::Document,
        node: &::gltf::Node<'_>,
        world: Mat4,
        path: &Path,
    ) {
        let Some(camera) = node.camera() else {
            return;
        };
        let Some(json) = document.as_json().cameras.get(camera.index()) else {
            return;
        };
        let name = element("camera", camera.index(), camera.name());
        let perspective = match (&json.type_, &json.perspective) {
            (
                ::gltf::json::validation::Checked::Valid(::gltf::json::camera::Type::Perspective),
                Some(p),
            ) => p,
            _ => {
                log::warn!(
                    "{}: {name} is not a perspective camera; only perspective cameras are used",
                    path.display()
                );
                return;
            }
        };
        if self.first.is_some() {
            return;
        }
        self.first = Some(GltfCamera {
            position: world.transform_point3(Vec3::ZERO),
            forward: world
                .transform_vector3(Vec3::NEG_Z)
                .normalize_or(Vec3::NEG_Z),
            up: world.transform_vector3(Vec3::Y).normalize_or(Vec3::Y),
            fov_y_degrees: perspective.yfov.to_degrees(),
            near: perspective.znear,
            far: perspective.zfar,
        });
    }

    pub(super) fn first(&self) -> Option<GltfCamera> {
        self.first
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_spot_exponent_halves_the_light_between_the_cones() {
        let (inner, outer) = (0.2f32, 0.6f32);
        let e = spot_exponent(inner, outer);
        assert!((0.4f32.cos().powf(e) - 0.5).abs() < 1e-5);
        assert_eq!(spot_exponent(0.5, 0.5), 0.0);
    }
}
