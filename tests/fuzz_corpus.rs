//! The fuzzer's corpus (`fuzz/corpus/<target>/`) and every crasher it found
//! (`fuzz/regressions/<target>/`), replayed on the stable toolchain through the same
//! entry points as the fuzz targets (`shadelab::fuzzing`): an input that panics fails
//! here, naming its file. A target without a corpus fails too, so that this test
//! cannot pass by reading nothing. docs/fuzzing.md says how the folders are made.

use std::path::{Path, PathBuf};

/// The files of `fuzz/<folder>/<target>/`, sorted; `None` when there is no such folder.
fn inputs(folder: &str, target: &str) -> Option<Vec<PathBuf>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz")
        .join(folder)
        .join(target);
    let entries = std::fs::read_dir(&dir).ok()?;
    let mut files: Vec<PathBuf> = entries
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    Some(files)
}

/// Runs every input of `target` through `run`; fails naming each one that panics, and
/// when the target's corpus is missing or empty.
fn replay(target: &str, run: fn(&[u8])) {
    let corpus = inputs("corpus", target).unwrap_or_default();
    assert!(
        !corpus.is_empty(),
        "fuzz/corpus/{target}/ is missing or empty: every target has a seed corpus"
    );
    // A target whose fuzzing found nothing has no regressions folder.
    let regressions = inputs("regressions", target).unwrap_or_default();
    let mut panicked = Vec::new();
    for file in corpus.iter().chain(&regressions) {
        let bytes = std::fs::read(file).unwrap();
        if std::panic::catch_unwind(|| run(&bytes)).is_err() {
            panicked.push(file.display().to_string());
        }
    }
    assert!(
        panicked.is_empty(),
        "{} of {} inputs of `{target}` panic:\n{}",
        panicked.len(),
        corpus.len() + regressions.len(),
        panicked.join("\n")
    );
}

/// One test per target, named after it, replaying it through its entry point.
macro_rules! replay_tests {
    ($($target:ident),*) => {
        $(
            #[test]
            fn $target() {
                replay(stringify!($target), shadelab::fuzzing::$target);
            }
        )*
    };
}

replay_tests!(scene_file, obj_mtl, gltf, specs, texture, pipeline_cache);

#[test]
fn every_fuzz_target_is_replayed_here() {
    let mut targets: Vec<String> =
        std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/fuzz_targets"))
            .unwrap()
            .map(|e| {
                e.unwrap()
                    .path()
                    .file_stem()
                    .unwrap()
                    .to_string_lossy()
                    .into_owned()
            })
            .collect();
    targets.sort();
    assert_eq!(
        targets,
        [
            "gltf",
            "obj_mtl",
            "pipeline_cache",
            "scene_file",
            "specs",
            "texture"
        ],
        "a target of fuzz/fuzz_targets/ needs its test in tests/fuzz_corpus.rs"
    );
}
