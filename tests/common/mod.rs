//! Shared by the integration tests: a renderer under the validation layer that fails
//! the test on any validation message, scene builders, and image comparison helpers
//! that save `-actual`/`-expected`/`-diff` images on failure.
#![allow(dead_code)] // each test binary uses a different part of this module

pub mod fan;

use std::path::PathBuf;
use std::sync::{Arc, Once};

use glam::Vec3;
use shadelab::ValidationLog;
use shadelab::image::Pixels;
use shadelab::scene::{
    Attenuation, Background, Brdf, Camera, Component, ImageSettings, Light, LightKind, Material,
    SceneObject, Shape,
};
use shadelab::{Image, PixelFormat, Renderer, RendererOptions, Scene, Validation};

/// A renderer for one test. Validation is on whenever the layer is installed (and
/// required when SHADELAB_REQUIRE_VALIDATION=1, as CI sets); any message the layer
/// reports, while rendering or while tearing down, fails the test.
pub struct TestGpu {
    renderer: Option<Renderer>,
    log: Arc<ValidationLog>,
}

/// The renderer options of the tests: validation on (required when
/// SHADELAB_REQUIRE_VALIDATION=1), no on-disk pipeline cache.
pub fn test_options() -> RendererOptions {
    let required = std::env::var("SHADELAB_REQUIRE_VALIDATION").is_ok_and(|v| v == "1");
    RendererOptions {
        validation: if required {
            Validation::Required
        } else {
            Validation::Auto
        },
        // Tests must not depend on, or leave behind, a cache in the user's home.
        pipeline_cache_dir: None,
        ..RendererOptions::default()
    }
}

pub fn gpu() -> TestGpu {
    gpu_with(test_options())
}

pub fn gpu_with(options: RendererOptions) -> TestGpu {
    let renderer =
        Renderer::new(&options).unwrap_or_else(|e| panic!("cannot open a Vulkan device: {e}"));
    if !renderer.context().validation_enabled() {
        static WARN: Once = Once::new();
        WARN.call_once(|| {
            eprintln!("note: VK_LAYER_KHRONOS_validation is not installed; tests run without it")
        });
    }
    let log = renderer.validation_log();
    TestGpu {
        renderer: Some(renderer),
        log,
    }
}

impl TestGpu {
    pub fn renderer(&mut self) -> &mut Renderer {
        self.renderer
            .as_mut()
            .expect("renderer is alive until drop")
    }

    /// Renders, failing the test on an error or a validation message.
    pub fn render(&mut self, scene: &Scene, format: PixelFormat) -> Image {
        let image = self
            .renderer()
            .render(scene, format)
            .unwrap_or_else(|e| panic!("render failed: {e}"));
        self.assert_clean();
        image
    }

    pub fn assert_clean(&self) {
        let report = self.log.report();
        assert!(
            report.is_clean(),
            "validation layer reported:\n{}",
            report.messages.join("\n")
        );
    }
}

impl Drop for TestGpu {
    fn drop(&mut self) {
        // Destroying everything is validated too; the log outlives the instance.
        self.renderer = None;
        if !std::thread::panicking() {
            self.assert_clean();
        }
    }
}

/// A material with distinct values per channel, so a swapped channel shows.
pub fn test_material() -> Material {
    Material {
        ambient: Vec3::new(0.5, 0.6, 0.7),
        diffuse: Vec3::new(0.7, 0.4, 0.2),
        specular: Vec3::new(0.3, 0.5, 0.6),
        shininess: 20.0,
        ..Material::new("test", Brdf::BlinnPhong)
    }
}

/// The background colour of the test scenes.
pub const BACKGROUND: Vec3 = Vec3::new(0.2, 0.05, 0.5);

pub fn point_light(position: Vec3, color: Vec3, intensity: f32, attenuation: Attenuation) -> Light {
    Light {
        kind: LightKind::Point { position },
        color,
        intensity,
        attenuation,
        shadows: false,
    }
}

