//! The on-disk pipeline cache: written when pipelines were built, read back by the
//! next renderer on the same device, ignored when it belongs to another device.

mod common;

use shadelab::scene::{Brdf, Shading};
use shadelab::{PixelFormat, Renderer, RendererOptions};

/// A renderer of the suite (under validation, required when the suite requires it)
/// with its pipeline cache in `dir`.
fn renderer(dir: &std::path::Path) -> Renderer {
    Renderer::new(&RendererOptions {
        pipeline_cache_dir: Some(dir.to_owned()),
        ..common::test_options()
    })
    .unwrap()
}

fn scene() -> shadelab::Scene {
    let mut scene = common::sphere_scene(16, vec![]);
    scene.materials[0].brdf = Brdf::CookTorrance;
    scene.materials[0].shading = Shading::Gouraud;
    scene
}

#[test]
fn pipelines_are_built_lazily_and_cached_on_disk() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("pipeline-cache");
    let _ = std::fs::remove_dir_all(&dir);
    let scene = scene();

    let mut first = renderer(&dir);
    assert_eq!(
        first.pipelines_built(),
        0,
        "no pipeline is built before a frame needs it"
    );
    assert_eq!(first.pipeline_cache_primed_bytes(), 0, "no cache yet");
    first.render(&scene, PixelFormat::Srgb8).unwrap();
    first.render(&scene, PixelFormat::Srgb8).unwrap();
    assert_eq!(first.pipelines_built(), 1, "one variant, built once");
    let log = first.validation_log();
    let adapter = first.adapter().clone();
    drop(first);
    assert!(log.report().is_clean(), "{:?}", log.report().messages);

    let files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(files.len(), 1, "{files:?}");
    // Named by the driver's cache UUID and its version (another version's data, its
    // header alike, never reaches the driver).
    let uuid: String = adapter
        .pipeline_cache_uuid
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    let name = files[0].file_name().unwrap().to_string_lossy().into_owned();
    assert_eq!(
        name.replace('-', ""),
        format!("pipelines{uuid}{:08x}.bin", adapter.driver_version),
        "{name}"
    );
    let data = std::fs::read(&files[0]).unwrap();
    assert!(
        data.len() >= 32,
        "a pipeline cache starts with a 32-byte header"
    );

    // The next renderer starts from the file; the driver decides what it reuses.
    let mut second = renderer(&dir);
    assert_eq!(
        second.pipeline_cache_primed_bytes(),
        data.len(),
        "the driver is given the whole file"
    );
    second.render(&scene, PixelFormat::Srgb8).unwrap();
    assert_eq!(second.pipelines_built(), 1);
    eprintln!(
        "pipelines the driver took from the cache: {}",
        second.pipelines_from_cache()
    );
    drop(second);

    // Data from another device (here: a corrupted header) is ignored, not fed to the driver.
    let mut foreign = data.clone();
    foreign[8] ^= 0xff;
    std::fs::write(&files[0], &foreign).unwrap();
    let mut third = renderer(&dir);
    assert_eq!(
        third.pipeline_cache_primed_bytes(),
        0,
        "another device's cache reaches the driver"
    );
    third.render(&scene, PixelFormat::Srgb8).unwrap();
    assert_eq!(third.pipelines_from_cache(), 0);
    let log = third.validation_log();
    drop(third);
    assert!(log.report().is_clean(), "{:?}", log.report().messages);
}

#[test]
fn a_cache_file_that_is_not_a_regular_file_is_not_read() {
    // A FIFO in the cache file's place would block the renderer's start for ever.
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("pipeline-cache-fifo");
    let _ = std::fs::remove_dir_all(&dir);
    let mut first = renderer(&dir);
    first.render(&scene(), PixelFormat::Srgb8).unwrap();
    drop(first);
    let file = std::fs::read_dir(&dir)
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    std::fs::remove_file(&file).unwrap();
    let made = std::process::Command::new("mkfifo")
        .arg(&file)
        .status()
        .expect("mkfifo runs");
    assert!(made.success());
    let second = renderer(&dir);
    assert_eq!(second.pipeline_cache_primed_bytes(), 0);
}
