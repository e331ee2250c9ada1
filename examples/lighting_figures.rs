//! Renders the pictures of `docs/lighting.md`: one sphere per reflection model, the
//! three Phong components and their sum, the three shading modes, Phong's specular
//! cut-off beside Blinn-Phong, Gouraud's lost highlight and its cure by subdivision,
//! the texture composition modes, a shadow, and mirror and glass in an environment map.
//!
//!     cargo run --release --example lighting_figures [OUT_DIR]
//!
//! OUT_DIR defaults to `docs/images/lighting`. Every picture is built from a scene in
//! code, so this file also shows how to drive the library without a scene file.

use std::path::PathBuf;
use std::sync::Arc;

use glam::{Mat4, Vec3};
use shadelab::scene::{
    Background, Brdf, Camera, ColorSpace, Component, EnvironmentMap, ImageSettings, Light,
    LightKind, Material, Sampling, SceneObject, Shading, Shape, Sky, Texture, TextureBlend,
    TextureMap, texture::Texels,
};
use shadelab::{PixelFormat, Renderer, RendererOptions, Scene};

const SIZE: u32 = 192;

fn main() -> Result<(), shadelab::Error> {
    let out = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "docs/images/lighting".into()),
    );
    std::fs::create_dir_all(&out).map_err(|e| shadelab::image::OutputError::io(&out, e))?;
    let mut renderer = Renderer::new(&RendererOptions::default())?;
    let mut save = |name: &str, scene: &Scene| -> Result<(), shadelab::Error> {
        let path = out.join(format!("{name}.png"));
        renderer.render(scene, PixelFormat::Srgb8)?.save(&path)?;
        println!("wrote {}", path.display());
        Ok(())
    };

    for brdf in Brdf::ALL {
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
    for shading in Shading::ALL {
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
    for segments in [1, 5, 17] {
        save(
            &format!("subdivision-{segments}"),
            &subdivided_plane(segments),
        )?;
    }
    let assets = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets");
    let checker = Arc::new(Texture::load(
        &assets.join("textures/checker.png"),
        ColorSpace::Srgb,
    )?);
    // For the decal: the checker with its dark squares transparent, so the lit
    // material shows through them.
    let Texels::Rgba8(mut bytes) = checker.texels.clone() else {
        unreachable!("a PNG is 8-bit")
    };
    for texel in bytes.chunks_exact_mut(4) {
        if texel[0] < 128 {
            texel[3] = 0;
        }
    }
    let holes = Arc::new(Texture::from_rgba8(
        "checker with holes",
        checker.width,
        checker.height,
        bytes,
        ColorSpace::Srgb,
    )?);
    for (blend, texture) in [
        (TextureBlend::Modulate, &checker),
        (TextureBlend::Albedo, &checker),
        (TextureBlend::Replace, &checker),
        (TextureBlend::Decal, &holes),
    ] {
        let mut material = model_material(Brdf::BlinnPhong);
        material.specular = Vec3::splat(0.8);
        material.diffuse_map = Some(TextureMap {
            texture: Arc::clone(texture),
            sampling: Sampling::default(),
        });
        material.blend = blend;
        let mut scene = sphere(material);
        // Turned so that the texture's centre (u = 0.5, on −Z) faces the camera.
        scene.objects[0].transform = Mat4::from_rotation_y(std::f32::consts::PI);
        save(&format!("blend-{blend}"), &scene)?;
    }
    for shadows in [false, true] {
        let name = if shadows { "shadow-on" } else { "shadow-off" };
        save(name, &shadow_scene(shadows))?;
    }
    let sky = Arc::new(Texture::load(
        &assets.join("environments/sky.exr"),
        ColorSpace::Linear,
    )?);
    for brdf in [Brdf::Mirror, Brdf::Glass] {
        let mut scene = sphere(model_material(brdf));
        scene.image.background = Background::Map(EnvironmentMap::new(Arc::clone(&sky), 1.0));
        save(&format!("environment-{brdf}"), &scene)?;
    }
    Ok(())
}

/// The lecture's large quad under a point light just above its centre, seen from
/// above, with Gouraud shading and its triangles drawn: `segments` × `segments` quads.
fn subdivided_plane(segments: u32) -> Scene {
    let mut scene = sphere(Material {
        diffuse: Vec3::new(0.1, 0.12, 0.2),
        ambient: Vec3::new(0.1, 0.12, 0.2),
        specular: Vec3::ONE,
        shininess: 50.0,
        shading: Shading::Gouraud,
        ..Material::new("glossy", Brdf::BlinnPhong)
    });
    scene.image.background = Background::Color(Vec3::splat(0.01));
    scene.image.wireframe = true;
    scene.objects[0].mesh = Arc::new(
        Shape::Plane {
            size: 6.0,
            segments,
        }
        .mesh(),
    );
    scene.camera = Some(Camera {
        position: Vec3::new(0.0, 6.0, 0.01),
        target: Vec3::ZERO,
        up: Vec3::Y,
        fov_y_degrees: 60.0,
        near: 0.1,
        far: 20.0,
    });
    scene.lights = Some(vec![Light::new(LightKind::Point {
        position: Vec3::new(0.0, 0.5, 0.0),
    })]);
    scene
}

/// A cube above a floor under a directional light, casting a shadow or not.
fn shadow_scene(shadows: bool) -> Scene {
    let mut scene = sphere(model_material(Brdf::Lambert));
    scene.materials[0].diffuse = Vec3::splat(0.7);
    scene.materials[0].ambient = Vec3::splat(0.7);
    scene.objects = vec![
        SceneObject {
            name: "floor".into(),
            mesh: Arc::new(
                Shape::Plane {
                    size: 8.0,
                    segments: 1,
                }
                .mesh(),
            ),
            transform: Mat4::from_translation(Vec3::new(0.0, -1.0, 0.0)),
            material: 0,
        },
        SceneObject {
            name: "cube".into(),
            mesh: Arc::new(Shape::Cube { size: 1.0 }.mesh()),
            transform: Mat4::from_rotation_y(0.5),
            material: 0,
        },
    ];
    scene.camera = Some(Camera {
        position: Vec3::new(0.0, 1.8, 3.0),
        target: Vec3::new(0.0, -0.5, 0.0),
        up: Vec3::Y,
        fov_y_degrees: 45.0,
        near: 0.5,
        far: 20.0,
    });
    scene.lights = Some(vec![Light {
        shadows,
        ..Light::new(LightKind::Directional {
            direction: Vec3::new(0.6, -1.0, -0.3),
        })
    }]);
    scene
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
        Brdf::Glass => (m.specular, m.ior) = (Vec3::ONE, 1.5),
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
                color: Vec3::new(1.0, 0.96, 0.9),
                intensity: 1.3,
                ..Light::new(LightKind::Point {
                    position: Vec3::new(3.0, 4.0, 4.0),
                })
            },
            Light {
                color: Vec3::new(0.5, 0.6, 0.9),
                intensity: 0.5,
                ..Light::new(LightKind::Point {
                    position: Vec3::new(-4.0, 1.0, 2.0),
                })
            },
            Light {
                intensity: 0.6,
                ..Light::new(LightKind::Directional {
                    direction: Vec3::new(0.2, -0.5, 1.0),
                })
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
    scene.lights = Some(vec![Light::new(LightKind::Point {
        position: Vec3::new(0.0, 0.35, -1.0),
    })]);
    scene
}
