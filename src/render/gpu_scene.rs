//! A scene on the GPU: meshes in device-local buffers (uploaded through staging
//! buffers), the uniform and storage buffers the shaders read, bound in one descriptor
//! set, and the draws, each with the shader variant its material asks for.

use std::borrow::Cow;
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use ash::vk;
use bytemuck::{Pod, Zeroable, cast_slice};

use glam::{Mat4, Vec3};

use super::gpu_types::{DrawConstants, FrameUniforms, GpuMaterial, GpuObject};
use super::textures::GpuTextures;
use super::variant::DrawVariant;
use crate::error::{Error, Result};
use crate::scene::clusters::{self, Clusters, Viewpoint};
use crate::scene::{Mesh, Scene, Shading, Vertex, vertex_order};
use crate::shader_interface as si;
use crate::vk::descriptors::DescriptorSet;
use crate::vk::{
    Binding, Context, DescriptorPool, DescriptorSetLayout, GpuBuffer, IndexedGeometry, Recorder,
    Write,
};

/// The bindings of descriptor set 0, the scene's, as `shaders/include/scene.glsl`
/// declares them: frame uniforms, objects, the environment map, the
/// backdrop and the shadow maps.
pub const SCENE_BINDINGS: [Binding; 5] = [
    binding(si::BINDING_FRAME, vk::DescriptorType::UNIFORM_BUFFER),
    binding(si::BINDING_OBJECTS, vk::DescriptorType::STORAGE_BUFFER),
    binding(si::BINDING_ENVIRONMENT_MAP, IMAGE),
    binding(si::BINDING_BACKDROP, IMAGE),
    binding(si::BINDING_SHADOW_ATLAS, IMAGE),
];

/// The bindings of descriptor set `SET_MATERIAL`, one per material: its maps and its
/// parameters.
pub const MATERIAL_BINDINGS: [Binding; 7] = [
    binding(si::BINDING_DIFFUSE_MAP, IMAGE),
    binding(si::BINDING_SPECULAR_MAP, IMAGE),
    binding(si::BINDING_NORMAL_MAP, IMAGE),
    binding(si::BINDING_EMISSIVE_MAP, IMAGE),
    binding(si::BINDING_OCCLUSION_MAP, IMAGE),
    binding(si::BINDING_METALLIC_ROUGHNESS_MAP, IMAGE),
    binding(si::BINDING_MATERIAL, vk::DescriptorType::UNIFORM_BUFFER),
];

/// The image bindings of a material's set: every binding but its uniform block.
const MATERIAL_IMAGES: u32 = MATERIAL_BINDINGS.len() as u32 - 1;

const IMAGE: vk::DescriptorType = vk::DescriptorType::COMBINED_IMAGE_SAMPLER;

const fn binding(binding: u32, kind: vk::DescriptorType) -> Binding {
    Binding {
        binding,
        kind,
        count: 1,
        stages: STAGES,
    }
}
const STAGES: vk::ShaderStageFlags = vk::ShaderStageFlags::from_raw(
    vk::ShaderStageFlags::VERTEX.as_raw() | vk::ShaderStageFlags::FRAGMENT.as_raw(),
);

/// One draw call: a mesh, with an object's transform and material.
pub struct Draw {
    /// What the draw's material and mesh fix of its pipeline.
    pub variant: DrawVariant,
    /// Its push constants.
    pub constants: DrawConstants,
    mesh: usize,
    /// The mesh the wireframe pass draws: faceted for barycentric edges.
    wireframe: usize,
    /// The centre of the object's bounds in the world, to order transparent draws.
    centre: Vec3,
    /// The object's transform, and its inverse (None where it has none): where the
    /// eye and the view frustum are in the object's space decides which clusters of
    /// its mesh may show.
    to_world: Mat4,
    to_object: Option<Mat4>,
}

/// Everything the GPU needs to draw a scene, frame after frame: the meshes, objects
/// and materials once, and per frame in flight its own uniforms and descriptor set.
pub struct GpuScene {
    descriptor_sets: Vec<DescriptorSet>,
    material_sets: Vec<DescriptorSet>,
    _descriptor_pool: DescriptorPool,
    /// Written between the frames that read them (a slot's only once its frame has
    /// completed), through a lock: the scene is shared with the frames in flight.
    uniforms: Vec<Mutex<GpuBuffer>>,
    _objects: GpuBuffer,
    _materials: Vec<GpuBuffer>,
    draws: Vec<Draw>,
    meshes: Vec<GpuMesh>,
}

