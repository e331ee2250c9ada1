//! `shadelab render`: one scene to a PNG or OpenEXR file, on the GPU or with the CPU
//! reference, or a camera orbit to numbered files (`--frames`).

use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::{Result, bail};
use shadelab::image::PngCompression;
use shadelab::resources::ResourceLog;
use shadelab::scene::{
    Brdf, Component, Family, Filter, Normals, Overrides, ParamValue, Shading, TextureBlend,
};
use shadelab::sequence::{EncoderPool, OrbitOptions, Shard};
use shadelab::{PixelFormat, Renderer, RendererOptions, Scene};

use super::common::{
    self, Backend, GlobalArgs, ResourceArgs, say, validation_verdict, warn_if_software,
};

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

/// `shadelab render`'s flags (also a gallery figure's line).
#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    /// Scene file (TOML; docs/scene-format.md); without one, the embedded default scene
    /// (the Stanford bunny). Example: --scene assets/scenes/spheres.toml
    #[arg(long, value_name = "FILE")]
    pub(super) scene: Option<PathBuf>,

    /// Render this mesh instead of the scene's meshes: an OBJ file, or a shape (sphere,
    /// icosphere, plane, cube, torus, cylinder, with parameters as in
    /// sphere:stacks=16,slices=32). Example: --mesh cylinder:segments=12
    #[arg(long, value_name = "FILE|SHAPE")]
    pub(super) mesh: Option<String>,

    /// Recompute the vertex normals of every mesh: smooth (averaged over the faces at
    /// each position), faces (one per face), crease=DEGREES (averaged, but split at
    /// edges sharper than that), or given (from the file or shape). Example: --normals crease=30
    #[arg(long, value_name = "MODE")]
    pub(super) normals: Option<Normals>,

    /// Output file; .png is 8-bit sRGB, .exr linear float. Example: --out bunny.exr
    #[arg(short, long, value_name = "FILE", default_value = "render.png")]
    pub(super) out: PathBuf,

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

    /// How the texture joins the lit colour: modulate, replace, decal or albedo.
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

    /// Render on the GPU through Vulkan, or with the CPU reference rasterizer, which
    /// needs no Vulkan at all. Example: --backend cpu
    #[arg(long, value_name = "BACKEND", value_enum, default_value_t = Backend::Vulkan)]
    pub(super) backend: Backend,

    /// Keep compiled pipelines in memory only, not in the on-disk cache
    /// (~/.cache/shadelab). Example: --no-pipeline-cache
    #[arg(long)]
    pub(super) no_pipeline_cache: bool,

    /// Seconds the GPU may take for the frame before it counts as hung. Example: --timeout 120
    #[arg(
        long,
        value_name = "SECONDS",
        default_value_t = 60.0,
        allow_hyphen_values = true
    )]
    pub(super) timeout: f64,

    /// Render a camera orbit of N frames (one turn round the scene's target) to
    /// numbered files named after --out: frame.png gives frame-0000.png, frame-0001.png, …
    /// Example: --frames 120
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..), allow_hyphen_values = true)]
    pub(super) frames: Option<u32>,

    /// With --frames, render only frames K, K+M, K+2M, … (0 <= K < M), so M jobs of a
    /// batch scheduler share one sequence. Example: --shard 0/4
    #[arg(
        long,
        value_name = "K/M",
        requires = "frames",
        allow_hyphen_values = true
    )]
    pub(super) shard: Option<Shard>,

    /// How hard PNG output is compressed: fast, default or best. Lossless at every
    /// level; fast encodes a 1920x1080 frame in ~4 ms for files 1.3-1.8 times
    /// default's (~100 ms), best is a few per cent smaller than default for 2-3 times
    /// its time. Single images default to default; --frames sequences to fast, so
    /// encoding keeps up with the renderer (docs/png-output.md). Example: --png-compression best
    #[arg(long, value_name = "LEVEL", value_parser = common::named::<PngCompression>())]
    pub(super) png_compression: Option<PngCompression>,

    #[command(flatten)]
    pub(super) resources: ResourceArgs,
}

impl RenderArgs {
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
        for (i, (key, _)) in self.params.iter().enumerate() {
            if self.params[..i].iter().any(|(k, _)| k == key) {
                bail!("--param {key} is given twice");
            }
        }
        let mut scene = match &self.scene {
            Some(path) => Scene::load(path)?,
            None => Scene::default_scene()?,
        };
        self.overrides().apply(&mut scene)?;
        Ok(scene)
    }

    /// `--png-compression`, or what a single image gets without it.
    pub fn png_compression(&self) -> PngCompression {
        self.png_compression.unwrap_or_default()
    }

    /// `--timeout` as a duration.
    pub fn timeout(&self) -> Result<Duration> {
        common::seconds(self.timeout, "--timeout")
    }
}

