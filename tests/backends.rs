//! Every reflection model under every shading mode, rendered on the GPU (lavapipe)
//! and by the CPU reference; the two pictures must agree.

mod common;

use std::sync::Arc;

use common::agreement::{agreement, assert_backends_agree, interior};
use common::{gpu, point_light, save_failure};
use glam::{Mat4, Vec3};
use shadelab::scene::{
    Attenuation, Background, Brdf, Camera, Component, ImageSettings, Light, LightKind, Material,
    SceneObject, Shading, Shape, Sky,
};
use shadelab::{Image, PixelFormat, Scene};

const SIZE: u32 = 80;

/// A moderately tessellated sphere, so flat and Gouraud shading differ visibly from
/// Phong shading, under a sky and three kinds of light.
fn matrix_scene(brdf: Brdf, shading: Shading) -> Scene {
    let mut material = Material::new("m", brdf);
    material.shading = shading;
    material.diffuse = Vec3::new(0.75, 0.45, 0.25);
    material.ambient = Vec3::new(0.6, 0.5, 0.4);
    material.specular = if brdf == Brdf::Mirror {
        Vec3::new(0.9, 0.85, 0.8)
    } else {
        Vec3::new(0.4, 0.45, 0.5)
    };
    material.shininess = 24.0;
    material.roughness = 0.45;
    material.metallic = if brdf == Brdf::CookTorrance { 0.3 } else { 0.0 };
    material.alpha_x = 0.35;
    material.alpha_y = 0.12;
    material.sigma = 0.5;
    Scene {
        image: ImageSettings {
            width: SIZE,
            height: SIZE,
            background: Background::Sky(Sky::default()),
            msaa: 1,
            exposure: 1.0,
            component: Component::All,
            ..ImageSettings::default()
        },
        camera: Some(Camera {
            position: Vec3::new(0.0, 0.0, 3.5),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fov_y_degrees: 40.0,
            near: 0.5,
            far: 10.0,
        }),
        ambient_light: Vec3::new(0.06, 0.07, 0.09),
        lights: Some(vec![
            point_light(
                Vec3::new(2.5, 3.0, 4.0),
                Vec3::new(1.0, 0.95, 0.9),
                1.8,
                Attenuation {
                    k0: 1.0,
                    k1: 0.05,
                    k2: 0.02,
                },
            ),
            Light {
                color: Vec3::new(0.4, 0.6, 1.0),
                intensity: 2.0,
                ..Light::new(LightKind::Spot {
                    position: Vec3::new(-3.0, 0.5, 2.5),
                    direction: Vec3::new(1.0, -0.1, -0.9),
                    cutoff_degrees: 18.0,
                    exponent: 6.0,
                })
            },
            Light {
                color: Vec3::new(0.9, 0.5, 0.3),
                intensity: 0.4,
                ..Light::new(LightKind::Directional {
                    direction: Vec3::new(0.2, 1.0, -0.3),
                })
            },
        ]),
        materials: vec![material],
        objects: vec![SceneObject {
            name: "sphere".into(),
            mesh: Arc::new(
                Shape::Sphere {
                    stacks: 24,
                    slices: 48,
                }
                .mesh(),
            ),
            transform: Mat4::IDENTITY,
            material: 0,
        }],
    }
}

#[test]
fn every_model_and_shading_mode_agrees_with_the_cpu_reference() {
    let mut gpu = gpu();
    for brdf in Brdf::ALL {
        let mut pictures = Vec::new();
        for shading in Shading::ALL {
            let scene = matrix_scene(brdf, shading);
            pictures.push(assert_backends_agree(
                &mut gpu,
                &scene,
                PixelFormat::LinearF32,
                &format!("matrix-{brdf}-{shading}"),
            ));
        }
        // The modes must really differ, or the comparison above proves little: flat
        // from both others everywhere, Gouraud from Phong where a highlight falls
        // between vertices (a diffuse lobe, or a mirror or glass seeing a smooth sky,
        // interpolates
        // almost exactly).
        let pixels = interior(&matrix_scene(brdf, Shading::Phong));
        let [flat, gouraud, phong] = [&pictures[0], &pictures[1], &pictures[2]];
        for other in [gouraud, phong] {
            let a = agreement(flat, other, &pixels);
            assert!(
                a.mean > 2e-3,
                "{brdf}: flat shading looks like smooth shading (mean {})",
                a.mean
            );
        }
        if !matches!(brdf, Brdf::Lambert | Brdf::OrenNayar)
            && brdf.family() != shadelab::scene::Family::Environment
        {
            let a = agreement(gouraud, phong, &pixels);
            assert!(
                a.worst > 0.02,
                "{brdf}: Gouraud and Phong shading look alike (worst {})",
                a.worst
            );
        }
    }
}

#[test]
fn every_component_and_debug_view_agrees_with_the_cpu_reference() {
    let mut gpu = gpu();
    for brdf in [Brdf::BlinnPhong, Brdf::CookTorrance, Brdf::Mirror] {
        for component in Component::ALL {
            for shading in Shading::ALL {
                let mut scene = matrix_scene(brdf, shading);
                scene.image.component = component;
                let name = format!("component-{brdf}-{}-{shading}", component.name());
                assert_backends_agree(&mut gpu, &scene, PixelFormat::LinearF32, &name);
            }
        }
    }
}

