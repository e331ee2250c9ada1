//! The `shadelab` command line: a thin layer over the library.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::{Context as _, Result, bail};
use clap::builder::TypedValueParser as _;
use clap::{Parser, Subcommand};
use shadelab::render::image::PngCompression;
use shadelab::scene::shapes::SHAPE_NAMES;
use shadelab::scene::{
    ALL_BRDFS, Background, Brdf, ColorSpace, EnvironmentMap, Family, Filter, LightKind, Normals,
    ParamValue, Sampling, Shading, Texture, TextureBlend, TextureMap,
};
use shadelab::sequence::{EncoderPool, OrbitOptions, Shard};
use shadelab::vk::adapter::format_uuid;
use shadelab::{
    AdapterInfo, DeviceSelector, PixelFormat, Renderer, RendererOptions, Scene, Validation,
};
use std::sync::Arc;

/// An explicit, headless Vulkan renderer for the lighting and shading models of the
/// rasterization lecture.
#[derive(Debug, Parser)]
#[command(name = "shadelab", version, after_help = EXAMPLES)]
struct Cli {
    /// The Vulkan device to use, by index, part of its name or UUID as `shadelab info`
    /// lists them. Example: --device llvmpipe
    #[arg(
        long,
        global = true,
        env = "SHADELAB_DEVICE",
        value_name = "INDEX|NAME|UUID"
    )]
    device: Option<DeviceSelector>,

    /// Run under VK_LAYER_KHRONOS_validation, log what it reports and fail if it
    /// reports anything. Example: --validation
    #[arg(long, global = true, env = "SHADELAB_VALIDATION", value_parser = clap::builder::BoolishValueParser::new())]
    validation: bool,

    /// More log output: -v for info, -vv for debug. Example: -v
    #[arg(short, long, global = true, action = clap::ArgAction::Count)]
    verbose: u8,

    #[command(subcommand)]
    command: Command,
}

const EXAMPLES: &str = "Examples:
  shadelab render                                   the default scene to render.png
  shadelab render --mesh assets/bunny.obj --out bunny.png --size 800x600
  shadelab render --scene assets/scenes/spheres.toml --out spheres.exr
  shadelab render --frames 120 --out orbit/frame.png   a camera orbit, frame-0000.png …
  shadelab bench                                    the benchmark's default suite
  shadelab gallery --out gallery                    the lecture's figures and an index.html
  shadelab brdf                                     energy conservation and reciprocity of each model
  shadelab brdf --fit-blinn 8 --plot lobes.svg      Blinn-Phong's exponent for Phong's p = 8; lobes
  shadelab info                                     list the Vulkan devices";

#[derive(Debug, Subcommand)]
enum Command {
    /// List every Vulkan device and say which one would be picked.
    Info,
    /// Render a scene to a PNG (8-bit sRGB) or OpenEXR (linear float) file.
    Render(Box<RenderArgs>),
    /// Measure GPU paths offscreen: frame rates and times, GPU time per pass, shader
    /// invocations, sweeps, startup; vkmark's scenes and options.
    Bench(Box<cli::bench::BenchArgs>),
    /// Render every figure of the lecture, with an index.html of pictures, captions
    /// and the command behind each.
    Gallery(Box<cli::gallery::GalleryArgs>),
    /// Check the BRDF properties of the lecture numerically for each model: energy
    /// conservation (directional albedo) and reciprocity, with the renderer's GLSL;
    /// fit Blinn-Phong's exponent to Phong's; plot lobes.
    Brdf(Box<cli::brdf::BrdfArgs>),
}

#[derive(Debug, clap::Args)]
struct RenderArgs {
    /// Scene file (TOML; docs/scene-format.md); without one, the embedded default scene
    /// (the Stanford bunny). Example: --scene assets/scenes/spheres.toml
    #[arg(long, value_name = "FILE")]
    scene: Option<PathBuf>,

    /// Render this mesh instead of the scene's meshes: an OBJ file, or a shape (sphere,
    /// icosphere, plane, cube, torus, cylinder, with parameters as in
    /// sphere:stacks=16,slices=32). Example: --mesh cylinder:segments=12
    #[arg(long, value_name = "FILE|SHAPE")]
    mesh: Option<String>,

