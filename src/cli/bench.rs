//! `shadelab bench`: the command line of the benchmark (the measuring is in
//! `shadelab::bench`).

use std::path::PathBuf;

use anyhow::{Context as _, Result, bail};
use shadelab::bench::measure::Limits;
use shadelab::bench::report::{self, Report};
use shadelab::bench::scenes::{self, SceneInputs, SceneSpec};
use shadelab::bench::{self as bench, BenchOptions, Progress, Sweep};
use shadelab::{Renderer, RendererOptions, Scene};

use super::common::say;

/// Measure GPU paths offscreen, in vkmark's conventions. Examples:
///   shadelab bench                                     the default suite
///   shadelab bench -b shading:shading=gouraud -b shading:shading=phong:brdf=cook-torrance -s 1920x1080
///   shadelab bench --sweep triangles=1k..1M --sweep size=256..2048 --plot cost.svg
///   shadelab bench --scene assets/scenes/spheres.toml --scene my.toml:orbit=false
///   shadelab bench -b sphere-blinn:shading=phong -s 1920x1080 --frames-in-flight 2
///   shadelab bench --compare lavapipe.json nvidia.json
#[derive(Debug, clap::Args)]
#[command(verbatim_doc_comment)]
pub struct BenchArgs {
    /// A scene to run, NAME[:KEY=VALUE]... (repeatable); without any (and no --scene), the
    /// default suite. `--list-scenes` names them. Example: -b shading:shading=gouraud:brdf=phong
    #[arg(short = 'b', long = "benchmark", value_name = "SCENE")]
    benchmarks: Vec<SceneSpec>,

    /// A scene file to measure (repeatable; after the -b scenes), its camera stepping
    /// round the scene unless `:orbit=false`; `:frames=N` and `:duration=S` work too.
    /// It keeps its own image size and MSAA unless -s or --msaa is given. Example:
    /// --scene assets/scenes/spheres.toml:orbit=false
    #[arg(long = "scene", value_name = "FILE.toml[:KEY=VALUE]", value_parser = SceneSpec::scene_file)]
    scene_files: Vec<SceneSpec>,

    /// List the scenes and their options, and the default suite. Example: --list-scenes
    #[arg(short = 'L', long)]
    list_scenes: bool,

    /// Image size [default: 800x600; a --scene file: its own]. Example: -s 1920x1080
    #[arg(short, long, value_name = "WIDTHxHEIGHT", allow_hyphen_values = true, value_parser = super::common::parse_size)]
    size: Option<(u32, u32)>,

