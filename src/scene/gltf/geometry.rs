//! A glTF mesh primitive as a shadelab [`Mesh`]: its attributes read, its normals
//! computed where the file has none (flat, as glTF asks), its tangents taken from the
//! file, made with MikkTSpace for a normal-mapped material (as glTF asks), or derived
//! from the texture coordinates as for every other mesh.

use std::collections::HashMap;
use std::sync::Arc;

use ::gltf::mesh::{Mode, Semantic};
use glam::{Mat3, Mat4, Vec3};

use super::buffers::{Buffers, read_floats, read_indices};
use super::element;
use super::materials::{Materials, UvSet};
use crate::scene::mesh::{Mesh, Vertex, tangent_frame};
use crate::scene::normals::Normals;

/// A primitive's name for messages and its triangles.
pub(super) type NamedMesh = (String, Arc<Mesh>);

/// The primitives of each mesh, converted once however many nodes draw them.
#[derive(Default)]
pub(super) struct Primitives {
    converted: HashMap<usize, Vec<(NamedMesh, usize)>>,
}

impl Primitives {
    /// The primitives of `mesh`, each with its index into the materials.
    pub(super) fn of(
        &mut self,
        mesh: &::gltf::Mesh<'_>,
        materials: &mut Materials<'_>,
        buffers: &Buffers,
    ) -> Result<Vec<(NamedMesh, usize)>, String> {
        if let Some(done) = self.converted.get(&mesh.index()) {
            return Ok(done.clone());
        }
        let mesh_name = element("mesh", mesh.index(), mesh.name());
        let mut parts = Vec::new();
        for primitive in mesh.primitives() {
            let name = format!("{mesh_name} primitive {}", primitive.index());
            let (material, uv) = materials.of(&primitive.material())?;
            let triangles = primitive_mesh(&primitive, &uv, buffers, &name)
                .map_err(|e| format!("{name}: {e}"))?;
            parts.push(((name, Arc::new(triangles)), material));
        }
        if mesh.weights().is_some() || mesh.primitives().any(|p| p.morph_targets().len() > 0) {
            log::warn!("{mesh_name}: morph targets are ignored; the base shape is drawn");
        }
        self.converted.insert(mesh.index(), parts.clone());
        Ok(parts)
    }
}

/// The name glTF gives a primitive mode.
fn mode_name(mode: Mode) -> &'static str {
    match mode {
        Mode::Points => "POINTS",
        Mode::Lines => "LINES",
        Mode::LineLoop => "LINE_LOOP",
        Mode::LineStrip => "LINE_STRIP",
        Mode::Triangles => "TRIANGLES",
        Mode::TriangleStrip => "TRIANGLE_STRIP",
        Mode::TriangleFan => "TRIANGLE_FAN",
    }
}

