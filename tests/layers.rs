//! The layering of `src/`, checked over its `crate::` and `super::` paths: the
//! library's top-level modules only point down the table below, the files inside a
//! module form no cycle, and the commands of the binary (`src/cli/`) never reach back
//! into `src/main.rs`. A new arrow the wrong way fails here, naming the file.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The library's top-level modules from the bottom up: a module may use those of a
/// lower rank only. (`lib.rs` itself, the crate root, re-exports from all of them.)
const LAYERS: &[(&str, u32)] = &[
    // Leaves: no `crate::` paths at all.
    ("atomic", 0),
    ("color", 0),
    ("csv", 0),
    ("memory", 0),
    ("shader_interface", 0),
    ("shaders", 0),
    ("spec", 0),
    ("text", 0),
    // The bottom layers: raw Vulkan, what is drawn, the picture on the CPU.
    ("vk", 1),
    ("scene", 1),
    ("image", 1),
    // The library's error, gathering theirs.
    ("error", 2),
    // What a run holds, sampled: the process's memory and files, the device's memory.
    ("resources", 2),
    // The renderer and the CPU reference that checks it, apart from each other.
    ("render", 3),
    ("reference", 3),
    // What is built on the renderer.
    ("sequence", 4),
    // The gallery's figure of the reference's scanline algorithm.
    ("raster_figure", 4),
    ("brdf_analysis", 4),
    ("bench", 5),
    // The fuzzer's entry points, reaching every reader of user input.
    ("fuzzing", 6),
];

fn rank(module: &str) -> Option<u32> {
    LAYERS.iter().find(|(m, _)| *m == module).map(|&(_, r)| r)
}

/// A source file: its module path (`render::frames`; `render` for `render/mod.rs`,
/// empty for the crate root) and its code without comments and without its tests.
struct Source {
    path: PathBuf,
    module: Vec<String>,
    code: String,
}

