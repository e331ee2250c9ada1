//! Bad data is refused, not silently reinterpreted: driven through the binary, each
//! case gets one message that names the file and line, a non-zero exit, no picture.

mod common;

use common::cli::{assert_refused, scratch};

/// A scene file of `text` (with a mesh, unless it has one) in `dir`, and the
/// arguments that render it on the CPU.
fn scene(dir: &std::path::Path, text: &str) -> Vec<String> {
    let mut text = text.to_owned();
    if !text.contains("[[mesh]]") {
        text.push_str("\n[[mesh]]\nshape = \"sphere:stacks=4,slices=8\"\n");
    }
    std::fs::write(dir.join("s.toml"), text).unwrap();
    [
        "render",
        "--backend",
        "cpu",
        "--scene",
        "s.toml",
        "--size",
        "16x12",
        "--out",
        "x.png",
    ]
    .map(String::from)
    .to_vec()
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
        let args = scene(&dir, text);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        assert_refused(
            &dir,
            &args,
            &[],
            &["s.toml"],
            &["s.toml", expected, "exactly three numbers"],
        );
    }
}

#[test]
fn documented_ranges_hold_at_their_open_ends() {
    let dir = scratch("strict-ranges");
    for key in ["alpha_x", "alpha_y"] {
        let text = format!(
            "[material.m]\nbrdf = \"aniso-ggx\"\n{key} = 0\n\n[[mesh]]\nshape = \"sphere\"\nmaterial = \"m\"\n"
        );
        let args = scene(&dir, &text);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        assert_refused(
            &dir,
            &args,
            &[],
            &["s.toml"],
            &["s.toml", &format!("`{key}` must be in (0, 1], not 0")],
        );
    }
}
