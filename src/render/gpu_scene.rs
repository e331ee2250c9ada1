//! A scene on the GPU: meshes in device-local buffers (uploaded through staging
//! buffers), the uniform and storage buffers the shaders read, bound in one descriptor
//! set, and the draws, each with the shader variant its material asks for.

use std::borrow::Cow;
use std::sync::Arc;

use ash::vk;
use bytemuck::{Pod, cast_slice};
use gpu_allocator::MemoryLocation;

use super::gpu_types::{DrawConstants, FrameUniforms, GpuMaterial, GpuObject};
use crate::error::Result;
use crate::scene::{Brdf, Mesh, Scene, Shading};
use crate::vk::descriptors::DescriptorSet;
use crate::vk::{Context, DescriptorPool, DescriptorSetLayout, GpuBuffer, Recorder};

/// The bindings of descriptor set 0, as `shaders/include/scene.glsl` declares them.
pub const SET_BINDINGS: [(u32, vk::DescriptorType, vk::ShaderStageFlags); 3] = [
    (0, vk::DescriptorType::UNIFORM_BUFFER, STAGES),
    (1, vk::DescriptorType::STORAGE_BUFFER, STAGES),
    (2, vk::DescriptorType::STORAGE_BUFFER, STAGES),
];
const STAGES: vk::ShaderStageFlags = vk::ShaderStageFlags::from_raw(
    vk::ShaderStageFlags::VERTEX.as_raw() | vk::ShaderStageFlags::FRAGMENT.as_raw(),
);

/// Which model and shading mode a draw's pipeline computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ShaderVariant {
    /// The reflection model (`MODEL`).
    pub brdf: Brdf,
    /// Where it is evaluated (`SHADING`).
    pub shading: Shading,
}

/// A mesh in device-local memory, and the staging buffers it is copied from: they
/// must live until the frame's submission has completed, as long as the scene does.
pub struct GpuMesh {
    vertices: GpuBuffer,
    indices: GpuBuffer,
    index_count: u32,
    staged_vertices: GpuBuffer,
    staged_indices: GpuBuffer,
}

/// One draw call: a mesh, with an object's transform and material.
pub struct Draw {
    /// The pipeline variant the draw needs.
    pub variant: ShaderVariant,
    /// Its push constants.
    pub constants: DrawConstants,
    mesh: usize,
}

/// Everything the GPU needs to draw a scene once.
pub struct GpuScene {
    descriptor_set: DescriptorSet,
    _descriptor_pool: DescriptorPool,
    _uniforms: GpuBuffer,
    _objects: GpuBuffer,
    _materials: GpuBuffer,
    draws: Vec<Draw>,
    meshes: Vec<GpuMesh>,
}

