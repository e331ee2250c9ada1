//! Bad data is refused, not silently reinterpreted: driven through the binary, each
//! case gets one message that names the file and line, a non-zero exit, no picture.

mod common;

use common::cli::{assert_refused, scratch};

/// Renders a scene file of `text` (with a mesh, unless it has one) in `dir` on the
/// CPU, which must be refused with a message naming the file and holding `expected`.
fn refused(dir: &std::path::Path, text: &str, expected: &[&str]) -> String {
    let mut text = text.to_owned();
    if !text.contains("[[mesh]]") {
        text.push_str("\n[[mesh]]\nshape = \"sphere:stacks=4,slices=8\"\n");
    }
    std::fs::write(dir.join("s.toml"), text).unwrap();
    let args = [
        "render",
        "--backend",
        "cpu",
        "--scene",
        "s.toml",
        "--out",
        "x.png",
    ];
    let mut fragments = vec!["s.toml"];
    fragments.extend_from_slice(expected);
    assert_refused(dir, &args, &[], &["s.toml"], &fragments)
}

#[test]
fn every_fixed_size_array_is_exactly_its_size() {
    let dir = scratch("strict-arrays");
    let big: Vec<String> = (0..100_000).map(|i| i.to_string()).collect();
    let cases = [
        (
            "ambient = [0.5, 0.5, 0.5, 0.5]".to_owned(),
            "invalid length 4",
        ),
        ("ambient = [0.5, 0.5]".to_owned(), "invalid length 2"),
        (
            "[[mesh]]\nshape = \"sphere\"\ntranslate = [0, 0, 0, \"junk\", true]".to_owned(),
            "invalid length 5",
        ),
        (
            format!("ambient = [{}]", big.join(", ")),
            "invalid length 100000",
        ),
    ];
    for (text, expected) in &cases {
        refused(&dir, text, &[expected, "exactly three numbers"]);
    }
}

#[test]
fn documented_ranges_hold_at_their_open_ends() {
    let dir = scratch("strict-ranges");
    for key in ["alpha_x", "alpha_y"] {
        let text = format!(
            "[material.m]\nbrdf = \"aniso-ggx\"\n{key} = 0\n\n[[mesh]]\nshape = \"sphere\"\nmaterial = \"m\"\n"
        );
        refused(&dir, &text, &[&format!("`{key}` must be in (0, 1], not 0")]);
    }
}

#[test]
fn messages_name_the_value_the_user_wrote() {
    let dir = scratch("strict-messages");
    let sphere = "[[mesh]]\nshape = \"sphere:stacks=4,slices=8\"\n";
    let camera = |extra: &str| format!("[camera]\ntarget = [0, 0, 0]\n{extra}\n{sphere}");
    let cases = [
        (
            camera("position = [1e30, 0, 3]"),
            "camera `position` [1e30, 0, 3] is too far out",
        ),
        (
            camera("position = [0, 0, 3]\nup = [0, 0, 0]"),
            "camera `up` must not be zero",
        ),
        (
            camera("position = [0, 3, 0]"),
            "camera up [0, 1, 0] is parallel to the view direction [0, -3, 0]",
        ),
        (
            format!("{sphere}translate = [3e38, 0, 0]"),
            "reaches 3e38 after its transform",
        ),
        (
            format!("{sphere}scale = 1e20"),
            "reaches 1e20 after its transform",
        ),
        (
            format!(
                "[material.m]\nbrdf = \"cook-torrance\"\nbase_color = [-1, 0, 0]\n{sphere}material = \"m\""
            ),
            "`base_color` must be a finite number ≥ 0 in each channel, not [-1, 0, 0]",
        ),
        (
            format!("[material.m]\nbrdf = \"phong\"\nshininess = 1e39\n{sphere}material = \"m\""),
            "`shininess` must be a finite number ≥ 0, not inf",
        ),
        (
            format!("{sphere}scale = \"big\""),
            "expected a number, or an array of exactly three numbers [x, y, z]",
        ),
        ("image = 5".to_owned(), "expected an [image] table"),
        (
            "[image]\nwidth = -16".to_owned(),
            "integer `-16`, expected a whole number from 0 to 4294967295",
        ),
        ("[image]\nexposure = \"1\"".to_owned(), "expected a number"),
        (
            format!("[light]\ntype = \"point\"\n{sphere}"),
            "write [[light]] or [[mesh]] for each",
        ),
        (
            "ambient = [0, 0, 0]\nambient = [0, 0, 0]".to_owned(),
            "this key is given twice",
        ),
    ];
    for (text, expected) in &cases {
        let message = refused(&dir, text, &[expected]);
        for internal in [
            "untagged", "struct", "Table", "340282", "u32", "f32", "i128",
        ] {
            assert!(!message.contains(internal), "{message}");
        }
    }
    assert_refused(
        &dir,
        &[
            "render",
            "--backend",
            "cpu",
            "--mesh",
            "sphere:stacks=4,stacks=5",
        ],
        &[],
        &["s.toml"],
        &["`stacks` is given twice in `sphere:stacks=4,stacks=5`"],
    );
    // A spec clap parses is refused as a usage error (exit 2), in the same words.
    let out = common::cli::shadelab(
        &dir,
        &["brdf", "--material", "lambert:diffuse=1:diffuse=0.5"],
    );
    let err = common::cli::stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("`diffuse` is given twice in `lambert:diffuse=1:diffuse=0.5`"),
        "{err}"
    );
}

