//! A perspective camera, and the framing of a bounding box when the scene gives none.

use glam::{Mat4, Vec3};

use super::error::{InvalidValue, Number};
use super::mesh::Aabb;

/// The largest coordinate of a camera: the squares of distances up to a few times
/// this (the view's lengths, its projection) stay within single precision's 3.4e38.
pub const MAX_COORDINATE: f32 = 1e18;

/// A pinhole camera looking from `position` at `target`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Eye position, world space.
    pub position: Vec3,
    /// The point looked at.
    pub target: Vec3,
    /// Which way is up (need not be orthogonal to the view direction).
    pub up: Vec3,
    /// Vertical field of view in degrees, in (0, 180).
    pub fov_y_degrees: f32,
    /// Distance to the near clipping plane, > 0.
    pub near: f32,
    /// Distance to the far clipping plane, > near.
    pub far: f32,
}

/// Direction, from the target, of the camera that frames a scene: in front (+Z) and a
/// little above, the usual three-quarter view of a model standing on +Y.
const FRAMING_DIRECTION: Vec3 = Vec3::new(0.0, 0.25, 1.0);

/// Vertical field of view of a framing camera, in degrees.
pub const DEFAULT_FOV_Y_DEGREES: f32 = 40.0;

impl Camera {
    /// The world-to-view matrix (right-handed, looking along -Z).
    pub fn view(&self) -> Mat4 {
        glam::camera::rh::view::look_at_mat4(self.position, self.target, self.up)
    }

    /// The view-to-clip matrix for Vulkan: Y down, depth 0..1.
    pub fn projection(&self, aspect: f32) -> Mat4 {
        glam::camera::rh::proj::vulkan::perspective(
            self.fov_y_degrees.to_radians(),
            aspect,
            self.near,
            self.far,
        )
    }

    /// A camera that shows all of `bounds` in an image of `aspect` (width / height),
    /// from the front and a little above, as close as it can while every corner of
    /// the box stays inside the image with a 5% margin.
    pub fn framing(bounds: &Aabb, aspect: f32) -> Camera {
        const MARGIN: f32 = 1.05;
        let target = bounds.center();
        let back = FRAMING_DIRECTION.normalize();
        let forward = -back;
        let right = forward.cross(Vec3::Y).normalize();
        let up = right.cross(forward);
        let tan_v = (DEFAULT_FOV_Y_DEGREES.to_radians() * 0.5).tan();
        let tan_h = tan_v * aspect;
        let corners: Vec<Vec3> = bounds.corners().iter().map(|&c| c - target).collect();
        // A corner at offset o from the target, seen from distance D, lies o·forward + D
        // in front of the eye and must satisfy |o·right| ≤ depth·tan_h and
        // |o·up| ≤ depth·tan_v.
        let distance = corners
            .iter()
            .map(|o| {
                let lateral =
                    (MARGIN * o.dot(right).abs() / tan_h).max(MARGIN * o.dot(up).abs() / tan_v);
                lateral - o.dot(forward)
            })
            .fold(f32::MIN, f32::max)
            .max(bounds.radius() * 1e-3)
            .max(1e-6);
        let depths = corners.iter().map(|o| o.dot(forward) + distance);
        let (nearest, farthest) =
            depths.fold((f32::MAX, f32::MIN), |(lo, hi), d| (lo.min(d), hi.max(d)));
        Camera {
            position: target + back * distance,
            target,
            up: Vec3::Y,
            fov_y_degrees: DEFAULT_FOV_Y_DEGREES,
            near: (nearest * 0.5).max(distance * 1e-3),
            far: farthest * 1.5,
        }
    }

