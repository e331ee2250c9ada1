//! The lecture's scanline algorithm (алгоритм построчной развертки): a triangle in
//! screen coordinates is filled row by row; on each row the two edges that cross it
//! give a span, and the span's pixels are filled left to right. Attributes are
//! interpolated perspective-correctly: a/w and 1/w are linear in screen space, so they
//! are interpolated along the edges and the span, and a = (a/w)/(1/w) at each pixel.
//!
//! The rules follow Vulkan's, so the picture matches the GPU's pixel for pixel where
//! it can: clipping against 0 ≤ z ≤ w, pixel centres at half-integers, vertices
//! snapped to 1/256 of a pixel (llvmpipe's subpixel precision), the top-left fill
//! convention (a centre exactly on a left or top edge is inside, on a right or bottom
//! edge outside) and counter-clockwise front faces with Y pointing down.

use glam::{DVec2, Vec4};

/// A vertex after the vertex stage: clip-space position and `N` attributes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClipVertex<const N: usize> {
    /// Homogeneous clip-space position.
    pub clip: Vec4,
    /// Attributes to interpolate.
    pub attributes: [f32; N],
}

/// A pixel a triangle covers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fragment<const N: usize> {
    /// Column, 0 at the left.
    pub x: u32,
    /// Row, 0 at the top.
    pub y: u32,
    /// Depth in 0..1 (NDC z).
    pub depth: f32,
    /// The attributes, interpolated perspective-correctly at the pixel centre.
    pub attributes: [f32; N],
    /// Their rates of change per pixel to the right, exactly at the centre.
    pub dx: [f32; N],
    /// Their rates of change per pixel downwards, exactly at the centre.
    pub dy: [f32; N],
    /// Whether the triangle is front-facing (counter-clockwise on screen).
    pub front_facing: bool,
}

/// Subpixel precision: vertices land on a grid of 1/2^8 pixel, as llvmpipe's do.
const SUBPIXEL_STEPS: f64 = 256.0;

/// Rasterizes one triangle into a `width`×`height` target, calling `fragment` for
/// every covered pixel (no depth test: that is the caller's).
pub fn draw_triangle<const N: usize>(
    triangle: [ClipVertex<N>; 3],
    width: u32,
    height: u32,
    mut fragment: impl FnMut(Fragment<N>),
) {
    let polygon = clip_to_depth_range(&triangle);
    if polygon.len() < 3 {
        return;
    }
    let screen: Vec<ScreenVertex<N>> = polygon
        .iter()
        .map(|v| ScreenVertex::new(v, width, height))
        .collect();
    // Clipping keeps the orientation, so the clipped polygon's area has the sign of
    // the triangle's. Vulkan's area is −½Σ(x_i·y_{i+1} − x_{i+1}·y_i) in framebuffer
    // coordinates (Y down); positive means counter-clockwise, the front face.
    let twice_area: f64 = (0..screen.len())
        .map(|i| {
            let (a, b) = (screen[i].position, screen[(i + 1) % screen.len()].position);
            a.x * b.y - b.x * a.y
        })
        .sum();
    if twice_area == 0.0 {
        return;
    }
    let front_facing = -twice_area > 0.0;
    for i in 1..screen.len() - 1 {
        scan_triangle(
            [&screen[0], &screen[i], &screen[i + 1]],
            width,
            height,
            front_facing,
            &mut fragment,
        );
    }
}

/// A vertex in framebuffer coordinates, with what is interpolated linearly there:
/// depth, 1/w and each attribute divided by w.
#[derive(Debug, Clone, Copy)]
struct ScreenVertex<const N: usize> {
    position: DVec2,
    linear: Interpolants<N>,
}

/// Depth, 1/w and a/w: the quantities that vary linearly across the screen.
#[derive(Debug, Clone, Copy)]
struct Interpolants<const N: usize> {
    depth: f64,
    inv_w: f64,
    over_w: [f64; N],
}

