//! Writes the assets shadelab makes itself (their provenance is in assets/README.md):
//!
//! - `assets/textures/checker.png`: an 8×8 checker, 256×256 texels, with a red corner
//!   square so the texture's orientation shows (u = 0, v = 0 at the top left);
//! - `assets/textures/stencil.png`: a white disc on transparent texels, for the decal
//!   and over modes;
//! - `assets/environments/sky.exr`: an equirectangular procedural sky in linear
//!   radiance, with a sun brighter than 1, for the environment and reflections;
//! - `assets/models/crate.obj` and `crate.mtl`: a cube with texture coordinates and
//!   two materials, the checker on its sides and plain paint on top and bottom.
//!
//!     cargo run --release --example make_assets
//!
//! The output is committed; run this again only to change it.

use std::f32::consts::PI;
use std::fmt::Write as _;
use std::path::Path;

use glam::Vec3;
use shadelab::scene::Shape;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
    for dir in ["textures", "environments", "models"] {
        std::fs::create_dir_all(root.join(dir))?;
    }
    checker().save(root.join("textures/checker.png"))?;
    stencil().save(root.join("textures/stencil.png"))?;
    sky().save(root.join("environments/sky.exr"))?;
    let (obj, mtl) = crate_model();
    std::fs::write(root.join("models/crate.obj"), obj)?;
    std::fs::write(root.join("models/crate.mtl"), mtl)?;
    println!("wrote the assets under {}", root.display());
    Ok(())
}

fn checker() -> image::RgbaImage {
    image::RgbaImage::from_fn(256, 256, |x, y| {
        let (cx, cy) = (x / 32, y / 32);
        if cx == 0 && cy == 0 {
            image::Rgba([200, 30, 30, 255])
        } else if (cx + cy) % 2 == 0 {
            image::Rgba([235, 225, 200, 255])
        } else {
            image::Rgba([60, 70, 90, 255])
        }
    })
}

fn stencil() -> image::RgbaImage {
    image::RgbaImage::from_fn(128, 128, |x, y| {
        let d = ((x as f32 + 0.5 - 64.0).powi(2) + (y as f32 + 0.5 - 64.0).powi(2)).sqrt();
        let alpha = (1.0 - (d - 44.0).clamp(0.0, 1.0)) * 255.0;
        image::Rgba([255, 255, 255, alpha as u8])
    })
}

/// Zenith blue to a pale horizon, dark ground, and a sun disc of radiance 20 at 35°
/// elevation, behind and to the right of a camera that looks along −Z (so scenes lit
/// by it are lit from the front): towards (0.47, 0.57, 0.67).
fn sky() -> image::Rgba32FImage {
    let (width, height) = (256u32, 128u32);
    let sun = Vec3::new(0.47, 0.57, 0.67).normalize();
    image::Rgba32FImage::from_fn(width, height, |x, y| {
        // The inverse of equirect_uv (src/scene/environment.rs) at the texel centre.
        let u = (x as f32 + 0.5) / width as f32;
        let v = (y as f32 + 0.5) / height as f32;
        let (phi, theta) = ((u - 0.5) * 2.0 * PI, v * PI);
        let d = Vec3::new(
            theta.sin() * phi.sin(),
            theta.cos(),
            -theta.sin() * phi.cos(),
        );
        let c = if d.y >= 0.0 {
            Vec3::new(0.7, 0.8, 0.95).lerp(Vec3::new(0.12, 0.25, 0.6), d.y.powf(0.6))
        } else {
            Vec3::new(0.35, 0.3, 0.25).lerp(Vec3::new(0.08, 0.07, 0.06), (-d.y).powf(0.5))
        };
        let c = if d.dot(sun) > 3f32.to_radians().cos() {
            Vec3::splat(20.0)
        } else {
            c
        };
        image::Rgba([c.x, c.y, c.z, 1.0])
    })
}

/// The cube shape's faces, written as OBJ with the sides in `wood` (the checker) and
/// the top and bottom in `paint`.
fn crate_model() -> (String, String) {
    let cube = Shape::Cube { size: 1.0 }.mesh();
    let mut obj = String::from(
        "# A crate: the unit cube with a checker on its sides and paint on top and bottom.\n\
         # Written by examples/make_assets.rs.\nmtllib crate.mtl\no crate\n",
    );
    for v in &cube.vertices {
        let [x, y, z] = v.position;
        writeln!(obj, "v {x} {y} {z}").ok();
    }
    for v in &cube.vertices {
        // OBJ's v grows upwards, shadelab's downwards.
        writeln!(obj, "vt {} {}", v.uv[0], 1.0 - v.uv[1]).ok();
    }
    for v in &cube.vertices {
        let [x, y, z] = v.normal;
        writeln!(obj, "vn {x} {y} {z}").ok();
    }
    let mut current = "";
    for t in cube.indices.chunks_exact(3) {
        let up = cube.vertices[t[0] as usize].normal[1].abs() > 0.5;
        let material = if up { "paint" } else { "wood" };
        if material != current {
            writeln!(obj, "usemtl {material}").ok();
            current = material;
        }
        let corner = |i: u32| format!("{0}/{0}/{0}", i + 1);
        writeln!(obj, "f {} {} {}", corner(t[0]), corner(t[1]), corner(t[2])).ok();
    }
    let mtl = "# Materials of crate.obj. Written by examples/make_assets.rs.\n\
               newmtl wood\nKa 0.9 0.9 0.9\nKd 0.9 0.9 0.9\nKs 0.2 0.2 0.2\nNs 24\nd 1\nmap_Kd ../textures/checker.png\n\n\
               newmtl paint\nKa 0.6 0.15 0.1\nKd 0.6 0.15 0.1\nKs 0.5 0.5 0.5\nNs 64\nd 1\n"
        .to_owned();
    (obj, mtl)
}
