//! The rasterization figure's claim (the gallery's `rasterization`, docs/rasterization.md):
//! the GPU covers exactly the pixels the CPU reference's spans fill, each triangle
//! alone and all together, every pixel once where the quad's two triangles meet (the
//! top-left rule), in the colours the spans interpolate; and the figure in docs/ is
//! the one the code draws now.

mod common;

use std::path::PathBuf;
use std::sync::Arc;

use common::{gpu, save_failure};
use shadelab::raster_figure::{self, Trace};
use shadelab::scene::{Mesh, SceneObject};
use shadelab::{Image, PixelFormat, Scene};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn figure_scene() -> Scene {
    Scene::load(repo().join("assets/gallery/rasterization.toml")).expect("the figure's scene loads")
}

/// The largest difference per channel of a colour between the backends, the bound
/// tests/backends.rs holds them to (there, on the 99.5th percentile; lavapipe's worst
/// pixels stay below it).
const COLOR_TOLERANCE: f32 = 1e-3;

/// Whether the uv view shows a triangle at (x, y): its background is black, and every
/// corner of the figure has u + v ≥ 1, so every pixel a triangle covers has r + g ≥ 1
/// (each is a convex combination of the corners).
fn covered(image: &Image, x: u32, y: u32) -> bool {
    let [r, g, _, _] = image.linear(x, y);
    r + g > 0.5
}

/// The pixels `image` shows covered, as `(x, y)`.
fn covered_pixels(image: &Image) -> Vec<(u32, u32)> {
    (0..image.height())
        .flat_map(|y| (0..image.width()).map(move |x| (x, y)))
        .filter(|&(x, y)| covered(image, x, y))
        .collect()
}

/// `scene` with only the `index`-th triangle of all its objects' triangles, in the
/// order [`raster_figure::trace`] walks them.
fn only_triangle(scene: &Scene, index: usize) -> Scene {
    let mut k = 0;
    for object in &scene.objects {
        for corners in object.mesh.indices.chunks_exact(3) {
            if k == index {
                let mut alone = scene.clone();
                alone.objects = vec![SceneObject {
                    mesh: Arc::new(Mesh {
                        vertices: object.mesh.vertices.clone(),
                        indices: corners.to_vec(),
                    }),
                    ..object.clone()
                }];
                return alone;
            }
            k += 1;
        }
    }
    panic!("the scene has no triangle {index}");
}

#[test]
fn the_figure_shows_a_triangle_and_a_quad_whose_diagonal_passes_through_centres() {
    let trace = raster_figure::trace(&figure_scene()).unwrap();
    assert_eq!((trace.width, trace.height), (16, 12));
    assert_eq!(trace.triangles.len(), 3, "a triangle and a quad cut in two");
    let labels: Vec<&str> = trace.vertices.iter().map(|v| v.label.as_str()).collect();
    assert_eq!(labels, ["P1", "P2", "P3", "P1", "P2", "P3", "P4"]);
    // The quad's triangles share the diagonal P1–P3 (pixels (7.5, 1.5), (15.5, 9.5)),
    // and eight centres lie exactly on it: the top-left rule has ties to decide.
    let (p1, p3) = (trace.vertices[3].position, trace.vertices[5].position);
    for triangle in &trace.triangles[1..] {
        assert!(triangle.corners.contains(&p1) && triangle.corners.contains(&p3));
    }
    assert_eq!((p1.x, p1.y, p3.x, p3.y), (7.5, 1.5, 15.5, 9.5));
    let on_diagonal: Vec<(u32, u32)> = (0..8).map(|k| (7 + k, 1 + k)).collect();
    let owners = |pixel: &(u32, u32)| {
        trace
            .triangles
            .iter()
            .filter(|t| t.pixels().any(|(x, y, _)| (x, y) == *pixel))
            .count()
    };
    // Each of them belongs to the triangle whose left edge the diagonal is (P1 P3 P4),
    // and none to the other.
    let upper = &trace.triangles[2];
    for pixel in &on_diagonal {
        assert_eq!(owners(pixel), 1, "pixel {pixel:?}");
        assert!(
            upper.pixels().any(|(x, y, _)| (x, y) == *pixel),
            "pixel {pixel:?}"
        );
    }
    // No pixel twice, and the quad's bottom row (its centres on the bottom edge, y =
    // 9.5) empty, its top row (on the top edge, y = 1.5) filled.
    let coverage = trace.coverage();
    assert!(coverage.iter().all(|&c| c <= 1), "{coverage:?}");
    assert!((7..16).all(|x| coverage[(9 * 16 + x) as usize] == 0));
    assert!((7..14).all(|x| coverage[(16 + x) as usize] == 1));
}

