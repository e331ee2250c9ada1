//! The scene file format: the documented example parses to what the documentation
//! says, and mistakes are refused with the file and the key named.

use std::path::Path;

use glam::Vec3;
use shadelab::Scene;
use shadelab::scene::{Attenuation, Background, Brdf, LightKind, Shading};

fn parse(text: &str) -> Result<Scene, String> {
    Scene::from_toml(text, Path::new("assets/scenes/test.toml")).map_err(|e| e.to_string())
}

/// The first ```toml block of docs/scene-format.md.
fn documented_example() -> String {
    let doc = include_str!("../docs/scene-format.md");
    let start = doc.find("```toml\n").expect("the doc has a toml example") + "```toml\n".len();
    let end = start + doc[start..].find("```").expect("the example ends");
    doc[start..end].to_owned()
}

#[test]
fn the_documented_example_means_what_the_documentation_says() {
    let scene = parse(&documented_example()).unwrap();
    assert_eq!(scene.ambient_light, Vec3::new(0.05, 0.05, 0.06));
    assert_eq!(
        (scene.image.width, scene.image.height, scene.image.msaa),
        (960, 400, 4)
    );
    let camera = scene.camera.unwrap();
    assert_eq!(camera.position, Vec3::new(0.0, 1.2, 7.5));
    assert_eq!(
        (camera.fov_y_degrees, camera.near, camera.far),
        (30.0, 0.1, 100.0)
    );
    let lights = scene.lights.as_ref().unwrap();
    assert_eq!(lights.len(), 3);
    assert_eq!(
        lights[0].kind,
        LightKind::Point {
            position: Vec3::new(3.0, 4.0, 5.0)
        }
    );
    assert_eq!(
        lights[0].attenuation,
        Attenuation {
            k0: 1.0,
            k1: 0.02,
            k2: 0.005
        }
    );
    assert_eq!(lights[0].radiance(), Vec3::new(1.0, 0.92, 0.8) * 1.4);
    assert!(matches!(lights[1].kind, LightKind::Directional { .. }));
    assert_eq!(lights[1].attenuation, Attenuation::NONE);
    assert_eq!(
        lights[2].kind,
        LightKind::Spot {
            position: Vec3::new(-3.0, 4.0, 2.0),
            direction: Vec3::new(0.5, -1.0, -0.4),
            cutoff_degrees: 25.0,
            exponent: 8.0
        }
    );
    assert_eq!(scene.image.component, shadelab::scene::Component::All);
    let glossy = &scene.materials[scene.objects[0].material];
    assert_eq!((glossy.name.as_str(), glossy.shininess), ("glossy", 256.0));
    assert_eq!(
        (glossy.brdf, glossy.shading),
        (Brdf::BlinnPhong, Shading::Phong)
    );
    let gold = scene.materials.iter().find(|m| m.name == "gold").unwrap();
    assert_eq!(
        (gold.brdf, gold.diffuse, gold.metallic, gold.roughness),
        (Brdf::CookTorrance, Vec3::new(1.0, 0.76, 0.38), 1.0, 0.3)
    );
    // Scale, then rotation about Y by 30°, then translation: +X ends at (2.4 + cos 30°, 0, -sin 30°).
    let moved = scene.objects[0].transform.transform_point3(Vec3::X);
    let expected = Vec3::new(
        2.4 + 30f32.to_radians().cos(),
        0.0,
        -(30f32.to_radians().sin()),
    );
    assert!((moved - expected).length() < 1e-5, "{moved} != {expected}");

    // The keys of textures, shadows, normals and glass.
    assert_eq!(
        (scene.image.wireframe, scene.image.shadow_map_size),
        (false, 1024)
    );
    assert!(lights[2].shadows && !lights[1].shadows);
    let crate_material = &scene.materials[scene.objects[1].material];
    let map = crate_material.diffuse_map.as_ref().unwrap();
    assert_eq!((map.texture.width, map.texture.height), (256, 256));
    assert_eq!(
        (
            crate_material.blend,
            map.sampling.filter,
            map.sampling.wrap,
            map.sampling.anisotropy
        ),
        (
            shadelab::scene::TextureBlend::Albedo,
            shadelab::scene::Filter::Trilinear,
            shadelab::scene::Wrap::Repeat,
            8.0
        )
    );
    // crease=30 on a cube: its own 24 corners, one normal per face.
    assert_eq!(scene.objects[1].mesh.vertices.len(), 24);
    let glass = &scene.materials[scene.objects[2].material];
    assert_eq!((glass.brdf, glass.ior), (Brdf::Glass, 1.5));
}

