//! Triangle meshes: the vertex format the GPU reads, validation, bounds and vertex
//! normals.

use std::fmt;

use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec3};

/// One vertex as the vertex shader reads it (`shaders/mesh.vert`, locations 0–3).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, Pod, Zeroable)]
pub struct Vertex {
    /// Object-space position.
    pub position: [f32; 3],
    /// Object-space unit normal.
    pub normal: [f32; 3],
    /// Texture coordinates; v grows downwards in the image, as Vulkan samples.
    pub uv: [f32; 2],
    /// Object-space unit tangent along increasing u, orthogonal to the normal; `w` is
    /// the handedness: the bitangent (along increasing v) is w·(normal × tangent).
    pub tangent: [f32; 4],
}

/// An indexed triangle list.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mesh {
    /// The vertices.
    pub vertices: Vec<Vertex>,
    /// Three indices into `vertices` per triangle, counter-clockwise seen from the front.
    pub indices: Vec<u32>,
}

/// What makes a mesh unusable.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeshError {
    /// No triangles at all.
    #[error("the mesh has no triangles")]
    Empty,
    /// The index count is not a multiple of three.
    #[error("{0} indices do not make whole triangles")]
    PartialTriangle(usize),
    /// An index beyond the vertex list.
    #[error(
        "triangle {triangle} refers to vertex {index}, but there are only {vertex_count} vertices"
    )]
    IndexOutOfRange {
        /// The triangle's position in the list.
        triangle: usize,
        /// The offending index (0-based).
        index: u32,
        /// How many vertices there are.
        vertex_count: usize,
    },
    /// A position, normal or texture coordinate that is NaN or infinite.
    #[error("vertex {vertex} has a non-finite {attribute} ({value})")]
    NonFinite {
        /// The vertex's position in the list (0-based).
        vertex: usize,
        /// `position`, `normal` or `uv`.
        attribute: &'static str,
        /// The value as written.
        value: String,
    },
}

/// An axis-aligned bounding box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    /// The smallest corner.
    pub min: Vec3,
    /// The largest corner.
    pub max: Vec3,
}

impl Aabb {
    /// The box around `points`, or `None` when there are none.
    pub fn around(points: impl IntoIterator<Item = Vec3>) -> Option<Self> {
        points.into_iter().fold(None, |acc, p| {
            Some(match acc {
                None => Aabb { min: p, max: p },
                Some(b) => Aabb {
                    min: b.min.min(p),
                    max: b.max.max(p),
                },
            })
        })
    }

    /// The box containing both.
    pub fn union(self, other: Aabb) -> Aabb {
        Aabb {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }

    /// The centre.
    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }

    /// Half the diagonal: the radius of a sphere around the box.
    pub fn radius(&self) -> f32 {
        (self.max - self.min).length() * 0.5
    }

    /// The eight corners.
    pub fn corners(&self) -> [Vec3; 8] {
        std::array::from_fn(|i| {
            let pick = |bit: usize, lo: f32, hi: f32| if i & bit == 0 { lo } else { hi };
            Vec3::new(
                pick(1, self.min.x, self.max.x),
                pick(2, self.min.y, self.max.y),
                pick(4, self.min.z, self.max.z),
            )
        })
    }

    /// The box around this one's corners moved by `transform`.
    pub fn transformed(&self, transform: &Mat4) -> Aabb {
        let corners = self.corners().map(|c| transform.transform_point3(c));
        // Eight corners always exist.
        Aabb::around(corners).unwrap_or(*self)
    }
}

impl fmt::Display for Aabb {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:?}..{:?}", self.min.to_array(), self.max.to_array())
    }
}

