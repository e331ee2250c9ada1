//! glTF 2.0 models (`.gltf` with its buffers and images, or `.glb`): every mesh
//! primitive of the default scene, placed by its nodes' transforms, in its materials;
//! the `KHR_lights_punctual` lights and the first perspective camera. The `gltf` crate
//! parses and validates the JSON and the GLB container; buffers and images are read
//! here, within shadelab's file limits. `docs/scene-format.md` says what is read, what
//! is refused and what is ignored.

mod buffers;
mod geometry;
mod lights;
mod materials;

use std::path::Path;
use std::sync::Arc;

use ::gltf::json::mesh::Semantic;
use glam::Mat4;

use super::error::{Result, SceneError};
use super::input::ReadFile;
use super::light::Light;
use super::material::Material;
use super::mesh::Mesh;
use buffers::Buffers;
pub use lights::GltfCamera;

/// The extensions a file may require (`extensionsRequired`) and still be drawn.
pub const SUPPORTED_REQUIRED_EXTENSIONS: [&str; 4] = [
    "KHR_lights_punctual",
    "KHR_materials_emissive_strength",
    "KHR_mesh_quantization",
    "KHR_texture_transform",
];

/// What a glTF file holds, in shadelab's terms, in the file's own space.
#[derive(Debug, Clone)]
pub struct GltfModel {
    /// One object per mesh primitive a node of the scene draws.
    pub objects: Vec<GltfObject>,
    /// The materials the objects use: the file's, and glTF's default material for
    /// primitives without one.
    pub materials: Vec<Material>,
    /// The `KHR_lights_punctual` lights the scene's nodes place.
    pub lights: Vec<Light>,
    /// The first perspective camera a node of the scene places.
    pub camera: Option<GltfCamera>,
}

/// One mesh primitive as a node draws it.
#[derive(Debug, Clone)]
pub struct GltfObject {
    /// `FILE: mesh 2 (`wheel`) primitive 0`, for messages.
    pub name: String,
    /// Its triangles, shared between the nodes that draw the same mesh.
    pub mesh: Arc<Mesh>,
    /// The node's transform, multiplied down the hierarchy: object to the file's space.
    pub transform: Mat4,
    /// Index into [`GltfModel::materials`].
    pub material: usize,
}

/// The glTF file being read: its path, and how the files it names are read.
struct Input<'a> {
    path: &'a Path,
    read: ReadFile<'a>,
}

/// `mesh 2 (`wheel`)`, or `mesh 2` for an element without a name.
fn element(kind: &str, index: usize, name: Option<&str>) -> String {
    match name {
        Some(name) if !name.is_empty() => format!("{kind} {index} (`{name}`)"),
        _ => format!("{kind} {index}"),
    }
}

/// Loads the `.gltf` or `.glb` file at `path`, with the buffers and images it names
/// (relative to it).
pub fn load_gltf(path: &Path) -> Result<GltfModel> {
    let bytes = super::input::read_file(path, super::input::MAX_MESH_FILE_BYTES)
        .map_err(|e| SceneError::io(path, e))?;
    parse_gltf(&bytes, path, &super::input::read_file)
}

/// Parses the bytes of a `.gltf` or `.glb` file as if read from `path`; `read` reads
/// the buffers and images it names.
pub fn parse_gltf(bytes: &[u8], path: &Path, read: ReadFile<'_>) -> Result<GltfModel> {
    let input = Input { path, read };
    model(bytes, &input).map_err(|message| SceneError::Gltf {
        path: path.to_owned(),
        message,
    })
}