/// A finely tessellated unit sphere at the origin, seen from +Z at distance 4.
pub fn sphere_scene(size: u32, lights: Vec<Light>) -> Scene {
    let mesh = Shape::Sphere {
        stacks: 96,
        slices: 192,
    }
    .mesh();
    Scene {
        image: ImageSettings {
            width: size,
            height: size,
            background: Background::Color(BACKGROUND),
            msaa: 1,
            exposure: 1.0,
            component: Component::All,
            ..ImageSettings::default()
        },
        camera: Some(Camera {
            position: Vec3::new(0.0, 0.0, 4.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fov_y_degrees: 40.0,
            near: 0.5,
            far: 10.0,
        }),
        ambient_light: Vec3::new(0.05, 0.1, 0.15),
        lights: Some(lights),
        materials: vec![test_material()],
        objects: vec![SceneObject {
            name: "sphere".into(),
            mesh: Arc::new(mesh),
            transform: glam::Mat4::IDENTITY,
            material: 0,
        }],
    }
}

/// A plane of edge 2 facing the camera and filling a `size`×`size` image exactly:
/// texture coordinates run linearly across the picture, u to the right, v down.
pub fn facing_quad(size: u32, material: Material) -> Scene {
    let fov: f32 = 40.0;
    let distance = 1.0 / (fov.to_radians() / 2.0).tan();
    Scene {
        image: ImageSettings {
            width: size,
            height: size,
            background: Background::Color(Vec3::new(0.1, 0.2, 0.3)),
            msaa: 1,
            ..ImageSettings::default()
        },
        camera: Some(Camera {
            position: Vec3::new(0.0, 0.0, distance),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fov_y_degrees: fov,
            near: 0.1,
            far: 10.0,
        }),
        ambient_light: Vec3::ONE,
        lights: Some(vec![]),
        materials: vec![material],
        objects: vec![facing_plane()],
    }
}

/// A plane of edge 2 at the origin facing +Z, u to the right and v down, of material 0.
pub fn facing_plane() -> SceneObject {
    SceneObject {
        name: "quad".into(),
        mesh: Arc::new(
            Shape::Plane {
                size: 2.0,
                segments: 1,
            }
            .mesh(),
        ),
        // The plane faces +Y with v along +Z: turned to face +Z, v runs down.
        transform: glam::Mat4::from_rotation_x(std::f32::consts::FRAC_PI_2),
        material: 0,
    }
}

/// Where the ray through the centre of pixel (x, y) meets the unit sphere at the
/// origin, if it does: the point and how far the ray passes inside the silhouette
/// (the cosine between the normal there and the direction to the eye).
pub fn sphere_hit(scene: &Scene, x: u32, y: u32) -> Option<(Vec3, f32)> {
    let camera = scene.camera.expect("test scenes set a camera");
    let settings = &scene.image;
    let inverse = (camera.projection(settings.aspect()) * camera.view()).inverse();
    // Vulkan NDC: x right, y down, row 0 at the top.
    let ndc_x = (x as f32 + 0.5) / settings.width as f32 * 2.0 - 1.0;
    let ndc_y = (y as f32 + 0.5) / settings.height as f32 * 2.0 - 1.0;
    let near = inverse.project_point3(Vec3::new(ndc_x, ndc_y, 0.0));
    let far = inverse.project_point3(Vec3::new(ndc_x, ndc_y, 1.0));
    let dir = (far - near).normalize();
    let origin = camera.position;
    // |origin + t·dir|² = 1
    let b = origin.dot(dir);
    let c = origin.length_squared() - 1.0;
    let discriminant = b * b - c;
    if discriminant < 0.0 {
        return None;
    }
    let t = -b - discriminant.sqrt();
    let p = origin + t * dir;
    Some((p, p.dot(-dir)))
}

/// The classic lighting equation with Blinn-Phong specular, written from the lecture
/// (docs/lighting.md, docs/models/blinn-phong.md)
/// independently of the shaders: L = ka·La + Σ att·Lj ⊙ (kd·max(n·s,0) + ks·max(n·h,0)^p),
/// the specular term only where n·s > 0.
pub fn blinn_phong(scene: &Scene, p: Vec3, n: Vec3) -> Vec3 {
    let m = &scene.materials[0];
    let camera = scene.camera.expect("test scenes set a camera");
    let v = (camera.position - p).normalize();
    let mut radiance = m.ambient * scene.ambient_light;
    for light in scene.lights.as_deref().unwrap_or_default() {
        let (s, att) = match light.kind {
            LightKind::Point { position } => {
                let d = (position - p).length();
                ((position - p) / d, light.attenuation.at(d))
            }
            LightKind::Directional { direction } => (-direction.normalize(), 1.0),
            LightKind::Spot { .. } => unimplemented!("the analytic tests use no spot lights"),
        };
        let n_dot_s = n.dot(s);
        let diffuse = m.diffuse * n_dot_s.max(0.0);
        let specular = if n_dot_s > 0.0 {
            let h = (s + v).normalize();
            m.specular * n.dot(h).max(0.0).powf(m.shininess)
        } else {
            Vec3::ZERO
        };
        radiance += att * light.color * light.intensity * (diffuse + specular);
    }
    radiance * scene.image.exposure
}

/// Folder for images saved by failing tests.
pub fn output_dir() -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("test-output");
    std::fs::create_dir_all(&dir).expect("can create the test output folder");
    dir
}

/// Saves `actual` (and `expected`, and their difference ×8, when given) as
/// `NAME-actual.png` etc. and returns a line naming the files, for panic messages.
pub fn save_failure(name: &str, actual: &Image, expected: Option<&Image>) -> String {
    let dir = output_dir();
    let actual_path = dir.join(format!("{name}-actual.png"));
    let _ = actual.save(&actual_path);
    let mut saved = vec![actual_path.display().to_string()];
    if let Some(expected) = expected {
        let expected_path = dir.join(format!("{name}-expected.png"));
        let diff_path = dir.join(format!("{name}-diff.png"));
        let _ = expected.save(&expected_path);
        let _ = difference(actual, expected, 8.0).save(&diff_path);
        saved.push(expected_path.display().to_string());
        saved.push(diff_path.display().to_string());
    }
    format!("saved {}", saved.join(", "))
}

/// |a − b| × gain per channel, as a linear image of the same size.
pub fn difference(a: &Image, b: &Image, gain: f32) -> Image {
    let (w, h) = (a.width(), a.height());
    let mut pixels = Vec::with_capacity((w * h * 4) as usize);
    for y in 0..h {
        for x in 0..w {
            let (pa, pb) = (a.linear(x, y), b.linear(x, y));
            pixels.extend((0..3).map(|c| ((pa[c] - pb[c]).abs() * gain).min(1.0)));
            pixels.push(1.0);
        }
    }
    Image::new(w, h, Pixels::LinearF32(pixels)).expect("sizes match")
}
pub mod agreement;
pub mod cli;
