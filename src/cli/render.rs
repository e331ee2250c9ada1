//! `shadelab render`: one scene to a PNG or OpenEXR file, on the GPU or with the CPU
//! reference, or a camera orbit to numbered files (`--frames`).

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Result, bail};
use shadelab::image::PngCompression;
use shadelab::resources::ResourceLog;
use shadelab::scene::{Brdf, Family};
use shadelab::sequence::{EncoderPool, OrbitOptions, Shard};
use shadelab::{PixelFormat, Renderer, Scene};

use super::common::{
    self, Backend, GlobalArgs, RendererArgs, ResourceArgs, say, validation_verdict,
    warn_if_software,
};
use super::scene_args::{BrdfChoice, SceneArgs};

/// `shadelab render`'s flags (also a gallery figure's line).
#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    #[command(flatten)]
    pub(super) scene: SceneArgs,

    /// Output file; .png is 8-bit sRGB, .exr linear float. Example: --out bunny.exr
    #[arg(short, long, value_name = "FILE", default_value = "render.png")]
    pub(super) out: PathBuf,

    /// Render on the GPU through Vulkan, or with the CPU reference rasterizer, which
    /// needs no Vulkan at all. Example: --backend cpu
    #[arg(long, value_name = "BACKEND", value_enum, default_value_t = Backend::Vulkan)]
    pub(super) backend: Backend,

    #[command(flatten)]
    pub(super) renderer: RendererArgs,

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
    /// `--png-compression`, or what a single image gets without it.
    pub fn png_compression(&self) -> PngCompression {
        self.png_compression.unwrap_or_default()
    }
}

/// Renders what `args` ask for on the device `global` picks.
pub fn render(global: &GlobalArgs, args: &RenderArgs) -> Result<()> {
    if args.scene.brdf == Some(BrdfChoice::List) {
        list_brdfs();
        return Ok(());
    }
    // Refuse what cannot be written before spending time on the frame.
    common::check_outputs(&[
        ("--out", Some(&args.out)),
        ("--resource-log", args.resources.resource_log.as_deref()),
    ])?;
    let format = PixelFormat::for_path(&args.out)?;
    let options = args.renderer.options(global)?;
    let scene = args.scene.load_scene()?;

    if args.resources.resource_log.is_some() && args.frames.is_none() {
        bail!("--resource-log samples the frames of --frames N; give it with --frames");
    }
    if let (Some(log), Some(frames)) = (&args.resources.resource_log, args.frames)
        && let Some(frame) = frame_named(&args.out, log, frames)
    {
        bail!(
            "--resource-log {} is frame {frame} of the sequence --out {} names: one would \
             overwrite the other",
            log.display(),
            args.out.display()
        );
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

    let mut renderer = Renderer::new(&options)?;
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

/// The frame of the `frames`-long sequence named after `out` whose file `path` is, if
/// it is one.
fn frame_named(out: &Path, path: &Path, frames: u32) -> Option<u32> {
    let stem = path.file_stem()?.to_str()?;
    let digits = stem.rsplit_once('-')?.1;
    let frame: u32 = digits.parse().ok().filter(|&k| k < frames)?;
    let same = |a: &Path, b: &Path| std::path::absolute(a).ok() == std::path::absolute(b).ok();
    same(&shadelab::sequence::frame_path(out, frame, frames), path).then_some(frame)
}

/// `--brdf list`: every model, its family and its parameters.
pub(super) fn list_brdfs() {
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
    if stats.saved_by_renderer > 0 {
        say!(
            "{} of the frames were encoded on the rendering thread: the encoders, which use only idle CPU time, were behind",
            stats.saved_by_renderer
        );
    }
    validation_verdict(&renderer.validation_log())
}
