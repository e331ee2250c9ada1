//! Wavefront OBJ loading through tobj: polygons triangulated, one index per vertex;
//! with their MTL materials (Ka, Kd, Ks, Ns, d, map_Kd, map_Ks) and textures.

use std::cell::RefCell;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::Vec3;

use super::error::InvalidValue;
use super::error::{Result, SceneError};
use super::material::{Brdf, Material, TextureBlend};
use super::mesh::{Mesh, MeshError, Vertex};
use super::normals::Normals;
use super::texture::{ColorSpace, Sampling, Texture, TextureMap};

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

/// Reads a file an OBJ file names (an MTL library, a texture), refusing one of more
/// than the given number of bytes: [`super::input::read_file`] for files on disk.
pub type ReadFile<'a> = &'a dyn Fn(&Path, u64) -> std::io::Result<Vec<u8>>;

/// Loads the OBJ file at `path` with the materials of its MTL libraries and their
/// textures (paths relative to the file that names them). A missing library or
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
    let libraries: RefCell<Vec<PathBuf>> = RefCell::new(Vec::new());
    let parts = parse_parts(bytes, path, &|library| {
        let file = dir.join(library);
        libraries.borrow_mut().push(file.clone());
        let result = read(&file, super::input::MAX_MESH_FILE_BYTES)
            .map_err(|e| SceneError::Obj {
                path: path.to_owned(),
                message: format!("cannot read its material library {}: {e}", file.display()),
            })
            .and_then(|text| {
                let invalid = |message| SceneError::Obj {
                    path: file.clone(),
                    message,
                };
                check_mtl_statements(&text).map_err(|e| invalid(e.0))?;
                tobj::load_mtl_buf(&mut text.as_slice())
                    .map_err(|e| invalid(format!("not a valid MTL file: {e}")))
            });
        result.map_err(|e| {
            failure.borrow_mut().replace(e);
            tobj::LoadError::OpenFileFailed
        })
    });
    if let Some(error) = failure.into_inner() {
        return Err(error);
    }
    let (parts, materials) = parts_and_materials(parts?, &libraries.into_inner(), dir, read)?;
    Ok(ObjModel { parts, materials })
}

/// The parts with their tobj materials converted; `libraries` are the MTL files read,
/// whose folders texture paths are relative to.
fn parts_and_materials(
    parts: Vec<(ObjPart, Option<tobj::Material>)>,
    libraries: &[PathBuf],
    dir: &Path,
    read: ReadFile<'_>,
) -> Result<(Vec<ObjPart>, Vec<Material>)> {
    let texture_dir = libraries
        .first()
        .and_then(|l| l.parent())
        .unwrap_or(dir)
        .to_owned();
    let mut textures: HashMap<PathBuf, Arc<Texture>> = HashMap::new();
    let mut materials: Vec<Material> = Vec::new();
    let mut names: Vec<String> = Vec::new();
    let mut result = Vec::with_capacity(parts.len());
    for (mut part, mtl) in parts {
        if let Some(mtl) = mtl {
            let index = match names.iter().position(|n| *n == mtl.name) {
                Some(i) => i,
                None => {
                    materials.push(convert_material(&mtl, &texture_dir, &mut textures, read)?);
                    names.push(mtl.name.clone());
                    materials.len() - 1
                }
            };
            part.material = Some(index);
        }
        result.push(part);
    }
    Ok((result, materials))
}

