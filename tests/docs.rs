//! The learner's documentation stays true to the code: every relative link resolves;
//! the tour's pages point at functions that exist in the files they name, in the
//! order the README lists; every reflection model has a page whose GLSL is the
//! shader's, word for word, whose picture is the gallery's image of that model, and
//! whose measured table is what `shadelab brdf` measures now.

use std::path::{Path, PathBuf};

use shadelab::brdf_analysis::{self, CpuEvaluator, Settings, Subject};
use shadelab::scene::{Brdf, Family};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn markdown_files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    files.sort();
    files
}

/// The targets of the page's markdown links and images: `](target)`.
fn links(text: &str) -> Vec<String> {
    text.split("](")
        .skip(1)
        .filter_map(|rest| rest.find(')').map(|end| rest[..end].to_owned()))
        .collect()
}

#[test]
fn every_relative_link_of_the_docs_resolves() {
    let docs = repo().join("docs");
    let mut pages = markdown_files(&docs);
    pages.extend(markdown_files(&docs.join("models")));
    pages.extend(markdown_files(&docs.join("tour")));
    pages.push(repo().join("README.md"));
    let mut checked = 0;
    for page in &pages {
        for target in links(&read(page)) {
            if target.starts_with("http") || target.starts_with('#') {
                continue;
            }
            let file = target.split('#').next().unwrap_or_default();
            let path = page.parent().unwrap().join(file);
            assert!(
                path.exists(),
                "{}: link to {target} is broken",
                page.display()
            );
            checked += 1;
        }
    }
    assert!(checked > 150, "only {checked} links found");
}

#[test]
fn the_tour_points_at_functions_that_exist_in_the_files_it_names() {
    let tour = repo().join("docs/tour");
    let index = read(&tour.join("README.md"));
    let pages: Vec<PathBuf> = markdown_files(&tour)
        .into_iter()
        .filter(|p| !p.ends_with("README.md"))
        .collect();
    assert!(pages.len() >= 15, "{} pages", pages.len());
    // The numbered list of pages, in order.
    let listed: Vec<String> = links(&index)
        .into_iter()
        .filter(|l| l.starts_with(|c: char| c.is_ascii_digit()))
        .collect();
    for (i, page) in pages.iter().enumerate() {
        let name = page.file_name().unwrap().to_string_lossy().into_owned();
        assert!(
            name.starts_with(&format!("{:02}-", i + 1)),
            "{name} out of order"
        );
        assert_eq!(
            listed.get(i),
            Some(&name),
            "the README lists {name} in its place"
        );
        let text = read(page);
        let where_line = text
            .lines()
            .find(|l| l.starts_with("**Where:**"))
            .unwrap_or_else(|| panic!("{name} says nowhere where"));
        for part in where_line["**Where:**".len()..].split("; ") {
            let (file_part, names) = part
                .split_once(" — ")
                .unwrap_or_else(|| panic!("{name}: `{part}` is not `[file](link) — names`"));
            let link = &links(file_part)[0];
            let source = read(&page.parent().unwrap().join(link));
            let functions: Vec<&str> = names.split('`').skip(1).step_by(2).collect();
            assert!(
                !functions.is_empty(),
                "{name}: no function named for {link}"
            );
            for function in functions {
                let (owner, function) = function.rsplit_once("::").unwrap_or(("", function));
                assert!(
                    defines(&source, owner, function),
                    "{name}: no fn {function} (of `{owner}`) in {link}"
                );
            }
        }
        let vk_calls = source_mentions_vulkan(&text);
        assert!(vk_calls, "{name} names no Vulkan object");
    }
}

