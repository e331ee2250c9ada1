//! Bad data is refused, not silently reinterpreted: driven through the binary, each
//! case gets one message that names the file and line, a non-zero exit, no picture.

mod common;

use common::cli::{assert_refused, scratch};

/// Renders a scene file of `text` (with a mesh, unless it has one) in `dir` on the
/// CPU, which must be refused with a message naming the file and holding `expected`.
fn refused(dir: &std::path::Path, text: &str, expected: &[&str]) {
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
    assert_refused(dir, &args, &[], &["s.toml"], &fragments);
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
        &["line 4: `vn nan 0 1`: normal coordinates must be finite numbers"],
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
