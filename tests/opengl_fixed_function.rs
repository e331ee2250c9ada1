//! Gouraud shading with the classic Blinn-Phong model draws the picture OpenGL's
//! fixed-function pipeline draws. The oracle here is the lighting equation of the
//! OpenGL 2.1 specification (section 2.14.1), evaluated term for term per vertex in
//! eye coordinates with a local viewer, each vertex colour clamped to [0, 1], then
//! interpolated perspective-correctly across each triangle, as GL_SMOOTH does.

mod common;

use std::sync::Arc;

use common::{gpu, save_failure};
use glam::{Mat3, Mat4, Vec3, Vec4};
use shadelab::image::Pixels;
use shadelab::reference::raster::{ClipVertex, draw_triangle};
use shadelab::scene::{
    Attenuation, Background, Brdf, Camera, Component, ImageSettings, Light, LightKind, Material,
    SceneObject, Shading, Shape,
};
use shadelab::{Image, PixelFormat, Scene};

const SIZE: u32 = 96;

fn scene() -> Scene {
    let material = Material {
        shading: Shading::Gouraud,
        ambient: Vec3::new(0.3, 0.25, 0.2),
        diffuse: Vec3::new(0.7, 0.45, 0.25),
        specular: Vec3::new(0.9, 0.9, 0.8),
        shininess: 30.0,
        ..Material::new("gl", Brdf::BlinnPhong)
    };
    let sphere = Arc::new(
        Shape::Sphere {
            stacks: 12,
            slices: 24,
        }
        .mesh(),
    );
    let floor = Arc::new(
        Shape::Plane {
            size: 5.0,
            segments: 6,
        }
        .mesh(),
    );
    Scene {
        image: ImageSettings {
            width: SIZE,
            height: SIZE,
            background: Background::Color(Vec3::new(0.05, 0.05, 0.08)),
            msaa: 1,
            exposure: 1.0,
            component: Component::All,
            ..ImageSettings::default()
        },
        camera: Some(Camera {
            position: Vec3::new(0.5, 1.5, 4.0),
            target: Vec3::new(0.0, -0.2, 0.0),
            up: Vec3::Y,
            fov_y_degrees: 45.0,
            near: 0.5,
            far: 20.0,
        }),
        ambient_light: Vec3::new(0.2, 0.2, 0.25),
        lights: Some(vec![
            Light {
                kind: LightKind::Point {
                    position: Vec3::new(2.0, 2.5, 2.0),
                },
                color: Vec3::new(1.0, 0.95, 0.9),
                intensity: 2.5,
                attenuation: Attenuation {
                    k0: 1.0,
                    k1: 0.1,
                    k2: 0.05,
                },
                shadows: false,
            },
            Light {
                kind: LightKind::Spot {
                    position: Vec3::new(-2.0, 3.0, 1.0),
                    direction: Vec3::new(0.6, -1.0, -0.3),
                    cutoff_degrees: 25.0,
                    exponent: 8.0,
                },
                color: Vec3::new(0.3, 0.5, 1.0),
                intensity: 1.5,
                attenuation: Attenuation {
                    k0: 0.5,
                    k1: 0.1,
                    k2: 0.0,
                },
                shadows: false,
            },
            Light {
                color: Vec3::new(0.9, 0.6, 0.3),
                intensity: 0.3,
                ..Light::new(LightKind::Directional {
                    direction: Vec3::new(-0.3, -1.0, -0.5),
                })
            },
        ]),
        materials: vec![material],
        objects: vec![
            SceneObject {
                name: "sphere".into(),
                mesh: sphere,
                transform: Mat4::IDENTITY,
                material: 0,
            },
            SceneObject {
                name: "floor".into(),
                mesh: floor,
                transform: Mat4::from_translation(Vec3::new(0.0, -1.0, 0.0)),
                material: 0,
            },
        ],
    }
}

/// A light as OpenGL holds it: position in eye coordinates (w = 0 for a directional
/// light, whose xyz then points towards it), spot direction, cut-off and exponent.
struct GlLight {
    position: Vec4,
    spot_direction: Vec3,
    spot_cutoff_degrees: f32,
    spot_exponent: f32,
    diffuse: Vec3,
    specular: Vec3,
    attenuation: Attenuation,
}

fn gl_light(light: &Light, view: Mat4) -> GlLight {
    let radiance = light.color * light.intensity;
    let (position, spot_direction, cutoff, exponent) = match light.kind {
        LightKind::Point { position } => (view * position.extend(1.0), Vec3::NEG_Z, 180.0, 0.0),
        LightKind::Directional { direction } => (
            (Mat3::from_mat4(view) * -direction).extend(0.0),
            Vec3::NEG_Z,
            180.0,
            0.0,
        ),
        LightKind::Spot {
            position,
            direction,
            cutoff_degrees,
            exponent,
        } => (
            view * position.extend(1.0),
            Mat3::from_mat4(view) * direction,
            cutoff_degrees,
            exponent,
        ),
    };
    GlLight {
        position,
        spot_direction: spot_direction.normalize(),
        spot_cutoff_degrees: cutoff,
        spot_exponent: exponent,
        diffuse: radiance,
        specular: radiance,
        attenuation: light.attenuation,
    }
}

/// x ⊙ y of the specification: max(x·y, 0).
fn odot(x: Vec3, y: Vec3) -> f32 {
    x.dot(y).max(0.0)
}

