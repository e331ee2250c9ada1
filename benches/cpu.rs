//! The CPU-side hot paths, measured with criterion: loading the bunny from OBJ,
//! computing vertex normals (smooth, and with a crease angle), and the CPU reference
//! rasterizer drawing the default scene small.
//!
//!     cargo bench --bench cpu

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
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

fn normal_generation(c: &mut Criterion) {
    let bunny = obj::parse_obj(&bunny_text(), Path::new("bunny.obj")).expect("parses");
    for (name, mode) in [
        ("normals: smooth, angle-weighted (bunny)", Normals::Smooth),
        ("normals: crease at 30° (bunny)", Normals::Crease(30.0)),
        ("normals: faces (bunny)", Normals::Faces),
    ] {
        c.bench_function(name, |b| {
            b.iter_batched(
                || bunny.clone(),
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

criterion_group!(
    benches,
    obj_loading,
    normal_generation,
    reference_rasterizer
);
criterion_main!(benches);
