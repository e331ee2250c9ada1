//! Shadow mapping: a cube above a plane, lit from above by a directional or a spot
//! light that casts shadows; the shadow is where it must be, absent when shadows are
//! off, and the same on both backends.

mod common;

use std::sync::Arc;

use common::{gpu, save_failure};
use glam::{Mat4, Vec3};
use shadelab::scene::{
    Attenuation, Background, Brdf, Camera, ImageSettings, Light, LightKind, Material, SceneObject,
    Shading, Shape,
};
use shadelab::{PixelFormat, Scene};

const SIZE: u32 = 96;
const AMBIENT: f32 = 0.1;

fn scene(light: LightKind, shadows: bool) -> Scene {
    let floor = Material {
        ambient: Vec3::ONE,
        diffuse: Vec3::splat(0.8),
        ..Material::new("floor", Brdf::Lambert)
    };
    Scene {
        image: ImageSettings {
            width: SIZE,
            height: SIZE,
            background: Background::Color(Vec3::ZERO),
            msaa: 1,
            shadow_map_size: 1024,
            ..ImageSettings::default()
        },
        camera: Some(Camera {
            position: Vec3::new(0.0, 5.0, 4.0),
            target: Vec3::new(0.0, 0.0, 0.0),
            up: Vec3::Y,
            fov_y_degrees: 50.0,
            near: 0.5,
            far: 20.0,
        }),
        ambient_light: Vec3::splat(AMBIENT),
        lights: Some(vec![Light {
            kind: light,
            color: Vec3::ONE,
            intensity: 3.0,
            attenuation: Attenuation::NONE,
            shadows,
        }]),
        materials: vec![floor],
        objects: vec![
            SceneObject {
                name: "floor".into(),
                mesh: Arc::new(
                    Shape::Plane {
                        size: 6.0,
                        segments: 1,
                    }
                    .mesh(),
                ),
                transform: Mat4::IDENTITY,
                material: 0,
            },
            SceneObject {
                name: "cube".into(),
                mesh: Arc::new(Shape::Cube { size: 1.0 }.mesh()),
                transform: Mat4::from_translation(Vec3::new(0.0, 1.5, 0.0)),
                material: 0,
            },
        ],
    }
}

/// Where the ray through pixel (x, y) meets the floor, unless the cube is in the way.
fn floor_point(scene: &Scene, x: u32, y: u32) -> Option<Vec3> {
    let camera = scene.camera.unwrap();
    let inverse = (camera.projection(1.0) * camera.view()).inverse();
    let ndc = |c: u32| (c as f32 + 0.5) / SIZE as f32 * 2.0 - 1.0;
    let far = inverse.project_point3(Vec3::new(ndc(x), ndc(y), 1.0));
    let dir = (far - camera.position).normalize();
    if dir.y >= 0.0 {
        return None;
    }
    let p = camera.position + dir * (-camera.position.y / dir.y);
    // Slab test against the cube [−0.5, 0.5] × [1, 2] × [−0.5, 0.5].
    let (lo, hi) = (Vec3::new(-0.5, 1.0, -0.5), Vec3::new(0.5, 2.0, 0.5));
    let (t0, t1) = ((lo - camera.position) / dir, (hi - camera.position) / dir);
    let (near, far) = (t0.min(t1).max_element(), t0.max(t1).min_element());
    let hidden = near <= far && far > 0.0;
    (p.x.abs() < 2.9 && p.z.abs() < 2.9 && !hidden).then_some(p)
}

/// The floor's radiance: ka·La, plus ρ/π·I·cos θ where the light reaches it.
fn floor_radiance(lit: bool, cos: f32) -> f32 {
    AMBIENT
        + if lit {
            0.8 / std::f32::consts::PI * 3.0 * cos
        } else {
            0.0
        }
}