/// The triangles of one primitive; `uv` says which texture coordinates its material
/// samples, and whether it is normal-mapped.
fn primitive_mesh(
    primitive: &::gltf::Primitive<'_>,
    uv: &UvSet,
    buffers: &Buffers,
    name: &str,
) -> Result<Mesh, String> {
    let mode = primitive.mode();
    if !matches!(
        mode,
        Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
    ) {
        return Err(format!(
            "mode {} is not drawn; only TRIANGLES, TRIANGLE_STRIP and TRIANGLE_FAN",
            mode_name(mode)
        ));
    }
    let attribute = |semantic: Semantic, components: usize| {
        let label = semantic.to_string();
        primitive
            .get(&semantic)
            .map(|accessor| {
                let what = format!(
                    "attribute {label} ({})",
                    element("accessor", accessor.index(), accessor.name())
                );
                read_floats(&accessor, components, buffers, &what)
            })
            .transpose()
            .map(|values| values.map(|v| (label, v)))
    };
    let (_, positions) =
        attribute(Semantic::Positions, 3)?.ok_or("it has no POSITION attribute")?;
    let count = positions.len() / 3;
    let normals = attribute(Semantic::Normals, 3)?;
    let tangents = attribute(Semantic::Tangents, 4)?;
    let mut uvs = attribute(Semantic::TexCoords(uv.set), 2)?;
    if uvs.is_none() && uv.textured {
        log::warn!(
            "{name}: its material's textures use TEXCOORD_{}, which it does not have; they \
             are sampled at (0, 0)",
            uv.set
        );
    }
    for (label, values, components) in [(&normals, 3), (&tangents, 4), (&uvs, 2)]
        .into_iter()
        .filter_map(|(a, n)| a.as_ref().map(|(l, v)| (l, v, n)))
    {
        if values.len() / components != count {
            return Err(format!(
                "attribute {label} has {} elements, POSITION {count}",
                values.len() / components
            ));
        }
    }
    if let (Some(transform), Some((_, values))) = (uv.transform, uvs.as_mut()) {
        for pair in values.chunks_exact_mut(2) {
            let moved = transform.transform_point2(glam::Vec2::new(pair[0], pair[1]));
            pair.copy_from_slice(&moved.to_array());
        }
    }
    let indices = match primitive.indices() {
        Some(accessor) => {
            let what = element("index accessor", accessor.index(), accessor.name());
            read_indices(&accessor, buffers, &what)?
        }
        None => (0..count as u32).collect(),
    };
    let indices = triangle_list(mode, indices);
    let vertices = (0..count)
        .map(|i| Vertex {
            position: [positions[3 * i], positions[3 * i + 1], positions[3 * i + 2]],
            normal: normals.as_ref().map_or([0.0; 3], |(_, n)| {
                Vec3::new(n[3 * i], n[3 * i + 1], n[3 * i + 2])
                    .try_normalize()
                    .unwrap_or(Vec3::Z)
                    .to_array()
            }),
            uv: uvs
                .as_ref()
                .map_or([0.0; 2], |(_, t)| [t[2 * i], t[2 * i + 1]]),
            tangent: [0.0; 4],
        })
        .collect();
    let mut mesh = Mesh { vertices, indices };
    mesh.validate().map_err(|e| e.to_string())?;
    match (&normals, &tangents) {
        // glTF asks for flat normals where a primitive has none (and then ignores its
        // tangents); this also derives the tangents.
        (None, _) => mesh.recompute_normals(Normals::Faces),
        (Some(_), Some((_, file))) => set_file_tangents(&mut mesh, file),
        (Some(_), None) if uv.normal_mapped => mikktspace_tangents(&mut mesh),
        (Some(_), None) => mesh.compute_tangents(),
    }
    mesh.validate().map_err(|e| e.to_string())?;
    Ok(mesh)
}

/// A primitive's indices (in the order its mode walks its vertices) as a list of
/// triangles, three indices each, every triangle wound as the mode means it: a strip's
/// triangle i is (i, i + 1, i + 2) for even i and (i + 1, i, i + 2) for odd i, a fan's
/// (0, i + 1, i + 2), as the glTF specification (3.7.2.1) gives them.
fn triangle_list(mode: Mode, indices: Vec<u32>) -> Vec<u32> {
    let n = indices.len();
    match mode {
        Mode::TriangleStrip => (0..n.saturating_sub(2))
            .flat_map(|i| {
                let (a, b) = if i % 2 == 0 { (i, i + 1) } else { (i + 1, i) };
                [indices[a], indices[b], indices[i + 2]]
            })
            .collect(),
        Mode::TriangleFan => (1..n.saturating_sub(1))
            .flat_map(|i| [indices[0], indices[i], indices[i + 1]])
            .collect(),
        // A list whose count is no multiple of three is the mesh check's to refuse.
        _ => indices,
    }
}

