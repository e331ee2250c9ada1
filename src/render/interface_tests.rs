//! The shader interface, field by field: the Rust side of every shader-visible struct
//! (src/render/gpu_types.rs), built through its real constructors with a distinct value
//! in every field, is uploaded and read back through `shaders/interface_probe.comp`,
//! which copies every field as scene.glsl declares it. Each word read must be the
//! value the test computes from the scene, camera, lights, materials and transforms it
//! started from, so a field moved, retyped or dropped on one side only fails, naming
//! the field (and whose value it read instead).
//!
//! A second test reads the layout glslang gave those declarations from the probe's
//! SPIR-V (offsets and strides) and compares it with the Rust structs' sizes and with
//! the field lists below: it needs no device.

use std::collections::{BTreeMap, HashMap};
use std::sync::Arc;

use crate::render::gpu_types::{DrawConstants, FrameUniforms, GpuLight, GpuMaterial, GpuObject};
use crate::render::shadows::{ShadowLayout, ShadowSlot};
use crate::render::variant::{FixedEnvironment, FixedLights, FixedMaterial};
use crate::scene::{
    AlphaMode, Attenuation, Background, Brdf, Camera, ColorSpace, EnvironmentMap, ImageSettings,
    Light, LightKind, MAX_LIGHTS, Material, NormalMap, OcclusionMap, Sky, Texture, TextureMap,
};
use crate::shader_interface as si;
use crate::vk::{
    Binding, ComputePipeline, Context, DescriptorPool, DescriptorSetLayout, GpuBuffer, InUse,
    PipelineCache, PipelineLayout, SubmissionRing, Write,
};
use crate::{Scene, shaders};
use ash::vk;
use glam::{Mat3, Mat4, Vec3};
use gpu_allocator::MemoryLocation;

/// `PROBE_BINDING` and `PROBE_OBJECTS` of interface_probe.comp, and the one material
/// the probe reads (the draw's uniform block).
const PROBE_BINDING: u32 = 15;
const PROBE_OBJECTS: usize = 3;
const PROBE_MATERIALS: usize = 1;
/// Words the probe's output buffer holds: more than it writes, so a probe that copies
/// more than expected shows as a wrong count rather than writing out of bounds.
const PROBE_CAPACITY: usize = 4096;

// ---------------------------------------------------------------------------------
// What each field must hold, computed from the inputs.

/// A field's value as the shader sees it.
#[derive(Debug, Clone, Copy)]
enum Value {
    Uint(u32),
    Int(i32),
    Float(f32),
    Vec3(Vec3),
    /// Column-major: the shader's m[c][r] is column c, row r.
    Mat4(Mat4),
}

impl Value {
    /// The 32-bit words, in memory order, each with its suffix to the field's name.
    fn words(self) -> Vec<(String, u32)> {
        match self {
            Value::Uint(u) => vec![(String::new(), u)],
            Value::Int(i) => vec![(String::new(), i as u32)],
            Value::Float(f) => vec![(String::new(), f.to_bits())],
            Value::Vec3(v) => ["x", "y", "z"]
                .iter()
                .zip(v.to_array())
                .map(|(c, f)| (format!(".{c}"), f.to_bits()))
                .collect(),
            Value::Mat4(m) => (0..4)
                .flat_map(|c| (0..4).map(move |r| (format!("[{c}][{r}]"), m.col(c)[r].to_bits())))
                .collect(),
        }
    }
}

