//! The scene file: TOML, described field by field in `docs/scene-format.md`.
//! Every table refuses keys it does not know, and errors name the file.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

use glam::{EulerRot, Mat4, Quat, Vec3};
use serde::Deserialize;

use super::camera::{Camera, DEFAULT_FOV_Y_DEGREES};
use super::environment::{Background, Sky};
use super::light::{Attenuation, Light, LightKind};
use super::material::{Brdf, Material, ParamValue};
use super::mesh::Mesh;
use super::normals::Normals;
use super::{ImageSettings, Scene, SceneObject};
use crate::error::{Error, Result};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    ambient: Option<[f32; 3]>,
    image: Option<ImageTable>,
    sky: Option<SkyTable>,
    camera: Option<CameraTable>,
    light: Option<Vec<LightTable>>,
    #[serde(default)]
    material: BTreeMap<String, MaterialTable>,
    #[serde(default)]
    mesh: Vec<MeshTable>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ImageTable {
    width: Option<u32>,
    height: Option<u32>,
    background: Option<[f32; 3]>,
    msaa: Option<u32>,
    exposure: Option<f32>,
    component: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SkyTable {
    zenith: Option<[f32; 3]>,
    horizon: Option<[f32; 3]>,
    ground: Option<[f32; 3]>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraTable {
    position: [f32; 3],
    target: [f32; 3],
    up: Option<[f32; 3]>,
    fov: Option<f32>,
    near: Option<f32>,
    far: Option<f32>,
}

#[derive(Debug, Deserialize)]
#[serde(tag = "type", rename_all = "lowercase", deny_unknown_fields)]
enum LightTable {
    Point {
        position: [f32; 3],
        color: Option<[f32; 3]>,
        intensity: Option<f32>,
        attenuation: Option<[f32; 3]>,
    },
    // No attenuation: a light at infinity has no distance to attenuate with.
    Directional {
        direction: [f32; 3],
        color: Option<[f32; 3]>,
        intensity: Option<f32>,
    },
    Spot {
        position: [f32; 3],
        direction: [f32; 3],
        cutoff: f32,
        exponent: Option<f32>,
        color: Option<[f32; 3]>,
        intensity: Option<f32>,
        attenuation: Option<[f32; 3]>,
    },
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MaterialTable {
    brdf: Option<String>,
    shading: Option<String>,
    ambient: Option<Value>,
    diffuse: Option<Value>,
    base_color: Option<Value>,
    specular: Option<Value>,
    shininess: Option<f32>,
    sigma: Option<f32>,
    roughness: Option<f32>,
    metallic: Option<f32>,
    f0: Option<f32>,
    alpha_x: Option<f32>,
    alpha_y: Option<f32>,
}

/// A parameter as written: a number, or an RGB triple.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(untagged)]
enum Value {
    Number(f32),
    Color([f32; 3]),
}

impl From<Value> for ParamValue {
    fn from(value: Value) -> Self {
        match value {
            Value::Number(x) => ParamValue::Scalar(x),
            Value::Color(c) => ParamValue::Color(Vec3::from(c)),
        }
    }
}

impl MaterialTable {
    fn into_material(self, name: String) -> std::result::Result<Material, String> {
        let brdf = match &self.brdf {
            Some(b) => b.parse().map_err(|e| format!("material `{name}`: {e}"))?,
            None => Brdf::BlinnPhong,
        };
        let mut material = Material::new(name, brdf);
        if let Some(shading) = &self.shading {
            material.shading = shading
                .parse()
                .map_err(|e| format!("material `{}`: {e}", material.name))?;
        }
        let scalar = |x: Option<f32>| x.map(ParamValue::Scalar);
        let given = [
            ("ambient", self.ambient.map(ParamValue::from)),
            ("diffuse", self.diffuse.map(ParamValue::from)),
            ("base_color", self.base_color.map(ParamValue::from)),
            ("specular", self.specular.map(ParamValue::from)),
            ("shininess", scalar(self.shininess)),
            ("sigma", scalar(self.sigma)),
            ("roughness", scalar(self.roughness)),
            ("metallic", scalar(self.metallic)),
            ("f0", scalar(self.f0)),
            ("alpha_x", scalar(self.alpha_x)),
            ("alpha_y", scalar(self.alpha_y)),
        ];
        for (key, value) in given {
            if let Some(value) = value {
                material.set(key, value)?;
            }
        }
        Ok(material)
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MeshTable {
    file: Option<String>,
    shape: Option<String>,
    normals: Option<String>,
    material: Option<String>,
    translate: Option<[f32; 3]>,
    rotate: Option<[f32; 3]>,
    scale: Option<Scale>,
}

#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum Scale {
    Uniform(f32),
    PerAxis([f32; 3]),
}

/// Parses scene-file text. `path` names the file in errors; `read_mesh` turns a mesh
/// table's `file` or `shape` into a mesh.
pub(crate) fn parse_scene(
    text: &str,
    path: &Path,
    read_mesh: &dyn Fn(&MeshRef<'_>) -> Result<Mesh>,
) -> Result<Scene> {
    let file_error = |message: String| Error::SceneFile {
        path: path.to_owned(),
        message,
    };
    let file: SceneFile =
        toml::from_str(text).map_err(|e| file_error(e.to_string().trim_end().to_owned()))?;

    let defaults = ImageSettings::default();
    let mut image = match file.image {
        None => defaults,
        Some(t) => ImageSettings {
            width: t.width.unwrap_or(defaults.width),
            height: t.height.unwrap_or(defaults.height),
            background: t
                .background
                .map(|c| Background::Color(Vec3::from(c)))
                .unwrap_or(defaults.background),
            msaa: t.msaa.unwrap_or(defaults.msaa),
            exposure: t.exposure.unwrap_or(defaults.exposure),
            component: match t.component {
                Some(c) => c.parse().map_err(file_error)?,
                None => defaults.component,
            },
        },
    };
    if let Some(sky) = file.sky {
        if image.background != defaults.background {
            return Err(file_error(
                "give either [image] background or a [sky], not both".into(),
            ));
        }
        let d = Sky::default();
        image.background = Background::Sky(Sky {
            zenith: sky.zenith.map(Vec3::from).unwrap_or(d.zenith),
            horizon: sky.horizon.map(Vec3::from).unwrap_or(d.horizon),
            ground: sky.ground.map(Vec3::from).unwrap_or(d.ground),
        });
    }

    let mut materials = Vec::with_capacity(file.material.len());
    for (name, table) in file.material {
        materials.push(table.into_material(name).map_err(file_error)?);
    }

    let mut objects = Vec::with_capacity(file.mesh.len());
    for (i, table) in file.mesh.iter().enumerate() {
        let source = match (&table.file, &table.shape) {
            (Some(file), None) => MeshRef::File(file),
            (None, Some(shape)) => MeshRef::Shape(shape),
            _ => {
                return Err(file_error(format!(
                    "mesh {}: give exactly one of `file` or `shape`",
                    i + 1
                )));
            }
        };
        let mut mesh = read_mesh(&source)?;
        if let Some(normals) = &table.normals {
            let mode: Normals = normals.parse().map_err(|e| file_error(format!("mesh {}: {e}", i + 1)))?;
            mesh.recompute_normals(mode);
        }
        let material = match &table.material {
            Some(name) => materials
                .iter()
                .position(|m| &m.name == name)
                .ok_or_else(|| {
                    file_error(format!(
                        "mesh {} uses material `{name}`, which no [material.{name}] defines",
                        i + 1
                    ))
                })?,
            None => default_material_index(&mut materials),
        };
        let scale = match table.scale {
            None => Vec3::ONE,
            Some(Scale::Uniform(s)) => Vec3::splat(s),
            Some(Scale::PerAxis(s)) => Vec3::from(s),
        };
        let [rx, ry, rz] = table.rotate.unwrap_or([0.0; 3]).map(f32::to_radians);
        let transform = Mat4::from_scale_rotation_translation(
            scale,
            Quat::from_euler(EulerRot::ZYX, rz, ry, rx),
            Vec3::from(table.translate.unwrap_or([0.0; 3])),
        );
        objects.push(SceneObject {
            name: source.to_string(),
            mesh: Arc::new(mesh),
            transform,
            material,
        });
    }
    if objects.is_empty() {
        return Err(file_error("the scene has no [[mesh]]".into()));
    }

    let lights = file
        .light
        .map(|lights| lights.into_iter().map(light_from_table).collect());
    let mut scene = Scene {
        image,
        camera: None,
        ambient_light: Vec3::from(file.ambient.unwrap_or([0.0; 3])),
        lights,
        materials,
        objects,
    };
    if let Some(c) = file.camera {
        let position = Vec3::from(c.position);
        let target = Vec3::from(c.target);
        let (near, far) = scene.depth_range_from(position);
        scene.camera = Some(Camera {
            position,
            target,
            up: c.up.map(Vec3::from).unwrap_or(Vec3::Y),
            fov_y_degrees: c.fov.unwrap_or(DEFAULT_FOV_Y_DEGREES),
            near: c.near.unwrap_or(near),
            far: c.far.unwrap_or(far),
        });
    }
    scene.check().map_err(|e| match e {
        Error::InvalidScene(message) => file_error(message),
        other => other,
    })?;
    Ok(scene)
}

/// The index of the material meshes without one use, adding it when needed.
fn default_material_index(materials: &mut Vec<Material>) -> usize {
    let default = Material::default();
    materials
        .iter()
        .position(|m| m.name == default.name)
        .unwrap_or_else(|| {
            materials.push(default);
            materials.len() - 1
        })
}

fn light_from_table(table: LightTable) -> Light {
    let (kind, color, intensity, attenuation) = match table {
        LightTable::Point {
            position,
            color,
            intensity,
            attenuation,
        } => (
            LightKind::Point {
                position: Vec3::from(position),
            },
            color,
            intensity,
            attenuation,
        ),
        LightTable::Directional {
            direction,
            color,
            intensity,
        } => (
            LightKind::Directional {
                direction: Vec3::from(direction),
            },
            color,
            intensity,
            None,
        ),
        LightTable::Spot {
            position,
            direction,
            cutoff,
            exponent,
            color,
            intensity,
            attenuation,
        } => (
            LightKind::Spot {
                position: Vec3::from(position),
                direction: Vec3::from(direction),
                cutoff_degrees: cutoff,
                exponent: exponent.unwrap_or(0.0),
            },
            color,
            intensity,
            attenuation,
        ),
    };
    let [k0, k1, k2] = attenuation.unwrap_or([1.0, 0.0, 0.0]);
    Light {
        kind,
        color: color.map(Vec3::from).unwrap_or(Vec3::ONE),
        intensity: intensity.unwrap_or(1.0),
        attenuation: Attenuation { k0, k1, k2 },
    }
}

/// What a `[[mesh]]` table names.
#[derive(Debug, Clone, Copy)]
pub(crate) enum MeshRef<'a> {
    /// An OBJ file, relative to the scene file.
    File(&'a str),
    /// A procedural shape, e.g. `sphere:stacks=64,slices=128`.
    Shape(&'a str),
}

impl std::fmt::Display for MeshRef<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MeshRef::File(s) | MeshRef::Shape(s) => f.write_str(s),
        }
    }
}
