//! Triangle and vertex order for the vertex shader's reuse of its results.
//!
//! A GPU keeps the last few vertices it shaded in a small cache and shades a vertex
//! again when a triangle names it after it has left. lavapipe (llvmpipe's draw module)
//! cuts an indexed draw into segments of 1,023 indices and shades each distinct vertex
//! of a segment once, so there too the cost is the number of distinct vertices per
//! run of a few hundred triangles. A UV sphere listed row by row names each vertex
//! again a whole row later: about one vertex shaded per triangle, twice what the mesh
//! has. [`for_vertex_reuse`] reorders the triangles with Tipsify (Sander, Nehab and
//! Barczak, "Fast Triangle Reordering for Vertex Locality and Reduced Overdraw",
//! SIGGRAPH 2007): it fans around one vertex after another, choosing next the vertex
//! still in the cache that the most triangles wait for, which sweeps a grid in narrow
//! strips. The vertices are then renumbered in the order the triangles first name
//! them, so that each segment reads a short stretch of the vertex buffer.
//!
//! Each triangle keeps its corners in their order (its winding and its first vertex,
//! which flat shading reads), so a draw's pixels are the same wherever the depth test
//! decides between triangles; only where the order of drawing decides (blending
//! within one mesh, equal depths) could they differ, and those meshes are drawn in
//! their own order (`gpu_scene`).

use super::mesh::Mesh;

/// The post-transform cache Tipsify plans for: 16 entries, as the paper's results
/// and common GPUs use; a strip of about half that width also keeps a 1,023-index
/// segment of lavapipe's to about 0.6 distinct vertices a triangle.
pub const CACHE_SIZE: usize = 16;

/// `mesh` with its triangles in Tipsify's order and its vertices numbered by first use
/// (vertices no triangle names keep their order, after the rest). Every triangle is
/// the same triangle, corners in the same order; the vertices are the same vertices.
/// Takes memory of about five times the index list besides the copy it returns.
pub fn for_vertex_reuse(mesh: &Mesh) -> Mesh {
    let order = tipsify(&mesh.indices, mesh.vertices.len(), CACHE_SIZE);
    let (vertices, indices) = by_first_use(&mesh.vertices, &order);
    Mesh { vertices, indices }
}

/// About the bytes [`for_vertex_reuse`] takes for `mesh`: the copy it returns, and
/// per vertex its triangle offsets, counts, cache times and new number, per corner
/// the triangle list, the order and the stack of dead ends.
pub fn bytes_needed(mesh: &Mesh) -> u64 {
    let (vertices, corners) = (mesh.vertices.len() as u64, mesh.indices.len() as u64);
    let copy = vertices * size_of::<super::Vertex>() as u64 + 4 * corners;
    copy + vertices * (4 + 4 + 8 + 4 + 4) + corners * (4 + 4 + 4) + corners / 3
}

