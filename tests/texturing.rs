//! Textures, their composition with the lit colour and with the background, the
//! environment, glass and the backdrop: the GPU against the CPU reference and against
//! values computed here.

mod common;

use std::sync::Arc;

use common::{facing_quad, gpu, save_failure};
use glam::{Mat4, Vec3};
use shadelab::scene::{
    Background, Brdf, Camera, ColorSpace, EnvironmentMap, Filter, Material, Sampling, SceneObject,
    Shape, Sky, Texture, TextureBlend, TextureMap, Wrap,
};
use shadelab::{Image, PixelFormat, Scene};

fn assets() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets")
}

fn texture(name: &str) -> Arc<Texture> {
    Arc::new(Texture::load(&assets().join(name), ColorSpace::Srgb).unwrap())
}

/// An unlit surface showing its texture: ambient light 1 on ka = 1.
fn textured(map: Option<TextureMap>, blend: TextureBlend) -> Material {
    Material {
        ambient: Vec3::ONE,
        diffuse_map: map,
        blend,
        ..Material::new("textured", Brdf::Lambert)
    }
}

fn map(texture: &Arc<Texture>, filter: Filter) -> TextureMap {
    TextureMap {
        texture: Arc::clone(texture),
        sampling: Sampling {
            filter,
            wrap: Wrap::Repeat,
            anisotropy: 1.0,
        },
    }
}

/// The largest per-channel difference between two pictures, over all pixels.
fn worst_difference(a: &Image, b: &Image) -> (f32, (u32, u32)) {
    let mut worst = (0.0f32, (0, 0));
    for y in 0..a.height() {
        for x in 0..a.width() {
            let (pa, pb) = (a.linear(x, y), b.linear(x, y));
            let d = (0..3).map(|c| (pa[c] - pb[c]).abs()).fold(0.0, f32::max);
            if d > worst.0 {
                worst = (d, (x, y));
            }
        }
    }
    worst
}

#[test]
fn nearest_sampling_shows_each_texel_exactly() {
    // 128 pixels across a 64-texel checker: every pixel centre falls a quarter texel
    // from the texel's edge, so each pixel shows one texel, the same on both backends.
    let checker = texture("textures/checker.png");
    let scene = facing_quad(
        128,
        textured(Some(map(&checker, Filter::Nearest)), TextureBlend::Modulate),
    );
    let gpu = gpu().render(&scene, PixelFormat::Srgb8);
    let cpu = shadelab::reference::render(&scene, PixelFormat::Srgb8).unwrap();
    let source = image::open(assets().join("textures/checker.png"))
        .unwrap()
        .into_rgba8();
    for y in 0..128 {
        for x in 0..128 {
            // Texel (2x, 2y) of the 256-texel image is at pixel (x, y).
            let texel = source.get_pixel(2 * x + 1, 2 * y + 1).0;
            let (g, c) = (gpu.srgb8(x, y), cpu.srgb8(x, y));
            assert_eq!(
                g[..3],
                c[..3],
                "pixel ({x}, {y}); {}",
                save_failure("nearest", &gpu, Some(&cpu))
            );
            // The texture's own code, up to the round trip through linear light.
            assert!(
                (0..3).all(|k| g[k].abs_diff(texel[k]) <= 1),
                "pixel ({x}, {y}): {g:?} vs texel {texel:?}"
            );
        }
    }
}

#[test]
fn bilinear_and_trilinear_sampling_agree_with_the_reference() {
    let checker = texture("textures/checker.png");
    let mut gpu = gpu();
    // 96 pixels across 256 texels (minified, between mip levels 1 and 2) and 400 across
    // them (magnified): the filters blend texels, with the GPU's own fixed-point
    // weights, so a fraction of a code apart.
    for (size, filter) in [
        (96, Filter::Linear),
        (96, Filter::Trilinear),
        (400, Filter::Linear),
        (400, Filter::Trilinear),
    ] {
        let scene = facing_quad(
            size,
            textured(Some(map(&checker, filter)), TextureBlend::Modulate),
        );
        let a = gpu.render(&scene, PixelFormat::LinearF32);
        let b = shadelab::reference::render(&scene, PixelFormat::LinearF32).unwrap();
        let (worst, at) = worst_difference(&a, &b);
        // Seen on lavapipe: 1.2e-3 bilinear, 5.7e-3 trilinear (the blitted levels).
        let allowed = if filter == Filter::Trilinear {
            0.01
        } else {
            0.003
        };
        assert!(
            worst <= allowed,
            "{filter} at {size}px: {worst} at {at:?}; {}",
            save_failure(&format!("{filter}-{size}"), &a, Some(&b))
        );
    }
}

