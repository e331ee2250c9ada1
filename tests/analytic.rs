//! The physically based models, the mirror and Phong's cut-off against values
//! computed here from their formulas, on the GPU.

mod common;

use std::f32::consts::PI;
use std::sync::Arc;

use common::{gpu, point_light, save_failure, sphere_hit, sphere_scene};
use glam::{Mat4, Vec3};
use shadelab::image::Pixels;
use shadelab::scene::{
    Attenuation, Background, Brdf, Component, Material, SceneObject, Shape, Sky,
};
use shadelab::{Image, PixelFormat, Scene};

/// Interior pixels: rays meeting the sphere at least this far inside its silhouette.
const INTERIOR_COS: f32 = 0.3;

/// A white light of intensity I at `LIGHT`, attenuated by 1/d²: the irradiance at a
/// point facing it is I/d².
const LIGHT: Vec3 = Vec3::new(2.0, 3.0, 4.0);
const INTENSITY: f32 = 12.0;

fn inverse_square_scene(material: Material) -> Scene {
    let light = point_light(
        LIGHT,
        Vec3::ONE,
        INTENSITY,
        Attenuation {
            k0: 0.0,
            k1: 0.0,
            k2: 1.0,
        },
    );
    let mut scene = sphere_scene(96, vec![light]);
    scene.ambient_light = Vec3::ZERO;
    scene.materials = vec![material];
    scene
}

/// Compares every interior pixel of `scene`'s render with `expected(p, n, s, v, d)`
/// (point on the unit sphere, its normal, unit vectors to the light and the eye,
/// distance to the light): |render − expected| ≤ tolerance·max(1, expected). The
/// relative part covers sharp highlights, where the 96×192 tessellation's normals
/// (within about 1e-3 rad of the sphere's) move values above 1 by a fraction of 1%.
fn assert_matches(
    name: &str,
    scene: &Scene,
    tolerance: f32,
    expected: impl Fn(Vec3, Vec3, Vec3, Vec3, f32) -> Vec3,
) {
    let image = common::gpu().render(scene, PixelFormat::LinearF32);
    let eye = scene.camera.unwrap().position;
    let mut want = match image.pixels() {
        Pixels::LinearF32(p) => p.clone(),
        Pixels::Srgb8(_) => unreachable!(),
    };
    let (mut worst, mut at, mut checked) = (0.0f32, (0, 0), 0);
    for y in 0..image.height() {
        for x in 0..image.width() {
            let Some((p, cos_view)) = sphere_hit(scene, x, y) else {
                continue;
            };
            if cos_view < INTERIOR_COS {
                continue;
            }
            let n = p.normalize();
            let d = (LIGHT - p).length();
            let value = expected(p, n, (LIGHT - p) / d, (eye - p).normalize(), d);
            let got = image.linear(x, y);
            let error = (Vec3::new(got[0], got[1], got[2]) - value)
                .abs()
                .max_element()
                / value.max_element().max(1.0);
            if error > worst {
                (worst, at) = (error, (x, y));
            }
            let i = 4 * (y * image.width() + x) as usize;
            want[i..i + 3].copy_from_slice(&value.to_array());
            checked += 1;
        }
    }
    assert!(checked > 1500, "{name}: only {checked} interior pixels");
    let expected = Image::new(image.width(), image.height(), Pixels::LinearF32(want)).unwrap();
    assert!(
        worst <= tolerance,
        "{name}: error {worst} at {at:?} exceeds {tolerance}; {}",
        save_failure(name, &image, Some(&expected))
    );
}

fn material(brdf: Brdf) -> Material {
    Material {
        diffuse: Vec3::new(0.8, 0.5, 0.3),
        ..Material::new("m", brdf)
    }
}

#[test]
fn lambert_is_rho_over_pi_times_irradiance() {
    let m = material(Brdf::Lambert);
    let rho = m.diffuse;
    // L = ρ/π · I·cos θ / d²
    assert_matches(
        "analytic-lambert",
        &inverse_square_scene(m),
        2e-4,
        |_, n, s, _, d| rho / PI * INTENSITY * n.dot(s).max(0.0) / (d * d),
    );
}