/// The file's tangents in shadelab's convention. glTF's bitangent, w·(normal ×
/// tangent), points up the image (towards decreasing v: its normal maps are "green
/// up"); a shadelab [`Vertex`]'s points along increasing v, so w changes sign. Each
/// tangent is made orthogonal to the normal; a zero one is replaced by any direction.
fn set_file_tangents(mesh: &mut Mesh, file: &[f32]) {
    for (vertex, t) in mesh.vertices.iter_mut().zip(file.chunks_exact(4)) {
        let normal = Vec3::from(vertex.normal);
        let tangent = Vec3::new(t[0], t[1], t[2]);
        let sign = if t[3] < 0.0 { -1.0 } else { 1.0 };
        // Along increasing v: the opposite of glTF's bitangent.
        let down = -sign * normal.cross(tangent);
        vertex.tangent = tangent_frame(normal, tangent, down);
    }
}

/// The mesh as MikkTSpace sees it: its triangles' corners, and the tangent it gives
/// each.
struct Corners<'a> {
    mesh: &'a Mesh,
    tangents: Vec<Option<[f32; 4]>>,
}

impl Corners<'_> {
    fn vertex(&self, face: usize, vert: usize) -> &Vertex {
        &self.mesh.vertices[self.mesh.indices[3 * face + vert] as usize]
    }
}

impl bevy_mikktspace::Geometry for Corners<'_> {
    fn num_faces(&self) -> usize {
        self.mesh.indices.len() / 3
    }

    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }

    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.vertex(face, vert).position
    }

    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        self.vertex(face, vert).normal
    }

    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        self.vertex(face, vert).uv
    }

    fn set_tangent(
        &mut self,
        tangent_space: Option<bevy_mikktspace::TangentSpace>,
        face: usize,
        vert: usize,
    ) {
        self.tangents[3 * face + vert] = tangent_space.map(|t| t.tangent_encoded());
    }
}

/// MikkTSpace tangents, as glTF asks for a normal-mapped primitive without its own:
/// fed shadelab's texture coordinates (v down), MikkTSpace's bitangent, w·(normal ×
/// tangent), points along increasing v, as a [`Vertex`]'s does. MikkTSpace gives a
/// tangent per triangle corner: vertices whose corners get different ones are split.
/// A corner it gives none (a degenerate triangle with no neighbour) keeps the tangent
/// [`Mesh::compute_tangents`] gives its vertex.
fn mikktspace_tangents(mesh: &mut Mesh) {
    mesh.compute_tangents();
    let mut corners = Corners {
        mesh,
        tangents: vec![None; mesh.indices.len()],
    };
    // Its error type has no values: it cannot fail.
    let _ = bevy_mikktspace::generate_tangents(&mut corners);
    let tangents = corners.tangents;
    let mut vertices = Vec::with_capacity(mesh.vertices.len());
    let mut split: HashMap<(u32, [u32; 4]), u32> = HashMap::new();
    let mut indices = Vec::with_capacity(mesh.indices.len());
    for (&index, tangent) in mesh.indices.iter().zip(tangents) {
        let mut vertex = mesh.vertices[index as usize];
        if let Some(t) = tangent {
            vertex.tangent = tangent_frame(
                Vec3::from(vertex.normal),
                Vec3::new(t[0], t[1], t[2]),
                Vec3::from(vertex.normal).cross(Vec3::new(t[0], t[1], t[2])) * t[3],
            );
        }
        let key = (index, vertex.tangent.map(f32::to_bits));
        let new = *split.entry(key).or_insert_with(|| {
            vertices.push(vertex);
            vertices.len() as u32 - 1
        });
        indices.push(new);
    }
    mesh.vertices = vertices;
    mesh.indices = indices;
}

/// Moves `mesh` by `transform`: positions as points, tangents as directions, normals
/// by the inverse transpose (so they stay perpendicular under non-uniform scales).
pub(super) fn transform_mesh(mesh: &mut Mesh, transform: &Mat4) {
    let linear = Mat3::from_mat4(*transform);
    let normal_matrix = linear.inverse().transpose();
    for v in &mut mesh.vertices {
        v.position = transform
            .transform_point3(Vec3::from(v.position))
            .to_array();
        let normal = (normal_matrix * Vec3::from(v.normal)).normalize_or(Vec3::Z);
        let tangent = linear * Vec3::new(v.tangent[0], v.tangent[1], v.tangent[2]);
        // A mirroring transform turns the bitangent the other way.
        let flip = if linear.determinant() < 0.0 {
            -1.0
        } else {
            1.0
        };
        let bitangent = normal.cross(tangent) * v.tangent[3] * flip;
        v.normal = normal.to_array();
        v.tangent = tangent_frame(normal, tangent, bitangent);
    }
}

