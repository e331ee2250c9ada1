//! glTF's metallic-roughness materials as shadelab [`Material`]s (Cook-Torrance with
//! GGX, height-correlated Smith and Schlick: glTF's BRDF), their textures decoded
//! within the texture limits, their samplers mapped to shadelab's.

use std::collections::HashMap;
use std::sync::Arc;

use ::gltf::texture::{MagFilter, MinFilter, WrappingMode};
use glam::{Affine2, Mat2, Vec2, Vec3};

use super::buffers::Buffers;
use super::{Input, element};
use crate::scene::material::{
    AlphaMode, Brdf, Material, NormalMap, OcclusionMap, Shading, TextureBlend,
};
use crate::scene::texture::{ColorSpace, Filter, Sampling, Texture, TextureMap, Wrap};

/// Which texture coordinates a material's textures are sampled with, and what that
/// asks of a primitive's vertices.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct UvSet {
    /// `n` of `TEXCOORD_n`.
    pub set: u32,
    /// The `KHR_texture_transform` of the textures, applied to the coordinates.
    pub transform: Option<Affine2>,
    /// Whether the material has a texture at all.
    pub textured: bool,
    /// Whether it has a normal map (which asks for MikkTSpace tangents).
    pub normal_mapped: bool,
}

/// The file's materials, converted as primitives use them, and their textures.
pub(super) struct Materials<'a> {
    document: &'a ::gltf::Document,
    buffers: &'a Buffers,
    input: &'a Input<'a>,
    /// Each converted material, by glTF index (`None`: the default material).
    converted: HashMap<Option<usize>, (usize, UvSet)>,
    materials: Vec<Material>,
    /// Decoded images, by glTF image index and colour space.
    textures: HashMap<(usize, ColorSpace), Arc<Texture>>,
}

/// A texture reference of a material: what it is for, its texture and coordinates.
struct Reference<'a> {
    texture: ::gltf::Texture<'a>,
    tex_coord: u32,
    transform: Option<Affine2>,
}

impl<'a> Reference<'a> {
    fn of(info: &::gltf::texture::Info<'a>) -> Self {
        Self::new(info.texture(), info.tex_coord(), info.texture_transform())
    }

    fn new(
        texture: ::gltf::Texture<'a>,
        tex_coord: u32,
        transform: Option<::gltf::texture::TextureTransform<'_>>,
    ) -> Self {
        Reference {
            texture,
            tex_coord: transform
                .as_ref()
                .and_then(|t| t.tex_coord())
                .unwrap_or(tex_coord),
            transform: transform.map(|t| uv_transform(t.offset(), t.rotation(), t.scale())),
        }
    }
}

/// `KHR_texture_transform`'s matrix: translation × rotation × scale, the rotation
/// taking (u, v) to (cos·u + sin·v, −sin·u + cos·v), as the extension's example and
/// glTF-Sample-Viewer have it.
fn uv_transform(offset: [f32; 2], rotation: f32, scale: [f32; 2]) -> Affine2 {
    let (sin, cos) = rotation.sin_cos();
    let rotate = Mat2::from_cols(Vec2::new(cos, -sin), Vec2::new(sin, cos));
    Affine2::from_mat2_translation(
        rotate * Mat2::from_diagonal(Vec2::from(scale)),
        offset.into(),
    )
}

impl<'a> Materials<'a> {
    pub(super) fn new(
        document: &'a ::gltf::Document,
        buffers: &'a Buffers,
        input: &'a Input<'a>,
    ) -> Self {
        Materials {
            document,
            buffers,
            input,
            converted: HashMap::new(),
            materials: Vec::new(),
            textures: HashMap::new(),
        }
    }

    /// The materials converted, in the order primitives first used them.
    pub(super) fn into_materials(self) -> Vec<Material> {
        self.materials
    }

    /// The index of `material` among the converted ones, converting it the first time,
    /// and the texture coordinates it samples.
    pub(super) fn of(&mut self, material: &::gltf::Material<'_>) -> Result<(usize, UvSet), String> {
        if let Some(&done) = self.converted.get(&material.index()) {
            return Ok(done);
        }
        let (converted, uv) = self.convert(material)?;
        self.materials.push(converted);
        let entry = (self.materials.len() - 1, uv);
        self.converted.insert(material.index(), entry);
        Ok(entry)
    }