    /// Recompute the vertex normals of every mesh: smooth (averaged over the faces at
    /// each position), faces (one per face), crease=DEGREES (averaged, but split at
    /// edges sharper than that), or given (from the file or shape). Example: --normals crease=30
    #[arg(long, value_name = "MODE")]
    normals: Option<Normals>,

    /// Output file; .png is 8-bit sRGB, .exr linear float. Example: --out bunny.exr
    #[arg(short, long, value_name = "FILE", default_value = "render.png")]
    out: PathBuf,

    /// Image size, overriding the scene's. Example: --size 800x600
    #[arg(long, value_name = "WIDTHxHEIGHT", value_parser = parse_size)]
    size: Option<(u32, u32)>,

    /// Samples per pixel, capped at what the device supports (the default scene asks
    /// for 4). Example: --msaa 8
    #[arg(long, value_name = "N", value_parser = clap::builder::PossibleValuesParser::new(["1", "2", "4", "8"]))]
    msaa: Option<String>,

    /// Multiplies linear radiance before it is encoded. Example: --exposure 1.5
    #[arg(long, value_name = "E", allow_negative_numbers = true)]
    exposure: Option<f32>,

    /// Reflection model for every material, or `list` to list the models with their
    /// parameters. Example: --brdf cook-torrance
    #[arg(long, value_name = "NAME|list")]
    brdf: Option<String>,

    /// Set a material parameter on every material (repeatable): a number, or R,G,B.
    /// `--brdf list` names each model's. Example: --param roughness=0.3 --param base_color=0.9,0.6,0.2
    #[arg(long = "param", value_name = "KEY=VALUE", value_parser = parse_param)]
    params: Vec<(String, ParamValue)>,

    /// Where the model is evaluated, for every material: once per face (flat), per
    /// vertex (gouraud) or per fragment (phong). Example: --shading gouraud
    #[arg(long, value_name = "MODE", value_parser = clap::builder::PossibleValuesParser::new(["flat", "gouraud", "phong"]))]
    shading: Option<String>,

    /// Draw the triangles' edges over the picture. Example: --wireframe
    #[arg(long)]
    wireframe: bool,

    /// Make every directional and spot light cast shadows. Example: --shadows
    #[arg(long)]
    shadows: bool,

    /// An equirectangular image (EXR, HDR, PNG or JPEG) as the surroundings: the
    /// background, and what mirrors and glass show. Example: --environment assets/environments/sky.exr
    #[arg(long, value_name = "FILE")]
    environment: Option<PathBuf>,

    /// An image shown behind the objects, stretched over the frame. Example: --backdrop photo.jpg
    #[arg(long, value_name = "FILE")]
    backdrop: Option<PathBuf>,

    /// A colour texture (PNG or JPEG) on every material. Example: --texture assets/textures/checker.png
    #[arg(long, value_name = "FILE")]
    texture: Option<PathBuf>,

    /// How the texture joins the lit colour: modulate, replace, decal or albedo.
    /// Example: --blend decal
    #[arg(long, value_name = "MODE")]
    blend: Option<TextureBlend>,

    /// Texture filtering: nearest, linear or trilinear. Example: --texture-filter nearest
    #[arg(long, value_name = "FILTER")]
    texture_filter: Option<Filter>,

