//! The reflection models evaluated on the GPU by `shaders/brdf_eval.comp`, which calls
//! the renderer's own `brdf_lobes`: one compute pipeline per model (the `MODEL`
//! specialization constant, as the renderer's pipelines have it), one dispatch per run
//! of materials of one model, every material at every pair of directions.
//!
//! It reads two types from the layers it measures, on purpose: the materials go to the
//! shader as the renderer's own [`GpuMaterial`], so the GPU evaluates exactly the block
//! layout a frame's draws read (a layout of its own could drift from it unseen), and
//! the values come back as the reference's [`Lobes`], the type the CPU evaluator
//! returns, so [`Evaluator`]'s two implementations are compared value for value.

use std::collections::BTreeMap;
use std::sync::Arc;
use std::time::Duration;

use ash::vk;
use gpu_allocator::MemoryLocation;

use super::directions::DirectionPair;
use super::evaluate::Evaluator;
use crate::error::{Error, Result};
use crate::reference::brdf::Lobes;
use crate::render::gpu_types::GpuMaterial;
use crate::scene::{Brdf, Family, Material};
use crate::vk::context::ContextOptions;
use crate::vk::{
    Binding, ComputePipeline, Context, DescriptorPool, DescriptorSetLayout, GpuBuffer, InUse,
    PipelineCache, PipelineLayout, SubmissionRing, ValidationLog, Write,
};

/// Invocations per workgroup (`local_size_x` of brdf_eval.comp).
const WORKGROUP_SIZE: u32 = 64;
/// Bytes of one `DirectionPair` of brdf_eval.comp: two vec4.
const PAIR_BYTES: usize = 32;
/// Bytes of the values of one material at one pair: two vec4 (diffuse, specular).
const VALUE_BYTES: usize = 32;

/// The push constants of brdf_eval.comp.
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Counts {
    pair_count: u32,
    first_material: u32,
    first_pair: u32,
}

/// Evaluates reflection models with the renderer's GLSL on a Vulkan device.
///
/// Fields drop in this order: the ring first (its drop waits for the GPU), then the
/// pipelines, their layouts and the cache, and the context last.
pub struct GpuEvaluator {
    /// The most pairs one dispatch covers: the device's limit unless lowered.
    pairs_per_dispatch: u32,
    ring: SubmissionRing,
    pipelines: BTreeMap<Brdf, ComputePipeline>,
    pipeline_layout: PipelineLayout,
    set_layout: DescriptorSetLayout,
    cache: PipelineCache,
    ctx: Arc<Context>,
}

impl GpuEvaluator {
    /// Refuses what the GPU cannot evaluate in one go: environment models, more pairs
    /// or materials than a dispatch takes, buffers beyond the device's range. Returns
    /// the pair count, the material count and the bytes of the values.
    fn check_request(
        &self,
        materials: &[Material],
        pairs: &[DirectionPair],
    ) -> Result<(u32, u32, u64)> {
        if let Some(m) = materials
            .iter()
            .find(|m| m.brdf.family() == Family::Environment)
        {
            return Err(Error::InvalidSetting(format!(
                "{} reflects the environment, not a light: it has no lobe to evaluate",
                m.brdf
            )));
        }
        let pair_count = u32::try_from(pairs.len()).map_err(|_| {
            Error::InvalidSetting(format!("{} direction pairs are too many", pairs.len()))
        })?;
        // Each buffer is seen whole by one descriptor, so it must fit the device's range.
        let value_bytes = (materials.len() * pairs.len() * VALUE_BYTES) as u64;
        let range = u64::from(self.ctx.adapter().limits.max_storage_buffer_range);
        let largest = value_bytes.max((pairs.len() * PAIR_BYTES) as u64);
        if largest > range {
            return Err(Error::InvalidSetting(format!(
                "{} materials at {} direction pairs need a buffer of {} MiB, more than the \
                 {} MiB a storage buffer may have on {}: use fewer --rings, incidences or pairs",
                materials.len(),
                pairs.len(),
                largest >> 20,
                range >> 20,
                self.ctx.adapter().name
            )));
        }
        let material_count = u32::try_from(materials.len())
            .ok()
            .filter(|&n| n <= self.ctx.adapter().limits.max_compute_work_group_count[1])
            .ok_or_else(|| {
                Error::InvalidSetting(format!(
                    "{} materials are too many for one dispatch",
                    materials.len()
                ))
            })?;
        Ok((pair_count, material_count, value_bytes))
    }

