//! The benchmark's results: what was measured on which device, as a terminal table,
//! JSON (which `--compare` reads back) and CSV (one row per scene).

use std::collections::BTreeMap;
use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use super::stats::{LinearFit, Summary};
use super::validate::Validation;
use crate::csv::field as csv_field;

/// Everything one `shadelab bench` run measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// `shadelab` and its version.
    pub tool: String,
    /// The device measured.
    pub device: DeviceReport,
    /// How the run was set up.
    pub settings: Settings,
    /// Time to the first frame, cold and warm, when measured.
    pub startup: Option<StartupReport>,
    /// One entry per scene, in the order run.
    pub scenes: Vec<SceneReport>,
    /// The sweeps, when asked for.
    pub sweeps: Vec<SweepReport>,
    /// End-to-end offscreen throughput over render-only: `offscreen:output=png`
    /// frames per second over `offscreen:output=none`'s, when both ran.
    pub offscreen_efficiency: Option<f64>,
    /// vkmark's score: the mean of the scenes' frames per second, rounded.
    pub score: u64,
}

/// The device, as `shadelab info` names it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DeviceReport {
    /// Its name.
    pub name: String,
    /// Discrete, integrated, virtual or CPU.
    pub kind: String,
    /// The driver's name and version string.
    pub driver: String,
    /// The Vulkan version it supports.
    pub api_version: String,
    /// Its UUID.
    pub uuid: String,
}

/// How the scenes were run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// Image width and height (scenes with their own viewport say so).
    pub size: (u32, u32),
    /// Samples per pixel.
    pub msaa: u32,
    /// Frames the GPU could have queued at once.
    pub frames_in_flight: usize,
    /// Seconds each scene was measured, unless it counted frames.
    pub duration_s: f64,
    /// Frames each scene was measured for, when counting frames.
    pub frames: Option<u32>,
    /// Frames drawn before counting.
    pub warmup: u32,
    /// The mesh of the mesh scenes.
    pub mesh: String,
    /// Whether each scene was measured again with the floor pipeline (false in
    /// reports written before the floor was).
    #[serde(default)]
    pub floor: bool,
    /// Whether draws left out the clusters they could (`--no-cluster-culling` turns it
    /// off; true in reports written before the switch, whose builds culled or had no
    /// clusters).
    #[serde(default = "yes")]
    pub cull_clusters: bool,
    /// Whether pipelines fixed the lights' and materials' values (`--no-fixed-values`
    /// turns it off; true in reports written before the switch).
    #[serde(default = "yes")]
    pub fixed_values: bool,
    /// Whether pictures read back were to be drawn straight into host-visible images
    /// where the device's memory is the host's (`--no-draw-into-readback` turns it
    /// off; a GPU copies either way); absent from reports written before the switch.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub draw_into_readback: Option<bool>,
    /// Whether the shadow maps were drawn once and reused by every later frame
    /// (`--no-shadow-map-reuse` draws them in every frame); absent from reports written
    /// before the switch, whose frames each drew them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reuse_shadow_maps: Option<bool>,
}

/// The default of a setting that older reports do not name.
fn yes() -> bool {
    true
}

/// Time to the first frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StartupReport {
    /// Milliseconds with an empty pipeline cache.
    pub cold_ms: f64,
    /// Milliseconds with the cache the cold run left.
    pub warm_ms: f64,
    /// cold / warm.
    pub speedup: f64,
    /// Pipelines built.
    pub pipelines: usize,
    /// Pipelines the driver reported found in the cache on the warm run.
    pub warm_cache_hits: usize,
}

/// One measured scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneReport {
    /// The spec that names it, e.g. `shading:shading=phong:brdf=cook-torrance`.
    pub id: String,
    /// The scene's name.
    pub name: String,
    /// Its options as given.
    pub options: BTreeMap<String, String>,
    /// Image size.
    pub width: u32,
    /// Image size.
    pub height: u32,
    /// Samples per pixel the scene asked for (a scene file's own, unless --msaa was
    /// given); none in reports written before it was recorded, where it is the
    /// settings' `msaa`.
    #[serde(default)]
    pub msaa: Option<u32>,
    /// Triangles per frame.
    pub triangles: u64,
    /// Frames counted.
    pub frames: usize,
    /// Frames per second.
    pub fps: f64,
    /// Milliseconds between frames retiring, as the host saw them.
    pub frame_ms: Summary,
    /// GPU milliseconds per frame, all passes and each, where the device has timestamps.
    pub gpu_ms: Option<GpuTimes>,
    /// Host milliseconds per frame: recording, submission and copying out.
    pub host_ms: Summary,
    /// Median host time over median frame time.
    pub host_share: f64,
    /// Pipeline statistics of one frame's mesh draws, where the device has them.
    pub counts: Option<Counts>,
    /// The pixel check, when `--validate` ran.
    pub validation: Option<Validation>,
    /// The same frames drawn with the floor pipeline, unless `--no-floor` (and in
    /// reports written before the floor was measured).
    #[serde(default)]
    pub floor: Option<FloorReport>,
    /// With `--repeat`, each round's frames per second, in the order they ran (the
    /// figures above are over every round's frames); empty for a single round.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub round_fps: Vec<f64>,
}

