//! Every output is whole or absent, even when the run is interrupted: the `shadelab`
//! binary end to end (src/atomic.rs is the one path every file goes through).

mod common;

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::cli::{files_in, scratch, shadelab, stderr};

/// Temporaries of ours (`.NAME.PID.shadelab-tmp`) left in `dir`.
fn temporaries(dir: &Path) -> Vec<String> {
    files_in(dir)
        .into_iter()
        .filter(|n| n.ends_with(".shadelab-tmp"))
        .collect()
}

/// Starts a long `render --frames` into `dir` (EXR frames, whose encoding takes most
/// of each frame's time, so the signal most often comes while one is being written),
/// sends it `signal` once it has written its first frame, and returns its exit code.
fn interrupt_a_sequence(dir: &Path, signal: &str, frames: &str) -> Option<i32> {
    let mut child = Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .current_dir(dir)
        .args([
            "render", "--frames", frames, "--size", "640x480", "--mesh", "sphere", "--out", "f.exr",
        ])
        .env_remove("SHADELAB_DEVICE")
        .env(
            "XDG_CACHE_HOME",
            std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-cache"),
        )
        .env(
            "SHADELAB_VALIDATION",
            if common::cli::validation_available() {
                "1"
            } else {
                "0"
            },
        )
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("the shadelab binary runs");
    let started = Instant::now();
    let count: u32 = frames.parse().unwrap();
    let first = shadelab::sequence::frame_path(Path::new("f.exr"), 0, count);
    while !dir.join(&first).exists() {
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "no frame was written in a minute"
        );
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the render ended before it was interrupted: {status}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let killed = Command::new("kill")
        .args([format!("-{signal}"), child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(killed.success());
    child.wait().unwrap().code()
}

#[test]
fn an_interrupted_sequence_leaves_whole_frames_and_no_temporary() {
    for (signal, code) in [("INT", 130), ("TERM", 143), ("HUP", 129)] {
        let dir = scratch(&format!("interrupted-{signal}"));
        assert_eq!(
            interrupt_a_sequence(&dir, signal, "5000"),
            Some(code),
            "SIG{signal}: the exit code is 128 + the signal's number"
        );
        assert_eq!(temporaries(&dir), Vec::<String>::new(), "SIG{signal}");
        let frames = files_in(&dir);
        assert!(!frames.is_empty() && frames.len() < 5000, "{frames:?}");
        for name in frames {
            let bytes = std::fs::read(dir.join(&name)).unwrap();
            assert!(
                image::load_from_memory(&bytes).is_ok(),
                "SIG{signal}: {name} is not a whole image"
            );
        }
    }
}

/// A small picture of the default scene, on the CPU, written as `out` in `dir`.
fn render_small(dir: &Path, out: &str) {
    let args = [
        "render",
        "--backend",
        "cpu",
        "--size",
        "16x12",
        "--out",
        out,
    ];
    let output = shadelab(dir, &args);
    assert!(output.status.success(), "{}", stderr(&output));
}

#[test]
fn a_temporary_left_by_a_killed_run_is_removed_by_the_next() {
    let dir = scratch("stale-temporary");
    // The name this run would give x.png's temporary, but of pid 4194304 (above
    // Linux's pid_max): a run on this host, killed long ago.
    let ours = shadelab::atomic::temporary_path(&dir.join("x.png"));
    let ours = ours.file_name().unwrap().to_string_lossy().into_owned();
    let stale = ours.replace(&format!(".{}@", std::process::id()), ".4194304@");
    assert_ne!(stale, ours);
    std::fs::write(dir.join(stale), b"partial").unwrap();
    render_small(&dir, "x.png");
    assert_eq!(files_in(&dir), ["x.png"]);
}

#[test]
fn the_longest_legal_output_name_can_be_written() {
    let dir = scratch("long-name");
    let name = format!("{}.png", "a".repeat(251)); // 255 bytes
    render_small(&dir, &name);
    assert_eq!(files_in(&dir), [name]);
}

#[test]
fn a_failing_frame_of_a_sequence_names_its_file_and_why() {
    let dir = scratch("frame-cannot-be-written");
    // Frame 2's name is taken by a folder: that frame cannot be put in place.
    std::fs::create_dir(dir.join("f-0002.png")).unwrap();
    let out = shadelab(
        &dir,
        &[
            "render", "--frames", "6", "--size", "32x24", "--mesh", "sphere", "--out", "f.png",
        ],
    );
    assert_eq!(out.status.code(), Some(1));
    let message = stderr(&out);
    assert!(message.contains("f-0002.png"), "{message}");
    assert!(!message.contains("encoder stopped"), "{message}");
    assert_eq!(temporaries(&dir), Vec::<String>::new());
}

#[test]
fn a_write_that_fails_midway_names_the_file_and_the_reason() {
    let dir = scratch("write-fails-midway");
    let cpu = ["render", "--backend", "cpu", "--size", "256x256", "--out"];
    // (the command, the file its error names, or the start of that name)
    let cases: [(Vec<&str>, &str); 4] = [
        ([&cpu[..], &["a.png"]].concat(), "a.png"),
        // OpenEXR's encoder calls a failed write "decoding": the disk's reason is told.
        ([&cpu[..], &["a.exr"]].concat(), "a.exr"),
        (
            vec![
                "render", "--frames", "3", "--size", "256x256", "--mesh", "sphere", "--out",
                "s.png",
            ],
            // The encoder threads write frames side by side: the first to fail is named.
            "s-000",
        ),
        (
            vec!["brdf", "--backend", "cpu", "--json", "b.json"],
            "b.json",
        ),
    ];
    for (args, file) in cases {
        let out = common::cli::shadelab_with_file_size_limit(&dir, &args, 2);
        let message = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {message}");
        let named = message
            .lines()
            .find_map(|l| l.strip_prefix("error: "))
            .and_then(|l| l.split_once(": "));
        assert!(
            named.is_some_and(|(f, why)| f.starts_with(file) && why.starts_with("File too large")),
            "{args:?}: {message}"
        );
        assert!(!message.contains("decoding"), "{args:?}: {message}");
        assert_eq!(files_in(&dir), Vec::<String>::new(), "{args:?} left files");
    }
}

#[test]
fn a_failed_gallery_leaves_the_folder_as_it_was() {
    let root = scratch("gallery-root");
    std::fs::create_dir_all(root.join("assets/gallery")).unwrap();
    std::fs::write(
        root.join("assets/gallery/gallery.toml"),
        r#"title = "t"
intro = "i"
[[figure]]
id = "f"
title = "f"
text = "two pictures, the second refused"
[[figure.images]]
caption = "a sphere"
args = "--mesh sphere:stacks=8,slices=8"
[[figure.images]]
caption = "no such shape"
args = "--mesh sphere:stacks=1"
"#,
    )
    .unwrap();
    let work = scratch("gallery-out");
    std::fs::create_dir(work.join("gallery")).unwrap();
    std::fs::write(work.join("gallery/index.html"), b"an earlier gallery").unwrap();
    let root_arg = root.to_string_lossy().into_owned();
    let out = shadelab(
        &work,
        &[
            "gallery", "--root", &root_arg, "--size", "16x12", "--out", "gallery",
        ],
    );
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(stderr(&out).contains("stacks"), "{}", stderr(&out));
    assert_eq!(files_in(&work.join("gallery")), ["index.html"]);
    assert_eq!(files_in(&work), ["gallery"], "no temporary folder is left");
}

#[test]
fn a_gallery_replaces_an_earlier_gallery_and_nothing_else() {
    let root = scratch("gallery-replace-root");
    std::fs::create_dir_all(root.join("assets/gallery")).unwrap();
    std::fs::write(
        root.join("assets/gallery/gallery.toml"),
        "title = \"t\"\nintro = \"i\"\n[[figure]]\nid = \"f\"\ntitle = \"f\"\ntext = \"one\"\n\
         [[figure.images]]\ncaption = \"a sphere\"\nargs = \"--mesh sphere:stacks=8,slices=8\"\n",
    )
    .unwrap();
    let work = scratch("gallery-replace");
    let root_arg = root.to_string_lossy().into_owned();
    let gallery = |out: &str| {
        shadelab(
            &work,
            &[
                "gallery", "--root", &root_arg, "--size", "16x12", "--out", out,
            ],
        )
    };
    // Someone's folder, and someone's file: refused before anything is drawn.
    std::fs::create_dir(work.join("mine")).unwrap();
    std::fs::write(work.join("mine/keep.txt"), b"precious").unwrap();
    std::fs::write(work.join("notes.txt"), b"precious").unwrap();
    for (out, expected) in [
        ("mine", "holds `keep.txt`, which is not a gallery's"),
        ("notes.txt", "exists and is not a folder"),
    ] {
        let output = gallery(out);
        let message = stderr(&output);
        assert_eq!(output.status.code(), Some(1), "{message}");
        assert!(message.contains(expected), "{message}");
    }
    assert_eq!(files_in(&work.join("mine")), ["keep.txt"]);
    assert_eq!(std::fs::read(work.join("notes.txt")).unwrap(), b"precious");
    // An earlier gallery's folder is replaced whole.
    std::fs::create_dir(work.join("old")).unwrap();
    std::fs::write(work.join("old/index.html"), b"old").unwrap();
    std::fs::write(work.join("old/gone-3.png"), b"old").unwrap();
    let output = gallery("old");
    assert!(output.status.success(), "{}", stderr(&output));
    assert_eq!(files_in(&work.join("old")), ["f-1.png", "index.html"]);
}

#[test]
fn a_sequence_of_four_billion_frames_starts_at_once() {
    // Its frame numbers are not listed before the first frame (17 GB, once).
    let dir = scratch("four-billion-frames");
    assert_eq!(interrupt_a_sequence(&dir, "INT", "4294967295"), Some(130));
    assert!(
        dir.join("f-0000000000.exr").exists(),
        "{:?}",
        files_in(&dir)
    );
}

/// An output that is a symbolic link writes the file it points at and keeps the link;
/// one that is a FIFO or read-only is refused, left as it was, and nothing is written
/// beside it (a rename would have put a new file in its place).
#[test]
fn links_are_written_through_and_fifos_and_read_only_files_are_not_replaced() {
    use std::os::unix::fs::{FileTypeExt, PermissionsExt};
    let dir = scratch("atomic-special-outputs");
    std::fs::create_dir(dir.join("real")).unwrap();
    std::fs::write(dir.join("real/picture.png"), b"old").unwrap();
    std::os::unix::fs::symlink("real/picture.png", dir.join("link.png")).unwrap();
    let output = shadelab(&dir, &["render", "--size", "16x12", "--out", "link.png"]);
    assert!(output.status.success(), "{}", stderr(&output));
    let link = std::fs::symlink_metadata(dir.join("link.png")).unwrap();
    assert!(
        link.file_type().is_symlink(),
        "the link was replaced by a file"
    );
    let written = image::open(dir.join("real/picture.png")).unwrap();
    assert_eq!((written.width(), written.height()), (16, 12));

    let fifo = dir.join("pipe.png");
    let made = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success());
    std::fs::write(dir.join("locked.png"), b"keep").unwrap();
    std::fs::set_permissions(
        dir.join("locked.png"),
        std::fs::Permissions::from_mode(0o444),
    )
    .unwrap();
    for (name, reason) in [
        ("pipe.png", "is not a regular file"),
        ("locked.png", "is read-only; not replaced"),
    ] {
        let output = shadelab(&dir, &["render", "--size", "16x12", "--out", name]);
        let err = stderr(&output);
        assert_eq!(output.status.code(), Some(1), "{name}: {err}");
        assert!(err.contains(&format!("{name}: {reason}")), "{name}: {err}");
    }
    let pipe = std::fs::symlink_metadata(&fifo).unwrap();
    assert!(pipe.file_type().is_fifo(), "the FIFO was replaced");
    assert_eq!(std::fs::read(dir.join("locked.png")).unwrap(), b"keep");
    assert!(temporaries(&dir).is_empty(), "{:?}", files_in(&dir));
}
