//! Renders the embedded default scene through shadelab, as a crate that depends on it
//! would, and checks the picture against the library's CPU reference.
//!
//!     shadelab-dependent [OUT.png]

use std::collections::HashSet;

use shadelab::{PixelFormat, Renderer, RendererOptions, Scene};

/// How far a pixel may be from the CPU reference's, per sRGB channel (lavapipe: 1), and
/// how many pixels may be farther (lavapipe: none).
const TOLERANCE: u8 = 2;
const OUTLIERS: usize = 30;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut scene = Scene::default_scene()?;
    (scene.image.width, scene.image.height) = (64, 48);
    // One sample per pixel: the reference then samples where the rasterizer does.
    scene.image.msaa = 1;
    let mut renderer = Renderer::new(&RendererOptions::default())?;
    let image = renderer.render(&scene, PixelFormat::Srgb8)?;
    if let Some(out) = std::env::args().nth(1) {
        image.save(&out)?;
    }
    let reference = shadelab::reference::render(&scene, PixelFormat::Srgb8)?;

    let (width, height) = (image.width(), image.height());
    let pixels = || (0..height).flat_map(|y| (0..width).map(move |x| (x, y)));
    let colours: HashSet<[u8; 4]> = pixels().map(|(x, y)| image.srgb8(x, y)).collect();
    let outliers: Vec<(u32, u32)> = pixels()
        .filter(|&(x, y)| {
            let (a, b) = (image.srgb8(x, y), reference.srgb8(x, y));
            (0..3).any(|c| a[c].abs_diff(b[c]) > TOLERANCE)
        })
        .collect();
    // A flat picture would agree with a flat reference: the scene has hundreds of colours.
    if colours.len() < 100 {
        return Err(format!("the picture has only {} colours", colours.len()).into());
    }
    if outliers.len() > OUTLIERS {
        return Err(format!(
            "{} pixels differ from the CPU reference by more than {TOLERANCE}/255 (first at {:?})",
            outliers.len(),
            outliers[0]
        )
        .into());
    }
    println!(
        "shadelab-dependent: rendered {width}x{height} on {}, {} colours, {} pixels more than \
         {TOLERANCE}/255 from the CPU reference",
        renderer.adapter().name,
        colours.len(),
        outliers.len()
    );
    Ok(())
}
