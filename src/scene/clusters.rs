//! Clusters of a mesh's triangles that an eye can be shown not to see: out of sight, or
//! seen from behind.
//!
//! A draw that culls back faces still sends its back-facing triangles through the
//! vertex shader, clipping and triangle set-up before the rasterizer drops them:
//! about half of a closed mesh, every frame; and every draw sends the triangles that
//! lie outside the view, for the clipper to drop. Cluster culling (as in
//! meshoptimizer's cluster bounds, and Wihlidal, "Optimizing the Graphics Pipeline
//! with Compute", GDC 2016) drops them sooner, a few dozen at a time: the mesh's
//! triangles are cut into clusters of [`TRIANGLES_PER_CLUSTER`] consecutive ones, each
//! with a sphere that holds its vertices and a cone that holds its triangles' normals.
//! A cluster whose sphere lies wholly outside one plane of the view frustum is out of
//! sight; from an eye outside the region the sphere and the cone bound, every
//! triangle of the cluster faces away ([`Cluster::faces_away_from`]). Either way the
//! draw can leave the cluster out ([`Viewpoint::may_see`]): the picture is the same,
//! since the clipper or the rasterizer would drop each of those triangles.
//!
//! The clusters follow the mesh's order: after `vertex_order`'s Tipsify order, which
//! sweeps a surface in narrow strips, consecutive triangles lie side by side, so the
//! clusters are compact patches and the clusters an eye sees form few runs
//! ([`visible_ranges`]), each one draw.

use glam::{DVec3, Mat4, Vec3, Vec4};

use super::mesh::{Aabb, Mesh};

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
    bounds: Sphere,
    /// A cone holding every triangle's normal: its axis and the sine of its half
    /// angle, widened by [`MARGIN`]. None where the normals spread over a half space
    /// or more, or a triangle's normal is not known well (no area to speak of): no eye
    /// then sees only the backs.
    cone: Option<(Vec3, f32)>,
}

/// A sphere in a mesh's space.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Sphere {
    centre: Vec3,
    radius: f32,
}

impl Sphere {
    /// The sphere around the box of `points`, its radius the farthest point's
    /// distance (in f64) rounded outwards: the tests in f32 must not shrink it. No
    /// points give a point at the origin.
    fn around(points: impl Iterator<Item = Vec3> + Clone) -> Sphere {
        let Some(bounds) = Aabb::around(points.clone()) else {
            return Sphere {
                centre: Vec3::ZERO,
                radius: 0.0,
            };
        };
        let centre = (bounds.min.as_dvec3() + bounds.max.as_dvec3()) / 2.0;
        let radius = points
            .map(|p| p.as_dvec3().distance(centre))
            .fold(0.0, f64::max);
        Sphere {
            centre: centre.as_vec3(),
            radius: (radius * (1.0 + 1e-5) + 1e-6 * centre.length().max(radius)) as f32,
        }
    }
}

/// Where a sphere is against the view frustum.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Sight {
    /// Wholly inside every plane.
    Inside,
    /// Wholly outside one plane.
    Outside,
    /// Neither.
    Partly,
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
        let Sphere { centre, radius } = self.bounds;
        let to_centre = centre - eye;
        to_centre.dot(axis) - radius >= (to_centre.length() + radius) * sin_spread
    }
}

/// Where a mesh is drawn from, in the mesh's own space: what decides which of its
/// clusters may show.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Viewpoint {
    /// The eye.
    eye: Vec3,
    /// The six planes of the view frustum, (n, d) with n·p + d ≥ 0 inside, each with
    /// |n|.
    frustum: [(Vec4, f32); 6],
    /// Whether the draw culls back faces, so that a cluster that faces away is unseen.
    culls_back_faces: bool,
}

impl Viewpoint {
    /// The viewpoint of a draw whose vertices go to Vulkan's clip space (−w ≤ x, y ≤ w,
    /// 0 ≤ z ≤ w) by `clip_from_object`, seen from `eye` (in the object's space),
    /// culling back faces or not.
    pub fn new(clip_from_object: Mat4, eye: Vec3, culls_back_faces: bool) -> Self {
        let row = |i| clip_from_object.row(i);
        let (x, y, z, w) = (row(0), row(1), row(2), row(3));
        Viewpoint {
            eye,
            frustum: [w + x, w - x, w + y, w - y, z, w - z]
                .map(|plane| (plane, plane.truncate().length())),
            culls_back_faces,
        }
    }

