//! Entry points for fuzzing: one function per target of `fuzz/fuzz_targets/`, each
//! taking the fuzzer's bytes and handing them to the code that reads that kind of
//! user input, as the renderer would. None of them may panic, whatever the bytes:
//! `tests/fuzz_corpus.rs` replays the corpus and the crashers found (`fuzz/corpus/`,
//! `fuzz/regressions/`) through them on the stable toolchain. `docs/fuzzing.md` says
//! how to run the fuzzer and what it found.
//!
//! Every function first caps one request's memory at [`MEMORY_LIMIT`] (the limit of
//! `--max-memory`, for the whole process), so that a shape or an image the limits
//! allow but the fuzzer's memory cannot hold is refused as it would be on a small
//! machine; an input that gets past the limits shows as the fuzzer running out of
//! memory.

use std::path::Path;
use std::sync::{Arc, OnceLock};

use crate::bench::scenes::{SceneInputs, SceneSpec, build, parse_count};
use crate::brdf_analysis::Subject;
use crate::scene::gltf::parse_gltf;
use crate::scene::obj::{parse_obj, parse_obj_model};
use crate::scene::{Background, ColorSpace, EnvironmentMap, Material, ParamValue, Scene};
use crate::scene::{Shape, Texture};
use crate::vk::context::ContextOptions;
use crate::vk::{Context, DeviceSelector, PipelineCache, Validation};

/// The most memory one request may take while fuzzing (see the module's notes).
pub const MEMORY_LIMIT: u64 = 16 << 20;

/// Where the scene target's scene file is said to lie: a folder that does not exist,
/// so the files it names relative to itself are not found.
const SCENE_PATH: &str = "/nonexistent/shadelab-fuzz/scene.toml";

/// Splits the OBJ target's input into the OBJ text, its MTL library and the image its
/// maps name.
const PART_SEPARATOR: u8 = 0;

/// The most texels of a decoded image whose environment map is made (its mip chain
/// is made on the CPU, 16 bytes a texel): larger ones would slow the fuzzer down.
const MAX_ENVIRONMENT_TEXELS: u64 = 1 << 18;

fn limit_memory() {
    crate::memory::set_limit(Some(MEMORY_LIMIT));
}

/// A scene file: its text parsed (and the shapes it names built), then checked.
pub fn scene_file(data: &[u8]) {
    limit_memory();
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(scene) = Scene::from_toml(text, SCENE_PATH) {
        let _ = scene.check();
    }
}

/// An OBJ file and the MTL library and image it names: the input's parts up to the
/// first and second NUL byte, then the rest. Every library the OBJ text names
/// (`mtllib`, a name ending in `.mtl`) reads the second part, every image its
/// materials name the third.
pub fn obj_mtl(data: &[u8]) {
    limit_memory();
    let mut parts = data.splitn(3, |&b| b == PART_SEPARATOR);
    let obj = parts.next().unwrap_or_default();
    let mtl = parts.next().unwrap_or_default();
    let image = parts.next().unwrap_or_default();
    let path = Path::new("fuzz.obj");
    let read = |file: &Path, limit: u64| {
        let is_mtl = file
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("mtl"));
        let bytes = if is_mtl { mtl } else { image };
        if bytes.len() as u64 > limit {
            return Err(std::io::Error::other("over the limit"));
        }
        Ok(bytes.to_vec())
    };
    let _ = parse_obj(obj, path);
    let _ = parse_obj_model(obj, path, &read);
}