    /// Render one term of the lighting alone, or a view of the shader's inputs.
    /// Example: --component specular
    #[arg(long, value_name = "TERM", value_parser = clap::builder::PossibleValuesParser::new(
        ["all", "ambient", "diffuse", "specular", "normal", "depth", "uv"]))]
    component: Option<String>,

    /// Render on the GPU through Vulkan, or with the CPU reference rasterizer, which
    /// needs no Vulkan at all. Example: --backend cpu
    #[arg(long, value_name = "BACKEND", default_value = "vulkan",
        value_parser = clap::builder::PossibleValuesParser::new(["vulkan", "cpu"]))]
    backend: String,

    /// Keep compiled pipelines in memory only, not in the on-disk cache
    /// (~/.cache/shadelab). Example: --no-pipeline-cache
    #[arg(long)]
    no_pipeline_cache: bool,

    /// Seconds the GPU may take for the frame before it counts as hung. Example: --timeout 120
    #[arg(long, value_name = "SECONDS", default_value_t = 60.0)]
    timeout: f64,

    /// Render a camera orbit of N frames (one turn round the scene's target) to
    /// numbered files named after --out: frame.png gives frame-0000.png, frame-0001.png, …
    /// Example: --frames 120
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    frames: Option<u32>,

    /// With --frames, render only frames K, K+M, K+2M, … (0 <= K < M), so M jobs of a
    /// batch scheduler share one sequence. Example: --shard 0/4
    #[arg(long, value_name = "K/M", requires = "frames")]
    shard: Option<Shard>,

    /// How hard PNG output is compressed: fast, default or best. Lossless at every
    /// level; fast encodes a 1920x1080 frame in ~4 ms for files 1.3-1.8 times
    /// default's (~100 ms), best is a few per cent smaller than default for 2-3 times
    /// its time. Single images default to default; --frames sequences to fast, so
    /// encoding keeps up with the renderer (docs/png-output.md). Example: --png-compression best
    #[arg(long, value_name = "LEVEL", value_parser = clap::builder::PossibleValuesParser::new(["fast", "default", "best"])
        .try_map(|s| s.parse::<PngCompression>()))]
    png_compression: Option<PngCompression>,
}

fn parse_param(text: &str) -> Result<(String, ParamValue), String> {
    let (key, value) = text
        .split_once('=')
        .ok_or_else(|| format!("`{text}` is not KEY=VALUE, e.g. roughness=0.3"))?;
    Ok((key.trim().to_owned(), value.parse()?))
}

/// Prints a line to stdout. A closed pipe (`shadelab info | head`) is not an error
/// worth a panic: the rest of the output is dropped.
macro_rules! say {
    ($($arg:tt)*) => {{
        let line = format!($($arg)*);
        let _ = std::io::Write::write_all(&mut std::io::stdout().lock(), (line + "\n").as_bytes());
    }};
}

fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let bad = || format!("`{text}` is not WIDTHxHEIGHT, e.g. 800x600");
    let (w, h) = text.split_once(['x', 'X']).ok_or_else(bad)?;
    Ok((
        w.trim().parse().map_err(|_| bad())?,
        h.trim().parse().map_err(|_| bad())?,
    ))
}

mod cli {
    pub mod bench;
    pub mod brdf;
    pub mod gallery;
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let level = match cli.verbose {
        0 => "warn",
        1 => "info",
        _ => "debug",
    };
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or(level))
        .format(|out, record| {
            let level = match record.level() {
                log::Level::Error => "error",
                log::Level::Warn => "warning",
                log::Level::Info => "info",
                log::Level::Debug => "debug",
                log::Level::Trace => "trace",
            };
            writeln!(out, "{level}: {}", record.args())
        })
        .init();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let _ = writeln!(std::io::stderr(), "error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> Result<()> {
    let selector = cli.device.clone().unwrap_or_default();
    match cli.command {
        Command::Info => info(&selector),
        Command::Render(ref args) => render(&cli, args, selector),
        Command::Bench(ref args) => cli::bench::bench(args, renderer_options(&cli, selector, None)),
        Command::Gallery(ref args) => {
            cli::gallery::gallery(args, renderer_options(&cli, selector, None))
        }
        Command::Brdf(ref args) => cli::brdf::brdf(args, &renderer_options(&cli, selector, None)),
    }
}

/// The renderer the flags ask for; `--no-pipeline-cache` is `no_cache`.
fn renderer_options(cli: &Cli, device: DeviceSelector, no_cache: Option<bool>) -> RendererOptions {
    RendererOptions {
        device,
        validation: if cli.validation {
            Validation::Required
        } else {
            Validation::Off
        },
        pipeline_cache_dir: if no_cache == Some(true) {
            None
        } else {
            shadelab::render::default_cache_dir()
        },
        ..RendererOptions::default()
    }
}