/// Renders what `args` ask for on the device `global` picks.
pub fn render(global: &GlobalArgs, args: &RenderArgs) -> Result<()> {
    if args.brdf == Some(BrdfChoice::List) {
        list_brdfs();
        return Ok(());
    }
    // Refuse what cannot be written before spending time on the frame.
    common::check_outputs(&[
        ("--out", Some(&args.out)),
        ("--resource-log", args.resources.resource_log.as_deref()),
    ])?;
    let format = PixelFormat::for_path(&args.out)?;
    let timeout = args.timeout()?;
    let scene = args.load_scene()?;

    if args.resources.resource_log.is_some() && args.frames.is_none() {
        bail!("--resource-log samples the frames of --frames N; give it with --frames");
    }
    let log = args.resources.log()?;
    if args.backend == Backend::Cpu {
        if args.frames.is_some() {
            bail!("--frames renders orbits on the GPU; use --backend vulkan");
        }
        let started = Instant::now();
        let image = shadelab::reference::render(&scene, format)?;
        let elapsed = started.elapsed();
        image.save_with(&args.out, args.png_compression())?;
        say!(
            "wrote {} ({}x{}, {} samples per pixel, on the CPU reference) in {:.2} s",
            args.out.display(),
            image.width(),
            image.height(),
            scene.image.msaa,
            elapsed.as_secs_f64()
        );
        return Ok(());
    }

    let mut renderer = Renderer::new(&RendererOptions {
        timeout,
        ..global.renderer_options(args.no_pipeline_cache)
    })?;
    warn_if_software(renderer.adapter());
    if let Some(frames) = args.frames {
        return render_orbit(&mut renderer, &scene, args, frames, log);
    }
    let started = Instant::now();
    let image = renderer.render(&scene, format)?;
    let elapsed = started.elapsed();
    image.save_with(&args.out, args.png_compression())?;

    say!(
        "wrote {} ({}x{}, {}x MSAA, on {}) in {:.2} s",
        args.out.display(),
        image.width(),
        image.height(),
        renderer.effective_msaa(scene.image.msaa, format),
        renderer.adapter().name,
        elapsed.as_secs_f64()
    );
    validation_verdict(&renderer.validation_log())
}

/// `--brdf list`: every model, its family and its parameters.
fn list_brdfs() {
    say!("Reflection models (--brdf NAME), with the parameters each reads (--param KEY=VALUE):");
    for brdf in Brdf::ALL {
        let family = match brdf.family() {
            Family::Classic => "classic equation",
            Family::Physical => "BRDF",
            Family::Environment => "environment",
        };
        say!("\n{:<24} {} [{family}]", brdf.name(), brdf.summary());
        for param in brdf.params() {
            say!("    {:<12} {}", param.key(), param.meaning());
        }
    }
    say!(
        "\nShading modes (--shading): flat, gouraud, phong. Formulas: docs/models/, docs/lighting.md"
    );
}

/// `render --frames N [--shard K/M]`: an orbit to numbered files.
fn render_orbit(
    renderer: &mut Renderer,
    scene: &Scene,
    args: &RenderArgs,
    frames: u32,
    mut log: Option<ResourceLog>,
) -> Result<()> {
    let shard = args.shard.unwrap_or(Shard::ALL);
    let options = OrbitOptions {
        frames,
        shard,
        out: args.out.clone(),
        frames_in_flight: 3,
        encoders: EncoderPool::default_workers(),
        png_compression: args.png_compression.unwrap_or(PngCompression::SEQUENCE),
    };
    let series = log.as_mut().map(|log| log.series("render"));
    let stats = shadelab::sequence::render_orbit(renderer, scene, &options, series, |_| {});
    let stats = args
        .resources
        .finish(log, stats.map_err(anyhow::Error::from))?;
    let first = shadelab::sequence::frame_path(&args.out, shard.index, frames);
    say!(
        "wrote {} of {frames} frames ({}, every {} from frame {}) in {:.2} s: {:.1} frames/s end to end, on {}",
        stats.frames,
        first.display(),
        shard.count,
        shard.index,
        stats.elapsed.as_secs_f64(),
        stats.frames_per_second(),
        renderer.adapter().name
    );
    validation_verdict(&renderer.validation_log())
}