fn check(
    name: &str,
    light: LightKind,
    inside: impl Fn(Vec3) -> Option<bool>,
    cos: impl Fn(Vec3) -> f32,
) {
    let mut gpu = gpu();
    for shadows in [true, false] {
        let scene = scene(light, shadows);
        let image = gpu.render(&scene, PixelFormat::LinearF32);
        let (mut shadowed, mut lit) = (0, 0);
        for y in 0..SIZE {
            for x in 0..SIZE {
                let Some(p) = floor_point(&scene, x, y) else {
                    continue;
                };
                // `inside` is None in the penumbra, where the filtering blends.
                let Some(in_shadow) = inside(p) else { continue };
                let want = floor_radiance(!(shadows && in_shadow), cos(p));
                let got = image.linear(x, y)[0];
                assert!(
                    (got - want).abs() < 5e-3,
                    "{name}, shadows {shadows}: pixel ({x}, {y}) at {p}: {got} vs {want}; {}",
                    save_failure(&format!("{name}-{shadows}"), &image, None)
                );
                if in_shadow { shadowed += 1 } else { lit += 1 }
            }
        }
        assert!(
            shadowed > 150 && lit > 1000,
            "{name}: {shadowed} pixels in the shadow, {lit} lit"
        );
        // The CPU reference draws the same picture. Along the shadow's outline, where
        // the two shadow maps (rasterised each its own way) may put a texel on either
        // side of the edge, a few pixels may differ; the rest must agree there too, so
        // that the filter's weights are the reference's (16 texels weighed as the
        // nine bilinear taps weigh them: a column's weights swapped moves 10-20% of
        // the outline by more than 0.01).
        let reference = shadelab::reference::render(&scene, PixelFormat::LinearF32).unwrap();
        let (mut outline, mut outline_apart) = (0, 0);
        for y in 0..SIZE {
            for x in 0..SIZE {
                let on_outline = floor_point(&scene, x, y).is_some_and(|p| inside(p).is_none());
                let difference = (image.linear(x, y)[0] - reference.linear(x, y)[0]).abs();
                assert!(
                    difference < 2e-3 || on_outline,
                    "{name}, shadows {shadows}: backends differ by {difference} at ({x}, {y}); {}",
                    save_failure(&format!("{name}-backends"), &image, Some(&reference))
                );
                outline += usize::from(on_outline);
                outline_apart += usize::from(on_outline && difference > 1e-2);
            }
        }
        assert!(
            outline > 40 && outline_apart <= (outline / 50).max(1),
            "{name}, shadows {shadows}: {outline_apart} of {outline} pixels of the outline \
             differ by more than 0.01 between the backends; {}",
            save_failure(&format!("{name}-outline"), &image, Some(&reference))
        );
    }
}

#[test]
fn a_directional_light_casts_the_cube_straight_down() {
    // Light straight down: the shadow is the cube's square, |x|, |z| < 0.5.
    let inside = |p: Vec3| {
        let edge = p.x.abs().max(p.z.abs());
        if edge < 0.45 {
            Some(true)
        } else if edge > 0.55 {
            Some(false)
        } else {
            None
        }
    };
    check(
        "shadow-directional",
        LightKind::Directional {
            direction: Vec3::NEG_Y,
        },
        inside,
        |_| 1.0,
    );
}

#[test]
fn a_spot_light_casts_a_larger_shadow_from_nearer() {
    // A spot 4 above the floor: the cube's top (at 2, 2 below the light) casts the
    // outline, a square of half-width 0.5·4/2 (its bottom at 1 casts a smaller one
    // inside it).
    let light = Vec3::new(0.0, 4.0, 0.0);
    let half = 0.5 * 4.0 / 2.0;
    let inside = move |p: Vec3| {
        let edge = p.x.abs().max(p.z.abs());
        if edge < half - 0.06 {
            Some(true)
        } else if edge > half + 0.06 {
            Some(false)
        } else {
            None
        }
    };
    let cos = move |p: Vec3| (light - p).normalize().y;
    let spot = LightKind::Spot {
        position: light,
        direction: Vec3::NEG_Y,
        cutoff_degrees: 60.0,
        exponent: 0.0,
    };
    // Inside the cone (60° from the axis reaches 6.9 from the centre) everywhere in view.
    check("shadow-spot", spot, inside, cos);
}

#[test]
fn point_lights_refuse_shadows() {
    let mut s = scene(
        LightKind::Point {
            position: Vec3::Y * 4.0,
        },
        true,
    );
    s.materials[0].brdf = Brdf::Lambert;
    let err = s.check().unwrap_err().to_string();
    assert!(err.contains("point lights cast no shadows"), "{err}");
}

