//! The scene file: TOML, described field by field in `docs/scene-format.md`.
//! Every table refuses keys it does not know, and errors name the file.

use std::collections::{BTreeMap, HashMap};
use std::path::Path;
use std::sync::Arc;

use glam::{EulerRot, Mat4, Quat, Vec3};
use serde::de::{self, IgnoredAny, SeqAccess};
use serde::{Deserialize, Deserializer};

use super::camera::{Camera, DEFAULT_FOV_Y_DEGREES};
use super::environment::{Background, EnvironmentMap, Sky};
use super::error::{InvalidValue, Result, SceneError};
use super::gltf::GltfCamera;
use super::light::{Attenuation, Light, LightKind};
use super::material::{AlphaMode, Brdf, Material, NormalMap, OcclusionMap, ParamValue};
use super::mesh::Mesh;
use super::normals::Normals;
use super::texture::{ColorSpace, Sampling, Texture, TextureMap};
use super::{ImageSettings, Scene, SceneObject};

/// Exactly three numbers, as `[x, y, z]` and `[r, g, b]` are written: fewer or more
/// is refused (serde's arrays read the first three and would ignore the rest).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Triple([f32; 3]);

impl<'de> Deserialize<'de> for Triple {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> std::result::Result<Self, D::Error> {
        struct Three;
        impl<'de> de::Visitor<'de> for Three {
            type Value = Triple;

            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("an array of exactly three numbers")
            }

            fn visit_seq<A: SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> std::result::Result<Triple, A::Error> {
                let mut values = [0.0; 3];
                for (i, value) in values.iter_mut().enumerate() {
                    *value = seq
                        .next_element()?
                        .ok_or_else(|| de::Error::invalid_length(i, &self))?;
                }
                let mut count = 3;
                while seq.next_element::<IgnoredAny>()?.is_some() {
                    count += 1;
                }
                if count > 3 {
                    return Err(de::Error::invalid_length(count, &self));
                }
                Ok(Triple(values))
            }
        }
        deserializer.deserialize_seq(Three)
    }
}

impl From<Triple> for Vec3 {
    fn from(t: Triple) -> Vec3 {
        Vec3::from(t.0)
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a scene file")]
struct SceneFile {
    ambient: Option<Triple>,
    image: Option<ImageTable>,
    sky: Option<SkyTable>,
    environment: Option<EnvironmentTable>,
    camera: Option<CameraTable>,
    light: Option<Vec<LightTable>>,
    #[serde(default)]
    material: BTreeMap<String, MaterialTable>,
    #[serde(default)]
    mesh: Vec<MeshTable>,
}

#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "an [image] table (width, height, background, ...)"
)]
struct ImageTable {
    width: Option<u32>,
    height: Option<u32>,
    background: Option<Triple>,
    backdrop: Option<String>,
    msaa: Option<u32>,
    exposure: Option<f32>,
    component: Option<String>,
    wireframe: Option<bool>,
    shadow_map_size: Option<u32>,
}

#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a [sky] table (zenith, horizon, ground)"
)]
struct SkyTable {
    zenith: Option<Triple>,
    horizon: Option<Triple>,
    ground: Option<Triple>,
}

#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "an [environment] table (file, intensity)"
)]
struct EnvironmentTable {
    file: String,
    intensity: Option<f32>,
}

#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a [camera] table (position, target, up, fov, near, far)"
)]
struct CameraTable {
    position: Triple,
    target: Triple,
    up: Option<Triple>,
    fov: Option<f32>,
    near: Option<f32>,
    far: Option<f32>,
}

#[derive(Debug, Deserialize)]
#[serde(
    tag = "type",
    rename_all = "lowercase",
    deny_unknown_fields,
    expecting = "a [[light]] table with a type (point, directional or spot)"
)]
enum LightTable {
    Point {
        position: Triple,
        color: Option<Triple>,
        intensity: Option<f32>,
        attenuation: Option<Triple>,
    },
    // No attenuation: a light at infinity has no distance to attenuate with.
    Directional {
        direction: Triple,
        color: Option<Triple>,
        intensity: Option<f32>,
        shadows: Option<bool>,
    },
    Spot {
        position: Triple,
        direction: Triple,
        cutoff: f32,
        exponent: Option<f32>,
        color: Option<Triple>,
        intensity: Option<f32>,
        attenuation: Option<Triple>,
        shadows: Option<bool>,
    },
}

