//! `shadelab gallery`: every figure of the lecture rendered and shown on one page; the
//! page is opened in headless Chromium, which must load every picture at its size
//! (required when SHADELAB_REQUIRE_BROWSER=1, as `make test` sets it). A screenshot of
//! the page is kept in target/tmp/gallery/.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::cli::{scratch, shadelab, stderr, stdout};

/// The browser, if one is installed.
fn chromium() -> Option<PathBuf> {
    ["chromium", "chromium-browser", "google-chrome"]
        .iter()
        .find_map(|name| {
            std::env::var_os("PATH").and_then(|paths| {
                std::env::split_paths(&paths)
                    .map(|dir| dir.join(name))
                    .find(|path| path.is_file())
            })
        })
}

/// Headless Chromium on `page` with a fresh profile and no background networking:
/// the page's DOM once its scripts have run.
fn browse(browser: &Path, page: &Path, extra: &[&str]) -> String {
    let profile = scratch(&format!(
        "chromium-profile-{}",
        page.parent()
            .unwrap()
            .file_name()
            .unwrap()
            .to_string_lossy()
    ));
    let output = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-background-networking",
            "--no-first-run",
            "--hide-scrollbars",
            "--virtual-time-budget=20000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(extra)
        .arg(format!("file://{}", page.display()))
        .output()
        .expect("chromium runs");
    String::from_utf8_lossy(&output.stdout).into_owned()
}

/// The verdict the page's script wrote into `data-check`.
fn verdict(dom: &str) -> Option<String> {
    let start = dom.find("data-check=\"")? + "data-check=\"".len();
    Some(dom[start..start + dom[start..].find('"')?].to_owned())
}

#[test]
fn the_gallery_shows_every_figure_of_the_lecture_in_a_browser() {
    let dir = scratch("gallery");
    let output = shadelab(&dir, &["gallery", "--out", "site", "--size", "96x72"]);
    assert!(output.status.success(), "{}", stderr(&output));
    let site = dir.join("site");
    let index = std::fs::read_to_string(site.join("index.html")).unwrap();

    // Every figure the lecture has, each with its pictures and their command lines.
    for id in [
        "rasterization",
        "phong-components",
        "gltf-models",
        "reflection-models",
        "cut-off",
        "phong-blinn",
        "oren-nayar",
        "metallic-bunny",
        "anisotropic",
        "attenuation",
        "shading-modes",
        "gouraud-resolution",
        "big-polygon",
        "vertex-normals",
        "texturing",
        "reflection-refraction-shadows",
    ] {
        assert!(
            index.contains(&format!("<section id=\"{id}\">")),
            "figure {id}"
        );
    }
    let pictures: Vec<&str> = index
        .split("<img src=\"")
        .skip(1)
        .map(|s| &s[..s.find('"').unwrap()])
        .collect();
    assert!(pictures.len() >= 40, "{} pictures", pictures.len());
    assert!(stdout(&output).contains(&format!("wrote {} pictures", pictures.len())));
    // The rasterization figure keeps its own 16 × 12 pixels, its subject: the
    // diagram of the reference's spans (an SVG) and the GPU's picture magnified 24×,
    // a cell and a grid line per pixel.
    assert_eq!(
        &pictures[..2],
        ["rasterization-1.svg", "rasterization-2.png"]
    );
    let diagram = std::fs::read_to_string(site.join(pictures[0])).unwrap();
    assert!(diagram.starts_with("<svg") && diagram.contains(">P4</text>"));
    let magnified = image::open(site.join(pictures[1])).unwrap();
    assert_eq!(
        (magnified.width(), magnified.height()),
        (16 * 24 + 1, 12 * 24 + 1)
    );
    for picture in &pictures[2..] {
        let image = image::open(site.join(picture)).unwrap();
        assert_eq!((image.width(), image.height()), (96, 72), "{picture}");
    }
    assert!(index.contains(
        "<code>shadelab render --scene assets/gallery/sphere.toml --component specular</code>"
    ));

    let Some(browser) = chromium() else {
        assert!(
            std::env::var("SHADELAB_REQUIRE_BROWSER").map_or(true, |v| v != "1"),
            "SHADELAB_REQUIRE_BROWSER=1 but no chromium is installed (scripts/install-deps.sh --test)"
        );
        eprintln!("note: chromium is not installed; the page was not checked in a browser");
        return;
    };
    let dom = browse(&browser, &site.join("index.html"), &["--dump-dom"]);
    assert_eq!(
        verdict(&dom).as_deref(),
        Some(format!("GALLERY-CHECK OK {}", pictures.len()).as_str()),
        "the page's own check"
    );
    let screenshot = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("gallery/screenshot.png");
    std::fs::create_dir_all(screenshot.parent().unwrap()).unwrap();
    let _ = std::fs::remove_file(&screenshot);
    browse(
        &browser,
        &site.join("index.html"),
        &[
            &format!("--screenshot={}", screenshot.display()),
            "--window-size=1400,2000",
        ],
    );
    let shot = image::open(&screenshot).expect("chromium wrote a screenshot");
    assert_eq!((shot.width(), shot.height()), (1400, 2000));

    // The check can fail: a picture that is gone, and one of the wrong size.
    std::fs::remove_file(site.join(pictures[0])).unwrap();
    image::RgbaImage::new(10, 10)
        .save(site.join(pictures[1]))
        .unwrap();
    let dom = browse(&browser, &site.join("index.html"), &["--dump-dom"]);
    let failed = verdict(&dom).unwrap_or_default();
    assert!(
        failed.starts_with("GALLERY-CHECK FAILED")
            && failed.contains(pictures[0])
            && failed.contains(&format!("{} (10x10)", pictures[1])),
        "{failed}"
    );
}

#[test]
fn a_figure_can_be_rendered_alone_and_unknown_ones_are_refused() {
    let dir = scratch("gallery-one");
    let output = shadelab(
        &dir,
        &[
            "gallery", "--out", "one", "--size", "64x48", "--only", "cut-off",
        ],
    );
    assert!(output.status.success(), "{}", stderr(&output));
    let mut files: Vec<String> = std::fs::read_dir(dir.join("one"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    assert_eq!(
        files,
        [
            "cut-off-1.png",
            "cut-off-2.png",
            "cut-off-3.png",
            "cut-off-4.png",
            "index.html"
        ]
    );
    let output = shadelab(&dir, &["gallery", "--out", "none", "--only", "nosuch"]);
    assert_eq!(output.status.code(), Some(1));
    assert!(
        stderr(&output).contains("no figure `nosuch`"),
        "{}",
        stderr(&output)
    );
}
