//! Renders on lavapipe (or whatever device is picked) under the validation layer and
//! checks the pictures against analytic values.

mod common;

use common::{blinn_phong, gpu, point_light, save_failure, sphere_hit, sphere_scene};
use glam::Vec3;
use shadelab::image::Pixels;
use shadelab::scene::{Attenuation, Light, LightKind};
use shadelab::{Image, PixelFormat};

/// Interior pixels are those whose ray meets the sphere at least this far inside the
/// silhouette (cosine between normal and view direction): near the rim the polygonal
/// outline of the tessellated sphere departs from the true one.
const INTERIOR_COS: f32 = 0.3;

/// Largest difference allowed between the render and the analytic value, in linear
/// radiance (values here reach about 1.3). It covers the tessellation of a 96×192
/// sphere (positions within 1 − cos(π/192) ≈ 1.3e-4 of the true surface, interpolated
/// normals within about 1e-3 rad) amplified by the specular exponent 20; the error
/// seen on lavapipe is about 3e-4.
const ANALYTIC_TOLERANCE: f32 = 0.003;

/// An attenuated point light up and to the right, and a dim blue directional light
/// from the left that leaves part of the sphere with n·s < 0, where its specular term
/// must vanish.
fn analytic_lights() -> Vec<Light> {
    vec![
        point_light(
            Vec3::new(3.0, 4.0, 5.0),
            Vec3::new(1.0, 0.9, 0.8),
            1.6,
            Attenuation {
                k0: 1.0,
                k1: 0.05,
                k2: 0.01,
            },
        ),
        Light {
            color: Vec3::new(0.3, 0.4, 1.0),
            intensity: 0.5,
            ..Light::new(LightKind::Directional {
                direction: Vec3::new(1.0, -0.2, -0.3),
            })
        },
    ]
}

#[test]
fn sphere_matches_the_analytic_blinn_phong_value() {
    // A width whose rows are not a multiple of the readback buffer's row alignment,
    // and a non-square image: both the row padding and the aspect ratio must be right.
    let mut scene = sphere_scene(128, analytic_lights());
    scene.image.width = 150;
    scene.image.height = 122;
    let mut gpu = gpu();
    let image = gpu.render(&scene, PixelFormat::LinearF32);

    let mut expected = image.clone();
    let mut expected_pixels = match image.pixels() {
        Pixels::LinearF32(p) => p.clone(),
        Pixels::Srgb8(_) => unreachable!("rendered as linear float"),
    };
    let (mut checked, mut worst, mut worst_at) = (0, 0.0f32, (0, 0));
    for y in 0..image.height() {
        for x in 0..image.width() {
            let Some((p, cos_view)) = sphere_hit(&scene, x, y) else {
                continue;
            };
            if cos_view < INTERIOR_COS {
                continue;
            }
            let want = blinn_phong(&scene, p, p.normalize());
            let got = image.linear(x, y);
            let error = (Vec3::new(got[0], got[1], got[2]) - want)
                .abs()
                .max_element();
            if error > worst {
                (worst, worst_at) = (error, (x, y));
            }
            let i = 4 * (y * image.width() + x) as usize;
            expected_pixels[i..i + 3].copy_from_slice(&want.to_array());
            checked += 1;
        }
    }
    expected = Image::new(
        expected.width(),
        expected.height(),
        Pixels::LinearF32(expected_pixels),
    )
    .unwrap();
    assert!(checked > 3000, "only {checked} interior pixels");
    assert!(
        worst <= ANALYTIC_TOLERANCE,
        "largest error {worst} at {worst_at:?} exceeds {ANALYTIC_TOLERANCE}; {}",
        save_failure("analytic-blinn-phong", &image, Some(&expected))
    );
}

