//! `shadelab bench`: GPU paths measured offscreen, in vkmark's conventions — scenes
//! with options (`-b shading:shading=gouraud:brdf=cook-torrance`), per-scene frames
//! per second and frame times, and a final score — and more: GPU time per pass from
//! timestamp queries, shader invocation counts from pipeline statistics, host time per
//! frame, sweeps over triangles and pixels with a fitted line, the time to the first
//! frame with a cold and a warm pipeline cache, and a pixel check against the CPU
//! reference; and each scene again with the floor pipeline (every mesh transformed and
//! its normal written, nothing else), for the distance to what the driver can do.
//!
//! [`run`] measures; [`report::Report`] holds the results and writes them as a table,
//! JSON and CSV; [`plot::plot_svg`] draws them.

pub mod measure;
pub mod plot;
pub mod report;
pub mod scenes;
pub mod stats;
pub mod validate;

use std::time::Duration;

use crate::error::{Error, Result};
use crate::render::PassTimes;
use crate::resources::ResourceLog;
use crate::{Renderer, RendererOptions};
use measure::{Limits, Pipelines, SceneRun};
use report::{
    Counts, DeviceReport, FloorReport, GpuTimes, Report, SceneReport, Settings, StartupReport,
    SweepPoint, SweepReport,
};
use scenes::{SceneInputs, SceneSpec};
use stats::{LinearFit, Summary};

/// What a benchmark run measures and how.
#[derive(Debug, Clone)]
pub struct BenchOptions {
    /// The scenes, in order; empty for [`scenes::default_suite`].
    pub scenes: Vec<SceneSpec>,
    /// What the scenes are built from.
    pub inputs: SceneInputs,
    /// A name for the mesh, for the report.
    pub mesh_name: String,
    /// How long each scene is measured.
    pub limits: Limits,
    /// Sweeps to run after the scenes.
    pub sweeps: Vec<Sweep>,
    /// Whether to check each scene against the CPU reference.
    pub validate: bool,
    /// Whether to measure the time to the first frame, cold and warm.
    pub startup: bool,
    /// Whether to measure each scene's frames again with the floor pipeline.
    pub floor: bool,
    /// Rounds: the scenes are measured this many times over, in turn (at least once).
    pub rounds: u32,
}

/// A variable stepped over a range.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// What is stepped.
    pub variable: SweepVariable,
    /// Its first value.
    pub from: u64,
    /// Its last value.
    pub to: u64,
    /// Values, spaced evenly on a log scale from `from` to `to`.
    pub steps: u32,
}

/// What a sweep steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SweepVariable {
    /// The triangles of the `vertex` scene's sphere (in its own small viewport).
    Triangles,
    /// The width and height of the square image of the `fragment` scene; the cost is
    /// plotted against pixels.
    Size,
}

impl std::str::FromStr for Sweep {
    type Err = Error;

    /// `triangles=1k..1M` or `size=256..4096`, optionally `:steps=N`.
    fn from_str(text: &str) -> Result<Self> {
        let bad = |why: &str| {
            Error::InvalidSetting(format!(
                "`{text}`: {why}; write triangles=1k..1M or size=256..4096, optionally :steps=N"
            ))
        };
        let (range, steps) = match text.split_once(":steps=") {
            Some((range, steps)) => (
                range,
                steps
                    .parse::<u32>()
                    .ok()
                    .filter(|s| (2..=64).contains(s))
                    .ok_or_else(|| bad("steps is a whole number from 2 to 64"))?,
            ),
            None => (text, 0),
        };
        let (name, span) = range.split_once('=').ok_or_else(|| bad("no `=`"))?;
        let variable = match name.trim() {
            "triangles" => SweepVariable::Triangles,
            "size" => SweepVariable::Size,
            _ => return Err(bad("the variable is triangles or size")),
        };
        let (from, to) = span.split_once("..").ok_or_else(|| bad("no `..`"))?;
        let parse = |v: &str| scenes::parse_count(v).map_err(|e| bad(&e));
        let (from, to) = (parse(from)?, parse(to)?);
        if from >= to {
            return Err(bad("the range must grow"));
        }
        // Every point is checked here, before anything is measured, not when the
        // sweep reaches it after the scenes.
        match variable {
            SweepVariable::Size if to > 16384 => return Err(bad("sizes go up to 16384")),
            SweepVariable::Triangles => {
                for end in [from, to] {
                    scenes::check_vertex_triangles(end).map_err(|e| bad(&e))?;
                }
            }
            SweepVariable::Size => {}
        }
        let steps = if steps > 0 {
            steps
        } else {
            // About two points per decade of triangles, one per doubling of size.
            match variable {
                SweepVariable::Triangles => {
                    (2.0 * (to as f64 / from as f64).log10()).ceil() as u32 + 1
                }
                SweepVariable::Size => (to as f64 / from as f64).log2().ceil() as u32 + 1,
            }
            .clamp(2, 64)
        };
        Ok(Sweep {
            variable,
            from,
            to,
            steps,
        })
    }
}

