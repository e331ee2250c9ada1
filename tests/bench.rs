//! `shadelab bench` and `shadelab render --frames` end to end, on small scenes: what
//! they print and write, that the figures are consistent with each other and with the
//! geometry, and how they refuse bad input; the floor, scene files, and the peer's
//! workload `sphere-blinn`.

mod common;

use common::cli::{assert_refused, files_in, repo, scratch, shadelab, stderr, stdout};
use glam::Vec3;
use shadelab::bench::report::Report;
use shadelab::bench::scenes::{self, SceneInputs};
use shadelab::scene::{Background, LightKind};
use shadelab::{PixelFormat, Scene};

/// Runs `shadelab bench` with `args` at a small size and a few frames per scene; the
/// report it wrote as JSON.
fn bench(dir: &std::path::Path, args: &[&str]) -> Report {
    let mut all = vec![
        "bench", "-s", "64x48", "--frames", "4", "--warmup", "1", "--json", "out.json",
    ];
    all.extend_from_slice(args);
    let output = shadelab(dir, &all);
    assert!(output.status.success(), "{all:?}:\n{}", stderr(&output));
    // The table, and no progress bar: the output is not a terminal.
    let (out, err) = (stdout(&output), stderr(&output));
    assert!(out.contains("score: "), "{out}");
    assert!(!out.contains('\r') && !err.contains('\r'), "{out}{err}");
    let text = std::fs::read_to_string(dir.join("out.json")).unwrap();
    Report::from_json(&text).unwrap()
}

/// The field under `name` in each row of a bench CSV, every row checked to have as
/// many fields as the header.
fn csv_column(csv: &str, name: &str) -> Vec<String> {
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let column = header.iter().position(|h| *h == name).expect("a column");
    csv.lines()
        .skip(1)
        .map(|row| {
            // lavapipe's name holds a comma, so the CSV quotes it: one field.
            let row = match row.strip_prefix('"').and_then(|r| r.split_once("\",")) {
                Some((_, rest)) => format!("device,{rest}"),
                None => row.to_owned(),
            };
            let fields: Vec<&str> = row.split(',').collect();
            assert_eq!(fields.len(), header.len(), "{row}");
            fields[column].to_owned()
        })
        .collect()
}

