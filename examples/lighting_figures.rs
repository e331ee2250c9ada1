//! Renders the pictures of `docs/lighting.md`: one sphere per reflection model, the
//! three Phong components and their sum, the three shading modes, and Phong's
//! specular cut-off beside Blinn-Phong.
//!
//!     cargo run --release --example lighting_figures [OUT_DIR]
//!
//! OUT_DIR defaults to `docs/images/lighting`. Every picture is built from a scene in
//! code, so this file also shows how to drive the library without a scene file.

use std::path::PathBuf;
use std::sync::Arc;

use glam::{Mat4, Vec3};
use shadelab::scene::{
    ALL_BRDFS, ALL_SHADINGS, Attenuation, Background, Brdf, Camera, Component, ImageSettings,
    Light, LightKind, Material, SceneObject, Shape, Sky,
};
use shadelab::{PixelFormat, Renderer, RendererOptions, Scene};

const SIZE: u32 = 192;

fn main() -> Result<(), shadelab::Error> {
    let out = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "docs/images/lighting".into()),
    );
    std::fs::create_dir_all(&out).map_err(|e| shadelab::Error::Io {
        path: out.clone(),
        source: e,
    })?;
    let mut renderer = Renderer::new(&RendererOptions::default())?;
    let mut save = |name: &str, scene: &Scene| -> Result<(), shadelab::Error> {
        let path = out.join(format!("{name}.png"));
        renderer.render(scene, PixelFormat::Srgb8)?.save(&path)?;
        println!("wrote {}", path.display());
        Ok(())
    };

    for brdf in ALL_BRDFS {
        save(brdf.name(), &sphere(model_material(brdf)))?;
    }
    for (component, name) in [
        (Component::Ambient, "phong-ambient"),
        (Component::Diffuse, "phong-diffuse"),
        (Component::Specular, "phong-specular"),
        (Component::All, "phong-sum"),
    ] {
        let mut scene = sphere(model_material(Brdf::Phong));
        scene.image.component = component;
        save(name, &scene)?;
    }
    for shading in ALL_SHADINGS {
        let mut scene = sphere(Material {
            shading,
            ..model_material(Brdf::BlinnPhong)
        });
        scene.objects[0].mesh = Arc::new(
            Shape::Sphere {
                stacks: 10,
                slices: 20,
            }
            .mesh(),
        );
        save(&format!("shading-{shading}"), &scene)?;
    }
    for brdf in [Brdf::Phong, Brdf::BlinnPhong] {
        let mut scene = cut_off_plane(brdf);
        save(&format!("cut-off-{brdf}"), &scene)?;
        scene.image.component = Component::Specular;
        save(&format!("cut-off-{brdf}-specular"), &scene)?;
    }
    Ok(())
}

/// Each model with parameters that show its character.
fn model_material(brdf: Brdf) -> Material {
    let mut m = Material::new(brdf.name(), brdf);
    m.diffuse = Vec3::new(0.8, 0.35, 0.2);
    m.specular = Vec3::splat(0.5);
    m.shininess = 32.0;
    match brdf {
        Brdf::OrenNayar => m.sigma = 0.6,
        Brdf::CookTorrance | Brdf::CookTorranceBeckmann => {
            m.diffuse = Vec3::new(1.0, 0.76, 0.38);
            m.metallic = 1.0;
            m.roughness = 0.35;
        }
        Brdf::AnisoGgx => {
            m.diffuse = Vec3::new(0.9, 0.9, 0.92);
            m.metallic = 1.0;
            (m.alpha_x, m.alpha_y) = (0.45, 0.06);
        }
        Brdf::Ward => (m.alpha_x, m.alpha_y) = (0.35, 0.08),
        Brdf::Mirror => m.specular = Vec3::splat(0.95),
        _ => {}
    }
    m.ambient = m.diffuse;
    m
}

/// A unit sphere under a key, a fill and a rim light, before a sky.
fn sphere(material: Material) -> Scene {
    Scene {
        image: ImageSettings {
            width: SIZE,
            height: SIZE,
            background: Background::Sky(Sky::default()),
            msaa: 4,
            exposure: 1.0,
            component: Component::All,
            ..ImageSettings::default()
        },
        camera: Some(Camera {
            position: Vec3::new(0.0, 0.6, 3.4),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fov_y_degrees: 38.0,
            near: 0.5,
            far: 20.0,
        }),
        ambient_light: Vec3::splat(0.08),
        lights: Some(vec![
            Light {
                kind: LightKind::Point {
                    position: Vec3::new(3.0, 4.0, 4.0),
                },
                color: Vec3::new(1.0, 0.96, 0.9),
                intensity: 1.3,
                attenuation: Attenuation::NONE,
                shadows: false,
            },
            Light {
                kind: LightKind::Point {
                    position: Vec3::new(-4.0, 1.0, 2.0),
                },
                color: Vec3::new(0.5, 0.6, 0.9),
                intensity: 0.5,
                attenuation: Attenuation::NONE,
                shadows: false,
            },
            Light {
                kind: LightKind::Directional {
                    direction: Vec3::new(0.2, -0.5, 1.0),
                },
                color: Vec3::ONE,
                intensity: 0.6,
                attenuation: Attenuation::NONE,
                shadows: false,
            },
        ]),
        materials: vec![material],
        objects: vec![SceneObject {
            name: "sphere".into(),
            mesh: Arc::new(
                Shape::Sphere {
                    stacks: 64,
                    slices: 128,
                }
                .mesh(),
            ),
            transform: Mat4::IDENTITY,
            material: 0,
        }],
    }
}

/// The lecture's flat plane at shininess 1 with a light close above it.
fn cut_off_plane(brdf: Brdf) -> Scene {
    let mut scene = sphere(Material {
        diffuse: Vec3::new(0.35, 0.3, 0.25),
        ambient: Vec3::new(0.35, 0.3, 0.25),
        specular: Vec3::splat(0.8),
        shininess: 1.0,
        ..Material::new(brdf.name(), brdf)
    });
    scene.image.background = Background::Color(Vec3::splat(0.01));
    scene.objects[0].mesh = Arc::new(
        Shape::Plane {
            size: 40.0,
            segments: 1,
        }
        .mesh(),
    );
    scene.camera = Some(Camera {
        position: Vec3::new(0.0, 1.0, 2.5),
        target: Vec3::new(0.0, 0.0, -1.0),
        up: Vec3::Y,
        fov_y_degrees: 60.0,
        near: 0.1,
        far: 60.0,
    });
    scene.lights = Some(vec![Light {
        kind: LightKind::Point {
            position: Vec3::new(0.0, 0.35, -1.0),
        },
        color: Vec3::ONE,
        intensity: 1.0,
        attenuation: Attenuation::NONE,
        shadows: false,
    }]);
    scene
}