#[test]
fn both_backends_hold_a_scene_to_sixteen_textures() {
    let dir = scratch("strict-texture-limit");
    std::fs::copy(
        common::cli::repo().join("assets/textures/checker.png"),
        dir.join("checker.png"),
    )
    .unwrap();
    // One image sampled seventeen ways: seventeen (texture, sampling) pairs.
    let mut text = String::new();
    for i in 1..=17 {
        let filter = if i == 17 { "nearest" } else { "trilinear" };
        let anisotropy = i.min(16);
        text.push_str(&format!(
            "[material.m{i}]\nbrdf = \"lambert\"\ndiffuse_map = \"checker.png\"\n\
             texture_filter = \"{filter}\"\nanisotropy = {anisotropy}\n\n"
        ));
    }
    text.push_str("[[mesh]]\nshape = \"sphere:stacks=4,slices=8\"\nmaterial = \"m1\"\n");
    std::fs::write(dir.join("s.toml"), &text).unwrap();
    for backend in ["cpu", "vulkan"] {
        let args = [
            "render",
            "--backend",
            backend,
            "--scene",
            "s.toml",
            "--out",
            "x.png",
        ];
        assert_refused(
            &dir,
            &args,
            &[],
            &["s.toml", "checker.png"],
            &["the materials use 17 textures (or samplings of one); at most 16"],
        );
    }
}

/// Renders `m.obj` of the test's folder on the CPU.
const RENDER_M_OBJ: [&str; 9] = [
    "render",
    "--backend",
    "cpu",
    "--mesh",
    "m.obj",
    "--size",
    "16x12",
    "--out",
    "x.png",
];

#[test]
fn obj_statements_that_draw_nothing_are_refused() {
    let dir = scratch("strict-obj");
    let triangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    let cases = [
        (
            format!("{triangle}f 1 2\n"),
            "line 4: `f 1 2`: a face needs at least three vertices",
        ),
        (
            format!("{triangle}f 1\n"),
            "line 4: `f 1`: a face needs at least three vertices",
        ),
        (
            format!("{triangle}l 1 2\np 3\n"),
            "line 4: `l 1 2`: the file has points and lines but no face",
        ),
    ];
    for (text, expected) in &cases {
        std::fs::write(dir.join("m.obj"), text).unwrap();
        assert_refused(&dir, &RENDER_M_OBJ, &[], &["m.obj"], &["m.obj", expected]);
    }
}

#[test]
fn every_obj_error_names_its_line() {
    let dir = scratch("strict-obj-lines");
    let triangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n";
    let cases = [
        ("v 1 2", "line 7: `v 1 2`: a vertex takes x y z"),
        (
            "f 1/9 2 3",
            "line 7: `f 1/9 2 3`: texture coordinate 9 does not exist",
        ),
        (
            "f 1//7 2 3",
            "line 7: `f 1//7 2 3`: normal 7 does not exist",
        ),
        ("f 1 2 -9", "line 7: `f 1 2 -9`: vertex -9 does not exist"),
        ("vt", "line 7: `vt`: a texture coordinate takes u, v and w"),
        ("vn 0 0 0", "line 7: `vn 0 0 0`: a normal has a direction"),
        ("f 1/ 2/ 3/", "line 7: `f 1/ 2/ 3/`: `1/` is not a vertex"),
    ];
    for (line, expected) in cases {
        std::fs::write(dir.join("m.obj"), format!("{triangle}f 1 2 3\n{line}\n")).unwrap();
        assert_refused(&dir, &RENDER_M_OBJ, &[], &["m.obj"], &["m.obj", expected]);
    }
}