#[test]
fn a_bench_run_measures_each_scene_and_writes_every_format() {
    let dir = scratch("bench-formats");
    let report = bench(
        &dir,
        &[
            "-b",
            "shading:shading=gouraud:brdf=cook-torrance",
            "-b",
            "fragment:layers=2",
            "-b",
            "offscreen:output=none",
            "-b",
            "offscreen:output=png",
            "--csv",
            "out.csv",
            "--plot",
            "out.svg",
            "--validate",
        ],
    );
    let ids: Vec<&str> = report.scenes.iter().map(|s| s.id.as_str()).collect();
    assert_eq!(
        ids,
        [
            "shading:shading=gouraud:brdf=cook-torrance",
            "fragment:layers=2",
            "offscreen:output=none",
            "offscreen:output=png"
        ]
    );
    for scene in &report.scenes {
        assert_eq!(scene.frames, 4, "{}", scene.id);
        assert!(scene.fps > 0.0 && scene.frame_ms.median > 0.0, "{scene:?}");
        let f = &scene.frame_ms;
        assert!(
            f.min <= f.median && f.median <= f.p95 && f.p95 <= f.max,
            "{f:?}"
        );
        let v = scene.validation.expect("--validate checks every scene");
        assert!(v.passed && v.pixels >= 8, "{}: {v:?}", scene.id);
        // lavapipe has timestamps and pipeline statistics.
        let gpu = scene.gpu_ms.expect("timestamps");
        assert!(gpu.main.median > 0.0 && gpu.total.median >= gpu.main.median);
        assert!(scene.counts.is_some());
    }
    // Two full-screen layers drawn back to front: every pixel is shaded twice (helper
    // invocations along the triangles' edges may add a little).
    let fragment = &report.scenes[1];
    let shaded = fragment.counts.unwrap().fragment_invocations;
    assert!((2 * 64 * 48..=3 * 64 * 48).contains(&shaded), "{shaded}");
    assert_eq!(fragment.triangles, 2 * 8);
    // Render only: no copy. PNG output: the copy shows in the GPU times.
    assert_eq!(report.scenes[2].gpu_ms.unwrap().readback.max, 0.0);
    assert!(report.scenes[3].gpu_ms.unwrap().readback.median > 0.0);
    assert!(report.offscreen_efficiency.is_some_and(|r| r > 0.0));
    let mean_fps = report.scenes.iter().map(|s| s.fps).sum::<f64>() / 4.0;
    assert_eq!(report.score, mean_fps.round() as u64);

    // Every scene measured again with the floor pipeline, with the same limits.
    assert!(report.settings.floor);
    for scene in &report.scenes {
        let floor = scene
            .floor
            .expect("the floor is measured unless --no-floor");
        assert_eq!(floor.frames, 4, "{}", scene.id);
        assert!(floor.fps > 0.0 && floor.frame_ms.median > 0.0, "{floor:?}");
        let ratio = floor.frame_ratio;
        assert!(ratio.is_finite() && ratio > 0.0, "{}: {floor:?}", scene.id);
        let expected = scene.frame_ms.median / floor.frame_ms.median;
        assert!((ratio - expected).abs() <= 1e-9 * expected, "{floor:?}");
        let gpu_ratio = floor.gpu_main_ratio.expect("lavapipe has timestamps");
        assert!(gpu_ratio.is_finite() && gpu_ratio > 0.0, "{floor:?}");
    }

    let csv = std::fs::read_to_string(dir.join("out.csv")).unwrap();
    assert_eq!(
        csv.lines().count(),
        5,
        "a header and a row per scene:\n{csv}"
    );
    assert!(
        csv.lines()
            .nth(2)
            .unwrap()
            .contains(",fragment,layers=2,64,48,16,4,")
    );
    for row in csv_column(&csv, "floor_frame_ratio") {
        let ratio: f64 = row.parse().unwrap();
        assert!(ratio > 0.0, "{row}");
    }
    let svg = std::fs::read_to_string(dir.join("out.svg")).unwrap();
    assert!(svg.contains("fragment:layers=2") && svg.starts_with("<svg"));
    assert!(
        svg.contains("(floor "),
        "the floor's frame time beside each bar"
    );
    // The PNG scene's files were written to a scratch folder and removed.
    assert_eq!(files_in(&dir), ["out.csv", "out.json", "out.svg"]);
}