#[test]
fn oren_nayar_at_zero_roughness_is_lambert() {
    let mut gpu = gpu();
    let mut rough = material(Brdf::OrenNayar);
    rough.sigma = 0.0;
    let a = gpu.render(&inverse_square_scene(rough), PixelFormat::LinearF32);
    let b = gpu.render(
        &inverse_square_scene(material(Brdf::Lambert)),
        PixelFormat::LinearF32,
    );
    let (Pixels::LinearF32(pa), Pixels::LinearF32(pb)) = (a.pixels(), b.pixels()) else {
        unreachable!()
    };
    let worst = pa
        .iter()
        .zip(pb)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f32::max);
    assert!(
        worst < 1e-6,
        "Oren-Nayar at σ = 0 differs from Lambert by {worst}"
    );
    // And roughness changes the picture: the sphere flattens towards the rim.
    let mut rougher = material(Brdf::OrenNayar);
    rougher.sigma = 0.8;
    let c = gpu.render(&inverse_square_scene(rougher), PixelFormat::LinearF32);
    let Pixels::LinearF32(pc) = c.pixels() else {
        unreachable!()
    };
    assert!(pa.iter().zip(pc).any(|(x, y)| (x - y).abs() > 0.01));
}

/// GGX distribution and the height-correlated Smith masking-shadowing of the modern
/// Cook-Torrance, from the polar angles.
fn ggx_d(alpha: f32, cos_h: f32) -> f32 {
    let tan2 = (1.0 - cos_h * cos_h) / (cos_h * cos_h);
    alpha * alpha / (PI * cos_h.powi(4) * (alpha * alpha + tan2).powi(2))
}

fn smith_g(alpha: f32, cos_i: f32, cos_o: f32) -> f32 {
    let lambda = |c: f32| {
        let tan2 = (1.0 - c * c) / (c * c);
        (-1.0 + (1.0 + alpha * alpha * tan2).sqrt()) / 2.0
    };
    1.0 / (1.0 + lambda(cos_i) + lambda(cos_o))
}

/// F = 1: a metal whose base colour is white has F0 = 1, and then neither Schlick's
/// approximation nor the Fresnel equation reflect less; the diffuse lobe vanishes.
fn mirror_white_metal(brdf: Brdf, roughness: f32) -> Material {
    Material {
        diffuse: Vec3::ONE,
        metallic: 1.0,
        roughness,
        ..Material::new("m", brdf)
    }
}

#[test]
fn cook_torrance_with_f_one_is_d_g_over_four_cosines() {
    for roughness in [0.35, 0.7] {
        let alpha = roughness * roughness;
        let scene = inverse_square_scene(mirror_white_metal(Brdf::CookTorrance, roughness));
        // L = D·G/(4·cos θi·cos θo) · I·cos θi/d²
        assert_matches(
            &format!("analytic-cook-torrance-{roughness}"),
            &scene,
            3e-3,
            |_, n, s, v, d| {
                let h = (s + v).normalize();
                let (cos_i, cos_o) = (n.dot(s), n.dot(v));
                if cos_i <= 0.0 {
                    return Vec3::ZERO;
                }
                let f =
                    ggx_d(alpha, n.dot(h)) * smith_g(alpha, cos_i, cos_o) / (4.0 * cos_i * cos_o);
                Vec3::splat(f * INTENSITY * cos_i / (d * d))
            },
        );
    }
}

#[test]
fn original_cook_torrance_with_f_one_is_beckmann_d_times_v_cavity_g() {
    let roughness = 0.6;
    let m = roughness * roughness;
    let scene = inverse_square_scene(mirror_white_metal(Brdf::CookTorranceBeckmann, roughness));
    assert_matches(
        "analytic-cook-torrance-beckmann",
        &scene,
        3e-3,
        |_, n, s, v, d| {
            let h = (s + v).normalize();
            let (cos_i, cos_o, cos_h, v_h) = (n.dot(s), n.dot(v), n.dot(h), v.dot(h));
            if cos_i <= 0.0 {
                return Vec3::ZERO;
            }
            let tan2 = (1.0 - cos_h * cos_h) / (cos_h * cos_h);
            let dist = (-tan2 / (m * m)).exp() / (PI * m * m * cos_h.powi(4));
            let g = (2.0 * cos_h * cos_o / v_h)
                .min(2.0 * cos_h * cos_i / v_h)
                .min(1.0);
            Vec3::splat(dist * g / (4.0 * cos_i * cos_o) * INTENSITY * cos_i / (d * d))
        },
    );
}

