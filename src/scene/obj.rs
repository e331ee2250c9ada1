//! Wavefront OBJ loading through tobj: polygons triangulated, one index per vertex;
//! with their MTL materials (Ka, Kd, Ks, Ns, d, map_Kd, map_Ks) and textures.

use std::cell::RefCell;
use std::collections::HashMap;
use std::path::Path;

use glam::Vec3;

use super::error::{Result, SceneError};
use super::material::Material;
use super::mesh::{Mesh, MeshError, Vertex};
use super::normals::Normals;
use super::{mtl, obj_syntax};

/// An OBJ file: its objects (one per material they use) and the materials of its MTL
/// libraries.
#[derive(Debug, Clone)]
pub struct ObjModel {
    /// The meshes, each drawn with one material.
    pub parts: Vec<ObjPart>,
    /// The materials the parts refer to.
    pub materials: Vec<Material>,
}

/// One object of an OBJ file, or the part of one that uses one material.
#[derive(Debug, Clone)]
pub struct ObjPart {
    /// The object's name in the file.
    pub name: String,
    /// Its triangles.
    pub mesh: Mesh,
    /// Index into [`ObjModel::materials`], if the file gives it one.
    pub material: Option<usize>,
}

/// Loads the OBJ file at `path` as one mesh, without its materials.
pub fn load_obj(path: &Path) -> Result<Mesh> {
    let bytes = super::input::read_file(path, super::input::MAX_MESH_FILE_BYTES)
        .map_err(|e| SceneError::io(path, e))?;
    parse_obj(&bytes, path)
}

/// Parses OBJ text into one mesh, all objects merged; `path` names it in errors.
/// Material libraries are not read.
pub fn parse_obj(bytes: &[u8], path: &Path) -> Result<Mesh> {
    let parts = parse_parts(bytes, path, &|_| Ok((Vec::new(), HashMap::new())))?;
    let mut mesh = Mesh::default();
    for (part, _) in &parts {
        mesh.append(&part.mesh);
    }
    Ok(mesh)
}

pub use super::input::ReadFile;

/// Loads the OBJ file at `path` with the materials of its MTL libraries and their
/// textures (paths relative to the library that names them). A missing library or
/// texture is an error that names it.
pub fn load_obj_model(path: &Path) -> Result<ObjModel> {
    let bytes = super::input::read_file(path, super::input::MAX_MESH_FILE_BYTES)
        .map_err(|e| SceneError::io(path, e))?;
    parse_obj_model(&bytes, path, &super::input::read_file)
}

/// Parses OBJ text as [`load_obj_model`] does, as if read from `path`; `read` reads
/// the MTL libraries and textures it names.
pub fn parse_obj_model(bytes: &[u8], path: &Path, read: ReadFile<'_>) -> Result<ObjModel> {
    let dir = path.parent().unwrap_or(Path::new("."));
    // tobj reports a failed library as OpenFileFailed alone: keep the real error.
    let failure: RefCell<Option<SceneError>> = RefCell::new(None);
    let libraries: RefCell<Vec<mtl::Library>> = RefCell::new(Vec::new());
    let parts = parse_parts(bytes, path, &|name| {
        mtl::read(&dir.join(name), path, read)
            .map(|(library, loaded)| {
                libraries.borrow_mut().push(library);
                loaded
            })
            .map_err(|e| {
                failure.borrow_mut().replace(e);
                tobj::LoadError::OpenFileFailed
            })
    });
    if let Some(error) = failure.into_inner() {
        return Err(error);
    }
    let parts = parts?;
    let libraries = libraries.into_inner();
    let defining = mtl::Library::by_material(&libraries);
    // tobj gives a part whose material no library defines none: say so.
    if let Ok(text) = std::str::from_utf8(bytes) {
        let defined = |name: &str| defining.contains_key(name);
        for (line, name) in obj_syntax::undefined_materials(text, defined) {
            log::warn!(
                "{}: line {line}: no material library of the file defines `{name}`; its faces \
                 get the material of faces without a `usemtl`",
                path.display()
            );
        }
    }
    let (parts, materials) = parts_and_materials(parts, &defining, read)?;
    Ok(ObjModel { parts, materials })
}

/// The parts with their tobj materials converted, each material once, in the order
/// the parts first use them; `defining` says which MTL file defines each name.
fn parts_and_materials(
    parts: Vec<(ObjPart, Option<tobj::Material>)>,
    defining: &HashMap<&str, &mtl::Library>,
    read: ReadFile<'_>,
) -> Result<(Vec<ObjPart>, Vec<Material>)> {
    let mut textures = mtl::Textures::default();
    let mut materials: Vec<Material> = Vec::new();
    let mut index_of: HashMap<String, usize> = HashMap::new();
    let mut result = Vec::with_capacity(parts.len());
    for (mut part, tobj_material) in parts {
        if let Some(tobj_material) = tobj_material {
            let index = match index_of.get(&tobj_material.name) {
                Some(&i) => i,
                None => {
                    let library = defining.get(tobj_material.name.as_str()).copied();
                    materials.push(mtl::convert(&tobj_material, library, &mut textures, read)?);
                    index_of.insert(tobj_material.name.clone(), materials.len() - 1);
                    materials.len() - 1
                }
            };
            part.material = Some(index);
        }
        result.push(part);
    }
    Ok((result, materials))
}

