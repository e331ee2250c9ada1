//! The `shadelab` command line: a thin layer over the library. Each command is a module
//! of `cli/`; this file parses the flags, sets up the log and reports the error.

mod cli;

use std::io::Write as _;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// An explicit, headless Vulkan renderer for the lighting and shading models of the
/// rasterization lecture.
#[derive(Debug, Parser)]
#[command(name = "shadelab", version, after_help = EXAMPLES)]
struct Cli {
    #[command(flatten)]
    global: cli::common::GlobalArgs,

    #[command(subcommand)]
    command: Command,
}

const EXAMPLES: &str = "Examples:
  shadelab render                                   the default scene to render.png
  shadelab render --mesh assets/bunny.obj --out bunny.png --size 800x600
  shadelab render --scene assets/scenes/spheres.toml --out spheres.exr
  shadelab render --frames 120 --out orbit/frame.png   a camera orbit, frame-0000.png …
  shadelab bench                                    the benchmark's default suite
  shadelab view --brdf blinn-phong                  the scene in a window (h lists the keys)
  shadelab gallery --out gallery                    the lecture's figures and an index.html
  shadelab brdf                                     energy conservation and reciprocity of each model
  shadelab brdf --fit-blinn 8 --plot lobes.svg      Blinn-Phong's exponent for Phong's p = 8; lobes
  shadelab info                                     list the Vulkan devices";

#[derive(Debug, Subcommand)]
enum Command {
    /// List every Vulkan device and say which one would be picked.
    Info,
    /// Render a scene to a PNG (8-bit sRGB) or OpenEXR (linear float) file.
    Render(Box<cli::render::RenderArgs>),
    /// Measure GPU paths offscreen: frame rates and times, GPU time per pass, shader
    /// invocations, sweeps, startup; vkmark's scenes and options.
    Bench(Box<cli::bench::BenchArgs>),
    /// Open the scene in a window: an orbit camera, and keys that switch the model,
    /// the shading, the view, the wireframe and MSAA (`h` in the window lists them).
    #[cfg(feature = "window")]
    View(Box<cli::view::ViewArgs>),
    /// Render every figure of the lecture, with an index.html of pictures, captions
    /// and the command behind each.
    Gallery(Box<cli::gallery::GalleryArgs>),
    /// Check the BRDF properties of the lecture numerically for each model: energy
    /// conservation (directional albedo) and reciprocity, with the renderer's GLSL;
    /// fit Blinn-Phong's exponent to Phong's; plot lobes.
    Brdf(Box<cli::brdf::BrdfArgs>),
}

/// The most characters of a message line: what a user wrote is echoed up to this.
const ECHO: usize = 400;

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        // Help and version go to stdout as clap writes them.
        Err(e) if !e.use_stderr() => e.exit(),
        Err(e) => {
            let message = shadelab::text::cut_lines(&e.render().to_string(), ECHO);
            let _ = writeln!(std::io::stderr(), "{}", message.trim_end());
            return ExitCode::from(u8::try_from(e.exit_code()).unwrap_or(2));
        }
    };
    // Interrupted, the command leaves no half-written file behind (exit 128 + signal).
    let signals = shadelab::atomic::clean_up_on_signals();
    let level = match cli.global.verbose {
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
    if let Err(e) = signals {
        log::warn!("an interrupted run may leave temporary files behind: {e}");
    }
    let global = &cli.global;
    shadelab::memory::set_limit(global.max_memory);
    let result = match &cli.command {
        Command::Info => cli::info::info(&global.selector()),
        Command::Render(args) => cli::render::render(global, args),
        Command::Bench(args) => cli::bench::bench(args, global.renderer_options(false)),
        Command::Gallery(args) => cli::gallery::gallery(args, global.renderer_options(false)),
        #[cfg(feature = "window")]
        Command::View(args) => cli::view::view(global, args),
        Command::Brdf(args) => cli::brdf::brdf(args, &global.renderer_options(false)),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let message = shadelab::text::cut_lines(&format!("error: {e:#}"), ECHO);
            let _ = writeln!(std::io::stderr(), "{message}");
            ExitCode::FAILURE
        }
    }
}
