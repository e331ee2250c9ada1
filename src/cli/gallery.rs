//! `shadelab gallery`: every figure of the lecture rendered to PNG files, with an
//! `index.html` that shows each beside its caption, its explanation and the
//! `shadelab render` command that drew it. The figures are listed in
//! `assets/gallery/gallery.toml`; each image is one command line over a scene file in
//! `assets/`, parsed and rendered exactly as `shadelab render` would. A picture may
//! instead be magnified (each pixel a cell, for a figure about pixels) or be a
//! diagram of how the CPU reference draws that scene (the rasterization figure, an
//! SVG drawn from the reference rasterizer's spans).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context as _, Result, bail};
use clap::Parser;
use serde::Deserialize;
use shadelab::{PixelFormat, Renderer, RendererOptions, Scene};

use super::common::say;

/// Render every figure of the lecture and an index.html showing them. Example:
///   shadelab gallery --out gallery && xdg-open gallery/index.html
#[derive(Debug, clap::Args)]
#[command(verbatim_doc_comment)]
pub struct GalleryArgs {
    /// The folder to write the pictures and index.html into (created if missing; one
    /// that exists must be empty or an earlier gallery, which is replaced whole).
    /// Example: --out gallery
    #[arg(short, long, value_name = "DIR", default_value = "gallery")]
    out: PathBuf,

    /// The repository root the figures' scene files are found under (its assets/);
    /// by default the current folder if it has assets/gallery, else the source tree
    /// this binary was built from. Example: --root ~/src/shadelab
    #[arg(long, value_name = "DIR")]
    root: Option<PathBuf>,

    /// Render every picture at this size instead of its own (small for a quick look);
    /// the rasterization figure keeps its own, since its pixels are what it shows.
    /// Example: --size 160x120
    #[arg(long, value_name = "WIDTHxHEIGHT", allow_hyphen_values = true, value_parser = super::common::parse_size)]
    size: Option<(u32, u32)>,

    /// Only the figures with these ids (repeatable). Example: --only cut-off
    #[arg(long, value_name = "ID")]
    only: Vec<String>,
}

