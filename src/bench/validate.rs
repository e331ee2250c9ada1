//! `--validate`: before a scene's score counts, a small render of it on the device is
//! checked against the CPU reference at a few pixels, so a driver that draws the wrong
//! picture fast cannot post a good score.

use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::scene::Scene;
use crate::{Image, PixelFormat, Renderer};

/// Width of the validation render; the height keeps the scene's aspect.
const WIDTH: u32 = 96;
/// Pixels checked: a grid of this many per side, minus those on edges.
const GRID: u32 = 8;
/// Largest difference allowed at a checked pixel, in sRGB codes (of 255).
const TOLERANCE: u8 = 3;
/// A pixel is checked only where the reference is smooth around it: no neighbour
/// differs by more than this many sRGB codes (silhouettes, shadow and texel edges fall
/// on either side of a pixel centre depending on rounding, and are skipped).
const SMOOTH: u8 = 6;

/// What the check found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Validation {
    /// Pixels compared.
    pub pixels: u32,
    /// The largest difference among them, in sRGB codes.
    pub worst: u8,
    /// Whether every compared pixel was within the tolerance (and any was compared).
    pub passed: bool,
}

/// Renders `scene` small on the device and with the CPU reference, and compares them
/// at up to 64 pixels where the reference is smooth. The reference filters textures
/// isotropically, so anisotropic filtering is turned off for the check.
pub fn validate(renderer: &mut Renderer, scene: &Scene) -> Result<Validation> {
    let mut small = scene.clone();
    let aspect = scene.image.height as f32 / scene.image.width as f32;
    small.image.width = WIDTH;
    small.image.height = ((WIDTH as f32 * aspect).round() as u32).max(8);
    small.image.msaa = 1;
    for material in &mut small.materials {
        for map in material.maps_mut() {
            map.sampling.anisotropy = 1.0;
        }
    }
    let device = renderer.render(&small, PixelFormat::Srgb8)?;
    let reference = crate::reference::render(&small, PixelFormat::Srgb8)?;
    Ok(compare(&device, &reference))
}

fn compare(device: &Image, reference: &Image) -> Validation {
    let (w, h) = (reference.width(), reference.height());
    let difference =
        |a: [u8; 4], b: [u8; 4]| (0..3).map(|i| a[i].abs_diff(b[i])).max().unwrap_or(0);
    let mut pixels = 0;
    let mut worst = 0;
    for gy in 0..GRID {
        for gx in 0..GRID {
            let x = (2 * gx + 1) * w / (2 * GRID);
            let y = (2 * gy + 1) * h / (2 * GRID);
            if x == 0 || y == 0 || x + 1 >= w || y + 1 >= h {
                continue;
            }
            let centre = reference.srgb8(x, y);
            let smooth = [(x - 1, y), (x + 1, y), (x, y - 1), (x, y + 1)]
                .iter()
                .all(|&(nx, ny)| difference(reference.srgb8(nx, ny), centre) <= SMOOTH);
            if !smooth {
                continue;
            }
            pixels += 1;
            worst = worst.max(difference(device.srgb8(x, y), centre));
        }
    }
    Validation {
        pixels,
        worst,
        passed: pixels > 0 && worst <= TOLERANCE,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::image::Pixels;

    fn flat(w: u32, h: u32, v: u8) -> Image {
        Image::new(w, h, Pixels::Srgb8(vec![v; (w * h * 4) as usize])).unwrap()
    }

    #[test]
    fn a_wrong_picture_fails_and_a_right_one_passes() {
        let reference = flat(32, 24, 100);
        let right = compare(&flat(32, 24, 102), &reference);
        assert!(
            right.passed && right.pixels == 64 && right.worst == 2,
            "{right:?}"
        );
        let wrong = compare(&flat(32, 24, 140), &reference);
        assert!(!wrong.passed && wrong.worst == 40, "{wrong:?}");
    }
}