impl GpuScene {
    /// Creates the buffers for `scene`, filled except for the device-local mesh
    /// buffers, which [`GpuScene::record_uploads`] fills.
    pub fn new(
        ctx: &Arc<Context>,
        set_layout: &DescriptorSetLayout,
        scene: &Scene,
        uniforms: &FrameUniforms,
    ) -> Result<Self> {
        // Objects that share a mesh (the same `Arc`) and a need for facets share buffers.
        let mut unique: Vec<(&Arc<Mesh>, bool)> = Vec::new();
        let mut meshes = Vec::new();
        let mut draws = Vec::with_capacity(scene.objects.len());
        for (object_index, object) in scene.objects.iter().enumerate() {
            let material = &scene.materials[object.material];
            // Flat shading reads the face normal from each triangle's first vertex.
            let faceted = material.shading == Shading::Flat;
            let mesh = match unique
                .iter()
                .position(|(m, f)| Arc::ptr_eq(m, &object.mesh) && *f == faceted)
            {
                Some(i) => i,
                None => {
                    let data = if faceted {
                        Cow::Owned(object.mesh.faceted())
                    } else {
                        Cow::Borrowed(object.mesh.as_ref())
                    };
                    meshes.push(GpuMesh::new(ctx, &data)?);
                    unique.push((&object.mesh, faceted));
                    unique.len() - 1
                }
            };
            draws.push(Draw {
                variant: ShaderVariant {
                    brdf: material.brdf,
                    shading: material.shading,
                },
                constants: DrawConstants {
                    object_index: object_index as u32,
                    material_index: object.material as u32,
                },
                mesh,
            });
        }
        // Fewer pipeline switches when draws of one variant follow each other.
        draws.sort_by_key(|d| d.variant);

        let objects: Vec<GpuObject> = scene
            .objects
            .iter()
            .map(|o| GpuObject::new(o.transform))
            .collect();
        let materials: Vec<GpuMaterial> = scene.materials.iter().map(GpuMaterial::from).collect();
        let uniforms = host_buffer(
            ctx,
            "frame uniforms",
            vk::BufferUsageFlags::UNIFORM_BUFFER,
            std::slice::from_ref(uniforms),
        )?;
        let objects = host_buffer(
            ctx,
            "objects",
            vk::BufferUsageFlags::STORAGE_BUFFER,
            &objects,
        )?;
        let materials = host_buffer(
            ctx,
            "materials",
            vk::BufferUsageFlags::STORAGE_BUFFER,
            &materials,
        )?;

        let pool = DescriptorPool::new(
            ctx,
            1,
            &[
                (vk::DescriptorType::UNIFORM_BUFFER, 1),
                (vk::DescriptorType::STORAGE_BUFFER, 2),
            ],
        )?;
        let set = pool.allocate(
            set_layout,
            &[
                (0, vk::DescriptorType::UNIFORM_BUFFER, &uniforms),
                (1, vk::DescriptorType::STORAGE_BUFFER, &objects),
                (2, vk::DescriptorType::STORAGE_BUFFER, &materials),
            ],
        )?;
        Ok(GpuScene {
            descriptor_set: set,
            _descriptor_pool: pool,
            _uniforms: uniforms,
            _objects: objects,
            _materials: materials,
            draws,
            meshes,
        })
    }

    /// Records the staging copies, and a barrier that makes them visible to vertex input.
    pub fn record_uploads(&self, rec: &Recorder<'_>) {
        for mesh in &self.meshes {
            rec.copy_buffer(&mesh.staged_vertices, &mesh.vertices);
            rec.copy_buffer(&mesh.staged_indices, &mesh.indices);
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

    /// The descriptor set of the scene's buffers.
    pub fn descriptor_set(&self) -> DescriptorSet {
        self.descriptor_set
    }

    /// The draws, grouped by variant.
    pub fn draws(&self) -> &[Draw] {
        &self.draws
    }

    /// Records `draw` (its pipeline and push constants already set).
    pub fn record_draw(&self, rec: &Recorder<'_>, draw: &Draw) {
        let mesh = &self.meshes[draw.mesh];
        rec.draw_indexed(&mesh.vertices, &mesh.indices, mesh.index_count);
    }
}

impl GpuMesh {
    fn new(ctx: &Arc<Context>, mesh: &Mesh) -> Result<Self> {
        let vertex_bytes: &[u8] = cast_slice(&mesh.vertices);
        let index_bytes: &[u8] = cast_slice(&mesh.indices);
        let dst = vk::BufferUsageFlags::TRANSFER_DST;
        let src = vk::BufferUsageFlags::TRANSFER_SRC;
        Ok(GpuMesh {
            vertices: device_local(
                ctx,
                "vertices",
                vertex_bytes.len(),
                vk::BufferUsageFlags::VERTEX_BUFFER | dst,
            )?,
            indices: device_local(
                ctx,
                "indices",
                index_bytes.len(),
                vk::BufferUsageFlags::INDEX_BUFFER | dst,
            )?,
            index_count: mesh.indices.len() as u32,
            staged_vertices: GpuBuffer::with_data(ctx, "staging vertices", src, vertex_bytes)?,
            staged_indices: GpuBuffer::with_data(ctx, "staging indices", src, index_bytes)?,
        })
    }
}

fn device_local(
    ctx: &Arc<Context>,
    name: &str,
    size: usize,
    usage: vk::BufferUsageFlags,
) -> Result<GpuBuffer> {
    GpuBuffer::new(ctx, name, size as u64, usage, MemoryLocation::GpuOnly)
}

fn host_buffer<T: Pod>(
    ctx: &Arc<Context>,
    name: &str,
    usage: vk::BufferUsageFlags,
    items: &[T],
) -> Result<GpuBuffer> {
    GpuBuffer::with_data(ctx, name, usage, cast_slice(items))
}