/// Whether `source` defines `fn function`, inside an `impl` of `owner` when one is
/// named (the nearest `impl` line above the definition names it).
fn defines(source: &str, owner: &str, function: &str) -> bool {
    source
        .match_indices(&format!("fn {function}"))
        .filter(|(at, _)| {
            let next = source[at + 3 + function.len()..].chars().next();
            matches!(next, Some('(' | '<'))
        })
        .any(|(at, _)| {
            if owner.is_empty() {
                return true;
            }
            source[..at]
                .lines()
                .rev()
                .find(|l| l.starts_with("impl"))
                .is_some_and(|l| {
                    l.split(|c: char| !(c.is_alphanumeric() || c == '_'))
                        .any(|word| word == owner)
                })
        })
}

fn source_mentions_vulkan(text: &str) -> bool {
    text.contains("`Vk") || text.contains("vkCmd") || text.contains("`vk")
}

/// The ```glsl blocks of a page.
fn glsl_blocks(text: &str) -> Vec<String> {
    text.split("```glsl\n")
        .skip(1)
        .map(|rest| rest[..rest.find("```").unwrap()].to_owned())
        .collect()
}

#[test]
fn every_model_has_a_page_with_its_glsl_its_picture_and_its_measured_properties() {
    let models = repo().join("docs/models");
    let index = read(&models.join("README.md"));
    let shaders = [
        read(&repo().join("shaders/include/brdf.glsl")),
        read(&repo().join("shaders/include/lighting.glsl")),
    ];
    let gallery = read(&repo().join("assets/gallery/gallery.toml"));
    let figure = &gallery[gallery.find("id = \"reflection-models\"").unwrap()..];
    let figure = &figure[..figure.find("[[figure]]").unwrap()];
    let pictures: Vec<&str> = figure.lines().filter(|l| l.contains("args =")).collect();

    // The table the pages show, measured again (the quadrature is deterministic, and
    // the CPU reference agrees with the GPU to 10⁻⁴).
    let subjects = brdf_analysis::default_subjects();
    let rows = brdf_analysis::measure(
        &mut CpuEvaluator,
        &subjects,
        &Settings::default(),
        &mut |_| {},
    )
    .unwrap();

    for brdf in Brdf::ALL {
        let name = brdf.name();
        assert!(
            index.contains(&format!("({name}.md)")),
            "the index lacks {name}"
        );
        let text = read(&models.join(format!("{name}.md")));
        assert!(text.starts_with("# "), "{name}: no title");
        assert!(text.contains("## The formula"), "{name}: no formula");

        let blocks = glsl_blocks(&text);
        assert!(!blocks.is_empty(), "{name}: no GLSL");
        for block in &blocks {
            assert!(
                shaders.iter().any(|s| s.contains(block.as_str())),
                "{name}: its GLSL is not the shader's:\n{block}"
            );
        }

        // The picture is the gallery's image of this model.
        let image = links(&text)
            .into_iter()
            .find(|l| l.contains("images/models/reflection-models-"))
            .unwrap_or_else(|| panic!("{name}: no gallery picture"));
        assert!(models.join(&image).is_file(), "{name}: {image} missing");
        let number: usize = image
            .rsplit('-')
            .next()
            .and_then(|n| n.strip_suffix(".png"))
            .and_then(|n| n.parse().ok())
            .unwrap();
        assert!(
            pictures[number - 1].ends_with(&format!("--brdf {name}\" }},")),
            "{name}: picture {number} is `{}`",
            pictures[number - 1]
        );

        // Each measured row, as the page shows it, is what is measured now.
        if brdf.family() == Family::Environment {
            assert!(
                text.contains("Dirac delta"),
                "{name}: says nothing of its delta"
            );
            continue;
        }
        let mine: Vec<(&Subject, &brdf_analysis::Properties)> = subjects
            .iter()
            .zip(&rows)
            .filter(|(s, _)| s.material.brdf == brdf)
            .collect();
        assert!(!mine.is_empty(), "{name} is not in the default table");
        for (subject, row) in mine {
            let line = text
                .lines()
                .find(|l| l.starts_with(&format!("| `{}` |", subject.label)))
                .unwrap_or_else(|| panic!("{name}: no row for {}", subject.label));
            let cells: Vec<&str> = line.split('|').map(str::trim).collect();
            // "", label, the albedos, energy, reciprocity, "".
            assert_eq!(
                cells.len(),
                row.albedo.len() + 5,
                "{}: {line}",
                subject.label
            );
            for (cell, b) in cells[2..].iter().zip(&row.albedo) {
                let a: f64 = cell.parse().unwrap();
                assert!(
                    (a - b).abs() <= 1.5e-3,
                    "{}: shows {a}, measures {b}",
                    subject.label
                );
            }
            let shown_error: f64 = cells[cells.len() - 2]
                .split_whitespace()
                .next()
                .and_then(|e| e.parse().ok())
                .unwrap_or_else(|| panic!("{}: no reciprocity error in {line}", subject.label));
            assert_reciprocity_matches(&subject.label, shown_error, row);
            let verdict = if row.energy_conserving {
                "| conserved |"
            } else {
                "| **created** |"
            };
            assert!(line.contains(verdict), "{}: {line}", subject.label);
            assert_eq!(
                line.contains("**not reciprocal**"),
                !row.reciprocal,
                "{}: {line}",
                subject.label
            );
        }
    }
}