fn info(selector: &DeviceSelector) -> Result<()> {
    let list = shadelab::list_devices(selector)?;
    let v = list.loader_version;
    say!(
        "Vulkan loader {}.{}.{}, {} device(s):",
        ash::vk::api_version_major(v),
        ash::vk::api_version_minor(v),
        ash::vk::api_version_patch(v),
        list.adapters.len()
    );
    for a in &list.adapters {
        let mark = if list.picked.as_ref().ok() == Some(&a.index) {
            "  <- picked"
        } else {
            ""
        };
        say!("[{}] {}{mark}", a.index, a.name);
        say!("    type:    {}", a.kind);
        say!("    driver:  {} ({})", a.driver_name, a.driver_info);
        say!("    API:     Vulkan {}", a.api_version_string());
        say!("    UUID:    {}", format_uuid(&a.uuid));
        say!("    PCI id:  {:04x}:{:04x}", a.vendor_id, a.device_id);
        if let Some(reason) = &a.unsuitable {
            say!("    cannot be used: {reason}");
        }
    }
    let picked = list.picked?;
    let adapter = &list.adapters[picked];
    say!("would use [{}] {}", adapter.index, adapter.name);
    warn_if_software(adapter);
    Ok(())
}

/// `value` seconds from the flag `flag`: positive and not absurdly large.
fn seconds(value: f64, flag: &str) -> Result<Duration> {
    Duration::try_from_secs_f64(value)
        .ok()
        .filter(|d| !d.is_zero())
        .ok_or_else(|| anyhow::anyhow!("{flag} must be a positive number of seconds"))
}

