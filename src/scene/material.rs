//! Materials: a reflection model (BRDF), a shading mode and the model's parameters.
//! The formulas are in `docs/models/` (a page per model); the GLSL is `shaders/include/brdf.glsl`
//! and the independent Rust of the CPU reference is `src/reference/brdf.rs`.

use std::fmt;
use std::str::FromStr;

use glam::Vec3;

use super::error::{InvalidValue, Number};
use super::texture::TextureMap;
use crate::shader_interface as si;

/// A reflection model. The discriminant is the `MODEL` specialization constant of
/// the shaders (`MODEL_*` of `crate::shader_interface`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[repr(u32)]
pub enum Brdf {
    /// Ideal diffuse reflection, f = ρ/π.
    Lambert = si::MODEL_LAMBERT,
    /// The classic Phong model: kd·(n·s) + ks·(r·v)^p.
    Phong = si::MODEL_PHONG,
    /// The classic Blinn-Phong model: kd·(n·s) + ks·(n·h)^p (OpenGL's fixed function).
    BlinnPhong = si::MODEL_BLINN_PHONG,
    /// Energy-normalised Phong BRDF: kd/π + ks·(p+2)/(2π)·(r·v)^p.
    PhongNormalized = si::MODEL_PHONG_NORMALIZED,
    /// Energy-normalised Blinn-Phong BRDF: kd/π + ks·(p+8)/(8π)·(n·h)^p.
    BlinnPhongNormalized = si::MODEL_BLINN_PHONG_NORMALIZED,
    /// Oren-Nayar rough diffuse reflection, roughness σ.
    OrenNayar = si::MODEL_OREN_NAYAR,
    /// Cook-Torrance with GGX D, height-correlated Smith G and Schlick F.
    CookTorrance = si::MODEL_COOK_TORRANCE,
    /// The original Cook-Torrance: Beckmann D, the V-cavity G, the Fresnel equation.
    CookTorranceBeckmann = si::MODEL_COOK_TORRANCE_BECKMANN,
    /// Anisotropic GGX: αx along the tangent, αy along the bitangent.
    AnisoGgx = si::MODEL_ANISO_GGX,
    /// Ward's anisotropic Gaussian model.
    Ward = si::MODEL_WARD,
    /// Ideal mirror reflection of the environment.
    Mirror = si::MODEL_MIRROR,
    /// A dielectric that reflects and refracts the environment (Snell's law), weighted
    /// by the Fresnel equation.
    Glass = si::MODEL_GLASS,
}

/// Every model, in the order `--brdf list` shows them.
/// How a model's reflected light is summed over the lights.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Family {
    /// The lecture's empirical equation: L = ka·La + Σ att·Lj ⊙ (kd·max(n·s,0) + ks·spec).
    Classic,
    /// A BRDF: L = ka·La + Σ att·Lj ⊙ f_r(s, v)·max(n·s, 0). Lambert's f_r is ρ/π.
    Physical,
    /// No light sources: the environment seen along reflected (and refracted) rays.
    Environment,
}

/// A material parameter: its scene-file key and what it means.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Param {
    /// ka.
    Ambient,
    /// kd, or ρ.
    Diffuse,
    /// The base colour of the metallic/roughness models (stored as `diffuse`).
    BaseColor,
    /// ks, ρs, or the mirror's reflectance.
    Specular,
    /// p.
    Shininess,
    /// Oren-Nayar's σ.
    Sigma,
    /// Perceptual roughness, α = roughness².
    Roughness,
    /// 0 for a dielectric, 1 for a metal.
    Metallic,
    /// Dielectric reflectance at normal incidence.
    F0,
    /// α along the tangent.
    AlphaX,
    /// α along the bitangent.
    AlphaY,
    /// Relative index of refraction.
    Ior,
}