impl<const N: usize> Interpolants<N> {
    fn lerp(&self, other: &Self, t: f64) -> Self {
        let mut over_w = [0.0; N];
        for (i, value) in over_w.iter_mut().enumerate() {
            *value = self.over_w[i] + (other.over_w[i] - self.over_w[i]) * t;
        }
        Interpolants {
            depth: self.depth + (other.depth - self.depth) * t,
            inv_w: self.inv_w + (other.inv_w - self.inv_w) * t,
            over_w,
        }
    }
}

impl<const N: usize> ScreenVertex<N> {
    fn new(v: &ClipVertex<N>, width: u32, height: u32) -> Self {
        let w = f64::from(v.clip.w);
        let snap = |x: f64| (x * SUBPIXEL_STEPS).round() / SUBPIXEL_STEPS;
        // The viewport transform: NDC −1..1 to 0..width and 0..height (Y already down).
        let x = (f64::from(v.clip.x) / w + 1.0) * 0.5 * f64::from(width);
        let y = (f64::from(v.clip.y) / w + 1.0) * 0.5 * f64::from(height);
        let inv_w = 1.0 / w;
        ScreenVertex {
            position: DVec2::new(snap(x), snap(y)),
            linear: Interpolants {
                depth: f64::from(v.clip.z) * inv_w,
                inv_w,
                over_w: v.attributes.map(|a| f64::from(a) * inv_w),
            },
        }
    }
}

/// Sutherland–Hodgman clipping of the triangle against z ≥ 0 and z ≤ w, the depth
/// range of Vulkan's clip space. (x and y need no clipping: spans are cut at the
/// target's edges.)
fn clip_to_depth_range<const N: usize>(triangle: &[ClipVertex<N>; 3]) -> Vec<ClipVertex<N>> {
    let mut polygon = triangle.to_vec();
    let planes: [fn(&Vec4) -> f32; 2] = [|c| c.z, |c| c.w - c.z];
    for distance in planes {
        let mut clipped = Vec::with_capacity(polygon.len() + 1);
        for i in 0..polygon.len() {
            let (a, b) = (&polygon[i], &polygon[(i + 1) % polygon.len()]);
            let (da, db) = (distance(&a.clip), distance(&b.clip));
            if da >= 0.0 {
                clipped.push(*a);
            }
            if (da >= 0.0) != (db >= 0.0) {
                let t = da / (da - db);
                let mut attributes = [0.0; N];
                for (k, value) in attributes.iter_mut().enumerate() {
                    *value = a.attributes[k] + (b.attributes[k] - a.attributes[k]) * t;
                }
                clipped.push(ClipVertex {
                    clip: a.clip + (b.clip - a.clip) * t,
                    attributes,
                });
            }
        }
        polygon = clipped;
        if polygon.len() < 3 {
            break;
        }
    }
    polygon
}

