//! A scene's textures on the GPU: every image uploaded once through a staging buffer,
//! its mip chain made by linear blits (or on the CPU where the format cannot be
//! blitted), and the (image, sampler) pairs each material binds.

use std::sync::Arc;

use ash::vk;
use gpu_allocator::MemoryLocation;

use crate::error::{Result, SceneError};
use crate::scene::texture::{ColorSpace, Filter, MipLevel, Sampling, Texels, Texture, Wrap};
use crate::scene::{Background, Material, Scene, TextureMap};
use crate::shader_interface as si;
use crate::vk::{
    Context, GpuBuffer, GpuImage, ImageDesc, ImageState, Recorder, Sampler, SamplerDesc, Write,
};

pub use crate::scene::texture::MAX_TEXTURES;

/// One image on the GPU with the staging buffer it is filled from.
struct GpuTexture {
    source: Arc<Texture>,
    image: GpuImage,
    staging: GpuBuffer,
    /// Byte offset of each level in the staging buffer: all levels when the CPU made
    /// the chain, level 0 alone when blits make it.
    offsets: Vec<u64>,
}

/// What a material map samples.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Slot {
    texture: usize,
    sampler: usize,
}

/// All textures of one frame.
pub struct GpuTextures {
    slots: Vec<Slot>,
    environment: Option<usize>,
    backdrop: Option<usize>,
    samplers: Vec<(SamplerDesc, Sampler)>,
    /// Bilinear, level 0, wrapping around the horizon.
    environment_sampler: Sampler,
    /// Bilinear, level 0, clamped.
    backdrop_sampler: Sampler,
    textures: Vec<GpuTexture>,
    /// A 1×1 white texture for maps a scene or material does not have: every binding
    /// must be valid.
    blank: usize,
}

impl GpuTextures {
    /// Uploads every texture `scene` uses (material maps, the environment, the
    /// backdrop) into device memory, not yet filled: see [`GpuTextures::record_uploads`].
    pub fn new(ctx: &Arc<Context>, scene: &Scene) -> Result<Self> {
        let mut textures = GpuTextures {
            slots: Vec::new(),
            environment: None,
            backdrop: None,
            samplers: Vec::new(),
            environment_sampler: Sampler::new(ctx, &image_sampler(vk::SamplerAddressMode::REPEAT))?,
            backdrop_sampler: Sampler::new(
                ctx,
                &image_sampler(vk::SamplerAddressMode::CLAMP_TO_EDGE),
            )?,
            textures: Vec::new(),
            blank: 0,
        };
        let white = Arc::new(Texture::from_rgba8(
            "blank",
            1,
            1,
            vec![255; 4],
            ColorSpace::Linear,
        )?);
        textures.blank = textures.texture(ctx, &white, false)?;
        for material in &scene.materials {
            for map in material.maps().into_iter().filter_map(|(_, map)| map) {
                textures.slot(ctx, &map.texture, map.sampling)?;
            }
        }
        if let Background::Map(map) = &scene.image.background {
            textures.environment = Some(textures.texture(ctx, &map.texture, false)?);
        }
        if let Some(backdrop) = &scene.image.backdrop {
            textures.backdrop = Some(textures.texture(ctx, backdrop, false)?);
        }
        Ok(textures)
    }

    /// The slot that samples `texture` as `sampling` says.
    pub fn slot_of(&self, texture: &Arc<Texture>, sampling: Sampling) -> Option<usize> {
        let desc = sampler_desc(sampling);
        self.slots.iter().position(|s| {
            Arc::ptr_eq(&self.textures[s.texture].source, texture)
                && self.samplers[s.sampler].0 == desc
        })
    }

    fn slot(
        &mut self,
        ctx: &Arc<Context>,
        texture: &Arc<Texture>,
        sampling: Sampling,
    ) -> Result<usize> {
        if let Some(slot) = self.slot_of(texture, sampling) {
            return Ok(slot);
        }
        // Scene::check refuses more; this holds the arrays to it whatever the caller.
        if self.slots.len() == MAX_TEXTURES {
            return Err(SceneError::Invalid(format!(
                "more than {MAX_TEXTURES} textures (or samplings of one) in one scene"
            ))
            .into());
        }
        let slot = Slot {
            texture: self.texture(ctx, texture, true)?,
            sampler: self.sampler(ctx, sampler_desc(sampling))?,
        };
        self.slots.push(slot);
        Ok(self.slots.len() - 1)
    }