/// A glTF file and the buffer and image it names: a GLB file alone when the input
/// starts with GLB's magic `glTF` (its binary chunk may hold any byte); otherwise
/// the JSON up to the first NUL byte, then the bytes every buffer URI naming a file
/// reads (up to the second), then those every image URI reads. A model that loads is
/// also merged, as `--mesh` draws it.
pub fn gltf(data: &[u8]) {
    limit_memory();
    let (document, buffer, image) = if data.starts_with(b"glTF") {
        (data, &[][..], &[][..])
    } else {
        let mut parts = data.splitn(3, |&b| b == PART_SEPARATOR);
        (
            parts.next().unwrap_or_default(),
            parts.next().unwrap_or_default(),
            parts.next().unwrap_or_default(),
        )
    };
    let read = |file: &Path, limit: u64| {
        let is_image = file.extension().is_some_and(|e| {
            ["png", "jpg", "jpeg"]
                .iter()
                .any(|x| e.eq_ignore_ascii_case(x))
        });
        let bytes = if is_image { image } else { buffer };
        if bytes.len() as u64 > limit {
            return Err(std::io::Error::other("over the limit"));
        }
        Ok(bytes.to_vec())
    };
    if let Ok(model) = parse_gltf(document, Path::new("fuzz.gltf"), &read) {
        let _ = model.merged_mesh().validate();
    }
}

/// One line of text through each parser of the command line's specs: a shape
/// (`--mesh`, and built when small), a benchmark scene (`bench -b`, `--scene`), a
/// material of `shadelab brdf`, a `--param` on a material, and a count.
pub fn specs(data: &[u8]) {
    limit_memory();
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(Some(shape)) = Shape::parse(text) {
        let _ = shape.build(text);
    }
    if let Ok(spec) = text.parse::<SceneSpec>() {
        let _ = (spec.duration(), spec.frames(), spec.to_string());
        // Built as `bench` builds it (a scene file's spec names no file that exists),
        // on the default scene, small.
        if let Ok(base) = bench_base() {
            let _ = build(&spec, &SceneInputs::new(base.clone(), (16, 16), 1));
        }
    }
    if let Ok(spec) = SceneSpec::scene_file(text) {
        let _ = (spec.duration(), spec.frames());
    }
    let _ = text.parse::<Subject>();
    if let Ok((key, value)) = ParamValue::assignment(text) {
        let mut material = Material::default();
        if material.set(&key, value).is_ok() {
            let _ = material.check();
        }
    }
    let _ = parse_count(text);
}

/// The default scene, read once: the base of the benchmark's scenes.
fn bench_base() -> Result<&'static Scene, ()> {
    static BASE: OnceLock<Option<Scene>> = OnceLock::new();
    BASE.get_or_init(|| Scene::default_scene().ok())
        .as_ref()
        .ok_or(())
}

/// An image file decoded as a texture, within the limits; a small one then becomes
/// an environment map, sampled.
pub fn texture(data: &[u8]) {
    limit_memory();
    let Ok(texture) = Texture::decode(data, Path::new("fuzz"), ColorSpace::Srgb) else {
        return;
    };
    if u64::from(texture.width) * u64::from(texture.height) <= MAX_ENVIRONMENT_TEXELS {
        let background = Background::Map(EnvironmentMap::new(Arc::new(texture), 1.0));
        let _ = background.check();
        for direction in [
            glam::Vec3::Y,
            glam::Vec3::NEG_Z,
            glam::Vec3::new(1.0, -2.0, 0.5),
        ] {
            let _ = background.radiance(direction);
        }
    }
}

/// A pipeline-cache file, as the renderer hands it to the driver: with an odd first
/// byte, the rest follows a header of this device's (which the fuzzer could hardly
/// guess), so that the driver reads it; with an even one, the rest alone. The cache
/// is then read back, as saving it does. Needs a Vulkan device (lavapipe), opened
/// once, without validation.
pub fn pipeline_cache(data: &[u8]) {
    static CONTEXT: OnceLock<Arc<Context>> = OnceLock::new();
    let ctx = CONTEXT.get_or_init(|| {
        let options = ContextOptions {
            device: DeviceSelector::Auto,
            validation: Validation::Off,
            ..ContextOptions::default()
        };
        Context::new(&options)
            .unwrap_or_else(|e| panic!("the pipeline-cache target needs a Vulkan device: {e}"))
    });
    let Some((&flag, rest)) = data.split_first() else {
        return;
    };
    let blob = if flag % 2 == 1 {
        let mut blob = crate::vk::pipeline::cache_header(ctx.adapter());
        blob.extend_from_slice(rest);
        blob
    } else {
        rest.to_vec()
    };
    if let Ok(cache) = PipelineCache::new(ctx, &blob) {
        let _ = cache.data();
    }
}