#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a [material.NAME] table (brdf, diffuse, ...)"
)]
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
    ior: Option<f32>,
    opacity: Option<f32>,
    double_sided: Option<bool>,
    diffuse_map: Option<String>,
    specular_map: Option<String>,
    normal_map: Option<String>,
    normal_scale: Option<f32>,
    emissive: Option<Triple>,
    emissive_map: Option<String>,
    occlusion_map: Option<String>,
    occlusion_strength: Option<f32>,
    metallic_roughness_map: Option<String>,
    alpha_mode: Option<String>,
    alpha_cutoff: Option<f32>,
    blend: Option<String>,
    texture_filter: Option<String>,
    texture_wrap: Option<String>,
    anisotropy: Option<f32>,
}

/// A parameter as written: a number, or an RGB triple.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(
    untagged,
    expecting = "expected a number, or an array of exactly three numbers [r, g, b]"
)]
enum Value {
    Number(f32),
    Color(Triple),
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
    fn into_material(
        self,
        name: String,
        sources: &Sources<'_>,
    ) -> std::result::Result<Material, InvalidValue> {
        let brdf = match &self.brdf {
            Some(b) => b.parse().map_err(|e| format!("material `{name}`: {e}"))?,
            None => Brdf::BlinnPhong,
        };
        let mut material = Material::new(name.clone(), brdf);
        let named = |e: String| format!("material `{name}`: {e}");
        if let Some(shading) = &self.shading {
            material.shading = shading.parse().map_err(named)?;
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
            ("ior", scalar(self.ior)),
        ];
        for (key, value) in given {
            if let Some(value) = value {
                material.set(key, value)?;
            }
        }
        if let Some(opacity) = self.opacity {
            material.opacity = opacity;
        }
        if let Some(double_sided) = self.double_sided {
            material.double_sided = double_sided;
        }
        if let Some(blend) = &self.blend {
            material.blend = blend.parse().map_err(named)?;
        }
        let mut sampling = Sampling::default();
        if let Some(filter) = &self.texture_filter {
            sampling.filter = filter.parse().map_err(named)?;
        }
        if let Some(wrap) = &self.texture_wrap {
            sampling.wrap = wrap.parse().map_err(named)?;
        }
        if let Some(anisotropy) = self.anisotropy {
            if !(1.0..=16.0).contains(&anisotropy) {
                return Err(
                    named(format!("anisotropy must be in 1..=16, not {anisotropy}")).into(),
                );
            }
            sampling.anisotropy = anisotropy;
        }
        // Colours are sRGB-encoded; normals, occlusion, metalness and roughness are data.
        let map = |file: &Option<String>,
                   space: ColorSpace|
         -> std::result::Result<Option<TextureMap>, String> {
            file.as_ref()
                .map(|f| {
                    (sources.read_texture)(f, space)
                        .map(|texture| TextureMap { texture, sampling })
                        .map_err(|e| e.to_string())
                })
                .transpose()
        };
        material.diffuse_map = map(&self.diffuse_map, ColorSpace::Srgb)?;
        material.specular_map = map(&self.specular_map, ColorSpace::Srgb)?;
        material.emissive_map = map(&self.emissive_map, ColorSpace::Srgb)?;
        material.metallic_roughness_map = map(&self.metallic_roughness_map, ColorSpace::Linear)?;
        material.normal_map = map(&self.normal_map, ColorSpace::Linear)?.map(|map| NormalMap {
            map,
            scale: self.normal_scale.unwrap_or(1.0),
        });
        material.occlusion_map =
            map(&self.occlusion_map, ColorSpace::Linear)?.map(|map| OcclusionMap {
                map,
                strength: self.occlusion_strength.unwrap_or(1.0),
            });
        let lonely = [
            (
                "normal_scale",
                self.normal_scale.is_some() && self.normal_map.is_none(),
                "normal_map",
            ),
            (
                "occlusion_strength",
                self.occlusion_strength.is_some() && self.occlusion_map.is_none(),
                "occlusion_map",
            ),
        ];
        if let Some((key, _, needs)) = lonely.iter().find(|(_, alone, _)| *alone) {
            return Err(named(format!("`{key}` is given without the `{needs}` it scales")).into());
        }
        if let Some(emissive) = self.emissive {
            material.emissive = Vec3::from(emissive);
        }
        material.alpha_mode = match (self.alpha_mode.as_deref(), self.alpha_cutoff) {
            (None | Some("blend"), None) => AlphaMode::Blend,
            (Some("opaque"), None) => AlphaMode::Opaque,
            (Some("mask"), cutoff) => AlphaMode::Mask {
                cutoff: cutoff.unwrap_or(0.5),
            },
            (mode @ (None | Some("blend" | "opaque")), Some(_)) => {
                let mode = mode.unwrap_or("blend");
                return Err(named(format!(
                    "`alpha_cutoff` is for alpha_mode = \"mask\", not \"{mode}\""
                ))
                .into());
            }
            (Some(other), _) => {
                return Err(named(format!(
                    "unknown alpha_mode `{other}`; use blend, opaque or mask"
                ))
                .into());
            }
        };
        Ok(material)
    }
}