    fn convert(&mut self, source: &::gltf::Material<'_>) -> Result<(Material, UvSet), String> {
        let name = match source.index() {
            Some(index) => element("material", index, source.name()),
            None => "the glTF default material".into(),
        };
        let pbr = source.pbr_metallic_roughness();
        let mut material = Material::new(name.clone(), Brdf::CookTorrance);
        material.shading = Shading::Phong;
        let [r, g, b, alpha] = pbr.base_color_factor();
        material.diffuse = Vec3::new(r, g, b);
        // glTF has no ambient term: the ambient light La lights the base colour as the
        // diffuse lobe does.
        material.ambient = material.diffuse;
        material.opacity = alpha;
        material.metallic = pbr.metallic_factor();
        material.roughness = pbr.roughness_factor();
        material.f0 = 0.04;
        material.blend = TextureBlend::BaseColor;
        material.double_sided = source.double_sided();
        material.alpha_mode = match source.alpha_mode() {
            ::gltf::material::AlphaMode::Opaque => AlphaMode::Opaque,
            ::gltf::material::AlphaMode::Mask => AlphaMode::Mask {
                cutoff: source.alpha_cutoff().unwrap_or(0.5),
            },
            ::gltf::material::AlphaMode::Blend => AlphaMode::Blend,
        };
        let strength = source.emissive_strength().unwrap_or(1.0);
        material.emissive = Vec3::from(source.emissive_factor()) * strength;

        let base_color = pbr.base_color_texture().map(|i| Reference::of(&i));
        let metallic_roughness = pbr.metallic_roughness_texture().map(|i| Reference::of(&i));
        let emissive = source.emissive_texture().map(|i| Reference::of(&i));
        let normal = source
            .normal_texture()
            .map(|n| (Reference::new(n.texture(), n.tex_coord(), None), n.scale()));
        let occlusion = source.occlusion_texture().map(|o| {
            (
                Reference::new(o.texture(), o.tex_coord(), None),
                o.strength(),
            )
        });
        let uv = uv_set(
            &name,
            [
                base_color.as_ref(),
                metallic_roughness.as_ref(),
                normal.as_ref().map(|(r, _)| r),
                occlusion.as_ref().map(|(r, _)| r),
                emissive.as_ref(),
            ],
        );
        let mut map = |reference: Option<&Reference<'_>>, space| {
            reference
                .map(|r| self.texture_map(&r.texture, space, &name))
                .transpose()
        };
        material.diffuse_map = map(base_color.as_ref(), ColorSpace::Srgb)?;
        material.metallic_roughness_map = map(metallic_roughness.as_ref(), ColorSpace::Linear)?;
        material.emissive_map = map(emissive.as_ref(), ColorSpace::Srgb)?;
        material.normal_map = match &normal {
            Some((reference, scale)) => Some(NormalMap {
                map: self.texture_map(&reference.texture, ColorSpace::Linear, &name)?,
                scale: *scale,
            }),
            None => None,
        };
        material.occlusion_map = match &occlusion {
            Some((reference, strength)) => Some(OcclusionMap {
                map: self.texture_map(&reference.texture, ColorSpace::Linear, &name)?,
                strength: *strength,
            }),
            None => None,
        };
        Ok((material, uv))
    }

    /// A texture as a material samples it: the image decoded once per colour space,
    /// the sampler mapped.
    fn texture_map(
        &mut self,
        texture: &::gltf::Texture<'_>,
        space: ColorSpace,
        material: &str,
    ) -> Result<TextureMap, String> {
        let texture_name = element("texture", texture.index(), texture.name());
        let sampling = sampling(&texture.sampler(), &format!("{material}: {texture_name}"));
        let image_index = texture.source().index();
        if let Some(t) = self.textures.get(&(image_index, space)) {
            return Ok(TextureMap {
                texture: Arc::clone(t),
                sampling,
            });
        }
        let decoded = Arc::new(self.image(image_index, space)?);
        self.textures
            .insert((image_index, space), Arc::clone(&decoded));
        Ok(TextureMap {
            texture: decoded,
            sampling,
        })
    }

    /// Image `index` decoded. Read from the JSON itself: the gltf crate's `Image`
    /// panics on a buffer view without a MIME type.
    fn image(&self, index: usize, space: ColorSpace) -> Result<Texture, String> {
        let json = self
            .document
            .as_json()
            .images
            .get(index)
            .ok_or_else(|| format!("image {index} does not exist"))?;
        let name = element("image", index, json.name.as_deref());
        let mime = json.mime_type.as_ref().map(|m| m.0.as_str());
        let uri = json.uri.as_deref();
        let bytes = match (&json.buffer_view, uri) {
            (Some(view), _) => {
                let view = self
                    .document
                    .views()
                    .nth(view.value())
                    .ok_or_else(|| format!("{name} names a buffer view that does not exist"))?;
                self.buffers
                    .view(&view)
                    .map_err(|e| format!("{name}: {e}"))?
                    .to_vec()
            }
            (None, Some(uri)) => self
                .input
                .read_image_uri(uri)
                .map_err(|e| format!("{name}: {e}"))?,
            (None, None) => return Err(format!("{name} has neither a `uri` nor a `bufferView`")),
        };
        let path = self.input.image_path(uri, &name, mime);
        Texture::decode(&bytes, &path, space).map_err(|e| e.to_string())
    }
}

