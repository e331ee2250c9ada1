//! Whether a mesh is the closed, outward-facing boundary of a solid: the condition
//! under which culling its back faces cannot change a picture seen from outside it.
//!
//! Vertices are welded by position first (a UV seam or a faceted mesh repeats a
//! position with other normals or coordinates), to a grid of 1e-6 of the mesh's size.
//! Then every edge must be walked as often one way as the other (no border, no
//! flipped triangle), and every connected part must enclose a positive volume (its
//! triangles face outwards, not in). A position that straddles a grid line welds
//! apart and makes the mesh look open: that errs on the side of drawing both faces.

use glam::Vec3;

use super::mesh::Mesh;

impl Mesh {
    /// Whether the mesh is closed and its triangles face outwards (see the module docs).
    pub fn is_closed_outward(&self) -> bool {
        is_closed_outward(self)
    }
}

fn is_closed_outward(mesh: &Mesh) -> bool {
    let Some(bounds) = mesh.bounds() else {
        return false;
    };
    let step = (bounds.max - bounds.min).max_element() * 1e-6;
    if !(step > 0.0 && step.is_finite()) {
        return false;
    }
    // Each vertex's welded id: the vertices sorted by grid cell, a run of equal cells
    // one id. (Sorting rather than hashing: a few milliseconds for 100k triangles.)
    let cells: Vec<[i64; 3]> = mesh
        .vertices
        .iter()
        .map(|v| v.position.map(|x| (x / step).round() as i64))
        .collect();
    let mut order: Vec<u32> = (0..cells.len() as u32).collect();
    order.sort_unstable_by_key(|&i| cells[i as usize]);
    let mut welded = vec![0u32; cells.len()];
    let mut positions: Vec<Vec3> = Vec::new();
    for (k, &i) in order.iter().enumerate() {
        if k == 0 || cells[i as usize] != cells[order[k - 1] as usize] {
            positions.push(Vec3::from(mesh.vertices[i as usize].position));
        }
        welded[i as usize] = positions.len() as u32 - 1;
    }

    // Each edge as (lower id, higher id), +1 walked upwards, −1 downwards: closed and
    // consistently wound when every edge's walks sum to zero.
    let mut edges: Vec<(u64, i32)> = Vec::with_capacity(mesh.indices.len());
    let mut parts = DisjointSets::new(positions.len());
    let mut triangles = Vec::with_capacity(mesh.indices.len() / 3);
    for t in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [0, 1, 2].map(|i| welded[t[i] as usize]);
        // A triangle with two corners welded together covers no pixel.
        if a == b || b == c || c == a {
            continue;
        }
        for (u, v) in [(a, b), (b, c), (c, a)] {
            let (low, high, walk) = if u < v { (u, v, 1) } else { (v, u, -1) };
            edges.push(((u64::from(low) << 32) | u64::from(high), walk));
        }
        parts.join(a, b);
        parts.join(a, c);
        triangles.push([a, b, c]);
    }
    if triangles.is_empty() {
        return false;
    }
    edges.sort_unstable_by_key(|&(edge, _)| edge);
    let balanced = edges
        .chunk_by(|x, y| x.0 == y.0)
        .all(|walks| walks.iter().map(|&(_, w)| w).sum::<i32>() == 0);
    if !balanced {
        return false;
    }
    // Six times the signed volume each part encloses (the divergence theorem), by
    // the part's root.
    let mut volumes: Vec<Option<f64>> = vec![None; positions.len()];
    for [a, b, c] in triangles {
        let [pa, pb, pc] = [a, b, c].map(|i| positions[i as usize].as_dvec3());
        *volumes[parts.find(a) as usize].get_or_insert(0.0) += pa.dot(pb.cross(pc));
    }
    // Vertices no triangle uses are no part.
    volumes.iter().flatten().all(|&v| v > 0.0)
}

/// Union–find over vertex ids, to tell a mesh's connected parts apart.
struct DisjointSets {
    parent: Vec<u32>,
}

impl DisjointSets {
    fn new(n: usize) -> Self {
        DisjointSets {
            parent: (0..n as u32).collect(),
        }
    }

    fn find(&mut self, mut x: u32) -> u32 {
        while self.parent[x as usize] != x {
            let grandparent = self.parent[self.parent[x as usize] as usize];
            self.parent[x as usize] = grandparent;
            x = grandparent;
        }
        x
    }

    fn join(&mut self, a: u32, b: u32) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            self.parent[ra as usize] = rb;
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::scene::{Mesh, Shape};

    fn shape(spec: &str) -> Mesh {
        Shape::parse(spec).unwrap().unwrap().mesh()
    }

    #[test]
    fn closed_shapes_are_closed_and_open_ones_are_not() {
        for spec in [
            "sphere",
            "sphere:stacks=3,slices=5",
            "icosphere",
            "cube",
            "torus",
            "cylinder",
        ] {
            let mesh = shape(spec);
            assert!(mesh.is_closed_outward(), "{spec}");
            assert!(mesh.faceted().is_closed_outward(), "{spec} faceted");
        }
        let plane = shape("plane");
        assert!(!plane.is_closed_outward());
        assert!(!shape("cylinder:caps=0").is_closed_outward());
    }

    #[test]
    fn a_hole_or_an_inside_out_part_opens_it() {
        let mut sphere = shape("sphere");
        let whole = sphere.clone();
        sphere.indices.truncate(sphere.indices.len() - 3);
        assert!(!sphere.is_closed_outward(), "a missing triangle");

        let mut inverted = whole.clone();
        for t in inverted.indices.chunks_exact_mut(3) {
            t.swap(1, 2);
        }
        assert!(!inverted.is_closed_outward(), "inside out");

        // Two spheres apart, one inside out.
        let mut two = whole.clone();
        let mut other = inverted.clone();
        for v in &mut other.vertices {
            v.position[0] += 5.0;
        }
        two.append(&other);
        assert!(!two.is_closed_outward(), "one part inside out");
        let mut both = whole.clone();
        let mut shifted = whole;
        for v in &mut shifted.vertices {
            v.position[0] += 5.0;
        }
        both.append(&shifted);
        assert!(both.is_closed_outward(), "two closed parts");
    }
}