/// Fills one screen-space triangle row by row.
fn scan_triangle<const N: usize>(
    vertices: [&ScreenVertex<N>; 3],
    width: u32,
    height: u32,
    front_facing: bool,
    fragment: &mut impl FnMut(Fragment<N>),
) {
    let mut v = vertices;
    v.sort_by(|a, b| a.position.y.total_cmp(&b.position.y));
    let [top, middle, bottom] = v;
    if bottom.position.y == top.position.y {
        return;
    }
    // Screen-space gradients of 1/w and of each a/w: constant over the triangle. With
    // a = (a/w)/(1/w), da/dx = (∂(a/w)/∂x − a·∂(1/w)/∂x)/(1/w), and so for y.
    let gradient = |q: [f64; 3]| {
        let [p0, p1, p2] = [top.position, middle.position, bottom.position];
        let det = (p1.x - p0.x) * (p2.y - p0.y) - (p2.x - p0.x) * (p1.y - p0.y);
        if det == 0.0 {
            return DVec2::ZERO;
        }
        DVec2::new(
            ((q[1] - q[0]) * (p2.y - p0.y) - (q[2] - q[0]) * (p1.y - p0.y)) / det,
            ((q[2] - q[0]) * (p1.x - p0.x) - (q[1] - q[0]) * (p2.x - p0.x)) / det,
        )
    };
    let inv_w_gradient = gradient([top.linear.inv_w, middle.linear.inv_w, bottom.linear.inv_w]);
    let over_w_gradients: [DVec2; N] = std::array::from_fn(|k| {
        gradient([
            top.linear.over_w[k],
            middle.linear.over_w[k],
            bottom.linear.over_w[k],
        ])
    });
    // Rows whose centre y + 0.5 lies in [top, bottom): a centre on the top edge is in.
    let first_row = (top.position.y - 0.5).ceil().max(0.0) as i64;
    let end_row = ((bottom.position.y - 0.5).ceil() as i64).min(i64::from(height));
    for row in first_row..end_row {
        let yc = row as f64 + 0.5;
        // The long edge top→bottom, and the short edge the row crosses.
        let long = edge_at(top, bottom, yc);
        let short = if yc < middle.position.y {
            edge_at(top, middle, yc)
        } else {
            edge_at(middle, bottom, yc)
        };
        let (left, right) = if long.0 <= short.0 {
            (long, short)
        } else {
            (short, long)
        };
        // Pixels whose centre x + 0.5 lies in [left, right): a centre on the left edge is in.
        let first_col = (left.0 - 0.5).ceil().max(0.0) as i64;
        let end_col = ((right.0 - 0.5).ceil() as i64).min(i64::from(width));
        let span = right.0 - left.0;
        for col in first_col..end_col {
            let xc = col as f64 + 0.5;
            let at = left.1.lerp(
                &right.1,
                if span > 0.0 {
                    (xc - left.0) / span
                } else {
                    0.0
                },
            );
            let w = 1.0 / at.inv_w;
            let attributes = at.over_w.map(|a| a * w);
            let derivative = |k: usize, axis: usize| {
                let (g, gw) = (over_w_gradients[k], inv_w_gradient);
                let (g, gw) = if axis == 0 { (g.x, gw.x) } else { (g.y, gw.y) };
                ((g - attributes[k] * gw) * w) as f32
            };
            fragment(Fragment {
                x: col as u32,
                y: row as u32,
                depth: at.depth as f32,
                attributes: attributes.map(|a| a as f32),
                dx: std::array::from_fn(|k| derivative(k, 0)),
                dy: std::array::from_fn(|k| derivative(k, 1)),
                front_facing,
            });
        }
    }
}