#[cfg(test)]
mod tests {

    #[test]
    fn strips_and_fans_become_triangles_wound_as_the_mode_means() {
        let walk: Vec<u32> = vec![10, 11, 12, 13, 14];
        assert_eq!(
            triangle_list(Mode::TriangleStrip, walk.clone()),
            [10, 11, 12, 12, 11, 13, 12, 13, 14]
        );
        assert_eq!(
            triangle_list(Mode::TriangleFan, walk.clone()),
            [10, 11, 12, 10, 12, 13, 10, 13, 14]
        );
        assert_eq!(triangle_list(Mode::Triangles, walk.clone()), walk);
        assert!(triangle_list(Mode::TriangleStrip, vec![1, 2]).is_empty());
        assert!(triangle_list(Mode::TriangleFan, vec![]).is_empty());
    }

    use super::*;

    /// A unit quad in the XY plane facing +Z, u along +X and v down the image (−Y).
    fn quad() -> Mesh {
        let corner = |x: f32, y: f32| Vertex {
            position: [x, y, 0.0],
            normal: [0.0, 0.0, 1.0],
            uv: [x, 1.0 - y],
            tangent: [0.0; 4],
        };
        Mesh {
            vertices: vec![
                corner(0.0, 0.0),
                corner(1.0, 0.0),
                corner(1.0, 1.0),
                corner(0.0, 1.0),
            ],
            indices: vec![0, 1, 2, 0, 2, 3],
        }
    }

    #[test]
    fn mikktspace_tangents_on_a_quad_are_the_analytic_tangent() {
        let mut mesh = quad();
        mikktspace_tangents(&mut mesh);
        // u grows along +X; v grows along −Y = −(n × t): w = −1 in shadelab's terms.
        assert_eq!(mesh.vertices.len(), 4, "a flat quad's corners agree");
        for v in &mesh.vertices {
            let t = v.tangent;
            assert!(
                (Vec3::new(t[0], t[1], t[2]) - Vec3::X).length() < 1e-6 && t[3] == -1.0,
                "{t:?}"
            );
        }
        let mut analytic = quad();
        analytic.compute_tangents();
        for (a, b) in mesh.vertices.iter().zip(&analytic.vertices) {
            assert_eq!(a.tangent, b.tangent);
        }
    }

    #[test]
    fn file_tangents_change_handedness_to_shadelabs() {
        let mut mesh = quad();
        // glTF: bitangent = w·(n × t) up the image (+Y here): w = +1.
        let file: Vec<f32> = (0..4).flat_map(|_| [1.0, 0.0, 0.0, 1.0]).collect();
        set_file_tangents(&mut mesh, &file);
        for v in &mesh.vertices {
            assert_eq!(v.tangent, [1.0, 0.0, 0.0, -1.0]);
        }
    }

    #[test]
    fn a_transformed_mesh_keeps_unit_perpendicular_normals() {
        let mut mesh = quad();
        mesh.compute_tangents();
        transform_mesh(
            &mut mesh,
            &Mat4::from_scale_rotation_translation(
                Vec3::new(2.0, 1.0, 1.0),
                glam::Quat::from_rotation_y(std::f32::consts::FRAC_PI_2),
                Vec3::new(0.0, 0.0, 5.0),
            ),
        );
        let v = mesh.vertices[1];
        assert!((Vec3::from(v.position) - Vec3::new(0.0, 0.0, 3.0)).length() < 1e-5);
        assert!(
            (Vec3::from(v.normal) - Vec3::X).length() < 1e-5,
            "{:?}",
            v.normal
        );
    }
}