#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a [[mesh]] table (file or shape, material, translate, rotate, scale)"
)]
struct MeshTable {
    file: Option<String>,
    shape: Option<String>,
    normals: Option<String>,
    material: Option<String>,
    translate: Option<Triple>,
    rotate: Option<Triple>,
    scale: Option<Scale>,
}

#[derive(Debug, Deserialize)]
#[serde(
    untagged,
    expecting = "expected a number, or an array of exactly three numbers [x, y, z]"
)]
enum Scale {
    Uniform(f32),
    PerAxis(Triple),
}

/// One mesh a `[[mesh]]` table brings: a whole shape, one object (or material group)
/// of an OBJ file with the material its MTL library gives it, or one primitive of a
/// glTF file as a node places it.
pub(crate) struct MeshPart {
    pub name: String,
    pub mesh: Arc<Mesh>,
    /// Where the file places it, before the table's own transform.
    pub transform: Mat4,
    pub material: Option<Material>,
}

impl MeshPart {
    /// A part at the file's origin.
    pub fn unplaced(name: String, mesh: Mesh, material: Option<Material>) -> MeshPart {
        MeshPart {
            name,
            mesh: Arc::new(mesh),
            transform: Mat4::IDENTITY,
            material,
        }
    }
}

/// What a `[[mesh]]` table's file or shape brings: its parts, and the lights and the
/// camera a glTF file places (in the file's space).
pub(crate) struct MeshFile {
    pub parts: Vec<MeshPart>,
    pub lights: Vec<Light>,
    pub camera: Option<GltfCamera>,
}

impl From<Vec<MeshPart>> for MeshFile {
    fn from(parts: Vec<MeshPart>) -> Self {
        MeshFile {
            parts,
            lights: Vec::new(),
            camera: None,
        }
    }
}

/// Where a scene file's meshes and images come from.
pub(crate) struct Sources<'a> {
    /// A mesh table's `file` or `shape`, as parts.
    pub read_mesh: &'a dyn Fn(&MeshRef<'_>) -> Result<MeshFile>,
    /// An image the file names.
    pub read_texture: &'a dyn Fn(&str, ColorSpace) -> Result<Arc<Texture>>,
}

/// Parses scene-file text. `path` names the file in errors; `sources` read the meshes
/// and images it names.
pub(crate) fn parse_scene(text: &str, path: &Path, sources: &Sources<'_>) -> Result<Scene> {
    let file_error = |message: String| file_error(path, message);
    let file: SceneFile =
        toml::from_str(text).map_err(|e| file_error(readable(e.to_string().trim_end())))?;

    let image = image_settings(file.image, file.sky, file.environment, path, sources)?;

    let mut materials = Vec::with_capacity(file.material.len());
    for (name, table) in file.material {
        materials.push(
            table
                .into_material(name, sources)
                .map_err(|e| file_error(e.0))?,
        );
    }

    let placed = objects(&file.mesh, &mut materials, path, sources)?;
    // A glTF file's lights light the scene when the scene file gives none.
    let lights = match file.light {
        Some(lights) => Some(lights.into_iter().map(light_from_table).collect()),
        None if !placed.lights.is_empty() => Some(placed.lights),
        None => None,
    };
    let mut scene = Scene {
        image,
        camera: None,
        ambient_light: Vec3::from(file.ambient.map_or([0.0; 3], |t| t.0)),
        lights,
        materials,
        objects: placed.objects,
    };
    if let (None, Some(camera)) = (&file.camera, placed.camera) {
        scene.camera = Some(scene.camera_from_gltf(&camera));
    }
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
        SceneError::Invalid(message) => file_error(message),
        other => other,
    })?;
    Ok(scene)
}