fn model(bytes: &[u8], input: &Input<'_>) -> Result<GltfModel, String> {
    let (document, blob) = document(bytes)?;
    let buffers = Buffers::load(&document, blob.as_deref(), input)?;
    let scene = document
        .default_scene()
        .or_else(|| document.scenes().next())
        .ok_or("the file has no scene to draw")?;
    let scene_name = element("scene", scene.index(), scene.name());

    let mut materials = materials::Materials::new(&document, &buffers, input);
    let mut primitives = geometry::Primitives::default();
    let mut model = GltfModel {
        objects: Vec::new(),
        materials: Vec::new(),
        lights: Vec::new(),
        camera: None,
    };
    let mut cameras = lights::Cameras::default();
    let mut lights = lights::Lights::default();
    // Depth first, each node once: glTF's hierarchy is a set of trees, and a node
    // reached twice (a cycle, or a node with two parents) is refused.
    let mut seen = vec![false; document.nodes().len()];
    let mut stack: Vec<(::gltf::Node<'_>, Mat4)> = scene
        .nodes()
        .map(|n| (n, Mat4::IDENTITY))
        .collect::<Vec<_>>();
    stack.reverse();
    while let Some((node, parent)) = stack.pop() {
        let name = element("node", node.index(), node.name());
        match seen.get_mut(node.index()) {
            Some(true) => {
                return Err(format!(
                    "{name} is reached twice in {scene_name}: glTF's nodes must form trees \
                     (no cycles, at most one parent each)"
                ));
            }
            Some(visited) => *visited = true,
            None => return Err(format!("{name} does not exist")),
        }
        let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        if let Some(mesh) = node.mesh() {
            if world.determinant() == 0.0 || !world.is_finite() {
                log::warn!(
                    "{}: {name} has a degenerate transform (a zero scale hides it); its mesh \
                     is not drawn",
                    input.path.display()
                );
            } else {
                for (mesh, material) in primitives.of(&mesh, &mut materials, &buffers)? {
                    model.objects.push(GltfObject {
                        name: format!("{}: {}", input.path.display(), mesh.0),
                        mesh: Arc::clone(&mesh.1),
                        transform: world,
                        material,
                    });
                }
            }
        }
        if let Some(light) = node.light() {
            lights.add(&light, world);
        }
        cameras.add(&document, &node, world, input.path);
        let mut children: Vec<_> = node.children().map(|c| (c, world)).collect();
        children.reverse();
        stack.extend(children);
    }
    if model.objects.is_empty() {
        return Err(format!("{scene_name} draws no mesh"));
    }
    model.materials = materials.into_materials();
    model.lights = lights.into_lights(input.path);
    model.camera = cameras.first();
    Ok(model)
}

/// The validated document and the GLB binary chunk, if any. Required extensions are
/// checked first, so that an unsupported one is the error a user sees.
fn document(bytes: &[u8]) -> Result<(::gltf::Document, Option<Vec<u8>>), String> {
    // The gltf crate subtracts the header's size from the GLB length it declares
    // without checking it: a length below 12 is refused here first.
    if bytes.starts_with(b"glTF") {
        let length = bytes
            .get(8..12)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]));
        match length {
            Some(length) if length >= 12 && length as usize <= bytes.len() => {}
            Some(length) => {
                return Err(format!(
                    "not a valid GLB file: its header declares {length} bytes, and the file \
                     has {}",
                    bytes.len()
                ));
            }
            None => return Err("not a valid GLB file: the header is cut short".into()),
        }
    }
    let gltf = ::gltf::Gltf::from_slice_without_validation(bytes)
        .map_err(|e| format!("not a valid glTF file: {e}"))?;
    let blob = gltf.blob;
    let mut root = gltf.document.into_json();
    let unsupported: Vec<&str> = root
        .extensions_required
        .iter()
        .map(String::as_str)
        .filter(|e| !SUPPORTED_REQUIRED_EXTENSIONS.contains(e))
        .collect();
    if !unsupported.is_empty() {
        return Err(format!(
            "the file requires the extension(s) {}, which shadelab does not support (it \
             supports {})",
            unsupported.join(", "),
            SUPPORTED_REQUIRED_EXTENSIONS.join(", ")
        ));
    }
    // The gltf crate's validation indexes the accessors by each POSITION unchecked.
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            let position = primitive
                .attributes
                .get(&::gltf::json::validation::Checked::Valid(
                    Semantic::Positions,
                ));
            if let Some(index) = position.filter(|i| i.value() >= root.accessors.len()) {
                return Err(format!(
                    "{} primitive {p}: its POSITION is accessor {}, which does not exist",
                    element("mesh", m, mesh.name.as_deref()),
                    index.value()
                ));
            }
        }
    }
    // Quantized attributes are read (see `buffers::read_floats`); the gltf crate does
    // not know the extension and would refuse it.
    root.extensions_required
        .retain(|e| e != "KHR_mesh_quantization");
    let document = ::gltf::Document::from_json(root).map_err(|e| e.to_string())?;
    Ok((document, blob))
}

/// True when `path` names a glTF file (`.gltf` or `.glb`, in any case).
pub fn is_gltf_path(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"))
}

impl GltfModel {
    /// Every object's triangles moved into the file's space and merged into one mesh,
    /// without materials: what `load_mesh` gives for a glTF file.
    pub fn merged_mesh(&self) -> Mesh {
        let mut merged = Mesh::default();
        for object in &self.objects {
            let mut mesh = (*object.mesh).clone();
            geometry::transform_mesh(&mut mesh, &object.transform);
            merged.append(&mesh);
        }
        merged
    }
}