/// The coordinates a material's textures share. shadelab's vertices carry one set, so
/// where the textures name different sets (or transforms), the first texture's are used
/// and the others' are warned about.
fn uv_set(material: &str, references: [Option<&Reference<'_>>; 5]) -> UvSet {
    let used: Vec<&Reference<'_>> = references.into_iter().flatten().collect();
    let first = used.first();
    let set = first.map_or(0, |r| r.tex_coord);
    let transform = first.and_then(|r| r.transform);
    if used.iter().any(|r| r.tex_coord != set) {
        log::warn!(
            "{material}: its textures use different texture coordinate sets; all are \
             sampled with TEXCOORD_{set}"
        );
    }
    if used.iter().any(|r| r.transform != transform) {
        log::warn!(
            "{material}: its textures have different KHR_texture_transforms; all are \
             sampled with the first texture's"
        );
    }
    UvSet {
        set,
        transform,
        textured: !used.is_empty(),
        normal_mapped: references[2].is_some(),
    }
}

/// A glTF sampler as shadelab's: the minifying filter decides (a mipmapped one is
/// trilinear), the magnifying one only where there is no minifying one; one wrap mode
/// for both axes, wrapS's (a different wrapT is warned about).
fn sampling(sampler: &::gltf::texture::Sampler<'_>, name: &str) -> Sampling {
    let filter = match (sampler.min_filter(), sampler.mag_filter()) {
        (Some(MinFilter::Nearest), _) => Filter::Nearest,
        (Some(MinFilter::Linear), _) => Filter::Linear,
        (Some(_), _) => Filter::Trilinear,
        (None, Some(MagFilter::Nearest)) => Filter::Nearest,
        (None, _) => Filter::Trilinear,
    };
    let wrap = |mode: WrappingMode| match mode {
        WrappingMode::ClampToEdge => Wrap::ClampToEdge,
        WrappingMode::MirroredRepeat => Wrap::MirroredRepeat,
        WrappingMode::Repeat => Wrap::Repeat,
    };
    if sampler.wrap_s() != sampler.wrap_t() {
        log::warn!(
            "{name}: wrapS and wrapT differ; shadelab has one wrap mode for both, and uses \
             wrapS's ({:?})",
            sampler.wrap_s()
        );
    }
    Sampling {
        filter,
        wrap: wrap(sampler.wrap_s()),
        anisotropy: 1.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn texture_transforms_compose_as_the_extension_says() {
        // The extension's example: "the lower left quadrant of the source image,
        // rotated clockwise 90°" (as glTF-Sample-Viewer computes it).
        let quadrant = uv_transform([0.0, 1.0], std::f32::consts::FRAC_PI_2, [0.5, 0.5]);
        for (uv, expected) in [
            ([0.0, 0.0], [0.0, 1.0]),
            ([1.0, 0.0], [0.0, 0.5]),
            ([0.0, 1.0], [0.5, 1.0]),
            ([1.0, 1.0], [0.5, 0.5]),
        ] {
            let p = quadrant.transform_point2(Vec2::from(uv));
            assert!((p - Vec2::from(expected)).length() < 1e-6, "{uv:?} -> {p}");
        }
        // Scale first, then offset.
        let t = uv_transform([0.5, 0.25], 0.0, [2.0, 3.0]);
        assert_eq!(t.transform_point2(Vec2::ONE), Vec2::new(2.5, 3.25));
    }
}