#[test]
fn repeated_rounds_join_each_scenes_frames_and_report_every_round() {
    let dir = scratch("bench-repeat");
    // A scene file too: read once, before the first round, and kept for the others.
    let spheres = repo().join("assets/scenes/spheres.toml");
    let args = [
        "-b",
        "fragment",
        "-b",
        "offscreen:output=none",
        "-b",
        "offscreen:output=png",
        "--scene",
        spheres.to_str().unwrap(),
        "--repeat",
        "3",
        "--csv",
        "out.csv",
    ];
    let mut all = vec![
        "bench", "-s", "64x48", "--frames", "4", "--warmup", "1", "--json", "out.json",
    ];
    all.extend_from_slice(&args);
    let output = shadelab(&dir, &all);
    assert!(output.status.success(), "{}", stderr(&output));
    let report =
        Report::from_json(&std::fs::read_to_string(dir.join("out.json")).unwrap()).unwrap();
    // One report per scene, over its three rounds' frames (and its floor's).
    assert_eq!(report.scenes.len(), 4);
    for scene in &report.scenes {
        assert_eq!(scene.frames, 12, "{}", scene.id);
        assert_eq!(scene.round_fps.len(), 3, "{}", scene.id);
        assert!(scene.round_fps.iter().all(|&fps| fps > 0.0), "{scene:?}");
        assert_eq!(scene.floor.map(|f| f.frames), Some(12), "{}", scene.id);
        // Over all the frames: between the slowest round's rate and the fastest's.
        let (min, max) = scene
            .round_fps
            .iter()
            .fold((f64::MAX, 0.0f64), |(lo, hi), &f| (lo.min(f), hi.max(f)));
        assert!(
            min * 0.999 <= scene.fps && scene.fps <= max * 1.001,
            "{scene:?}"
        );
    }
    // The end-to-end share: the median of the rounds' png over none.
    let [none, png] = [&report.scenes[1], &report.scenes[2]];
    let mut ratios: Vec<f64> = png
        .round_fps
        .iter()
        .zip(&none.round_fps)
        .map(|(p, n)| p / n)
        .collect();
    ratios.sort_by(f64::total_cmp);
    // The same quotient, here of the rates as the JSON gives them back: equal but for
    // the last bit of a float.
    let efficiency = report.offscreen_efficiency.unwrap();
    assert!(
        (efficiency - ratios[1]).abs() <= 1e-12 * ratios[1],
        "{efficiency} against {}",
        ratios[1]
    );
    let out = stdout(&output);
    assert!(
        out.contains("3 rounds, every scene once in each, in turn"),
        "{out}"
    );
    let csv = std::fs::read_to_string(dir.join("out.csv")).unwrap();
    assert_eq!(csv_column(&csv, "rounds"), ["3", "3", "3", "3"]);
    // A single round keeps the JSON as before: no per-round figures.
    let single = bench(&dir, &["-b", "fragment", "--no-floor"]);
    assert!(single.scenes[0].round_fps.is_empty());
}

#[test]
fn any_mesh_can_be_benched() {
    let dir = scratch("bench-mesh");
    let report = bench(
        &dir,
        &["-b", "shading:shading=flat", "--mesh", "cube", "--no-floor"],
    );
    let scene = &report.scenes[0];
    assert_eq!(scene.triangles, 12);
    assert_eq!(report.settings.mesh, "cube");
    // --no-floor: no floor measured, none reported.
    assert!(!report.settings.floor && scene.floor.is_none());
    // Flat shading draws the faceted cube: three vertices of its own per triangle.
    assert_eq!(scene.counts.unwrap().vertex_invocations, 36);
}

#[test]
fn sweeps_fit_a_line_and_compare_divides_two_runs() {
    let dir = scratch("bench-sweep");
    let report = bench(
        &dir,
        &[
            "-b",
            "vertex:triangles=2k",
            "--sweep",
            "triangles=1k..16k:steps=3",
            "--sweep",
            "size=32..128:steps=3",
        ],
    );
    assert_eq!(report.sweeps.len(), 2);
    let triangles = &report.sweeps[0];
    assert_eq!(triangles.variable, "triangles");
    let xs: Vec<f64> = triangles.points.iter().map(|p| p.x).collect();
    assert_eq!(xs.len(), 3);
    assert!(xs.windows(2).all(|w| w[1] > w[0]), "{xs:?}");
    assert!(triangles.gpu_fit.is_some() && triangles.frame_fit.is_some());
    let pixels = &report.sweeps[1];
    assert_eq!(
        pixels.points.iter().map(|p| p.x).collect::<Vec<_>>(),
        [32.0 * 32.0, 64.0 * 64.0, 128.0 * 128.0]
    );
    // More pixels cost more (16× from the first point to the last).
    let gpu: Vec<f64> = pixels.points.iter().map(|p| p.gpu_ms.unwrap()).collect();
    assert!(gpu[2] > gpu[0], "{gpu:?}");

    std::fs::copy(dir.join("out.json"), dir.join("a.json")).unwrap();
    let output = shadelab(&dir, &["bench", "--compare", "a.json", "out.json"]);
    assert!(output.status.success(), "{}", stderr(&output));
    let text = stdout(&output);
    assert!(
        text.contains("vertex:triangles=2k") && text.contains("1.000"),
        "{text}"
    );
    assert!(text.contains("1 scenes in both"), "{text}");
}