/// The parser's `message` in the scene format's words, not Rust's (`u32`, `f32`,
/// `variant identifier`), and with every line cut to a readable length: the parser
/// echoes the line it stopped at, which may be megabytes long.
fn readable(message: &str) -> String {
    const WORDS: [(&str, &str); 10] = [
        (" as i128", ""),
        (
            "expected u32",
            "expected a whole number from 0 to 4294967295",
        ),
        ("expected u64", "expected a whole number ≥ 0"),
        ("expected f32", "expected a number"),
        ("expected f64", "expected a number"),
        ("expected a boolean", "expected true or false"),
        ("expected variant identifier", "expected a name"),
        (
            "invalid type: map, expected a sequence",
            "a table where an array of tables belongs: write [[light]] or [[mesh]] for each",
        ),
        ("expected a map", "expected a table"),
        ("duplicate key", "this key is given twice"),
    ];
    let mut message = message.to_owned();
    for (rust, words) in WORDS {
        message = message.replace(rust, words);
    }
    crate::text::cut_lines(&message, 120)
}

/// The error of a scene file at `path`.
fn file_error(path: &Path, message: String) -> SceneError {
    SceneError::File {
        path: path.to_owned(),
        message,
    }
}

/// The `[image]` table, with the background a `[sky]` or an `[environment]` gives
/// (one of the three at most).
fn image_settings(
    table: Option<ImageTable>,
    sky: Option<SkyTable>,
    environment: Option<EnvironmentTable>,
    path: &Path,
    sources: &Sources<'_>,
) -> Result<ImageSettings> {
    let file_error = |message: String| file_error(path, message);
    let defaults = ImageSettings::default();
    let mut image = ImageSettings::default();
    if let Some(t) = table {
        image.width = t.width.unwrap_or(defaults.width);
        image.height = t.height.unwrap_or(defaults.height);
        if let Some(c) = t.background {
            image.background = Background::Color(Vec3::from(c));
        }
        image.msaa = t.msaa.unwrap_or(defaults.msaa);
        image.exposure = t.exposure.unwrap_or(defaults.exposure);
        if let Some(c) = t.component {
            image.component = c.parse().map_err(file_error)?;
        }
        if let Some(backdrop) = t.backdrop {
            image.backdrop = Some((sources.read_texture)(&backdrop, ColorSpace::Srgb)?);
        }
        image.wireframe = t.wireframe.unwrap_or(false);
        image.shadow_map_size = t.shadow_map_size.unwrap_or(defaults.shadow_map_size);
    }
    let explicit_background = image.background != defaults.background;
    match (sky, environment) {
        (Some(_), Some(_)) => {
            return Err(file_error(
                "give either a [sky] or an [environment], not both".into(),
            ));
        }
        (Some(_), None) | (None, Some(_)) if explicit_background => {
            return Err(file_error(
                "give either [image] background or a [sky] or [environment], not both".into(),
            ));
        }
        (Some(sky), None) => {
            let d = Sky::default();
            image.background = Background::Sky(Sky {
                zenith: sky.zenith.map(Vec3::from).unwrap_or(d.zenith),
                horizon: sky.horizon.map(Vec3::from).unwrap_or(d.horizon),
                ground: sky.ground.map(Vec3::from).unwrap_or(d.ground),
            });
        }
        (None, Some(environment)) => {
            let texture = (sources.read_texture)(&environment.file, ColorSpace::Srgb)?;
            image.background = Background::Map(EnvironmentMap::new(
                texture,
                environment.intensity.unwrap_or(1.0),
            ));
        }
        (None, None) => {}
    }
    Ok(image)
}

/// What the `[[mesh]]` tables place in the world.
struct Placed {
    objects: Vec<SceneObject>,
    /// The lights of their glTF files.
    lights: Vec<Light>,
    /// The first camera of their glTF files.
    camera: Option<GltfCamera>,
}