#[test]
fn defaults_fill_what_a_minimal_scene_leaves_out() {
    let scene = parse("[[mesh]]\nshape = \"sphere\"\n").unwrap();
    assert_eq!((scene.image.width, scene.image.height), (1280, 720));
    assert!(scene.camera.is_none() && scene.lights.is_none());
    assert_eq!(scene.materials.len(), 1);
    // No lights: one key light, placed relative to the framing camera.
    let camera = scene.resolved_camera();
    assert_eq!(scene.resolved_lights(&camera).len(), 1);
    // `light = []`: ambient light alone.
    let dark = parse("light = []\n[[mesh]]\nshape = \"sphere\"\n").unwrap();
    assert_eq!(dark.resolved_lights(&camera).len(), 0);
}

#[test]
fn the_default_scene_is_the_metallic_bunny_at_1280_by_720() {
    let scene = Scene::default_scene().unwrap();
    assert_eq!((scene.image.width, scene.image.height), (1280, 720));
    assert_eq!(scene.objects.len(), 1);
    assert_eq!(scene.objects[0].mesh.triangle_count(), 3674);
    let gold = &scene.materials[scene.objects[0].material];
    assert_eq!(
        (gold.brdf, gold.shading, gold.metallic),
        (Brdf::CookTorrance, Shading::Phong, 1.0)
    );
    assert!(matches!(scene.image.background, Background::Sky(_)));
    assert_eq!(scene.lights.as_ref().map(Vec::len), Some(3));
}

#[test]
fn the_blinn_phong_bunny_scene_is_the_classic_model_under_one_key_light() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/scenes/bunny-blinn-phong.toml"
    );
    let scene = Scene::load(path).unwrap();
    assert_eq!(scene.materials[0].brdf, Brdf::BlinnPhong);
    let lights = scene.resolved_lights(&scene.resolved_camera());
    assert!(matches!(
        lights[..],
        [shadelab::scene::Light {
            kind: LightKind::Point { .. },
            ..
        }]
    ));
}