impl Mesh {
    /// Checks what the GPU relies on: whole, non-empty triangles, in-range indices and
    /// finite attributes.
    pub fn validate(&self) -> Result<(), MeshError> {
        if self.indices.len() % 3 != 0 {
            return Err(MeshError::PartialTriangle(self.indices.len()));
        }
        if self.indices.is_empty() || self.vertices.is_empty() {
            return Err(MeshError::Empty);
        }
        let vertex_count = self.vertices.len();
        if let Some((i, &index)) = self
            .indices
            .iter()
            .enumerate()
            .find(|&(_, &index)| index as usize >= vertex_count)
        {
            return Err(MeshError::IndexOutOfRange {
                triangle: i / 3,
                index,
                vertex_count,
            });
        }
        for (vertex, v) in self.vertices.iter().enumerate() {
            let attributes: [(&'static str, &[f32]); 4] = [
                ("position", &v.position),
                ("normal", &v.normal),
                ("uv", &v.uv),
                ("tangent", &v.tangent),
            ];
            for (attribute, values) in attributes {
                if values.iter().any(|x| !x.is_finite()) {
                    return Err(MeshError::NonFinite {
                        vertex,
                        attribute,
                        value: format!("{values:?}"),
                    });
                }
            }
        }
        Ok(())
    }

    /// The bounding box of the vertices, or `None` for an empty mesh.
    pub fn bounds(&self) -> Option<Aabb> {
        Aabb::around(self.vertices.iter().map(|v| Vec3::from(v.position)))
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Adds `other`'s triangles to this mesh.
    pub fn append(&mut self, other: &Mesh) {
        let base = self.vertices.len() as u32;
        self.vertices.extend_from_slice(&other.vertices);
        self.indices.extend(other.indices.iter().map(|i| base + i));
    }
}

impl Mesh {
    /// Replaces every tangent with one derived from the texture coordinates: each
    /// triangle's ∂p/∂u and ∂p/∂v are summed at its vertices, then the tangent is made
    /// orthogonal to the normal (Gram-Schmidt) and the handedness taken from ∂p/∂v.
    /// Where the coordinates give no direction (no UVs, or degenerate ones), any unit
    /// vector orthogonal to the normal is used. Normals and indices must be valid.
    pub fn compute_tangents(&mut self) {
        let mut du = vec![Vec3::ZERO; self.vertices.len()];
        let mut dv = vec![Vec3::ZERO; self.vertices.len()];
        for triangle in self.indices.chunks_exact(3) {
            let [a, b, c] = [triangle[0], triangle[1], triangle[2]].map(|i| i as usize);
            let [va, vb, vc] = [a, b, c].map(|i| self.vertices[i]);
            let e1 = Vec3::from(vb.position) - Vec3::from(va.position);
            let e2 = Vec3::from(vc.position) - Vec3::from(va.position);
            let (s1, t1) = (vb.uv[0] - va.uv[0], vb.uv[1] - va.uv[1]);
            let (s2, t2) = (vc.uv[0] - va.uv[0], vc.uv[1] - va.uv[1]);
            let det = s1 * t2 - s2 * t1;
            if det.abs() < 1e-12 {
                continue;
            }
            let dp_du = (e1 * t2 - e2 * t1) / det;
            let dp_dv = (e2 * s1 - e1 * s2) / det;
            for i in [a, b, c] {
                du[i] += dp_du;
                dv[i] += dp_dv;
            }
        }
        for ((vertex, du), dv) in self.vertices.iter_mut().zip(du).zip(dv) {
            vertex.tangent = tangent_frame(Vec3::from(vertex.normal), du, dv);
        }
    }

    /// The mesh flat shading draws: every triangle gets three vertices of its own, each
    /// carrying the face normal, so the first (provoking) vertex holds the face's data.
    pub fn faceted(&self) -> Mesh {
        let mut vertices = Vec::with_capacity(self.indices.len());
        for triangle in self.indices.chunks_exact(3) {
            let corners =
                [triangle[0], triangle[1], triangle[2]].map(|i| self.vertices[i as usize]);
            let [pa, pb, pc] = corners.map(|v| Vec3::from(v.position));
            let face_normal = (pb - pa)
                .cross(pc - pa)
                .try_normalize()
                .unwrap_or(Vec3::from(corners[0].normal));
            for mut v in corners {
                let tangent = Vec3::new(v.tangent[0], v.tangent[1], v.tangent[2]);
                let bitangent = Vec3::from(v.normal).cross(tangent) * v.tangent[3];
                v.normal = face_normal.to_array();
                v.tangent = tangent_frame(face_normal, tangent, bitangent);
                vertices.push(v);
            }
        }
        Mesh {
            indices: (0..vertices.len() as u32).collect(),
            vertices,
        }
    }
}

/// A unit tangent orthogonal to `normal` along `du`, with the handedness of `dv`;
/// any orthogonal unit vector (handedness +1) when `du` gives no direction.
pub fn tangent_frame(normal: Vec3, du: Vec3, dv: Vec3) -> [f32; 4] {
    let orthogonal = du - normal * normal.dot(du);
    let tangent = orthogonal
        .try_normalize()
        .unwrap_or_else(|| normal.any_orthonormal_vector());
    let handedness = if normal.cross(tangent).dot(dv) < 0.0 {
        -1.0
    } else {
        1.0
    };
    [tangent.x, tangent.y, tangent.z, handedness]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vertex(p: [f32; 3]) -> Vertex {
        Vertex {
            position: p,
            ..Vertex::default()
        }
    }

    #[test]
    fn normals_of_a_ccw_triangle_point_out_of_its_front() {
        let mut mesh = Mesh {
            vertices: vec![
                vertex([0.0, 0.0, 0.0]),
                vertex([1.0, 0.0, 0.0]),
                vertex([0.0, 1.0, 0.0]),
            ],
            indices: vec![0, 1, 2],
        };
        mesh.recompute_normals(crate::scene::Normals::Smooth);
        for v in &mesh.vertices {
            assert_eq!(v.normal, [0.0, 0.0, 1.0]);
        }
    }

    #[test]
    fn tangents_follow_u_and_the_handedness_follows_v() {
        let uv = |p: [f32; 3], uv: [f32; 2]| Vertex {
            position: p,
            normal: [0.0, 0.0, 1.0],
            uv,
            ..Vertex::default()
        };
        // u grows along +X, v along -Y (image-down): bitangent = -Y = -(n × t).
        let mut mesh = Mesh {
            vertices: vec![
                uv([0.0, 0.0, 0.0], [0.0, 1.0]),
                uv([1.0, 0.0, 0.0], [1.0, 1.0]),
                uv([0.0, 1.0, 0.0], [0.0, 0.0]),
            ],
            indices: vec![0, 1, 2],
        };
        mesh.compute_tangents();
        assert!(
            mesh.vertices
                .iter()
                .all(|v| v.tangent == [1.0, 0.0, 0.0, -1.0]),
            "{:?}",
            mesh.vertices
        );
        // Without texture coordinates the tangent is still a unit vector in the plane.
        for v in &mut mesh.vertices {
            v.uv = [0.0, 0.0];
        }
        mesh.compute_tangents();
        let t = Vec3::new(
            mesh.vertices[0].tangent[0],
            mesh.vertices[0].tangent[1],
            mesh.vertices[0].tangent[2],
        );
        assert!((t.length() - 1.0).abs() < 1e-6 && t.z.abs() < 1e-6);
    }

    #[test]
    fn faceted_meshes_carry_face_normals() {
        let mesh = crate::scene::Shape::Sphere {
            stacks: 4,
            slices: 6,
        }
        .mesh();
        let faceted = mesh.faceted();
        assert_eq!(faceted.vertices.len(), mesh.indices.len());
        assert_eq!(faceted.validate(), Ok(()));
        for t in faceted.vertices.chunks_exact(3) {
            let [a, b, c] = [t[0], t[1], t[2]].map(|v| Vec3::from(v.position));
            let n = (b - a).cross(c - a).normalize();
            for v in t {
                assert!((Vec3::from(v.normal) - n).length() < 1e-5);
            }
        }
    }

    #[test]
    fn validation_names_the_problem() {
        let mut mesh = Mesh {
            vertices: vec![
                vertex([0.0; 3]),
                vertex([1.0, 0.0, 0.0]),
                vertex([0.0, 1.0, 0.0]),
            ],
            indices: vec![0, 1, 3],
        };
        assert_eq!(
            mesh.validate(),
            Err(MeshError::IndexOutOfRange {
                triangle: 0,
                index: 3,
                vertex_count: 3
            })
        );
        mesh.indices = vec![0, 1, 2];
        assert_eq!(mesh.validate(), Ok(()));
        mesh.vertices[1].position[2] = f32::NAN;
        assert!(matches!(
            mesh.validate(),
            Err(MeshError::NonFinite {
                vertex: 1,
                attribute: "position",
                ..
            })
        ));
        mesh.indices.clear();
        assert_eq!(mesh.validate(), Err(MeshError::Empty));
        mesh.indices = vec![0, 1];
        assert_eq!(mesh.validate(), Err(MeshError::PartialTriangle(2)));
    }
}