/// The triangles of `indices` (each index below `vertex_count`) in Tipsify's order
/// for a cache of `cache_size` vertices, each triangle's corners as they were.
pub fn tipsify(indices: &[u32], vertex_count: usize, cache_size: usize) -> Vec<u32> {
    let triangles = Triangles::new(indices, vertex_count);
    // What each vertex waits for: its triangles not yet emitted.
    let mut live = triangles.counts();
    // When each vertex last entered the cache, on a clock that ticks at every miss;
    // a vertex is still cached while the clock is within `cache_size` of that.
    let mut entered = vec![0usize; vertex_count];
    let mut clock = cache_size + 1;
    let mut emitted = vec![false; indices.len() / 3];
    // Vertices of recent triangles, to restart from where a fan runs out.
    let mut dead_ends: Vec<u32> = Vec::new();
    let mut candidates: Vec<u32> = Vec::new();
    let mut cursor = 0usize;
    let mut order = Vec::with_capacity(indices.len());
    let mut fan = next_live(&live, &mut cursor);
    while let Some(f) = fan {
        candidates.clear();
        for &t in triangles.of(f) {
            let t = t as usize;
            if emitted[t] {
                continue;
            }
            emitted[t] = true;
            for &v in &indices[3 * t..3 * t + 3] {
                order.push(v);
                dead_ends.push(v);
                candidates.push(v);
                let v = v as usize;
                live[v] -= 1;
                if clock - entered[v] > cache_size {
                    entered[v] = clock;
                    clock += 1;
                }
            }
        }
        // The candidate that will still be cached once its own fan is emitted (each
        // triangle brings at most two new vertices), the longest cached first; failing
        // one, a recent vertex with triangles left, failing that the next in the list.
        let mut best: Option<(usize, u32)> = None;
        for &v in &candidates {
            let (age, waiting) = (clock - entered[v as usize], live[v as usize] as usize);
            if waiting == 0 {
                continue;
            }
            let priority = if age + 2 * waiting <= cache_size {
                age
            } else {
                0
            };
            if best.is_none_or(|(p, _)| priority > p) {
                best = Some((priority, v));
            }
        }
        fan = match best {
            Some((_, v)) => Some(v),
            None => std::iter::from_fn(|| dead_ends.pop())
                .find(|&d| live[d as usize] > 0)
                .or_else(|| next_live(&live, &mut cursor)),
        };
    }
    order
}

/// The first vertex from `cursor` on that still has triangles, moving the cursor there.
fn next_live(live: &[u32], cursor: &mut usize) -> Option<u32> {
    while *cursor < live.len() {
        if live[*cursor] > 0 {
            return Some(*cursor as u32);
        }
        *cursor += 1;
    }
    None
}

/// Each vertex's triangles, in one list (compressed rows): vertex v's are
/// `list[start[v]..start[v + 1]]`, a triangle twice where it names v twice.
struct Triangles {
    start: Vec<u32>,
    list: Vec<u32>,
}

impl Triangles {
    fn new(indices: &[u32], vertex_count: usize) -> Self {
        let mut start = vec![0u32; vertex_count + 1];
        for &v in indices {
            start[v as usize + 1] += 1;
        }
        for v in 0..vertex_count {
            start[v + 1] += start[v];
        }
        let mut next = start.clone();
        let mut list = vec![0u32; indices.len()];
        for (t, triangle) in indices.chunks_exact(3).enumerate() {
            for &v in triangle {
                let slot = &mut next[v as usize];
                list[*slot as usize] = t as u32;
                *slot += 1;
            }
        }
        Triangles { start, list }
    }

    fn of(&self, v: u32) -> &[u32] {
        let v = v as usize;
        &self.list[self.start[v] as usize..self.start[v + 1] as usize]
    }

    /// How many corners each vertex is.
    fn counts(&self) -> Vec<u32> {
        self.start.windows(2).map(|w| w[1] - w[0]).collect()
    }
}

/// `vertices` renumbered in the order `indices` first names them, the ones it never
/// names last, and `indices` in the new numbers.
fn by_first_use<V: Copy>(vertices: &[V], indices: &[u32]) -> (Vec<V>, Vec<u32>) {
    const UNSEEN: u32 = u32::MAX;
    let mut renumbered = vec![UNSEEN; vertices.len()];
    let mut order = Vec::with_capacity(vertices.len());
    let indices = indices
        .iter()
        .map(|&v| {
            let new = &mut renumbered[v as usize];
            if *new == UNSEEN {
                *new = order.len() as u32;
                order.push(v);
            }
            *new
        })
        .collect();
    order.extend((0..vertices.len() as u32).filter(|&v| renumbered[v as usize] == UNSEEN));
    let vertices = order.iter().map(|&v| vertices[v as usize]).collect();
    (vertices, indices)
}

#[cfg(test)]
mod tests {
    use std::collections::HashSet;

    use super::*;
    use crate::scene::shapes::Shape;

