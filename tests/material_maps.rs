//! The glTF material model's terms — the base-colour map, the metallic-roughness map,
//! the normal map, ambient occlusion, the light a surface gives off, the alpha cutout
//! and opaque alpha — on the GPU against the CPU reference (the bounds of
//! `common::agreement`), each also against the same scene without it (so a term that
//! silently drew nothing would fail); and a normal map of one constant tilt against the
//! tilted normal it must give, in the normal view and lit.

mod common;

use std::sync::Arc;

use common::agreement::{Bounds, agreement, assert_backends_agree_within, interior};
use common::{facing_quad, gpu, point_light, save_failure, sphere_scene};
use glam::Vec3;
use shadelab::scene::{
    AlphaMode, Attenuation, Brdf, ColorSpace, Component, Filter, Light, LightKind, Material,
    NormalMap, OcclusionMap, Sampling, Shading, Texture, TextureBlend, TextureMap, Wrap,
};
use shadelab::{PixelFormat, Scene};

const SIZE: u32 = 64;

/// How closely the backends agree with texture maps in the picture: lavapipe decodes
/// sRGB texels with an approximation good to about 1e-3 of linear light (seen: a
/// base-colour map's cells off by up to 9.9e-4 throughout, a mean of 1.7e-4), where the
/// reference decodes exactly; the models' own bound (`common::agreement::MODELS`) is
/// ten times tighter in the mean.
const MAPS: Bounds = Bounds {
    mean: 5e-4,
    p995: 2e-3,
};

/// A `size`×`size` texture whose texel (x, y) is `texel(u, v)` at its centre.
fn pattern(
    name: &str,
    size: u32,
    space: ColorSpace,
    texel: impl Fn(f32, f32) -> [u8; 4],
) -> Arc<Texture> {
    let mut rgba = Vec::with_capacity((size * size * 4) as usize);
    for y in 0..size {
        for x in 0..size {
            let (u, v) = (
                (x as f32 + 0.5) / size as f32,
                (y as f32 + 0.5) / size as f32,
            );
            rgba.extend(texel(u, v));
        }
    }
    Arc::new(Texture::from_rgba8(name, size, size, rgba, space).unwrap())
}

fn map(texture: Arc<Texture>, filter: Filter) -> TextureMap {
    TextureMap {
        texture,
        sampling: Sampling {
            filter,
            wrap: Wrap::Repeat,
            anisotropy: 1.0,
        },
    }
}

fn byte(x: f32) -> u8 {
    (x.clamp(0.0, 1.0) * 255.0).round() as u8
}

/// Checkers of `n`×`n` cells over the texture.
fn checker(u: f32, v: f32, n: f32) -> bool {
    ((u * n).floor() + (v * n).floor()) as i32 % 2 == 0
}

/// A gold-ish Cook-Torrance metal-and-dielectric, as a glTF material would be read.
fn pbr() -> Material {
    Material {
        diffuse: Vec3::new(0.9, 0.7, 0.4),
        ambient: Vec3::new(0.9, 0.7, 0.4),
        metallic: 0.5,
        roughness: 0.5,
        ..Material::new("pbr", Brdf::CookTorrance)
    }
}

/// The unit sphere under a warm point light and a cool directional one, with more
/// ambient light than the common scene, so that occlusion shows.
fn scene(material: Material) -> Scene {
    let lights = vec![
        point_light(
            Vec3::new(3.0, 3.0, 4.0),
            Vec3::new(1.0, 0.9, 0.8),
            1.5,
            Attenuation::NONE,
        ),
        Light {
            kind: LightKind::Directional {
                direction: Vec3::new(0.5, -0.3, -1.0),
            },
            color: Vec3::new(0.5, 0.6, 1.0),
            intensity: 0.8,
            attenuation: Attenuation::NONE,
            shadows: false,
        },
    ];
    let mut scene = sphere_scene(SIZE, lights);
    scene.ambient_light = Vec3::splat(0.4);
    scene.materials = vec![material];
    scene
}

/// The bumps of a normal map: the normal tilted by a sine in u and a cosine in v.
fn bumps() -> Arc<Texture> {
    pattern("bumps", 64, ColorSpace::Linear, |u, v| {
        let n = Vec3::new(
            0.6 * (u * 8.0 * std::f32::consts::TAU).sin(),
            0.6 * (v * 6.0 * std::f32::consts::TAU).cos(),
            1.0,
        )
        .normalize();
        [
            byte(0.5 + 0.5 * n.x),
            byte(0.5 + 0.5 * n.y),
            byte(0.5 + 0.5 * n.z),
            255,
        ]
    })
}