/// A scene's frames drawn again, in the same run, with the floor pipeline: every mesh
/// transformed and its normal written, with the same raster state, and no background,
/// shadows or wireframe — the same camera views, limits, output and frames in flight.
/// The ratios are the lit scene's distance to what the driver can do.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FloorReport {
    /// Frames counted.
    pub frames: usize,
    /// Frames per second.
    pub fps: f64,
    /// Milliseconds between frames retiring, as the host saw them.
    pub frame_ms: Summary,
    /// GPU milliseconds of the main pass, where the device has timestamps.
    pub gpu_main_ms: Option<Summary>,
    /// The lit scene's median frame time over the floor's.
    pub frame_ratio: f64,
    /// The lit scene's median GPU main-pass time over the floor's, where both have
    /// timestamps.
    pub gpu_main_ratio: Option<f64>,
}

/// GPU milliseconds per frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GpuTimes {
    /// Every pass.
    pub total: Summary,
    /// The shadow maps.
    pub shadows: Summary,
    /// Background, meshes, wireframe and resolve.
    pub main: Summary,
    /// The copy into host-visible memory.
    pub readback: Summary,
}

/// Pipeline statistics of one frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Counts {
    /// Primitives read by the input assembler.
    pub input_primitives: u64,
    /// Vertex shader invocations.
    pub vertex_invocations: u64,
    /// Primitives that reached clipping.
    pub clipping_invocations: u64,
    /// Primitives that left clipping.
    pub clipping_primitives: u64,
    /// Fragment shader invocations.
    pub fragment_invocations: u64,
}

/// A sweep: one variable stepped, the cost measured at each step, and the line fitted.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepReport {
    /// `triangles` or `pixels`.
    pub variable: String,
    /// The scene each point ran.
    pub scene: String,
    /// (variable, median GPU ms of the main pass, median frame ms) per step.
    pub points: Vec<SweepPoint>,
    /// GPU main-pass milliseconds against the variable.
    pub gpu_fit: Option<LinearFit>,
    /// Frame milliseconds against the variable.
    pub frame_fit: Option<LinearFit>,
}

/// One step of a sweep.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SweepPoint {
    /// The variable's value.
    pub x: f64,
    /// Median GPU milliseconds of the main pass (none without timestamps).
    pub gpu_ms: Option<f64>,
    /// Median milliseconds between frames.
    pub frame_ms: f64,
}