#[test]
fn every_mtl_error_names_its_file_and_line() {
    let dir = scratch("strict-mtl-lines");
    std::fs::write(
        dir.join("m.obj"),
        "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n",
    )
    .unwrap();
    let cases = [
        // tobj panics on a colour of two numbers.
        ("Kd 1 0", "`Kd` takes r g b, or one value for all three"),
        // Once reported as the ambient colour Ka defaults to.
        ("Kd -1 0 0", "`Kd` must not be negative"),
        ("Ns 1e39", "`1e39` is not a finite number"),
        ("d 2", "`d` must be in [0, 1], not 2"),
        ("map_Kd", "names no image file"),
        ("map_Kd -bogus 1 a.png", "`-bogus` is not a texture option"),
        (
            "newmtl red",
            "material `red` is defined twice (first on line 1)",
        ),
    ];
    for (line, expected) in cases {
        std::fs::write(dir.join("m.mtl"), format!("newmtl red\n{line}\n")).unwrap();
        let at_line = format!("m.mtl: not a valid MTL file: line 2: `{line}`: {expected}");
        assert_refused(&dir, &RENDER_M_OBJ, &[], &["m.obj", "m.mtl"], &[&at_line]);
    }
}

#[test]
fn a_missing_texture_of_an_mtl_material_names_the_library_and_the_material() {
    let dir = scratch("mtl-missing-texture");
    std::fs::write(
        dir.join("m.obj"),
        "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n",
    )
    .unwrap();
    std::fs::write(dir.join("m.mtl"), "newmtl red\nmap_Kd nope.png\n").unwrap();
    assert_refused(
        &dir,
        &RENDER_M_OBJ,
        &[],
        &["m.obj", "m.mtl"],
        &["m.mtl: material `red`: `map_Kd`: nope.png: No such file"],
    );
    std::fs::write(dir.join("m.mtl"), "Kd 1 1 1\nnewmtl red\n").unwrap();
    assert_refused(
        &dir,
        &RENDER_M_OBJ,
        &[],
        &["m.obj", "m.mtl"],
        &["m.mtl: not a valid MTL file: line 1: `Kd 1 1 1`: comes before any `newmtl`"],
    );
}