/// An error when the validation layer reported anything (with `--validation`).
/// A progress bar of `len` steps on the terminal only: piped or redirected output
/// stays clean.
fn progress_bar(len: u64) -> indicatif::ProgressBar {
    use std::io::IsTerminal as _;
    let bar = if std::io::stdout().is_terminal() {
        indicatif::ProgressBar::new(len)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}

/// Fails when the validation layer reported anything on the device `log` watches.
fn validation_verdict(log: &shadelab::vk::ValidationLog) -> Result<()> {
    let report = log.report();
    if !report.is_clean() {
        bail!(
            "the validation layer reported {} error(s) and {} warning(s)",
            report.errors,
            report.warnings
        );
    }
    Ok(())
}

fn warn_if_software(adapter: &AdapterInfo) {
    if adapter.is_software() {
        log::warn!(
            "{} is a software rasterizer running on the CPU: right for tests and offscreen \
             renders, not for GPU timings",
            adapter.name
        );
    }
}

/// The scene the flags describe: `--scene` (or the default scene) with every override
/// applied, checked.
fn load_scene(args: &RenderArgs) -> Result<Scene> {
    let mut scene = match &args.scene {
        Some(path) => Scene::load(path)?,
        None => Scene::default_scene()?,
    };
    if let Some(spec) = &args.mesh {
        scene = scene.with_mesh_file(spec).with_context(|| {
            format!(
                "cannot load mesh `{spec}` (an OBJ file, or one of the shapes {})",
                SHAPE_NAMES.join(", ")
            )
        })?;
    }
    if let Some(mode) = args.normals {
        for object in &mut scene.objects {
            Arc::make_mut(&mut object.mesh).recompute_normals(mode);
        }
    }
    if let Some((width, height)) = args.size {
        scene.image.width = width;
        scene.image.height = height;
    }
    if let Some(msaa) = &args.msaa {
        scene.image.msaa = msaa.parse()?;
    }
    if let Some(exposure) = args.exposure {
        scene.image.exposure = exposure;
    }
    if let Some(component) = &args.component {
        scene.image.component = component.parse().map_err(anyhow::Error::msg)?;
    }
    override_materials(&mut scene, args)?;
    override_surroundings(&mut scene, args)?;
    scene.check()?;
    Ok(scene)
}

fn render(cli: &Cli, args: &RenderArgs, selector: DeviceSelector) -> Result<()> {
    if args.brdf.as_deref() == Some("list") {
        list_brdfs();
        return Ok(());
    }
    // Refuse what cannot be written before spending time on the frame.
    let format = PixelFormat::for_path(&args.out)?;
    check_output_dir(&args.out)?;
    let timeout = seconds(args.timeout, "--timeout")?;
    let scene = load_scene(args)?;

    if args.backend == "cpu" {
        if args.frames.is_some() {
            bail!("--frames renders orbits on the GPU; use --backend vulkan");
        }
        let started = Instant::now();
        let image = shadelab::reference::render(&scene, format)?;
        let elapsed = started.elapsed();
        image.save_with(&args.out, args.png_compression.unwrap_or_default())?;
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
        ..renderer_options(cli, selector, Some(args.no_pipeline_cache))
    })?;
    warn_if_software(renderer.adapter());
    if let Some(frames) = args.frames {
        return render_orbit(&mut renderer, &scene, args, frames);
    }
    let started = Instant::now();
    let image = renderer.render(&scene, format)?;
    let elapsed = started.elapsed();
    image.save_with(&args.out, args.png_compression.unwrap_or_default())?;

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

/// Applies `--brdf`, `--shading` and `--param` to every material of the scene.
fn override_materials(scene: &mut Scene, args: &RenderArgs) -> Result<()> {
    let brdf: Option<Brdf> = args
        .brdf
        .as_deref()
        .map(str::parse)
        .transpose()
        .map_err(anyhow::Error::msg)?;
    let shading: Option<Shading> = args
        .shading
        .as_deref()
        .map(str::parse)
        .transpose()
        .map_err(anyhow::Error::msg)?;
    let texture = match &args.texture {
        Some(file) => Some(Arc::new(Texture::load(file, ColorSpace::Srgb)?)),
        None => None,
    };
    for material in &mut scene.materials {
        if let Some(brdf) = brdf {
            material.brdf = brdf;
        }
        if let Some(shading) = shading {
            material.shading = shading;
        }
        for (key, value) in &args.params {
            material.set(key, *value).map_err(anyhow::Error::msg)?;
        }
        if let Some(texture) = &texture {
            material.diffuse_map = Some(TextureMap {
                texture: Arc::clone(texture),
                sampling: Sampling::default(),
            });
        }
        if let Some(blend) = args.blend {
            material.blend = blend;
        }
        if let (Some(filter), Some(map)) = (args.texture_filter, material.diffuse_map.as_mut()) {
            map.sampling.filter = filter;
        }
    }
    Ok(())
}

/// Applies `--wireframe`, `--shadows`, `--environment` and `--backdrop`.
fn override_surroundings(scene: &mut Scene, args: &RenderArgs) -> Result<()> {
    scene.image.wireframe |= args.wireframe;
    if args.shadows {
        for light in scene.lights.iter_mut().flatten() {
            light.shadows |= !matches!(light.kind, LightKind::Point { .. });
        }
    }
    if let Some(file) = &args.environment {
        let texture = Arc::new(Texture::load(file, ColorSpace::Srgb)?);
        scene.image.background = Background::Map(EnvironmentMap::new(texture, 1.0));
    }
    if let Some(file) = &args.backdrop {
        scene.image.backdrop = Some(Arc::new(Texture::load(file, ColorSpace::Srgb)?));
    }
    Ok(())
}

/// `--brdf list`: every model, its family and its parameters.
fn list_brdfs() {
    say!("Reflection models (--brdf NAME), with the parameters each reads (--param KEY=VALUE):");
    for brdf in ALL_BRDFS {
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

fn check_output_dir(out: &Path) -> Result<()> {
    let dir = match out.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        bail!(
            "{}: the folder {} does not exist",
            out.display(),
            dir.display()
        );
    }
    Ok(())
}

/// `render --frames N [--shard K/M]`: an orbit to numbered files.
fn render_orbit(
    renderer: &mut Renderer,
    scene: &Scene,
    args: &RenderArgs,
    frames: u32,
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
    let stats = shadelab::sequence::render_orbit(renderer, scene, &options, |_| {})?;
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