#[test]
fn the_scenes_are_listed_and_bad_specs_refused() {
    let dir = scratch("bench-list");
    let output = shadelab(&dir, &["bench", "--list-scenes"]);
    assert!(output.status.success());
    let text = stdout(&output);
    for name in [
        "shading",
        "vertex",
        "fragment",
        "texture",
        "shadows",
        "offscreen",
        "scene",
        "sphere-blinn",
    ] {
        assert!(text.contains(&format!("\n{name} ")), "{name} in:\n{text}");
    }
    // The peer's workload and scene files are not in the default suite.
    let suite = &text[text.find("The default suite").unwrap()..];
    assert!(
        !suite.contains("sphere-blinn") && !suite.contains("scene:"),
        "{suite}"
    );
    assert!(text.contains("shading:shading=gouraud:brdf=cook-torrance"));
    // Malformed specs are usage errors, refused before anything runs (clap's exit
    // code 2, with the reason).
    for (args, expected) in [
        (
            &["bench", "-b", "nosuch"][..],
            &["no benchmark scene `nosuch`", "shading"][..],
        ),
        (
            &["bench", "-b", "shading:colour=red"],
            &["no option `colour`", "brdf"],
        ),
        (&["bench", "--sweep", "pixels=1..4"], &["triangles or size"]),
        (
            &["bench", "--sweep", "triangles=1k..1e9"],
            &["--sweep", "16 to 67108864 triangles, not 1000000000"],
        ),
        (&["bench", "--frames", "0"], &["--frames"]),
        (
            &["bench", "--scene", "a.toml:colour=red"],
            &["no option `colour`", "orbit"],
        ),
        (&["bench", "-b", "scene"], &["needs a file"]),
        (&["bench", "--repeat", "0"], &["--repeat"]),
    ] {
        let output = shadelab(&dir, args);
        assert_eq!(output.status.code(), Some(2), "{args:?}");
        let err = stderr(&output);
        assert!(expected.iter().all(|e| err.contains(e)), "{args:?}: {err}");
    }
    // Values a scene cannot take, and unreadable reports: one error, exit code 1.
    for (args, expected) in [
        (
            &["bench", "-b", "shading:brdf=nosuch", "-s", "8x8"][..],
            &["nosuch"][..],
        ),
        (
            &["bench", "-b", "shadows:lights=12", "-s", "8x8"],
            &["lights must be 1 to 8"],
        ),
        (
            &["bench", "--compare", "missing.json", "other.json"],
            &["missing.json"],
        ),
        (
            &["bench", "--scene", "absent.toml", "-s", "8x8"],
            &["absent.toml", "No such file"],
        ),
        (
            &["bench", "-b", "sphere-blinn:output=png", "-s", "8x8"],
            &["output `png` is none or readback"],
        ),
        (&["bench", "--duration", "0"], &["--duration"]),
        (
            &["render", "--backend", "cpu", "--frames", "3"],
            &["--backend vulkan"],
        ),
    ] {
        assert_refused(&dir, args, &[], &[], expected);
    }
}