impl Param {
    /// The key in scene files and in `--param KEY=VALUE`.
    pub fn key(self) -> &'static str {
        match self {
            Param::Ambient => "ambient",
            Param::Diffuse => "diffuse",
            Param::BaseColor => "base_color",
            Param::Specular => "specular",
            Param::Shininess => "shininess",
            Param::Sigma => "sigma",
            Param::Roughness => "roughness",
            Param::Metallic => "metallic",
            Param::F0 => "f0",
            Param::AlphaX => "alpha_x",
            Param::AlphaY => "alpha_y",
            Param::Ior => "ior",
        }
    }

    /// What the parameter means, for `--brdf list`.
    pub fn meaning(self) -> &'static str {
        match self {
            Param::Ambient => "ka, reflectance of the ambient light (RGB)",
            Param::Diffuse => "kd or ρ, diffuse reflectance (RGB)",
            Param::BaseColor => "albedo of a dielectric, F0 of a metal (RGB)",
            Param::Specular => "ks, specular reflectance (RGB)",
            Param::Shininess => "p, the specular exponent, >= 0",
            Param::Sigma => "σ, standard deviation of the facet slope angle, radians in [0, π/2]",
            Param::Roughness => "perceptual roughness in [0, 1]; α = roughness²",
            Param::Metallic => "0 dielectric .. 1 metal",
            Param::F0 => "dielectric reflectance at normal incidence, [0, 1]; default 0.04",
            Param::AlphaX => "α along the tangent (increasing u), (0, 1]",
            Param::AlphaY => "α along the bitangent (increasing v), (0, 1]",
            Param::Ior => {
                "η, index of refraction relative to the surroundings, [1, 4]; default 1.5"
            }
        }
    }

    /// The values the parameter may take (each channel of a colour).
    pub fn range(self) -> ParamRange {
        match self {
            Param::Ambient
            | Param::Diffuse
            | Param::BaseColor
            | Param::Specular
            | Param::Shininess => ParamRange::NotNegative,
            Param::Sigma => ParamRange::Closed(0.0, std::f32::consts::FRAC_PI_2),
            Param::Roughness | Param::Metallic | Param::F0 => ParamRange::Closed(0.0, 1.0),
            // The anisotropic models divide by α: zero is outside their range.
            Param::AlphaX | Param::AlphaY => ParamRange::AboveZeroTo(1.0),
            Param::Ior => ParamRange::Closed(1.0, 4.0),
        }
    }

    fn is_color(self) -> bool {
        matches!(
            self,
            Param::Ambient | Param::Diffuse | Param::BaseColor | Param::Specular
        )
    }

    /// Every parameter, for parsing.
    pub const ALL: [Param; 12] = [
        Param::Ambient,
        Param::Diffuse,
        Param::BaseColor,
        Param::Specular,
        Param::Shininess,
        Param::Sigma,
        Param::Roughness,
        Param::Metallic,
        Param::F0,
        Param::AlphaX,
        Param::AlphaY,
        Param::Ior,
    ];
}

// In the order the lecture introduces them.
named!(Brdf, "BRDF",
    Lambert => "lambert",
    Phong => "phong",
    BlinnPhong => "blinn-phong",
    PhongNormalized => "phong-normalized",
    BlinnPhongNormalized => "blinn-phong-normalized",
    OrenNayar => "oren-nayar",
    CookTorrance => "cook-torrance",
    CookTorranceBeckmann => "cook-torrance-beckmann",
    AnisoGgx => "aniso-ggx",
    Ward => "ward",
    Mirror => "mirror",
    Glass => "glass",
);

impl Brdf {
    /// The `MODEL` specialization constant.
    pub fn id(self) -> u32 {
        self as u32
    }