/// Each term on its own and all together, with a name. The maps are read texel for
/// texel (nearest): a bilinear filter weighs texels with 8 fractional bits on the GPU
/// and exactly on the CPU (tests/texturing.rs bounds that), which would blur the
/// models' agreement this test checks. (`everything, filtered` is the one bilinear case.)
fn cases() -> Vec<(&'static str, Material)> {
    let nearest = Filter::Nearest;
    let base_color = map(
        pattern("base colour", 32, ColorSpace::Srgb, |u, v| {
            if checker(u, v, 8.0) {
                [230, 200, 120, 255]
            } else {
                [60, 120, 200, 255]
            }
        }),
        nearest,
    );
    let metallic_roughness = map(
        pattern("metallic-roughness", 32, ColorSpace::Linear, |u, v| {
            [
                0,
                byte(0.15 + 0.8 * u),
                if checker(u, v, 4.0) { 255 } else { 0 },
                255,
            ]
        }),
        nearest,
    );
    let occlusion = OcclusionMap {
        map: map(
            pattern("occlusion", 32, ColorSpace::Linear, |_, v| {
                [byte(0.1 + 0.9 * (v * 5.0).fract()), 0, 0, 255]
            }),
            nearest,
        ),
        strength: 0.8,
    };
    let emissive_map = map(
        pattern("emissive", 32, ColorSpace::Srgb, |u, v| {
            if checker(u, v, 6.0) {
                [255, 128, 0, 255]
            } else {
                [0, 0, 0, 255]
            }
        }),
        nearest,
    );
    // Alpha in large cells, read texel for texel: the cutout's edge is where the cells
    // change, not where a filter crosses the cutoff.
    let cutout = map(
        pattern("cutout", 16, ColorSpace::Srgb, |u, v| {
            [200, 180, 160, if checker(u, v, 4.0) { 255 } else { 40 }]
        }),
        Filter::Nearest,
    );
    let normal = NormalMap {
        map: map(bumps(), nearest),
        scale: 1.0,
    };
    let everything = Material {
        diffuse_map: Some(base_color.clone()),
        blend: TextureBlend::BaseColor,
        metallic_roughness_map: Some(metallic_roughness.clone()),
        normal_map: Some(normal.clone()),
        occlusion_map: Some(occlusion.clone()),
        emissive: Vec3::new(0.3, 0.2, 0.1),
        emissive_map: Some(emissive_map.clone()),
        ..pbr()
    };
    vec![
        (
            "base-colour map",
            Material {
                diffuse_map: Some(base_color.clone()),
                blend: TextureBlend::BaseColor,
                ..pbr()
            },
        ),
        (
            "base-colour map, Gouraud",
            Material {
                diffuse_map: Some(base_color),
                blend: TextureBlend::BaseColor,
                shading: Shading::Gouraud,
                ..pbr()
            },
        ),
        (
            "metallic-roughness map",
            Material {
                metallic_roughness_map: Some(metallic_roughness),
                metallic: 1.0,
                roughness: 1.0,
                ..pbr()
            },
        ),
        (
            "normal map",
            Material {
                normal_map: Some(normal.clone()),
                ..pbr()
            },
        ),
        (
            "normal map, half scale, Blinn-Phong",
            Material {
                normal_map: Some(NormalMap {
                    scale: 0.5,
                    ..normal
                }),
                ..common::test_material()
            },
        ),
        (
            "occlusion map",
            Material {
                occlusion_map: Some(occlusion),
                ..pbr()
            },
        ),
        (
            "emissive",
            Material {
                emissive: Vec3::new(0.2, 0.3, 0.4),
                ..pbr()
            },
        ),
        (
            "emissive map",
            Material {
                emissive: Vec3::new(0.8, 0.8, 0.8),
                emissive_map: Some(emissive_map),
                ..pbr()
            },
        ),
        (
            "alpha cutout",
            Material {
                diffuse_map: Some(cutout.clone()),
                blend: TextureBlend::BaseColor,
                alpha_mode: AlphaMode::Mask { cutoff: 0.5 },
                double_sided: true,
                ..pbr()
            },
        ),
        (
            "opaque alpha",
            Material {
                diffuse_map: Some(cutout),
                blend: TextureBlend::BaseColor,
                alpha_mode: AlphaMode::Opaque,
                ..pbr()
            },
        ),
        ("everything", everything),
    ]
}

