//! `shadelab view` for real: the window opened on a virtual X server (Xvfb, through
//! `xvfb-run`), drawn by lavapipe through its X11 surface and swapchain, under the
//! validation layer with its synchronization checks (every command fails on any
//! message, swapchain recreation included). The screenshot is the last image
//! presented, read back from the swapchain; it must equal `shadelab render`'s picture
//! of the same scene and camera. Keys go in two ways: the viewer's own `--keys`, and
//! real X key events from xdotool, with a resize by the X server between them.
//!
//! Without xvfb-run and xdotool (Debian's xvfb, xauth and xdotool) the tests that need
//! them say so and pass, unless SHADELAB_REQUIRE_XVFB=1 (as `make test` sets it).
#![cfg(feature = "window")]

mod common;

use std::path::Path;
use std::process::{Command, Output};
use std::sync::Mutex;

use common::cli::{scratch, shadelab, shadelab_with_env, stderr, stdout, wrapped};

/// One virtual X server at a time: `xvfb-run -a` picks a free display number, which
/// two starting at once could both pick.
static XVFB: Mutex<()> = Mutex::new(());

/// Whether the X tools are here; with SHADELAB_REQUIRE_XVFB=1 their absence fails.
fn have_x_tools() -> bool {
    let found = |tool: &str| {
        Command::new("sh")
            .args(["-c", &format!("command -v {tool}")])
            .output()
            .is_ok_and(|o| o.status.success())
    };
    let present = found("xvfb-run") && found("xdotool");
    if !present {
        assert!(
            std::env::var("SHADELAB_REQUIRE_XVFB").map_or(true, |v| v != "1"),
            "SHADELAB_REQUIRE_XVFB=1 but xvfb-run or xdotool is missing (scripts/install-deps.sh --test)"
        );
        eprintln!("skipped: xvfb-run or xdotool is not installed");
    }
    present
}

/// `sh -c SCRIPT` on a fresh virtual X server, in `dir`; `$SHADELAB` is the binary,
/// run (by `common::cli`'s rules) under the validation layer where it is installed.
fn under_xvfb(dir: &Path, script: &str) -> Output {
    let _one_at_a_time = XVFB.lock().unwrap_or_else(|e| e.into_inner());
    wrapped(
        dir,
        "xvfb-run",
        &["-a", "-s", "-screen 0 640x480x24", "sh", "-c", script],
    )
}

/// The viewer with `args` on a fresh virtual X server, in `dir`.
fn view(dir: &Path, args: &str) -> Output {
    let output = under_xvfb(dir, &format!("exec \"$SHADELAB\" view {args}"));
    assert!(
        output.status.success(),
        "view {args} failed:\n{}{}",
        stdout(&output),
        stderr(&output)
    );
    output
}

/// `shadelab render ARGS` in `dir`, which must succeed.
fn render(dir: &Path, args: &[&str]) {
    let output = shadelab(dir, &[&["render"], args].concat());
    assert!(
        output.status.success(),
        "render {args:?}:\n{}",
        stderr(&output)
    );
}

fn png(path: &Path) -> image::RgbaImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .into_rgba8()
}

fn as_image(png: &image::RgbaImage) -> shadelab::Image {
    shadelab::Image::new(
        png.width(),
        png.height(),
        shadelab::Pixels::Srgb8(png.as_raw().clone()),
    )
    .unwrap()
}

/// The largest difference of an 8-bit channel, and how many pixels differ at all.
fn differences(a: &image::RgbaImage, b: &image::RgbaImage) -> (u8, usize) {
    assert_eq!(a.dimensions(), b.dimensions());
    a.pixels()
        .zip(b.pixels())
        .fold((0, 0), |(worst, count), (p, q)| {
            let d = (0..3).map(|c| p[c].abs_diff(q[c])).max().unwrap_or(0);
            (worst.max(d), count + usize::from(d > 0))
        })
}

/// The window's picture equals the offscreen one: both are the same renderer's frame
/// of the same scene and camera, and the copy into the swapchain (a blit between
/// 8-bit sRGB formats of one size) changes no value. Allowed: one step of 8 bits, for
/// a window system whose blit decodes and re-encodes sRGB.
fn assert_same_picture(name: &str, window: &Path, offscreen: &Path) {
    let (a, b) = (png(window), png(offscreen));
    assert_eq!(a.dimensions(), b.dimensions(), "{name}: sizes");
    let (worst, count) = differences(&a, &b);
    assert!(
        worst <= 1,
        "{name}: the window's picture differs from render's by up to {worst}/255 in {count} pixels; {}",
        common::save_failure(name, &as_image(&a), Some(&as_image(&b)))
    );
}

