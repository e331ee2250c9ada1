//! The flags that say what to draw — the scene file or the default scene, and every
//! change to it (`--mesh`, `--brdf`, `--shading`, `--param`, …) — shared by the
//! commands that draw a scene: `render` (and the gallery's lines) and `view`.

use std::path::PathBuf;

use anyhow::{Result, bail};
use shadelab::Scene;
use shadelab::scene::{
    Brdf, Component, Filter, Normals, Overrides, Param, ParamValue, Shading, TextureBlend,
};

use super::common;

/// `--brdf`: a model for every material, or the list of models.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BrdfChoice {
    /// List the models and their parameters, and render nothing.
    List,
    /// This model.
    Model(Brdf),
}

fn brdf_or_list(text: &str) -> Result<BrdfChoice, String> {
    match text {
        "list" => Ok(BrdfChoice::List),
        name => name.parse().map(BrdfChoice::Model),
    }
}

/// What to draw.
#[derive(Debug, clap::Args)]
pub struct SceneArgs {
    /// Scene file (TOML; docs/scene-format.md); without one, the embedded default scene
    /// (the Stanford bunny). Example: --scene assets/scenes/spheres.toml
    #[arg(long = "scene", value_name = "FILE")]
    pub(super) file: Option<PathBuf>,

    /// Render this mesh instead of the scene's meshes: an OBJ file, a glTF file (.gltf or
    /// .glb, with its materials, and its lights and camera where the scene has none), or
    /// a shape (sphere, icosphere, plane, cube, torus, cylinder, with parameters as in
    /// sphere:stacks=16,slices=32). Example: --mesh cylinder:segments=12
    #[arg(long, value_name = "FILE|SHAPE")]
    pub(super) mesh: Option<String>,

    /// Recompute the vertex normals of every mesh: smooth (averaged over the faces at
    /// each position), faces (one per face), crease=DEGREES (averaged, but split at
    /// edges sharper than that), or given (from the file or shape). Example: --normals crease=30
    #[arg(long, value_name = "MODE")]
    pub(super) normals: Option<Normals>,

    /// Image size, overriding the scene's. Example: --size 800x600
    #[arg(long, value_name = "WIDTHxHEIGHT", allow_hyphen_values = true, value_parser = common::parse_size)]
    pub(super) size: Option<(u32, u32)>,

    /// Samples per pixel, capped at what the device supports (the default scene asks
    /// for 4). Example: --msaa 8
    #[arg(long, value_name = "N", value_parser = common::msaa())]
    pub(super) msaa: Option<u32>,

    /// Multiplies linear radiance before it is encoded. Example: --exposure 1.5
    #[arg(long, value_name = "E", allow_negative_numbers = true)]
    pub(super) exposure: Option<f32>,

    /// Reflection model for every material, or `list` to list the models with their
    /// parameters. Example: --brdf cook-torrance
    #[arg(long, value_name = "NAME|list", value_parser = brdf_or_list)]
    pub(super) brdf: Option<BrdfChoice>,

    /// Set a material parameter on every material (repeatable): a number, or R,G,B.
    /// `--brdf list` names each model's. Example: --param roughness=0.3 --param base_color=0.9,0.6,0.2
    #[arg(long = "param", value_name = "KEY=VALUE", value_parser = ParamValue::assignment)]
    pub(super) params: Vec<(String, ParamValue)>,

    /// Where the model is evaluated, for every material: once per face (flat), per
    /// vertex (gouraud) or per fragment (phong). Example: --shading gouraud
    #[arg(long, value_name = "MODE", value_parser = common::named::<Shading>())]
    pub(super) shading: Option<Shading>,

    /// Draw the triangles' edges over the picture. Example: --wireframe
    #[arg(long)]
    pub(super) wireframe: bool,

    /// Make every directional and spot light cast shadows. Example: --shadows
    #[arg(long)]
    pub(super) shadows: bool,

    /// An equirectangular image (EXR, HDR, PNG or JPEG) as the surroundings: the
    /// background, and what mirrors and glass show. Example: --environment assets/environments/sky.exr
    #[arg(long, value_name = "FILE")]
    pub(super) environment: Option<PathBuf>,

    /// An image shown behind the objects, stretched over the frame. Example: --backdrop photo.jpg
    #[arg(long, value_name = "FILE")]
    pub(super) backdrop: Option<PathBuf>,

    /// A colour texture (PNG or JPEG) on every material. Example: --texture assets/textures/checker.png
    #[arg(long, value_name = "FILE")]
    pub(super) texture: Option<PathBuf>,

    /// How the texture joins the lit colour: modulate, replace, decal, albedo or
    /// base-color (it scales the base colour before the model, as glTF's does).
    /// Example: --blend decal
    #[arg(long, value_name = "MODE")]
    pub(super) blend: Option<TextureBlend>,

    /// Texture filtering: nearest, linear or trilinear. Example: --texture-filter nearest
    #[arg(long, value_name = "FILTER")]
    pub(super) texture_filter: Option<Filter>,

    /// Render one term of the lighting alone, or a view of the shader's inputs.
    /// Example: --component specular
    #[arg(long, value_name = "TERM", value_parser = common::named::<Component>())]
    pub(super) component: Option<Component>,
}

impl SceneArgs {
    /// What the flags change in the scene.
    pub fn overrides(&self) -> Overrides {
        Overrides {
            mesh: self.mesh.clone(),
            normals: self.normals,
            size: self.size,
            msaa: self.msaa,
            exposure: self.exposure,
            component: self.component,
            brdf: match self.brdf {
                Some(BrdfChoice::Model(brdf)) => Some(brdf),
                _ => None,
            },
            shading: self.shading,
            params: self.params.clone(),
            texture: self.texture.clone(),
            blend: self.blend,
            texture_filter: self.texture_filter,
            wireframe: self.wireframe,
            shadows: self.shadows,
            environment: self.environment.clone(),
            backdrop: self.backdrop.clone(),
        }
    }

    /// The scene the flags describe: `--scene` (or the default scene) with every
    /// override applied, checked.
    pub fn load_scene(&self) -> Result<Scene> {
        // Two values for one parameter: which was meant?
        for (i, (key, value)) in self.params.iter().enumerate() {
            if self.params[..i].iter().any(|(k, _)| k == key) {
                bail!("--param {key} is given twice");
            }
            // A value out of its range is the flag's fault, not the scene's: say so
            // before any material is changed.
            if let Some(param) = Param::ALL.into_iter().find(|p| p.key() == key) {
                let range = param.range();
                let values = match *value {
                    ParamValue::Scalar(x) => vec![x],
                    ParamValue::Color(c) => c.to_array().to_vec(),
                };
                if let Some(&bad) = values.iter().find(|&&x| !range.contains(x)) {
                    bail!(
                        "--param {key}: `{key}` must be {range}{}, not {}",
                        if values.len() > 1 {
                            " in each channel"
                        } else {
                            ""
                        },
                        shadelab::scene::Number::from(bad)
                    );
                }
            }
        }
        let mut scene = match &self.file {
            Some(path) => Scene::load(path)?,
            None => Scene::default_scene()?,
        };
        self.overrides().apply(&mut scene)?;
        Ok(scene)
    }
}