    /// An evaluator on a device of its own: the one `options` pick, under their
    /// validation, each submission allowed their timeout.
    pub fn open(options: &crate::RendererOptions) -> Result<Self> {
        let ctx = Context::new(&ContextOptions {
            device: options.device.clone(),
            validation: options.validation,
            ..ContextOptions::default()
        })?;
        Self::new(ctx, options.timeout)
    }

    /// An evaluator on `ctx`'s device; each submission may take `timeout`.
    pub(crate) fn new(ctx: Arc<Context>, timeout: Duration) -> Result<Self> {
        let storage = |binding| Binding {
            binding,
            kind: vk::DescriptorType::STORAGE_BUFFER,
            count: 1,
            stages: vk::ShaderStageFlags::COMPUTE,
        };
        // Materials, direction pairs, values: the bindings of brdf_eval.comp.
        let set_layout = DescriptorSetLayout::new(&ctx, &[storage(0), storage(1), storage(2)])?;
        let pipeline_layout = PipelineLayout::new(
            &ctx,
            &[&set_layout],
            size_of::<Counts>() as u32,
            vk::ShaderStageFlags::COMPUTE,
        )?;
        Ok(GpuEvaluator {
            // The device's workgroup-count limit along x; more pairs take several
            // dispatches.
            pairs_per_dispatch: ctx.adapter().limits.max_compute_work_group_count[0]
                .saturating_mul(WORKGROUP_SIZE),
            ring: SubmissionRing::new(&ctx, 1, timeout)?,
            pipelines: BTreeMap::new(),
            pipeline_layout,
            set_layout,
            cache: PipelineCache::new(&ctx, &[])?,
            ctx,
        })
    }

    /// Splits the pairs over dispatches of at most `pairs` (rounded up to a whole
    /// workgroup) rather than the device's limit: how tests show that a list longer
    /// than one dispatch is evaluated whole.
    pub fn limit_pairs_per_dispatch(&mut self, pairs: u32) {
        self.pairs_per_dispatch = self
            .pairs_per_dispatch
            .min(pairs.max(1).next_multiple_of(WORKGROUP_SIZE));
    }

    /// What the validation layer has reported on this device.
    pub fn validation_log(&self) -> Arc<ValidationLog> {
        self.ctx.validation_log()
    }

    /// The device, as its driver names it.
    pub fn device_name(&self) -> &str {
        &self.ctx.adapter().name
    }

    /// The device it evaluates on.
    pub fn adapter(&self) -> &crate::AdapterInfo {
        self.ctx.adapter()
    }

    fn pipeline(&mut self, brdf: Brdf) -> Result<&ComputePipeline> {
        if !self.pipelines.contains_key(&brdf) {
            let pipeline = ComputePipeline::new(
                &self.ctx,
                &self.pipeline_layout,
                crate::shaders::BRDF_EVAL_COMP,
                // MODEL of variant.glsl.
                &[(crate::shader_interface::SPEC_MODEL, brdf.id())],
                &self.cache,
            )?;
            self.pipelines.insert(brdf, pipeline);
        }
        Ok(&self.pipelines[&brdf])
    }
}