/// A mesh in its GPU buffers, and the clusters of its triangles.
struct GpuMesh {
    geometry: IndexedGeometry,
    clusters: Clusters,
}

/// What a [`GpuScene`] is made from.
pub struct FrameInputs<'a> {
    /// The scene.
    pub scene: &'a Scene,
    /// How many frames may be in flight, each with its own uniforms.
    pub slots: usize,
    /// The scene's textures, for the materials' maps.
    pub textures: &'a GpuTextures,
    /// The image bindings of the scene's descriptor set: environment, backdrop,
    /// shadow maps.
    pub images: Vec<Write<'a>>,
    /// Whether the wireframe pass draws faceted meshes (barycentric edges).
    pub faceted_wireframe: bool,
}

impl GpuScene {
    /// Creates the buffers, filled except for the device-local mesh buffers, which
    /// [`GpuScene::record_uploads`] fills, and the frame uniforms, which
    /// [`GpuScene::write_uniforms`] fills; a descriptor set per slot pointing at them
    /// and at the images (`scene_layout`), and one per material pointing at its maps
    /// (`material_layout`).
    pub fn new(
        ctx: &Arc<Context>,
        scene_layout: &DescriptorSetLayout,
        material_layout: &DescriptorSetLayout,
        inputs: FrameInputs<'_>,
    ) -> Result<Self> {
        let FrameInputs {
            scene,
            slots,
            textures,
            images,
            faceted_wireframe,
        } = inputs;
        let (meshes, draws) = meshes_and_draws(ctx, scene, faceted_wireframe)?;
        let (uniforms, objects, materials) = buffers(ctx, scene, slots)?;

        let sets = slots as u32;
        let material_sets = scene.materials.len() as u32;
        let uniform = vk::DescriptorType::UNIFORM_BUFFER;
        let pool = DescriptorPool::new(
            ctx,
            sets + material_sets,
            &[
                (uniform, sets + material_sets),
                (vk::DescriptorType::STORAGE_BUFFER, sets),
                (IMAGE, 3 * sets + MATERIAL_IMAGES * material_sets),
            ],
        )?;
        let mut descriptor_sets = Vec::with_capacity(slots);
        for frame_uniforms in &uniforms {
            let mut writes = vec![
                Write::Buffer {
                    binding: si::BINDING_FRAME,
                    kind: uniform,
                    buffer: frame_uniforms,
                },
                Write::Buffer {
                    binding: si::BINDING_OBJECTS,
                    kind: vk::DescriptorType::STORAGE_BUFFER,
                    buffer: &objects,
                },
            ];
            writes.extend(images.iter().cloned());
            descriptor_sets.push(pool.allocate(scene_layout, &writes)?);
        }
        let material_sets = scene
            .materials
            .iter()
            .zip(&materials)
            .map(|(m, parameters)| {
                let mut writes: Vec<Write<'_>> = textures.material_writes(m).into();
                writes.push(Write::Buffer {
                    binding: si::BINDING_MATERIAL,
                    kind: uniform,
                    buffer: parameters,
                });
                Ok(pool.allocate(material_layout, &writes)?)
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(GpuScene {
            descriptor_sets,
            material_sets,
            _descriptor_pool: pool,
            uniforms: uniforms.into_iter().map(Mutex::new).collect(),
            _objects: objects,
            _materials: materials,
            draws,
            meshes,
        })
    }

    /// Records the staging copies, and a barrier that makes them visible to vertex input.
    pub fn record_uploads(&self, rec: &Recorder<'_>) {
        for mesh in &self.meshes {
            rec.upload_geometry(&mesh.geometry);
        }
        rec.memory_barrier(
            (
                vk::PipelineStageFlags2::COPY,
                vk::AccessFlags2::TRANSFER_WRITE,
            ),
            (
                vk::PipelineStageFlags2::VERTEX_ATTRIBUTE_INPUT
                    | vk::PipelineStageFlags2::INDEX_INPUT,
                vk::AccessFlags2::VERTEX_ATTRIBUTE_READ | vk::AccessFlags2::INDEX_READ,
            ),
        );
    }

    /// The descriptor set of frame slot `slot`.
    pub fn descriptor_set(&self, slot: usize) -> DescriptorSet {
        self.descriptor_sets[slot]
    }

    /// The descriptor set of `draw`'s material.
    pub fn material_set(&self, draw: &Draw) -> DescriptorSet {
        self.material_sets[draw.constants.material_index as usize]
    }

    /// Sets the uniforms frame slot `slot` draws with (not in use by the GPU).
    pub fn write_uniforms(&self, slot: usize, uniforms: &FrameUniforms) -> Result<()> {
        let mut buffer = self.uniforms[slot]
            .lock()
            .map_err(|_| Error::Internal("a frame's uniforms were left half-written"))?;
        Ok(buffer.write(0, bytemuck::bytes_of(uniforms))?)
    }

    /// Every draw, opaque ones grouped by variant first.
    pub fn draws(&self) -> &[Draw] {
        &self.draws
    }

    /// The draws in the order a frame seen from `eye` makes them: the opaque ones
    /// grouped by variant and material (fewer pipeline switches and binds), the
    /// nearest first within a group (what they hide fails the depth test before it is
    /// shaded); then the transparent ones from the farthest to the nearest, so each is
    /// laid over what is behind it.
    pub fn draws_from(&self, eye: Vec3) -> (Vec<&Draw>, Vec<&Draw>) {
        let distance = |d: &Draw| (d.centre - eye).length();
        let (mut opaque, mut transparent): (Vec<&Draw>, Vec<&Draw>) =
            self.draws.iter().partition(|d| !d.variant.transparent);
        opaque.sort_by(|a, b| {
            (a.variant, a.constants.material_index)
                .cmp(&(b.variant, b.constants.material_index))
                .then(distance(a).total_cmp(&distance(b)))
        });
        transparent.sort_by(|a, b| distance(b).total_cmp(&distance(a)));
        (opaque, transparent)
    }

    /// How many triangles the draws hold.
    pub fn triangles(&self) -> u64 {
        self.draws
            .iter()
            .map(|d| u64::from(self.meshes[d.mesh].geometry.index_count() / 3))
            .sum()
    }

    /// Records `draw`, every triangle (its pipeline and push constants already set).
    pub fn record_draw(&self, rec: &Recorder<'_>, draw: &Draw) {
        rec.draw_indexed(&self.meshes[draw.mesh].geometry);
    }

    /// Records `draw` as seen from `eye` through `view_projection`, without the
    /// clusters of its mesh that lie outside the view and, where it culls back faces,
    /// those whose triangles all face away from the eye: the clipper or the
    /// rasterizer would drop their triangles one by one.
    pub fn record_draw_seen_from(
        &self,
        rec: &Recorder<'_>,
        draw: &Draw,
        eye: Vec3,
        view_projection: Mat4,
    ) {
        let mesh = &self.meshes[draw.mesh];
        match draw.to_object {
            Some(to_object) => {
                let viewpoint = Viewpoint::new(
                    view_projection * draw.to_world,
                    to_object.transform_point3(eye),
                    draw.variant.cull_back_faces,
                );
                rec.draw_index_ranges(&mesh.geometry, mesh.clusters.visible_ranges(viewpoint));
            }
            None => rec.draw_indexed(&mesh.geometry),
        }
    }

    /// Records `draw`'s triangles for the wireframe pass.
    pub fn record_wireframe(&self, rec: &Recorder<'_>, draw: &Draw) {
        rec.draw_indexed(&self.meshes[draw.wireframe].geometry);
    }
}

/// How a mesh's vertices and triangles are laid out in its GPU buffers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Layout {
    /// In the scene's order.
    AsGiven,
    /// Each triangle with three vertices of its own (flat shading, barycentric edges).
    Faceted,
    /// Triangles and vertices reordered for the vertex shader's reuse of its results
    /// (`vertex_order`): the same triangles, each with its corners in the same order.
    ForVertexReuse,
}

/// The scene's meshes on the GPU, one per (mesh, layout) the objects need — objects
/// that share a mesh (the same `Arc`) and a layout share buffers — and a draw
/// per object: opaque ones grouped by variant and material, then the transparent ones.
fn meshes_and_draws(
    ctx: &Arc<Context>,
    scene: &Scene,
    faceted_wireframe: bool,
) -> Result<(Vec<GpuMesh>, Vec<Draw>)> {
    // By address: a scene of many objects (an OBJ file of 100,000 parts) is not
    // searched once per object.
    let mut unique: HashMap<(*const Mesh, Layout), usize> = HashMap::new();
    let mut meshes = Vec::new();
    let mut upload = |mesh: &Arc<Mesh>, layout: Layout| -> Result<usize> {
        let key = (Arc::as_ptr(mesh), layout);
        if let Some(&i) = unique.get(&key) {
            return Ok(i);
        }
        let data = match layout {
            Layout::Faceted => Cow::Owned(mesh.faceted()),
            Layout::ForVertexReuse => {
                crate::memory::reserve(
                    || {
                        format!(
                            "reordering a mesh of {} triangles for vertex reuse",
                            mesh.indices.len() / 3
                        )
                    },
                    vertex_order::bytes_needed(mesh),
                )?;
                Cow::Owned(vertex_order::for_vertex_reuse(mesh))
            }
            Layout::AsGiven => Cow::Borrowed(mesh.as_ref()),
        };
        let geometry = IndexedGeometry::new(
            ctx,
            cast_slice(&data.vertices),
            size_of::<Vertex>(),
            &data.indices,
        )?;
        meshes.push(GpuMesh {
            geometry,
            clusters: clusters::clusters(&data),
        });
        unique.insert(key, meshes.len() - 1);
        Ok(meshes.len() - 1)
    };
    let mut draws = Vec::with_capacity(scene.objects.len());
    let mut closed_meshes: HashMap<*const Mesh, bool> = HashMap::new();
    for (object_index, object) in scene.objects.iter().enumerate() {
        let material = &scene.materials[object.material];
        // Flat shading reads the face normal from each triangle's first vertex. A
        // transparent mesh blends its triangles in the order they are listed (as the
        // CPU reference does); an opaque one's pixels do not depend on it.
        let layout = if material.shading == Shading::Flat {
            Layout::Faceted
        } else if material.is_transparent() {
            Layout::AsGiven
        } else {
            Layout::ForVertexReuse
        };
        let mesh = upload(&object.mesh, layout)?;
        // Barycentric edges need each triangle's vertices to be its own.
        let wireframe = if faceted_wireframe {
            upload(&object.mesh, Layout::Faceted)?
        } else {
            mesh
        };
        let centre = object.world_centre();
        let determinant = glam::Mat3::from_mat4(object.transform).determinant();
        // Whether the mesh is closed, worked out once per mesh the scene shares.
        let closed = || {
            *closed_meshes
                .entry(Arc::as_ptr(&object.mesh))
                .or_insert_with(|| object.mesh.is_closed_outward())
        };
        let variant = DrawVariant::new(material, determinant, closed);
        draws.push(Draw {
            to_world: object.transform,
            // A transform that flattens the object draws nothing to cull.
            to_object: (determinant != 0.0).then(|| object.transform.inverse()),
            variant,
            constants: DrawConstants {
                object_index: object_index as u32,
                material_index: object.material as u32,
                shadow_light: 0,
            },
            mesh,
            wireframe,
            centre,
        });
    }
    // Opaque draws first, grouped by variant for fewer pipeline switches and by
    // material for fewer descriptor-set binds; then the transparent ones, which
    // `draws_from` orders for each eye.
    draws.sort_by_key(|d| (d.variant, d.constants.material_index));
    Ok((meshes, draws))
}

/// The host-visible buffers: a frame-uniform buffer per slot, the objects' transforms,
/// and a uniform block per material.
fn buffers(
    ctx: &Arc<Context>,
    scene: &Scene,
    slots: usize,
) -> Result<(Vec<GpuBuffer>, GpuBuffer, Vec<GpuBuffer>)> {
    let objects: Vec<GpuObject> = scene
        .objects
        .iter()
        .map(|o| GpuObject::new(o.transform))
        .collect();
    let uniforms = (0..slots)
        .map(|_| {
            host_buffer(
                ctx,
                "frame uniforms",
                vk::BufferUsageFlags::UNIFORM_BUFFER,
                &[FrameUniforms::zeroed()],
            )
        })
        .collect::<Result<Vec<_>>>()?;
    let objects = host_buffer(
        ctx,
        "objects",
        vk::BufferUsageFlags::STORAGE_BUFFER,
        &objects,
    )?;
    // A uniform block per material: its set binds it with its maps.
    let materials = scene
        .materials
        .iter()
        .map(|m| {
            host_buffer(
                ctx,
                "material",
                vk::BufferUsageFlags::UNIFORM_BUFFER,
                &[GpuMaterial::in_scene(m, scene)],
            )
        })
        .collect::<Result<Vec<_>>>()?;
    Ok((uniforms, objects, materials))
}

fn host_buffer<T: Pod>(
    ctx: &Arc<Context>,
    name: &str,
    usage: vk::BufferUsageFlags,
    items: &[T],
) -> Result<GpuBuffer> {
    Ok(GpuBuffer::with_data(ctx, name, usage, cast_slice(items))?)
}