    /// One line on what the model is.
    pub fn summary(self) -> &'static str {
        match self {
            Brdf::Lambert => "ideal diffuse: f = ρ/π",
            Brdf::Phong => "classic Phong: kd·max(n·s,0) + ks·max(r·v,0)^p",
            Brdf::BlinnPhong => {
                "classic Blinn-Phong: kd·max(n·s,0) + ks·max(n·h,0)^p (OpenGL fixed function)"
            }
            Brdf::PhongNormalized => {
                "energy-normalised Phong: f = kd/π + ks·(p+2)/(2π)·max(r·v,0)^p"
            }
            Brdf::BlinnPhongNormalized => {
                "energy-normalised Blinn-Phong: f = kd/π + ks·(p+8)/(8π)·max(n·h,0)^p"
            }
            Brdf::OrenNayar => "Oren-Nayar rough diffuse; Lambert at σ = 0",
            Brdf::CookTorrance => {
                "microfacet: GGX D, height-correlated Smith G, Schlick F, Lambert diffuse"
            }
            Brdf::CookTorranceBeckmann => {
                "the original Cook-Torrance: Beckmann D, V-cavity G, Fresnel equation"
            }
            Brdf::AnisoGgx => "anisotropic GGX: αx along the tangent, αy along the bitangent",
            Brdf::Ward => "Ward's anisotropic Gaussian lobe",
            Brdf::Mirror => "ideal mirror: the reflected view ray sees the environment",
            Brdf::Glass => {
                "glass: F·E(reflected ray) + (1 − F)·E(refracted ray), Snell's law with η"
            }
        }
    }

    /// How the model's reflection is summed over the lights.
    pub fn family(self) -> Family {
        match self {
            Brdf::Phong | Brdf::BlinnPhong => Family::Classic,
            Brdf::Mirror | Brdf::Glass => Family::Environment,
            _ => Family::Physical,
        }
    }

    /// The parameter that shapes the model's lobe most — what a viewer's keys raise
    /// and lower: the exponent, the roughness, σ, α along the tangent, η; none for
    /// Lambert and the mirror.
    pub fn main_param(self) -> Option<Param> {
        match self {
            Brdf::Phong | Brdf::BlinnPhong | Brdf::PhongNormalized | Brdf::BlinnPhongNormalized => {
                Some(Param::Shininess)
            }
            Brdf::OrenNayar => Some(Param::Sigma),
            Brdf::CookTorrance | Brdf::CookTorranceBeckmann => Some(Param::Roughness),
            Brdf::AnisoGgx | Brdf::Ward => Some(Param::AlphaX),
            Brdf::Glass => Some(Param::Ior),
            Brdf::Lambert | Brdf::Mirror => None,
        }
    }

    /// The parameters the model reads.
    pub fn params(self) -> &'static [Param] {
        use Param::*;
        match self {
            Brdf::Lambert => &[Ambient, Diffuse],
            Brdf::Phong | Brdf::BlinnPhong | Brdf::PhongNormalized | Brdf::BlinnPhongNormalized => {
                &[Ambient, Diffuse, Specular, Shininess]
            }
            Brdf::OrenNayar => &[Ambient, Diffuse, Sigma],
            Brdf::CookTorrance | Brdf::CookTorranceBeckmann => {
                &[Ambient, BaseColor, Metallic, Roughness, F0]
            }
            Brdf::AnisoGgx => &[Ambient, BaseColor, Metallic, AlphaX, AlphaY, F0],
            Brdf::Ward => &[Ambient, Diffuse, Specular, AlphaX, AlphaY],
            Brdf::Mirror => &[Ambient, Specular],
            Brdf::Glass => &[Ambient, Specular, Ior],
        }
    }
}

/// The values a material parameter may take: always finite numbers, and
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ParamRange {
    /// zero or more;
    NotNegative,
    /// from the first to the second, both included;
    Closed(f32, f32),
    /// above zero, up to this, included.
    AboveZeroTo(f32),
}

impl ParamRange {
    /// Whether `x` is in the range.
    pub fn contains(self, x: f32) -> bool {
        x.is_finite()
            && match self {
                ParamRange::NotNegative => x >= 0.0,
                ParamRange::Closed(min, max) => (min..=max).contains(&x),
                ParamRange::AboveZeroTo(max) => x > 0.0 && x <= max,
            }
    }
}

impl fmt::Display for ParamRange {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            ParamRange::NotNegative => write!(f, "a finite number ≥ 0"),
            ParamRange::Closed(min, max) => {
                write!(f, "in [{}, {}]", Number::from(min), Number::from(max))
            }
            ParamRange::AboveZeroTo(max) => write!(f, "in (0, {}]", Number::from(max)),
        }
    }
}