    /// The triangles as their corners' positions, each in its corners' order (the
    /// winding and the first vertex, which flat shading reads): the same list, once
    /// sorted, whatever the numbering and the order of the triangles.
    fn triangle_set(mesh: &Mesh) -> Vec<[[u32; 3]; 3]> {
        let mut triangles: Vec<_> = mesh
            .indices
            .chunks_exact(3)
            .map(|t| [0, 1, 2].map(|k| mesh.vertices[t[k] as usize].position.map(f32::to_bits)))
            .collect();
        triangles.sort_unstable();
        triangles
    }

    /// Vertices shaded per triangle by lavapipe's split: 1,023-index segments, each
    /// shading its distinct vertices once (the direct-mapped table of 256 that finds
    /// them counts a collision as another vertex, as it does).
    fn shaded_per_triangle(indices: &[u32]) -> f64 {
        let mut shaded = 0usize;
        for segment in indices.chunks(1023) {
            let mut table = [u32::MAX; 256];
            for &v in segment {
                let slot = &mut table[v as usize % 256];
                if *slot != v {
                    *slot = v;
                    shaded += 1;
                }
            }
        }
        shaded as f64 / (indices.len() / 3) as f64
    }

    #[test]
    fn the_same_triangles_with_the_same_corners_first() {
        let mesh = Shape::Torus {
            major: 1.0,
            minor: 0.3,
            rings: 40,
            sides: 24,
        }
        .mesh();
        let reordered = for_vertex_reuse(&mesh);
        assert_eq!(reordered.vertices.len(), mesh.vertices.len());
        assert_eq!(reordered.indices.len(), mesh.indices.len());
        assert_eq!(triangle_set(&reordered), triangle_set(&mesh));
        // Numbered by first use: each index is at most one past the highest before it.
        let mut highest = None::<u32>;
        for &v in &reordered.indices {
            assert!(
                highest.is_none_or(|h| v <= h + 1),
                "vertex {v} after {highest:?}"
            );
            highest = Some(highest.map_or(v, |h| h.max(v)));
        }
    }

    #[test]
    fn a_uv_sphere_shades_far_fewer_vertices_a_triangle() {
        let mesh = Shape::Sphere {
            stacks: 224,
            slices: 224,
        }
        .mesh();
        let before = shaded_per_triangle(&mesh.indices);
        let after = shaded_per_triangle(&for_vertex_reuse(&mesh).indices);
        // Row by row: about one a triangle; the ideal is the mesh's own ratio, ~0.5.
        let ideal = mesh.vertices.len() as f64 / (mesh.indices.len() / 3) as f64;
        assert!(before > 0.95, "row order shades {before:.3} a triangle");
        assert!(
            after < 0.7,
            "Tipsify's order shades {after:.3} a triangle (ideal {ideal:.3})"
        );
    }

    #[test]
    fn unused_vertices_are_kept_last_and_degenerate_triangles_kept() {
        let mesh = Mesh {
            vertices: (0..6)
                .map(|i| crate::scene::Vertex {
                    position: [i as f32, 0.0, 0.0],
                    ..Default::default()
                })
                .collect(),
            // Vertex 1 is named by nothing; the second triangle names vertex 3 twice.
            indices: vec![5, 4, 3, 3, 3, 2, 0, 2, 4],
        };
        let reordered = for_vertex_reuse(&mesh);
        assert_eq!(reordered.vertices.last().map(|v| v.position[0]), Some(1.0));
        assert_eq!(triangle_set(&reordered), triangle_set(&mesh));
        let distinct: HashSet<u32> = reordered.indices.iter().copied().collect();
        assert_eq!(distinct.len(), 5);
    }

    #[test]
    fn no_triangles_give_no_triangles() {
        assert!(tipsify(&[], 4, CACHE_SIZE).is_empty());
        assert!(tipsify(&[], 0, CACHE_SIZE).is_empty());
    }
}