#[test]
fn every_term_draws_on_the_gpu_as_the_cpu_reference_draws_it_and_changes_the_picture() {
    let mut gpu = gpu();
    let plain = gpu.render(&scene(pbr()), PixelFormat::LinearF32);
    for (name, material) in cases() {
        let label = name.replace([' ', ','], "-");
        let scene = scene(material);
        let actual =
            assert_backends_agree_within(&mut gpu, &scene, PixelFormat::LinearF32, &label, MAPS);
        // The term is there: the picture is not the plain material's.
        let changed = agreement(&actual, &plain, &interior(&scene));
        assert!(
            changed.mean > 5e-3,
            "{name}: hardly differs from the material without it (mean {}); {}",
            changed.mean,
            save_failure(&format!("{label}-unchanged"), &actual, Some(&plain))
        );
    }
    gpu.assert_clean();
}

#[test]
fn a_cutout_shows_what_is_behind_where_its_alpha_is_below_the_cutoff() {
    let mut gpu = gpu();
    let material = |name: &str| {
        cases()
            .into_iter()
            .find(|(n, _)| *n == name)
            .map(|(_, m)| m)
            .unwrap()
    };
    // Pixels of the sphere's silhouette that show the background: where a hole in the
    // near side lines up with a hole in the far side (the cutout is double-sided).
    let mut holes = |scene: &Scene| {
        let image = gpu.render(scene, PixelFormat::LinearF32);
        interior(scene)
            .into_iter()
            .filter(|&(x, y)| common::sphere_hit(scene, x, y).is_some())
            .filter(|&(x, y)| {
                let p = image.linear(x, y);
                (Vec3::new(p[0], p[1], p[2]) - common::BACKGROUND)
                    .abs()
                    .max_element()
                    < 1e-4
            })
            .count()
    };
    let cutout = holes(&scene(material("alpha cutout")));
    let opaque = holes(&scene(material("opaque alpha")));
    assert!(
        cutout > 20,
        "the cutout shows the background through {cutout} pixels"
    );
    assert_eq!(
        opaque, 0,
        "an opaque material with the same alpha has holes"
    );
    gpu.assert_clean();
}

/// The quad facing the camera (tangent +X, increasing v down the picture: the
/// bitangent −Y, so "up the image" is +Y), with a normal map of one constant texel.
fn tilted(texel: [u8; 4], scale: f32, component: Component) -> Scene {
    let normal_map = NormalMap {
        map: map(
            pattern("tilt", 4, ColorSpace::Linear, |_, _| texel),
            Filter::Nearest,
        ),
        scale,
    };
    let mut scene = facing_quad(
        16,
        Material {
            diffuse: Vec3::splat(0.8),
            ambient: Vec3::ZERO,
            normal_map: Some(normal_map),
            ..Material::new("tilted", Brdf::Lambert)
        },
    );
    scene.image.component = component;
    scene
}

#[test]
fn a_normal_map_of_one_tilt_gives_the_tilted_normal_in_view_and_in_light() {
    let mut gpu = gpu();
    let tilt = 30f32.to_radians();
    // Tilted towards +X (red) and then towards the top of the picture (green).
    for (texel, scale, name) in [
        (
            [
                byte(0.5 + 0.5 * tilt.sin()),
                128,
                byte(0.5 + 0.5 * tilt.cos()),
                255,
            ],
            1.0,
            "red",
        ),
        (
            [
                128,
                byte(0.5 + 0.5 * tilt.sin()),
                byte(0.5 + 0.5 * tilt.cos()),
                255,
            ],
            1.0,
            "green",
        ),
        (
            [
                byte(0.5 + 0.5 * tilt.sin()),
                128,
                byte(0.5 + 0.5 * tilt.cos()),
                255,
            ],
            0.5,
            "half",
        ),
    ] {
        // What the texel says, as stored: c = 2·q/255 − 1, x and y scaled; in the quad's
        // frame red is world +X, green world +Y (up), blue +Z (towards the eye).
        let unit = |q: u8| 2.0 * f32::from(q) / 255.0 - 1.0;
        let c = Vec3::new(unit(texel[0]), unit(texel[1]), unit(texel[2]));
        let expected = Vec3::new(c.x * scale, c.y * scale, c.z).normalize();
        let view = tilted(texel, scale, Component::Normal);
        let light_direction = Vec3::new(-0.6, -0.2, -1.0).normalize();
        let mut lit = tilted(texel, scale, Component::All);
        lit.lights = Some(vec![Light {
            kind: LightKind::Directional {
                direction: light_direction,
            },
            color: Vec3::ONE,
            intensity: 2.0,
            attenuation: Attenuation::NONE,
            shadows: false,
        }]);
        // Lambert: ρ/π · E · max(n·s, 0), s towards the light.
        let radiance = 0.8 / std::f32::consts::PI * 2.0 * expected.dot(-light_direction).max(0.0);
        for (backend, image_view, image_lit) in [
            (
                "gpu",
                gpu.render(&view, PixelFormat::LinearF32),
                gpu.render(&lit, PixelFormat::LinearF32),
            ),
            (
                "cpu",
                shadelab::reference::render(&view, PixelFormat::LinearF32).unwrap(),
                shadelab::reference::render(&lit, PixelFormat::LinearF32).unwrap(),
            ),
        ] {
            for y in 2..14 {
                for x in 2..14 {
                    let shown = Vec3::from_slice(&image_view.linear(x, y)[..3]);
                    let want = Vec3::splat(0.5) + 0.5 * expected;
                    assert!(
                        (shown - want).abs().max_element() < 1e-4,
                        "{name} {backend} ({x}, {y}): normal view {shown} ≠ {want}; {}",
                        save_failure(&format!("tilt-{name}-{backend}"), &image_view, None)
                    );
                    let shown = image_lit.linear(x, y)[0];
                    assert!(
                        (shown - radiance).abs() < 1e-4,
                        "{name} {backend} ({x}, {y}): lit {shown} ≠ {radiance}"
                    );
                }
            }
        }
    }
    gpu.assert_clean();
}

