//! How closely the GPU's picture and the CPU reference's must agree, and over which
//! pixels: the bounds every backend comparison of a sphere scene uses.

use shadelab::{Image, PixelFormat, Scene};

use super::{save_failure, sphere_hit};

/// Pixels whose 3×3 neighbourhood is all sphere, well inside the silhouette, or all
/// background: the silhouette itself may differ by rasterisation rules.
pub fn interior(scene: &Scene) -> Vec<(u32, u32)> {
    let size = scene.image.width.min(scene.image.height);
    let class = |x: i32, y: i32| {
        let (x, y) = (
            x.clamp(0, size as i32 - 1) as u32,
            y.clamp(0, size as i32 - 1) as u32,
        );
        match sphere_hit(scene, x, y) {
            Some((_, cos_view)) if cos_view > 0.25 => 1,
            Some(_) => 2,
            None => 0,
        }
    };
    let mut pixels = Vec::new();
    for y in 0..size as i32 {
        for x in 0..size as i32 {
            let c = class(x, y);
            if c != 2 && (-1..=1).all(|dy| (-1..=1).all(|dx| class(x + dx, y + dy) == c)) {
                pixels.push((x as u32, y as u32));
            }
        }
    }
    pixels
}

pub struct Agreement {
    pub mean: f32,
    pub p995: f32,
    pub worst: f32,
}

pub fn agreement(a: &Image, b: &Image, pixels: &[(u32, u32)]) -> Agreement {
    let mut errors: Vec<f32> = pixels
        .iter()
        .map(|&(x, y)| {
            let (pa, pb) = (a.linear(x, y), b.linear(x, y));
            (0..3).map(|c| (pa[c] - pb[c]).abs()).fold(0.0, f32::max)
        })
        .collect();
    errors.sort_by(f32::total_cmp);
    let mean = errors.iter().sum::<f32>() / errors.len() as f32;
    let p995 = errors[((errors.len() as f32 * 0.995) as usize).min(errors.len() - 1)];
    Agreement {
        mean,
        p995,
        worst: *errors.last().unwrap(),
    }
}

/// The agreement the two backends must reach over interior pixels, in linear radiance
/// (the pictures peak near 1.5), per pixel the largest channel difference: mean
/// ≤ 1e-4, 99.5th percentile ≤ 1e-3. That is some 15 to 40 times tighter than 1/255
/// and 4/255, because the backends agree that closely (seen on lavapipe: means below
/// 3e-5, 99.5th percentiles below 5e-4, worst pixels below 1e-3) and a looser bound
/// lets slips through: Schlick's exponent 4 instead of 5 moves the 99.5th percentile
/// of Cook-Torrance to 2e-3, Oren-Nayar's B = 0.5σ²/(σ²+0.09) instead of 0.45σ²/… to 5e-3.
pub const MEAN_TOLERANCE: f32 = 1e-4;
pub const P995_TOLERANCE: f32 = 1e-3;

/// The bounds two pictures must keep to: mean and 99.5th percentile of the per-pixel
/// largest channel difference.
#[derive(Debug, Clone, Copy)]
pub struct Bounds {
    pub mean: f32,
    pub p995: f32,
}

/// The backends' own agreement, for scenes whose inputs both read exactly.
pub const MODELS: Bounds = Bounds {
    mean: MEAN_TOLERANCE,
    p995: P995_TOLERANCE,
};

/// Renders `scene` on both backends into `format` and checks that they agree.
pub fn assert_backends_agree(
    gpu: &mut super::TestGpu,
    scene: &Scene,
    format: PixelFormat,
    name: &str,
) -> Image {
    assert_backends_agree_within(gpu, scene, format, name, MODELS)
}

/// [`assert_backends_agree`] within `bounds`.
pub fn assert_backends_agree_within(
    gpu: &mut super::TestGpu,
    scene: &Scene,
    format: PixelFormat,
    name: &str,
    bounds: Bounds,
) -> Image {
    let actual = gpu.render(scene, format);
    let expected = shadelab::reference::render(scene, format).unwrap();
    let a = agreement(&actual, &expected, &interior(scene));
    assert!(
        a.mean <= bounds.mean && a.p995 <= bounds.p995,
        "{name}: mean {} (≤ {}), p99.5 {} (≤ {}), worst {}; {}",
        a.mean,
        bounds.mean,
        a.p995,
        bounds.p995,
        a.worst,
        save_failure(name, &actual, Some(&expected))
    );
    actual
}