fn sources(dir: &Path, prefix: &[String], out: &mut Vec<Source>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for path in entries {
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        if path.is_dir() {
            let mut module = prefix.to_vec();
            module.push(name);
            sources(&path, &module, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            let mut module = prefix.to_vec();
            if !matches!(name.as_str(), "mod" | "lib" | "main") {
                module.push(name);
            }
            let text = std::fs::read_to_string(&path).unwrap();
            out.push(Source {
                path,
                module,
                code: code_of(&text),
            });
        }
    }
}

/// `text` without line comments, and without what follows a top-level
/// `#[cfg(test)]` (the unit tests, whose `super::` is the file itself).
fn code_of(text: &str) -> String {
    let mut code = String::new();
    for line in text.lines() {
        if line.starts_with("#[cfg(test)]") {
            break;
        }
        let line = match line.find("//") {
            Some(at) => &line[..at],
            None => line,
        };
        code.push_str(line);
        code.push('\n');
    }
    code
}

/// Every path in `code` that starts with `root` (`crate::` or `super::`), as its
/// segments: `crate::render::frames::Frames` gives [render, frames, Frames]; a group
/// `crate::{a::X, b}` gives one path per member.
fn paths(code: &str, root: &str) -> Vec<Vec<String>> {
    let mut found = Vec::new();
    let mut rest = code;
    while let Some(at) = rest.find(root) {
        let before = rest[..at].chars().next_back();
        rest = &rest[at + root.len()..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue;
        }
        if let Some(group) = rest.strip_prefix('{') {
            let end = group.find('}').unwrap_or(group.len());
            for member in group[..end].split(',') {
                let segments = segments(member.trim());
                if !segments.is_empty() {
                    found.push(segments);
                }
            }
        } else {
            found.push(segments(rest));
        }
    }
    found
}

fn segments(text: &str) -> Vec<String> {
    let mut segments = Vec::new();
    let mut rest = text;
    loop {
        let end = rest
            .find(|c: char| !(c.is_alphanumeric() || c == '_'))
            .unwrap_or(rest.len());
        if end == 0 {
            break;
        }
        segments.push(rest[..end].to_owned());
        match rest[end..].strip_prefix("::") {
            Some(next) if !next.starts_with('{') => rest = next,
            _ => break,
        }
    }
    segments
}

/// The files of one crate, by module path, and the names each module re-exports from
/// its children (`pub use frames::{Frames, …}` in `render/mod.rs`).
struct Crate {
    files: BTreeMap<Vec<String>, Source>,
    reexports: BTreeMap<Vec<String>, BTreeMap<String, String>>,
}

impl Crate {
    fn load(root: &Path, entry: &str) -> Crate {
        let mut all = Vec::new();
        sources(root, &[], &mut all);
        // The binary (main.rs, cli/) and the library (lib.rs and the rest) apart.
        let in_bin = |s: &Source| {
            s.path.ends_with("main.rs") || s.module.first().is_some_and(|m| m == "cli")
        };
        let files: BTreeMap<_, _> = all
            .into_iter()
            .filter(|s| (entry == "main") == in_bin(s))
            .filter(|s| {
                !s.path
                    .ends_with(if entry == "main" { "lib.rs" } else { "main.rs" })
            })
            .map(|s| (s.module.clone(), s))
            .collect();
        let mut reexports = BTreeMap::new();
        for (module, source) in &files {
            let mut names = BTreeMap::new();
            for statement in source.code.split(';') {
                let Some(rest) = statement.trim().strip_prefix("pub use ") else {
                    continue;
                };
                let Some((child, items)) = rest.split_once("::") else {
                    continue;
                };
                let items = items.trim().trim_start_matches('{').trim_end_matches('}');
                for item in items.split(',') {
                    let name = item.rsplit("::").next().unwrap_or("").trim();
                    let name = name.rsplit(" as ").next().unwrap_or(name).trim();
                    if !name.is_empty() {
                        names.insert(name.to_owned(), child.trim().to_owned());
                    }
                }
            }
            reexports.insert(module.clone(), names);
        }
        Crate { files, reexports }
    }

    /// The file a path from the crate root names: its longest prefix that is a file,
    /// followed through the re-exports of a module's `mod.rs`.
    fn resolve(&self, mut path: Vec<String>) -> Vec<String> {
        loop {
            let mut module = path.clone();
            while !module.is_empty() && !self.files.contains_key(&module) {
                module.pop();
            }
            let next = path.get(module.len());
            let child = next.and_then(|n| self.reexports.get(&module)?.get(n));
            match child {
                Some(child) if child != "self" => {
                    let mut to = module.clone();
                    to.push(child.clone());
                    to.extend(path[module.len()..].iter().cloned());
                    if !self.files.contains_key(&to[..module.len() + 1]) {
                        return module;
                    }
                    path = to;
                }
                _ => return module,
            }
        }
    }

    /// Every file each file's paths lead to (itself left out).
    fn edges(&self) -> BTreeMap<Vec<String>, BTreeSet<Vec<String>>> {
        let mut edges = BTreeMap::new();
        for (module, source) in &self.files {
            let mut to = BTreeSet::new();
            for path in paths(&source.code, "crate::") {
                to.insert(self.resolve(path));
            }
            // `super::` is the module above: `render` from `render/frames.rs`, the
            // crate root from `render/mod.rs`.
            for path in paths(&source.code, "super::") {
                let mut base = module.clone();
                base.pop();
                base.extend(path);
                to.insert(self.resolve(base));
            }
            to.remove(module);
            edges.insert(module.clone(), to);
        }
        edges
    }
}

fn src_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

fn name(module: &[String]) -> String {
    if module.is_empty() {
        "crate".into()
    } else {
        module.join("::")
    }
}

/// Every arrow of `krate` from a module to one of its own layer or above.
fn layer_violations(krate: &Crate) -> Vec<String> {
    let mut wrong = Vec::new();
    for (from, targets) in krate.edges() {
        let Some(top) = from.first() else { continue };
        let Some(from_rank) = rank(top) else {
            wrong.push(format!("src/{top}: not in LAYERS; give it a layer"));
            continue;
        };
        for to in targets {
            let Some(target) = to.first() else {
                wrong.push(format!("{} uses the crate root", name(&from)));
                continue;
            };
            if target == top {
                continue;
            }
            let to_rank = rank(target).unwrap_or(u32::MAX);
            if to_rank >= from_rank {
                wrong.push(format!(
                    "{} (layer {from_rank}) uses {} (layer {to_rank})",
                    name(&from),
                    name(&to)
                ));
            }
        }
    }
    wrong
}

#[test]
fn the_librarys_modules_only_point_down() {
    let wrong = layer_violations(&Crate::load(&src_dir(), "lib"));
    assert!(
        wrong.is_empty(),
        "arrows the wrong way:\n{}",
        wrong.join("\n")
    );
}

/// A cycle among the files of one module of `krate`, if there is one (a module's
/// mod.rs is its front door, not one of its files).
fn find_cycle(krate: &Crate) -> Option<Vec<String>> {
    type Edges = BTreeMap<Vec<String>, BTreeSet<Vec<String>>>;
    fn visit(
        node: &Vec<String>,
        edges: &Edges,
        krate: &Crate,
        stack: &mut Vec<Vec<String>>,
        done: &mut BTreeSet<Vec<String>>,
    ) -> Option<Vec<Vec<String>>> {
        if let Some(at) = stack.iter().position(|n| n == node) {
            let mut cycle = stack[at..].to_vec();
            cycle.push(node.clone());
            return Some(cycle);
        }
        if !done.insert(node.clone()) {
            return None;
        }
        stack.push(node.clone());
        for next in edges.get(node).into_iter().flatten() {
            let sibling = node.len() == next.len()
                && !node.is_empty()
                && node[..node.len() - 1] == next[..next.len() - 1]
                && krate
                    .files
                    .get(next)
                    .is_some_and(|s| !s.path.ends_with("mod.rs"));
            if sibling && let Some(cycle) = visit(next, edges, krate, stack, done) {
                return Some(cycle);
            }
        }
        stack.pop();
        None
    }
    let edges = krate.edges();
    let mut done = BTreeSet::new();
    edges.keys().find_map(|node| {
        let cycle = visit(node, &edges, krate, &mut Vec::new(), &mut done)?;
        Some(cycle.iter().map(|m| name(m)).collect())
    })
}

#[test]
fn no_files_of_a_module_use_each_other_in_a_cycle() {
    for entry in ["lib", "main"] {
        if let Some(cycle) = find_cycle(&Crate::load(&src_dir(), entry)) {
            panic!("a cycle in src/ ({entry}): {}", cycle.join(" -> "));
        }
    }
}

#[test]
fn the_commands_never_reach_back_into_main() {
    let krate = Crate::load(&src_dir(), "main");
    for (module, source) in &krate.files {
        if module.is_empty() {
            continue;
        }
        for path in paths(&source.code, "crate::") {
            assert_eq!(
                path.first().map(String::as_str),
                Some("cli"),
                "{}: crate::{} is in main.rs; put what the commands share in cli/common.rs",
                source.path.display(),
                path.join("::")
            );
        }
    }
}

#[test]
fn the_checker_sees_the_arrows_it_is_meant_to_refuse() {
    // A file of the layer below that names the layer above, and two files that name
    // each other, as this test reads them.
    let dir = std::env::temp_dir().join(format!("shadelab-layers-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("render")).unwrap();
    std::fs::create_dir_all(dir.join("scene")).unwrap();
    let write = |file: &str, text: &str| std::fs::write(dir.join(file), text).unwrap();
    write(
        "lib.rs",
        "pub mod render;\npub mod scene;\npub use render::Renderer;\n",
    );
    write("render/mod.rs", "mod a;\nmod b;\npub use a::Renderer;\n");
    write("render/a.rs", "use super::b::B;\npub struct Renderer;\n");
    write("render/b.rs", "use super::a::Renderer;\npub struct B;\n");
    write(
        "scene/mod.rs",
        "// crate::render in a comment is no arrow\nuse crate::Renderer;\n",
    );
    let krate = Crate::load(&dir, "lib");
    let edges = krate.edges();
    let m = |s: &str| s.split("::").map(String::from).collect::<Vec<_>>();
    assert!(edges[&m("scene")].contains(&m("render::a")), "{edges:?}");
    assert!(
        edges[&m("render::a")].contains(&m("render::b")),
        "{edges:?}"
    );
    assert!(
        edges[&m("render::b")].contains(&m("render::a")),
        "{edges:?}"
    );
    assert_eq!(edges[&m("scene")].len(), 1, "{edges:?}");
    // scene sits below render: it may not use it.
    assert_eq!(
        layer_violations(&krate),
        ["scene (layer 1) uses render::a (layer 3)"]
    );
    assert_eq!(
        find_cycle(&krate),
        Some(vec![
            "render::a".into(),
            "render::b".into(),
            "render::a".into()
        ])
    );
    let _ = std::fs::remove_dir_all(&dir);
}