#[test]
fn a_mirror_sphere_shows_the_sky_it_reflects() {
    let sky = Sky {
        zenith: Vec3::new(0.1, 0.3, 0.9),
        horizon: Vec3::new(0.9, 0.9, 0.8),
        ground: Vec3::new(0.3, 0.2, 0.1),
    };
    let mut scene = inverse_square_scene(Material {
        specular: Vec3::new(0.9, 0.8, 0.7),
        ..Material::new("mirror", Brdf::Mirror)
    });
    scene.image.background = Background::Sky(sky);
    let ks = scene.materials[0].specular;
    let environment = scene.image.background.clone();
    assert_matches("analytic-mirror", &scene, 2e-3, |_, n, _, v, _| {
        // The reflected view ray r = 2(n·v)n − v, and the sky along it.
        let r = 2.0 * n.dot(v) * n - v;
        let y = r.normalize().y;
        let seen = if y >= 0.0 {
            sky.horizon + (sky.zenith - sky.horizon) * y
        } else {
            sky.horizon + (sky.ground - sky.horizon) * -y
        };
        assert_eq!(environment.radiance(r), seen);
        ks * seen
    });
}

/// A large plane seen at a slant, lit by a point light close to it: the lecture's
/// picture of Phong's specular cut-off at shininess 1.
fn cut_off_scene(brdf: Brdf) -> Scene {
    let mut scene = sphere_scene(
        96,
        vec![point_light(
            Vec3::new(0.0, 0.35, -1.0),
            Vec3::ONE,
            1.0,
            Attenuation::NONE,
        )],
    );
    scene.objects = vec![SceneObject {
        name: "plane".into(),
        mesh: Arc::new(
            Shape::Plane {
                size: 8.0,
                segments: 1,
            }
            .mesh(),
        ),
        transform: Mat4::IDENTITY,
        material: 0,
    }];
    scene.camera = Some(shadelab::scene::Camera {
        position: Vec3::new(0.0, 1.0, 2.5),
        target: Vec3::new(0.0, 0.0, -1.0),
        up: Vec3::Y,
        fov_y_degrees: 60.0,
        near: 0.1,
        far: 20.0,
    });
    scene.materials = vec![Material {
        specular: Vec3::ONE,
        shininess: 1.0,
        ..Material::new("plane", brdf)
    }];
    scene.image.component = Component::Specular;
    scene
}

#[test]
fn phong_highlight_is_cut_off_where_the_reflection_turns_away_from_the_eye() {
    let mut gpu = gpu();
    let phong_scene = cut_off_scene(Brdf::Phong);
    let phong = gpu.render(&phong_scene, PixelFormat::LinearF32);
    let blinn = gpu.render(&cut_off_scene(Brdf::BlinnPhong), PixelFormat::LinearF32);
    let camera = phong_scene.camera.unwrap();
    let light = Vec3::new(0.0, 0.35, -1.0);
    let inverse = (camera.projection(1.0) * camera.view()).inverse();
    let (mut cut, mut lit, mut worst) = (0, 0, 0.0f32);
    for y in 0..96 {
        for x in 0..96 {
            let ndc = |c: u32| (c as f32 + 0.5) / 96.0 * 2.0 - 1.0;
            let near = inverse.project_point3(Vec3::new(ndc(x), ndc(y), 0.0));
            let far = inverse.project_point3(Vec3::new(ndc(x), ndc(y), 1.0));
            let dir = (far - near).normalize();
            if dir.y >= -1e-3 {
                continue; // the ray misses the plane
            }
            let p = camera.position + dir * (-camera.position.y / dir.y);
            if p.x.abs() > 3.9 || p.z.abs() > 3.9 {
                continue;
            }
            let (n, s, v) = (
                Vec3::Y,
                (light - p).normalize(),
                (camera.position - p).normalize(),
            );
            let r_dot_v = (2.0 * n.dot(s) * n - s).dot(v);
            let got = phong.linear(x, y)[0];
            // ks·max(r·v, 0)^1, exactly zero past the cut-off.
            worst = worst.max((got - r_dot_v.max(0.0)).abs());
            if r_dot_v < -0.01 {
                assert_eq!(
                    got, 0.0,
                    "pixel ({x}, {y}) past the cut-off (r·v = {r_dot_v})"
                );
                // Blinn-Phong's half vector still sees a highlight there.
                assert!(
                    blinn.linear(x, y)[0] > 0.0,
                    "Blinn-Phong is dark at ({x}, {y})"
                );
                cut += 1;
            } else if r_dot_v > 0.01 {
                assert!(got > 0.0, "pixel ({x}, {y}) inside the highlight is dark");
                lit += 1;
            }
        }
    }
    assert!(
        cut > 1000 && lit > 1000,
        "the picture must show both sides of the cut-off: {cut} cut, {lit} lit"
    );
    assert!(
        worst < 1e-3,
        "Phong specular differs from ks·max(r·v, 0) by {worst}; {}",
        save_failure("cut-off", &phong, None)
    );
}