/// Equation 2.1 of the OpenGL 2.1 specification, with no emission, no per-light
/// ambient (a_cli = 0), two-sided lighting off and a local viewer:
///   c = a_cm·a_cs + Σi atti·spoti·[(n ⊙ VPpli)·d_cm·d_cli + fi·(n ⊙ ĥi)^srm·s_cm·s_cli]
/// before the clamp to [0, 1]. `v` is the vertex and `n` its unit normal, in eye space.
fn gl_vertex_color(v: Vec3, n: Vec3, lights: &[GlLight], m: &Material, ambient: Vec3) -> Vec3 {
    let mut c = m.ambient * ambient;
    for l in lights {
        let vp = if l.position.w != 0.0 {
            (l.position.truncate() / l.position.w - v).normalize()
        } else {
            l.position.truncate().normalize()
        };
        let att = if l.position.w != 0.0 {
            let d = (l.position.truncate() / l.position.w - v).length();
            1.0 / (l.attenuation.k0 + l.attenuation.k1 * d + l.attenuation.k2 * d * d)
        } else {
            1.0
        };
        let spot = if l.spot_cutoff_degrees == 180.0 {
            1.0
        } else {
            let towards_vertex = odot(-vp, l.spot_direction);
            if towards_vertex >= l.spot_cutoff_degrees.to_radians().cos() {
                towards_vertex.powf(l.spot_exponent)
            } else {
                0.0
            }
        };
        let vp_e = (-v).normalize(); // the eye is at the origin of eye space
        let h = (vp + vp_e).normalize();
        let f = if odot(n, vp) != 0.0 { 1.0 } else { 0.0 };
        c += att
            * spot
            * (odot(n, vp) * m.diffuse * l.diffuse
                + f * odot(n, h).powf(m.shininess) * m.specular * l.specular);
    }
    c
}

/// The fixed-function picture: the oracle's vertex colours, clamped, interpolated.
fn fixed_function_picture(scene: &Scene) -> (Image, Vec<bool>, usize) {
    let camera = scene.camera.unwrap();
    let view = camera.view();
    let projection = camera.projection(1.0);
    let lights: Vec<GlLight> = scene
        .lights
        .as_ref()
        .unwrap()
        .iter()
        .map(|l| gl_light(l, view))
        .collect();
    let m = &scene.materials[0];
    let Background::Color(background) = scene.image.background else {
        unreachable!()
    };
    let mut color = vec![background; (SIZE * SIZE) as usize];
    let mut depth = vec![1.0f32; (SIZE * SIZE) as usize];
    let mut covered = vec![false; (SIZE * SIZE) as usize];
    let mut saturated = 0;
    for object in &scene.objects {
        let modelview = view * object.transform;
        let normal_matrix = Mat3::from_mat4(modelview).inverse().transpose();
        let corners: Vec<ClipVertex<3>> = object
            .mesh
            .vertices
            .iter()
            .map(|vertex| {
                let eye = modelview.transform_point3(Vec3::from(vertex.position));
                let n = (normal_matrix * Vec3::from(vertex.normal)).normalize();
                let c = gl_vertex_color(eye, n, &lights, m, scene.ambient_light);
                saturated += usize::from(c.max_element() > 1.0);
                ClipVertex {
                    clip: projection * eye.extend(1.0),
                    attributes: c.clamp(Vec3::ZERO, Vec3::ONE).to_array(),
                }
            })
            .collect();
        for t in object.mesh.indices.chunks_exact(3) {
            let triangle = [
                corners[t[0] as usize],
                corners[t[1] as usize],
                corners[t[2] as usize],
            ];
            draw_triangle(triangle, SIZE, SIZE, |f| {
                let i = (f.y * SIZE + f.x) as usize;
                covered[i] = true;
                if f.depth < depth[i] {
                    depth[i] = f.depth;
                    color[i] = Vec3::from(f.attributes);
                }
            });
        }
    }
    let pixels = color.iter().flat_map(|c| [c.x, c.y, c.z, 1.0]).collect();
    (
        Image::new(SIZE, SIZE, Pixels::LinearF32(pixels)).unwrap(),
        covered,
        saturated,
    )
}

#[test]
fn gouraud_blinn_phong_is_the_fixed_function_picture() {
    let scene = scene();
    let (expected, covered, saturated) = fixed_function_picture(&scene);
    // The scene exercises the clamp: a picture that skipped it would not match.
    assert!(saturated > 10, "only {saturated} vertices saturate");
    let actual = gpu().render(&scene, PixelFormat::Srgb8);

    // Interior pixels: the 3×3 neighbourhood entirely covered, or entirely background.
    let at = |x: i32, y: i32| {
        covered[(y.clamp(0, SIZE as i32 - 1) as u32 * SIZE + x.clamp(0, SIZE as i32 - 1) as u32)
            as usize]
    };
    let mut codes = Vec::new();
    for y in 0..SIZE as i32 {
        for x in 0..SIZE as i32 {
            let c = at(x, y);
            if (-1..=1).all(|dy| (-1..=1).all(|dx| at(x + dx, y + dy) == c)) {
                let (a, b) = (
                    actual.srgb8(x as u32, y as u32),
                    expected.srgb8(x as u32, y as u32),
                );
                codes.push((0..3).map(|k| a[k].abs_diff(b[k])).max().unwrap());
            }
        }
    }
    codes.sort();
    let p995 = codes[(codes.len() as f32 * 0.995) as usize];
    let mean = codes.iter().map(|&c| f32::from(c)).sum::<f32>() / codes.len() as f32;
    // One code of sRGB rounding (the GPU encodes in hardware, the oracle in Rust).
    assert!(
        p995 <= 1 && mean <= 0.25,
        "mean {mean} codes, p99.5 {p995} codes over {} pixels; {}",
        codes.len(),
        save_failure("opengl-fixed-function", &actual, Some(&expected))
    );
}