/// A reciprocity error as documented against one measured now: rounding (below 10⁻⁵)
/// for both, or the same to a percent.
fn assert_reciprocity_matches(label: &str, shown: f64, row: &brdf_analysis::Properties) {
    let measured = row.reciprocity_relative_error;
    let both_rounding = shown < 1e-5 && measured < 1e-5;
    assert!(
        both_rounding || (shown - measured).abs() <= 0.01,
        "{label}: the docs show a reciprocity error of {shown}, measured {measured}"
    );
}

/// The table of docs/brdf.md (the command's own output) row by row against a fresh
/// measurement; and its fit table against a fresh fit.
#[test]
fn the_brdf_page_shows_what_the_command_measures() {
    let page = read(&repo().join("docs/brdf.md"));
    let subjects = brdf_analysis::default_subjects();
    let settings = Settings::default();
    let rows =
        brdf_analysis::measure(&mut CpuEvaluator, &subjects, &settings, &mut |_| {}).unwrap();
    for (subject, row) in subjects.iter().zip(&rows) {
        let line = page
            .lines()
            .find(|l| l.split_whitespace().next() == Some(subject.label.as_str()))
            .unwrap_or_else(|| panic!("docs/brdf.md has no row for {}", subject.label));
        let cells: Vec<&str> = line.split_whitespace().collect();
        // label, the albedos, max a, energy, reciprocity, reciprocal.
        assert_eq!(cells.len(), settings.incidences.len() + 5, "{line}");
        for (cell, b) in cells[1..]
            .iter()
            .zip(row.albedo.iter().chain([&row.max_albedo]))
        {
            let a: f64 = cell.parse().unwrap();
            assert!(
                (a - b).abs() <= 1.5e-3 * b.max(1.0),
                "{}: shows {a}, measures {b}",
                subject.label
            );
        }
        let n = cells.len();
        assert_eq!(cells[n - 3] == "kept", row.energy_conserving, "{line}");
        assert_eq!(cells[n - 1] == "yes", row.reciprocal, "{line}");
        assert_reciprocity_matches(&subject.label, cells[n - 2].parse().unwrap(), row);
    }

    let incidences = [0.0, 15.0, 30.0, 45.0, 60.0, 75.0];
    let fit =
        brdf_analysis::fit_blinn(&mut CpuEvaluator, 8.0, &incidences, settings.rings).unwrap();
    for f in &fit.fits {
        let line = page
            .lines()
            .find(|l| l.starts_with(&format!("| {}° |", f.incidence)))
            .unwrap_or_else(|| panic!("docs/brdf.md has no fit row for {}°", f.incidence));
        let q: f64 = line.split('|').nth(2).unwrap().trim().parse().unwrap();
        assert!(
            (q - f.exponent).abs() <= 0.1,
            "{}°: shows q = {q}, fits {}",
            f.incidence,
            f.exponent
        );
    }
}
