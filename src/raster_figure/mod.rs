//! The rasterization figure of the gallery: the lecture's scanline algorithm as the
//! CPU reference runs it over a scene's triangles. [`trace`] records what
//! [`reference::raster::scan`] reports for every triangle (each row's span between
//! its edges, and the pixels the span fills with their interpolated colours); [`svg`]
//! draws that record magnified, and [`magnify`] enlarges the GPU's picture of the
//! same scene beside it. Since the figure is drawn from the spans the reference
//! rasterizer walks, and not drawn again, it shows the algorithm the tests check.
//!
//! The colours are those of the scene's `uv` view, (u, v, 0): the scene format has
//! no vertex colours, and the texture coordinates are attributes interpolated exactly
//! as a colour would be.

mod svg;

use glam::{DVec2, Vec3};

use crate::error::{Error, Result};
use crate::image::{Image, Pixels};
use crate::reference::raster::{self, ClipVertex};
use crate::scene::{Component, Scene};

pub use svg::{Svg, svg};

/// The width of a pixel's cell in the gallery's figure, in CSS pixels.
pub const CELL: u32 = 24;

/// The largest picture the figure draws, per side: each pixel is a cell of the
/// diagram, so a picture beyond this is too large to read.
pub const MAX_SIDE: u32 = 64;

/// The scanline algorithm's record of a scene: every triangle's spans and the
/// vertices that bound them.
#[derive(Debug, Clone)]
pub struct Trace {
    /// The picture's width in pixels.
    pub width: u32,
    /// Its height.
    pub height: u32,
    /// Every triangle of every object, in drawing order.
    pub triangles: Vec<TracedTriangle>,
    /// Every object's distinct vertices, each labelled P1, P2, … in the order its
    /// triangles first name them.
    pub vertices: Vec<LabelledVertex>,
}

/// One triangle as the scanline algorithm walked it.
#[derive(Debug, Clone)]
pub struct TracedTriangle {
    /// The index of its object in the scene.
    pub object: usize,
    /// Its corners in framebuffer coordinates, snapped as the rasterizer sees them,
    /// in the mesh's order.
    pub corners: [DVec2; 3],
    /// Its spans, top to bottom.
    pub spans: Vec<TracedSpan>,
}

/// One row's span ([`raster::Span`]) and the pixels it filled.
#[derive(Debug, Clone)]
pub struct TracedSpan {
    /// The row; its centre line is y = row + 0.5.
    pub row: u32,
    /// Where the left edge crosses the centre line.
    pub left: f64,
    /// Where the right edge crosses it.
    pub right: f64,
    /// The pixels the span fills, left to right: their columns and colours (linear
    /// RGB), interpolated at their centres.
    pub pixels: Vec<(u32, Vec3)>,
}

/// A vertex of an object, where it lands on the screen, with its label and colour.
#[derive(Debug, Clone)]
pub struct LabelledVertex {
    /// The index of its object in the scene.
    pub object: usize,
    /// `P1`, `P2`, … within its object.
    pub label: String,
    /// Framebuffer coordinates, snapped.
    pub position: DVec2,
    /// The colour at the vertex (linear RGB).
    pub color: Vec3,
}

impl Trace {
    /// How many triangles cover each pixel, row by row.
    pub fn coverage(&self) -> Vec<u32> {
        let mut counts = vec![0; self.width as usize * self.height as usize];
        for triangle in &self.triangles {
            for (x, y, _) in triangle.pixels() {
                counts[(y * self.width + x) as usize] += 1;
            }
        }
        counts
    }

    /// The picture the spans paint, in linear RGB on a black background (the `uv`
    /// view's), later triangles over earlier ones.
    pub fn image(&self) -> Image {
        let mut pixels = vec![0.0; 4 * self.width as usize * self.height as usize];
        pixels.chunks_exact_mut(4).for_each(|p| p[3] = 1.0);
        for triangle in &self.triangles {
            for (x, y, color) in triangle.pixels() {
                let i = 4 * (y * self.width + x) as usize;
                pixels[i..i + 3].copy_from_slice(&color.to_array());
            }
        }
        Image::new(self.width, self.height, Pixels::LinearF32(pixels))
            .expect("four values per pixel")
    }
}

impl TracedTriangle {
    /// Every pixel it fills: column, row and colour.
    pub fn pixels(&self) -> impl Iterator<Item = (u32, u32, Vec3)> + '_ {
        self.spans
            .iter()
            .flat_map(|span| span.pixels.iter().map(|&(x, c)| (x, span.row, c)))
    }
}

