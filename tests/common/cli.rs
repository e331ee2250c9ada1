//! Running the `shadelab` binary from tests: under the validation layer when it is
//! installed, with the pipeline cache in the build folder, in scratch folders; and
//! checking that a refused command fails cleanly.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

/// True when VK_LAYER_KHRONOS_validation is installed, or required (as CI requires it
/// with SHADELAB_REQUIRE_VALIDATION=1): then every command runs with `--validation`,
/// which fails it on any message, and on a missing layer.
pub fn validation_available() -> bool {
    static AVAILABLE: OnceLock<bool> = OnceLock::new();
    *AVAILABLE.get_or_init(|| {
        std::env::var("SHADELAB_REQUIRE_VALIDATION").is_ok_and(|v| v == "1")
            || shadelab::validation_layer_available()
    })
}

pub fn shadelab(dir: &Path, args: &[&str]) -> Output {
    shadelab_with_env(dir, args, &[])
}

pub fn shadelab_with_env(dir: &Path, args: &[&str], env: &[(&str, &str)]) -> Output {
    run(Command::new(env!("CARGO_BIN_EXE_shadelab")), dir, args, env)
}

/// `shadelab` with `args` where no file may grow beyond `kib` KiB: each write past it
/// fails (EFBIG, "File too large") as a write to a full disk does (ENOSPC), with no
/// root needed to make a small file system.
pub fn shadelab_with_file_size_limit(dir: &Path, args: &[&str], kib: u32) -> Output {
    let mut command = Command::new("sh");
    // The signal the limit raises is ignored, so that the write fails instead; dash
    // counts the limit in 512-byte blocks.
    command.args([
        "-c",
        &format!("trap '' XFSZ; ulimit -f {}; exec \"$0\" \"$@\"", 2 * kib),
        env!("CARGO_BIN_EXE_shadelab"),
    ]);
    run(command, dir, args, &[])
}

/// `program args` in `dir`, with the environment `shadelab` gets here (validation,
/// the cache folder) and `$SHADELAB` naming the binary: a script that runs it under
/// another program (a virtual X server).
pub fn wrapped(dir: &Path, program: &str, args: &[&str]) -> Output {
    let mut command = Command::new(program);
    command.env("SHADELAB", env!("CARGO_BIN_EXE_shadelab"));
    run(command, dir, args, &[])
}

fn run(mut command: Command, dir: &Path, args: &[&str], env: &[(&str, &str)]) -> Output {
    command
        .current_dir(dir)
        .args(args)
        .env_remove("SHADELAB_DEVICE")
        // The pipeline cache goes to the build folder, not the user's home.
        .env(
            "XDG_CACHE_HOME",
            PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-cache"),
        );
    if validation_available() {
        command.env("SHADELAB_VALIDATION", "1");
    }
    for (key, value) in env {
        command.env(key, value);
    }
    command.output().expect("the shadelab binary runs")
}

/// A fresh, empty folder for one test.
pub fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("cli")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn files_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

pub fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

pub fn stdout(output: &Output) -> String {
    String::from_utf8_lossy(&output.stdout).into_owned()
}

/// Runs a command that must fail: exit code 1, one error message (it may span lines,
/// as a TOML error pointing at its line does) containing every `expected` fragment,
/// no panic, and no file in `dir` beyond `inputs`.
pub fn assert_refused(
    dir: &Path,
    args: &[&str],
    env: &[(&str, &str)],
    inputs: &[&str],
    expected: &[&str],
) -> String {
    let output = shadelab_with_env(dir, args, env);
    let err = stderr(&output);
    assert_eq!(
        output.status.code(),
        Some(1),
        "{args:?} should fail with 1:\n{err}"
    );
    assert!(!err.contains("panicked"), "{args:?} panicked:\n{err}");
    assert_eq!(
        err.matches("error:").count(),
        1,
        "{args:?} should print one error:\n{err}"
    );
    let message = &err[err.find("error:").unwrap_or(0)..];
    for fragment in expected {
        assert!(
            message.contains(fragment),
            "{args:?}: `{message}` lacks `{fragment}`"
        );
    }
    let mut left: Vec<String> = files_in(dir);
    left.retain(|f| !inputs.contains(&f.as_str()));
    assert!(left.is_empty(), "{args:?} left files behind: {left:?}");
    message.to_owned()
}