#[test]
fn mistakes_are_refused_naming_the_file_and_the_key() {
    let sphere = "[[mesh]]\nshape = \"sphere\"\n";
    let cases = [
        (
            format!("colour = [1, 1, 1]\n{sphere}"),
            "unknown field `colour`",
        ),
        (
            format!("[camera]\nposition = [0, 0, 1]\ntarget = [0, 0, 0]\nfovy = 30\n{sphere}"),
            "unknown field `fovy`",
        ),
        (
            format!(
                "[[light]]\ntype = \"directional\"\ndirection = [0, -1, 0]\nattenuation = [1, 0, 0]\n{sphere}"
            ),
            "unknown field `attenuation`",
        ),
        (
            format!("[[light]]\ntype = \"area\"\nposition = [0, 1, 0]\n{sphere}"),
            "unknown variant `area`",
        ),
        (
            format!("[[light]]\ntype = \"point\"\n{sphere}"),
            "missing field `position`",
        ),
        (
            format!("[material.m]\nshine = 3\n{sphere}"),
            "unknown field `shine`",
        ),
        (
            "[[mesh]]\nshape = \"sphere\"\nfile = \"bunny.obj\"\n".into(),
            "exactly one of `file` or `shape`",
        ),
        (
            "[[mesh]]\nshape = \"teapot\"\n".into(),
            "unknown shape `teapot`",
        ),
        (
            "[[mesh]]\nshape = \"sphere\"\nscale = 0\n".into(),
            "degenerate transform",
        ),
        (
            "[[mesh]]\nshape = \"sphere\"\nmaterial = \"gold\"\n".into(),
            "material `gold`",
        ),
        ("[image]\nwidth = 64\n".into(), "no [[mesh]]"),
        (
            format!("[material.m]\nbrdf = \"cook-torrance\"\nshininess = 3\n{sphere}"),
            "`shininess` is not a parameter of cook-torrance",
        ),
        (
            format!("[material.m]\nbrdf = \"lambert\"\nroughness = 0.5\n{sphere}"),
            "not a parameter of lambert",
        ),
        (
            format!("[material.m]\nbrdf = \"velvet\"\n{sphere}"),
            "unknown BRDF `velvet`",
        ),
        (
            format!("[material.m]\nshading = \"smooth\"\n{sphere}"),
            "unknown shading `smooth`",
        ),
        (
            format!("[material.m]\nbrdf = \"cook-torrance\"\nroughness = 1.5\n{sphere}"),
            "`roughness` must be in [0, 1]",
        ),
        (
            format!("[image]\ncomponent = \"glow\"\n{sphere}"),
            "unknown component `glow`",
        ),
        (
            format!("[image]\nbackground = [0, 0, 0]\n[sky]\n{sphere}"),
            "either [image] background or a [sky]",
        ),
        (
            format!(
                "[[light]]\ntype = \"spot\"\nposition = [0, 1, 0]\ndirection = [0, -1, 0]\ncutoff = 120\n{sphere}"
            ),
            "cutoff must be in (0, 90]",
        ),
        (format!("[image]\nexposure = 0\n{sphere}"), "exposure"),
        (
            format!("[camera]\nposition = [0, 0, 0]\ntarget = [0, 0, 0]\n{sphere}"),
            "same point",
        ),
        (
            format!(
                "[[light]]\ntype = \"point\"\nposition = [0, 1, 0]\nattenuation = [0, 0, 0]\n{sphere}"
            ),
            "not all zero",
        ),
        (
            format!(
                "{}{sphere}",
                "[[light]]\ntype = \"point\"\nposition = [0, 1, 0]\n".repeat(9)
            ),
            "at most 8",
        ),
    ];
    for (text, expected) in cases {
        let err = parse(&text).expect_err(&text);
        assert!(err.contains("test.toml"), "`{err}` does not name the file");
        assert!(
            err.contains(expected),
            "`{err}` lacks `{expected}` for:\n{text}"
        );
    }
}

#[test]
fn rotations_apply_about_x_then_y_then_z() {
    let scene = parse("[[mesh]]\nshape = \"sphere\"\nrotate = [90, 90, 0]\n").unwrap();
    // +Y turns to +Z about X, and +Z to +X about Y.
    let moved = scene.objects[0].transform.transform_vector3(Vec3::Y);
    assert!((moved - Vec3::X).length() < 1e-6, "{moved}");
}

#[test]
fn mesh_files_are_found_relative_to_the_scene_file() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("scene-relative");
    std::fs::create_dir_all(dir.join("models")).unwrap();
    std::fs::write(
        dir.join("models/tri.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("scene.toml"),
        "[[mesh]]\nfile = \"models/tri.obj\"\n",
    )
    .unwrap();
    let scene = Scene::load(dir.join("scene.toml")).unwrap();
    assert_eq!(scene.objects[0].mesh.triangle_count(), 1);
}

#[test]
fn the_default_scene_file_renders_from_the_repository_as_it_does_embedded() {
    // `shadelab render --scene assets/scenes/default.toml` must find the bunny the
    // embedded copy is built with.
    let from_file =
        Scene::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/default.toml"))
            .unwrap();
    let embedded = Scene::default_scene().unwrap();
    assert_eq!(from_file.objects.len(), embedded.objects.len());
    assert_eq!(
        from_file.objects[0].mesh.vertices,
        embedded.objects[0].mesh.vertices
    );
    assert_eq!(from_file.materials, embedded.materials);
}

/// Every scene in assets/scenes/ loads, with its meshes and images.
#[test]
fn every_asset_scene_loads() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes");
    let mut loaded = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
            assert!(
                scene.check().is_ok() && !scene.objects.is_empty(),
                "{}",
                path.display()
            );
            loaded += 1;
        }
    }
    assert!(loaded >= 5, "{loaded} scenes in {}", dir.display());
}