#[test]
fn an_orbit_is_rendered_to_numbered_files_and_split_into_shards() {
    let dir = scratch("orbit");
    let args = |shard: Option<&'static str>| {
        let mut a = vec![
            "render",
            "--size",
            "48x32",
            "--msaa",
            "1",
            "--frames",
            "6",
            "--out",
            "orbit.png",
        ];
        if let Some(s) = shard {
            a.extend(["--shard", s]);
        }
        a
    };
    let output = shadelab(&dir, &args(None));
    assert!(output.status.success(), "{}", stderr(&output));
    assert!(
        stdout(&output).contains("wrote 6 of 6 frames"),
        "{}",
        stdout(&output)
    );
    let all: Vec<String> = (0..6).map(|k| format!("orbit-{k:04}.png")).collect();
    assert_eq!(files_in(&dir), all);
    let frames: Vec<image::RgbaImage> = all
        .iter()
        .map(|f| image::open(dir.join(f)).unwrap().into_rgba8())
        .collect();
    assert!(frames.iter().all(|f| f.dimensions() == (48, 32)));
    // The camera moves round the bunny: no two frames alike.
    assert!(frames.windows(2).all(|w| w[0] != w[1]));

    // Two shards write the odd and the even frames, the same pictures as one job.
    let sharded = scratch("orbit-shards");
    for shard in ["0/2", "1/2"] {
        let output = shadelab(&sharded, &args(Some(shard)));
        assert!(output.status.success(), "{}", stderr(&output));
        assert!(
            stdout(&output).contains("wrote 3 of 6 frames"),
            "{}",
            stdout(&output)
        );
    }
    assert_eq!(files_in(&sharded), all);
    for name in &all {
        let one = image::open(sharded.join(name)).unwrap().into_rgba8();
        let whole = image::open(dir.join(name)).unwrap().into_rgba8();
        assert!(
            one == whole,
            "{name} differs between the shard and the whole run"
        );
    }
    // A shard outside the job count is a usage error (clap's exit code 2).
    let output = shadelab(&sharded, &["render", "--frames", "4", "--shard", "2/2"]);
    assert_eq!(output.status.code(), Some(2));
    assert!(
        stderr(&output).contains("0 <= K < M"),
        "{}",
        stderr(&output)
    );
    assert_eq!(files_in(&sharded), all);
}

#[test]
fn a_scene_file_is_benched_at_its_own_size_unless_asked() {
    let dir = scratch("bench-scene-file");
    let spheres = repo().join("assets/scenes/spheres.toml");
    let spheres = spheres.to_str().unwrap();
    let spec = format!("{spheres}:orbit=false:frames=2");
    // -s 64x48 is given (by `bench`): the file's 960x400 gives way, its 4x MSAA stays.
    let report = bench(&dir, &["--scene", &spec, "-b", "fragment"]);
    let ids: Vec<&str> = report.scenes.iter().map(|s| s.id.as_str()).collect();
    let id = format!("scene:{spec}");
    assert_eq!(ids, ["fragment", id.as_str()]);
    let scene = &report.scenes[1];
    assert_eq!(scene.name, "scene");
    assert_eq!(scene.options["file"], spheres);
    // The file's own frames win over --frames 4.
    assert_eq!(scene.frames, 2);
    assert_eq!((scene.width, scene.height, scene.msaa), (64, 48, Some(4)));
    // Three spheres of 48 stacks and 96 slices.
    assert_eq!(scene.triangles, 3 * 2 * 96 * 47);
    assert_eq!(scene.floor.map(|f| f.frames), Some(2));

    // Without -s and --msaa: the file's own size and samples.
    std::fs::write(
        dir.join("tiny.toml"),
        "[image]\nwidth = 40\nheight = 30\nmsaa = 2\n[[mesh]]\nshape = \"cube\"\n",
    )
    .unwrap();
    let args = [
        "bench",
        "--scene",
        "tiny.toml",
        "--frames",
        "2",
        "--warmup",
        "1",
        "--no-floor",
        "--json",
        "tiny.json",
    ];
    let output = shadelab(&dir, &args);
    assert!(output.status.success(), "{}", stderr(&output));
    assert!(
        stdout(&output).contains("scene:tiny.toml: the file's 40x30 with 2x MSAA"),
        "{}",
        stdout(&output)
    );
    let text = std::fs::read_to_string(dir.join("tiny.json")).unwrap();
    let tiny = &Report::from_json(&text).unwrap().scenes[0];
    assert_eq!(tiny.id, "scene:tiny.toml");
    assert_eq!((tiny.width, tiny.height, tiny.msaa), (40, 30, Some(2)));
    assert_eq!(tiny.triangles, 12);

    // A broken file fails the run before anything is measured: one message, exit 1.
    std::fs::write(dir.join("syntax.toml"), "[image\nwidth = 100\n").unwrap();
    let inputs = ["out.json", "tiny.json", "tiny.toml", "syntax.toml"];
    assert_refused(
        &dir,
        &[
            "bench",
            "-b",
            "fragment",
            "--scene",
            "syntax.toml",
            "-s",
            "8x8",
        ],
        &[],
        &inputs,
        &["syntax.toml", "line 1"],
    );
}