impl Sweep {
    /// The values stepped through, log-spaced, first and last exact.
    pub fn values(&self) -> Vec<u64> {
        let ratio = self.to as f64 / self.from as f64;
        let mut values: Vec<u64> = (0..self.steps)
            .map(|i| {
                let t = f64::from(i) / f64::from(self.steps - 1);
                (self.from as f64 * ratio.powf(t)).round() as u64
            })
            .collect();
        values.dedup();
        values
    }
}

/// What [`run`] is doing, for a progress display.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Progress<'a> {
    /// How many steps the run has in all.
    Total(u64),
    /// A step begins.
    Step(&'a str),
    /// A step has ended.
    Done,
}

/// Measures every scene and sweep `options` names on `renderer`'s device; with
/// `resources`, each scene, its floor and each sweep point is sampled as a series of
/// its own, named as the progress names it.
pub fn run(
    renderer: &mut Renderer,
    renderer_options: &RendererOptions,
    options: &BenchOptions,
    mut resources: Option<&mut ResourceLog>,
    progress: &mut dyn FnMut(Progress<'_>),
) -> Result<Report> {
    let specs = if options.scenes.is_empty() {
        scenes::default_suite()
    } else {
        options.scenes.clone()
    };
    let sweep_steps: u64 = options.sweeps.iter().map(|s| s.values().len() as u64).sum();
    let steps_per_scene = 1 + u64::from(options.floor);
    let rounds = options.rounds.max(1);
    progress(Progress::Total(
        u64::from(rounds) * specs.len() as u64 * steps_per_scene
            + sweep_steps
            + u64::from(options.startup),
    ));

    // Scene files are read before anything is measured, so that a missing or broken
    // one fails the run at once rather than after the scenes before it.
    let mut scene_files: Vec<Option<scenes::BuiltScene>> = specs
        .iter()
        .map(|spec| {
            spec.file
                .is_some()
                .then(|| scenes::build(spec, &options.inputs))
                .transpose()
        })
        .collect::<Result<_>>()?;

    // So is the largest frame of each size sweep, which the machine's memory may not
    // hold (a size sweep's scene is cheap to build; a triangle sweep's range was checked
    // when it was read).
    for sweep in &options.sweeps {
        if let (SweepVariable::Size, Some(&largest)) = (sweep.variable, sweep.values().last()) {
            let (spec, inputs) = sweep_point(options, sweep, largest)?;
            let built = scenes::build(&spec, &inputs)?;
            renderer.check_frame(&built.scene, measure::FORMAT)?;
        }
    }

    // Round after round, every scene (and its floor) once in each, so that a drift of
    // the machine's speed falls on every scene alike; each scene's rounds are joined.
    let mut measured: Vec<Option<Measured>> = specs.iter().map(|_| None).collect();
    for round in 1..=rounds {
        for ((spec, prebuilt), joined) in specs.iter().zip(&mut scene_files).zip(&mut measured) {
            let id = spec.to_string();
            let label = |what: &str| match rounds {
                1 => format!("{id}{what}"),
                _ => format!("{id}{what} (round {round}/{rounds})"),
            };
            progress(Progress::Step(&label("")));
            let built = match prebuilt.take() {
                Some(built) => built,
                None => scenes::build(spec, &options.inputs)?,
            };
            let limits = scene_limits(spec, options.limits)?;
            let series = resources.as_deref_mut().map(|log| log.series(label("")));
            let run = measure::run_scene(renderer, &built, limits, Pipelines::Lit, series)?;
            progress(Progress::Done);
            let floor = if options.floor {
                let floor_label = label(" (floor)");
                progress(Progress::Step(&floor_label));
                let series = resources.as_deref_mut().map(|log| log.series(floor_label));
                let floor = measure::run_scene(renderer, &built, limits, Pipelines::Floor, series)?;
                progress(Progress::Done);
                Some(floor)
            } else {
                None
            };
            match joined {
                Some(m) => m.join(run, floor),
                None => {
                    // The pixels are the same in every round: checked in the first.
                    let validation = if options.validate {
                        Some(validate::validate(renderer, &built.scene)?)
                    } else {
                        None
                    };
                    *joined = Some(Measured::new(
                        built.scene.image.clone(),
                        run,
                        floor,
                        validation,
                    ));
                }
            }
            // A scene file was read before the first round: kept for the next, not read
            // again (the built-in scenes are built again, one at a time, as before).
            if spec.file.is_some() && round < rounds {
                *prebuilt = Some(built);
            }
        }
    }
    let reports: Vec<SceneReport> = specs
        .iter()
        .zip(measured)
        .filter_map(|(spec, m)| m.map(|m| m.report(spec, rounds)))
        .collect();

    let mut sweeps = Vec::new();
    for sweep in &options.sweeps {
        sweeps.push(run_sweep(
            renderer,
            options,
            sweep,
            resources.as_deref_mut(),
            progress,
        )?);
    }

    let startup = if options.startup {
        progress(Progress::Step("startup"));
        // The mesh scene as it is, at the benchmark's size.
        let scene = scenes::build(&"offscreen".parse()?, &options.inputs)?.scene;
        let s = measure::startup(renderer_options, &scene)?;
        progress(Progress::Done);
        Some(StartupReport {
            cold_ms: ms(s.cold),
            warm_ms: ms(s.warm),
            speedup: s.cold.as_secs_f64() / s.warm.as_secs_f64().max(f64::EPSILON),
            pipelines: s.pipelines,
            warm_cache_hits: s.warm_cache_hits,
        })
    } else {
        None
    };

    let adapter = renderer.adapter();
    let score = if reports.is_empty() {
        0
    } else {
        (reports.iter().map(|r| r.fps).sum::<f64>() / reports.len() as f64).round() as u64
    };
    Ok(Report {
        tool: format!("shadelab {}", env!("CARGO_PKG_VERSION")),
        device: DeviceReport {
            name: adapter.name.clone(),
            kind: adapter.kind.to_string(),
            driver: format!("{} ({})", adapter.driver_name, adapter.driver_info),
            api_version: adapter.api_version_string(),
            uuid: crate::vk::adapter::format_uuid(&adapter.uuid),
        },
        settings: Settings {
            size: options.inputs.size,
            msaa: options.inputs.msaa,
            frames_in_flight: options.limits.frames_in_flight,
            duration_s: options.limits.duration.as_secs_f64(),
            frames: options.limits.frames,
            warmup: options.limits.warmup,
            mesh: options.mesh_name.clone(),
            floor: options.floor,
            cull_clusters: options.limits.cull_clusters,
            fixed_values: options.limits.fixed_values,
            draw_into_readback: Some(options.limits.draw_into_readback),
            reuse_shadow_maps: Some(options.limits.reuse_shadow_maps),
        },
        startup,
        offscreen_efficiency: offscreen_efficiency(&reports),
        scenes: reports,
        sweeps,
        score,
    })
}

/// One scene's measurements, its rounds joined.
struct Measured {
    image: crate::scene::ImageSettings,
    run: SceneRun,
    floor: Option<SceneRun>,
    validation: Option<validate::Validation>,
    /// Frames per second of each round.
    round_fps: Vec<f64>,
}

impl Measured {
    fn new(
        image: crate::scene::ImageSettings,
        run: SceneRun,
        floor: Option<SceneRun>,
        validation: Option<validate::Validation>,
    ) -> Self {
        Measured {
            image,
            round_fps: vec![run.fps()],
            run,
            floor,
            validation,
        }
    }

    /// Adds a later round: its frames to the figures, its frame rate to the rounds'.
    fn join(&mut self, run: SceneRun, floor: Option<SceneRun>) {
        self.round_fps.push(run.fps());
        self.run.join(run);
        if let (Some(joined), Some(floor)) = (&mut self.floor, floor) {
            joined.join(floor);
        }
    }

    fn report(self, spec: &SceneSpec, rounds: u32) -> SceneReport {
        let mut report = scene_report(spec, &self.image, &self.run, self.validation);
        report.floor = self.floor.map(|floor| floor_report(&report, &floor));
        if rounds > 1 {
            report.round_fps = self.round_fps;
        }
        report
    }
}

/// `offscreen:output=png` frames per second over `offscreen:output=none`'s; over
/// several rounds, the median of each round's ratio.
fn offscreen_efficiency(reports: &[SceneReport]) -> Option<f64> {
    let scene = |output: &str| {
        reports.iter().find(|r| {
            r.name == "offscreen" && r.options.get("output").map(String::as_str) == Some(output)
        })
    };
    let (png, none) = (scene("png")?, scene("none")?);
    let ratios: Vec<f64> = png
        .round_fps
        .iter()
        .zip(&none.round_fps)
        .map(|(p, n)| p / n.max(f64::EPSILON))
        .collect();
    match Summary::of(&ratios) {
        Some(rounds) => Some(rounds.median),
        None => Some(png.fps / none.fps.max(f64::EPSILON)),
    }
}

/// The run's limits with the scene's own `duration` or `frames`, which win.
fn scene_limits(spec: &SceneSpec, run: Limits) -> Result<Limits> {
    let (duration, frames) = (spec.duration()?, spec.frames()?);
    Ok(Limits {
        duration: duration.unwrap_or(run.duration),
        frames: match (duration, frames) {
            (_, Some(n)) => Some(n),
            (Some(_), None) => None,
            (None, None) => run.frames,
        },
        ..run
    })
}

/// The scene and inputs of `sweep`'s point at `value`.
fn sweep_point(
    options: &BenchOptions,
    sweep: &Sweep,
    value: u64,
) -> Result<(SceneSpec, SceneInputs)> {
    Ok(match sweep.variable {
        SweepVariable::Triangles => (
            format!("vertex:triangles={value}").parse()?,
            options.inputs.clone(),
        ),
        SweepVariable::Size => {
            let inputs = SceneInputs {
                size: (value as u32, value as u32),
                ..options.inputs.clone()
            };
            ("fragment".parse()?, inputs)
        }
    })
}

fn run_sweep(
    renderer: &mut Renderer,
    options: &BenchOptions,
    sweep: &Sweep,
    mut resources: Option<&mut ResourceLog>,
    progress: &mut dyn FnMut(Progress<'_>),
) -> Result<SweepReport> {
    let mut points = Vec::new();
    let mut scene_name = String::new();
    for value in sweep.values() {
        let (spec, inputs) = sweep_point(options, sweep, value)?;
        let label = format!("sweep {spec} at {}x{}", inputs.size.0, inputs.size.1);
        progress(Progress::Step(&label));
        scene_name = spec.name.clone();
        let built = scenes::build(&spec, &inputs)?;
        let series = resources.as_deref_mut().map(|log| log.series(&label));
        let run = measure::run_scene(renderer, &built, options.limits, Pipelines::Lit, series)?;
        let x = match sweep.variable {
            SweepVariable::Triangles => run.triangles as f64,
            SweepVariable::Size => f64::from(built.scene.image.width * built.scene.image.height),
        };
        let gpu: Vec<f64> = run
            .samples
            .iter()
            .filter_map(|s| s.gpu.map(|g| ms(g.main)))
            .collect();
        let frame: Vec<f64> = run.samples.iter().map(|s| ms(s.interval)).collect();
        points.push(SweepPoint {
            x,
            gpu_ms: Summary::of(&gpu).map(|s| s.median),
            frame_ms: Summary::of(&frame).map_or(0.0, |s| s.median),
        });
        progress(Progress::Done);
    }
    let fit = |y: fn(&SweepPoint) -> Option<f64>| {
        let xy: Vec<(f64, f64)> = points
            .iter()
            .filter_map(|p| y(p).map(|y| (p.x, y)))
            .collect();
        LinearFit::of(&xy)
    };
    Ok(SweepReport {
        variable: match sweep.variable {
            SweepVariable::Triangles => "triangles".into(),
            SweepVariable::Size => "pixels".into(),
        },
        scene: scene_name,
        gpu_fit: fit(|p| p.gpu_ms),
        frame_fit: fit(|p| Some(p.frame_ms)),
        points,
    })
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1000.0
}

fn scene_report(
    spec: &SceneSpec,
    image: &crate::scene::ImageSettings,
    run: &SceneRun,
    validation: Option<validate::Validation>,
) -> SceneReport {
    let summary = |values: Vec<f64>| Summary::of(&values);
    let frame_ms = summary(run.samples.iter().map(|s| ms(s.interval)).collect())
        .expect("a run has at least one frame");
    let host_ms = summary(run.samples.iter().map(|s| ms(s.host)).collect())
        .expect("a run has at least one frame");
    let gpu_of = |pass: fn(&PassTimes) -> Duration| {
        summary(
            run.samples
                .iter()
                .filter_map(|s| s.gpu.as_ref().map(|g| ms(pass(g))))
                .collect(),
        )
    };
    let gpu_ms = match (
        gpu_of(PassTimes::total),
        gpu_of(|g| g.shadows),
        gpu_of(|g| g.main),
        gpu_of(|g| g.readback),
    ) {
        (Some(total), Some(shadows), Some(main), Some(readback)) => Some(GpuTimes {
            total,
            shadows,
            main,
            readback,
        }),
        _ => None,
    };
    let mut options: std::collections::BTreeMap<String, String> =
        spec.options.iter().cloned().collect();
    if let Some(file) = &spec.file {
        options.insert("file".into(), file.display().to_string());
    }
    SceneReport {
        id: spec.to_string(),
        name: spec.name.clone(),
        options,
        width: image.width,
        height: image.height,
        msaa: Some(image.msaa),
        triangles: run.triangles,
        frames: run.samples.len(),
        fps: run.fps(),
        host_share: host_ms.median / frame_ms.median.max(f64::EPSILON),
        frame_ms,
        gpu_ms,
        host_ms,
        counts: run.counts.map(|c| Counts {
            input_primitives: c.input_primitives,
            vertex_invocations: c.vertex_invocations,
            clipping_invocations: c.clipping_invocations,
            clipping_primitives: c.clipping_primitives,
            fragment_invocations: c.fragment_invocations,
        }),
        validation,
        floor: None,
        round_fps: Vec::new(),
    }
}

/// The floor run of a scene, and `lit`'s distance to it.
fn floor_report(lit: &SceneReport, floor: &SceneRun) -> FloorReport {
    let frame_ms = Summary::of(
        &floor
            .samples
            .iter()
            .map(|s| ms(s.interval))
            .collect::<Vec<_>>(),
    )
    .expect("a run has at least one frame");
    let gpu_main: Vec<f64> = floor
        .samples
        .iter()
        .filter_map(|s| s.gpu.map(|g| ms(g.main)))
        .collect();
    let gpu_main_ms = Summary::of(&gpu_main);
    FloorReport {
        frames: floor.samples.len(),
        fps: floor.fps(),
        frame_ratio: lit.frame_ms.median / frame_ms.median.max(f64::EPSILON),
        // A main pass too short for the clock's resolution gives no ratio.
        gpu_main_ratio: match (&lit.gpu_ms, &gpu_main_ms) {
            (Some(lit), Some(floor)) if floor.median > 0.0 => Some(lit.main.median / floor.median),
            _ => None,
        },
        frame_ms,
        gpu_main_ms,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scenes_own_limits_win() {
        let run = Limits {
            duration: Duration::from_secs(2),
            frames: Some(50),
            warmup: 1,
            frames_in_flight: 3,
            cull_clusters: true,
            fixed_values: true,
            draw_into_readback: true,
            reuse_shadow_maps: true,
        };
        let limits = |spec: &str| scene_limits(&spec.parse().unwrap(), run).unwrap();
        assert_eq!(limits("fragment"), run);
        let timed = limits("fragment:duration=0.5");
        assert_eq!(
            (timed.duration, timed.frames),
            (Duration::from_millis(500), None)
        );
        assert_eq!(limits("fragment:frames=7").frames, Some(7));
        assert!(scene_limits(&"fragment:duration=-1".parse().unwrap(), run).is_err());
        assert!(scene_limits(&"fragment:duration=1e300".parse().unwrap(), run).is_err());
    }

    #[test]
    fn sweeps_parse_and_step_on_a_log_scale() {
        let s: Sweep = "triangles=1k..1M".parse().unwrap();
        assert_eq!(s.variable, SweepVariable::Triangles);
        assert_eq!(
            s.values(),
            [1000, 3162, 10000, 31623, 100000, 316228, 1000000]
        );
        let s: Sweep = "size=256..4096".parse().unwrap();
        assert_eq!(s.values(), [256, 512, 1024, 2048, 4096]);
        let s: Sweep = "size=100..400:steps=3".parse().unwrap();
        assert_eq!(s.values(), [100, 200, 400]);
        for bad in [
            "pixels=1..2",
            "size=400..100",
            "size=1..2:steps=1",
            "triangles",
            "size=1..99999",
        ] {
            assert!(bad.parse::<Sweep>().is_err(), "{bad}");
        }
        // Triangle counts the vertex scene cannot draw are refused when the flag is
        // read, naming the range, not when the sweep reaches them.
        for (bad, count) in [
            ("triangles=1..1k", "not 1"),
            ("triangles=1k..1e9", "not 1000000000"),
        ] {
            let why = bad.parse::<Sweep>().unwrap_err().to_string();
            assert!(
                why.contains("16 to 67108864 triangles") && why.contains(count),
                "{why}"
            );
        }
        assert!("triangles=16..67108864".parse::<Sweep>().is_ok());
    }
}