    fn sampler(&mut self, ctx: &Arc<Context>, desc: SamplerDesc) -> Result<usize> {
        if let Some(i) = self.samplers.iter().position(|(d, _)| *d == desc) {
            return Ok(i);
        }
        self.samplers.push((desc, Sampler::new(ctx, &desc)?));
        Ok(self.samplers.len() - 1)
    }

    /// The image of `texture`, uploaded once (with a full mip chain when `mips`).
    fn texture(&mut self, ctx: &Arc<Context>, texture: &Arc<Texture>, mips: bool) -> Result<usize> {
        if let Some(i) = self
            .textures
            .iter()
            .position(|t| Arc::ptr_eq(&t.source, texture))
        {
            return Ok(i);
        }
        let format = texture_format(texture);
        let levels = if mips { texture.mip_levels() } else { 1 };
        let blit = levels > 1
            && ctx.format_supports(
                format,
                vk::FormatFeatureFlags::BLIT_SRC
                    | vk::FormatFeatureFlags::BLIT_DST
                    | vk::FormatFeatureFlags::SAMPLED_IMAGE_FILTER_LINEAR,
            );
        // Level 0 is uploaded as stored; the other levels, where no blit can make
        // them, come from the CPU chain encoded the same way.
        let mut bytes = level_zero_bytes(texture);
        let mut offsets = vec![0];
        if levels > 1 && !blit {
            for level in texture.mip_chain().iter().skip(1) {
                offsets.push(bytes.len() as u64);
                bytes.extend(encode_level(level, texture));
            }
        }
        let image = GpuImage::new(
            ctx,
            &texture.name,
            ImageDesc {
                format,
                extent: vk::Extent2D {
                    width: texture.width,
                    height: texture.height,
                },
                mip_levels: levels,
                samples: 1,
                usage: vk::ImageUsageFlags::SAMPLED
                    | vk::ImageUsageFlags::TRANSFER_DST
                    | vk::ImageUsageFlags::TRANSFER_SRC,
            },
        )?;
        let staging = GpuBuffer::new(
            ctx,
            "texture staging",
            bytes.len() as u64,
            vk::BufferUsageFlags::TRANSFER_SRC,
            MemoryLocation::CpuToGpu,
        )?;
        let mut staging = staging;
        staging.write(0, &bytes)?;
        self.textures.push(GpuTexture {
            source: Arc::clone(texture),
            image,
            staging,
            offsets,
        });
        Ok(self.textures.len() - 1)
    }

    /// Records the copies into every image and the blits of their mip chains, and
    /// leaves every image ready to be sampled.
    pub fn record_uploads(&self, rec: &Recorder<'_>) {
        for t in &self.textures {
            rec.transition_discarding(&t.image, ImageState::TRANSFER_DST);
            rec.copy_buffer_to_image(&t.staging, &t.image, 0, &t.offsets);
            if t.offsets.len() < t.image.mip_levels() as usize {
                // The levels the file does not hold, each from the one before.
                rec.generate_mips(&t.image, ImageState::SHADER_READ);
            } else {
                rec.transition(&t.image, ImageState::SHADER_READ);
            }
        }
    }

    /// The environment map and the backdrop bindings of the scene's descriptor set (a
    /// blank image where the scene has none).
    pub fn scene_writes(&self) -> [Write<'_>; 2] {
        let image = |i: Option<usize>| i.map_or(self.blank(), |i| &self.textures[i].image);
        [
            Write::Images {
                binding: si::BINDING_ENVIRONMENT_MAP,
                images: vec![(image(self.environment), &self.environment_sampler)],
            },
            Write::Images {
                binding: si::BINDING_BACKDROP,
                images: vec![(image(self.backdrop), &self.backdrop_sampler)],
            },
        ]
    }