/// Writes a PNG of one texel, repeated, into `dir`.
fn write_png(dir: &std::path::Path, name: &str, texel: [u8; 4]) {
    image::RgbaImage::from_pixel(4, 4, image::Rgba(texel))
        .save(dir.join(name))
        .unwrap();
}

#[test]
fn an_mtl_material_reads_norm_map_bump_ke_and_map_ke() {
    let dir = common::output_dir().join("mtl-maps");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    // A quad facing +Z, u to the right and (OBJ's v up) v down the picture once read.
    std::fs::write(
        dir.join("quad.obj"),
        "mtllib quad.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\n\
         vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nusemtl tilted\nf 1/1 2/2 3/3\nf 1/1 3/3 4/4\n",
    )
    .unwrap();
    let tilt = [128, 200, 220, 255];
    write_png(&dir, "tilt.png", tilt);
    write_png(&dir, "glow.png", [255, 128, 0, 255]);
    for (statement, keyword) in [("norm tilt.png", "norm"), ("map_Bump tilt.png", "map_Bump")] {
        std::fs::write(
            dir.join("quad.mtl"),
            format!(
                "newmtl tilted\nKd 0.8 0.8 0.8\nKe 0.1 0.2 0.3\nmap_Ke glow.png\n{statement}\n"
            ),
        )
        .unwrap();
        std::fs::write(
            dir.join("scene.toml"),
            "ambient = [0, 0, 0]\n[image]\nwidth = 16\nheight = 16\nmsaa = 1\ncomponent = \"normal\"\n\
             [camera]\nposition = [0, 0, 2.7474774]\ntarget = [0, 0, 0]\nfov = 40\n\
             [[light]]\ntype = \"directional\"\ndirection = [0, 0, -1]\n\
             [[mesh]]\nfile = \"quad.obj\"\n",
        )
        .unwrap();
        let scene = Scene::load(dir.join("scene.toml")).unwrap();
        let m = &scene.materials[0];
        let normal = m.normal_map.as_ref().expect(keyword);
        assert_eq!(
            normal.map.texture.color_space,
            ColorSpace::Linear,
            "{keyword}"
        );
        assert_eq!(m.emissive, Vec3::new(0.1, 0.2, 0.3));
        let emissive_map = m.emissive_map.as_ref().expect("map_Ke");
        assert_eq!(emissive_map.texture.color_space, ColorSpace::Srgb);
        // In the normal view both backends show the map's normal: red along +X, green
        // up the picture (+Y), blue towards the eye.
        let unit = |q: u8| 2.0 * f32::from(q) / 255.0 - 1.0;
        let want = Vec3::splat(0.5)
            + 0.5 * Vec3::new(unit(tilt[0]), unit(tilt[1]), unit(tilt[2])).normalize();
        let mut gpu = gpu();
        for image in [
            gpu.render(&scene, PixelFormat::LinearF32),
            shadelab::reference::render(&scene, PixelFormat::LinearF32).unwrap(),
        ] {
            let shown = Vec3::from_slice(&image.linear(8, 8)[..3]);
            assert!(
                (shown - want).abs().max_element() < 1e-4,
                "{keyword}: {shown} ≠ {want}"
            );
        }
        gpu.assert_clean();
    }
}
