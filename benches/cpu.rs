//! The CPU-side hot paths, measured with criterion: loading the bunny from OBJ (and
//! a file of 20,000 parts under as many materials),
//! computing vertex normals (smooth, and with a crease angle), the CPU reference
//! rasterizer drawing the default scene small, and PNG encoding of a 1920×1080 frame
//! at each compression level × filter of the image crate (docs/png-output.md).
//!
//!     cargo bench --bench cpu
//!     cargo bench --bench cpu -- png             # the PNG group alone
//!     SHADELAB_PNG_FRAME=frame.png cargo bench --bench cpu -- png   # another frame

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};

#[path = "../tests/common/fan.rs"]
mod fan;
use shadelab::scene::{Normals, obj};
use shadelab::{PixelFormat, Scene};

fn bunny_text() -> Vec<u8> {
    std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/bunny.obj"))
        .expect("assets/bunny.obj")
}

fn obj_loading(c: &mut Criterion) {
    let text = bunny_text();
    c.bench_function("obj: parse the bunny (3,674 triangles)", |b| {
        b.iter(|| obj::parse_obj(black_box(&text), Path::new("bunny.obj")).expect("parses"))
    });
}

/// An OBJ file of `parts` one-triangle parts, each under a material of its own, and
/// its MTL library: what a CAD export of many small pieces looks like.
fn many_materials(parts: usize) -> (Vec<u8>, Vec<u8>) {
    let mut obj = String::from("mtllib parts.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n");
    let mut mtl = String::new();
    for i in 0..parts {
        obj.push_str(&format!("usemtl m{i}\nf 1 2 3\n"));
        mtl.push_str(&format!("newmtl m{i}\nKd 0.5 0.5 0.5\n"));
    }
    (obj.into_bytes(), mtl.into_bytes())
}

fn obj_many_materials(c: &mut Criterion) {
    // Each material is looked up by name once per use: linear in the parts, where a
    // search of every material for every `usemtl` took 14 s for 50,000.
    let (obj_text, mtl_text) = many_materials(20_000);
    let read = |_: &Path, _: u64| Ok(mtl_text.clone());
    c.bench_function("obj: 20,000 parts of 20,000 materials", |b| {
        b.iter(|| {
            obj::parse_obj_model(black_box(&obj_text), Path::new("parts.obj"), &read)
                .expect("parses")
        })
    });
}

fn normal_generation(c: &mut Criterion) {
    let bunny = obj::parse_obj(&bunny_text(), Path::new("bunny.obj")).expect("parses");
    let fan =
        obj::parse_obj(fan::fan_obj(30_000).as_bytes(), Path::new("fan.obj")).expect("parses");
    for (name, mesh, mode) in [
        (
            "normals: smooth, angle-weighted (bunny)",
            &bunny,
            Normals::Smooth,
        ),
        (
            "normals: crease at 30° (bunny)",
            &bunny,
            Normals::Crease(30.0),
        ),
        ("normals: faces (bunny)", &bunny, Normals::Faces),
        // 30,000 normals at one position: k² crease tests face by face (about a
        // second), a tree of them instead (src/scene/crease.rs).
        (
            "normals: crease at 30° (a fan of 30,000 faces)",
            &fan,
            Normals::Crease(30.0),
        ),
    ] {
        c.bench_function(name, |b| {
            b.iter_batched(
                || mesh.clone(),
                |mut mesh| {
                    mesh.recompute_normals(mode);
                    mesh
                },
                criterion::BatchSize::SmallInput,
            )
        });
    }
}

fn reference_rasterizer(c: &mut Criterion) {
    let mut scene = Scene::default_scene().expect("the default scene");
    scene.image.width = 160;
    scene.image.height = 90;
    scene.image.msaa = 1;
    let mut group = c.benchmark_group("reference rasterizer");
    group.sample_size(20);
    group.bench_function("the default scene at 160x90", |b| {
        b.iter(|| {
            shadelab::reference::render(black_box(&scene), PixelFormat::LinearF32).expect("renders")
        })
    });
    group.finish();
}

/// The frame PNG encoding is measured on: `$SHADELAB_PNG_FRAME` when set (any PNG,
/// e.g. a frame of `shadelab render --size 1920x1080`), otherwise the default scene
/// drawn at 1920×1080 by the CPU reference, which draws the GPU's picture, so the
/// encoder sees the flat background, gradients and edges a real frame has.
fn png_frame() -> (u32, u32, Vec<u8>) {
    if let Some(path) = std::env::var_os("SHADELAB_PNG_FRAME") {
        let frame = image::open(&path)
            .unwrap_or_else(|e| panic!("SHADELAB_PNG_FRAME={}: {e}", Path::new(&path).display()))
            .into_rgba8();
        return (frame.width(), frame.height(), frame.into_raw());
    }
    let mut scene = Scene::default_scene().expect("the default scene");
    scene.image.width = 1920;
    scene.image.height = 1080;
    let image = shadelab::reference::render(&scene, PixelFormat::Srgb8).expect("renders");
    let shadelab::image::Pixels::Srgb8(bytes) = image.pixels() else {
        unreachable!("asked for 8-bit sRGB")
    };
    (image.width(), image.height(), bytes.clone())
}

fn png_encoding(c: &mut Criterion) {
    use image::ImageEncoder;
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};

    let (width, height, rgba) = png_frame();
    let encode = |compression, filter| {
        // Sized for the frame so growing the buffer is not part of the measurement.
        let mut out = Vec::with_capacity(rgba.len() + 1024);
        PngEncoder::new_with_quality(&mut out, compression, filter)
            .write_image(
                black_box(&rgba),
                width,
                height,
                image::ExtendedColorType::Rgba8,
            )
            .expect("encodes");
        out
    };
    let compressions = [
        ("fast", CompressionType::Fast),
        ("default", CompressionType::Default),
        ("best", CompressionType::Best),
        ("level1", CompressionType::Level(1)),
        ("uncompressed", CompressionType::Uncompressed),
    ];
    let filters = [
        ("none", FilterType::NoFilter),
        ("sub", FilterType::Sub),
        ("up", FilterType::Up),
        ("avg", FilterType::Avg),
        ("paeth", FilterType::Paeth),
        ("adaptive", FilterType::Adaptive),
    ];
    let mut group = c.benchmark_group(format!("png {width}x{height}"));
    group.sample_size(10);
    group.warm_up_time(std::time::Duration::from_millis(500));
    for (compression_name, compression) in compressions {
        for (filter_name, filter) in filters {
            // Criterion measures time only: the size each setting gives is printed once.
            let bytes = encode(compression, filter).len();
            eprintln!(
                "png {compression_name}/{filter_name}: {bytes} bytes ({:.1}% of raw RGBA)",
                100.0 * bytes as f64 / rgba.len() as f64
            );
            group.bench_function(format!("{compression_name}/{filter_name}"), |b| {
                b.iter(|| encode(compression, filter))
            });
        }
    }
    group.finish();
}

criterion_group!(
    benches,
    obj_loading,
    obj_many_materials,
    normal_generation,
    reference_rasterizer,
    png_encoding
);
criterion_main!(benches);