/// An MTL material as a classic Blinn-Phong material (the model of the OpenGL era the
/// format comes from): Ka → ambient (Kd when absent), Kd → diffuse, Ks → specular,
/// Ns → shininess, d → opacity, map_Kd → a diffuse map that scales Kd (the format's
/// meaning, `albedo`), map_Ks → a specular map.
fn convert_material(
    mtl: &tobj::Material,
    dir: &Path,
    textures: &mut HashMap<PathBuf, Arc<Texture>>,
    read: ReadFile<'_>,
) -> Result<Material> {
    let mut m = Material::new(mtl.name.clone(), Brdf::BlinnPhong);
    m.diffuse = Vec3::from(mtl.diffuse.unwrap_or([0.8; 3]));
    m.ambient = mtl.ambient.map(Vec3::from).unwrap_or(m.diffuse);
    m.specular = Vec3::from(mtl.specular.unwrap_or([0.0; 3]));
    m.shininess = mtl.shininess.unwrap_or(0.0);
    m.opacity = mtl.dissolve.unwrap_or(1.0).clamp(0.0, 1.0);
    let mut map = |name: &Option<String>| -> Result<Option<TextureMap>> {
        let Some(name) = name else { return Ok(None) };
        // Options such as `-bm 1` may come first; the file name is the last word.
        let file = dir.join(name.split_whitespace().last().unwrap_or(name));
        let texture = match textures.get(&file) {
            Some(t) => Arc::clone(t),
            None => {
                let bytes = read(&file, super::input::MAX_IMAGE_FILE_BYTES)
                    .map_err(|e| SceneError::io(&file, e))?;
                let t = Arc::new(Texture::decode(&bytes, &file, ColorSpace::Srgb)?);
                textures.insert(file, Arc::clone(&t));
                t
            }
        };
        Ok(Some(TextureMap {
            texture,
            sampling: Sampling::default(),
        }))
    };
    m.diffuse_map = map(&mtl.diffuse_texture)?;
    m.specular_map = map(&mtl.specular_texture)?;
    m.blend = TextureBlend::Albedo;
    m.check()?;
    Ok(m)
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
    check_statements(text).map_err(|e| obj_error(e.0))?;

    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ..tobj::LoadOptions::default()
    };
    let (models, materials) =
        tobj::load_obj_buf(&mut text.as_bytes(), &options, |p| read_library(p))
            .map_err(|e| obj_error(describe(e, text)))?;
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

/// Finds `v` lines with non-finite coordinates, which tobj accepts ("nan", "inf").
/// What tobj would let pass or drop without a word: vertex coordinates that are not
/// finite, faces of fewer than three vertices, and a file of points and lines alone
/// (shadelab draws faces); and what it would panic on: a texture-coordinate or normal
/// index out of range, on which its index arithmetic overflows.
fn check_statements(text: &str) -> Result<(), InvalidValue> {
    let (mut faces, mut others) = (0usize, None);
    let total = |key| {
        text.lines()
            .filter(|l| l.split_whitespace().next() == Some(key))
            .count()
    };
    // Of texture coordinates and normals: how many the file has, and so far.
    let (mut uvs, mut normals) = ((total("vt"), 0usize), (total("vn"), 0usize));
    for (number, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        let key = words.next();
        match key {
            Some("vt") => uvs.1 += 1,
            Some("vn") => normals.1 += 1,
            Some("f" | "l" | "p") if !words.clone().all(|c| corner_in_range(c, uvs, normals)) => {
                return Err(at(
                    number,
                    line,
                    "a texture coordinate or normal index is out of bounds",
                ));
            }
            _ => {}
        }
        match key {
            Some("v") if words.any(|w| w.parse::<f32>().is_ok_and(|x| !x.is_finite())) => {
                return Err(at(
                    number,
                    line,
                    "vertex coordinates must be finite numbers",
                ));
            }
            // tobj would put +Y in place of a normal that is not a number.
            Some("vn") if words.any(|w| w.parse::<f32>().is_ok_and(|x| !x.is_finite())) => {
                return Err(at(
                    number,
                    line,
                    "normal coordinates must be finite numbers",
                ));
            }
            Some("f") if words.count() < 3 => {
                return Err(at(number, line, "a face needs at least three vertices"));
            }
            Some("f") => faces += 1,
            Some("p" | "l") if others.is_none() => others = Some((number, line)),
            _ => {}
        }
    }
    match others {
        Some((number, line)) if faces == 0 => Err(at(
            number,
            line,
            "the file has points and lines but no face (f), and shadelab draws faces",
        )),
        _ => Ok(()),
    }
}