    /// The reason this camera cannot render, if any, naming the value: one that is
    /// not finite, one so large that the squared distances of the view overflow single
    /// precision ([`MAX_COORDINATE`]), a zero `up`, an `up` along the view.
    pub fn check(&self) -> Result<(), InvalidValue> {
        for (key, v) in [
            ("position", self.position),
            ("target", self.target),
            ("up", self.up),
        ] {
            let shown = Number::vector(v);
            if !v.is_finite() {
                return Err(format!("camera `{key}` must be finite numbers, not {shown}").into());
            }
            if v.abs().max_element() > MAX_COORDINATE {
                return Err(format!(
                    "camera `{key}` {shown} is too far out: coordinates must stay within \
                     ±{}, where the squared distances of single-precision arithmetic overflow",
                    Number::from(MAX_COORDINATE)
                )
                .into());
            }
        }
        if self.up == Vec3::ZERO {
            return Err(
                "camera `up` must not be zero: it says which way is up in the picture".into(),
            );
        }
        if !(self.fov_y_degrees > 0.0 && self.fov_y_degrees < 180.0) {
            return Err(format!(
                "camera fov must be in (0, 180) degrees, not {}",
                Number::from(self.fov_y_degrees)
            )
            .into());
        }
        if !(self.near.is_finite()
            && self.far.is_finite()
            && self.near > 0.0
            && self.far > self.near)
        {
            return Err(format!(
                "camera needs finite 0 < near < far, not near = {}, far = {}",
                Number::from(self.near),
                Number::from(self.far)
            )
            .into());
        }
        let forward = self.target - self.position;
        if forward == Vec3::ZERO {
            return Err("camera position and target are the same point".into());
        }
        if forward
            .normalize()
            .cross(self.up.normalize())
            .length_squared()
            <= 1e-12
        {
            return Err(format!(
                "camera up {} is parallel to the view direction {}",
                Number::vector(self.up),
                Number::vector(forward)
            )
            .into());
        }
        Ok(())
    }

    /// Unit vectors right and up of the image, in world space.
    pub fn image_axes(&self) -> (Vec3, Vec3) {
        let forward = (self.target - self.position).normalize();
        let right = forward.cross(self.up).normalize();
        (right, right.cross(forward))
    }

    /// This camera moved round its target by `turns` of a full circle about its up
    /// axis (counter-clockwise seen from above), at the same distance and height: one
    /// frame of an orbit.
    pub fn orbit(&self, turns: f32) -> Camera {
        let axis = self.up.normalize();
        let rotation = glam::Quat::from_axis_angle(axis, turns * std::f32::consts::TAU);
        Camera {
            position: self.target + rotation * (self.position - self.target),
            ..*self
        }
    }

    /// The camera turned round its target — `yaw` radians about the vertical (world +Y
    /// where the camera's up leans that way, else its own up), `pitch` radians up
    /// towards it, the elevation kept within ±[`MAX_ELEVATION_DEGREES`] so the view
    /// never looks straight along its up — and its distance scaled by `zoom` (> 0). Its
    /// depth range follows: nearer by the zoom when closer, farther by the distance
    /// added when farther. What an orbit camera in a window does.
    pub fn orbited(&self, yaw: f32, pitch: f32, zoom: f32) -> Camera {
        let offset = self.position - self.target;
        let distance = offset.length();
        if distance <= 0.0 || !distance.is_finite() || zoom.is_nan() || zoom <= 0.0 {
            return *self;
        }
        let up = self.up.normalize_or(Vec3::Y);
        let axis = if up.y > 0.5 { Vec3::Y } else { up };
        let direction = offset / distance;
        let elevation = direction.dot(axis).clamp(-1.0, 1.0).asin();
        let limit = MAX_ELEVATION_DEGREES.to_radians();
        let elevation = (elevation + pitch).clamp(-limit, limit);
        // The horizontal part of the direction (any, looking straight along the axis).
        let level = (direction - axis * direction.dot(axis))
            .try_normalize()
            .unwrap_or_else(|| axis.any_orthonormal_vector());
        let level = glam::Quat::from_axis_angle(axis, yaw) * level;
        let turned = level * elevation.cos() + axis * elevation.sin();
        let new_distance = distance * zoom;
        Camera {
            position: self.target + turned * new_distance,
            near: self.near * zoom.min(1.0),
            far: self.far + (new_distance - distance).max(0.0),
            ..*self
        }
    }
}

/// How far above or below the horizon [`Camera::orbited`] lets a camera go, in degrees.
pub const MAX_ELEVATION_DEGREES: f32 = 85.0;

#[cfg(test)]
mod tests {
    use super::*;

    /// A camera 4 in front of its target at height 1, looking along -Z.
    fn four_in_front() -> Camera {
        Camera {
            position: Vec3::new(0.0, 1.0, 4.0),
            target: Vec3::new(0.0, 1.0, 0.0),
            up: Vec3::Y,
            fov_y_degrees: 40.0,
            near: 0.1,
            far: 10.0,
        }
    }