#[test]
fn models_differ_from_each_other() {
    // Every model draws its own picture: no two share one by accident (say, a model
    // falling through to the default branch of the shader's switch).
    let mut gpu = gpu();
    let pictures: Vec<Image> = Brdf::ALL
        .iter()
        .map(|&b| gpu.render(&matrix_scene(b, Shading::Phong), PixelFormat::LinearF32))
        .collect();
    let pixels = interior(&matrix_scene(Brdf::Lambert, Shading::Phong));
    for i in 0..pictures.len() {
        for j in i + 1..pictures.len() {
            let a = agreement(&pictures[i], &pictures[j], &pixels);
            assert!(
                a.worst > 0.01,
                "{} and {} render alike",
                Brdf::ALL[i],
                Brdf::ALL[j]
            );
        }
    }
}

#[test]
fn eight_bit_output_agrees_including_clamped_gouraud_vertices() {
    // The classic models saturate here: Gouraud clamps each vertex colour to [0, 1]
    // on an 8-bit target, on both backends, before interpolating.
    let mut gpu = gpu();
    for brdf in [Brdf::BlinnPhong, Brdf::Phong, Brdf::CookTorrance] {
        for shading in Shading::ALL {
            let mut scene = matrix_scene(brdf, shading);
            scene.lights.as_mut().unwrap()[0].intensity = 4.0;
            let name = format!("srgb-{brdf}-{shading}");
            let actual = gpu.render(&scene, PixelFormat::Srgb8);
            let expected = shadelab::reference::render(&scene, PixelFormat::Srgb8).unwrap();
            // Codes, not radiance: the GPU encodes sRGB in hardware, the reference in
            // Rust; one code of rounding apart at most, but for 0.5% of the pixels.
            let mut codes: Vec<u8> = interior(&scene)
                .iter()
                .map(|&(x, y)| {
                    let (a, b) = (actual.srgb8(x, y), expected.srgb8(x, y));
                    (0..3).map(|c| a[c].abs_diff(b[c])).max().unwrap()
                })
                .collect();
            codes.sort();
            let p995 = codes[(codes.len() as f32 * 0.995) as usize];
            assert!(
                p995 <= 1,
                "{name}: p99.5 {p995} codes; {}",
                save_failure(&name, &actual, Some(&expected))
            );
            if brdf == Brdf::BlinnPhong && shading == Shading::Gouraud {
                // Clamping before interpolating shows: the float picture, clamped after
                // interpolation, is brighter around the saturated vertices.
                let float = gpu.render(&scene, PixelFormat::LinearF32);
                let brighter = interior(&scene)
                    .iter()
                    .filter(|&&(x, y)| {
                        float.srgb8(x, y)[1] >= actual.srgb8(x, y)[1].saturating_add(3)
                    })
                    .count();
                assert!(
                    brighter > 20,
                    "only {brighter} pixels show the per-vertex clamp"
                );
            }
        }
    }
}

/// Every number of lights, from one to `MAX_LIGHTS`, lit per fragment and per vertex,
/// agrees with the CPU reference: the mesh shaders are compiled for a few bounds on
/// the light slots (`LIGHT_SLOT_BOUNDS`) and a pipeline takes the fewest that hold its
/// lights, so each count must find every one of its lights in the module it gets.
/// Each light added changes the picture, so a slot left out cannot pass unseen.
#[test]
fn every_light_count_agrees_with_the_cpu_reference() {
    let mut gpu = gpu();
    for shading in [Shading::Phong, Shading::Gouraud] {
        let mut previous: Option<Image> = None;
        for count in 1..=shadelab::scene::MAX_LIGHTS {
            let mut scene = matrix_scene(Brdf::BlinnPhong, shading);
            scene.image.background = Background::Color(Vec3::ZERO);
            let lights = (0..count)
                .map(|j| {
                    // A ring in front of the sphere, each light its own colour.
                    let angle = j as f32 * std::f32::consts::TAU / 8.0;
                    let hue = Vec3::new(
                        0.5 + 0.5 * angle.cos(),
                        0.5 + 0.5 * (angle + 2.1).cos(),
                        0.5 + 0.5 * (angle + 4.2).cos(),
                    );
                    let position = Vec3::new(2.5 * angle.cos(), 2.5 * angle.sin(), 2.5);
                    point_light(position, hue, 0.5, Attenuation::NONE)
                })
                .collect();
            scene.lights = Some(lights);
            let name = format!("lights-{count}-{shading}");
            let picture = assert_backends_agree(&mut gpu, &scene, PixelFormat::LinearF32, &name);
            if let Some(previous) = &previous {
                let a = agreement(&picture, previous, &interior(&scene));
                assert!(
                    a.mean > 1e-3,
                    "{name}: the last light changes nothing (mean {})",
                    a.mean
                );
            }
            previous = Some(picture);
        }
    }
}
