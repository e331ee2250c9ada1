//! The `shadelab` command line: a thin layer over the library.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::{Context as _, Result, bail};
use clap::{Parser, Subcommand};
use shadelab::scene::shapes::SHAPE_NAMES;
use shadelab::vk::adapter::format_uuid;
use shadelab::{
    AdapterInfo, DeviceSelector, PixelFormat, Renderer, RendererOptions, Scene, Validation,
};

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
  shadelab info                                     list the Vulkan devices";

#[derive(Debug, Subcommand)]
enum Command {
    /// List every Vulkan device and say which one would be picked.
    Info,
    /// Render a scene to a PNG (8-bit sRGB) or OpenEXR (linear float) file.
    Render(RenderArgs),
}

#[derive(Debug, clap::Args)]
struct RenderArgs {
    /// Scene file (TOML; docs/scene-format.md); without one, the embedded default scene
    /// (the Stanford bunny). Example: --scene assets/scenes/spheres.toml
    #[arg(long, value_name = "FILE")]
    scene: Option<PathBuf>,

    /// Render this mesh instead of the scene's meshes: an OBJ file, or a shape
    /// (sphere[:stacks=N,slices=N]). Example: --mesh assets/bunny.obj
    #[arg(long, value_name = "FILE|SHAPE")]
    mesh: Option<String>,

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

    /// Seconds the GPU may take for the frame before it counts as hung. Example: --timeout 120
    #[arg(long, value_name = "SECONDS", default_value_t = 60.0)]
    timeout: f64,
}

fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let bad = || format!("`{text}` is not WIDTHxHEIGHT, e.g. 800x600");
    let (w, h) = text.split_once(['x', 'X']).ok_or_else(bad)?;
    Ok((
        w.trim().parse().map_err(|_| bad())?,
        h.trim().parse().map_err(|_| bad())?,
    ))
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
            use std::io::Write as _;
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
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> Result<()> {
    let selector = cli.device.clone().unwrap_or_default();
    match cli.command {
        Command::Info => info(&selector),
        Command::Render(ref args) => render(&cli, args, selector),
    }
}

fn info(selector: &DeviceSelector) -> Result<()> {
    let list = shadelab::list_devices(selector)?;
    let v = list.loader_version;
    println!(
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
        println!("[{}] {}{mark}", a.index, a.name);
        println!("    type:    {}", a.kind);
        println!("    driver:  {} ({})", a.driver_name, a.driver_info);
        println!("    API:     Vulkan {}", a.api_version_string());
        println!("    UUID:    {}", format_uuid(&a.uuid));
        println!("    PCI id:  {:04x}:{:04x}", a.vendor_id, a.device_id);
        if let Some(reason) = &a.unsuitable {
            println!("    cannot be used: {reason}");
        }
    }
    let picked = list.picked?;
    let adapter = &list.adapters[picked];
    println!("would use [{}] {}", adapter.index, adapter.name);
    warn_if_software(adapter);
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

fn render(cli: &Cli, args: &RenderArgs, selector: DeviceSelector) -> Result<()> {
    // Refuse what cannot be written before spending time on the frame.
    let format = PixelFormat::for_path(&args.out)?;
    check_output_dir(&args.out)?;
    if !(args.timeout.is_finite() && args.timeout > 0.0) {
        bail!("--timeout must be a positive number of seconds");
    }

    let mut scene = match &args.scene {
        Some(path) => Scene::load(path)?,
        None => Scene::default_scene()?,
    };
    if let Some(spec) = &args.mesh {
        let mesh = shadelab::scene::load_mesh(spec).with_context(|| {
            format!(
                "cannot load mesh `{spec}` (an OBJ file, or one of the shapes {})",
                SHAPE_NAMES.join(", ")
            )
        })?;
        scene = scene.with_mesh(spec.clone(), mesh);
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
    scene.check()?;

    let mut renderer = Renderer::new(&RendererOptions {
        device: selector,
        validation: if cli.validation {
            Validation::Required
        } else {
            Validation::Off
        },
        timeout: Duration::from_secs_f64(args.timeout),
        ..RendererOptions::default()
    })?;
    warn_if_software(renderer.adapter());
    let started = Instant::now();
    let image = renderer.render(&scene, format)?;
    let elapsed = started.elapsed();
    image.save(&args.out)?;

    let report = renderer.validation_log().report();
    println!(
        "wrote {} ({}x{}, {}x MSAA, on {}) in {:.2} s",
        args.out.display(),
        image.width(),
        image.height(),
        renderer.effective_msaa(scene.image.msaa, format),
        renderer.adapter().name,
        elapsed.as_secs_f64()
    );
    if !report.is_clean() {
        bail!(
            "the validation layer reported {} error(s) and {} warning(s)",
            report.errors,
            report.warnings
        );
    }
    Ok(())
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
