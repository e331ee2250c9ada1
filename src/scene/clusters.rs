//! Clusters of a mesh's triangles that an eye can be shown to see only the backs of.
//!
//! A draw that culls back faces still sends its back-facing triangles through the
//! vertex shader, clipping and triangle set-up before the rasterizer drops them:
//! about half of a closed mesh, every frame. Cone culling (as in meshoptimizer's
//! cluster bounds, and Wihlidal, "Optimizing the Graphics Pipeline with Compute",
//! GDC 2016) drops them sooner, a few dozen at a time: the mesh's triangles are cut
//! into clusters of [`TRIANGLES_PER_CLUSTER`] consecutive ones, each with a sphere
//! that holds its vertices and a cone that holds its triangles' normals. From an eye
//! outside the region the two bound, every triangle of the cluster faces away
//! ([`Cluster::faces_away_from`]) and the draw can leave the cluster out: the picture
//! is the same, since the rasterizer would cull each of those triangles.
//!
//! The clusters follow the mesh's order: after `vertex_order`'s Tipsify order, which
//! sweeps a surface in narrow strips, consecutive triangles lie side by side, so the
//! clusters are compact patches and the clusters an eye sees form few runs
//! ([`visible_ranges`]), each one draw.

use glam::{DVec3, Vec3};

use super::mesh::Mesh;

/// How many consecutive triangles make a cluster: small enough that a patch of a
/// smooth surface has a narrow cone (most of a sphere's back half culled), large
/// enough that testing the clusters costs nothing beside drawing them.
pub const TRIANGLES_PER_CLUSTER: usize = 64;

/// How far past edge-on (as the sine of the angle) an eye must see every triangle of
/// a cluster before it is left out: the vertex shader's and the rasterizer's rounding
/// (vertices snapped to sub-pixels) could turn a triangle seen closer to edge-on round.
const MARGIN: f64 = 0.01;

/// Consecutive triangles of a mesh, with bounds of their positions and normals in
/// the mesh's own (object) space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cluster {
    /// Where its triangles start in the mesh's index list.
    pub first_index: u32,
    /// How many indices they take.
    pub index_count: u32,
    /// A sphere holding every vertex of its triangles.
    centre: Vec3,
    radius: f32,
    /// A cone holding every triangle's normal: its axis and the sine of its half
    /// angle, widened by [`MARGIN`]. None where the normals spread over a half space
    /// or more, or a triangle's normal is not known well (no area to speak of): no eye
    /// then sees only the backs.
    cone: Option<(Vec3, f32)>,
}

impl Cluster {
    /// Whether, from `eye` (in the mesh's space), every one of the cluster's triangles
    /// faces away, by more than [`MARGIN`].
    ///
    /// For a point p in the sphere (centre c, radius r) the direction from the eye,
    /// p − e, is within 90° − θ of the cone's axis a wherever
    /// (c − e)·a − r ≥ (|c − e| + r)·sin θ; a normal within θ of a is then within 90°
    /// of p − e, so the eye is behind every triangle's plane. `sin_spread` is sin θ
    /// with the margin added.
    pub fn faces_away_from(&self, eye: Vec3) -> bool {
        let Some((axis, sin_spread)) = self.cone else {
            return false;
        };
        let to_centre = self.centre - eye;
        to_centre.dot(axis) - self.radius >= (to_centre.length() + self.radius) * sin_spread
    }
}

