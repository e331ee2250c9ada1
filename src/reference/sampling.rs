//! Texture sampling as a Vulkan sampler does it: nearest, bilinear and trilinear
//! filtering over the mip chain the GPU's blits make, with the level of detail taken
//! from the texture-coordinate derivatives, and the wrap modes.

use std::sync::Arc;

use glam::Vec2;

use crate::scene::texture::{Filter, MipLevel, Sampling, Texture};

/// A texture with its mip chain, sampled one way.
#[derive(Debug, Clone)]
pub struct TextureSampler {
    levels: Arc<Vec<MipLevel>>,
    sampling: Sampling,
}

impl TextureSampler {
    /// Samples `levels` (a chain from [`Texture::mip_chain`]) as `sampling` says.
    pub fn new(levels: Arc<Vec<MipLevel>>, sampling: Sampling) -> Self {
        TextureSampler { levels, sampling }
    }

    /// The chain of `texture`.
    pub fn chain(texture: &Texture) -> Arc<Vec<MipLevel>> {
        Arc::new(texture.mip_chain())
    }

    /// The texel at `uv` where the coordinates change by `dx` and `dy` per pixel
    /// (`texture()` in a fragment shader). Anisotropic filtering is not reproduced:
    /// its footprint is the implementation's choice.
    pub fn sample(&self, uv: Vec2, dx: Vec2, dy: Vec2) -> [f32; 4] {
        let base = &self.levels[0];
        match self.sampling.filter {
            Filter::Nearest => self.nearest(base, uv),
            Filter::Linear => self.bilinear(base, uv),
            Filter::Trilinear => {
                // λ = log2 of the longer footprint side in level-0 texels.
                let size = Vec2::new(base.width as f32, base.height as f32);
                let rho = (dx * size).length().max((dy * size).length());
                let lambda = rho.log2();
                if lambda.is_nan() || lambda <= 0.0 {
                    return self.bilinear(base, uv);
                }
                let d = lambda.min((self.levels.len() - 1) as f32);
                let (low, t) = (d.floor() as usize, d.fract());
                let a = self.bilinear(&self.levels[low], uv);
                if t == 0.0 || low + 1 >= self.levels.len() {
                    return a;
                }
                let b = self.bilinear(&self.levels[low + 1], uv);
                [0, 1, 2, 3].map(|c| a[c] + (b[c] - a[c]) * t)
            }
        }
    }

    /// The texel at `uv` from level 0 (`textureLod(…, 0)` in a vertex shader).
    pub fn sample_level_zero(&self, uv: Vec2) -> [f32; 4] {
        match self.sampling.filter {
            Filter::Nearest => self.nearest(&self.levels[0], uv),
            _ => self.bilinear(&self.levels[0], uv),
        }
    }

    fn nearest(&self, level: &MipLevel, uv: Vec2) -> [f32; 4] {
        let wrap = self.sampling.wrap;
        let x = (uv.x * level.width as f32).floor() as i64;
        let y = (uv.y * level.height as f32).floor() as i64;
        match (wrap.fold(x, level.width), wrap.fold(y, level.height)) {
            (Some(x), Some(y)) => level.texels[y * level.width as usize + x],
            _ => [0.0; 4],
        }
    }

    fn bilinear(&self, level: &MipLevel, uv: Vec2) -> [f32; 4] {
        level.bilinear(uv, self.sampling.wrap, self.sampling.wrap)
    }
}