/// A 64×64 texture of pseudo-random colours: every mip level is a real average.
fn noise_texture() -> Arc<Texture> {
    let mut state = 0x2545_f491_u32;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 17;
        state ^= state << 5;
        (state >> 24) as u8
    };
    let bytes: Vec<u8> = (0..64 * 64)
        .flat_map(|_| [next(), next(), next(), 255])
        .collect();
    Arc::new(Texture::from_rgba8("noise", 64, 64, bytes, ColorSpace::Srgb).unwrap())
}

#[test]
fn each_mip_level_is_the_average_of_the_level_above() {
    let noise = noise_texture();
    let chain = noise.mip_chain();
    assert_eq!(chain.len(), 7);
    let mut gpu = gpu();
    // Drawn at 64/2^k pixels across, the level of detail is exactly k and each pixel
    // centre lands on a texel centre of level k: the picture is that level.
    for (k, level) in chain.iter().enumerate().take(6) {
        let size = 64 >> k;
        let scene = facing_quad(
            size,
            textured(Some(map(&noise, Filter::Trilinear)), TextureBlend::Modulate),
        );
        let image = gpu.render(&scene, PixelFormat::Srgb8);
        let mut worst = 0;
        for y in 0..size {
            for x in 0..size {
                let want = level.at(i64::from(x), i64::from(y));
                let got = image.srgb8(x, y);
                for c in 0..3 {
                    worst = worst.max(got[c].abs_diff(shadelab::color::linear_to_srgb8(want[c])));
                }
            }
        }
        // The blits round each level to 8 bits before the next is made from it, as the
        // reference's chain does; a code apart where the two round differently.
        assert!(
            worst <= 1,
            "level {k}: {worst} codes from the reference chain"
        );
        if k > 0 {
            // And a level is the 2×2 average of the one above (in linear light).
            let above = &chain[k - 1];
            let t = level.at(1, 1);
            let parents = [(2, 2), (3, 2), (2, 3), (3, 3)].map(|(x, y)| above.at(x, y));
            for c in 0..3 {
                let mean = parents.iter().map(|p| p[c]).sum::<f32>() / 4.0;
                assert!(
                    (t[c] - mean).abs() < 0.01,
                    "level {k}: {} vs mean {mean}",
                    t[c]
                );
            }
        }
    }
}

/// A texture of one colour and alpha.
fn solid(rgba: [u8; 4]) -> Arc<Texture> {
    Arc::new(Texture::from_rgba8("solid", 4, 4, rgba.repeat(16), ColorSpace::Srgb).unwrap())
}

#[test]
fn each_composition_mode_joins_the_texture_as_the_lecture_says() {
    // Cm: an unlit surface whose light is ka·La = (0.6, 0.3, 0.1); Ct: one texture
    // colour with alpha 0.5, over a background Cb. Cf = F2(Cm, Ct), then
    // C = F1(Cf, Cb) = αf·Cf + (1 − αf)·Cb.
    let cm = Vec3::new(0.6, 0.3, 0.1);
    let tex = solid([188, 99, 224, 128]);
    let ct = Vec3::from(
        tex.texel(0, 0)[..3]
            .try_into()
            .map(|c: [f32; 3]| c)
            .unwrap(),
    );
    let at = tex.texel(0, 0)[3];
    let Background::Color(cb) = facing_quad(8, Material::default()).image.background else {
        unreachable!()
    };
    let cases = [
        (TextureBlend::Modulate, cm * ct, at),
        (TextureBlend::Replace, ct, at),
        (TextureBlend::Decal, cm.lerp(ct, at), 1.0),
        (TextureBlend::Albedo, cm * ct, at),
    ];
    let mut gpu = gpu();
    for (blend, cf, alpha) in cases {
        let mut material = textured(Some(map(&tex, Filter::Linear)), blend);
        material.ambient = cm;
        let scene = facing_quad(16, material);
        let a = gpu.render(&scene, PixelFormat::LinearF32);
        let b = shadelab::reference::render(&scene, PixelFormat::LinearF32).unwrap();
        let want = cf * alpha + cb * (1.0 - alpha);
        let got = a.linear(8, 8);
        let error = (Vec3::new(got[0], got[1], got[2]) - want)
            .abs()
            .max_element();
        assert!(error < 2e-3, "{blend}: {got:?} vs {want}");
        let (worst, at) = worst_difference(&a, &b);
        assert!(
            worst < 2e-3,
            "{blend}: backends differ by {worst} at {at:?}"
        );
    }
}