impl Report {
    /// The report as a readable table.
    pub fn table(&self) -> String {
        let mut out = String::new();
        let d = &self.device;
        let _ = writeln!(
            out,
            "{} — {} ({}), Vulkan {}",
            d.name, d.kind, d.driver, d.api_version
        );
        let s = &self.settings;
        // The savings turned off, for a comparison run, say so.
        let without = [
            (
                !s.cull_clusters,
                ", every triangle drawn (--no-cluster-culling)",
            ),
            (
                !s.fixed_values,
                ", values read from uniform blocks (--no-fixed-values)",
            ),
            (
                s.draw_into_readback == Some(false),
                ", pictures copied back (--no-draw-into-readback)",
            ),
            (
                s.reuse_shadow_maps == Some(false),
                ", shadow maps drawn every frame (--no-shadow-map-reuse)",
            ),
        ];
        let without: String = without
            .iter()
            .filter(|(off, _)| *off)
            .map(|(_, what)| *what)
            .collect();
        let _ = writeln!(
            out,
            "{}x{}, {}x MSAA, {} frames in flight, mesh {}{without}\n",
            s.size.0, s.size.1, s.msaa, s.frames_in_flight, s.mesh
        );
        let id_width = id_width(&self.scenes);
        let _ = writeln!(
            out,
            "{:<id_width$} {:>8} {:>9} {:>9} {:>9} {:>9} {:>9} {:>7} {:>10} {:>7} {:>11} {:>11}  check",
            "scene",
            "fps",
            "frame ms",
            "p95 ms",
            "GPU ms",
            "main ms",
            "floor ms",
            "×floor",
            "GPU×floor",
            "host %",
            "VS invoc.",
            "FS invoc.",
        );
        for r in &self.scenes {
            let gpu = |f: fn(&GpuTimes) -> f64| {
                r.gpu_ms
                    .as_ref()
                    .map_or("-".into(), |g| format!("{:.3}", f(g)))
            };
            let count =
                |f: fn(&Counts) -> u64| r.counts.as_ref().map_or("-".into(), |c| f(c).to_string());
            let check = match r.validation {
                None => String::new(),
                Some(v) if v.passed => format!("ok ({} px, worst {})", v.pixels, v.worst),
                Some(v) => format!("FAILED ({} px, worst {})", v.pixels, v.worst),
            };
            let floor = r.floor.as_ref();
            let floor_ms = floor.map_or("-".into(), |f| format!("{:.3}", f.frame_ms.median));
            let floor_ratio = floor.map_or("-".into(), |f| format!("{:.2}", f.frame_ratio));
            let floor_gpu_ratio = floor
                .and_then(|f| f.gpu_main_ratio)
                .map_or("-".into(), |ratio| format!("{ratio:.2}"));
            let _ = writeln!(
                out,
                "{:<id_width$} {:>8.1} {:>9.3} {:>9.3} {:>9} {:>9} {:>9} {:>7} {:>10} {:>7.2} {:>11} {:>11}  {}",
                r.id,
                r.fps,
                r.frame_ms.median,
                r.frame_ms.p95,
                gpu(|g| g.total.median),
                gpu(|g| g.main.median),
                floor_ms,
                floor_ratio,
                floor_gpu_ratio,
                100.0 * r.host_share,
                count(|c| c.vertex_invocations),
                count(|c| c.fragment_invocations),
                check
            );
        }
        if let Some(rounds) = self.scenes.iter().map(|r| r.round_fps.len()).max()
            && rounds > 1
        {
            let _ = writeln!(
                out,
                "\n{rounds} rounds, every scene once in each, in turn; the figures above are over \
                 all the rounds' frames. Frames per second per round:"
            );
            let _ = writeln!(
                out,
                "{:<id_width$} {:>8} {:>8} {:>8} {:>8}",
                "scene", "min", "median", "max", "spread"
            );
            for r in &self.scenes {
                if let Some(fps) = Summary::of(&r.round_fps) {
                    let _ = writeln!(
                        out,
                        "{:<id_width$} {:>8.1} {:>8.1} {:>8.1} {:>7.0}%",
                        r.id,
                        fps.min,
                        fps.median,
                        fps.max,
                        100.0 * (fps.max - fps.min) / fps.median.max(f64::EPSILON)
                    );
                }
            }
        }
        if self.scenes.iter().any(|r| r.floor.is_some()) {
            let _ = writeln!(
                out,
                "\nfloor: the same frames with every mesh only transformed and its normal written \
                 (same raster state, no background, shadows or wireframe); ×floor is the \
                 median frame time over the floor's, GPU×floor the same for the main pass"
            );
        }
        for r in &self.scenes {
            let msaa = r.msaa.unwrap_or(s.msaa);
            if r.name == super::scenes::SCENE_FILE
                && (msaa, (r.width, r.height)) != (s.msaa, s.size)
            {
                let _ = writeln!(
                    out,
                    "{}: the file's {}x{} with {msaa}x MSAA",
                    r.id, r.width, r.height
                );
            }
        }
        if let Some(st) = &self.startup {
            let _ = writeln!(
                out,
                "\nstartup: first frame {:.0} ms with an empty pipeline cache, {:.0} ms with a warm one ({:.2}x; {} of {} pipelines found in the cache)",
                st.cold_ms, st.warm_ms, st.speedup, st.warm_cache_hits, st.pipelines
            );
        }
        for sweep in &self.sweeps {
            let _ = writeln!(out, "\nsweep of {} ({}):", sweep.variable, sweep.scene);
            for p in &sweep.points {
                let gpu = p.gpu_ms.map_or("-".into(), |g| format!("{g:.3}"));
                let _ = writeln!(
                    out,
                    "  {:>12.0}  GPU {gpu:>9} ms  frame {:>9.3} ms",
                    p.x, p.frame_ms
                );
            }
            if let Some(fit) = sweep.gpu_fit {
                let _ = writeln!(
                    out,
                    "  GPU ms = {:.4} + {:.4e} × {}  (R² = {:.4})",
                    fit.intercept, fit.slope, sweep.variable, fit.r_squared
                );
            }
        }
        if let Some(ratio) = self.offscreen_efficiency {
            let _ = writeln!(
                out,
                "\noffscreen: end to end (rendered, read back, PNG files written) at {:.1}% of the render-only frame rate",
                100.0 * ratio
            );
        }
        let _ = writeln!(out, "\nscore: {}", self.score);
        out
    }

