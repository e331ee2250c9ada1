//! Wavefront OBJ loading through tobj: polygons triangulated, one index per vertex,
//! every object of the file merged into one mesh.

use std::path::Path;

use super::mesh::{Mesh, Vertex};
use super::normals::Normals;
use crate::error::{Error, Result};

/// Loads the OBJ file at `path`.
pub fn load_obj(path: &Path) -> Result<Mesh> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    parse_obj(&bytes, path)
}

/// Parses OBJ text; `path` names it in errors. Material libraries are not read here.
///
/// Normals come from the file when every vertex has one, else they are computed
/// (smooth, see [`Normals::Smooth`]); tangents are derived from
/// the texture coordinates ([`Mesh::compute_tangents`]). OBJ texture coordinates have
/// v pointing up; they are flipped to Vulkan's v-down convention.
pub fn parse_obj(bytes: &[u8], path: &Path) -> Result<Mesh> {
    let obj_error = |message: String| Error::Obj {
        path: path.to_owned(),
        message,
    };
    let text =
        std::str::from_utf8(bytes).map_err(|e| obj_error(format!("not UTF-8 text ({e})")))?;
    check_positions(text).map_err(obj_error)?;

    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ..tobj::LoadOptions::default()
    };
    let (models, _materials) = tobj::load_obj_buf(&mut text.as_bytes(), &options, |_| {
        Err(tobj::LoadError::OpenFileFailed)
    })
    .map_err(|e| obj_error(describe(e, text)))?;

    let mut mesh = Mesh::default();
    let mut all_have_normals = true;
    for model in &models {
        let m = &model.mesh;
        let base = mesh.vertices.len() as u32;
        let count = m.positions.len() / 3;
        let has_normals = m.normals.len() == m.positions.len();
        let has_uvs = m.texcoords.len() / 2 == count;
        all_have_normals &= has_normals;
        for i in 0..count {
            mesh.vertices.push(Vertex {
                position: [
                    m.positions[3 * i],
                    m.positions[3 * i + 1],
                    m.positions[3 * i + 2],
                ],
                normal: if has_normals {
                    [m.normals[3 * i], m.normals[3 * i + 1], m.normals[3 * i + 2]]
                } else {
                    [0.0; 3]
                },
                uv: if has_uvs {
                    [m.texcoords[2 * i], 1.0 - m.texcoords[2 * i + 1]]
                } else {
                    [0.0; 2]
                },
                tangent: [0.0; 4],
            });
        }
        mesh.indices.extend(m.indices.iter().map(|&i| base + i));
    }
    mesh.validate().map_err(|error| Error::Mesh {
        source_name: path.display().to_string(),
        error,
    })?;
    if all_have_normals {
        for v in &mut mesh.vertices {
            v.normal = glam::Vec3::from(v.normal)
                .try_normalize()
                .unwrap_or(glam::Vec3::Y)
                .to_array();
        }
        mesh.compute_tangents();
    } else {
        // Also derives the tangents.
        mesh.recompute_normals(Normals::Smooth);
    }
    Ok(mesh)
}

/// Finds `v` lines with non-finite coordinates, which tobj accepts ("nan", "inf").
fn check_positions(text: &str) -> Result<(), String> {
    for (number, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        if words.next() != Some("v") {
            continue;
        }
        if words.any(|w| w.parse::<f32>().is_ok_and(|x| !x.is_finite())) {
            return Err(format!(
                "line {}: `{}`: vertex coordinates must be finite numbers",
                number + 1,
                line.trim()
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
    }
}