#[test]
fn sphere_blinn_is_the_peers_workload() {
    let dir = scratch("bench-sphere-blinn");
    let report = bench(&dir, &["-b", "sphere-blinn:shading=phong"]);
    let scene = &report.scenes[0];
    assert_eq!(scene.id, "sphere-blinn:shading=phong");
    // The peer's 224 x 224 sphere: 2·224·223 triangles. From (0, 0, 3), 26,456 of
    // them face the eye; the draw leaves out most of the others, in whole clusters
    // that face away (scene::clusters), before the GPU reads them.
    assert_eq!(scene.triangles, 99_904);
    let sent = scene.counts.unwrap().input_primitives;
    assert!(
        (26_456..=99_904 / 2).contains(&sent),
        "{sent} triangles sent"
    );
    assert_eq!((scene.width, scene.height, scene.msaa), (64, 48, Some(1)));
    assert!(scene.floor.is_some_and(|f| f.frame_ratio > 0.0));
    assert!(report.settings.cull_clusters && report.settings.fixed_values);

    // With the savings turned off, for comparing: every triangle sent, and the report
    // says how it was measured.
    let without = bench(
        &dir,
        &[
            "-b",
            "sphere-blinn:shading=phong",
            "--no-floor",
            "--no-cluster-culling",
            "--no-fixed-values",
        ],
    );
    assert!(!without.settings.cull_clusters && !without.settings.fixed_values);
    assert_eq!(without.scenes[0].counts.unwrap().input_primitives, 99_904);
    let table = without.table();
    assert!(
        table.contains("every triangle drawn (--no-cluster-culling)")
            && table.contains("values read from uniform blocks (--no-fixed-values)"),
        "{table}"
    );
}

/// The peer's README: "At the image centre the phong sphere is (188,120,99) in 8-bit
/// sRGB, as the equation gives for p = N = V = (0,0,1)". An odd size puts a pixel's
/// centre on the image's centre.
#[test]
fn sphere_blinn_has_the_peers_colour_at_the_centre() {
    let (width, height) = (63, 47);
    let inputs = SceneInputs::new(Scene::default_scene().unwrap(), (width, height), 1);
    let spec = "sphere-blinn:shading=phong".parse().unwrap();
    let built = scenes::build(&spec, &inputs).unwrap();
    let mut gpu = common::gpu();
    let image = gpu.render(&built.scene, PixelFormat::Srgb8);
    let centre = image.srgb8(width / 2, height / 2);
    let expected = [188, 120, 99];
    assert!(
        (0..3).all(|c| centre[c].abs_diff(expected[c]) <= 1),
        "centre {centre:?}, the peer's {expected:?}; {}",
        common::save_failure("sphere-blinn-centre", &image, None)
    );
    // Black around the sphere, as the peer clears.
    assert_eq!(image.srgb8(0, 0)[..3], [0, 0, 0]);

    // The scene file says the same, and its `sphere` shape draws the same centre.
    let mut file = Scene::load(repo().join("assets/scenes/sphere-blinn.toml")).unwrap();
    let scene = &built.scene;
    assert_eq!(file.camera, scene.camera);
    assert_eq!(file.lights, scene.lights);
    assert!(
        matches!(file.lights.as_deref(), Some([light]) if matches!(light.kind, LightKind::Point { .. }))
    );
    assert_eq!(file.ambient_light, scene.ambient_light);
    assert_eq!(file.image.background, Background::Color(Vec3::ZERO));
    assert_eq!(file.image.msaa, 1);
    let (m, n) = (&file.materials[0], &scene.materials[0]);
    assert_eq!(
        (
            m.brdf,
            m.shading,
            m.ambient,
            m.diffuse,
            m.specular,
            m.shininess
        ),
        (
            n.brdf,
            n.shading,
            n.ambient,
            n.diffuse,
            n.specular,
            n.shininess
        )
    );
    assert_eq!(file.objects[0].mesh.triangle_count(), 99_904);
    assert_eq!(file.objects[0].mesh.vertices.len(), 225 * 225);
    (file.image.width, file.image.height) = (width, height);
    let from_file = gpu.render(&file, PixelFormat::Srgb8);
    let centre = from_file.srgb8(width / 2, height / 2);
    assert!(
        (0..3).all(|c| centre[c].abs_diff(expected[c]) <= 1),
        "the scene file's centre {centre:?}"
    );
}