    /// Seconds each scene is measured (a scene's own `:duration=` wins). Example: --duration 5
    #[arg(
        long,
        value_name = "SECONDS",
        default_value_t = 2.0,
        allow_hyphen_values = true
    )]
    duration: f64,

    /// Measure this many frames per scene instead of a duration. Example: --frames 200
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..), allow_hyphen_values = true)]
    frames: Option<u32>,

    /// Frames drawn before anything is counted (at least one: the first frame uploads
    /// the scene; at most a million). Example: --warmup 10
    #[arg(long, value_name = "N", default_value_t = 5, value_parser = clap::value_parser!(u32).range(0..=1_000_000), allow_hyphen_values = true)]
    warmup: u32,

    /// Frames the GPU may have queued at once, 1 to 16. Example: --frames-in-flight 2
    #[arg(long, value_name = "N", default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=16), allow_hyphen_values = true)]
    frames_in_flight: u32,

    /// Samples per pixel [default: 1; a --scene file: its own]. Example: --msaa 4
    #[arg(long, value_name = "N", value_parser = clap::builder::PossibleValuesParser::new(["1", "2", "4", "8"]))]
    msaa: Option<String>,

    /// The mesh of the mesh scenes (shading, shadows, offscreen) instead of the bunny: an
    /// OBJ or glTF file, or a shape. Example: --mesh assets/models/crate.obj
    #[arg(long, value_name = "FILE|SHAPE")]
    mesh: Option<String>,

    /// Step a variable and fit a line to the cost (repeatable): triangles=FROM..TO
    /// (the vertex scene) or size=FROM..TO (the fragment scene, square images), with
    /// an optional :steps=N. Example: --sweep triangles=1k..1M
    #[arg(long = "sweep", value_name = "VARIABLE=FROM..TO")]
    sweeps: Vec<Sweep>,

    /// Check a few pixels of every scene against the CPU reference; a failed check
    /// fails the run. Example: --validate
    #[arg(long)]
    validate: bool,

    /// Measure the time to the first frame with a cold and a warm pipeline cache (the
    /// default suite always does). Example: --startup
    #[arg(long)]
    startup: bool,

    /// Do not measure each scene again with the floor pipeline (transform and normal
    /// only), which takes as long again. Example: --no-floor
    #[arg(long)]
    no_floor: bool,

    /// Draw every triangle of every mesh: no cluster outside the view or facing away is
    /// left out before the vertex shader, to measure what leaving them out saves.
    /// Example: --no-cluster-culling
    #[arg(long)]
    no_cluster_culling: bool,

    /// Read the lights and materials from their uniform blocks in every fragment
    /// instead of fixing their values in the pipelines as constants, to measure what
    /// fixing them saves. Example: --no-fixed-values
    #[arg(long)]
    no_fixed_values: bool,

    /// Copy every picture read back into a buffer after drawing it, as on a GPU, also
    /// on a device whose memory is the host's (lavapipe), where frames otherwise draw
    /// their pictures straight into the host-visible images they are read from; to
    /// measure what drawing there saves. Example: --no-draw-into-readback
    #[arg(long)]
    no_draw_into_readback: bool,

    /// Draw the shadow maps again in every frame, as a scene whose lights or meshes
    /// moved would have to, instead of drawing them once in the first frame and reading
    /// them in every frame after it; to measure what drawing them costs.
    /// Example: --no-shadow-map-reuse
    #[arg(long)]
    no_shadow_map_reuse: bool,

    /// Measure the scenes this many times over, 1 to 1000, every scene (and its floor)
    /// once in each round, in turn, so that the machine's drift falls on all alike; each
    /// scene is reported over all its rounds' frames, with the rounds' frame rates (min,
    /// median, max; `round_fps` in the JSON), and the offscreen end-to-end share is the
    /// median of the rounds'. Example: --repeat 5
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=1000), allow_hyphen_values = true)]
    repeat: u32,

    /// Write every figure as JSON (what --compare reads). Example: --json lavapipe.json
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,

    /// Write one CSV row per scene. Example: --csv results.csv
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,

    /// Draw frame times per scene, and the sweeps, as SVG. Example: --plot bench.svg
    #[arg(long, value_name = "FILE.svg", value_parser = super::common::svg_path)]
    plot: Option<PathBuf>,

    /// Print b's figures over a's for the scenes two JSON reports share, and measure
    /// nothing. Example: --compare before.json after.json
    #[arg(long, num_args = 2, value_names = ["A.json", "B.json"])]
    compare: Vec<PathBuf>,

    #[command(flatten)]
    timeout: super::common::TimeoutArg,

    // With --resource-log, each scene (its floor, each sweep point) is a series of its
    // own, its frames counted from its first warm-up frame.
    #[command(flatten)]
    resources: super::common::ResourceArgs,
}