impl Evaluator for GpuEvaluator {
    fn evaluate(
        &mut self,
        materials: &[Material],
        pairs: &[DirectionPair],
    ) -> Result<Vec<Vec<Lobes>>> {
        if materials.is_empty() || pairs.is_empty() {
            return Ok(vec![Vec::new(); materials.len()]);
        }
        let (pair_count, material_count, value_bytes) = self.check_request(materials, pairs)?;
        // Reflection alone: no ambient light.
        let gpu_materials: Vec<GpuMaterial> = materials
            .iter()
            .map(|m| GpuMaterial::new(m, glam::Vec3::ZERO))
            .collect();
        let pair_data: Vec<[f32; 8]> = pairs
            .iter()
            .map(|p| [p.s.x, p.s.y, p.s.z, 0.0, p.v.x, p.v.y, p.v.z, 0.0])
            .collect();
        debug_assert_eq!(size_of::<[f32; 8]>(), PAIR_BYTES);
        let usage = vk::BufferUsageFlags::STORAGE_BUFFER;
        // Shared with the submission (see `SubmissionRing::submit`): a failed wait
        // below returns early, and the ring still holds them until the GPU is done.
        let material_buffer = Arc::new(GpuBuffer::with_data(
            &self.ctx,
            "brdf materials",
            usage,
            bytemuck::cast_slice(&gpu_materials),
        )?);
        let pair_buffer = Arc::new(GpuBuffer::with_data(
            &self.ctx,
            "brdf direction pairs",
            usage,
            bytemuck::cast_slice(&pair_data),
        )?);
        let value_buffer = Arc::new(GpuBuffer::new(
            &self.ctx,
            "brdf values",
            value_bytes,
            usage,
            MemoryLocation::GpuToCpu,
        )?);
        let pool = Arc::new(DescriptorPool::new(
            &self.ctx,
            1,
            &[(vk::DescriptorType::STORAGE_BUFFER, 3)],
        )?);
        let buffer = |binding, buffer| Write::Buffer {
            binding,
            kind: vk::DescriptorType::STORAGE_BUFFER,
            buffer,
        };
        let set = pool.allocate(
            &self.set_layout,
            &[
                buffer(0, &material_buffer),
                buffer(1, &pair_buffer),
                buffer(2, &value_buffer),
            ],
        )?;
        // One dispatch per run of consecutive materials of one model.
        let mut runs: Vec<(Brdf, u32, u32)> = Vec::new();
        for (i, m) in (0..material_count).zip(materials) {
            match runs.last_mut() {
                Some((brdf, _, count)) if *brdf == m.brdf => *count += 1,
                _ => runs.push((m.brdf, i, 1)),
            }
        }
        for &(brdf, _, _) in &runs {
            self.pipeline(brdf)?;
        }
        let GpuEvaluator {
            ring,
            pipelines,
            pipeline_layout,
            pairs_per_dispatch,
            ..
        } = self;
        let pairs_per_dispatch = *pairs_per_dispatch;
        let in_use: Vec<InUse> = vec![
            material_buffer,
            pair_buffer,
            Arc::clone(&value_buffer) as InUse,
            pool,
        ];
        ring.submit(0, in_use, |rec| {
            rec.bind_compute_descriptor_set(pipeline_layout, 0, set);
            for &(brdf, first_material, count) in &runs {
                rec.bind_compute_pipeline(&pipelines[&brdf]);
                for first_pair in (0..pair_count).step_by(pairs_per_dispatch as usize) {
                    let counts = Counts {
                        pair_count,
                        first_material,
                        first_pair,
                    };
                    rec.push_constants(pipeline_layout, &counts);
                    let pairs_here = (pair_count - first_pair).min(pairs_per_dispatch);
                    rec.dispatch([pairs_here.div_ceil(WORKGROUP_SIZE), count, 1])?;
                }
            }
            // The shader's writes become visible to the host's reads after the fence.
            rec.memory_barrier(
                (
                    vk::PipelineStageFlags2::COMPUTE_SHADER,
                    vk::AccessFlags2::SHADER_STORAGE_WRITE,
                ),
                (vk::PipelineStageFlags2::HOST, vk::AccessFlags2::HOST_READ),
            );
            Ok(())
        })?;
        ring.wait(0)?;
        let values: &[[f32; 4]] = bytemuck::cast_slice(value_buffer.mapped()?);
        Ok(lobes_of(values, pairs.len()))
    }

    fn name(&self) -> String {
        format!("the renderer's GLSL on {}", self.device_name())
    }
}

/// The values the shader wrote, a diffuse and a specular vec4 per (material, pair),
/// as the lobes of each material at each of `pairs` direction pairs.
fn lobes_of(values: &[[f32; 4]], pairs: usize) -> Vec<Vec<Lobes>> {
    values
        .chunks_exact(2 * pairs)
        .map(|material| {
            material
                .chunks_exact(2)
                .map(|lobes| Lobes {
                    diffuse: glam::Vec4::from(lobes[0]).truncate(),
                    specular: glam::Vec4::from(lobes[1]).truncate(),
                })
                .collect()
        })
        .collect()
}