/// The item of `all` whose name is `wanted`, or an error naming `what` and the choices.
pub(crate) fn by_name<T: Copy>(
    all: &[T],
    name: fn(T) -> &'static str,
    wanted: &str,
    what: &str,
) -> Result<T, String> {
    all.iter()
        .copied()
        .find(|&item| name(item) == wanted)
        .ok_or_else(|| {
            let names: Vec<&str> = all.iter().map(|&item| name(item)).collect();
            format!("unknown {what} `{wanted}`; use {}", names.join(", "))
        })
}

/// Where the reflection model is evaluated. The discriminant is the `SHADING`
/// specialization constant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
#[repr(u32)]
pub enum Shading {
    /// Once per triangle, with the face normal, at its first (provoking) vertex; the
    /// triangle takes that one colour.
    Flat = si::SHADING_FLAT,
    /// At every vertex with the vertex normal; the colours are interpolated.
    Gouraud = si::SHADING_GOURAUD,
    /// At every fragment with the interpolated, renormalised normal.
    #[default]
    Phong = si::SHADING_PHONG,
}

named!(Shading, "shading", Flat => "flat", Gouraud => "gouraud", Phong => "phong");

impl Shading {
    /// The `SHADING` specialization constant.
    pub fn id(self) -> u32 {
        self as u32
    }
}

/// A parameter value: a number, or an RGB colour (a number stands for a grey).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ParamValue {
    /// One number.
    Scalar(f32),
    /// Three numbers.
    Color(Vec3),
}

impl FromStr for ParamValue {
    type Err = String;

    /// `0.3` or `0.9,0.6,0.2`.
    fn from_str(s: &str) -> Result<Self, String> {
        let numbers: Result<Vec<f32>, _> = s.split(',').map(|x| x.trim().parse::<f32>()).collect();
        match numbers.as_deref() {
            Ok([x]) => Ok(ParamValue::Scalar(*x)),
            Ok([r, g, b]) => Ok(ParamValue::Color(Vec3::new(*r, *g, *b))),
            _ => Err(format!("`{s}` is neither a number nor R,G,B")),
        }
    }
}

impl ParamValue {
    /// `KEY=VALUE`, as `--param` takes it: `roughness=0.3`, `base_color=0.9,0.6,0.2`.
    pub fn assignment(text: &str) -> Result<(String, ParamValue), String> {
        let (key, value) = text
            .split_once('=')
            .ok_or_else(|| format!("`{text}` is not KEY=VALUE, e.g. roughness=0.3"))?;
        Ok((key.trim().to_owned(), value.parse()?))
    }
}

/// How a texture's colour Ct joins the colour Cm the lighting gives: the lecture's
/// Cf = F2(Cm, Ct), with OpenGL's texture environment modes. The discriminant is the
/// `TEXTURE_BLEND_*` constant of the shaders.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
#[repr(u32)]
pub enum TextureBlend {
    /// Cf = Cm ⊙ Ct, αf = αm·αt (GL_MODULATE).
    #[default]
    Modulate = si::TEXTURE_BLEND_MODULATE,
    /// Cf = Ct, αf = αt: the texture alone, unlit (GL_REPLACE).
    Replace = si::TEXTURE_BLEND_REPLACE,
    /// Cf = Cm·(1 − αt) + Ct·αt, αf = αm: the texture painted on by its alpha (GL_DECAL).
    Decal = si::TEXTURE_BLEND_DECAL,
    /// The texture colours the ambient and diffuse light but not the highlight:
    /// Cf = (ambient + diffuse) ⊙ Ct + specular, αf = αm·αt (GL_SEPARATE_SPECULAR_COLOR;
    /// an albedo map).
    Albedo = si::TEXTURE_BLEND_ALBEDO,
    /// The texture scales the material's diffuse colour (the base colour of the
    /// metallic/roughness models, so also a metal's F0) before the model is evaluated,
    /// αf = αm·αt: glTF's `baseColorTexture`. Flat and Gouraud shading sample it where
    /// they evaluate the model, at the face's first vertex or at each vertex.
    BaseColor = si::TEXTURE_BLEND_BASE_COLOR,
}

named!(TextureBlend, "texture blend", Modulate => "modulate", Replace => "replace", Decal => "decal", Albedo => "albedo", BaseColor => "base-color");

