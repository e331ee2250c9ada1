//! Shadow maps: for every directional or spot light that casts shadows, the scene's
//! depth seen from the light, rendered into its own tile of one depth image (an atlas)
//! before the frame is drawn, then read with depth comparisons (percentage-closer
//! filtering) by the lighting.
//!
//! One atlas rather than an array of layers: the shaders read it with plain
//! `texelFetch` from one `sampler2D`. (Mesa 22.3's lavapipe crashes compiling reads of
//! a depth array of more than one layer, and an array of samplers indexed per light
//! multiplies its shader compile times.)

use std::sync::Arc;

use ash::vk;
use glam::Mat4;

use crate::error::Result;
use crate::scene::{Aabb, Light};
use crate::shader_interface as si;
use crate::vk::{Context, GpuImage, ImageDesc, Sampler, SamplerDesc, Write};

/// The depth format of shadow maps.
pub const SHADOW_FORMAT: vk::Format = vk::Format::D32_SFLOAT;

/// Where the shadow maps are: the atlas's tiles and, per light, its tile and matrix.
#[derive(Debug, Clone, PartialEq)]
pub struct ShadowLayout {
    /// Texels along each side of a tile.
    pub tile_size: u32,
    /// Tiles per row of the atlas.
    pub columns: u32,
    /// Per light, in the scene's order: its shadow map, if it casts shadows.
    pub slots: Vec<Option<ShadowSlot>>,
}

/// Where a light's shadow map is, when it casts shadows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShadowSlot {
    /// The tile of the shadow-map atlas.
    pub tile: u32,
    /// World to the light's clip space.
    pub view_projection: Mat4,
}

/// The shadow maps of one scene, tiles of one atlas.
pub struct ShadowMaps {
    atlas: GpuImage,
    sampler: Sampler,
    slots: Vec<Option<ShadowSlot>>,
    /// Texels along each side of a tile.
    size: u32,
    /// Tiles per row of the atlas.
    columns: u32,
}

impl ShadowMaps {
    /// A tile of `size`² texels for each light of `lights` that casts shadows, framed
    /// on `bounds`, in rows of ⌈√n⌉ tiles (smaller tiles where the atlas would exceed
    /// the device's largest image). Without such lights the atlas is one texel, never
    /// drawn into but cleared, because the shaders' binding needs an image.
    pub fn new(ctx: &Arc<Context>, lights: &[Light], bounds: &Aabb, size: u32) -> Result<Self> {
        let mut tiles = 0;
        let slots: Vec<Option<ShadowSlot>> = lights
            .iter()
            .map(|light| {
                light.shadow_view_projection(bounds).map(|view_projection| {
                    tiles += 1;
                    ShadowSlot {
                        tile: tiles - 1,
                        view_projection,
                    }
                })
            })
            .collect();
        let columns = (tiles as f64).sqrt().ceil().max(1.0) as u32;
        let rows = tiles.div_ceil(columns).max(1);
        let max = ctx.adapter().limits.max_image_dimension_2d;
        let size = if tiles == 0 {
            1
        } else if size * columns > max {
            let fitted = max / columns;
            log::warn!(
                "{tiles} shadow maps of {size}² do not fit a {max}-texel image; using {fitted}²"
            );
            fitted
        } else {
            size
        };
        let atlas = GpuImage::new(
            ctx,
            "shadow maps",
            ImageDesc {
                format: SHADOW_FORMAT,
                extent: vk::Extent2D {
                    width: size * columns,
                    height: size * rows,
                },
                mip_levels: 1,
                samples: 1,
                usage: vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT | vk::ImageUsageFlags::SAMPLED,
            },
        )?;
        // The shaders read depths with texelFetch and compare and filter them
        // themselves (shadow_filter in lighting.glsl): the sampler only has to exist.
        let sampler = Sampler::new(
            ctx,
            &SamplerDesc {
                filter: vk::Filter::NEAREST,
                mipmap_mode: vk::SamplerMipmapMode::NEAREST,
                max_lod: 0.0,
                address_u: vk::SamplerAddressMode::CLAMP_TO_EDGE,
                address_v: vk::SamplerAddressMode::CLAMP_TO_EDGE,
                anisotropy: None,
            },
        )?;
        Ok(ShadowMaps {
            atlas,
            sampler,
            slots,
            size,
            columns,
        })
    }

    /// The shadow map of each light, by the light's index.
    pub fn slots(&self) -> &[Option<ShadowSlot>] {
        &self.slots
    }

    /// Texels along each side of one light's map.
    pub fn tile_size(&self) -> u32 {
        self.size
    }

    /// Tiles per row of the atlas.
    pub fn columns(&self) -> u32 {
        self.columns
    }

    /// Where the maps are, for the frame uniforms.
    pub fn layout(&self) -> ShadowLayout {
        ShadowLayout {
            tile_size: self.size,
            columns: self.columns,
            slots: self.slots.clone(),
        }
    }

    /// Where tile `tile` lies in the atlas.
    pub(super) fn tile_area(&self, tile: u32) -> vk::Rect2D {
        vk::Rect2D {
            offset: vk::Offset2D {
                x: ((tile % self.columns) * self.size) as i32,
                y: ((tile / self.columns) * self.size) as i32,
            },
            extent: vk::Extent2D {
                width: self.size,
                height: self.size,
            },
        }
    }

    /// The atlas, a tile per shadow-casting light.
    pub(super) fn atlas(&self) -> &GpuImage {
        &self.atlas
    }

    /// The shadow-map atlas binding.
    pub fn write(&self) -> Write<'_> {
        Write::Images {
            binding: si::BINDING_SHADOW_ATLAS,
            images: vec![(&self.atlas, &self.sampler)],
        }
    }
}