    /// The report as JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a report always serializes")
    }

    /// A report written by [`Report::to_json`].
    pub fn from_json(text: &str) -> Result<Report, String> {
        serde_json::from_str(text).map_err(|e| e.to_string())
    }

    /// One CSV row per scene, with a header; every figure in milliseconds.
    pub fn to_csv(&self) -> String {
        let mut out = String::from(
            "device,driver,api_version,scene,options,width,height,triangles,frames,fps,\
             frame_ms_median,frame_ms_p95,frame_ms_min,frame_ms_max,\
             gpu_ms_median,gpu_ms_p95,gpu_ms_min,gpu_ms_max,\
             gpu_shadows_ms_median,gpu_main_ms_median,gpu_readback_ms_median,\
             host_ms_median,host_ms_p95,host_share,\
             input_primitives,vertex_invocations,clipping_invocations,clipping_primitives,\
             fragment_invocations,validated_pixels,validation_worst,validation_passed,\
             msaa,floor_fps,floor_frame_ms_median,floor_gpu_main_ms_median,\
             floor_frame_ratio,floor_gpu_main_ratio,rounds,round_fps_min,round_fps_median,\
             round_fps_max\n",
        );
        let d = &self.device;
        for r in &self.scenes {
            let options = r
                .options
                .iter()
                .map(|(k, v)| format!("{k}={v}"))
                .collect::<Vec<_>>()
                .join(":");
            let mut row = vec![
                csv_field(&d.name),
                csv_field(&d.driver),
                csv_field(&d.api_version),
                csv_field(&r.name),
                csv_field(&options),
                r.width.to_string(),
                r.height.to_string(),
                r.triangles.to_string(),
                r.frames.to_string(),
                format!("{:.3}", r.fps),
            ];
            let f = &r.frame_ms;
            row.extend([f.median, f.p95, f.min, f.max].map(|v| format!("{v:.4}")));
            match &r.gpu_ms {
                Some(g) => {
                    let t = &g.total;
                    row.extend(
                        [
                            t.median,
                            t.p95,
                            t.min,
                            t.max,
                            g.shadows.median,
                            g.main.median,
                            g.readback.median,
                        ]
                        .map(|v| format!("{v:.4}")),
                    );
                }
                None => row.extend(std::iter::repeat_n(String::new(), 7)),
            }
            row.extend([
                format!("{:.4}", r.host_ms.median),
                format!("{:.4}", r.host_ms.p95),
                format!("{:.4}", r.host_share),
            ]);
            match &r.counts {
                Some(c) => row.extend(
                    [
                        c.input_primitives,
                        c.vertex_invocations,
                        c.clipping_invocations,
                        c.clipping_primitives,
                        c.fragment_invocations,
                    ]
                    .map(|v| v.to_string()),
                ),
                None => row.extend(std::iter::repeat_n(String::new(), 5)),
            }
            match &r.validation {
                Some(v) => row.extend([
                    v.pixels.to_string(),
                    v.worst.to_string(),
                    v.passed.to_string(),
                ]),
                None => row.extend(std::iter::repeat_n(String::new(), 3)),
            }
            row.push(r.msaa.unwrap_or(self.settings.msaa).to_string());
            let optional = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:.4}"));
            match &r.floor {
                Some(f) => row.extend([
                    format!("{:.3}", f.fps),
                    format!("{:.4}", f.frame_ms.median),
                    optional(f.gpu_main_ms.map(|g| g.median)),
                    format!("{:.4}", f.frame_ratio),
                    optional(f.gpu_main_ratio),
                ]),
                None => row.extend(std::iter::repeat_n(String::new(), 5)),
            }
            row.push(r.round_fps.len().max(1).to_string());
            match Summary::of(&r.round_fps) {
                Some(s) => row.extend([s.min, s.median, s.max].map(|v| format!("{v:.3}"))),
                None => row.extend(std::iter::repeat_n(String::new(), 3)),
            }
            out.push_str(&row.join(","));
            out.push('\n');
        }
        out
    }
}

