//! Samplers: how shaders filter and wrap the texels they read.

use std::sync::Arc;

use ash::vk;

use super::VkResultExt;
use super::context::Context;
use super::error::Result;

/// What a sampler does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SamplerDesc {
    /// Magnification and minification filter.
    pub filter: vk::Filter,
    /// How mip levels are chosen and blended.
    pub mipmap_mode: vk::SamplerMipmapMode,
    /// The highest level of detail used: 0 keeps to level 0.
    pub max_lod: f32,
    /// Wrapping along u.
    pub address_u: vk::SamplerAddressMode,
    /// Wrapping along v.
    pub address_v: vk::SamplerAddressMode,
    /// Maximum anisotropy, or `None` for none.
    pub anisotropy: Option<f32>,
}

/// A `VkSampler`, destroyed on drop.
pub struct Sampler {
    sampler: vk::Sampler,
    ctx: Arc<Context>,
}

impl Sampler {
    /// A sampler as `desc` says; anisotropy is capped at the device's limit and dropped
    /// when the device cannot filter anisotropically.
    pub fn new(ctx: &Arc<Context>, desc: &SamplerDesc) -> Result<Self> {
        let anisotropy = desc
            .anisotropy
            .filter(|&a| a > 1.0 && ctx.anisotropy_enabled())
            .map(|a| a.min(ctx.adapter().limits.max_sampler_anisotropy));
        let info = vk::SamplerCreateInfo::default()
            .mag_filter(desc.filter)
            .min_filter(desc.filter)
            .mipmap_mode(desc.mipmap_mode)
            .address_mode_u(desc.address_u)
            .address_mode_v(desc.address_v)
            .address_mode_w(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .min_lod(0.0)
            .max_lod(desc.max_lod)
            .anisotropy_enable(anisotropy.is_some())
            .max_anisotropy(anisotropy.unwrap_or(1.0))
            .border_color(vk::BorderColor::FLOAT_TRANSPARENT_BLACK);
        // SAFETY: a valid create info; anisotropy only when the feature is enabled.
        let sampler =
            unsafe { ctx.device().create_sampler(&info, None) }.on(ctx, "vkCreateSampler")?;
        Ok(Sampler {
            sampler,
            ctx: Arc::clone(ctx),
        })
    }

    pub(crate) fn handle(&self) -> vk::Sampler {
        self.sampler
    }
}

impl Drop for Sampler {
    fn drop(&mut self) {
        // SAFETY: owned here; no pending submission uses it.
        if let Some(device) = self.ctx.device_to_destroy_with() {
            unsafe { device.destroy_sampler(self.sampler, None) };
        }
    }
}