#[test]
fn a_material_no_library_defines_is_warned_of() {
    let dir = scratch("mtl-undefined");
    std::fs::write(
        dir.join("m.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl zzz\nf 1 2 3\n",
    )
    .unwrap();
    let out = common::cli::shadelab(&dir, &RENDER_M_OBJ);
    let message = common::cli::stderr(&out);
    assert!(out.status.success(), "{message}");
    assert!(
        message.contains("m.obj: line 4: no material library of the file defines `zzz`"),
        "{message}"
    );
}

#[test]
fn textures_are_found_by_their_whole_name_beside_their_own_library() {
    let dir = scratch("mtl-texture-paths");
    let checker = common::cli::repo().join("assets/textures/checker.png");
    std::fs::create_dir_all(dir.join("lib/maps")).unwrap();
    std::fs::copy(&checker, dir.join("lib/maps/my checker.png")).unwrap();
    // Another name: the last word of the other one (`checker.png`) finds nothing here.
    std::fs::copy(&checker, dir.join("plain-checker.png")).unwrap();
    let obj = |libraries: &str| {
        format!(
            "{libraries}v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n\
             usemtl plain\nf 1/1 2/2 3/3\nusemtl textured\nf 1/1 3/3 4/4\n"
        )
    };
    // The same picture twice: once with a plain file name beside the OBJ, once through
    // a second library in another folder, with options before a name holding a space.
    std::fs::write(dir.join("a.mtl"), "newmtl plain\nKd 0.5\n").unwrap();
    std::fs::write(
        dir.join("one.mtl"),
        "newmtl plain\nKd 0.5\nnewmtl textured\nmap_Kd plain-checker.png\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("lib/b.mtl"),
        "newmtl textured\nmap_Kd -blendu on -s 1 1 maps/my checker.png\n",
    )
    .unwrap();
    std::fs::write(dir.join("one.obj"), obj("mtllib one.mtl\n")).unwrap();
    std::fs::write(dir.join("two.obj"), obj("mtllib a.mtl\nmtllib lib/b.mtl\n")).unwrap();
    let render = |name: &str| {
        let out_name = format!("{name}.png");
        let args = [
            "render",
            "--backend",
            "cpu",
            "--mesh",
            &format!("{name}.obj"),
            "--size",
            "24x24",
            "--msaa",
            "1",
            "--out",
            &out_name,
        ];
        let out = common::cli::shadelab(&dir, &args);
        assert!(
            out.status.success(),
            "{name}: {}",
            common::cli::stderr(&out)
        );
        (
            std::fs::read(dir.join(&out_name)).unwrap(),
            common::cli::stderr(&out),
        )
    };
    let (one, _) = render("one");
    let (two, warnings) = render("two");
    assert!(
        one == two,
        "the texture of the second library was not the same picture"
    );
    assert!(
        warnings.contains("`map_Kd` options -blendu -s are not applied"),
        "{warnings}"
    );
}

#[test]
fn an_obj_that_starts_with_a_byte_order_mark_is_read() {
    let dir = scratch("obj-bom");
    std::fs::write(
        dir.join("m.obj"),
        "\u{feff}v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    let out = common::cli::shadelab(&dir, &RENDER_M_OBJ);
    assert!(out.status.success(), "{}", common::cli::stderr(&out));
}

#[test]
fn a_normal_that_is_not_a_number_is_refused_like_a_position() {
    let dir = scratch("obj-nan-normal");
    std::fs::write(
        dir.join("m.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn nan 0 1\nf 1//1 2//1 3//1\n",
    )
    .unwrap();
    assert_refused(
        &dir,
        &RENDER_M_OBJ,
        &[],
        &["m.obj"],
        &["line 4: `vn nan 0 1`: `nan` is not a finite number"],
    );
}

#[test]
fn a_huge_line_is_echoed_cut_to_a_readable_length() {
    let dir = scratch("strict-echo");
    let big: Vec<String> = (0..100_000).map(|i| i.to_string()).collect();
    std::fs::write(
        dir.join("s.toml"),
        format!(
            "ambient = [{}]\n[[mesh]]\nshape = \"sphere\"\n",
            big.join(", ")
        ),
    )
    .unwrap();
    let out = common::cli::shadelab(&dir, &["render", "--scene", "s.toml", "--out", "x.png"]);
    let message = common::cli::stderr(&out);
    assert_eq!(out.status.code(), Some(1));
    assert!(message.len() < 1000, "{} bytes echoed", message.len());
    assert!(message.contains("characters)"), "{message}");
    // A huge value on the command line, which clap and the library both echo, and a
    // huge shape spec from the scene file.
    let huge = format!("crease={}", "9".repeat(100_000));
    let spec = format!("sphere:{}", "stacks=3,".repeat(100_000));
    std::fs::write(
        dir.join("t.toml"),
        format!("[[mesh]]\nshape = \"{spec}\"\n"),
    )
    .unwrap();
    for (args, code) in [
        (vec!["render", "--normals", &huge], 2),
        (vec!["render", "--scene", "t.toml", "--out", "x.png"], 1),
    ] {
        let out = common::cli::shadelab(&dir, &args);
        let message = common::cli::stderr(&out);
        assert_eq!(out.status.code(), Some(code), "{message}");
        assert!(message.len() < 1200, "{} bytes echoed", message.len());
        assert!(message.contains("characters)"), "{message}");
    }
}

/// A command clap refuses (exit 2): its one message holds `expected`, and nothing is
/// written.
fn refused_by_the_flags(args: &[&str], expected: &str) {
    let dir = scratch("strict-flags");
    let out = common::cli::shadelab(&dir, args);
    let message = common::cli::stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {message}");
    assert!(
        message.contains(expected),
        "{args:?}: `{message}` lacks `{expected}`"
    );
    assert!(
        common::cli::files_in(&dir).is_empty(),
        "{args:?} wrote files"
    );
}

#[test]
fn flags_say_what_is_wrong_with_their_values() {
    // A negative number is the flag's value, and its own check speaks.
    refused_by_the_flags(&["render", "--size", "-5x5"], "`-5x5` is not WIDTHxHEIGHT");
    refused_by_the_flags(
        &["render", "--frames", "4", "--shard", "-1/4"],
        "`-1/4` is not K/M",
    );
    refused_by_the_flags(
        &["bench", "--plot", "p.png"],
        "the plot is SVG; name it FILE.svg",
    );
    refused_by_the_flags(&["brdf", "--plot", "lobes.png"], "the plot is SVG");
    // Counts say their range, for a negative number and one beyond 2^64 too.
    refused_by_the_flags(
        &["brdf", "--rings", "-1"],
        "-1 is not a whole number from 32 to 1024",
    );
    refused_by_the_flags(
        &["brdf", "--pairs", "18446744073709551616"],
        "18446744073709551616 is not a whole number from 1 to",
    );
    refused_by_the_flags(
        &["bench", "--frames-in-flight", "-1"],
        "-1 is not in 1..=16",
    );
    refused_by_the_flags(&["bench", "--warmup", "100000000"], "is not in 0..=1000000");
    let dir = scratch("strict-param-twice");
    assert_refused(
        &dir,
        &[
            "render",
            "--backend",
            "cpu",
            "--param",
            "roughness=0.3",
            "--param",
            "roughness=0.4",
        ],
        &[],
        &[],
        &["--param roughness is given twice"],
    );
}

#[test]
fn an_output_inside_a_file_says_so() {
    let dir = scratch("out-in-a-file");
    std::fs::write(dir.join("f"), b"a file").unwrap();
    assert_refused(
        &dir,
        &[
            "render",
            "--backend",
            "cpu",
            "--size",
            "16x12",
            "--out",
            "f/x.png",
        ],
        &[],
        &["f"],
        &["f/x.png: f is a file, not a folder"],
    );
}

#[test]
fn outputs_that_would_overwrite_each_other_or_are_folders_are_refused() {
    let dir = scratch("strict-outputs");
    std::fs::create_dir(dir.join("folder")).unwrap();
    let cases: [(&[&str], &str); 4] = [
        (
            &[
                "brdf",
                "--backend",
                "cpu",
                "--plot",
                "x.svg",
                "--json",
                "x.svg",
            ],
            "--json and --plot both name x.svg: one would overwrite the other",
        ),
        (
            &["bench", "--json", "a.json", "--csv", "./a.json"],
            "--json and --csv both name ./a.json",
        ),
        (
            &["render", "--backend", "cpu", "--out", "folder"],
            "folder is a folder",
        ),
        (
            &[
                "render",
                "--frames",
                "2",
                "--out",
                "f.png",
                "--resource-log",
                "folder",
            ],
            "folder is a folder; name a file to write",
        ),
    ];
    for (args, expected) in cases {
        assert_refused(&dir, args, &[], &["folder"], &[expected]);
    }
}

#[test]
fn only_regular_files_are_read() {
    let dir = scratch("not-regular-files");
    let made = std::process::Command::new("mkfifo")
        .arg(dir.join("pipe"))
        .status()
        .expect("mkfifo runs");
    assert!(made.success());
    for input in ["pipe", "/dev/zero", "/dev/urandom"] {
        for flag in ["--scene", "--mesh", "--texture"] {
            assert_refused(
                &dir,
                &[
                    "render",
                    "--backend",
                    "cpu",
                    flag,
                    input,
                    "--size",
                    "16x12",
                    "--out",
                    "x.png",
                ],
                &[],
                &["pipe"],
                &["not a regular file"],
            );
        }
        // The reports `bench --compare` reads, too.
        assert_refused(
            &dir,
            &["bench", "--compare", input, input],
            &[],
            &["pipe"],
            &["cannot read", "not a regular file"],
        );
    }
}

#[test]
fn texels_a_half_float_cannot_hold_are_refused() {
    for (name, bad) in [
        ("nan", f32::NAN),
        ("infinite", f32::INFINITY),
        ("negative", -1.0),
        ("too-bright", 1e6),
    ] {
        let dir = scratch(&format!("bad-texels-{name}"));
        let file = format!("{name}.exr");
        let texels = vec![0.5, 0.5, 0.5, 1.0, bad, 0.5, 0.5, 1.0];
        image::Rgba32FImage::from_raw(2, 1, texels)
            .unwrap()
            .save(dir.join(&file))
            .unwrap();
        assert_refused(
            &dir,
            &[
                "render",
                "--backend",
                "cpu",
                "--environment",
                &file,
                "--size",
                "16x12",
                "--out",
                "x.png",
            ],
            &[],
            &[&file],
            &[&file, "1 texel(s) are not finite numbers from 0 to 65504"],
        );
    }
}

/// A file that is not there is said in the system's words, without Rust's "(os error N)".
#[test]
fn a_missing_file_is_said_without_the_os_error_number() {
    let dir = scratch("missing-file-words");
    let message = assert_refused(
        &dir,
        &["render", "--scene", "missing.toml"],
        &[],
        &[],
        &["missing.toml: No such file or directory"],
    );
    assert!(!message.contains("os error"), "{message}");
}

/// `--resource-log` naming one of the frames `--frames` writes is refused before
/// anything is drawn: one file would overwrite the other.
#[test]
fn a_resource_log_named_as_a_frame_is_refused() {
    let dir = scratch("resource-log-frame");
    assert_refused(
        &dir,
        &[
            "render",
            "--size",
            "8x8",
            "--frames",
            "3",
            "--out",
            "f.png",
            "--resource-log",
            "f-0002.png",
        ],
        &[],
        &[],
        &["--resource-log f-0002.png is frame 2 of the sequence --out f.png names"],
    );
}