/// Where the edge from `a` to `b` crosses the row at `y`, and the interpolants there.
fn edge_at<const N: usize>(
    a: &ScreenVertex<N>,
    b: &ScreenVertex<N>,
    y: f64,
) -> (f64, Interpolants<N>) {
    let dy = b.position.y - a.position.y;
    let t = if dy != 0.0 {
        (y - a.position.y) / dy
    } else {
        0.0
    };
    (
        a.position.x + (b.position.x - a.position.x) * t,
        a.linear.lerp(&b.linear, t),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vertex(x: f32, y: f32, z: f32, w: f32, a: f32) -> ClipVertex<1> {
        ClipVertex {
            clip: Vec4::new(x * w, y * w, z * w, w),
            attributes: [a],
        }
    }

    fn coverage(triangles: &[[ClipVertex<1>; 3]], size: u32) -> Vec<u32> {
        let mut counts = vec![0; (size * size) as usize];
        for t in triangles {
            draw_triangle(*t, size, size, |f| counts[(f.y * size + f.x) as usize] += 1);
        }
        counts
    }

    #[test]
    fn two_triangles_of_a_square_cover_each_pixel_once() {
        // The square −0.5..0.5 in NDC of an 8×8 target: pixels 2..6 in x and y.
        let (a, b, c, d) = (
            vertex(-0.5, -0.5, 0.5, 1.0, 0.0),
            vertex(0.5, -0.5, 0.5, 1.0, 0.0),
            vertex(0.5, 0.5, 0.5, 1.0, 0.0),
            vertex(-0.5, 0.5, 0.5, 1.0, 0.0),
        );
        let counts = coverage(&[[a, b, c], [a, c, d]], 8);
        for y in 0..8 {
            for x in 0..8 {
                let inside = (2..6).contains(&x) && (2..6).contains(&y);
                assert_eq!(counts[y * 8 + x], u32::from(inside), "pixel ({x}, {y})");
            }
        }
    }

    #[test]
    fn attributes_are_perspective_correct() {
        // A triangle whose right vertex is 3× farther: halfway across the screen, the
        // attribute is not halfway, but where 1/w says it is.
        let near = 1.0;
        let far = 3.0;
        let tri = [
            vertex(-1.0, -1.0, 0.5, near, 0.0),
            vertex(1.0, -1.0, 0.5, far, 1.0),
            vertex(-1.0, 1.0, 0.5, near, 0.0),
        ];
        let mut seen = None;
        draw_triangle(tri, 64, 64, |f| {
            if f.y == 0 && f.x == 31 {
                seen = Some(f.attributes[0]);
            }
        });
        // Row 0 (y = 0.5) runs from the left edge (x = 0, where a = 0 and w = 1) to the
        // edge from the right vertex down to the top-left one, crossed at x = 63.5.
        let t = 0.5 / 64.0;
        let (inv_w_right, a_over_w_right) =
            (1.0 / far + (1.0 / near - 1.0 / far) * t, (1.0 - t) / far);
        let s = 31.5 / 63.5;
        let expected = a_over_w_right * s / (1.0 / near + (inv_w_right - 1.0 / near) * s);
        let got = seen.expect("pixel (31, 0) is covered");
        assert!((got - expected).abs() < 1e-5, "{got} vs {expected}");
        assert!(
            got < 0.3,
            "linear interpolation would give about 0.5, not {got}"
        );
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let tri = [
            vertex(-1.0, -1.0, 0.5, 1.0, 0.0),
            vertex(1.0, -1.0, 0.5, 3.0, 1.0),
            vertex(-1.0, 1.0, 0.5, 1.0, 0.0),
        ];
        let mut values = std::collections::HashMap::new();
        let mut derivatives = std::collections::HashMap::new();
        draw_triangle(tri, 64, 64, |f| {
            values.insert((f.x, f.y), f.attributes[0]);
            derivatives.insert((f.x, f.y), (f.dx[0], f.dy[0]));
        });
        let (dx, dy) = derivatives[&(10, 10)];
        // Central differences of the interpolated values around the pixel.
        let cx = (values[&(11, 10)] - values[&(9, 10)]) / 2.0;
        let cy = (values[&(10, 11)] - values[&(10, 9)]) / 2.0;
        assert!(
            (dx - cx).abs() < 1e-3 && (dy - cy).abs() < 1e-3,
            "({dx}, {dy}) vs ({cx}, {cy})"
        );
    }

    #[test]
    fn triangles_crossing_the_near_plane_are_clipped() {
        // One vertex behind the eye (negative z and w): only the part in front is drawn.
        let tri = [
            vertex(-0.5, -0.5, 0.5, 1.0, 0.0),
            vertex(0.5, -0.5, 0.5, 1.0, 0.0),
            ClipVertex {
                clip: Vec4::new(0.0, 0.5, -1.0, -0.5),
                attributes: [0.0],
            },
        ];
        let mut depths = Vec::new();
        draw_triangle(tri, 16, 16, |f| depths.push(f.depth));
        assert!(!depths.is_empty());
        assert!(depths.iter().all(|d| (0.0..=1.0).contains(d)), "{depths:?}");
    }

    #[test]
    fn facing_follows_vulkan_counter_clockwise_with_y_down() {
        // In NDC with Y down, a → b → c going right then up the screen is clockwise as
        // the numbers read, counter-clockwise as the eye sees it.
        let (a, b, c) = (
            vertex(-0.5, 0.5, 0.5, 1.0, 0.0),
            vertex(0.5, 0.5, 0.5, 1.0, 0.0),
            vertex(0.0, -0.5, 0.5, 1.0, 0.0),
        );
        let mut facing = Vec::new();
        draw_triangle([a, b, c], 8, 8, |f| facing.push(f.front_facing));
        draw_triangle([a, c, b], 8, 8, |f| facing.push(!f.front_facing));
        assert!(!facing.is_empty() && facing.iter().all(|&f| f));
    }
}