#[test]
fn a_half_transparent_surface_is_laid_over_what_is_behind_it() {
    // A red quad at half opacity in front of a blue one: (red + blue)/2 where they
    // overlap, whichever order the scene lists them in.
    let mut scene = facing_quad(32, Material::default());
    let front = Material {
        ambient: Vec3::new(1.0, 0.0, 0.0),
        opacity: 0.5,
        ..Material::new("front", Brdf::Lambert)
    };
    let back = Material {
        ambient: Vec3::new(0.0, 0.0, 1.0),
        ..Material::new("back", Brdf::Lambert)
    };
    scene.materials = vec![front, back];
    let quad = Arc::clone(&scene.objects[0].mesh);
    let facing = scene.objects[0].transform;
    scene.objects = vec![
        SceneObject {
            name: "front".into(),
            mesh: Arc::clone(&quad),
            transform: Mat4::from_translation(Vec3::Z * 0.5) * facing,
            material: 0,
        },
        SceneObject {
            name: "back".into(),
            mesh: quad,
            transform: facing,
            material: 1,
        },
    ];
    let a = gpu().render(&scene, PixelFormat::LinearF32);
    let b = shadelab::reference::render(&scene, PixelFormat::LinearF32).unwrap();
    for image in [&a, &b] {
        let p = image.linear(16, 16);
        assert!(
            (p[0] - 0.5).abs() < 1e-3 && p[1].abs() < 1e-3 && (p[2] - 0.5).abs() < 1e-3,
            "{p:?}"
        );
    }
    assert!(worst_difference(&a, &b).0 < 1e-3);
}

fn sphere_in(background: Background, material: Material) -> Scene {
    let mut scene = common::sphere_scene(64, vec![]);
    scene.image.background = background;
    scene.materials = vec![material];
    scene.ambient_light = Vec3::ZERO;
    scene.objects[0].mesh = Arc::new(
        Shape::Sphere {
            stacks: 48,
            slices: 96,
        }
        .mesh(),
    );
    scene
}

/// Interior pixels of a sphere scene (as tests/backends.rs), and its background.
fn agree_away_from_the_silhouette(name: &str, scene: &Scene, tolerance: f32) {
    let a = gpu().render(scene, PixelFormat::LinearF32);
    let b = shadelab::reference::render(scene, PixelFormat::LinearF32).unwrap();
    let mut errors = Vec::new();
    for y in 0..scene.image.height {
        for x in 0..scene.image.width {
            let near_rim = match common::sphere_hit(scene, x, y) {
                Some((_, cos)) => cos < 0.25,
                None => (-1..=1).any(|d: i32| {
                    common::sphere_hit(scene, (x as i32 + d).clamp(0, 63) as u32, y).is_some()
                }),
            };
            if !near_rim {
                let (pa, pb) = (a.linear(x, y), b.linear(x, y));
                errors.push((0..3).map(|c| (pa[c] - pb[c]).abs()).fold(0.0, f32::max));
            }
        }
    }
    // Where a mirror shows a sharp edge, the slightest difference in a normal moves
    // the edge by a fraction of a texel: a few pixels differ by much more than the
    // rest, so the bound is on the 99th percentile and the mean.
    errors.sort_by(f32::total_cmp);
    let p99 = errors[errors.len() * 99 / 100];
    let mean = errors.iter().sum::<f32>() / errors.len() as f32;
    assert!(
        p99 <= tolerance && mean <= tolerance / 4.0,
        "{name}: p99 {p99}, mean {mean} (tolerance {tolerance}); {}",
        save_failure(name, &a, Some(&b))
    );
}