    /// The bindings of a material's descriptor set: each of its maps, the blank image
    /// for a map it does not have (the variant then never samples it).
    pub fn material_writes(&self, material: &Material) -> [Write<'_>; 6] {
        let map = |binding: u32, map: Option<&TextureMap>| {
            let sampled = map
                .and_then(|m| self.slot_of(&m.texture, m.sampling))
                .map(|i| self.slots[i]);
            let (image, sampler) = match sampled {
                Some(s) => (&self.textures[s.texture].image, &self.samplers[s.sampler].1),
                None => (self.blank(), &self.backdrop_sampler),
            };
            Write::Images {
                binding,
                images: vec![(image, sampler)],
            }
        };
        let maps = material.maps();
        // In the order of `Material::maps`.
        let bindings = [
            si::BINDING_DIFFUSE_MAP,
            si::BINDING_SPECULAR_MAP,
            si::BINDING_NORMAL_MAP,
            si::BINDING_EMISSIVE_MAP,
            si::BINDING_OCCLUSION_MAP,
            si::BINDING_METALLIC_ROUGHNESS_MAP,
        ];
        std::array::from_fn(|i| map(bindings[i], maps[i].1))
    }

    fn blank(&self) -> &GpuImage {
        &self.textures[self.blank].image
    }
}

/// A sampler for the environment map and the backdrop: bilinear, level 0 only.
fn image_sampler(address_u: vk::SamplerAddressMode) -> SamplerDesc {
    SamplerDesc {
        filter: vk::Filter::LINEAR,
        mipmap_mode: vk::SamplerMipmapMode::NEAREST,
        max_lod: 0.0,
        address_u,
        address_v: vk::SamplerAddressMode::CLAMP_TO_EDGE,
        anisotropy: None,
    }
}

/// The sampler a material's sampling asks for.
fn sampler_desc(sampling: Sampling) -> SamplerDesc {
    let address = match sampling.wrap {
        Wrap::Repeat => vk::SamplerAddressMode::REPEAT,
        Wrap::MirroredRepeat => vk::SamplerAddressMode::MIRRORED_REPEAT,
        Wrap::ClampToEdge => vk::SamplerAddressMode::CLAMP_TO_EDGE,
        Wrap::ClampToBorder => vk::SamplerAddressMode::CLAMP_TO_BORDER,
    };
    let (filter, mipmap_mode, max_lod) = match sampling.filter {
        Filter::Nearest => (vk::Filter::NEAREST, vk::SamplerMipmapMode::NEAREST, 0.0),
        Filter::Linear => (vk::Filter::LINEAR, vk::SamplerMipmapMode::NEAREST, 0.0),
        Filter::Trilinear => (
            vk::Filter::LINEAR,
            vk::SamplerMipmapMode::LINEAR,
            vk::LOD_CLAMP_NONE,
        ),
    };
    SamplerDesc {
        filter,
        mipmap_mode,
        max_lod,
        address_u: address,
        address_v: address,
        anisotropy: (sampling.anisotropy > 1.0).then_some(sampling.anisotropy),
    }
}

/// The format a texture is stored in: sRGB or UNORM bytes, or half floats.
pub fn texture_format(texture: &Texture) -> vk::Format {
    match (&texture.texels, texture.color_space) {
        (Texels::RgbaF16(_), _) => vk::Format::R16G16B16A16_SFLOAT,
        (Texels::Rgba8(_), ColorSpace::Srgb) => vk::Format::R8G8B8A8_SRGB,
        (Texels::Rgba8(_), ColorSpace::Linear) => vk::Format::R8G8B8A8_UNORM,
    }
}

fn level_zero_bytes(texture: &Texture) -> Vec<u8> {
    match &texture.texels {
        Texels::Rgba8(bytes) => bytes.clone(),
        Texels::RgbaF16(floats) => floats
            .iter()
            .flat_map(|&x| half::f16::from_f32(x).to_le_bytes())
            .collect(),
    }
}

/// A level of the CPU mip chain in the texture's format.
fn encode_level(level: &MipLevel, texture: &Texture) -> Vec<u8> {
    level
        .texels
        .iter()
        .flat_map(|t| -> Vec<u8> {
            match (&texture.texels, texture.color_space) {
                (Texels::RgbaF16(_), _) => t
                    .iter()
                    .flat_map(|&x| half::f16::from_f32(x).to_le_bytes())
                    .collect(),
                (Texels::Rgba8(_), ColorSpace::Srgb) => {
                    let mut bytes: Vec<u8> = t[..3]
                        .iter()
                        .map(|&c| crate::color::linear_to_srgb8(c))
                        .collect();
                    bytes.push((t[3].clamp(0.0, 1.0) * 255.0).round() as u8);
                    bytes
                }
                (Texels::Rgba8(_), ColorSpace::Linear) => t
                    .iter()
                    .map(|&c| (c.clamp(0.0, 1.0) * 255.0).round() as u8)
                    .collect(),
            }
        })
        .collect()
}