#[test]
fn the_window_shows_what_render_draws_and_a_key_switches_to_gouraud_shading() {
    if !have_x_tools() {
        return;
    }
    let dir = scratch("view-gouraud");
    view(
        &dir,
        "--size 96x72 --frames 2 --present-mode immediate --screenshot window.png",
    );
    render(&dir, &["--size", "96x72", "--out", "offscreen.png"]);
    assert_same_picture(
        "view-phong",
        &dir.join("window.png"),
        &dir.join("offscreen.png"),
    );

    // `g` after the first frame: the later frames are Gouraud-shaded.
    let output = view(
        &dir,
        "--size 96x72 --frames 3 --keys g --screenshot window-gouraud.png",
    );
    assert!(
        stdout(&output).contains("cook-torrance · gouraud shading"),
        "the key's change is not reported:\n{}",
        stdout(&output)
    );
    render(
        &dir,
        &[
            "--size",
            "96x72",
            "--shading",
            "gouraud",
            "--out",
            "gouraud.png",
        ],
    );
    assert_same_picture(
        "view-gouraud",
        &dir.join("window-gouraud.png"),
        &dir.join("gouraud.png"),
    );
    // And Gouraud is not Phong: the highlight is interpolated away on many pixels.
    let (worst, count) = differences(
        &png(&dir.join("window-gouraud.png")),
        &png(&dir.join("offscreen.png")),
    );
    assert!(
        worst > 8 && count > 200,
        "Gouraud looks like Phong: {count} pixels differ, by up to {worst}"
    );
}

#[test]
fn x_key_events_and_a_resize_by_the_window_system_reach_the_viewer() {
    if !have_x_tools() {
        return;
    }
    let dir = scratch("view-xdotool");
    // The viewer runs until `q`; between, a real key press (XTEST, to the focused
    // window) and a resize the X server makes (the swapchain goes out of date and is
    // made again at the new size).
    let script = r#"
        "$SHADELAB" view --size 96x72 --screenshot window.png > view.out 2> view.err &
        viewer=$!
        window=$(xdotool search --sync --name '^shadelab') || exit 20
        xdotool windowfocus --sync "$window" || exit 21
        xdotool key g || exit 22
        xdotool windowsize --sync "$window" 120 90 || exit 23
        sleep 1
        xdotool key q || exit 24
        wait $viewer
    "#;
    let output = under_xvfb(&dir, script);
    let read = |name| std::fs::read_to_string(dir.join(name)).unwrap_or_default();
    let (out, err) = (read("view.out"), read("view.err"));
    assert!(
        output.status.success(),
        "exit {:?}:\n{}{}\nthe viewer said:\n{out}{err}",
        output.status.code(),
        stdout(&output),
        stderr(&output)
    );
    assert!(
        out.contains("cook-torrance · gouraud shading"),
        "the X key press did not switch the shading:\n{out}{err}"
    );
    assert!(!err.contains("error"), "{err}");
    let window = png(&dir.join("window.png"));
    assert_eq!(
        window.dimensions(),
        (120, 90),
        "the last frame is not of the resized window"
    );
    render(
        &dir,
        &[
            "--size",
            "120x90",
            "--shading",
            "gouraud",
            "--out",
            "offscreen.png",
        ],
    );
    assert_same_picture(
        "view-resized",
        &dir.join("window.png"),
        &dir.join("offscreen.png"),
    );
}

#[test]
fn without_a_display_the_viewer_says_what_is_missing() {
    let dir = scratch("view-no-display");
    let output = shadelab_with_env(
        &dir,
        &["view", "--frames", "1"],
        &[("DISPLAY", ""), ("WAYLAND_DISPLAY", "")],
    );
    let err = stderr(&output);
    assert_eq!(output.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        err.contains("DISPLAY is not set") && err.contains("xvfb-run"),
        "{err}"
    );
}

#[test]
fn scripted_runs_are_checked_before_a_window_opens() {
    let dir = scratch("view-refusals");
    common::cli::assert_refused(
        &dir,
        &["view", "--frames", "2", "--keys", "g w"],
        &[],
        &[],
        &["give --frames more than 2"],
    );
    common::cli::assert_refused(
        &dir,
        &["view", "--size", "70000x100"],
        &[],
        &[],
        &["larger than X11 windows can be (at most 32767 pixels a side)"],
    );
    common::cli::assert_refused(
        &dir,
        &["view", "--screenshot", "shot.exr"],
        &[],
        &[],
        &["name it FILE.png"],
    );
    let output = shadelab(&dir, &["view", "--keys", "g x"]);
    assert_eq!(output.status.code(), Some(2));
    assert!(
        stderr(&output).contains("unknown key `x`; the keys are b B s f g p"),
        "{}",
        stderr(&output)
    );
}