    /// Whether any triangle of `cluster` may show: its sphere is not wholly outside a
    /// plane of the frustum and, where back faces are culled, not all of its
    /// triangles face away.
    pub fn may_see(&self, cluster: &Cluster) -> bool {
        self.shows(cluster, true)
    }

    /// [`Viewpoint::may_see`], the frustum left out where `frustum` is false (the
    /// whole mesh is inside it).
    fn shows(&self, cluster: &Cluster, frustum: bool) -> bool {
        let out_of_sight = frustum && self.sight(&cluster.bounds) == Sight::Outside;
        let unseen_backs = self.culls_back_faces && cluster.faces_away_from(self.eye);
        !(out_of_sight || unseen_backs)
    }

    /// Where `sphere` is against the frustum, with a margin of a ten-thousandth of the
    /// planes' values there (for the vertex shader's rounding) on either side.
    fn sight(&self, sphere: &Sphere) -> Sight {
        let Sphere { centre, radius } = *sphere;
        let reach = centre.length() + radius;
        let mut inside = true;
        for &(plane, n_length) in &self.frustum {
            let margin = 1e-4 * (n_length * reach + plane.w.abs());
            let value = plane.truncate().dot(centre) + plane.w;
            if value < -radius * n_length - margin {
                return Sight::Outside;
            }
            inside &= value > radius * n_length + margin;
        }
        if inside { Sight::Inside } else { Sight::Partly }
    }
}

/// A mesh's clusters, and a sphere around the whole mesh: a mesh wholly in sight (as
/// most are) has no cluster tested against the frustum, one wholly out of it none
/// drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct Clusters {
    list: Vec<Cluster>,
    bounds: Sphere,
}

impl Clusters {
    /// The clusters, in the mesh's order.
    pub fn as_slice(&self) -> &[Cluster] {
        &self.list
    }

    /// The index ranges (first index, index count) of the clusters that `viewpoint`
    /// may see ([`Viewpoint::may_see`]; none where the whole mesh is out of sight), in
    /// order, consecutive clusters joined into one range.
    pub fn visible_ranges(&self, viewpoint: Viewpoint) -> impl Iterator<Item = (u32, u32)> + '_ {
        let sight = viewpoint.sight(&self.bounds);
        let list = if sight == Sight::Outside {
            &[][..]
        } else {
            &self.list[..]
        };
        let frustum = sight == Sight::Partly;
        let mut seen = list
            .iter()
            .map(move |c| viewpoint.shows(c, frustum).then_some(c));
        std::iter::from_fn(move || {
            let first = seen.by_ref().find_map(|c| c)?;
            let mut end = first.first_index + first.index_count;
            for next in seen.by_ref() {
                match next {
                    Some(c) => end = c.first_index + c.index_count,
                    None => break,
                }
            }
            Some((first.first_index, end - first.first_index))
        })
    }
}

