//! The crease test where many faces meet at one position: which of them are within
//! the crease angle of a corner's own face, and the sum of their weighted normals.
//!
//! Tested face by face, a position joined by k faces of k different normals (the apex
//! of a cone, a fan) costs k² dot products: 30,000 faces took a second, 300,000 would
//! take minutes. A k-d tree over the normals, each node holding its faces' sum and
//! bounding box, answers a query by adding whole subtrees whose box lies inside the
//! crease, skipping those outside it, and testing face by face only the leaves the
//! crease's boundary crosses. The faces counted are the same as face by face; only the
//! order of the sum differs, so [`CreaseTree::MIN_FACES`] keeps the few faces of an
//! ordinary vertex on the direct path, bit for bit as before.

use glam::Vec3;

/// Faces at one position, by normal, with the weighted normals they add.
pub struct CreaseTree {
    /// Each face's unit normal and what it adds to a sum (its normal times its angle
    /// at the position), in the order of the tree's leaves.
    faces: Vec<(Vec3, Vec3)>,
    nodes: Vec<Node>,
}

struct Node {
    /// The bounding box of the normals below.
    min: Vec3,
    max: Vec3,
    /// What they add together.
    sum: Vec3,
    /// Their range in `faces`.
    start: usize,
    end: usize,
    /// The two halves, unless this is a leaf.
    children: Option<(usize, usize)>,
}

/// Faces in a leaf: tested one by one.
const LEAF_FACES: usize = 8;
/// How far from the threshold a box's bound must be to decide for all its faces at
/// once; nearer, its faces are tested one by one, as the direct path tests them.
const MARGIN: f32 = 1e-5;

impl CreaseTree {
    /// Where fewer faces than this meet, testing each is cheaper than a tree.
    pub const MIN_FACES: usize = 64;

    /// A tree over `faces`: each one's unit normal and what it adds to a sum.
    pub fn new(faces: Vec<(Vec3, Vec3)>) -> CreaseTree {
        let mut tree = CreaseTree {
            faces,
            nodes: Vec::new(),
        };
        if !tree.faces.is_empty() {
            tree.build(0, tree.faces.len());
        }
        tree
    }

    /// Builds the node over `faces[start..end]`; its index.
    fn build(&mut self, start: usize, end: usize) -> usize {
        let slice = &self.faces[start..end];
        let (min, max, sum) = slice.iter().fold(
            (
                Vec3::splat(f32::INFINITY),
                Vec3::splat(f32::NEG_INFINITY),
                Vec3::ZERO,
            ),
            |(min, max, sum), &(n, w)| (min.min(n), max.max(n), sum + w),
        );
        let index = self.nodes.len();
        self.nodes.push(Node {
            min,
            max,
            sum,
            start,
            end,
            children: None,
        });
        if end - start > LEAF_FACES {
            // Split at the median of the widest axis.
            let axis = (max - min)
                .to_array()
                .iter()
                .enumerate()
                .fold(
                    0,
                    |best, (i, &w)| {
                        if w > (max - min)[best] { i } else { best }
                    },
                );
            let middle = (end - start) / 2;
            self.faces[start..end]
                .select_nth_unstable_by(middle, |a, b| a.0[axis].total_cmp(&b.0[axis]));
            let low = self.build(start, start + middle);
            let high = self.build(start + middle, end);
            self.nodes[index].children = Some((low, high));
        }
        index
    }

    /// The sum over the faces whose normal `n` has `own · n ≥ min_cos`.
    pub fn sum_within(&self, own: Vec3, min_cos: f32) -> Vec3 {
        let mut total = Vec3::ZERO;
        let mut stack = Vec::new();
        if !self.nodes.is_empty() {
            stack.push(0);
        }
        while let Some(i) = stack.pop() {
            let node = &self.nodes[i];
            // The least and greatest of own · n over the node's box.
            let (low, high) = (own * node.min, own * node.max);
            let (least, greatest) = (low.min(high).element_sum(), low.max(high).element_sum());
            if least >= min_cos + MARGIN {
                total += node.sum;
            } else if greatest < min_cos - MARGIN {
                continue;
            } else if let Some((a, b)) = node.children {
                stack.push(b);
                stack.push(a);
            } else {
                total += self.faces[node.start..node.end]
                    .iter()
                    .filter(|(n, _)| own.dot(*n) >= min_cos)
                    .map(|&(_, w)| w)
                    .sum::<Vec3>();
            }
        }
        total
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Normals spread over the sphere, and over a narrow cone (most faces of a fan
    /// within a crease of each other), with weights, from a fixed generator.
    fn faces(count: usize, spread: f32, seed: u64) -> Vec<(Vec3, Vec3)> {
        let mut state = seed;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 40) as f32 / (1u64 << 24) as f32
        };
        (0..count)
            .map(|_| {
                let z = 1.0 - spread * next();
                let phi = std::f32::consts::TAU * next();
                let r = (1.0 - z * z).max(0.0).sqrt();
                let n = Vec3::new(r * phi.cos(), r * phi.sin(), z).normalize();
                (n, n * (0.1 + 3.0 * next()))
            })
            .collect()
    }

    fn direct(faces: &[(Vec3, Vec3)], own: Vec3, min_cos: f32) -> Vec3 {
        faces
            .iter()
            .filter(|(n, _)| own.dot(*n) >= min_cos)
            .map(|&(_, w)| w)
            .sum()
    }

    #[test]
    fn the_tree_counts_the_faces_the_direct_test_counts() {
        for (spread, seed) in [(2.0, 1), (0.05, 2), (1.0, 3)] {
            let faces = faces(2000, spread, seed);
            let tree = CreaseTree::new(faces.clone());
            // Each face adding (1, 0, 0): the sum counts them, exactly.
            let ones: Vec<(Vec3, Vec3)> = faces.iter().map(|&(n, _)| (n, Vec3::X)).collect();
            let counter = CreaseTree::new(ones.clone());
            for degrees in [0.0f32, 1.0, 10.0, 30.0, 60.0, 89.0, 120.0, 180.0] {
                let min_cos = degrees.to_radians().cos() - 1e-5;
                for &(own, _) in faces.iter().step_by(37) {
                    let count = direct(&ones, own, min_cos).x;
                    assert_eq!(counter.sum_within(own, min_cos).x, count, "{degrees}°");
                    // The same faces, summed in another order.
                    let (a, b) = (tree.sum_within(own, min_cos), direct(&faces, own, min_cos));
                    assert!(
                        (a - b).length() <= 1e-4 * (1.0 + b.length()),
                        "{degrees}°, spread {spread}: {a} against {b}"
                    );
                }
            }
        }
        assert_eq!(
            CreaseTree::new(Vec::new()).sum_within(Vec3::Z, 0.5),
            Vec3::ZERO
        );
    }
}
