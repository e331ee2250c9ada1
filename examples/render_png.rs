//! Renders a scene to a PNG with the shadelab library, in the fewest lines that still
//! handle errors properly.
//!
//!     cargo run --example render_png -- [SCENE.toml] [OUT.png]
//!
//! Without arguments it renders the embedded default scene (the Stanford bunny) to
//! `example.png`.

use std::path::PathBuf;

use shadelab::{PixelFormat, Renderer, RendererOptions, Scene, Validation};

fn main() -> Result<(), shadelab::Error> {
    let mut args = std::env::args().skip(1);
    let scene = match args.next() {
        Some(path) => Scene::load(path)?,
        None => Scene::default_scene()?,
    };
    let out = PathBuf::from(args.next().unwrap_or_else(|| "example.png".into()));

    // The validation layer when installed: a learner sees what a mistake in the
    // Vulkan layer would look like. Production code would leave it off.
    let mut renderer = Renderer::new(&RendererOptions {
        validation: Validation::Auto,
        ..RendererOptions::default()
    })?;
    println!("rendering on {}", renderer.adapter().name);

    // The format follows the file: 8-bit sRGB for PNG, linear float for EXR.
    let image = renderer.render(&scene, PixelFormat::for_path(&out)?)?;
    image.save(&out)?;
    println!(
        "wrote {} ({}x{})",
        out.display(),
        image.width(),
        image.height()
    );
    Ok(())
}