/// The clusters of `mesh`: its triangles [`TRIANGLES_PER_CLUSTER`] at a time, in
/// its order (the last cluster takes what is left).
pub fn clusters(mesh: &Mesh) -> Clusters {
    let corner = |i: u32| Vec3::from(mesh.vertices[i as usize].position);
    let position = |i: u32| corner(i).as_dvec3();
    let per_cluster = 3 * TRIANGLES_PER_CLUSTER;
    let list = mesh
        .indices
        .chunks(per_cluster)
        .enumerate()
        .map(|(n, indices)| {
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
                bounds: Sphere::around(indices.iter().map(|&i| corner(i))),
                cone: normals.and_then(|normals| cone(&normals)),
            }
        })
        .collect();
    Clusters {
        list,
        bounds: Sphere::around(mesh.indices.iter().map(|&i| corner(i))),
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::shapes::Shape;
    use crate::scene::{Camera, vertex_order};

    fn position(mesh: &Mesh, i: u32) -> DVec3 {
        DVec3::from(mesh.vertices[i as usize].position.map(f64::from))
    }

    /// Whether `eye` is behind the plane of triangle `t` (f64, exact enough for
    /// triangles of some size).
    fn faces_away(mesh: &Mesh, t: &[u32], eye: DVec3) -> bool {
        let p = |i| position(mesh, i);
        let n = (p(t[1]) - p(t[0])).cross(p(t[2]) - p(t[0]));
        n.dot(eye - p(t[0])) < 0.0
    }

    /// Whether every corner of the triangles `indices` is outside one plane of the
    /// frustum of `clip_from_object` (f64).
    fn outside_the_view(mesh: &Mesh, indices: &[u32], clip_from_object: Mat4) -> bool {
        let clip = clip_from_object.as_dmat4();
        let corners: Vec<_> = indices
            .iter()
            .map(|&i| clip * position(mesh, i).extend(1.0))
            .collect();
        let planes: [fn(glam::DVec4) -> f64; 6] = [
            |p| p.w + p.x,
            |p| p.w - p.x,
            |p| p.w + p.y,
            |p| p.w - p.y,
            |p| p.z,
            |p| p.w - p.z,
        ];
        planes
            .iter()
            .any(|plane| corners.iter().all(|&p| plane(p) < 0.0))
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

    /// A camera at `eye` looking at `target`, and its clip matrix for a square image.
    fn camera(eye: Vec3, target: Vec3) -> (Camera, Mat4) {
        let camera = Camera {
            position: eye,
            target,
            up: if eye.x.abs() + eye.z.abs() < 1e-3 {
                Vec3::X
            } else {
                Vec3::Y
            },
            fov_y_degrees: 50.0,
            near: 0.05,
            far: 8.0,
        };
        let clip = camera.projection(1.0) * camera.view();
        (camera, clip)
    }

    /// Cameras all round the mesh, near and far, on a spiral, looking at it and past it.
    fn cameras() -> impl Iterator<Item = (Camera, Mat4)> {
        (0..200).map(|k| {
            let t = k as f32 / 200.0;
            let (z, turn) = (1.0 - 2.0 * t, 37.0 * t);
            let ring = (1.0 - z * z).sqrt();
            let distance = 1.05 + 6.0 * t * t;
            let eye = Vec3::new(ring * turn.cos(), z, ring * turn.sin()) * distance;
            let target = Vec3::new(0.0, 1.5 * (k % 3) as f32 - 1.5, 0.0);
            camera(eye, target)
        })
    }

    fn meshes() -> [Mesh; 3] {
        [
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
        ]
    }

    /// The clusters `viewpoint` has drawn, by `visible_ranges`, after checking
    /// the ranges are in order, apart and never empty.
    fn drawn(clusters: &Clusters, viewpoint: Viewpoint) -> Vec<bool> {
        let mut drawn = vec![false; clusters.as_slice().len()];
        let per_cluster = 3 * TRIANGLES_PER_CLUSTER as u32;
        let mut end = 0;
        for (first, count) in clusters.visible_ranges(viewpoint) {
            assert!(
                first > end || (first == 0 && end == 0),
                "{first} after {end}"
            );
            assert!(count > 0);
            end = first + count;
            drawn[(first / per_cluster) as usize..end.div_ceil(per_cluster) as usize].fill(true);
        }
        drawn
    }

    #[test]
    fn a_cluster_left_out_faces_away_or_is_out_of_sight() {
        for mesh in meshes() {
            let clusters = clusters(&mesh);
            for (camera, clip) in cameras() {
                for culls_back_faces in [false, true] {
                    let eye = camera.position;
                    let viewpoint = Viewpoint::new(clip, eye, culls_back_faces);
                    let drawn = drawn(&clusters, viewpoint);
                    for (c, _) in clusters.as_slice().iter().zip(drawn).filter(|d| !d.1) {
                        let range =
                            c.first_index as usize..(c.first_index + c.index_count) as usize;
                        let indices = &mesh.indices[range];
                        let away = culls_back_faces
                            && indices
                                .chunks_exact(3)
                                .all(|t| faces_away(&mesh, t, eye.as_dvec3()));
                        assert!(
                            away || outside_the_view(&mesh, indices, clip),
                            "{c:?} from {eye}, culling back faces: {culls_back_faces}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn the_ranges_draw_only_clusters_that_may_show() {
        let mesh = sphere();
        let clusters = clusters(&mesh);
        assert_eq!(
            clusters.as_slice().len(),
            (mesh.indices.len() / 3).div_ceil(TRIANGLES_PER_CLUSTER)
        );
        let (mut some_drawn, mut some_left) = (false, false);
        for (camera, clip) in cameras() {
            let viewpoint = Viewpoint::new(clip, camera.position, true);
            for (c, drawn) in clusters.as_slice().iter().zip(drawn(&clusters, viewpoint)) {
                assert!(!drawn || viewpoint.may_see(c), "{c:?}");
                some_drawn |= drawn;
                some_left |= !drawn;
            }
        }
        assert!(some_drawn && some_left);
    }

    #[test]
    fn most_of_a_spheres_back_half_is_left_out_in_few_draws() {
        // The wgpu peer's workload: a 224 × 224 UV sphere seen from (0, 0, 3), all of
        // it in sight.
        let mesh = sphere();
        let clusters = clusters(&mesh);
        let (camera, clip) = camera(Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO);
        let eye = camera.position;
        let triangles = mesh.indices.len() / 3;
        let back = mesh
            .indices
            .chunks_exact(3)
            .filter(|t| faces_away(&mesh, t, eye.as_dvec3()))
            .count();
        let all: u32 = clusters
            .visible_ranges(Viewpoint::new(clip, eye, false))
            .map(|r| r.1 / 3)
            .sum();
        assert_eq!(all as usize, triangles);
        let ranges: Vec<_> = clusters
            .visible_ranges(Viewpoint::new(clip, eye, true))
            .collect();
        let drawn: u32 = ranges.iter().map(|r| r.1 / 3).sum();
        let left_out = (triangles - drawn as usize) as f64 / back as f64;
        eprintln!(
            "{} clusters, {} ranges, {drawn} of {triangles} triangles drawn, {:.1}% of the {back} facing away left out",
            clusters.as_slice().len(),
            ranges.len(),
            100.0 * left_out
        );
        assert!(left_out > 0.8, "{:.1}% left out", 100.0 * left_out);
        assert!(ranges.len() < 64, "{} draws", ranges.len());
    }

    #[test]
    fn what_is_out_of_sight_is_left_out() {
        let mesh = sphere();
        let clusters = clusters(&mesh);
        let drawn = |eye: Vec3, target: Vec3| -> u32 {
            let (camera, clip) = camera(eye, target);
            clusters
                .visible_ranges(Viewpoint::new(clip, camera.position, false))
                .map(|r| r.1 / 3)
                .sum()
        };
        let triangles = (mesh.indices.len() / 3) as u32;
        // Looking away, and from beyond the far plane: nothing.
        assert_eq!(drawn(Vec3::new(0.0, 0.0, 3.0), Vec3::new(0.0, 0.0, 6.0)), 0);
        assert_eq!(drawn(Vec3::new(0.0, 0.0, 12.0), Vec3::ZERO), 0);
        // Close, looking at the sphere's edge: part of it.
        let part = drawn(Vec3::new(0.0, 0.0, 1.6), Vec3::new(1.0, 0.0, 0.0));
        assert!(part > 0 && part < triangles / 2, "{part} of {triangles}");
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
        assert!(one.as_slice()[0].faces_away_from(behind));
        assert!(!one.as_slice()[0].faces_away_from(-behind));
        let both = clusters(&flat(vec![0, 1, 2, 0, 2, 1]));
        let both = both.as_slice()[0];
        assert!(!both.faces_away_from(behind) && !both.faces_away_from(-behind));
        // Three corners on a line: no normal to go by.
        let sliver = clusters(&flat(vec![0, 1, 2, 0, 1, 3]));
        assert!(!sliver.as_slice()[0].faces_away_from(behind));
        assert!(clusters(&Mesh::default()).as_slice().is_empty());
    }
}