/// Mean linear luminance over a rectangle of pixels.
fn mean_luminance(image: &Image, xs: std::ops::Range<u32>, ys: std::ops::Range<u32>) -> f32 {
    let mut sum = 0.0;
    let mut count = 0;
    for y in ys {
        for x in xs.clone() {
            let [r, g, b, _] = image.linear(x, y);
            sum += 0.2126 * r + 0.7152 * g + 0.0722 * b;
            count += 1;
        }
    }
    sum / count as f32
}

#[test]
fn background_pixels_are_exactly_the_background_colour() {
    let scene = sphere_scene(64, analytic_lights());
    let background = common::BACKGROUND;
    let mut gpu = gpu();
    let linear = gpu.render(&scene, PixelFormat::LinearF32);
    let mut with_msaa = scene.clone();
    with_msaa.image.msaa = 4;
    let srgb = gpu.render(&with_msaa, PixelFormat::Srgb8);
    let want_srgb = background.to_array().map(shadelab::color::linear_to_srgb8);
    let mut checked = 0;
    for y in 0..64 {
        for x in 0..64 {
            // Pixels whose centre ray passes well clear of the sphere.
            let clear = (-1..=1).all(|dy: i32| {
                (-1..=1).all(|dx: i32| {
                    let (nx, ny) = (
                        (x as i32 + dx).clamp(0, 63) as u32,
                        (y as i32 + dy).clamp(0, 63) as u32,
                    );
                    sphere_hit(&scene, nx, ny).is_none()
                })
            });
            if !clear {
                continue;
            }
            checked += 1;
            let got = linear.linear(x, y);
            assert_eq!(
                got,
                [background.x, background.y, background.z, 1.0],
                "linear pixel ({x}, {y}); {}",
                save_failure("background-linear", &linear, None)
            );
            let got = srgb.srgb8(x, y);
            assert_eq!(
                got[..3],
                want_srgb,
                "sRGB pixel ({x}, {y}); {}",
                save_failure("background-srgb", &srgb, None)
            );
            assert_eq!(got[3], 255);
        }
    }
    assert!(checked > 1000, "only {checked} background pixels");
}

#[test]
fn a_light_up_and_to_the_right_lights_the_upper_right() {
    let light = point_light(Vec3::new(5.0, 5.0, 3.0), Vec3::ONE, 1.0, Attenuation::NONE);
    let mut scene = sphere_scene(64, vec![light]);
    scene.ambient_light = Vec3::ZERO;
    let image = gpu().render(&scene, PixelFormat::Srgb8);
    let upper_right = mean_luminance(&image, 32..64, 0..32);
    let lower_left = mean_luminance(&image, 0..32, 32..64);
    let upper_left = mean_luminance(&image, 0..32, 0..32);
    let lower_right = mean_luminance(&image, 32..64, 32..64);
    assert!(
        upper_right > 2.0 * upper_left.max(lower_right) && upper_left.min(lower_right) > lower_left,
        "quadrant luminance UR {upper_right}, UL {upper_left}, LR {lower_right}, LL {lower_left}; {}",
        save_failure("light-upper-right", &image, None)
    );
}

#[test]
fn png_and_exr_outputs_of_one_scene_agree() {
    let mut scene = sphere_scene(64, analytic_lights());
    let dir = common::output_dir();
    let mut gpu = gpu();
    for msaa in [1, 4] {
        scene.image.msaa = msaa;
        let png_path = dir.join(format!("agree-{msaa}x.png"));
        let exr_path = dir.join(format!("agree-{msaa}x.exr"));
        gpu.render(&scene, PixelFormat::Srgb8)
            .save(&png_path)
            .unwrap();
        gpu.render(&scene, PixelFormat::LinearF32)
            .save(&exr_path)
            .unwrap();
        let png = image::open(&png_path).unwrap().into_rgba8();
        let exr = image::open(&exr_path).unwrap().into_rgba32f();
        assert_eq!(png.dimensions(), exr.dimensions());
        let mut worst = 0;
        for (p, e) in png.pixels().zip(exr.pixels()) {
            for c in 0..3 {
                let encoded = shadelab::color::linear_to_srgb8(e.0[c]);
                worst = worst.max(p.0[c].abs_diff(encoded));
            }
        }
        // One code of rounding at most: the GPU encodes sRGB itself. With MSAA this
        // also holds at the silhouette because the resolve of an sRGB attachment
        // averages in linear space, as the float attachment's resolve does.
        assert!(
            worst <= 1,
            "{msaa}x MSAA: PNG and EXR differ by {worst} codes"
        );
    }
}