/// How a material's alpha — its opacity times its diffuse map's alpha — is used. The
/// discriminant is the `ALPHA_*` constant of the shaders.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum AlphaMode {
    /// Laid over what is behind by its alpha (the over operator) wherever the alpha
    /// can be below 1: glTF's BLEND, and OBJ's and the scene file's default.
    #[default]
    Blend,
    /// Alpha ignored: fully opaque (glTF's OPAQUE).
    Opaque,
    /// Drawn, opaque, where the alpha is at least the cutoff, and not at all elsewhere
    /// (glTF's MASK with its `alphaCutoff`, in [0, 1]).
    Mask {
        /// The least alpha drawn.
        cutoff: f32,
    },
}

impl AlphaMode {
    /// The `ALPHA_MODE` specialization constant.
    pub fn id(self) -> u32 {
        match self {
            AlphaMode::Blend => si::ALPHA_BLEND,
            AlphaMode::Opaque => si::ALPHA_OPAQUE,
            AlphaMode::Mask { .. } => si::ALPHA_MASK,
        }
    }
}

/// A tangent-space normal map: the texture (linear) holds, per texel, the normal in the
/// frame of the tangent (red, increasing u), up the image (green: decreasing v, against
/// the bitangent) and the vertex normal (blue), each mapped from −1..1 to 0..1 —
/// glTF's and OpenGL's "green up" convention.
#[derive(Debug, Clone, PartialEq)]
pub struct NormalMap {
    /// The texture.
    pub map: TextureMap,
    /// Scales the red and green components before renormalising: 0 flattens the map
    /// away, 1 is the map as stored (glTF's `normalTexture.scale`).
    pub scale: f32,
}

/// An ambient-occlusion map: the red channel (linear) says how much of the ambient
/// light reaches the point.
#[derive(Debug, Clone, PartialEq)]
pub struct OcclusionMap {
    /// The texture.
    pub map: TextureMap,
    /// How much of it applies: the ambient term is scaled by 1 + strength·(occlusion − 1)
    /// (glTF's `occlusionTexture.strength`, in [0, 1]).
    pub strength: f32,
}

/// A surface: its reflection model, where it is evaluated, and the parameters. Every
/// field has a value; each model reads only those `Brdf::params` names.
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    /// The name the scene file gives it.
    pub name: String,
    /// The reflection model.
    pub brdf: Brdf,
    /// Flat, Gouraud or Phong shading.
    pub shading: Shading,
    /// ka: reflectance of the ambient light La.
    pub ambient: Vec3,
    /// kd, ρ, or the base colour of the metallic/roughness models.
    pub diffuse: Vec3,
    /// ks, ρs, or a mirror's reflectance.
    pub specular: Vec3,
    /// p: the specular exponent.
    pub shininess: f32,
    /// Oren-Nayar's σ in radians.
    pub sigma: f32,
    /// Perceptual roughness; α = roughness².
    pub roughness: f32,
    /// Metalness, 0..1.
    pub metallic: f32,
    /// Dielectric reflectance at normal incidence.
    pub f0: f32,
    /// α along the tangent.
    pub alpha_x: f32,
    /// α along the bitangent.
    pub alpha_y: f32,
    /// Relative index of refraction of the glass model.
    pub ior: f32,
    /// αm: 1 opaque, 0 invisible; the fragment is laid over what is behind it by its
    /// alpha (the over operator).
    pub opacity: f32,
    /// Whether both sides of the surface may be seen, so its back faces are never
    /// culled (glTF's `doubleSided`). Only a closed mesh's back faces are ever culled
    /// (`render::variant::culls_back_faces`); this is for a closed mesh the eye goes into.
    pub double_sided: bool,
    /// A colour texture (sRGB), joined with the lit colour by `blend`.
    pub diffuse_map: Option<TextureMap>,
    /// A texture (sRGB) that scales the specular reflectance ks.
    pub specular_map: Option<TextureMap>,
    /// How `diffuse_map` joins the lit colour.
    pub blend: TextureBlend,
    /// How the alpha is used: blended, ignored or a cutout.
    pub alpha_mode: AlphaMode,
    /// A tangent-space normal map, which bends the normal the model sees per fragment
    /// (Phong shading; flat and Gouraud shading evaluate the model at the vertices,
    /// with the vertex normals).
    pub normal_map: Option<NormalMap>,
    /// Light the surface gives off itself, linear RGB radiance added to what the
    /// lighting gives, unlit (glTF's `emissiveFactor` times its emissive strength).
    pub emissive: Vec3,
    /// A texture (sRGB) that scales `emissive`.
    pub emissive_map: Option<TextureMap>,
    /// An ambient-occlusion map, which scales the ambient term.
    pub occlusion_map: Option<OcclusionMap>,
    /// glTF's metallic-roughness texture (linear): its green channel scales the
    /// roughness, its blue channel the metalness.
    pub metallic_roughness_map: Option<TextureMap>,
}