/// The objects of an OBJ file, with the tobj material each uses.
fn parse_parts(
    bytes: &[u8],
    path: &Path,
    read_library: &dyn Fn(&Path) -> tobj::MTLLoadResult,
) -> Result<Vec<(ObjPart, Option<tobj::Material>)>> {
    let obj_error = |message: String| SceneError::Obj {
        path: path.to_owned(),
        message,
    };
    let text =
        std::str::from_utf8(bytes).map_err(|e| obj_error(format!("not UTF-8 text ({e})")))?;
    // A byte-order mark is no part of the first statement.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let (text, counts) = obj_syntax::check_obj(text).map_err(|e| obj_error(e.0))?;
    crate::memory::reserve(
        || {
            format!(
                "the OBJ file {} ({} triangles)",
                path.display(),
                counts.triangles()
            )
        },
        counts.bytes(),
    )?;

    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ..tobj::LoadOptions::default()
    };
    // Every statement tobj reads was checked, so what it may still say is rare
    // (a library it could not open carries its own error, above).
    let (models, materials) =
        tobj::load_obj_buf(&mut text.as_bytes(), &options, |p| read_library(p))
            .map_err(|e| obj_error(e.to_string()))?;
    let materials = materials.unwrap_or_default();

    let mesh_error = |error| SceneError::Mesh {
        source_name: path.display().to_string(),
        error,
    };
    let mut parts = Vec::with_capacity(models.len());
    for model in &models {
        if model.mesh.indices.is_empty() {
            continue;
        }
        let mesh = model_mesh(&model.mesh).map_err(mesh_error)?;
        let material = model
            .mesh
            .material_id
            .and_then(|i| materials.get(i))
            .cloned();
        parts.push((
            ObjPart {
                name: model.name.clone(),
                mesh,
                material: None,
            },
            material,
        ));
    }
    if parts.is_empty() {
        return Err(mesh_error(MeshError::Empty));
    }
    Ok(parts)
}

/// One tobj mesh as ours. Normals come from the file when every vertex has one, else
/// they are computed (smooth, see [`Normals::Smooth`]); tangents are derived from the
/// texture coordinates ([`Mesh::compute_tangents`]). OBJ texture coordinates have v
/// pointing up; they are flipped to Vulkan's v-down convention.
fn model_mesh(m: &tobj::Mesh) -> std::result::Result<Mesh, MeshError> {
    let count = m.positions.len() / 3;
    let has_normals = m.normals.len() == m.positions.len();
    let has_uvs = m.texcoords.len() / 2 == count;
    let vertices = (0..count)
        .map(|i| Vertex {
            position: [
                m.positions[3 * i],
                m.positions[3 * i + 1],
                m.positions[3 * i + 2],
            ],
            normal: if has_normals {
                Vec3::new(m.normals[3 * i], m.normals[3 * i + 1], m.normals[3 * i + 2])
                    .try_normalize()
                    .unwrap_or(Vec3::Y)
                    .to_array()
            } else {
                [0.0; 3]
            },
            uv: if has_uvs {
                [m.texcoords[2 * i], 1.0 - m.texcoords[2 * i + 1]]
            } else {
                [0.0; 2]
            },
            tangent: [0.0; 4],
        })
        .collect();
    let mut mesh = Mesh {
        vertices,
        indices: m.indices.clone(),
    };
    mesh.validate()?;
    if has_normals {
        mesh.compute_tangents();
    } else {
        // Also derives the tangents.
        mesh.recompute_normals(Normals::Smooth);
    }
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Mesh> {
        parse_obj(text.as_bytes(), Path::new("test.obj"))
    }

    #[test]
    fn a_quad_becomes_two_triangles_with_computed_normals() {
        let mesh = parse("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n").unwrap();
        assert_eq!(mesh.triangle_count(), 2);
        assert!(mesh.vertices.iter().all(|v| v.normal == [0.0, 0.0, 1.0]));
    }

    #[test]
    fn file_normals_and_flipped_uvs_are_kept() {
        let mesh = parse(
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 2\nf 1/1/1 2/2/1 3/3/1\n",
        )
        .unwrap();
        assert!(mesh.vertices.iter().all(|v| v.normal == [0.0, 0.0, 1.0]));
        let uvs: Vec<[f32; 2]> = mesh.vertices.iter().map(|v| v.uv).collect();
        assert!(uvs.contains(&[0.0, 1.0]) && uvs.contains(&[0.0, 0.0]));
    }

    #[test]
    fn errors_name_the_line() {
        let err = parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n")
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("line 4") && err.contains("does not exist"),
            "{err}"
        );
        let err = parse("v 0 0 0\nv 1 x 0\n").unwrap_err().to_string();
        assert!(err.contains("line 2"), "{err}");
        let err = parse("v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n")
            .unwrap_err()
            .to_string();
        assert!(err.contains("line 2") && err.contains("finite"), "{err}");
        let err = parse("# nothing\n").unwrap_err().to_string();
        assert!(err.contains("no triangles"), "{err}");
    }
}