/// The fields of one struct in GLSL declaration order: (name, value).
type Fields = Vec<(&'static str, Value)>;

/// `Light` of scene.glsl for `light` in an image of `exposure`, or for an unused slot
/// (`None`), which is zeroed.
fn light_fields(light: Option<&Light>, shadow: Option<ShadowSlot>, exposure: f32) -> Fields {
    let Some(light) = light else {
        return vec![
            ("position", Value::Vec3(Vec3::ZERO)),
            ("kind", Value::Uint(0)),
            ("direction", Value::Vec3(Vec3::ZERO)),
            ("spot_cos_cutoff", Value::Float(0.0)),
            ("radiance", Value::Vec3(Vec3::ZERO)),
            ("spot_exponent", Value::Float(0.0)),
            ("attenuation", Value::Vec3(Vec3::ZERO)),
            ("shadow_tile", Value::Int(0)),
            ("shadow_matrix", Value::Mat4(Mat4::ZERO)),
        ];
    };
    let (kind, position, direction, cos_cutoff, exponent) = match light.kind {
        LightKind::Point { position } => (si::LIGHT_POINT, position, Vec3::ZERO, 0.0, 0.0),
        LightKind::Directional { direction } => (
            si::LIGHT_DIRECTIONAL,
            Vec3::ZERO,
            direction.normalize(),
            0.0,
            0.0,
        ),
        LightKind::Spot {
            position,
            direction,
            cutoff_degrees,
            exponent,
        } => (
            si::LIGHT_SPOT,
            position,
            direction.normalize(),
            cutoff_degrees.to_radians().cos(),
            exponent,
        ),
    };
    let a = light.attenuation;
    vec![
        ("position", Value::Vec3(position)),
        ("kind", Value::Uint(kind)),
        ("direction", Value::Vec3(direction)),
        ("spot_cos_cutoff", Value::Float(cos_cutoff)),
        // Lj = colour × intensity (src/scene/light.rs), scaled by the exposure.
        (
            "radiance",
            Value::Vec3(light.color * light.intensity * exposure),
        ),
        ("spot_exponent", Value::Float(exponent)),
        ("attenuation", Value::Vec3(Vec3::new(a.k0, a.k1, a.k2))),
        (
            "shadow_tile",
            Value::Int(shadow.map_or(-1, |s| s.tile as i32)),
        ),
        (
            "shadow_matrix",
            Value::Mat4(shadow.map_or(Mat4::IDENTITY, |s| s.view_projection)),
        ),
    ]
}

/// `FrameUniforms` of scene.glsl, its own fields (`lights` apart).
fn frame_fields(scene: &Scene, camera: &Camera, shadows: &ShadowLayout) -> Fields {
    let image = &scene.image;
    let aspect = image.width as f32 / image.height as f32;
    let view_proj = camera.projection(aspect) * camera.view();
    let (mut background, mut intensity) = (Vec3::ZERO, 1.0);
    let mut sky = Sky {
        zenith: Vec3::ZERO,
        horizon: Vec3::ZERO,
        ground: Vec3::ZERO,
    };
    match &image.background {
        Background::Color(c) => background = *c,
        Background::Sky(s) => sky = *s,
        Background::Map(map) => intensity = map.intensity,
    }
    vec![
        ("view_proj", Value::Mat4(view_proj)),
        ("inverse_view_proj", Value::Mat4(view_proj.inverse())),
        ("camera_position", Value::Vec3(camera.position)),
        ("exposure", Value::Float(image.exposure)),
        (
            "camera_forward",
            Value::Vec3((camera.target - camera.position).normalize()),
        ),
        ("near", Value::Float(camera.near)),
        ("background_color", Value::Vec3(background)),
        ("far", Value::Float(camera.far)),
        ("sky_zenith", Value::Vec3(sky.zenith)),
        ("environment_intensity", Value::Float(intensity)),
        ("sky_horizon", Value::Vec3(sky.horizon)),
        ("shadow_map_size", Value::Float(shadows.tile_size as f32)),
        ("sky_ground", Value::Vec3(sky.ground)),
        ("shadow_atlas_columns", Value::Uint(shadows.columns)),
    ]
}

/// `Object` of scene.glsl for a model matrix.
fn object_fields(model: Mat4) -> Fields {
    // The inverse transpose of the upper 3×3, in the upper 3×3 of a mat4.
    let normal = Mat3::from_mat4(model).inverse().transpose();
    vec![
        ("model", Value::Mat4(model)),
        ("normal_matrix", Value::Mat4(Mat4::from_mat3(normal))),
    ]
}

/// `Material` of material.glsl, lit by `ambient_light` (La × exposure).
fn material_fields(m: &Material, ambient_light: Vec3) -> Fields {
    vec![
        ("ambient_term", Value::Vec3(m.ambient * ambient_light)),
        ("shininess", Value::Float(m.shininess)),
        ("diffuse", Value::Vec3(m.diffuse)),
        ("sigma", Value::Float(m.sigma)),
        ("specular", Value::Vec3(m.specular)),
        ("roughness", Value::Float(m.roughness)),
        ("metallic", Value::Float(m.metallic)),
        ("f0", Value::Float(m.f0)),
        ("alpha_x", Value::Float(m.alpha_x)),
        ("alpha_y", Value::Float(m.alpha_y)),
        ("ior", Value::Float(m.ior)),
        ("opacity", Value::Float(m.opacity)),
        ("_pad0", Value::Float(0.0)),
        ("_pad1", Value::Float(0.0)),
        ("emissive", Value::Vec3(m.emissive)),
        (
            "normal_scale",
            Value::Float(m.normal_map.as_ref().map_or(1.0, |n| n.scale)),
        ),
        (
            "occlusion_strength",
            Value::Float(m.occlusion_map.as_ref().map_or(0.0, |o| o.strength)),
        ),
        (
            "alpha_cutoff",
            Value::Float(match m.alpha_mode {
                AlphaMode::Mask { cutoff } => cutoff,
                _ => 0.0,
            }),
        ),
        ("_pad2", Value::Float(0.0)),
        ("_pad3", Value::Float(0.0)),
    ]
}

/// A 1×1 map, for the parameters that come with one (only the parameters reach the
/// uniform block the probe reads).
fn probe_map() -> TextureMap {
    TextureMap {
        texture: std::sync::Arc::new(
            Texture::from_rgba8("probe", 1, 1, vec![128; 4], ColorSpace::Linear).unwrap(),
        ),
        sampling: Default::default(),
    }
}

/// `DrawConstants` of scene.glsl.
fn draw_fields(d: &DrawConstants) -> Fields {
    vec![
        ("object_index", Value::Uint(d.object_index)),
        ("material_index", Value::Uint(d.material_index)),
        ("shadow_light", Value::Uint(d.shadow_light)),
    ]
}

// ---------------------------------------------------------------------------------
// The inputs: a distinct value in every field.

/// Distinct, unround values in (0.05, 1.05): the fractional parts of k·φ for k = 1, 2, …
/// (no two alike; the test checks that no two fields expect the same word).
struct Sentinels(u32);

impl Sentinels {
    fn float(&mut self) -> f32 {
        self.0 += 1;
        let golden = 0.618_034_f64;
        ((self.0 as f64 * golden).fract() + 0.05) as f32
    }

    fn vec3(&mut self) -> Vec3 {
        Vec3::new(self.float(), self.float(), self.float())
    }

    /// A matrix of 16 distinct entries, invertible (its diagonal dominates).
    fn mat4(&mut self) -> Mat4 {
        let mut cols = [0.0; 16];
        for (i, e) in cols.iter_mut().enumerate() {
            let v = self.float();
            *e = if i % 5 == 0 { 2.0 + v } else { v / 2.0 };
        }
        Mat4::from_cols_array(&cols)
    }
}

/// One frame's worth of inputs.
struct Case {
    name: &'static str,
    scene: Scene,
    camera: Camera,
    lights: Vec<Light>,
    shadows: ShadowLayout,
    transforms: Vec<Mat4>,
    materials: Vec<Material>,
    draw: DrawConstants,
}

fn case(name: &'static str, background: Background, light_count: usize, s: &mut Sentinels) -> Case {
    let scene = Scene {
        image: ImageSettings {
            width: 320,
            height: 200,
            background,
            exposure: s.float(),
            ..ImageSettings::default()
        },
        camera: None,
        ambient_light: s.vec3(),
        lights: None,
        materials: Vec::new(),
        objects: Vec::new(),
    };
    let camera = Camera {
        position: s.vec3() * Vec3::new(1.0, 2.0, 5.0),
        target: -s.vec3(),
        // Tilted, so that no entry of the view-projection matrix is zero.
        up: Vec3::new(0.15, 1.0, -0.2),
        fov_y_degrees: 40.0 + s.float(),
        near: s.float() / 4.0,
        far: 50.0 + s.float(),
    };
    let lights: Vec<Light> = (0..light_count)
        .map(|i| {
            let kind = match i % 3 {
                0 => LightKind::Spot {
                    position: s.vec3(),
                    direction: -s.vec3(),
                    cutoff_degrees: 20.0 + s.float() * 10.0,
                    exponent: s.float() * 3.0,
                },
                1 => LightKind::Directional {
                    direction: Vec3::new(s.float(), -s.float(), s.float() - 2.0),
                },
                _ => LightKind::Point { position: s.vec3() },
            };
            Light {
                kind,
                color: s.vec3() / 2.0,
                intensity: s.float() * 3.0,
                attenuation: Attenuation {
                    k0: s.float(),
                    k1: s.float() / 4.0,
                    k2: s.float() / 16.0,
                },
                shadows: i % 3 != 2,
            }
        })
        .collect();
    // Shadow maps for some lights, not for others (the first, and every light past the
    // end of the slots).
    let slot = |tile, s: &mut Sentinels| {
        Some(ShadowSlot {
            tile,
            view_projection: s.mat4(),
        })
    };
    let slots = match light_count {
        0 => Vec::new(),
        1 => vec![slot(3, s)],
        _ => vec![None, slot(5, s), slot(2, s), None, slot(6, s)],
    };
    let shadows = ShadowLayout {
        tile_size: 384 + light_count as u32,
        columns: 3 + light_count as u32,
        slots,
    };
    let transforms = (0..PROBE_OBJECTS).map(|_| s.mat4()).collect();
    let materials = (0..PROBE_MATERIALS)
        .map(|i| Material {
            ambient: s.vec3() / 2.0,
            diffuse: s.vec3() / 3.0,
            specular: s.vec3() / 4.0,
            shininess: s.float() * 100.0,
            sigma: s.float() / 2.0,
            roughness: s.float() * 0.9,
            metallic: s.float() * 0.9,
            f0: s.float() / 10.0,
            alpha_x: s.float() / 2.0,
            alpha_y: s.float() / 3.0,
            ior: 1.0 + s.float(),
            opacity: s.float() * 0.9,
            emissive: s.vec3() / 5.0,
            alpha_mode: AlphaMode::Mask {
                cutoff: s.float() * 0.9,
            },
            normal_map: Some(NormalMap {
                map: probe_map(),
                scale: s.float() * 2.0,
            }),
            occlusion_map: Some(OcclusionMap {
                map: probe_map(),
                strength: s.float() * 0.9,
            }),
            ..Material::new(format!("probe {i}"), Brdf::AnisoGgx)
        })
        .collect();
    let base = light_count as u32;
    Case {
        name,
        scene,
        camera,
        lights,
        shadows,
        transforms,
        materials,
        draw: DrawConstants {
            object_index: 40 + base,
            material_index: 70 + base,
            shadow_light: 100 + base,
        },
    }
}

fn cases() -> Vec<Case> {
    let mut s = Sentinels(0);
    let sky = Background::Sky(Sky {
        zenith: s.vec3(),
        horizon: s.vec3(),
        ground: s.vec3(),
    });
    let color = Background::Color(s.vec3());
    let texture = Texture::from_rgba8("probe", 1, 1, vec![10, 20, 30, 255], ColorSpace::Srgb)
        .expect("a 1×1 texture");
    let map = Background::Map(EnvironmentMap::new(Arc::new(texture), s.float() * 2.0));
    vec![
        case("a sky and eight lights", sky, MAX_LIGHTS, &mut s),
        case("a colour and three lights", color, 3, &mut s),
        case("a map and one light", map, 1, &mut s),
    ]
}

impl Case {
    /// The ambient light a material block is built with: La scaled by the exposure.
    fn ambient_light(&self) -> Vec3 {
        self.scene.ambient_light * self.scene.image.exposure
    }

    /// Every word the probe writes, named, in its order.
    fn expected(&self) -> Vec<(String, u32)> {
        let mut words = Vec::new();
        let mut add = |prefix: String, fields: Fields| push_named(&mut words, &prefix, fields);
        add(
            "frame.".into(),
            frame_fields(&self.scene, &self.camera, &self.shadows),
        );
        for i in 0..MAX_LIGHTS {
            let shadow = self.shadows.slots.get(i).copied().flatten();
            add(
                format!("frame.lights[{i}]."),
                light_fields(self.lights.get(i), shadow, self.scene.image.exposure),
            );
        }
        for (i, t) in self.transforms.iter().enumerate() {
            add(format!("objects[{i}]."), object_fields(*t));
        }
        for (i, m) in self.materials.iter().enumerate() {
            add(
                format!("materials[{i}]."),
                material_fields(m, self.ambient_light()),
            );
        }
        add("draw.".into(), draw_fields(&self.draw));
        words
    }

    /// The words the probe writes after [`Case::expected`]'s: the lights, the
    /// material and the environment again, as the fixed values of a pipeline
    /// specialized with their blocks read them.
    fn expected_fixed(&self) -> Vec<(String, u32)> {
        let mut words = Vec::new();
        let mut add = |prefix: String, fields: Fields| push_named(&mut words, &prefix, fields);
        for i in 0..MAX_LIGHTS {
            let shadow = self.shadows.slots.get(i).copied().flatten();
            add(
                format!("fixed_light({i})."),
                light_fields(self.lights.get(i), shadow, self.scene.image.exposure),
            );
        }
        add(
            "fixed_material().".into(),
            material_fields(&self.materials[0], self.ambient_light()),
        );
        // The frame's fields that Environment of fixed_values.glsl holds, in its order.
        let frame = frame_fields(&self.scene, &self.camera, &self.shadows);
        let environment = [
            "exposure",
            "background_color",
            "sky_zenith",
            "sky_horizon",
            "sky_ground",
            "environment_intensity",
        ]
        .map(|name| {
            frame
                .iter()
                .find(|(field, _)| *field == name)
                .cloned()
                .unwrap_or_else(|| panic!("FrameUniforms has no field {name}"))
        });
        add("fixed_environment().".into(), environment.to_vec());
        words
    }
}

/// Appends each word of `fields`, named after `prefix`, the field and its component.
fn push_named(words: &mut Vec<(String, u32)>, prefix: &str, fields: Fields) {
    for (field, value) in fields {
        for (suffix, word) in value.words() {
            words.push((format!("{prefix}{field}{suffix}"), word));
        }
    }
}

/// Every field's sentinel is its own: no two fields expect the same word, other than
/// the words several fields hold by construction (zero, one, −1, small integers such
/// as the lights' kinds), so a swap of any two fields shows.
fn assert_sentinels_distinct(case: &Case, expected: &[(String, u32)]) {
    let structural = |w: u32| w < 256 || w == 1.0f32.to_bits() || w == u32::MAX;
    // The bottom row of a perspective view-projection is the view direction: its
    // first three entries are camera_forward, whatever the camera.
    let same_by_construction = |a: &str, b: &str| {
        ["x", "y", "z"].iter().enumerate().any(|(c, axis)| {
            let pair = [
                format!("frame.view_proj[{c}][3]"),
                format!("frame.camera_forward.{axis}"),
            ];
            pair.contains(&a.to_string()) && pair.contains(&b.to_string()) && a != b
        })
    };
    let mut seen: HashMap<u32, &str> = HashMap::new();
    for (name, word) in expected {
        if structural(*word) {
            continue;
        }
        if let Some(other) = seen.insert(*word, name)
            && !same_by_construction(name, other)
        {
            panic!(
                "{}: the test gives {name} and {other} the same value {}; make them distinct",
                case.name,
                f32::from_bits(*word)
            );
        }
    }
}

// ---------------------------------------------------------------------------------
// The probe.

struct Probe {
    ring: SubmissionRing,
    pipeline_layout: PipelineLayout,
    set_layout: DescriptorSetLayout,
    material_layout: DescriptorSetLayout,
    cache: PipelineCache,
    ctx: Arc<Context>,
}

impl Probe {
    fn new(ctx: Arc<Context>, timeout: std::time::Duration) -> Probe {
        let binding = |binding, kind| Binding {
            binding,
            kind,
            count: 1,
            stages: vk::ShaderStageFlags::COMPUTE,
        };
        // What the probe uses of set 0, and its output.
        let set_layout = DescriptorSetLayout::new(
            &ctx,
            &[
                binding(si::BINDING_FRAME, vk::DescriptorType::UNIFORM_BUFFER),
                binding(si::BINDING_OBJECTS, vk::DescriptorType::STORAGE_BUFFER),
                binding(PROBE_BINDING, vk::DescriptorType::STORAGE_BUFFER),
            ],
        )
        .unwrap();
        // Set SET_MATERIAL: the material's uniform block.
        let material_layout = DescriptorSetLayout::new(
            &ctx,
            &[binding(
                si::BINDING_MATERIAL,
                vk::DescriptorType::UNIFORM_BUFFER,
            )],
        )
        .unwrap();
        let pipeline_layout = PipelineLayout::new(
            &ctx,
            &[&set_layout, &material_layout],
            size_of::<DrawConstants>() as u32,
            vk::ShaderStageFlags::COMPUTE,
        )
        .unwrap();
        let cache = PipelineCache::new(&ctx, &[]).unwrap();
        Probe {
            ring: SubmissionRing::new(&ctx, 1, timeout).unwrap(),
            pipeline_layout,
            set_layout,
            material_layout,
            cache,
            ctx,
        }
    }

    /// What the probe reads of these values: the words after the count, as many as
    /// the count says. Its pipeline fixes the frame's lights and the first material,
    /// with the constants a mesh pipeline would have.
    fn read(
        &mut self,
        frame: &FrameUniforms,
        objects: &[GpuObject],
        materials: &[GpuMaterial],
        draw: &DrawConstants,
    ) -> Vec<u32> {
        let ctx = &self.ctx;
        let lights = FixedLights(frame.light_words());
        let material = FixedMaterial(materials[0].words());
        let environment = FixedEnvironment(frame.environment_words());
        let mut constants = vec![(si::SPEC_FIXED_LIGHTS, 1), (si::SPEC_FIXED_MATERIAL, 1)];
        constants.extend(lights.constants(MAX_LIGHTS));
        constants.extend(material.constants());
        constants.extend(environment.constants());
        let pipeline = ComputePipeline::new(
            ctx,
            &self.pipeline_layout,
            shaders::INTERFACE_PROBE_COMP,
            &constants,
            &self.cache,
        )
        .unwrap();
        let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
        let frame_buffer = GpuBuffer::with_data(
            ctx,
            "probe frame",
            vk::BufferUsageFlags::UNIFORM_BUFFER,
            bytemuck::bytes_of(frame),
        )
        .unwrap();
        let object_buffer =
            GpuBuffer::with_data(ctx, "probe objects", storage, bytemuck::cast_slice(objects))
                .unwrap();
        let material_buffer = GpuBuffer::with_data(
            ctx,
            "probe material",
            vk::BufferUsageFlags::UNIFORM_BUFFER,
            bytemuck::cast_slice(&materials[..PROBE_MATERIALS]),
        )
        .unwrap();
        let output = GpuBuffer::new(
            ctx,
            "probe output",
            (PROBE_CAPACITY * 4) as u64,
            storage,
            MemoryLocation::GpuToCpu,
        )
        .unwrap();
        let pool = DescriptorPool::new(
            ctx,
            2,
            &[
                (vk::DescriptorType::UNIFORM_BUFFER, 2),
                (vk::DescriptorType::STORAGE_BUFFER, 2),
            ],
        )
        .unwrap();
        let write = |binding, kind, buffer| Write::Buffer {
            binding,
            kind,
            buffer,
        };
        let set = pool
            .allocate(
                &self.set_layout,
                &[
                    write(
                        si::BINDING_FRAME,
                        vk::DescriptorType::UNIFORM_BUFFER,
                        &frame_buffer,
                    ),
                    write(
                        si::BINDING_OBJECTS,
                        vk::DescriptorType::STORAGE_BUFFER,
                        &object_buffer,
                    ),
                    write(PROBE_BINDING, vk::DescriptorType::STORAGE_BUFFER, &output),
                ],
            )
            .unwrap();
        let material_set = pool
            .allocate(
                &self.material_layout,
                &[write(
                    si::BINDING_MATERIAL,
                    vk::DescriptorType::UNIFORM_BUFFER,
                    &material_buffer,
                )],
            )
            .unwrap();
        let Probe {
            ring,
            pipeline_layout,
            ..
        } = self;
        let pipeline = &pipeline;
        // The ring holds what the dispatch reads until it has completed, even if a
        // panic below drops these.
        let output = Arc::new(output);
        let in_use: Vec<InUse> = vec![
            Arc::new(frame_buffer),
            Arc::new(object_buffer),
            Arc::new(material_buffer),
            Arc::new(pool),
            Arc::clone(&output) as InUse,
        ];
        ring.submit(0, in_use, |rec| {
            rec.bind_compute_pipeline(pipeline);
            rec.bind_compute_descriptor_set(pipeline_layout, 0, set);
            rec.bind_compute_descriptor_set(pipeline_layout, si::SET_MATERIAL, material_set);
            rec.push_constants(pipeline_layout, draw);
            rec.dispatch([1, 1, 1])?;
            rec.memory_barrier(
                (
                    vk::PipelineStageFlags2::COMPUTE_SHADER,
                    vk::AccessFlags2::SHADER_STORAGE_WRITE,
                ),
                (vk::PipelineStageFlags2::HOST, vk::AccessFlags2::HOST_READ),
            );
            Ok(())
        })
        .unwrap();
        ring.wait(0).unwrap();
        let words: &[u32] = bytemuck::cast_slice(output.mapped().unwrap());
        let count = words[0] as usize;
        assert!(
            count < PROBE_CAPACITY,
            "the probe says it wrote {count} words, more than its buffer holds"
        );
        words[1..=count].to_vec()
    }
}

/// A word as a float and in hex.
fn show(word: u32) -> String {
    format!("{} ({word:#010x})", f32::from_bits(word))
}

#[test]
fn every_field_of_every_shader_visible_struct_reads_back_through_the_glsl() {
    let ctx = crate::vk::tests::context();
    if !ctx.validation_enabled() {
        eprintln!("note: VK_LAYER_KHRONOS_validation is not installed; the probe runs without it");
    }
    let log = ctx.validation_log();
    let mut probe = Probe::new(ctx, std::time::Duration::from_secs(60));

    let mut failures = Vec::new();
    for case in cases() {
        let mut expected = case.expected();
        assert_sentinels_distinct(&case, &expected);
        expected.extend(case.expected_fixed());

        // The Rust values, through their real constructors.
        let frame = FrameUniforms::new(&case.scene, &case.camera, &case.lights, &case.shadows);
        let objects: Vec<GpuObject> = case
            .transforms
            .iter()
            .copied()
            .map(GpuObject::new)
            .collect();
        let materials: Vec<GpuMaterial> = case
            .materials
            .iter()
            .map(|m| GpuMaterial::new(m, case.ambient_light()))
            .collect();
        let got = probe.read(&frame, &objects, &materials, &case.draw);

        if got.len() != expected.len() {
            failures.push(format!(
                "{}: the probe wrote {} words, the test expects {}: a field was added or \
                 removed on one side only (or the probe and this test disagree)",
                case.name,
                got.len(),
                expected.len()
            ));
        }
        // Whose value a wrong word is, to tell a swap from garbage.
        let owner: BTreeMap<u32, &str> = expected
            .iter()
            .map(|(name, word)| (*word, name.as_str()))
            .collect();
        for ((name, want), &word) in expected.iter().zip(&got) {
            if word != *want {
                let whose = owner
                    .get(&word)
                    .map(|other| format!(", the value of {other}"))
                    .unwrap_or_default();
                failures.push(format!(
                    "{}: {name} reads {}{whose}; expected {}",
                    case.name,
                    show(word),
                    show(*want)
                ));
            }
        }
    }
    drop(probe);
    // A validation message first: it would explain words the probe could not read.
    let report = log.report();
    assert!(
        report.is_clean(),
        "validation layer reported:\n{}",
        report.messages.join("\n")
    );
    assert!(
        failures.is_empty(),
        "{} words differ between the Rust structs and the GLSL:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

// ---------------------------------------------------------------------------------
// The layout glslang gave scene.glsl, from the probe's SPIR-V.

/// What the SPIR-V says about types and decorations, enough to lay out a block.
#[derive(Default)]
struct Spirv {
    /// Struct type: its members' type ids.
    structs: HashMap<u32, Vec<u32>>,
    /// (struct, member): Offset.
    offsets: HashMap<(u32, u32), u32>,
    /// Array type: (element type, length constant id, or None for a runtime array).
    arrays: HashMap<u32, (u32, Option<u32>)>,
    /// Array type: ArrayStride.
    strides: HashMap<u32, u32>,
    /// Constant: its (first) value word.
    constants: HashMap<u32, u32>,
    /// Pointer type: (storage class, pointee).
    pointers: HashMap<u32, (u32, u32)>,
    /// Variable: (pointer type, storage class).
    variables: HashMap<u32, (u32, u32)>,
    /// Variable: (descriptor set, binding).
    bindings: HashMap<u32, (Option<u32>, Option<u32>)>,
}

const STORAGE_UNIFORM: u32 = 2;
const STORAGE_PUSH_CONSTANT: u32 = 9;
const STORAGE_BUFFER: u32 = 12;

impl Spirv {
    fn parse(words: &[u32]) -> Spirv {
        assert_eq!(words[0], 0x0723_0203, "SPIR-V magic number");
        let mut spirv = Spirv::default();
        let mut at = 5;
        while at < words.len() {
            let count = (words[at] >> 16) as usize;
            let opcode = words[at] & 0xffff;
            assert!(count > 0, "malformed SPIR-V at word {at}");
            let operands = &words[at + 1..at + count];
            match opcode {
                // OpTypeArray, OpTypeRuntimeArray
                28 => {
                    spirv
                        .arrays
                        .insert(operands[0], (operands[1], Some(operands[2])));
                }
                29 => {
                    spirv.arrays.insert(operands[0], (operands[1], None));
                }
                // OpTypeStruct
                30 => {
                    spirv.structs.insert(operands[0], operands[1..].to_vec());
                }
                // OpTypePointer
                32 => {
                    spirv
                        .pointers
                        .insert(operands[0], (operands[1], operands[2]));
                }
                // OpConstant
                43 => {
                    spirv.constants.insert(operands[1], operands[2]);
                }
                // OpVariable
                59 => {
                    spirv
                        .variables
                        .insert(operands[1], (operands[0], operands[2]));
                }
                // OpDecorate: ArrayStride 6, Binding 33, DescriptorSet 34
                71 => match operands[1] {
                    6 => {
                        spirv.strides.insert(operands[0], operands[2]);
                    }
                    33 => spirv.bindings.entry(operands[0]).or_default().1 = Some(operands[2]),
                    34 => spirv.bindings.entry(operands[0]).or_default().0 = Some(operands[2]),
                    _ => {}
                },
                // OpMemberDecorate: Offset 35
                72 if operands[2] == 35 => {
                    spirv
                        .offsets
                        .insert((operands[0], operands[1]), operands[3]);
                }
                _ => {}
            }
            at += count;
        }
        spirv
    }

    /// The block type of the variable of `storage` class at (set, binding), or of
    /// the push constants when `binding` is None.
    fn block(&self, storage: u32, binding: Option<(u32, u32)>) -> u32 {
        let found: Vec<u32> = self
            .variables
            .iter()
            .filter(|(id, (_, class))| {
                *class == storage
                    && (binding.is_none()
                        || self.bindings.get(id).copied()
                            == binding.map(|(set, b)| (Some(set), Some(b))))
            })
            .map(|(_, (pointer, _))| self.pointers[pointer].1)
            .collect();
        assert_eq!(
            found.len(),
            1,
            "the probe's SPIR-V should have one block of storage class {storage} at binding {binding:?}"
        );
        found[0]
    }

    fn members(&self, id: u32) -> &[u32] {
        self.structs
            .get(&id)
            .unwrap_or_else(|| panic!("%{id} is not a struct"))
    }

    fn offset(&self, id: u32, member: usize) -> u32 {
        self.offsets[&(id, member as u32)]
    }

    /// (element, length or None, stride) of an array type.
    fn array(&self, id: u32) -> (u32, Option<u32>, u32) {
        let (element, length) = self.arrays[&id];
        (
            element,
            length.map(|c| self.constants[&c]),
            self.strides[&id],
        )
    }
}

/// Checks `id`'s member offsets against a field list (the Rust structs are Pod, so
/// their fields lie end to end with no implicit padding; GLSL must put them so too):
/// member k starts where the words of the fields before it end.
fn assert_members(spirv: &Spirv, id: u32, what: &str, fields: &Fields, extra_members: usize) {
    let members = spirv.members(id);
    assert_eq!(
        members.len(),
        fields.len() + extra_members,
        "{what}: GLSL declares {} members, the test knows {}",
        members.len(),
        fields.len() + extra_members
    );
    let mut offset = 0;
    for (k, (name, value)) in fields.iter().enumerate() {
        assert_eq!(
            spirv.offset(id, k),
            offset,
            "{what}.{name}: GLSL puts it at byte {}, after the fields before it it is at {offset}",
            spirv.offset(id, k)
        );
        offset += 4 * value.words().len() as u32;
    }
}

#[test]
fn the_glsl_layout_has_the_sizes_of_the_rust_structs() {
    let spirv = Spirv::parse(shaders::INTERFACE_PROBE_COMP);
    let case = &cases()[0];

    // FrameUniforms: its fields, then lights[MAX_LIGHTS] of Light.
    let frame = spirv.block(STORAGE_UNIFORM, Some((0, si::BINDING_FRAME)));
    let own = frame_fields(&case.scene, &case.camera, &case.shadows);
    assert_members(&spirv, frame, "FrameUniforms", &own, 1);
    let lights_member = own.len();
    let (light, length, stride) = spirv.array(spirv.members(frame)[lights_member]);
    assert_eq!(length, Some(si::MAX_LIGHTS), "FrameUniforms.lights length");
    assert_eq!(
        stride as usize,
        size_of::<GpuLight>(),
        "Light's std140 array stride against size_of::<GpuLight>()"
    );
    let light_fields = light_fields(case.lights.first(), None, 1.0);
    assert_members(&spirv, light, "Light", &light_fields, 0);
    let light_words: usize = light_fields.iter().map(|(_, v)| v.words().len()).sum();
    assert_eq!(4 * light_words, size_of::<GpuLight>(), "Light's fields");
    let frame_size = spirv.offset(frame, lights_member) + si::MAX_LIGHTS * stride;
    assert_eq!(
        frame_size as usize,
        size_of::<FrameUniforms>(),
        "FrameUniforms' std140 size against size_of::<FrameUniforms>()"
    );

    // The material: its uniform block holds one Material, in std140.
    let block = spirv.block(
        STORAGE_UNIFORM,
        Some((si::SET_MATERIAL, si::BINDING_MATERIAL)),
    );
    assert_eq!(spirv.members(block).len(), 1, "MaterialBlock: one member");
    let fields = material_fields(&case.materials[0], Vec3::ONE);
    assert_members(&spirv, spirv.members(block)[0], "Material", &fields, 0);
    let words: usize = fields.iter().map(|(_, v)| v.words().len()).sum();
    assert_eq!(
        4 * words,
        size_of::<GpuMaterial>(),
        "Material's fields against the Rust size"
    );

    // Objects: a runtime array of the struct, in std430.
    let block = spirv.block(STORAGE_BUFFER, Some((0, si::BINDING_OBJECTS)));
    assert_eq!(spirv.members(block).len(), 1, "Objects: one member");
    let (element, length, stride) = spirv.array(spirv.members(block)[0]);
    assert_eq!(length, None, "Objects: a runtime array");
    let size = size_of::<GpuObject>();
    assert_eq!(stride as usize, size, "Object's std430 array stride");
    let fields = object_fields(case.transforms[0]);
    assert_members(&spirv, element, "Object", &fields, 0);
    let words: usize = fields.iter().map(|(_, v)| v.words().len()).sum();
    assert_eq!(4 * words, size, "Object's fields against the Rust size");

    // DrawConstants: the push constants.
    let draw = spirv.block(STORAGE_PUSH_CONSTANT, None);
    let fields = draw_fields(&case.draw);
    assert_members(&spirv, draw, "DrawConstants", &fields, 0);
    let last = fields.len() - 1;
    assert_eq!(
        (spirv.offset(draw, last) + 4) as usize,
        size_of::<DrawConstants>(),
        "DrawConstants' size"
    );
}