#[test]
fn the_image_has_the_requested_size() {
    let mut scene = sphere_scene(16, analytic_lights());
    let dir = common::output_dir();
    let mut gpu = gpu();
    // Odd, non-square sizes: rows of the readback buffer may carry padding.
    for (width, height) in [(37, 23), (1, 1), (96, 64)] {
        scene.image.width = width;
        scene.image.height = height;
        for format in [PixelFormat::Srgb8, PixelFormat::LinearF32] {
            let image = gpu.render(&scene, format);
            assert_eq!((image.width(), image.height()), (width, height));
            let path = dir.join(format!(
                "size-{width}x{height}.{}",
                if format == PixelFormat::Srgb8 {
                    "png"
                } else {
                    "exr"
                }
            ));
            image.save(&path).unwrap();
            let saved = image::open(&path).unwrap();
            assert_eq!(
                (saved.width(), saved.height()),
                (width, height),
                "{}",
                path.display()
            );
        }
    }
}

#[test]
fn exposure_scales_linear_radiance() {
    let mut scene = sphere_scene(32, analytic_lights());
    let mut gpu = gpu();
    let base = gpu.render(&scene, PixelFormat::LinearF32);
    scene.image.exposure = 2.5;
    let bright = gpu.render(&scene, PixelFormat::LinearF32);
    for y in 0..32 {
        for x in 0..32 {
            let (a, b) = (base.linear(x, y), bright.linear(x, y));
            for c in 0..3 {
                assert!(
                    (b[c] - 2.5 * a[c]).abs() <= 1e-5 * b[c].max(1.0),
                    "pixel ({x}, {y}): {a:?} → {b:?}"
                );
            }
        }
    }
}

#[test]
fn msaa_smooths_the_silhouette_and_is_capped_at_the_device_limit() {
    let mut scene = sphere_scene(48, analytic_lights());
    scene.lights = Some(vec![]);
    scene.ambient_light = Vec3::ONE;
    scene.materials[0].ambient = Vec3::ONE;
    scene.image.background = shadelab::scene::Background::Color(Vec3::ZERO);
    let mut gpu = gpu();
    // A white disc on black: without MSAA every pixel is 0 or 1.
    let aliased = gpu.render(&scene, PixelFormat::LinearF32);
    let partial = |image: &Image| {
        (0..48)
            .flat_map(|y| (0..48).map(move |x| (x, y)))
            .filter(|&(x, y)| {
                let v = image.linear(x, y)[0];
                v > 0.01 && v < 0.99
            })
            .count()
    };
    assert_eq!(partial(&aliased), 0);
    scene.image.msaa = 8;
    let samples = gpu.renderer().effective_msaa(8, PixelFormat::LinearF32);
    assert!([2, 4, 8].contains(&samples), "device offers no MSAA");
    let smooth = gpu.render(&scene, PixelFormat::LinearF32);
    let edge_pixels = partial(&smooth);
    assert!(
        edge_pixels > 40,
        "only {edge_pixels} partially covered pixels with {samples}x MSAA"
    );
}

#[test]
fn no_device_memory_outlives_a_frame() {
    let scene = sphere_scene(32, analytic_lights());
    let mut gpu = gpu();
    gpu.render(&scene, PixelFormat::Srgb8);
    assert_eq!(gpu.renderer().context().live_allocations(), 0);
}
