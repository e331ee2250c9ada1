//! Shadow maps: for every directional or spot light that casts shadows, the scene's
//! depth seen from the light, rendered into one layer of a depth-image array before
//! the frame is drawn, then sampled with a depth comparison (percentage-closer
//! filtering) by the lighting.

use std::sync::Arc;

use ash::vk;

use super::gpu_scene::GpuScene;
use super::gpu_types::{DrawConstants, ShadowSlot};
use crate::error::Result;
use crate::scene::{Aabb, Light};
use crate::vk::{
    Context, GpuImage, GraphicsPipeline, ImageDesc, ImageState, ImageView, PipelineLayout,
    Recorder, Sampler, SamplerDesc, Write,
};

/// The depth format of shadow maps.
pub const SHADOW_FORMAT: vk::Format = vk::Format::D32_SFLOAT;

/// The shadow maps of one frame.
pub struct ShadowMaps {
    // Views go before the image they look into.
    views: Vec<ImageView>,
    image: GpuImage,
    sampler: Sampler,
    slots: Vec<Option<ShadowSlot>>,
}

impl ShadowMaps {
    /// A layer of `size`² texels for each light of `lights` that casts shadows, framed
    /// on `bounds`. Without such lights there is one layer, never drawn into but
    /// cleared, because the shaders' binding needs an image.
    pub fn new(ctx: &Arc<Context>, lights: &[Light], bounds: &Aabb, size: u32) -> Result<Self> {
        let mut layer = 0;
        let slots: Vec<Option<ShadowSlot>> = lights
            .iter()
            .map(|light| {
                light.shadow_view_projection(bounds).map(|view_projection| {
                    layer += 1;
                    ShadowSlot {
                        layer: layer - 1,
                        view_projection,
                    }
                })
            })
            .collect();
        let layers = layer.max(1);
        let size = if layer == 0 { 1 } else { size };
        let image = GpuImage::new(
            ctx,
            "shadow maps",
            ImageDesc {
                format: SHADOW_FORMAT,
                extent: vk::Extent2D {
                    width: size,
                    height: size,
                },
                mip_levels: 1,
                layers,
                array_view: true,
                samples: 1,
                usage: vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT | vk::ImageUsageFlags::SAMPLED,
            },
        )?;
        let views = (0..layers)
            .map(|l| image.layer_view(l))
            .collect::<Result<Vec<_>>>()?;
        // Hardware percentage-closer filtering: each texel compared, the results blended
        // bilinearly, where the format can be filtered.
        let linear = ctx.format_supports(
            SHADOW_FORMAT,
            vk::FormatFeatureFlags::SAMPLED_IMAGE_FILTER_LINEAR,
        );
        let sampler = Sampler::new(
            ctx,
            &SamplerDesc {
                filter: if linear {
                    vk::Filter::LINEAR
                } else {
                    vk::Filter::NEAREST
                },
                mipmap_mode: vk::SamplerMipmapMode::NEAREST,
                max_lod: 0.0,
                address_u: vk::SamplerAddressMode::CLAMP_TO_EDGE,
                address_v: vk::SamplerAddressMode::CLAMP_TO_EDGE,
                anisotropy: None,
                compare: Some(vk::CompareOp::LESS_OR_EQUAL),
            },
        )?;
        Ok(ShadowMaps {
            views,
            image,
            sampler,
            slots,
        })
    }

    /// The shadow map of each light, by the light's index.
    pub fn slots(&self) -> &[Option<ShadowSlot>] {
        &self.slots
    }

    /// Records the depth passes, one per shadow-casting light, with `pipeline` (the
    /// depth-only shadow pipeline; `None` when no light casts shadows, and then the
    /// one layer is only cleared), and leaves the maps ready to be sampled.
    pub fn record(
        &self,
        rec: &Recorder<'_>,
        pipeline: Option<&GraphicsPipeline>,
        layout: &PipelineLayout,
        scene: &GpuScene,
        push_stages: vk::ShaderStageFlags,
    ) {
        // The previous frame's lighting may still be sampling the maps.
        rec.image_barrier(
            &self.image,
            ImageState::discarding(ImageState::SHADER_READ),
            ImageState::DEPTH_ATTACHMENT,
        );
        for (layer, view) in self.views.iter().enumerate() {
            rec.begin_depth_rendering(view);
            if let Some(pipeline) = pipeline.filter(|_| {
                self.slots
                    .iter()
                    .flatten()
                    .any(|s| s.layer as usize == layer)
            }) {
                rec.bind_pipeline(pipeline);
                for draw in scene.draws() {
                    let constants = DrawConstants {
                        shadow_layer: layer as u32,
                        ..draw.constants
                    };
                    rec.push_constants(layout, push_stages, bytemuck::bytes_of(&constants));
                    scene.record_draw(rec, draw);
                }
            }
            rec.end_rendering();
        }
        rec.image_barrier(
            &self.image,
            ImageState::DEPTH_ATTACHMENT,
            ImageState::SHADER_READ,
        );
    }

    /// The shadow-map array binding (6).
    pub fn write(&self) -> Write<'_> {
        Write::Images {
            binding: 6,
            images: vec![(&self.image, &self.sampler)],
        }
    }
}