/// The rows of a `--resource-log` CSV of `series`: (frame, every field by column).
fn resource_rows(path: &std::path::Path, series: &str) -> Vec<(u64, Vec<String>)> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some(
            "series,frame,resident_kib,open_fds,allocations,allocated_bytes,reserved_bytes,blocks"
        )
    );
    lines
        .map(|l| l.split(',').map(str::to_owned).collect::<Vec<_>>())
        .filter(|f| f[0] == series)
        .map(|f| (f[1].parse().unwrap(), f))
        .collect()
}

#[test]
fn long_runs_log_what_they_hold_every_n_frames() {
    let dir = scratch("resource-log");
    let output = shadelab(
        &dir,
        &[
            "render",
            "--size",
            "16x16",
            "--msaa",
            "1",
            "--frames",
            "25",
            "--out",
            "f.png",
            "--resource-log",
            "render.csv",
            "--resource-every",
            "10",
        ],
    );
    assert!(output.status.success(), "{}", stderr(&output));
    let rows = resource_rows(&dir.join("render.csv"), "render");
    // Before the first frame, every ten, and once the last file is written.
    let frames: Vec<u64> = rows.iter().map(|(frame, _)| *frame).collect();
    assert_eq!(frames, [0, 10, 20, 25]);
    for (frame, fields) in &rows {
        assert_eq!(fields.len(), 8, "frame {frame}: {fields:?}");
        // Linux counts the process's memory and files.
        let resident: u64 = fields[2].parse().unwrap();
        let fds: u64 = fields[3].parse().unwrap();
        assert!(resident > 1000 && fds >= 3, "frame {frame}: {fields:?}");
        // The device memory of a prepared orbit does not change frame by frame.
        assert_eq!(fields[4..], rows[0].1[4..], "frame {frame}");
    }
    let err = stderr(&output);
    assert!(
        err.contains("resources: render, frames 10 -> 25: resident memory ")
            && err.contains("device allocations "),
        "{err}"
    );

    // A bench scene is a series of its own, its frames counted from the warm-up's.
    let output = shadelab(
        &dir,
        &[
            "bench",
            "-b",
            "fragment",
            "-s",
            "16x16",
            "--frames",
            "12",
            "--warmup",
            "2",
            "--no-floor",
            "--resource-log",
            "bench.csv",
            "--resource-every",
            "5",
        ],
    );
    assert!(output.status.success(), "{}", stderr(&output));
    let frames: Vec<u64> = resource_rows(&dir.join("bench.csv"), "fragment")
        .iter()
        .map(|(frame, _)| *frame)
        .collect();
    assert_eq!(frames, [0, 5, 10, 14]);

    // Sampling with nothing to sample, or nowhere to write, is refused up front.
    let refused = scratch("resource-log-refused");
    assert_refused(
        &refused,
        &["render", "--resource-log", "single.csv"],
        &[],
        &[],
        &["--resource-log", "--frames"],
    );
    assert_refused(
        &refused,
        &["render", "--frames", "2", "--resource-log", "no/such/r.csv"],
        &[],
        &[],
        &["no/such", "does not exist"],
    );
    let output = shadelab(
        &refused,
        &["render", "--frames", "2", "--resource-every", "5"],
    );
    assert_eq!(output.status.code(), Some(2), "{}", stderr(&output));
    assert!(
        stderr(&output).contains("--resource-log"),
        "{}",
        stderr(&output)
    );
}