    #[test]
    fn an_orbited_camera_keeps_its_distance_and_its_elevation_limit() {
        let camera = four_in_front();
        let same = camera.orbited(0.0, 0.0, 1.0);
        assert!((same.position - camera.position).length() < 1e-5);
        assert_eq!((same.near, same.far), (camera.near, camera.far));
        // A quarter turn of yaw is a quarter of the orbit `--frames` renders.
        let quarter = camera.orbited(std::f32::consts::FRAC_PI_2, 0.0, 1.0);
        assert!((quarter.position - camera.orbit(0.25).position).length() < 1e-5);
        // Up as far as it goes: 85° above the target, still 4 away.
        let top = camera.orbited(0.0, 10.0, 1.0);
        let offset = top.position - top.target;
        assert!((offset.length() - 4.0).abs() < 1e-4);
        let elevation = offset.normalize().dot(Vec3::Y).asin().to_degrees();
        assert!(
            (elevation - MAX_ELEVATION_DEGREES).abs() < 1e-3,
            "{elevation}"
        );
        // Twice as far: the far plane moves out by the distance added, the near stays.
        let far = camera.orbited(0.0, 0.0, 2.0);
        assert!((far.position - Vec3::new(0.0, 1.0, 8.0)).length() < 1e-5);
        assert_eq!((far.near, far.far), (0.1, 14.0));
        let near = camera.orbited(0.0, 0.0, 0.5);
        assert_eq!((near.near, near.far), (0.05, 10.0));
        // A framing camera's up leans back from +Y: the turn is still about +Y.
        let unit = Aabb {
            min: Vec3::splat(-1.0),
            max: Vec3::splat(1.0),
        };
        let framing = Camera::framing(&unit, 1.0);
        let turned = framing.orbited(1.0, 0.0, 1.0);
        assert!((turned.position.y - framing.position.y).abs() < 1e-4);
    }

    #[test]
    fn an_orbit_circles_the_target_at_one_distance() {
        let camera = four_in_front();
        let quarter = camera.orbit(0.25);
        assert!((quarter.position - Vec3::new(4.0, 1.0, 0.0)).length() < 1e-5);
        assert!((camera.orbit(1.0).position - camera.position).length() < 1e-5);
        assert_eq!(quarter.target, camera.target);
    }

    #[test]
    fn framing_keeps_the_box_in_view() {
        let bounds = Aabb {
            min: Vec3::new(-1.0, 0.0, -2.0),
            max: Vec3::new(3.0, 1.0, 0.5),
        };
        for aspect in [0.5, 1.0, 16.0 / 9.0] {
            let camera = Camera::framing(&bounds, aspect);
            assert_eq!(camera.check(), Ok(()));
            let clip = camera.projection(aspect) * camera.view();
            for corner in 0..8 {
                let p = Vec3::new(
                    if corner & 1 == 0 {
                        bounds.min.x
                    } else {
                        bounds.max.x
                    },
                    if corner & 2 == 0 {
                        bounds.min.y
                    } else {
                        bounds.max.y
                    },
                    if corner & 4 == 0 {
                        bounds.min.z
                    } else {
                        bounds.max.z
                    },
                );
                let ndc = clip.project_point3(p);
                assert!(
                    ndc.x.abs() < 1.0 && ndc.y.abs() < 1.0,
                    "corner {p} at {ndc} (aspect {aspect})"
                );
                assert!(ndc.z > 0.0 && ndc.z < 1.0);
            }
        }
    }

    #[test]
    fn projection_puts_world_up_at_the_top_of_the_image() {
        let camera = Camera {
            position: Vec3::new(0.0, 0.0, 5.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fov_y_degrees: 45.0,
            near: 0.1,
            far: 10.0,
        };
        let ndc = (camera.projection(1.0) * camera.view()).project_point3(Vec3::new(1.0, 1.0, 0.0));
        // Vulkan NDC: x right, y down. A point up and right lands at negative y.
        assert!(ndc.x > 0.0 && ndc.y < 0.0, "{ndc}");
    }

    #[test]
    fn bad_cameras_are_refused() {
        let good = Camera::framing(
            &Aabb {
                min: Vec3::ZERO,
                max: Vec3::ONE,
            },
            1.0,
        );
        assert!(
            Camera {
                fov_y_degrees: 180.0,
                ..good
            }
            .check()
            .is_err()
        );
        assert!(Camera { near: 0.0, ..good }.check().is_err());
        assert!(
            Camera {
                target: good.position,
                ..good
            }
            .check()
            .is_err()
        );
        assert!(
            Camera {
                up: good.target - good.position,
                ..good
            }
            .check()
            .is_err()
        );
        assert!(
            Camera {
                position: Vec3::NAN,
                ..good
            }
            .check()
            .is_err()
        );
    }
}