/// The clusters of `mesh`: its triangles [`TRIANGLES_PER_CLUSTER`] at a time, in
/// its order (the last cluster takes what is left).
pub fn clusters(mesh: &Mesh) -> Vec<Cluster> {
    let position = |i: u32| DVec3::from(mesh.vertices[i as usize].position.map(f64::from));
    let per_cluster = 3 * TRIANGLES_PER_CLUSTER;
    mesh.indices
        .chunks(per_cluster)
        .enumerate()
        .map(|(n, indices)| {
            let (min, max) = indices
                .iter()
                .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(min, max), &i| {
                    (min.min(position(i)), max.max(position(i)))
                });
            let centre = (min + max) / 2.0;
            let radius = indices
                .iter()
                .map(|&i| position(i).distance(centre))
                .fold(0.0, f64::max);
            let normals: Option<Vec<DVec3>> = indices
                .chunks_exact(3)
                .map(|t| {
                    let (a, b, c) = (position(t[0]), position(t[1]), position(t[2]));
                    let (u, v) = (b - a, c - a);
                    let n = u.cross(v);
                    // A sliver's facing is at the mercy of rounding.
                    (n.length() > 1e-4 * u.length() * v.length()).then(|| n.normalize())
                })
                .collect();
            Cluster {
                first_index: (n * per_cluster) as u32,
                index_count: indices.len() as u32,
                // Rounded outwards: the test in f32 must not shrink the sphere.
                centre: centre.as_vec3(),
                radius: (radius * (1.0 + 1e-5) + 1e-6 * centre.length().max(radius)) as f32,
                cone: normals.and_then(|normals| cone(&normals)),
            }
        })
        .collect()
}

/// A cone holding every unit vector of `normals`: around their mean, out to the
/// farthest, with the margin added; None where that is a half space or more.
fn cone(normals: &[DVec3]) -> Option<(Vec3, f32)> {
    let axis = normals.iter().sum::<DVec3>().try_normalize()?;
    let least_cos = normals.iter().map(|n| n.dot(axis)).fold(1.0, f64::min);
    if least_cos <= MARGIN {
        return None;
    }
    let sin_spread = (1.0 - least_cos * least_cos).max(0.0).sqrt() + MARGIN;
    (sin_spread < 1.0).then(|| (axis.as_vec3(), sin_spread as f32))
}

