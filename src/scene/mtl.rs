//! MTL material libraries: read and checked (`obj_syntax::check_mtl`), parsed by
//! tobj, and each material made a shadelab material whose textures are found beside
//! the library that names them.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::Vec3;

use super::error::{Result, SceneError};
use super::input::ReadFile;
use super::material::{Brdf, Material, NormalMap, TextureBlend};
use super::obj_syntax;
use super::texture::{ColorSpace, Sampling, Texture, TextureMap};

/// An MTL file read for an OBJ file, and the materials it defines.
#[derive(Debug, Clone)]
pub struct Library {
    /// The file.
    pub path: PathBuf,
    /// The names of its materials.
    pub names: Vec<String>,
}

impl Library {
    /// The library each material name comes from: the last one read that defines it,
    /// as a later definition replaces an earlier one in tobj. One map for the whole
    /// file, so a file of many materials is not searched once per `usemtl`.
    pub fn by_material(libraries: &[Library]) -> HashMap<&str, &Library> {
        let mut defining = HashMap::new();
        for library in libraries {
            for name in &library.names {
                defining.insert(name.as_str(), library);
            }
        }
        defining
    }
}

/// Textures already decoded, by file, so materials sharing one share its texels.
pub type Textures = HashMap<(PathBuf, ColorSpace), Arc<Texture>>;

/// What tobj's reader of a library returns: the materials, and their index by name.
pub type TobjMaterials = (Vec<tobj::Material>, HashMap<String, usize>);

/// Reads the MTL file at `file`, named by the OBJ file `obj`: the library, and what
/// tobj's reader of libraries returns.
pub fn read(file: &Path, obj: &Path, read: ReadFile<'_>) -> Result<(Library, TobjMaterials)> {
    let invalid = |message: String| SceneError::Mtl {
        path: file.to_owned(),
        message,
    };
    let bytes = read(file, super::input::MAX_MESH_FILE_BYTES).map_err(|e| SceneError::Obj {
        path: obj.to_owned(),
        message: format!("cannot read its material library {}: {e}", file.display()),
    })?;
    let text = std::str::from_utf8(&bytes).map_err(|e| invalid(format!("not UTF-8 text ({e})")))?;
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let text = obj_syntax::check_mtl(text).map_err(|e| invalid(e.0))?;
    let loaded = tobj::load_mtl_buf(&mut text.as_bytes()).map_err(|e| invalid(e.to_string()))?;
    let library = Library {
        path: file.to_owned(),
        names: loaded.0.iter().map(|m| m.name.clone()).collect(),
    };
    Ok((library, loaded))
}

/// An MTL material as a classic Blinn-Phong material (the model of the OpenGL era the
/// format comes from): Ka → ambient (Kd when absent), Kd → diffuse, Ks → specular,
/// Ns → shininess, d → opacity, map_Kd → a diffuse map that scales Kd (the format's
/// meaning, `albedo`), map_Ks → a specular map, Ke → emissive and map_Ke its map, and
/// `norm` or `map_Bump`/`bump` → a tangent-space normal map (what exporters such as
/// Blender write there; a height map read as one would bend the normal wrongly).
/// `library` is the file that defines it, whose folder its textures' paths are
/// relative to.
pub fn convert(
    mtl: &tobj::Material,
    library: Option<&Library>,
    textures: &mut Textures,
    read: ReadFile<'_>,
) -> Result<Material> {
    let library_path = library.map_or(Path::new("."), |l| l.path.as_path());
    let dir = library_path.parent().unwrap_or(Path::new("."));
    let invalid = |message: String| SceneError::Mtl {
        path: library_path.to_owned(),
        message,
    };
    let mut m = Material::new(mtl.name.clone(), Brdf::BlinnPhong);
    m.diffuse = Vec3::from(mtl.diffuse.unwrap_or([0.8; 3]));
    m.ambient = mtl.ambient.map(Vec3::from).unwrap_or(m.diffuse);
    m.specular = Vec3::from(mtl.specular.unwrap_or([0.0; 3]));
    m.shininess = mtl.shininess.unwrap_or(0.0);
    m.opacity = mtl.dissolve.unwrap_or(1.0);
    let mut map = |keyword: &str,
                   statement: Option<&String>,
                   space: ColorSpace|
     -> Result<Option<TextureMap>> {
        let Some(statement) = statement else {
            return Ok(None);
        };
        let statement = obj_syntax::texture_statement(statement)
            .map_err(|e| invalid(format!("material `{}`: `{keyword}`: {e}", mtl.name)))?;
        if !statement.ignored_options.is_empty() {
            log::warn!(
                "{}: material `{}`: `{keyword}` options {} are not applied",
                library_path.display(),
                mtl.name,
                statement.ignored_options.join(" ")
            );
        }
        let file = dir.join(statement.file);
        let texture = match textures.get(&(file.clone(), space)) {
            Some(t) => Arc::clone(t),
            None => {
                // The library is fine; its material names a texture that is not.
                let texture = read(&file, super::input::MAX_IMAGE_FILE_BYTES)
                    .map_err(|e| SceneError::io(&file, e))
                    .and_then(|bytes| Texture::decode(&bytes, &file, space))
                    .map_err(|e| SceneError::File {
                        path: library_path.to_owned(),
                        message: format!("material `{}`: `{keyword}`: {e}", mtl.name),
                    })?;
                let t = Arc::new(texture);
                textures.insert((file, space), Arc::clone(&t));
                t
            }
        };
        Ok(Some(TextureMap {
            texture,
            sampling: Sampling::default(),
        }))
    };
    m.diffuse_map = map("map_Kd", mtl.diffuse_texture.as_ref(), ColorSpace::Srgb)?;
    m.specular_map = map("map_Ks", mtl.specular_texture.as_ref(), ColorSpace::Srgb)?;
    m.blend = TextureBlend::Albedo;
    let (normal_keyword, normal) = match mtl.unknown_param.get("norm") {
        Some(norm) => ("norm", Some(norm)),
        None => ("map_Bump", mtl.normal_texture.as_ref()),
    };
    m.normal_map =
        map(normal_keyword, normal, ColorSpace::Linear)?.map(|map| NormalMap { map, scale: 1.0 });
    let emissive_map = map("map_Ke", mtl.unknown_param.get("map_Ke"), ColorSpace::Srgb)?;
    // A map alone gives the colour itself; Ke scales it.
    m.emissive = match (mtl.emissive, &emissive_map) {
        (Some(ke), _) => Vec3::from(ke),
        (None, Some(_)) => Vec3::ONE,
        (None, None) => Vec3::ZERO,
    };
    m.emissive_map = emissive_map;
    // The statements were checked line by line; this holds what no line says alone.
    m.check().map_err(|e| invalid(e.0))?;
    Ok(m)
}