/// Whether the texture-coordinate and normal indices of a face's corner `v/vt/vn`
/// name one of the file's (`(all, so_far)` of each: a negative index counts back from
/// the last one so far). Where the file has none, tobj ignores the index.
fn corner_in_range(corner: &str, uvs: (usize, usize), normals: (usize, usize)) -> bool {
    let mut parts = corner.split('/').skip(1);
    [uvs, normals].into_iter().all(|(all, so_far)| {
        match parts.next().and_then(|p| p.parse::<i64>().ok()) {
            Some(i) if all > 0 && i > 0 => i.unsigned_abs() as usize <= all,
            Some(i) if all > 0 && i < 0 => i.unsigned_abs() as usize <= so_far,
            // Missing (`v//vn`, or 0) or not a number, which tobj refuses.
            _ => true,
        }
    })
}

/// Line `number` (from 0) of a file, cut to a readable length, and what is wrong with it.
fn at(number: usize, line: &str, what: &str) -> InvalidValue {
    let line: String = line.trim().chars().take(80).collect();
    InvalidValue(format!("line {}: `{line}`: {what}", number + 1))
}

/// Finds the colour statements of an MTL file that tobj would panic on rather than
/// refuse: `Ka`, `Kd`, `Ks` or `Ke` with fewer than three values.
fn check_mtl_statements(bytes: &[u8]) -> Result<(), InvalidValue> {
    // tobj reads line by line, so a colour before a line that is not UTF-8 is read.
    let text = String::from_utf8_lossy(bytes);
    for (number, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        if let Some(key @ ("Ka" | "Kd" | "Ks" | "Ke")) = words.next()
            && words.count() < 3
        {
            return Err(at(
                number,
                line,
                &format!("{key} needs three numbers (r g b)"),
            ));
        }
    }
    Ok(())
}

/// tobj's errors name no line; for the common ones, find the line that caused it.
fn describe(error: tobj::LoadError, text: &str) -> String {
    let line_of = |keyword: &str, bad: &dyn Fn(&str, usize) -> bool| {
        let mut vertices = 0usize;
        text.lines().enumerate().find_map(|(number, line)| {
            let trimmed = line.trim();
            if trimmed.starts_with("v ") {
                vertices += 1;
            }
            (trimmed.split_whitespace().next() == Some(keyword) && bad(trimmed, vertices))
                .then(|| format!(" (line {}: `{}`)", number + 1, trimmed))
        })
    };
    let not_float = |line: &str, _: usize| {
        line.split_whitespace()
            .skip(1)
            .any(|w| w.parse::<f32>().is_err())
    };
    let out_of_range = |line: &str, vertices: usize| {
        line.split_whitespace().skip(1).any(|corner| {
            match corner.split('/').next().and_then(|v| v.parse::<i64>().ok()) {
                Some(i) if i > 0 => i as usize > vertices,
                Some(i) if i < 0 => i.unsigned_abs() as usize > vertices,
                _ => true,
            }
        })
    };
    let location = match error {
        tobj::LoadError::PositionParseError => line_of("v", &not_float),
        tobj::LoadError::NormalParseError => line_of("vn", &not_float),
        tobj::LoadError::TexcoordParseError => line_of("vt", &not_float),
        tobj::LoadError::FaceVertexOutOfBounds | tobj::LoadError::FaceParseError => {
            line_of("f", &out_of_range)
        }
        _ => None,
    };
    format!("{error}{}", location.unwrap_or_default())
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
            err.contains("line 4") && err.contains("out of bounds"),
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
        // tobj's index arithmetic would overflow on these.
        for face in [
            "f 1/9223372036854775807 2/1 3/1",
            "f 1/-3 2/1 3/1",
            "f 1//4 2//1 3//1",
        ] {
            let text = format!("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n{face}\n");
            let err = parse(&text).unwrap_err().to_string();
            assert!(
                err.contains("line 6") && err.contains("out of bounds"),
                "{face}: {err}"
            );
        }
    }

    #[test]
    fn a_colour_of_fewer_than_three_numbers_is_refused_with_its_line() {
        // tobj would panic on it.
        let obj = b"mtllib m.mtl\nusemtl x\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
        let read = |_: &Path, _: u64| Ok(b"newmtl x\nKd 1 1 1\nKa 0.5\n".to_vec());
        let err = parse_obj_model(obj, Path::new("test.obj"), &read)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("line 3") && err.contains("Ka needs three numbers"),
            "{err}"
        );
    }
}
