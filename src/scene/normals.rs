//! Vertex normals: the lecture's averaging of the normals of adjacent faces, and the
//! cloning of vertices at sharp edges, so that a sharp edge keeps one normal per face.

use std::collections::HashMap;
use std::fmt;
use std::str::FromStr;

use glam::Vec3;

use super::crease::CreaseTree;
use super::mesh::Mesh;

/// Where a mesh's vertex normals come from.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Normals {
    /// As the OBJ file or the shape gives them; a file without normals gets `Smooth`.
    #[default]
    Given,
    /// At every corner, the average of the normals of all faces that share its
    /// position, each weighted by the angle it makes there (Thürmer and Wüthrich), so
    /// the result does not depend on how polygons were cut into triangles: every edge
    /// is smooth.
    Smooth,
    /// As `Smooth`, but a face takes part in a corner's average only when its normal is
    /// within this many degrees of the corner's own face: edges sharper than that keep
    /// one normal per side, their vertices cloned.
    Crease(f32),
    /// Each corner takes its own face's normal: every edge is sharp.
    Faces,
}

impl FromStr for Normals {
    type Err = String;

    /// `given`, `smooth`, `faces`, or `crease=DEGREES`.
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "given" => Ok(Normals::Given),
            "smooth" => Ok(Normals::Smooth),
            "faces" => Ok(Normals::Faces),
            _ => match s.strip_prefix("crease=").map(str::parse::<f32>) {
                Some(Ok(degrees)) if (0.0..=180.0).contains(&degrees) => {
                    Ok(Normals::Crease(degrees))
                }
                Some(_) => Err(format!(
                    "`{s}`: the crease angle must be in 0..=180 degrees"
                )),
                None => Err(format!(
                    "unknown normals `{s}`; use given, smooth, faces or crease=DEGREES"
                )),
            },
        }
    }
}

impl fmt::Display for Normals {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Normals::Given => f.write_str("given"),
            Normals::Smooth => f.write_str("smooth"),
            Normals::Crease(d) => write!(f, "crease={d}"),
            Normals::Faces => f.write_str("faces"),
        }
    }
}

