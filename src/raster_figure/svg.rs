//! The figure drawn as SVG: every pixel a cell with its centre marked, the filled
//! cells in their interpolated colours, each triangle's edges, each row's span from
//! the left edge (a closed end: a centre there is in) to the right edge (an open end:
//! a centre there is out), the centres that lie exactly on an edge ringed, and the
//! vertices labelled P1, P2, ….

use std::fmt::Write as _;

use glam::{DVec2, Vec3};

use super::Trace;
use crate::color;
use crate::error::Result;

/// Where the grid starts: room for the column numbers above and the row numbers left.
const LEFT: f64 = 28.0;
const TOP: f64 = 24.0;
/// Room right of and below the grid for the vertices' labels.
const MARGIN: f64 = 28.0;
/// The height of the legend under the grid.
const LEGEND: f64 = 40.0;
/// The colours the spans of successive triangles are drawn in, so that two triangles
/// meeting at an edge can be told apart.
const SPAN_COLORS: [&str; 2] = ["#1b4fa0", "#b0206e"];
/// Uncovered cells and the lines between cells.
const EMPTY_CELL: &str = "#f4f4f4";
const GRID: &str = "#808080";

/// An SVG drawing and its size.
#[derive(Debug, Clone, PartialEq)]
pub struct Svg {
    /// The document.
    pub text: String,
    /// Its width in CSS pixels.
    pub width: u32,
    /// Its height.
    pub height: u32,
}