/// The width of a table's scene column: the longest id, at least "scene".
fn id_width(scenes: &[SceneReport]) -> usize {
    scenes.iter().map(|r| r.id.len()).max().unwrap_or(0).max(5)
}

/// `--compare`: the scenes two reports share, with b's figures over a's.
pub fn compare(a: &Report, b: &Report) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "a: {} ({})", a.device.name, a.device.driver);
    let _ = writeln!(out, "b: {} ({})\n", b.device.name, b.device.driver);
    let id_width = id_width(&a.scenes);
    let _ = writeln!(
        out,
        "{:<id_width$} {:>10} {:>10} {:>9} {:>12} {:>12} {:>9} {:>9}",
        "scene", "fps a", "fps b", "b/a fps", "frame b/a", "GPU b/a", "×floor a", "×floor b"
    );
    let mut shared = 0;
    for ra in &a.scenes {
        let Some(rb) = b.scenes.iter().find(|r| r.id == ra.id) else {
            continue;
        };
        shared += 1;
        let gpu = match (&ra.gpu_ms, &rb.gpu_ms) {
            (Some(ga), Some(gb)) if ga.total.median > 0.0 => {
                format!("{:.3}", gb.total.median / ga.total.median)
            }
            _ => "-".into(),
        };
        let floor_ratio = |r: &SceneReport| {
            r.floor
                .as_ref()
                .map_or("-".into(), |f| format!("{:.2}", f.frame_ratio))
        };
        let _ = writeln!(
            out,
            "{:<id_width$} {:>10.1} {:>10.1} {:>9.3} {:>12.3} {:>12} {:>9} {:>9}",
            ra.id,
            ra.fps,
            rb.fps,
            rb.fps / ra.fps.max(f64::EPSILON),
            rb.frame_ms.median / ra.frame_ms.median.max(f64::EPSILON),
            gpu,
            floor_ratio(ra),
            floor_ratio(rb)
        );
    }
    let only = |x: &Report, y: &Report| {
        x.scenes
            .iter()
            .filter(|r| !y.scenes.iter().any(|s| s.id == r.id))
            .count()
    };
    let _ = writeln!(
        out,
        "\n{shared} scenes in both; {} only in a, {} only in b",
        only(a, b),
        only(b, a)
    );
    let _ = writeln!(
        out,
        "score: a {}, b {} (b/a {:.3})",
        a.score,
        b.score,
        b.score as f64 / (a.score as f64).max(1.0)
    );
    out
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    pub(crate) fn sample_report(fps: f64) -> Report {
        let summary = Summary::of(&[1000.0 / fps]).unwrap();
        Report {
            tool: "shadelab 0".into(),
            device: DeviceReport {
                name: "llvmpipe, the \"CPU\"".into(),
                kind: "cpu".into(),
                driver: "llvmpipe".into(),
                api_version: "1.3".into(),
                uuid: "00".into(),
            },
            settings: Settings {
                size: (64, 48),
                msaa: 1,
                frames_in_flight: 2,
                duration_s: 1.0,
                frames: None,
                warmup: 3,
                mesh: "bunny".into(),
                floor: true,
                cull_clusters: false,
                fixed_values: true,
                draw_into_readback: Some(true),
                reuse_shadow_maps: Some(true),
            },
            startup: None,
            scenes: vec![SceneReport {
                id: "fragment:layers=2".into(),
                name: "fragment".into(),
                options: BTreeMap::from([("layers".into(), "2".into())]),
                width: 64,
                height: 48,
                msaa: Some(1),
                triangles: 16,
                frames: 10,
                fps,
                frame_ms: summary,
                gpu_ms: Some(GpuTimes {
                    total: summary,
                    shadows: summary,
                    main: summary,
                    readback: summary,
                }),
                host_ms: summary,
                host_share: 0.01,
                counts: None,
                validation: Some(Validation {
                    pixels: 60,
                    worst: 1,
                    passed: true,
                }),
                floor: Some(FloorReport {
                    frames: 10,
                    fps: 4.0 * fps,
                    frame_ms: Summary::of(&[250.0 / fps]).unwrap(),
                    gpu_main_ms: Some(Summary::of(&[125.0 / fps]).unwrap()),
                    frame_ratio: 4.0,
                    gpu_main_ratio: Some(8.0),
                }),
                round_fps: vec![0.9 * fps, fps, 1.2 * fps],
            }],
            sweeps: Vec::new(),
            offscreen_efficiency: None,
            score: fps.round() as u64,
        }
    }

    #[test]
    fn json_round_trips_and_csv_quotes() {
        let report = sample_report(50.0);
        assert_eq!(Report::from_json(&report.to_json()).unwrap(), report);
        let csv = report.to_csv();
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 2);
        assert!(lines[1].starts_with(
            "\"llvmpipe, the \"\"CPU\"\"\",llvmpipe,1.3,fragment,layers=2,64,48,16,10,50.000,"
        ));
        // As many fields in the row as in the header (the quoted comma is one field).
        let header_fields = lines[0].split(',').count();
        let row_fields = lines[1]
            .replace("\"llvmpipe, the \"\"CPU\"\"\"", "x")
            .split(',')
            .count();
        assert_eq!(header_fields, row_fields);
    }

    #[test]
    fn the_floor_and_the_rounds_show_in_the_table_and_the_csv() {
        let report = sample_report(50.0);
        let table = report.table();
        assert!(table.contains("×floor") && table.contains("floor: the same frames"));
        let row = table
            .lines()
            .find(|l| l.starts_with("fragment:layers=2"))
            .unwrap();
        // Floor frame time 5 ms, ×4.00 the frame, ×8.00 the main pass.
        assert!(
            row.contains(" 5.000 ") && row.contains(" 4.00 ") && row.contains(" 8.00 "),
            "{row}"
        );
        let csv = report.to_csv();
        let (header, row) = csv.split_once('\n').unwrap();
        let column = |name: &str| {
            let i = header.split(',').position(|h| h == name).unwrap();
            row.trim_end()
                .replace("\"llvmpipe, the \"\"CPU\"\"\"", "x")
                .split(',')
                .nth(i)
                .unwrap()
                .to_owned()
        };
        assert_eq!(column("floor_frame_ratio"), "4.0000");
        assert_eq!(column("floor_gpu_main_ratio"), "8.0000");
        assert_eq!(column("floor_fps"), "200.000");
        assert_eq!(column("msaa"), "1");
        // Three rounds of 45, 50 and 60 frames/s: their table and columns.
        assert_eq!(column("rounds"), "3");
        assert_eq!(
            ["round_fps_min", "round_fps_median", "round_fps_max"].map(column),
            ["45.000", "50.000", "60.000"]
        );
        let rounds = table
            .lines()
            .find(|l| l.starts_with("fragment:layers=2") && l.ends_with('%'))
            .unwrap();
        assert!(
            rounds.contains("45.0") && rounds.ends_with(" 30%"),
            "{rounds}"
        );
        // Without the floor and the rounds, the columns stay, empty (one round), and
        // the table explains neither.
        let mut without = report.clone();
        without.scenes[0].floor = None;
        without.scenes[0].round_fps.clear();
        assert!(without.to_csv().trim_end().ends_with("1,,,,,,1,,,"));
        let table = without.table();
        assert!(!table.contains("floor: the same frames") && !table.contains("rounds"));
    }

    /// Reports written before the floor and the per-scene MSAA were recorded still
    /// load, for `--compare`: the checked-in lavapipe runs, and the sample without them.
    #[test]
    fn older_reports_still_load() {
        let mut json: serde_json::Value =
            serde_json::from_str(&sample_report(50.0).to_json()).unwrap();
        json["settings"].as_object_mut().unwrap().remove("floor");
        for field in ["floor", "msaa"] {
            json["scenes"][0].as_object_mut().unwrap().remove(field);
        }
        let old = Report::from_json(&json.to_string()).unwrap();
        assert_eq!(
            (old.scenes[0].floor, old.scenes[0].msaa, old.settings.floor),
            (None, None, false)
        );
        let suite = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/docs/benchmarks/lavapipe-suite.json"
        ))
        .unwrap();
        let suite = Report::from_json(&suite).unwrap();
        assert!(!suite.scenes.is_empty() && suite.scenes.iter().all(|s| s.floor.is_none()));
    }

    #[test]
    fn compare_divides_b_by_a() {
        let text = compare(&sample_report(50.0), &sample_report(100.0));
        assert!(text.contains("2.000"), "{text}");
        assert!(text.contains("0.500"), "{text}");
        assert!(text.contains("1 scenes in both"), "{text}");
    }
}