/// The objects of the `[[mesh]]` tables, in the scene's `materials` (to which the
/// materials of an OBJ's library or a glTF file are added), with the lights and the
/// camera of their glTF files, each moved by its table's transform.
fn objects(
    tables: &[MeshTable],
    materials: &mut Vec<Material>,
    path: &Path,
    sources: &Sources<'_>,
) -> Result<Placed> {
    let file_error = |message: String| file_error(path, message);
    let mut objects = Vec::with_capacity(tables.len());
    let mut lights = Vec::new();
    let mut camera = None;
    // By name, once: a file of many meshes is not searched once per mesh.
    let mut material_index: HashMap<String, usize> = HashMap::new();
    for (i, material) in materials.iter().enumerate() {
        material_index.entry(material.name.clone()).or_insert(i);
    }
    for (i, table) in tables.iter().enumerate() {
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
        let normals: Option<Normals> = match &table.normals {
            Some(n) => Some(
                n.parse()
                    .map_err(|e| file_error(format!("mesh {}: {e}", i + 1)))?,
            ),
            None => None,
        };
        let named_material = match &table.material {
            Some(name) => Some(material_index.get(name.as_str()).copied().ok_or_else(|| {
                file_error(format!(
                    "mesh {} uses material `{name}`, which no [material.{name}] defines",
                    i + 1
                ))
            })?),
            None => None,
        };
        let transform = transform(table);
        let file = (sources.read_mesh)(&source)?;
        lights.extend(file.lights.iter().map(|l| l.transformed(&transform)));
        camera = camera.or(file.camera.map(|c| c.transformed(&transform)));
        for part in file.parts {
            let mut mesh = part.mesh;
            if let Some(mode) = normals {
                Arc::make_mut(&mut mesh).recompute_normals(mode);
            }
            // The table's material, else the one the OBJ's library gives, else the default.
            let material = match (named_material, part.material) {
                (Some(index), _) => index,
                (None, Some(mut own)) => {
                    own.name = format!("{}/{}", source, own.name);
                    materials
                        .iter()
                        .position(|m| m.name == own.name)
                        .unwrap_or_else(|| {
                            materials.push(own);
                            materials.len() - 1
                        })
                }
                (None, None) => default_material_index(materials),
            };
            objects.push(SceneObject {
                name: part.name,
                mesh,
                transform: transform * part.transform,
                material,
            });
        }
    }
    if objects.is_empty() {
        return Err(file_error("the scene has no [[mesh]]".into()));
    }
    Ok(Placed {
        objects,
        lights,
        camera,
    })
}

/// Scale, then rotation about X, Y and Z in turn, then translation.
fn transform(table: &MeshTable) -> Mat4 {
    let scale = match table.scale {
        None => Vec3::ONE,
        Some(Scale::Uniform(s)) => Vec3::splat(s),
        Some(Scale::PerAxis(s)) => Vec3::from(s),
    };
    let [rx, ry, rz] = table.rotate.map_or([0.0; 3], |t| t.0).map(f32::to_radians);
    Mat4::from_scale_rotation_translation(
        scale,
        Quat::from_euler(EulerRot::ZYX, rz, ry, rx),
        Vec3::from(table.translate.map_or([0.0; 3], |t| t.0)),
    )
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
    let (kind, color, intensity, attenuation, shadows) = match table {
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
            None,
        ),
        LightTable::Directional {
            direction,
            color,
            intensity,
            shadows,
        } => (
            LightKind::Directional {
                direction: Vec3::from(direction),
            },
            color,
            intensity,
            None,
            shadows,
        ),
        LightTable::Spot {
            position,
            direction,
            cutoff,
            exponent,
            color,
            intensity,
            attenuation,
            shadows,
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
            shadows,
        ),
    };
    let [k0, k1, k2] = attenuation.map_or([1.0, 0.0, 0.0], |t| t.0);
    Light {
        kind,
        color: color.map(Vec3::from).unwrap_or(Vec3::ONE),
        intensity: intensity.unwrap_or(1.0),
        attenuation: Attenuation { k0, k1, k2 },
        shadows: shadows.unwrap_or(false),
    }
}

/// What a `[[mesh]]` table names.
#[derive(Debug, Clone, Copy)]
pub(crate) enum MeshRef<'a> {
    /// An OBJ or glTF file, relative to the scene file.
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