/// How far two bilinear samples may differ where texels differ by `contrast`: the
/// GPU blends with weights of 8 fractional bits (llvmpipe's subTexelPrecisionBits),
/// the reference with exact ones.
fn bilinear_tolerance(contrast: f32) -> f32 {
    contrast / 256.0
}

#[test]
fn mirrors_and_glass_see_the_environment_map_as_the_reference_does() {
    // The checker as the surroundings: sharp edges everywhere, of contrast below 1,
    // which the curved mirror and the refraction bend into every direction. The bound:
    // twice the bilinear weights' rounding (seen: a 99th percentile of 5e-3, a mean
    // of 1e-3).
    let environment = Background::Map(EnvironmentMap::new(texture("textures/checker.png"), 1.0));
    let tolerance = 2.0 * bilinear_tolerance(1.0);
    let mirror = Material::new("mirror", Brdf::Mirror);
    agree_away_from_the_silhouette(
        "environment-mirror",
        &sphere_in(environment.clone(), mirror),
        tolerance,
    );
    let glass = Material::new("glass", Brdf::Glass);
    agree_away_from_the_silhouette(
        "environment-glass",
        &sphere_in(environment, glass),
        tolerance,
    );
    let glass = Material {
        ior: 1.33,
        ..Material::new("water", Brdf::Glass)
    };
    agree_away_from_the_silhouette(
        "sky-glass",
        &sphere_in(Background::Sky(Sky::default()), glass),
        1e-3,
    );
}

#[test]
fn glass_reflects_by_the_fresnel_equation_and_refracts_by_snells_law() {
    // Head on at the sphere's centre, the view ray is reflected straight back and
    // refracted straight on: F = ((η − 1)/(η + 1))², L = F·E(back) + (1 − F)·E(on).
    let back = Vec3::new(0.9, 0.2, 0.1);
    let on = Vec3::new(0.1, 0.3, 0.8);
    // A sky whose zenith is what lies straight on (−Z) is not possible; instead a
    // camera looking straight down at the sphere's top: back is up, on is down.
    let mut scene = sphere_in(
        Background::Sky(Sky {
            zenith: back,
            horizon: Vec3::splat(0.5),
            ground: on,
        }),
        Material {
            ior: 1.5,
            ..Material::new("glass", Brdf::Glass)
        },
    );
    scene.camera = Some(Camera {
        position: Vec3::new(0.0, 4.0, 0.0),
        target: Vec3::ZERO,
        up: Vec3::Z,
        fov_y_degrees: 30.0,
        near: 0.5,
        far: 10.0,
    });
    let image = gpu().render(&scene, PixelFormat::LinearF32);
    let f = (0.5f32 / 2.5).powi(2);
    let want = back * f + on * (1.0 - f);
    let got = image.linear(32, 32);
    assert!(
        (Vec3::new(got[0], got[1], got[2]) - want)
            .abs()
            .max_element()
            < 5e-3,
        "{got:?} vs {want}"
    );
}

#[test]
fn the_backdrop_and_the_environment_show_behind_the_objects() {
    let checker = texture("textures/checker.png");
    let mut scene = sphere_in(
        Background::Color(Vec3::ZERO),
        Material::new("m", Brdf::Lambert),
    );
    scene.image.backdrop = Some(Arc::clone(&checker));
    let a = gpu().render(&scene, PixelFormat::LinearF32);
    let b = shadelab::reference::render(&scene, PixelFormat::LinearF32).unwrap();
    // The red corner square of the checker sits at the picture's top left.
    let corner = a.linear(2, 2);
    assert!(corner[0] > 0.3 && corner[1] < 0.05, "{corner:?}");
    assert!(worst_difference(&a, &b).0 < 3e-3);
    scene.image.backdrop = None;
    scene.image.background =
        Background::Map(EnvironmentMap::new(texture("environments/sky.exr"), 2.0));
    let a = gpu().render(&scene, PixelFormat::LinearF32);
    let b = shadelab::reference::render(&scene, PixelFormat::LinearF32).unwrap();
    // At intensity 2 the sun is 40 against a sky of about 1.5.
    let (worst, at) = worst_difference(&a, &b);
    assert!(
        worst <= bilinear_tolerance(40.0),
        "{worst} at {at:?}; {}",
        save_failure("environment-background", &a, Some(&b))
    );
}