pub fn bench(args: &BenchArgs, mut renderer_options: RendererOptions) -> Result<()> {
    if args.list_scenes {
        list_scenes();
        return Ok(());
    }
    if let [a, b] = args.compare.as_slice() {
        let read = |path: &PathBuf| -> Result<Report> {
            // A report is a text file like a scene: a FIFO, a device or a huge file is
            // refused before it is read.
            let bytes = shadelab::scene::input::read_file(
                path,
                shadelab::scene::input::MAX_SCENE_FILE_BYTES,
            )
            .with_context(|| format!("cannot read {}", path.display()))?;
            let text = String::from_utf8(bytes)
                .with_context(|| format!("{} is not UTF-8 text", path.display()))?;
            Report::from_json(&text)
                .map_err(anyhow::Error::msg)
                .with_context(|| {
                    format!("{} is not a shadelab bench --json report", path.display())
                })
        };
        say!("{}", report::compare(&read(a)?, &read(b)?));
        return Ok(());
    }
    let duration = super::common::seconds(args.duration, "--duration")?;
    let timeout = args.timeout.duration()?;
    super::common::check_outputs(&[
        ("--json", args.json.as_deref()),
        ("--csv", args.csv.as_deref()),
        ("--plot", args.plot.as_deref()),
        ("--resource-log", args.resources.resource_log.as_deref()),
    ])?;
    let mut log = args.resources.log()?;

    let mut base = Scene::default_scene()?;
    let mesh_name = match &args.mesh {
        Some(spec) => {
            base = base
                .with_mesh_file(spec)
                .with_context(|| format!("cannot load mesh `{spec}`"))?;
            spec.clone()
        }
        None => "the Stanford bunny (the default scene)".into(),
    };
    renderer_options.timeout = timeout;
    let mut renderer = Renderer::new(&renderer_options)?;
    super::common::warn_if_software(renderer.adapter());
    let scenes: Vec<SceneSpec> = args
        .benchmarks
        .iter()
        .chain(&args.scene_files)
        .cloned()
        .collect();
    let options = BenchOptions {
        startup: args.startup || scenes.is_empty(),
        scenes,
        inputs: SceneInputs {
            base,
            size: args.size.unwrap_or((800, 600)),
            msaa: args.msaa.as_deref().unwrap_or("1").parse()?,
            size_given: args.size.is_some(),
            msaa_given: args.msaa.is_some(),
        },
        mesh_name,
        limits: Limits {
            duration,
            frames: args.frames,
            // The first frame uploads the scene: it never counts.
            warmup: args.warmup.max(1),
            frames_in_flight: args.frames_in_flight as usize,
            cull_clusters: !args.no_cluster_culling,
            fixed_values: !args.no_fixed_values,
            draw_into_readback: !args.no_draw_into_readback,
            reuse_shadow_maps: !args.no_shadow_map_reuse,
        },
        sweeps: args.sweeps.clone(),
        validate: args.validate,
        floor: !args.no_floor,
        rounds: args.repeat,
    };

    let bar = super::common::progress_bar(0);
    let mut progress = |p: Progress<'_>| match p {
        Progress::Total(n) => bar.set_length(n),
        Progress::Step(what) => bar.set_message(what.to_owned()),
        Progress::Done => bar.inc(1),
    };
    let report = bench::run(
        &mut renderer,
        &renderer_options,
        &options,
        log.as_mut(),
        &mut progress,
    );
    bar.finish_and_clear();
    let report = args
        .resources
        .finish(log, report.map_err(anyhow::Error::from))?;

    say!("{}", report.table());
    if let Some(path) = &args.json {
        super::common::write_text(path, &report.to_json())?;
    }
    if let Some(path) = &args.csv {
        super::common::write_text(path, &report.to_csv())?;
    }
    if let Some(path) = &args.plot {
        shadelab::bench::plot::plot_svg(&report, path)?;
    }
    super::common::validation_verdict(&renderer.validation_log())?;
    let failed: Vec<&str> = report
        .scenes
        .iter()
        .filter(|s| s.validation.is_some_and(|v| !v.passed))
        .map(|s| s.id.as_str())
        .collect();
    if !failed.is_empty() {
        bail!(
            "{} scene(s) drew a wrong picture (--validate): {}; their figures are not to be trusted",
            failed.len(),
            failed.join(", ")
        );
    }
    Ok(())
}

fn list_scenes() {
    say!("Scenes (-b NAME[:KEY=VALUE]...), with their options and defaults:");
    for kind in scenes::SCENES {
        say!("\n{:<12} {}", kind.name, kind.summary);
        for o in kind.options.iter().chain(scenes::COMMON) {
            say!("    {:<11} {:<11} {}", o.key, o.default, o.meaning);
        }
    }
    say!(
        "\nEvery scene is also measured with the floor pipeline (transform and normal only; \
         --no-floor skips it)."
    );
    say!("\nThe default suite (shadelab bench with no -b and no --scene):");
    for spec in scenes::default_suite() {
        say!("    {spec}");
    }
}
