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
//!
//! [`scan`] is the algorithm itself: it reports each row's [`Span`] to an observer.
//! [`draw_triangle`] is the observer that turns every span into fragments; the
//! rasterization figure (`crate::raster_figure`) is another, which draws them.

use std::ops::Range;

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
/// every covered pixel (no depth test: that is the caller's): [`scan`], each span's
/// pixels turned into fragments.
pub fn draw_triangle<const N: usize>(
    triangle: [ClipVertex<N>; 3],
    width: u32,
    height: u32,
    mut fragment: impl FnMut(Fragment<N>),
) {
    scan(triangle, width, height, |span| {
        span.fragments().for_each(&mut fragment)
    });
}

/// The scanline algorithm over one triangle in a `width`×`height` target: clipped to
/// the depth range, projected to the screen and snapped to the subpixel grid, then
/// walked row by row, calling `span` for every row whose centre lies within it (top to
/// bottom; a clipped triangle is a polygon, walked as a fan of triangles). Rows and
/// columns outside the target are cut off.
pub fn scan<const N: usize>(
    triangle: [ClipVertex<N>; 3],
    width: u32,
    height: u32,
    mut span: impl FnMut(&Span<'_, N>),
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
            &mut span,
        );
    }
}

/// Where a clip-space position lands in a `width`×`height` target: the viewport
/// transform (NDC −1..1 to 0..width and 0..height, Y already down), snapped to the
/// subpixel grid as the rasterizer sees it.
pub fn screen_position(clip: Vec4, width: u32, height: u32) -> DVec2 {
    let w = f64::from(clip.w);
    let snap = |x: f64| (x * SUBPIXEL_STEPS).round() / SUBPIXEL_STEPS;
    let x = (f64::from(clip.x) / w + 1.0) * 0.5 * f64::from(width);
    let y = (f64::from(clip.y) / w + 1.0) * 0.5 * f64::from(height);
    DVec2::new(snap(x), snap(y))
}

/// One row of a triangle as the scanline algorithm walks it (the lecture's span): the
/// row's centre line y = row + ½ crosses the triangle's left edge at `left` and its
/// right edge at `right`, and the pixels whose centres lie in [left, right) (a centre
/// exactly on the left edge is in, one on the right edge out: the top-left rule) are
/// `columns`, cut to the target; it may be empty.
#[derive(Debug, Clone)]
pub struct Span<'a, const N: usize> {
    /// The row, 0 at the top; its centre is at y = row + 0.5.
    pub row: u32,
    /// Where the left edge crosses the row's centre line, in pixels.
    pub left: f64,
    /// Where the right edge crosses it.
    pub right: f64,
    /// The left edge, its upper end first, in framebuffer coordinates (snapped).
    pub left_edge: [DVec2; 2],
    /// The right edge, its upper end first.
    pub right_edge: [DVec2; 2],
    /// The pixels of the row whose centres lie in [left, right), within the target.
    pub columns: Range<u32>,
    /// Whether the triangle is front-facing (counter-clockwise on screen).
    pub front_facing: bool,
    left_values: Interpolants<N>,
    right_values: Interpolants<N>,
    gradients: &'a Gradients<N>,
}

impl<const N: usize> Span<'_, N> {
    /// The span's pixels, left to right, with the attributes interpolated
    /// perspective-correctly at their centres: a/w and 1/w linearly between the edges,
    /// a = (a/w)/(1/w).
    pub fn fragments(&self) -> impl Iterator<Item = Fragment<N>> + '_ {
        let width = self.right - self.left;
        self.columns.clone().map(move |col| {
            let xc = f64::from(col) + 0.5;
            let t = if width > 0.0 {
                (xc - self.left) / width
            } else {
                0.0
            };
            let at = self.left_values.lerp(&self.right_values, t);
            let w = 1.0 / at.inv_w;
            let attributes = at.over_w.map(|a| a * w);
            let derivative = |k: usize, axis: usize| {
                let (g, gw) = (self.gradients.over_w[k], self.gradients.inv_w);
                let (g, gw) = if axis == 0 { (g.x, gw.x) } else { (g.y, gw.y) };
                ((g - attributes[k] * gw) * w) as f32
            };
            Fragment {
                x: col,
                y: self.row,
                depth: at.depth as f32,
                attributes: attributes.map(|a| a as f32),
                dx: std::array::from_fn(|k| derivative(k, 0)),
                dy: std::array::from_fn(|k| derivative(k, 1)),
                front_facing: self.front_facing,
            }
        })
    }
}