#[test]
fn two_lights_each_cast_their_own_shadow() {
    // A directional light straight down and one slanted: two shadows, each where its
    // light's is alone, each lit by the other light; the backends agree off the
    // outlines. (Each light's map is its own layer.)
    let down = LightKind::Directional {
        direction: Vec3::NEG_Y,
    };
    let slanted = LightKind::Directional {
        direction: Vec3::new(1.0, -1.0, 0.0),
    };
    let mut both = scene(down, true);
    let second = Light {
        kind: slanted,
        ..both.lights.as_ref().unwrap()[0]
    };
    both.lights.as_mut().unwrap().push(second);
    let mut gpu = gpu();
    let image = gpu.render(&both, PixelFormat::LinearF32);
    let reference = shadelab::reference::render(&both, PixelFormat::LinearF32).unwrap();
    let (mut under_first, mut under_second, mut differing) = (0, 0, 0);
    for y in 0..SIZE {
        for x in 0..SIZE {
            let Some(p) = floor_point(&both, x, y) else {
                continue;
            };
            // The slanted light's shadow of the cube [1, 2] tall is the square moved
            // by 1 to 2 along +x: between x = 0.5 and 2.5 at |z| < 0.5.
            let in_first = p.x.abs() < 0.45 && p.z.abs() < 0.45;
            let in_second = p.x > 1.05 && p.x < 1.45 && p.z.abs() < 0.45;
            let cos_slanted = std::f32::consts::FRAC_1_SQRT_2;
            let want = if in_first {
                floor_radiance(true, cos_slanted) // the slanted light still reaches it
            } else if in_second {
                floor_radiance(true, 1.0)
            } else {
                continue;
            };
            let got = image.linear(x, y)[0];
            assert!(
                (got - want).abs() < 5e-3,
                "pixel ({x}, {y}) at {p}: {got} vs {want}; {}",
                save_failure("shadow-two-lights", &image, Some(&reference))
            );
            under_first += usize::from(in_first);
            under_second += usize::from(in_second);
            differing += usize::from((got - reference.linear(x, y)[0]).abs() > 2e-3);
        }
    }
    assert!(
        under_first > 100 && under_second > 20,
        "{under_first}, {under_second}"
    );
    assert_eq!(
        differing, 0,
        "pixels where the backends differ inside the shadows"
    );
}

#[test]
fn slanted_lights_shadow_the_floor_as_the_reference_does() {
    // Lights at an angle to the map's texel grid, per fragment and per vertex (the
    // vertex stage filters the same maps): the backends agree on every pixel but a
    // few along the outlines, where the two maps may each put a texel on the other
    // side of an edge. Fully lit floor and shadow alike, so a filter whose weights sum
    // to more or less than one, anywhere, fails.
    let slanted = LightKind::Directional {
        direction: Vec3::new(0.6, -1.0, -0.3),
    };
    let spot = LightKind::Spot {
        position: Vec3::new(-2.0, 3.0, 1.0),
        direction: Vec3::new(0.55, -1.0, -0.3),
        cutoff_degrees: 50.0,
        exponent: 2.0,
    };
    let mut gpu = gpu();
    for (name, light) in [("slanted", slanted), ("spot", spot)] {
        for shading in [Shading::Phong, Shading::Gouraud] {
            let mut scene = scene(light, true);
            scene.materials[0].shading = shading;
            // Enough floor triangles for Gouraud to follow the shadow at all.
            scene.objects[0].mesh = Arc::new(
                Shape::Plane {
                    size: 6.0,
                    segments: 48,
                }
                .mesh(),
            );
            let image = gpu.render(&scene, PixelFormat::LinearF32);
            let reference = shadelab::reference::render(&scene, PixelFormat::LinearF32).unwrap();
            // Where the light does not reach, darker than without shadows.
            let mut unshadowed = scene.clone();
            for light in unshadowed.lights.iter_mut().flatten() {
                light.shadows = false;
            }
            let unshadowed =
                shadelab::reference::render(&unshadowed, PixelFormat::LinearF32).unwrap();
            let (mut apart, mut floor, mut shadowed) = (0, 0, 0);
            for y in 0..SIZE {
                for x in 0..SIZE {
                    let Some(p) = floor_point(&scene, x, y) else {
                        continue;
                    };
                    let (got, want) = (image.linear(x, y)[0], reference.linear(x, y)[0]);
                    floor += 1;
                    apart += usize::from((got - want).abs() > 1e-2);
                    shadowed += usize::from(want < unshadowed.linear(x, y)[0] - 0.05);
                    assert!(
                        (got - want).abs() < 0.2,
                        "{name}, {shading:?}: {got} against the reference's {want} at {p}; {}",
                        save_failure(
                            &format!("shadow-{name}-{shading:?}"),
                            &image,
                            Some(&reference)
                        )
                    );
                }
            }
            assert!(
                floor > 4000 && shadowed > 150 && apart * 50 <= floor,
                "{name}, {shading:?}: {apart} of {floor} floor pixels differ by more than 0.01 \
                 ({shadowed} in the shadow); {}",
                save_failure(
                    &format!("shadow-{name}-{shading:?}"),
                    &image,
                    Some(&reference)
                )
            );
        }
    }
}