impl Mesh {
    /// Replaces the vertex normals as `mode` says (nothing for [`Normals::Given`]),
    /// then the tangents. Corners that end up with the same position, texture
    /// coordinates and normal share one vertex; a position whose faces disagree gets a
    /// vertex per normal. Indices must be valid.
    pub fn recompute_normals(&mut self, mode: Normals) {
        let crease_degrees = match mode {
            Normals::Given => return,
            Normals::Smooth => 180.0,
            Normals::Crease(d) => d,
            Normals::Faces => 0.0,
        };
        // Slack so that faces of one plane, whose normals differ by rounding, agree.
        let min_cos = crease_degrees.to_radians().cos() - 1e-5;

        // Corners at the same position belong together, whatever vertex they use.
        let mut positions: HashMap<[u32; 3], usize> = HashMap::new();
        let position_of: Vec<usize> = self
            .vertices
            .iter()
            .map(|v| {
                let next = positions.len();
                *positions
                    .entry(v.position.map(f32::to_bits))
                    .or_insert(next)
            })
            .collect();
        let triangles: Vec<[usize; 3]> = self
            .indices
            .chunks_exact(3)
            .map(|t| [t[0] as usize, t[1] as usize, t[2] as usize])
            .collect();
        let unit: Vec<Option<Vec3>> = triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| Vec3::from(self.vertices[i].position));
                (b - a).cross(c - a).try_normalize()
            })
            .collect();
        // Every (face, angle the face makes there) at each position.
        let mut faces_at: Vec<Vec<(usize, f32)>> = vec![Vec::new(); positions.len()];
        for (face, t) in triangles.iter().enumerate() {
            for k in 0..3 {
                let p = |j: usize| Vec3::from(self.vertices[t[(k + j) % 3]].position);
                let (e1, e2) = (
                    (p(1) - p(0)).normalize_or_zero(),
                    (p(2) - p(0)).normalize_or_zero(),
                );
                faces_at[position_of[t[k]]].push((face, e1.dot(e2).clamp(-1.0, 1.0).acos()));
            }
        }

        let mut vertices = Vec::with_capacity(self.vertices.len());
        let mut indices = Vec::with_capacity(self.indices.len());
        // Position, texture coordinates and normal, bit for bit.
        type Key = ([u32; 3], [u32; 2], [u32; 3]);
        let mut shared: HashMap<Key, u32> = HashMap::new();
        // The sum at a position depends on the corner's own face only through the
        // crease test: once per position when smoothing (a fan of 100,000 faces at one
        // vertex would otherwise sum 100,000 faces for each of its corners), once per
        // position and face normal at a crease; faces need no sum.
        let mut sums: HashMap<(usize, Option<[u32; 3]>), Vec3> = HashMap::new();
        // Where many faces of many normals meet (a fan's centre), a tree of them, so
        // the crease test does not compare every face with every other.
        let mut trees: HashMap<usize, CreaseTree> = HashMap::new();
        for (face, t) in triangles.iter().enumerate() {
            for &i in t {
                let own = unit[face];
                let group = match mode {
                    Normals::Smooth => own.map(|_| [0; 3]),
                    _ => own.map(|n| n.to_array().map(f32::to_bits)),
                };
                let sum = match mode {
                    Normals::Faces => own.unwrap_or(Vec3::ZERO),
                    _ => *sums.entry((position_of[i], group)).or_insert_with(|| {
                        let faces = &faces_at[position_of[i]];
                        let Some(own) = own else {
                            return Vec3::ZERO;
                        };
                        if mode != Normals::Smooth && faces.len() >= CreaseTree::MIN_FACES {
                            let tree = trees.entry(position_of[i]).or_insert_with(|| {
                                CreaseTree::new(
                                    faces
                                        .iter()
                                        .filter_map(|&(g, angle)| unit[g].map(|b| (b, b * angle)))
                                        .collect(),
                                )
                            });
                            return tree.sum_within(own, min_cos);
                        }
                        faces
                            .iter()
                            .filter_map(|&(g, angle)| match unit[g] {
                                Some(b) if own.dot(b) >= min_cos => Some(b * angle),
                                _ => None,
                            })
                            .sum()
                    }),
                };
                let normal = sum
                    .try_normalize()
                    .or(own)
                    .unwrap_or(Vec3::from(self.vertices[i].normal));
                let mut vertex = self.vertices[i];
                vertex.normal = normal.to_array();
                let key = (
                    vertex.position.map(f32::to_bits),
                    vertex.uv.map(f32::to_bits),
                    vertex.normal.map(f32::to_bits),
                );
                let index = *shared.entry(key).or_insert_with(|| {
                    vertices.push(vertex);
                    vertices.len() as u32 - 1
                });
                indices.push(index);
            }
        }
        self.vertices = vertices;
        self.indices = indices;
        self.compute_tangents();
    }

    /// How many different normals the vertices at each distinct position carry, in
    /// the order the positions first appear: 1 where the surface is smooth, one per
    /// side at a sharp edge or corner.
    pub fn normals_per_position(&self) -> Vec<usize> {
        let mut order: Vec<[u32; 3]> = Vec::new();
        let mut normals: HashMap<[u32; 3], Vec<[u32; 3]>> = HashMap::new();
        for v in &self.vertices {
            let key = v.position.map(f32::to_bits);
            let list = normals.entry(key).or_insert_with(|| {
                order.push(key);
                Vec::new()
            });
            let n = v.normal.map(f32::to_bits);
            if !list.contains(&n) {
                list.push(n);
            }
        }
        order.iter().map(|k| normals[k].len()).collect()
    }
}