#[test]
fn the_gpu_covers_the_pixels_the_reference_spans_fill_each_once() {
    let scene = figure_scene();
    let trace: Trace = raster_figure::trace(&scene).unwrap();
    let expected = trace.image();
    let mut gpu = gpu();

    // All the triangles together: the same pixels, in the spans' colours.
    let actual = gpu.render(&scene, PixelFormat::LinearF32);
    let coverage = trace.coverage();
    let mut wrong = Vec::new();
    for y in 0..trace.height {
        for x in 0..trace.width {
            let filled = coverage[(y * trace.width + x) as usize] > 0;
            let (a, e) = (actual.linear(x, y), expected.linear(x, y));
            let color_off = (0..3).any(|c| (a[c] - e[c]).abs() > COLOR_TOLERANCE);
            if filled != covered(&actual, x, y) || color_off {
                wrong.push(format!(
                    "({x}, {y}): reference {} {:?}, GPU {:?}",
                    if filled { "fills" } else { "leaves" },
                    &e[..3],
                    &a[..3]
                ));
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "the GPU's picture differs from the spans' at {} pixels:\n{}\n{}",
        wrong.len(),
        wrong.join("\n"),
        save_failure("rasterization", &actual, Some(&expected))
    );

    // The CPU reference backend draws the very same picture: the spans are its own.
    let reference = shadelab::reference::render(&scene, PixelFormat::LinearF32).unwrap();
    assert_eq!(
        reference, expected,
        "the reference render is the spans' picture"
    );

    // Each triangle alone covers on the GPU exactly what its spans fill; since the
    // spans fill no pixel twice, neither does the GPU where the quad's triangles meet.
    for (k, triangle) in trace.triangles.iter().enumerate() {
        let alone = gpu.render(&only_triangle(&scene, k), PixelFormat::LinearF32);
        let mut filled: Vec<(u32, u32)> = triangle.pixels().map(|(x, y, _)| (x, y)).collect();
        filled.sort_by_key(|&(x, y)| (y, x));
        assert!(
            covered_pixels(&alone) == filled,
            "triangle {k}: the GPU covers {:?}, the spans fill {filled:?}; {}",
            covered_pixels(&alone),
            save_failure(&format!("rasterization-triangle-{k}"), &alone, None)
        );
    }
}

#[test]
fn the_figure_in_the_docs_is_the_one_the_reference_draws_now() {
    // `make docs-images` writes it; a change to the rasterizer or to the drawing that
    // is not followed by it fails here.
    let trace = raster_figure::trace(&figure_scene()).unwrap();
    let drawn = raster_figure::svg(&trace, raster_figure::CELL).unwrap();
    let path = repo().join("docs/images/rasterization/rasterization-1.svg");
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == drawn.text,
        "{} is not the figure the code draws now: run `make docs-images`",
        path.display()
    );
}

#[test]
fn the_figure_refuses_a_scene_it_cannot_show() {
    let mut scene = figure_scene();
    scene.image.msaa = 4;
    let error = raster_figure::trace(&scene).unwrap_err().to_string();
    assert!(error.contains("msaa = 1"), "{error}");
    let mut scene = figure_scene();
    scene.image.component = shadelab::scene::Component::All;
    let error = raster_figure::trace(&scene).unwrap_err().to_string();
    assert!(error.contains("component = \"uv\""), "{error}");
    let mut scene = figure_scene();
    scene.image.width = 640;
    let error = raster_figure::trace(&scene).unwrap_err().to_string();
    assert!(error.contains("too large"), "{error}");
    let trace = raster_figure::trace(&figure_scene()).unwrap();
    for cell in [0, 1, 65] {
        let error = raster_figure::svg(&trace, cell).unwrap_err().to_string();
        assert!(
            error.contains(&format!("2 to 64 pixels wide, not {cell}")),
            "{error}"
        );
        let error = raster_figure::magnify(&trace.image(), cell)
            .unwrap_err()
            .to_string();
        assert!(error.contains("2 to 64 pixels wide"), "{error}");
    }
}