/// Screen-space gradients of 1/w and of each a/w: constant over a triangle.
#[derive(Debug, Clone)]
struct Gradients<const N: usize> {
    inv_w: DVec2,
    over_w: [DVec2; N],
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
        let inv_w = 1.0 / f64::from(v.clip.w);
        ScreenVertex {
            position: screen_position(v.clip, width, height),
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

/// Walks one screen-space triangle row by row, reporting each row's span.
fn scan_triangle<const N: usize>(
    vertices: [&ScreenVertex<N>; 3],
    width: u32,
    height: u32,
    front_facing: bool,
    span: &mut impl FnMut(&Span<'_, N>),
) {
    let mut v = vertices;
    v.sort_by(|a, b| a.position.y.total_cmp(&b.position.y));
    let [top, middle, bottom] = v;
    if bottom.position.y == top.position.y {
        return;
    }
    // With a = (a/w)/(1/w), da/dx = (∂(a/w)/∂x − a·∂(1/w)/∂x)/(1/w), and so for y.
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
    let gradients = Gradients {
        inv_w: gradient([top.linear.inv_w, middle.linear.inv_w, bottom.linear.inv_w]),
        over_w: std::array::from_fn(|k| {
            gradient([
                top.linear.over_w[k],
                middle.linear.over_w[k],
                bottom.linear.over_w[k],
            ])
        }),
    };
    // Rows whose centre y + 0.5 lies in [top, bottom): a centre on the top edge is in.
    let first_row = (top.position.y - 0.5).ceil().max(0.0) as i64;
    let end_row = ((bottom.position.y - 0.5).ceil() as i64).min(i64::from(height));
    for row in first_row..end_row {
        let yc = row as f64 + 0.5;
        // The long edge top→bottom, and the short edge the row crosses.
        let long = [top, bottom];
        let short = if yc < middle.position.y {
            [top, middle]
        } else {
            [middle, bottom]
        };
        let (long_x, long_values) = edge_at(long[0], long[1], yc);
        let (short_x, short_values) = edge_at(short[0], short[1], yc);
        let ((left, left_values, left_edge), (right, right_values, right_edge)) =
            if long_x <= short_x {
                ((long_x, long_values, long), (short_x, short_values, short))
            } else {
                ((short_x, short_values, short), (long_x, long_values, long))
            };
        let [left_edge, right_edge] = [left_edge, right_edge].map(|e| e.map(|v| v.position));
        // Pixels whose centre x + 0.5 lies in [left, right): a centre on the left edge is in.
        let first_col = first_column_from(left_edge, yc, left).clamp(0, i64::from(width));
        let end_col = first_column_from(right_edge, yc, right).clamp(first_col, i64::from(width));
        span(&Span {
            row: row as u32,
            left,
            right,
            left_edge,
            right_edge,
            columns: first_col as u32..end_col as u32,
            front_facing,
            left_values,
            right_values,
            gradients: &gradients,
        });
    }
}

/// The first column whose centre lies at or right of where `edge` (its upper end
/// first) crosses the row centre line `yc`, computed there as `x`. The rounding of `x`
/// could put a centre that lies exactly on the edge on the wrong side, so the answer
/// is settled by the sign of the edge function at the centres next to it, which is
/// exact (as the GPU's integer edge functions are): the vertices are on the 1/256
/// grid, so each product is of numbers with at most 26 significant bits for vertices
/// within 2^17 pixels, and fits f64's 53.
fn first_column_from(edge: [DVec2; 2], yc: f64, x: f64) -> i64 {
    let [a, b] = edge;
    // ≥ 0 where the centre of column `col` is on or right of a→b (a.y < b.y).
    let side = |col: f64| (col + 0.5 - a.x) * (b.y - a.y) - (b.x - a.x) * (yc - a.y);
    let col = (x - 0.5).ceil();
    let col = if side(col - 1.0) >= 0.0 {
        col - 1.0
    } else if side(col) < 0.0 {
        col + 1.0
    } else {
        col
    };
    col as i64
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

    /// A vertex at pixel (x, y) of a `size`×`size` target, with attribute `a`.
    fn at_pixel(x: f64, y: f64, size: u32, a: f32) -> ClipVertex<1> {
        let ndc = |p: f64| (p / f64::from(size) * 2.0 - 1.0) as f32;
        vertex(ndc(x), ndc(y), 0.5, 1.0, a)
    }

    /// Each span's row, left and right crossings and columns.
    fn spans(triangle: [ClipVertex<1>; 3], size: u32) -> Vec<(u32, f64, f64, Range<u32>)> {
        let mut found = Vec::new();
        scan(triangle, size, size, |s| {
            found.push((s.row, s.left, s.right, s.columns.clone()))
        });
        found
    }

    /// An edge by its ends in pixels, the upper first.
    type Edge = ((f64, f64), (f64, f64));

    /// Twice the signed area of (a, b, c) in 1/256-pixel units, exactly (integers):
    /// positive where c is right of a→b with Y down and a above b.
    fn edge_function(a: (f64, f64), b: (f64, f64), c: (f64, f64)) -> i128 {
        let fixed = |v: f64| (v * 512.0) as i128; // centres are on the 1/512 grid too
        let (ax, ay, bx, by, cx, cy) = (
            fixed(a.0),
            fixed(a.1),
            fixed(b.0),
            fixed(b.1),
            fixed(c.0),
            fixed(c.1),
        );
        (cx - ax) * (by - ay) - (bx - ax) * (cy - ay)
    }

    #[test]
    fn spans_run_between_the_analytic_edge_crossings_at_each_row_centre() {
        let size = 32;
        let corners = [(3.25, 1.75), (27.5, 9.125), (9.875, 29.5)];
        let triangle = corners.map(|(x, y)| at_pixel(x, y, size, 0.0));
        let found = spans(triangle, size);
        // Rows whose centres lie in [top, bottom): 1.75 → row 2 (2.5), 29.5 → row 28.
        assert_eq!(
            found.iter().map(|s| s.0).collect::<Vec<_>>(),
            (2..29).collect::<Vec<_>>()
        );
        let edges = [(0, 1), (1, 2), (2, 0)].map(|(i, j)| {
            let (a, b) = (corners[i], corners[j]);
            if a.1 < b.1 { (a, b) } else { (b, a) }
        });
        for (row, left, right, columns) in &found {
            let yc = f64::from(*row) + 0.5;
            // The crossings of the edges whose [upper, lower) range holds the row.
            let mut crossings: Vec<(f64, Edge)> = edges
                .iter()
                .filter(|(a, b)| a.1 <= yc && yc < b.1)
                .map(|&(a, b)| (a.0 + (b.0 - a.0) * (yc - a.1) / (b.1 - a.1), (a, b)))
                .collect();
            crossings.sort_by(|p, q| p.0.total_cmp(&q.0));
            assert_eq!(crossings.len(), 2, "row {row}");
            let [(x0, left_edge), (x1, right_edge)] = [crossings[0], crossings[1]];
            assert!(
                (left - x0).abs() < 1e-9 && (right - x1).abs() < 1e-9,
                "row {row}: [{left}, {right}) vs [{x0}, {x1})"
            );
            // Centres on or right of the left edge, strictly left of the right one.
            let inside: Vec<u32> = (0..size)
                .filter(|&c| {
                    let centre = (f64::from(c) + 0.5, yc);
                    edge_function(left_edge.0, left_edge.1, centre) >= 0
                        && edge_function(right_edge.0, right_edge.1, centre) < 0
                })
                .collect();
            assert_eq!(columns.clone().collect::<Vec<_>>(), inside, "row {row}");
        }
    }

    #[test]
    fn a_centre_exactly_on_an_edge_is_decided_exactly() {
        // The edge a→b crosses row 79's centre line exactly at x = 11.5, the centre of
        // column 11, but a + (b − a)·t computes 11.500000000000004 there. The centre is
        // on the left edge of the triangle to the right (in) and on the right edge of
        // the one to the left (out), as the GPU's integer edge functions decide.
        let size = 128;
        let (a, b) = ((38.09765625, 74.0), (1.828125, 81.5));
        assert_eq!(
            edge_function(a, b, (11.5, 79.5)),
            0,
            "the centre is on the edge"
        );
        let v = |(x, y): (f64, f64)| at_pixel(x, y, size, 0.0);
        let covers = |third: (f64, f64)| {
            let mut covered = false;
            draw_triangle([v(a), v(b), v(third)], size, size, |f| {
                covered |= (f.x, f.y) == (11, 79)
            });
            covered
        };
        assert!(
            covers((60.0, 78.0)),
            "on the left edge of the triangle to the right"
        );
        assert!(
            !covers((0.0, 76.0)),
            "on the right edge of the triangle to the left"
        );
    }

    #[test]
    fn two_triangles_sharing_an_edge_cover_each_pixel_once() {
        // The shared edge a→b runs through the centres (1.5, 0.5), (2.5, 3.5) and
        // (3.5, 6.5) at a slope of 1/3 (its crossings are not exact in binary).
        let size = 12;
        let (a, b, c, d) = ((1.5, 0.5), (4.5, 9.5), (9.0, 2.0), (0.25, 8.0));
        let v = |(x, y): (f64, f64)| at_pixel(x, y, size, 0.0);
        let mut owner = vec![Vec::new(); (size * size) as usize];
        for (name, triangle) in [("right", [a, b, c]), ("left", [a, d, b])] {
            draw_triangle(triangle.map(v), size, size, |f| {
                owner[(f.y * size + f.x) as usize].push(name)
            });
        }
        for y in 0..size {
            for x in 0..size {
                let centre = (f64::from(x) + 0.5, f64::from(y) + 0.5);
                let owners = &owner[(y * size + x) as usize];
                assert!(owners.len() <= 1, "pixel ({x}, {y}) covered by {owners:?}");
                // Strictly inside the quad a, c, b, d (clockwise on screen): covered.
                let strictly_inside = [(a, c), (c, b), (b, d), (d, a)]
                    .iter()
                    .all(|&(p, q)| edge_function(p, q, centre) < 0);
                if strictly_inside {
                    assert_eq!(owners.len(), 1, "pixel ({x}, {y}) is inside the quad");
                }
                // On the shared edge (its upper end a excluded: a top vertex's row has
                // an empty span): the right triangle's, whose left edge it is.
                if edge_function(a, b, centre) == 0 && centre.1 > a.1 && centre.1 < b.1 {
                    assert_eq!(owners, &["right"], "pixel ({x}, {y}) on the shared edge");
                }
            }
        }
        let on_edge = [(2, 3), (3, 6)];
        assert!(on_edge.iter().all(|&(x, y)| owner[y * 12 + x] == ["right"]));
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