/// The diagram of `trace` with each pixel `cell` units wide (2 to 64).
pub fn svg(trace: &Trace, cell: u32) -> Result<Svg> {
    super::check_cell(cell)?;
    let cell_units = cell;
    let cell = f64::from(cell);
    let (w, h) = (f64::from(trace.width), f64::from(trace.height));
    let (width, height) = (
        (LEFT + MARGIN) as u32 + trace.width * cell_units,
        (TOP + MARGIN + LEGEND) as u32 + trace.height * cell_units,
    );
    // A point in pixels to the drawing's units.
    let at = |p: DVec2| (LEFT + p.x * cell, TOP + p.y * cell);
    let mut out = String::new();
    let _ = writeln!(
        out,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width}\" height=\"{height}\" \
         viewBox=\"0 0 {width} {height}\" font-family=\"sans-serif\">\n\
         <rect width=\"{width}\" height=\"{height}\" fill=\"white\"/>"
    );

    // The cells: filled where a span filled the pixel (the last triangle's colour, as
    // drawn), with the grid over them.
    let mut fill = vec![None; (trace.width * trace.height) as usize];
    for triangle in &trace.triangles {
        for (x, y, c) in triangle.pixels() {
            fill[(y * trace.width + x) as usize] = Some(c);
        }
    }
    out.push_str("<g stroke=\"none\">\n");
    for y in 0..trace.height {
        for x in 0..trace.width {
            let (px, py) = at(DVec2::new(f64::from(x), f64::from(y)));
            let color = fill[(y * trace.width + x) as usize].map_or(EMPTY_CELL.into(), hex);
            let _ = writeln!(
                out,
                "<rect x=\"{px}\" y=\"{py}\" width=\"{cell}\" height=\"{cell}\" fill=\"{color}\"/>"
            );
        }
    }
    out.push_str("</g>\n");
    let _ = writeln!(out, "<g stroke=\"{GRID}\" stroke-width=\"0.6\">");
    for x in 0..=trace.width {
        let (px, _) = at(DVec2::new(f64::from(x), 0.0));
        let _ = writeln!(
            out,
            "<line x1=\"{px}\" y1=\"{TOP}\" x2=\"{px}\" y2=\"{}\"/>",
            TOP + h * cell
        );
    }
    for y in 0..=trace.height {
        let (_, py) = at(DVec2::new(0.0, f64::from(y)));
        let _ = writeln!(
            out,
            "<line x1=\"{LEFT}\" y1=\"{py}\" x2=\"{}\" y2=\"{py}\"/>",
            LEFT + w * cell
        );
    }
    out.push_str("</g>\n");
    // Column and row numbers.
    let _ = writeln!(
        out,
        "<g font-size=\"10\" fill=\"#666\" text-anchor=\"middle\">"
    );
    for x in 0..trace.width {
        let (px, _) = at(DVec2::new(f64::from(x) + 0.5, 0.0));
        let _ = writeln!(out, "<text x=\"{px}\" y=\"{}\">{x}</text>", TOP - 8.0);
    }
    for y in 0..trace.height {
        let (_, py) = at(DVec2::new(0.0, f64::from(y) + 0.5));
        let _ = writeln!(
            out,
            "<text x=\"{}\" y=\"{}\">{y}</text>",
            LEFT - 12.0,
            py + 3.5
        );
    }
    out.push_str("</g>\n");

    // The edges of every triangle.
    out.push_str(
        "<g fill=\"none\" stroke=\"#222\" stroke-width=\"1.4\" stroke-linejoin=\"round\">\n",
    );
    for triangle in &trace.triangles {
        let points: Vec<String> = triangle
            .corners
            .iter()
            .map(|&p| {
                let (x, y) = at(p);
                format!("{x},{y}")
            })
            .collect();
        let _ = writeln!(out, "<polygon points=\"{}\"/>", points.join(" "));
    }
    out.push_str("</g>\n");

    // The spans: a line along each row's centre from the left crossing to the right,
    // closed at the left end, open at the right.
    for (k, triangle) in trace.triangles.iter().enumerate() {
        let stroke = SPAN_COLORS[k % SPAN_COLORS.len()];
        let _ = writeln!(out, "<g stroke=\"{stroke}\" stroke-width=\"1.6\">");
        for span in &triangle.spans {
            let yc = f64::from(span.row) + 0.5;
            let (x0, y) = at(DVec2::new(span.left, yc));
            let (x1, _) = at(DVec2::new(span.right, yc));
            let _ = writeln!(
                out,
                "<line x1=\"{x0}\" y1=\"{y}\" x2=\"{x1}\" y2=\"{y}\"/>\
                 <circle cx=\"{x0}\" cy=\"{y}\" r=\"2.6\" fill=\"{stroke}\"/>\
                 <circle cx=\"{x1}\" cy=\"{y}\" r=\"2.6\" fill=\"white\"/>"
            );
        }
        out.push_str("</g>\n");
    }

    // The pixel centres: dark where the pixel is filled; ringed where exactly on an edge.
    let _ = writeln!(out, "<g>");
    for y in 0..trace.height {
        for x in 0..trace.width {
            let centre = DVec2::new(f64::from(x) + 0.5, f64::from(y) + 0.5);
            let (cx, cy) = at(centre);
            let filled = fill[(y * trace.width + x) as usize].is_some();
            let dot = if filled { "#000" } else { "#aaa" };
            let _ = writeln!(
                out,
                "<circle cx=\"{cx}\" cy=\"{cy}\" r=\"1.6\" fill=\"{dot}\"/>"
            );
            let on_an_edge = trace
                .triangles
                .iter()
                .any(|t| (0..3).any(|i| on_segment(t.corners[i], t.corners[(i + 1) % 3], centre)));
            if on_an_edge {
                let _ = writeln!(
                    out,
                    "<circle cx=\"{cx}\" cy=\"{cy}\" r=\"4.8\" fill=\"none\" stroke=\"#000\" \
                     stroke-width=\"1.2\"/>"
                );
            }
        }
    }
    out.push_str("</g>\n");

    // The vertices in their colours, labelled away from their object's centre.
    let _ = writeln!(
        out,
        "<g font-size=\"13\" font-weight=\"bold\" text-anchor=\"middle\">"
    );
    for vertex in &trace.vertices {
        let siblings: Vec<DVec2> = trace
            .vertices
            .iter()
            .filter(|v| v.object == vertex.object)
            .map(|v| v.position)
            .collect();
        let centre = siblings.iter().copied().sum::<DVec2>() / siblings.len() as f64;
        let away = (vertex.position - centre).normalize_or(DVec2::Y);
        let (x, y) = at(vertex.position);
        let (lx, ly) = (x + away.x * 16.0, y + away.y * 16.0 + 4.5);
        let _ = writeln!(
            out,
            "<circle cx=\"{x}\" cy=\"{y}\" r=\"5\" fill=\"{}\" stroke=\"#000\" stroke-width=\"1.2\"/>\
             <text x=\"{lx:.1}\" y=\"{ly:.1}\" fill=\"#000\" stroke=\"white\" stroke-width=\"3\" \
             paint-order=\"stroke\">{}</text>",
            hex(vertex.color),
            vertex.label
        );
    }
    out.push_str("</g>\n");

    // The legend.
    let y = TOP + h * cell + MARGIN;
    let _ = writeln!(
        out,
        "<g font-size=\"10.5\" fill=\"#222\">\n\
         <line x1=\"{LEFT}\" y1=\"{y0}\" x2=\"{x1}\" y2=\"{y0}\" stroke=\"{s}\" stroke-width=\"1.6\"/>\
         <circle cx=\"{LEFT}\" cy=\"{y0}\" r=\"2.6\" fill=\"{s}\" stroke=\"{s}\" stroke-width=\"1.6\"/>\
         <circle cx=\"{x1}\" cy=\"{y0}\" r=\"2.6\" fill=\"white\" stroke=\"{s}\" stroke-width=\"1.6\"/>\
         <text x=\"{t}\" y=\"{y1}\">a row's span [left, right): a centre at its left end is in, at its right end out</text>\n\
         <circle cx=\"{x2}\" cy=\"{y2}\" r=\"4.8\" fill=\"none\" stroke=\"#000\" stroke-width=\"1.2\"/>\
         <text x=\"{t}\" y=\"{y3}\">a centre exactly on an edge: inside only on a left or a top edge</text>\n\
         </g>",
        y0 = y + 6.0,
        x1 = LEFT + 24.0,
        s = SPAN_COLORS[0],
        t = LEFT + 34.0,
        y1 = y + 10.0,
        x2 = LEFT + 12.0,
        y2 = y + 24.0,
        y3 = y + 28.0,
    );
    out.push_str("</svg>\n");
    Ok(Svg {
        text: out,
        width,
        height,
    })
}

/// Whether `c` lies exactly on the segment a–b (the edge function is exact for points
/// on the subpixel grid, as in the rasterizer).
fn on_segment(a: DVec2, b: DVec2, c: DVec2) -> bool {
    let cross = (c.x - a.x) * (b.y - a.y) - (b.x - a.x) * (c.y - a.y);
    cross == 0.0
        && c.x >= a.x.min(b.x)
        && c.x <= a.x.max(b.x)
        && c.y >= a.y.min(b.y)
        && c.y <= a.y.max(b.y)
}

/// A linear colour as the sRGB `#rrggbb` a PNG of it would hold.
fn hex(linear: Vec3) -> String {
    let [r, g, b] = linear.to_array().map(color::linear_to_srgb8);
    format!("#{r:02x}{g:02x}{b:02x}")
}