/// Runs the reference rasterizer's scanline algorithm over every triangle of `scene`
/// and records its spans. The scene must show the `uv` view (the colours the figure
/// fills in), with one sample per pixel (the figure is about pixel centres), at most
/// [`MAX_SIDE`] pixels a side.
pub fn trace(scene: &Scene) -> Result<Trace> {
    scene.check()?;
    let settings = &scene.image;
    if settings.component != Component::Uv {
        return Err(Error::InvalidSetting(format!(
            "the rasterization figure fills the pixels with the colours of the `uv` view; \
             its scene shows `{}`: set component = \"uv\"",
            settings.component
        )));
    }
    if settings.msaa != 1 {
        return Err(Error::InvalidSetting(format!(
            "the rasterization figure samples each pixel at its centre; its scene asks for \
             msaa = {}: set msaa = 1",
            settings.msaa
        )));
    }
    let (width, height) = (settings.width, settings.height);
    if width > MAX_SIDE || height > MAX_SIDE {
        return Err(Error::InvalidSetting(format!(
            "the rasterization figure draws every pixel as a cell: {width}x{height} is too \
             large to read, at most {MAX_SIDE}x{MAX_SIDE}"
        )));
    }
    let camera = scene.resolved_camera();
    let view_proj = camera.projection(settings.aspect()) * camera.view();
    let mut triangles = Vec::new();
    let mut vertices: Vec<LabelledVertex> = Vec::new();
    for (object_index, object) in scene.objects.iter().enumerate() {
        let mesh = &object.mesh;
        // As the reference's vertex stage: the world position, then clip space.
        let clip: Vec<ClipVertex<2>> = mesh
            .vertices
            .iter()
            .map(|v| ClipVertex {
                clip: view_proj
                    * object
                        .transform
                        .transform_point3(Vec3::from(v.position))
                        .extend(1.0),
                attributes: v.uv,
            })
            .collect();
        let first_of_object = vertices.len();
        for corner_indices in mesh.indices.chunks_exact(3) {
            let corners = [0, 1, 2].map(|k| clip[corner_indices[k] as usize]);
            let screen = corners.map(|c| raster::screen_position(c.clip, width, height));
            for (corner, position) in corners.iter().zip(screen) {
                if !vertices[first_of_object..]
                    .iter()
                    .any(|v| v.position == position)
                {
                    vertices.push(LabelledVertex {
                        object: object_index,
                        label: format!("P{}", vertices.len() - first_of_object + 1),
                        position,
                        color: uv_color(corner.attributes),
                    });
                }
            }
            let mut spans = Vec::new();
            raster::scan(corners, width, height, |span| {
                spans.push(TracedSpan {
                    row: span.row,
                    left: span.left,
                    right: span.right,
                    pixels: span
                        .fragments()
                        .map(|f| (f.x, uv_color(f.attributes)))
                        .collect(),
                });
            });
            triangles.push(TracedTriangle {
                object: object_index,
                corners: screen,
                spans,
            });
        }
    }
    Ok(Trace {
        width,
        height,
        triangles,
        vertices,
    })
}

/// The colour the `uv` view shows for texture coordinates `uv`.
fn uv_color(uv: [f32; 2]) -> Vec3 {
    Vec3::new(uv[0], uv[1], 0.0)
}

/// The widths a magnified pixel may have, in pixels: one that shows the grid, up to
/// one whose picture is still a page's.
const CELLS: std::ops::RangeInclusive<u32> = 2..=64;

/// Refuses a cell width outside [`CELLS`].
fn check_cell(cell: u32) -> Result<()> {
    if CELLS.contains(&cell) {
        return Ok(());
    }
    Err(Error::InvalidSetting(format!(
        "a magnified pixel is {} to {} pixels wide, not {cell}",
        CELLS.start(),
        CELLS.end()
    )))
}

/// Grey of the lines between the cells of a magnified picture, as the diagram's.
const GRID_SRGB: [u8; 3] = [0x80, 0x80, 0x80];

/// `image` enlarged `cell` times by nearest neighbour, each pixel a `cell`×`cell`
/// square with a one-pixel grey line along its top and left sides (and the picture's
/// right and bottom edges), so that it can be laid beside the diagram cell for cell.
pub fn magnify(image: &Image, cell: u32) -> Result<Image> {
    check_cell(cell)?;
    let (width, height) = (image.width() * cell + 1, image.height() * cell + 1);
    let mut pixels = Vec::with_capacity(4 * width as usize * height as usize);
    for y in 0..height {
        for x in 0..width {
            let on_grid = x % cell == 0 || y % cell == 0;
            let [r, g, b, a] = if on_grid {
                [GRID_SRGB[0], GRID_SRGB[1], GRID_SRGB[2], 255]
            } else {
                image.srgb8(x / cell, y / cell)
            };
            pixels.extend([r, g, b, a]);
        }
    }
    Ok(Image::new(width, height, Pixels::Srgb8(pixels))?)
}