impl Default for Material {
    /// A warm clay under per-fragment Blinn-Phong.
    fn default() -> Self {
        Material::new("default", Brdf::BlinnPhong)
    }
}

impl Material {
    /// A material of `brdf` with every parameter at its default: a warm clay colour,
    /// a soft highlight, and for a mirror a reflectance of 1.
    pub fn new(name: impl Into<String>, brdf: Brdf) -> Material {
        let clay = Vec3::new(0.8, 0.55, 0.4);
        Material {
            name: name.into(),
            brdf,
            shading: Shading::Phong,
            ambient: clay,
            diffuse: clay,
            specular: Vec3::splat(if brdf.family() == Family::Environment {
                1.0
            } else {
                0.35
            }),
            shininess: 48.0,
            sigma: 0.3,
            roughness: 0.4,
            metallic: 0.0,
            f0: 0.04,
            alpha_x: 0.3,
            alpha_y: 0.08,
            ior: 1.5,
            opacity: 1.0,
            double_sided: false,
            diffuse_map: None,
            specular_map: None,
            blend: TextureBlend::Modulate,
            alpha_mode: AlphaMode::Blend,
            normal_map: None,
            emissive: Vec3::ZERO,
            emissive_map: None,
            occlusion_map: None,
            metallic_roughness_map: None,
        }
    }

    /// True when the material can let what is behind it show through: it blends, and
    /// its opacity or its diffuse map's alpha can be below 1.
    pub fn is_transparent(&self) -> bool {
        self.alpha_mode == AlphaMode::Blend
            && (self.opacity < 1.0
                || self.diffuse_map.as_ref().is_some_and(|m| {
                    m.texture.has_transparency() && self.blend != TextureBlend::Decal
                }))
    }