/// The index ranges (first index, index count) of the clusters that `eye` (in the
/// mesh's space) may see a front of, consecutive clusters joined into one range.
pub fn visible_ranges(clusters: &[Cluster], eye: Vec3) -> impl Iterator<Item = (u32, u32)> + '_ {
    let mut rest = clusters;
    std::iter::from_fn(move || {
        let start = rest.iter().position(|c| !c.faces_away_from(eye))?;
        let run = rest[start..]
            .iter()
            .take_while(|c| !c.faces_away_from(eye))
            .count();
        let (first, last) = (&rest[start], &rest[start + run - 1]);
        let range = (
            first.first_index,
            last.first_index + last.index_count - first.first_index,
        );
        rest = &rest[start + run..];
        Some(range)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::shapes::Shape;
    use crate::scene::vertex_order;

    /// Whether `eye` is behind the plane of triangle `t` (f64, exact enough for
    /// triangles of some size).
    fn faces_away(mesh: &Mesh, t: &[u32], eye: DVec3) -> bool {
        let p = |i: u32| DVec3::from(mesh.vertices[i as usize].position.map(f64::from));
        let n = (p(t[1]) - p(t[0])).cross(p(t[2]) - p(t[0]));
        n.dot(eye - p(t[0])) < 0.0
    }

    fn sphere() -> Mesh {
        vertex_order::for_vertex_reuse(
            &Shape::Sphere {
                stacks: 224,
                slices: 224,
            }
            .mesh(),
        )
    }

    /// Eyes all round the mesh, near and far, on a spiral.
    fn eyes() -> impl Iterator<Item = Vec3> {
        (0..200).map(|k| {
            let t = k as f32 / 200.0;
            let (z, turn) = (1.0 - 2.0 * t, 37.0 * t);
            let ring = (1.0 - z * z).sqrt();
            let distance = 1.05 + 20.0 * t * t;
            Vec3::new(ring * turn.cos(), z, ring * turn.sin()) * distance
        })
    }

    #[test]
    fn a_cluster_left_out_has_only_triangles_that_face_away() {
        for mesh in [
            sphere(),
            vertex_order::for_vertex_reuse(
                &Shape::Torus {
                    major: 1.0,
                    minor: 0.3,
                    rings: 48,
                    sides: 24,
                }
                .mesh(),
            ),
            Shape::Cube { size: 1.0 }.mesh(),
        ] {
            let clusters = clusters(&mesh);
            for eye in eyes() {
                for c in clusters.iter().filter(|c| c.faces_away_from(eye)) {
                    let range = c.first_index as usize..(c.first_index + c.index_count) as usize;
                    for t in mesh.indices[range].chunks_exact(3) {
                        assert!(faces_away(&mesh, t, eye.as_dvec3()), "{t:?} from {eye}");
                    }
                }
            }
        }
    }

    #[test]
    fn the_ranges_an_eye_sees_cover_every_triangle_that_faces_it() {
        let mesh = sphere();
        let clusters = clusters(&mesh);
        assert_eq!(
            clusters.len(),
            (mesh.indices.len() / 3).div_ceil(TRIANGLES_PER_CLUSTER)
        );
        for eye in eyes() {
            let mut drawn = vec![false; mesh.indices.len() / 3];
            for (first, count) in visible_ranges(&clusters, eye) {
                drawn[first as usize / 3..(first + count) as usize / 3].fill(true);
            }
            for (t, triangle) in mesh.indices.chunks_exact(3).enumerate() {
                assert!(
                    drawn[t] || faces_away(&mesh, triangle, eye.as_dvec3()),
                    "triangle {t} faces {eye} but is not drawn"
                );
            }
        }
    }

    #[test]
    fn most_of_a_spheres_back_half_is_left_out_in_few_draws() {
        // The wgpu peer's workload: a 224 × 224 UV sphere seen from (0, 0, 3).
        let mesh = sphere();
        let clusters = clusters(&mesh);
        let eye = Vec3::new(0.0, 0.0, 3.0);
        let triangles = mesh.indices.len() / 3;
        let back = mesh
            .indices
            .chunks_exact(3)
            .filter(|t| faces_away(&mesh, t, eye.as_dvec3()))
            .count();
        let ranges: Vec<_> = visible_ranges(&clusters, eye).collect();
        let drawn: u32 = ranges.iter().map(|r| r.1 / 3).sum();
        let left_out = (triangles - drawn as usize) as f64 / back as f64;
        eprintln!(
            "{} clusters, {} ranges, {drawn} of {triangles} triangles drawn, {:.1}% of the {back} facing away left out",
            clusters.len(),
            ranges.len(),
            100.0 * left_out
        );
        assert!(left_out > 0.8, "{:.1}% left out", 100.0 * left_out);
        assert!(ranges.len() < 64, "{} draws", ranges.len());
    }

    #[test]
    fn slivers_and_spread_normals_keep_their_cluster() {
        // A flat triangle and its twin facing the other way: the normals spread over
        // a half space.
        let flat = |indices: Vec<u32>| Mesh {
            vertices: [
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [2.0, 0.0, 0.0],
            ]
            .map(|position| crate::scene::Vertex {
                position,
                ..Default::default()
            })
            .to_vec(),
            indices,
        };
        let behind = Vec3::new(0.2, 0.2, -5.0);
        let one = clusters(&flat(vec![0, 1, 2]));
        assert!(one[0].faces_away_from(behind));
        assert!(!one[0].faces_away_from(-behind));
        let both = clusters(&flat(vec![0, 1, 2, 0, 2, 1]));
        assert!(!both[0].faces_away_from(behind) && !both[0].faces_away_from(-behind));
        // Three corners on a line: no normal to go by.
        let sliver = clusters(&flat(vec![0, 1, 2, 0, 1, 3]));
        assert!(!sliver[0].faces_away_from(behind));
        assert!(clusters(&Mesh::default()).is_empty());
    }
}