/// `assets/gallery/gallery.toml`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Manifest {
    title: String,
    intro: String,
    figure: Vec<Figure>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Figure {
    id: String,
    title: String,
    text: String,
    images: Vec<Picture>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Picture {
    caption: String,
    /// `shadelab render` arguments, separated by spaces (no quoting).
    args: String,
    /// Each pixel drawn as a cell this many pixels wide (with the grid between the
    /// cells); the picture keeps its scene's size, whatever `--size` says.
    magnify: Option<u32>,
    /// Instead of the render, a diagram of how the CPU reference draws the scene
    /// (each pixel a cell `magnify` wide, `raster_figure::CELL` by default; the scene's
    /// own size).
    diagram: Option<Diagram>,
}

/// The diagrams a picture can be.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "kebab-case")]
enum Diagram {
    /// The scanline algorithm over the scene's triangles (`shadelab::raster_figure`).
    Rasterization,
}

/// A picture drawn, ready to be written.
enum Drawn {
    Png(shadelab::Image),
    Svg(shadelab::raster_figure::Svg),
}

/// `shadelab render ARGS`, parsed as the render command parses its flags.
#[derive(Debug, Parser)]
#[command(no_binary_name = true)]
struct RenderLine {
    #[command(flatten)]
    args: super::render::RenderArgs,
}

/// One picture written.
struct Rendered {
    file: String,
    width: u32,
    height: u32,
}

pub fn gallery(args: &GalleryArgs, options: RendererOptions) -> Result<()> {
    let root = match &args.root {
        Some(root) => root.clone(),
        None if Path::new("assets/gallery/gallery.toml").is_file() => PathBuf::from("."),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")),
    };
    let manifest_path = root.join("assets/gallery/gallery.toml");
    let text = std::fs::read_to_string(&manifest_path).with_context(|| {
        format!(
            "cannot read {}; give the repository with --root",
            manifest_path.display()
        )
    })?;
    let manifest: Manifest = toml::from_str(&text)
        .with_context(|| format!("{} is not a gallery manifest", manifest_path.display()))?;
    for id in &args.only {
        if !manifest.figure.iter().any(|f| &f.id == id) {
            bail!(
                "no figure `{id}`; the figures are {}",
                manifest
                    .figure
                    .iter()
                    .map(|f| f.id.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
    }
    let figures: Vec<&Figure> = manifest
        .figure
        .iter()
        .filter(|f| args.only.is_empty() || args.only.contains(&f.id))
        .collect();
    if let Some(parent) = args.out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)
            .with_context(|| format!("cannot create {}", parent.display()))?;
    }
    refuse_to_replace_other_files(&args.out)?;
    let mut renderer = Renderer::new(&options)?;
    super::common::warn_if_software(renderer.adapter());
    let count: usize = figures.iter().map(|f| f.images.len()).sum();
    // Built aside and put in place whole: a failed or interrupted gallery leaves the
    // folder as it was.
    let io_error = |e: std::io::Error| {
        anyhow::Error::from(e).context(format!("cannot write the gallery {}", args.out.display()))
    };
    shadelab::atomic::write_dir(&args.out, io_error, |dir| {
        let bar = super::common::progress_bar(count as u64);
        let mut rendered: Vec<Vec<Rendered>> = Vec::new();
        for figure in &figures {
            let mut pictures = Vec::new();
            for (k, picture) in figure.images.iter().enumerate() {
                bar.set_message(format!("{} {}", figure.id, k + 1));
                let drawn =
                    draw_picture(&mut renderer, &root, picture, args.size).with_context(|| {
                        format!(
                            "figure `{}`, picture {}: `{}`",
                            figure.id,
                            k + 1,
                            picture.args
                        )
                    })?;
                pictures.push(match drawn {
                    Drawn::Png(image) => {
                        let file = format!("{}-{}.png", figure.id, k + 1);
                        image.save(dir.join(&file))?;
                        Rendered {
                            file,
                            width: image.width(),
                            height: image.height(),
                        }
                    }
                    Drawn::Svg(svg) => {
                        let file = format!("{}-{}.svg", figure.id, k + 1);
                        super::common::write_text(&dir.join(&file), &svg.text)?;
                        Rendered {
                            file,
                            width: svg.width,
                            height: svg.height,
                        }
                    }
                });
                bar.inc(1);
            }
            rendered.push(pictures);
        }
        bar.finish_and_clear();
        super::common::validation_verdict(&renderer.validation_log())?;
        super::common::write_text(
            &dir.join("index.html"),
            &page(&manifest, &figures, &rendered),
        )
    })?;
    let index = args.out.join("index.html");
    say!(
        "wrote {} pictures of {} figures and {} on {}",
        count,
        figures.len(),
        index.display(),
        renderer.adapter().name
    );
    Ok(())
}

/// The gallery replaces its folder whole: refuses a folder that holds anything but a
/// gallery's own files (`index.html`, `FIGURE-N.png`, `FIGURE-N.svg`), and a file,
/// before anything is rendered, so that no one's files are removed with an old gallery.
fn refuse_to_replace_other_files(out: &Path) -> Result<()> {
    let metadata = match std::fs::symlink_metadata(out) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => bail!("{}: {e}", out.display()),
        Ok(m) => m,
    };
    if !metadata.is_dir() {
        bail!(
            "{} exists and is not a folder; the gallery is a folder of its own: give a new name",
            out.display()
        );
    }
    let is_gallery_file = |name: &str| {
        name == "index.html"
            || name
                .strip_suffix(".png")
                .or_else(|| name.strip_suffix(".svg"))
                .and_then(|n| n.rsplit_once('-'))
                .is_some_and(|(id, k)| {
                    !id.is_empty() && !k.is_empty() && k.bytes().all(|b| b.is_ascii_digit())
                })
    };
    let entries =
        std::fs::read_dir(out).with_context(|| format!("cannot read {}", out.display()))?;
    for entry in entries {
        let entry = entry.with_context(|| format!("cannot read {}", out.display()))?;
        let name = entry.file_name();
        let name = name.to_string_lossy();
        let is_file = entry.file_type().is_ok_and(|t| t.is_file());
        if !(is_file && is_gallery_file(&name)) {
            bail!(
                "{} holds `{name}`, which is not a gallery's; the gallery replaces the whole \
                 folder, so give a new or empty folder, or an earlier gallery's",
                out.display()
            );
        }
    }
    Ok(())
}

/// Draws one picture: its command line rendered (and magnified), or the diagram of
/// its scene. `size` replaces the size of a plain render only.
fn draw_picture(
    renderer: &mut Renderer,
    root: &Path,
    picture: &Picture,
    size: Option<(u32, u32)>,
) -> Result<Drawn> {
    let keeps_its_size = picture.magnify.is_some() || picture.diagram.is_some();
    let scene = picture_scene(root, picture, size.filter(|_| !keeps_its_size))?;
    if let Some(Diagram::Rasterization) = picture.diagram {
        let trace = shadelab::raster_figure::trace(&scene)?;
        let cell = picture.magnify.unwrap_or(shadelab::raster_figure::CELL);
        return Ok(Drawn::Svg(shadelab::raster_figure::svg(&trace, cell)?));
    }
    let image = renderer.render(&scene, PixelFormat::Srgb8)?;
    Ok(Drawn::Png(match picture.magnify {
        Some(cell) => shadelab::raster_figure::magnify(&image, cell)?,
        None => image,
    }))
}

/// Parses one picture's command line, with paths from `root`, and loads its scene.
fn picture_scene(root: &Path, picture: &Picture, size: Option<(u32, u32)>) -> Result<Scene> {
    let mut line = RenderLine::try_parse_from(picture.args.split_whitespace())
        .map_err(|e| anyhow::anyhow!("{}", e.render().to_string().trim()))?;
    let args = &mut line.args.scene;
    // Scene, mesh and image files are named from the repository's root.
    for path in [
        &mut args.file,
        &mut args.environment,
        &mut args.backdrop,
        &mut args.texture,
    ]
    .into_iter()
    .flatten()
    {
        *path = root.join(&*path);
    }
    if let Some(mesh) = &mut args.mesh
        && shadelab::scene::Shape::parse(mesh)
            .map_err(anyhow::Error::msg)?
            .is_none()
    {
        *mesh = root.join(&*mesh).to_string_lossy().into_owned();
    }
    if size.is_some() {
        args.size = size;
    }
    args.load_scene()
}

/// The index page: every figure with its pictures, captions and commands, and a check
/// that runs when the page loads: every picture must have loaded at its size (the
/// page's title and `data-check` say whether they did).
fn page(manifest: &Manifest, figures: &[&Figure], rendered: &[Vec<Rendered>]) -> String {
    let mut html = String::new();
    let _ = write!(
        html,
        "<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>{title}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n\
         <h1>{title}</h1>\n<p class=\"intro\">{intro}</p>\n<nav>",
        title = escape(&manifest.title),
        intro = prose(&manifest.intro),
    );
    for figure in figures {
        let _ = write!(
            html,
            "<a href=\"#{}\">{}</a> ",
            escape(&figure.id),
            escape(&figure.title)
        );
    }
    html.push_str("</nav>\n");
    for (figure, pictures) in figures.iter().zip(rendered) {
        let _ = write!(
            html,
            "<section id=\"{id}\">\n<h2>{title}</h2>\n<p>{text}</p>\n<div class=\"row\">\n",
            id = escape(&figure.id),
            title = escape(&figure.title),
            text = prose(&figure.text),
        );
        for (picture, image) in figure.images.iter().zip(pictures) {
            let command = format!("<code>shadelab render {}</code>", escape(&picture.args));
            let how = match (picture.diagram, picture.magnify) {
                (Some(Diagram::Rasterization), _) => format!(
                    "the spans <code>reference::raster::scan</code> walks over the triangles of \
                     {command}"
                ),
                (None, Some(cell)) => format!("{command}, each pixel magnified {cell}×"),
                (None, None) => command,
            };
            let _ = writeln!(
                html,
                "<figure{style}><img src=\"{file}\" width=\"{w}\" height=\"{h}\" data-width=\"{w}\" \
                 data-height=\"{h}\" alt=\"{caption}\"><figcaption>{caption}<br>\
                 {how}</figcaption></figure>",
                style = if image.width > WIDEST_FIGURE {
                    format!(" style=\"max-width:{}px\"", image.width)
                } else {
                    String::new()
                },
                file = escape(&image.file),
                w = image.width,
                h = image.height,
                caption = escape(&picture.caption),
            );
        }
        html.push_str("</div>\n</section>\n");
    }
    html.push_str(CHECK_SCRIPT);
    html.push_str("</body>\n</html>\n");
    html
}

/// A paragraph of the manifest: escaped, with `backquoted` spans as code.
fn prose(text: &str) -> String {
    escape(text.trim())
        .split('`')
        .enumerate()
        .map(|(i, part)| {
            if i % 2 == 1 {
                format!("<code>{part}</code>")
            } else {
                part.to_owned()
            }
        })
        .collect()
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The widest picture the style's figures hold; a wider one's figure is as wide as
/// the picture.
const WIDEST_FIGURE: u32 = 330;

const STYLE: &str = "body{font-family:sans-serif;max-width:1400px;margin:2em auto;padding:0 1em;\
color:#222;background:#fafafa}h2{margin-top:2em}p{max-width:60em;line-height:1.45}\
nav a{margin-right:1em;white-space:nowrap}.row{display:flex;flex-wrap:wrap;gap:1em}\
figure{margin:0;max-width:330px}figcaption{font-size:0.85em;margin-top:0.3em}\
code{font-size:0.85em;color:#555;word-break:break-all}img{display:block;background:#ddd}";

/// Sets the title and `data-check` of the page once everything has loaded:
/// `GALLERY-CHECK OK n` when every picture loaded at the size it was written at,
/// else `GALLERY-CHECK FAILED` with the pictures that did not.
const CHECK_SCRIPT: &str = r#"<script>
window.addEventListener('load', () => {
  const pictures = Array.from(document.images);
  const bad = pictures.filter(p => !(p.complete && p.naturalWidth === Number(p.dataset.width)
                                       && p.naturalHeight === Number(p.dataset.height)));
  const verdict = bad.length === 0
    ? 'GALLERY-CHECK OK ' + pictures.length
    : 'GALLERY-CHECK FAILED ' + bad.map(p => p.getAttribute('src') + ' (' + p.naturalWidth + 'x' + p.naturalHeight + ')').join(' ');
  document.body.dataset.check = verdict;
  document.title = verdict;
});
</script>
"#;