    /// Every texture map the material has, each with what it is for.
    pub fn maps(&self) -> [(&'static str, Option<&TextureMap>); 6] {
        [
            ("diffuse_map", self.diffuse_map.as_ref()),
            ("specular_map", self.specular_map.as_ref()),
            ("normal_map", self.normal_map.as_ref().map(|n| &n.map)),
            ("emissive_map", self.emissive_map.as_ref()),
            ("occlusion_map", self.occlusion_map.as_ref().map(|o| &o.map)),
            (
                "metallic_roughness_map",
                self.metallic_roughness_map.as_ref(),
            ),
        ]
    }

    /// The texture maps the material has, to change how they are sampled.
    pub fn maps_mut(&mut self) -> impl Iterator<Item = &mut TextureMap> {
        [
            self.diffuse_map.as_mut(),
            self.specular_map.as_mut(),
            self.normal_map.as_mut().map(|n| &mut n.map),
            self.emissive_map.as_mut(),
            self.occlusion_map.as_mut().map(|o| &mut o.map),
            self.metallic_roughness_map.as_mut(),
        ]
        .into_iter()
        .flatten()
    }

    /// Sets parameter `key`, which must be one of the model's.
    pub fn set(&mut self, key: &str, value: ParamValue) -> Result<(), InvalidValue> {
        let param = Param::ALL
            .into_iter()
            .find(|p| p.key() == key)
            .ok_or_else(|| format!("material `{}`: unknown parameter `{key}`", self.name))?;
        if !self.brdf.params().contains(&param) {
            let keys: Vec<&str> = self.brdf.params().iter().map(|p| p.key()).collect();
            return Err(format!(
                "material `{}`: `{key}` is not a parameter of {} (it takes {})",
                self.name,
                self.brdf,
                keys.join(", ")
            )
            .into());
        }
        if param.is_color() {
            let color = match value {
                ParamValue::Color(c) => c,
                ParamValue::Scalar(x) => Vec3::splat(x),
            };
            *match param {
                Param::Ambient => &mut self.ambient,
                Param::Specular => &mut self.specular,
                _ => &mut self.diffuse,
            } = color;
        } else {
            let ParamValue::Scalar(x) = value else {
                return Err(format!("material `{}`: `{key}` must be a number", self.name).into());
            };
            *match param {
                Param::Shininess => &mut self.shininess,
                Param::Sigma => &mut self.sigma,
                Param::Roughness => &mut self.roughness,
                Param::Metallic => &mut self.metallic,
                Param::F0 => &mut self.f0,
                Param::AlphaX => &mut self.alpha_x,
                Param::AlphaY => &mut self.alpha_y,
                _ => &mut self.ior,
            } = x;
        }
        Ok(())
    }

    /// The reason this material cannot be rendered, if any: a parameter of its model
    /// (named as the model names it: `base_color`, not `diffuse`) or its opacity out
    /// of range.
    pub fn check(&self) -> Result<(), InvalidValue> {
        let fail = |what: String| Err(InvalidValue(format!("material `{}`: {what}", self.name)));
        for &param in self.brdf.params() {
            let range = param.range();
            let (key, value) = (param.key(), self.get(param));
            match value {
                ParamValue::Color(c) if !c.to_array().iter().all(|&x| range.contains(x)) => {
                    let shown = Number::vector(c);
                    return fail(format!(
                        "`{key}` must be {range} in each channel, not {shown}"
                    ));
                }
                ParamValue::Scalar(x) if !range.contains(x) => {
                    return fail(format!("`{key}` must be {range}, not {}", Number::from(x)));
                }
                _ => {}
            }
        }
        let unit = ParamRange::Closed(0.0, 1.0);
        let mut scalars = vec![("opacity", self.opacity, unit)];
        if let AlphaMode::Mask { cutoff } = self.alpha_mode {
            scalars.push(("alpha_cutoff", cutoff, unit));
        }
        if let Some(normal) = &self.normal_map {
            // glTF allows any scale; a finite one keeps the normal a direction.
            scalars.push(("normal_scale", normal.scale, ParamRange::Closed(-1e6, 1e6)));
        }
        if let Some(occlusion) = &self.occlusion_map {
            scalars.push(("occlusion_strength", occlusion.strength, unit));
        }
        for (key, value, range) in scalars {
            if !range.contains(value) {
                return fail(format!(
                    "`{key}` must be {range}, not {}",
                    Number::from(value)
                ));
            }
        }
        if !self
            .emissive
            .to_array()
            .iter()
            .all(|&x| ParamRange::NotNegative.contains(x))
        {
            return fail(format!(
                "`emissive` must be {} in each channel, not {}",
                ParamRange::NotNegative,
                Number::vector(self.emissive)
            ));
        }
        Ok(())
    }

    /// The value of parameter `param`.
    pub fn get(&self, param: Param) -> ParamValue {
        match param {
            Param::Ambient => ParamValue::Color(self.ambient),
            Param::Diffuse | Param::BaseColor => ParamValue::Color(self.diffuse),
            Param::Specular => ParamValue::Color(self.specular),
            Param::Shininess => ParamValue::Scalar(self.shininess),
            Param::Sigma => ParamValue::Scalar(self.sigma),
            Param::Roughness => ParamValue::Scalar(self.roughness),
            Param::Metallic => ParamValue::Scalar(self.metallic),
            Param::F0 => ParamValue::Scalar(self.f0),
            Param::AlphaX => ParamValue::Scalar(self.alpha_x),
            Param::AlphaY => ParamValue::Scalar(self.alpha_y),
            Param::Ior => ParamValue::Scalar(self.ior),
        }
    }
}

/// The smallest α the microfacet models use, so a roughness of 0 gives a tiny
/// highlight rather than a division by zero. The shaders clamp to the same value.
pub const MIN_ALPHA: f32 = 1e-3;
