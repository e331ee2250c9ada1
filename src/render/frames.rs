//! Frames in flight: a scene prepared once — meshes, textures, shadow maps, attachments
//! and pipelines on the GPU — then drawn frame after frame from any camera, with up to
//! `frames_in_flight` submissions queued at once. The CPU records and submits frame
//! k + 1 (and reads back frame k − 1) while the GPU draws frame k; a frame slot is
//! reused only once its previous frame has completed. The first frame also uploads
//! the scene and draws its shadow maps, which every later frame reads as they are
//! ([`FrameOptions::reuse_shadow_maps`]).
//!
//! Each frame can measure itself: GPU timestamps around its passes (shadow maps, the
//! main pass with its resolve, the copy back) and pipeline statistics over the mesh
//! draws (the counts of vertex and fragment shader invocations and of clipped
//! primitives), where the device has them.

use std::collections::HashMap;
use std::sync::Arc;
use std::time::{Duration, Instant};

use ash::vk;
use glam::{Mat4, Vec3};

use super::gpu_scene::{Draw, GpuScene};
use super::gpu_types::{DrawConstants, FrameUniforms};
use super::shadows::ShadowMaps;
use super::targets::{Picture, Readback, RenderTargets};
use super::textures::GpuTextures;
use super::variant::DrawVariant;
use crate::error::{Error, Result};
use crate::scene::{Brdf, Camera};
use crate::shader_interface as si;
use crate::vk::query::PIPELINE_STATISTICS_COUNT;
use crate::vk::{
    Context, DescriptorSetLayout, GraphicsPipeline, ImageState, InUse, PipelineLayout, QueryPool,
    Recorder, SubmissionRing,
};

/// How a [`Frames`] sequence runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameOptions {
    /// Frames the GPU may have queued at once; 1 waits for each frame before the next
    /// is recorded.
    pub frames_in_flight: usize,
    /// Whether each frame's picture is read back to the host.
    pub readback: bool,
    /// Whether, on a device whose memory is the host's (a CPU rasterizer such as
    /// lavapipe), each frame draws its picture straight into the host-visible image
    /// it is read from, rather than drawing it into the device's own image and
    /// copying it into a buffer (which such a device does with a memcpy on the
    /// thread that runs its queue, before it starts on the next frame). The same
    /// picture either way; off, for comparing the two. A GPU always copies.
    pub draw_into_readback: bool,
    /// How many pictures read back the caller may hold at once lent in the buffers
    /// they were copied into, or the host images they were drawn into ([`Picture`],
    /// saved from there without a copy), rather than copied into images: that many
    /// spare readbacks are made with the frames, for a slot to draw into while its own
    /// is lent, so the device memory stays what it is from the start. A picture with no spare free is copied. Fewer
    /// spares are made where they would be more than [`MAX_SPARES`], take more than
    /// [`MAX_LENT_BYTES`] or the memory is not there; 0 lends none.
    pub lend_pictures: usize,
    /// Whether each frame times its passes and counts its shader invocations (where
    /// the device can).
    pub measure: bool,
    /// Whether every mesh is drawn with the floor pipeline instead of its own: the
    /// vertex transformed, its normal written as the colour, with the same raster
    /// state, and no background, shadow maps or wireframe. The same frames at the
    /// least cost the driver allows, for the benchmark to compare the lit ones with.
    pub floor: bool,
    /// Whether a draw leaves out the clusters of its mesh that lie outside the view
    /// and, where it culls back faces, those whose triangles all face away from the
    /// eye ([`crate::scene::clusters`]): the same picture, with those triangles never
    /// reaching the vertex shader. Off, every draw sends its whole mesh, for comparing
    /// the two.
    pub cull_clusters: bool,
    /// Whether the mesh pipelines fix the values no frame changes as specialization
    /// constants (`shaders/include/fixed_values.glsl`): the lights' always, and a
    /// material's where it is the only one drawn with its pipeline's variant, so no
    /// pipeline is added. The driver then folds them into the code instead of
    /// loading them (on llvmpipe, a load per uniform scalar for every 4 × 4 block a
    /// fragment shader shades). Off, the shaders read them from their uniform blocks,
    /// for comparing the two.
    pub fixed_values: bool,
    /// Whether the shadow maps are drawn once, by the first frame, and read by every
    /// frame after it. A prepared scene's lights and meshes never move (each frame moves
    /// only the camera), so its shadow maps are the same in every frame; off, each
    /// frame draws them again, as a scene whose lights or meshes moved would have to,
    /// for measuring what that costs.
    pub reuse_shadow_maps: bool,
}

impl Default for FrameOptions {
    fn default() -> Self {
        FrameOptions {
            frames_in_flight: 2,
            readback: true,
            draw_into_readback: true,
            lend_pictures: 0,
            measure: false,
            floor: false,
            cull_clusters: true,
            fixed_values: true,
            reuse_shadow_maps: true,
        }
    }
}

/// The most memory the spare readback buffers of one [`Frames`] may take
/// ([`FrameOptions::lend_pictures`]).
pub const MAX_LENT_BYTES: u64 = 256 << 20;

/// The most spare readback buffers one [`Frames`] makes, however small the pictures
/// ([`FrameOptions::lend_pictures`]).
pub const MAX_SPARES: usize = 64;

/// GPU time of each pass of one frame, from timestamps.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PassTimes {
    /// Rendering the shadow maps: only the first frame draws them, unless
    /// [`FrameOptions::reuse_shadow_maps`] is off, so later frames' are the cost of two
    /// timestamps (as are frames without shadow-casting lights).
    pub shadows: Duration,
    /// The background, the meshes, the wireframe and the MSAA resolve.
    pub main: Duration,
    /// Making the picture readable by the host: its copy into the readback buffer, or,
    /// where it is drawn into its readback image, only the barrier that hands it over
    /// (zero without readback).
    pub readback: Duration,
}

impl PassTimes {
    /// The whole frame on the GPU.
    pub fn total(&self) -> Duration {
        self.shadows + self.main + self.readback
    }
}

/// What the mesh draws of the main pass made the GPU do (pipeline statistics).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PipelineCounts {
    /// Triangles the input assembler read.
    pub input_primitives: u64,
    /// Vertex shader invocations (after the post-transform cache, where there is one).
    pub vertex_invocations: u64,
    /// Primitives that reached the clipping stage.
    pub clipping_invocations: u64,
    /// Primitives the clipper passed on (whole or cut).
    pub clipping_primitives: u64,
    /// Fragment shader invocations (per sample where shading is per sample).
    pub fragment_invocations: u64,
}

/// One completed frame.
#[derive(Debug)]
pub struct FrameResult {
    /// Its number, from 0 in the order frames were submitted.
    pub index: u64,
    /// The picture, when the sequence reads frames back.
    pub picture: Option<Picture>,
    /// GPU time per pass, when measuring and the device has timestamps.
    pub gpu: Option<PassTimes>,
    /// Shader invocation counts, when measuring and the device has pipeline statistics.
    pub counts: Option<PipelineCounts>,
    /// Host time spent preparing and submitting the frame (uniforms, recording,
    /// submission), not waiting for the GPU.
    pub host: Duration,
    /// Host time spent copying the picture out of the mapped buffer (none when it is
    /// lent).
    pub host_readback: Duration,
}

/// The pipelines a prepared scene draws with.
pub(crate) struct FramePipelines {
    pub background: Option<Arc<GraphicsPipeline>>,
    pub wireframe: Option<Arc<GraphicsPipeline>>,
    pub shadow: Option<Arc<GraphicsPipeline>>,
    /// Each draw's pipeline, by what its material and mesh fix.
    pub meshes: HashMap<DrawVariant, Arc<GraphicsPipeline>>,
    pub layout: Arc<PipelineLayout>,
    /// The layouts the descriptor sets were allocated with, kept while they are used.
    pub _set_layouts: [Arc<DescriptorSetLayout>; 2],
}

/// Timestamps per frame: before everything, after the shadow maps, after the main
/// pass, after the readback (the copy, or the hand-over of a picture drawn in place).
const TIMESTAMPS: u32 = 4;

/// What one frame in flight owns on the GPU: handed to the ring with each of its
/// submissions, as what they use.
struct FrameSlot {
    readback: Option<Arc<Readback>>,
    timestamps: Option<QueryPool>,
    statistics: Option<QueryPool>,
}

/// What every frame's commands use: handed to the ring with each submission, so it
/// lives until the last frame that uses it has completed, whatever drops first.
struct FrameResources {
    gpu_scene: GpuScene,
    shadows: ShadowMaps,
    textures: GpuTextures,
    targets: RenderTargets,
    pipelines: FramePipelines,
}

/// A scene on the GPU, ready to be drawn frame after frame (see the module docs).
/// Made by [`crate::Renderer::prepare`].
pub struct Frames {
    ring: SubmissionRing,
    slots: Vec<Arc<FrameSlot>>,
    /// Readback buffers out of the slots: each either holds a lent picture or is free
    /// (held here only), for a slot whose buffer is lent to draw into.
    spares: Vec<Arc<Readback>>,
    /// Per slot, the frame submitted there and not yet collected, with its host time.
    submitted: Vec<Option<(u64, Duration)>>,
    resources: Arc<FrameResources>,
    /// The uniforms of the scene's lights and materials; each frame sets its camera.
    uniforms: FrameUniforms,
    aspect: f32,
    clear: Vec3,
    cull_clusters: bool,
    reuse_shadow_maps: bool,
    /// Whether a frame has been submitted: the first one uploads the scene and draws the
    /// shadow maps the others may reuse.
    first_frame_submitted: bool,
    next: u64,
    /// Nanoseconds per timestamp tick, and the mask of its valid bits.
    tick_nanos: f64,
    tick_mask: u64,
}

/// What [`Frames::new`] is built from.
pub(crate) struct FrameParts {
    pub ctx: Arc<Context>,
    pub ring: SubmissionRing,
    pub gpu_scene: GpuScene,
    pub shadows: ShadowMaps,
    pub textures: GpuTextures,
    pub targets: RenderTargets,
    pub pipelines: FramePipelines,
    pub uniforms: FrameUniforms,
    pub aspect: f32,
    pub clear: Vec3,
}

impl Frames {
    pub(crate) fn new(parts: FrameParts, options: FrameOptions) -> Result<Self> {
        let ctx = &parts.ctx;
        let draws = parts.gpu_scene.draws();
        let groups = u32::from(draws.iter().any(|d| !d.variant.transparent))
            + u32::from(draws.iter().any(|d| d.variant.transparent));
        let mut slots = Vec::with_capacity(parts.ring.len());
        for _ in 0..parts.ring.len() {
            slots.push(Arc::new(FrameSlot {
                readback: if options.readback {
                    Some(Arc::new(parts.targets.readback(ctx)?))
                } else {
                    None
                },
                // Measuring is best effort: a device without timestamps or statistics
                // gives frames without them.
                timestamps: options
                    .measure
                    .then(|| QueryPool::timestamps(ctx, TIMESTAMPS).ok())
                    .flatten(),
                // Counted over the mesh draws, a query for the opaque ones and one for
                // the transparent ones where there are any: a frame without any mesh
                // has nothing to count.
                statistics: (options.measure && groups > 0)
                    .then(|| QueryPool::pipeline_statistics(ctx, groups).ok())
                    .flatten(),
            }));
        }
        let limits = &ctx.adapter().limits;
        let bits = limits.timestamp_valid_bits;
        let spares = match slots.first().and_then(|s| s.readback.as_ref()) {
            Some(readback) => {
                spare_readbacks(ctx, &parts.targets, readback, options.lend_pictures)?
            }
            None => Vec::new(),
        };
        Ok(Frames {
            spares,
            tick_nanos: f64::from(limits.timestamp_period),
            tick_mask: if bits >= 64 {
                u64::MAX
            } else {
                (1u64 << bits) - 1
            },
            ring: parts.ring,
            submitted: vec![None; slots.len()],
            slots,
            resources: Arc::new(FrameResources {
                gpu_scene: parts.gpu_scene,
                shadows: parts.shadows,
                textures: parts.textures,
                targets: parts.targets,
                pipelines: parts.pipelines,
            }),
            uniforms: parts.uniforms,
            aspect: parts.aspect,
            clear: parts.clear,
            cull_clusters: options.cull_clusters,
            reuse_shadow_maps: options.reuse_shadow_maps,
            first_frame_submitted: false,
            next: 0,
        })
    }

    /// How many frames may be in flight.
    pub fn frames_in_flight(&self) -> usize {
        self.slots.len()
    }

    /// Triangles the mesh draws of one frame hold (those of clusters left out
    /// included, see [`FrameOptions::cull_clusters`]).
    pub fn triangles(&self) -> u64 {
        self.resources.gpu_scene.triangles()
    }

    /// The finished picture of the frames submitted (the resolved image with MSAA),
    /// with what keeps it alive for a submission that reads it: a later submission on
    /// the queue (presenting it in a window) sees the last frame submitted before it.
    /// It is left in its colour-attachment state, or in what such a reader leaves it.
    #[cfg_attr(not(feature = "window"), allow(dead_code))]
    pub(crate) fn picture(&self) -> Result<(&crate::vk::GpuImage, InUse)> {
        let picture = self.resources.targets.picture().ok_or_else(|| {
            Error::InvalidSetting(
                "these frames draw each picture into the host image it is read back from, \
                 so there is no one picture to present: prepare frames to be shown with \
                 `readback: false` (or `draw_into_readback: false`)"
                    .into(),
            )
        })?;
        Ok((picture, Arc::clone(&self.resources) as InUse))
    }

    /// Whether each frame draws its picture straight into the host-visible image it
    /// is read back from ([`FrameOptions::draw_into_readback`], where the device
    /// allows it) rather than copying it there.
    pub fn draws_into_readback(&self) -> bool {
        self.resources.targets.draws_into_readback()
    }

    /// Whether frames carry pipeline statistics (the device has them).
    pub fn has_counts(&self) -> bool {
        self.slots.iter().all(|s| s.statistics.is_some())
    }

    /// Records and submits the next frame, seen by `camera`, without waiting for it.
    /// When its slot still held an earlier frame, that frame is waited for first and
    /// returned.
    pub fn submit(&mut self, camera: &Camera) -> Result<Option<FrameResult>> {
        let index = self.next;
        let slot = (index % self.slots.len() as u64) as usize;
        let previous = self.collect(slot)?;
        // Already waited for by `collect`, unless an earlier wait on the slot failed:
        // its uniforms are written only once the GPU is done with them.
        self.ring.wait(slot)?;
        let started = Instant::now();
        self.uniforms.set_camera(camera, self.aspect);
        let resources = &self.resources;
        resources.gpu_scene.write_uniforms(slot, &self.uniforms)?;
        let frame = &self.slots[slot];
        let picture = resources.targets.picture_for(frame.readback.as_deref())?;
        let recording = FrameRecording {
            slot,
            frame,
            picture,
            gpu_scene: &resources.gpu_scene,
            shadows: &resources.shadows,
            textures: &resources.textures,
            targets: &resources.targets,
            pipelines: &resources.pipelines,
            clear: self.clear,
            eye: camera.position,
            view_projection: self.uniforms.view_projection(),
            cull_clusters: self.cull_clusters,
            upload: !self.first_frame_submitted,
            draw_shadow_maps: !self.first_frame_submitted || !self.reuse_shadow_maps,
        };
        let in_use: Vec<InUse> = vec![Arc::clone(resources) as InUse, Arc::clone(frame) as InUse];
        self.ring.submit(slot, in_use, |rec| {
            recording.record(rec);
            Ok(())
        })?;
        // Only once the submission went in: where it failed, the next frame uploads and
        // draws the maps again (each image's recorded state then claims more than ran,
        // but both are drawn anew from UNDEFINED, `transition_discarding`).
        self.first_frame_submitted = true;
        self.submitted[slot] = Some((index, started.elapsed()));
        self.next += 1;
        Ok(previous)
    }

    /// Waits for every frame in flight and returns them, oldest first.
    pub fn finish(&mut self) -> Result<Vec<FrameResult>> {
        let n = self.slots.len() as u64;
        let mut done = Vec::new();
        for i in 0..n {
            let slot = ((self.next + i) % n) as usize;
            if let Some(result) = self.collect(slot)? {
                done.push(result);
            }
        }
        Ok(done)
    }

    /// Waits for the frame in `slot`, if it holds one, and reads its results.
    fn collect(&mut self, slot: usize) -> Result<Option<FrameResult>> {
        let Some((index, host)) = self.submitted[slot].take() else {
            return Ok(None);
        };
        self.ring.wait(slot)?;
        let read_started = Instant::now();
        let picture = self.take_picture(slot)?;
        let host_readback = read_started.elapsed();
        let frame = &self.slots[slot];
        let gpu = match &frame.timestamps {
            Some(pool) => {
                let ticks: Vec<u64> = pool
                    .results::<1>()?
                    .into_iter()
                    .map(|[t]| t & self.tick_mask)
                    .collect();
                let span = |a: usize, b: usize| {
                    // A counter that wrapped between two stamps is masked back.
                    let delta = ticks[b].wrapping_sub(ticks[a]) & self.tick_mask;
                    Duration::from_nanos((delta as f64 * self.tick_nanos).round() as u64)
                };
                Some(PassTimes {
                    shadows: span(0, 1),
                    main: span(1, 2),
                    // Without a copy the last two stamps differ only by the clock's
                    // own overhead.
                    readback: if frame.readback.is_some() {
                        span(2, 3)
                    } else {
                        Duration::ZERO
                    },
                })
            }
            None => None,
        };
        let counts = match &frame.statistics {
            Some(pool) => {
                // The opaque draws' query and the transparent draws', summed.
                let c = pool
                    .results::<PIPELINE_STATISTICS_COUNT>()?
                    .into_iter()
                    .fold([0u64; PIPELINE_STATISTICS_COUNT], |sum, q| {
                        std::array::from_fn(|i| sum[i] + q[i])
                    });
                // Vulkan writes the counters in the order of their flag bits.
                Some(PipelineCounts {
                    input_primitives: c[0],
                    vertex_invocations: c[1],
                    clipping_invocations: c[2],
                    clipping_primitives: c[3],
                    fragment_invocations: c[4],
                })
            }
            None => None,
        };
        Ok(Some(FrameResult {
            index,
            picture,
            gpu,
            counts,
            host,
            host_readback,
        }))
    }

    /// The picture in `slot`'s readback buffer, once its frame is done: lent, the slot
    /// given a free spare buffer to draw into next, where there is one; else copied
    /// into an image.
    fn take_picture(&mut self, slot: usize) -> Result<Option<Picture>> {
        let Some(readback) = self.slots[slot].readback.clone() else {
            return Ok(None);
        };
        let free = self.spares.iter().find(|s| Arc::strong_count(s) == 1);
        if let Some(spare) = free.cloned() {
            // The ring let go of the slot when its frame was waited for.
            let frame = Arc::get_mut(&mut self.slots[slot]).ok_or(Error::Internal(
                "a frame slot is still held once its frame is done",
            ))?;
            frame.readback = Some(Arc::clone(&spare));
            self.spares.retain(|s| !Arc::ptr_eq(s, &spare));
            // Free again once the caller drops the picture.
            self.spares.push(Arc::clone(&readback));
            return Ok(Some(Picture::lent(readback)));
        }
        Ok(Some(Picture::from(readback.read()?)))
    }
}

/// Up to `count` readback buffers like `like`, as many as [`MAX_SPARES`],
/// [`MAX_LENT_BYTES`] and the memory there is allow.
fn spare_readbacks(
    ctx: &Arc<Context>,
    targets: &RenderTargets,
    like: &Readback,
    count: usize,
) -> Result<Vec<Arc<Readback>>> {
    let bytes = like.bytes().max(1);
    let count = count.min(MAX_SPARES).min((MAX_LENT_BYTES / bytes) as usize);
    let mut spares = Vec::with_capacity(count);
    for _ in 0..count {
        let described = || "a spare readback buffer for a lent picture".to_owned();
        if crate::memory::reserve(described, bytes).is_err() {
            // Short of memory, the pictures beyond are copied, as without lending.
            break;
        }
        spares.push(Arc::new(targets.readback(ctx)?));
    }
    Ok(spares)
}

/// Everything one frame's recording reads.
struct FrameRecording<'a> {
    slot: usize,
    frame: &'a FrameSlot,
    /// The image the frame draws (or resolves) its picture into.
    picture: &'a crate::vk::GpuImage,
    gpu_scene: &'a GpuScene,
    shadows: &'a ShadowMaps,
    textures: &'a GpuTextures,
    targets: &'a RenderTargets,
    pipelines: &'a FramePipelines,
    clear: Vec3,
    eye: Vec3,
    /// The camera's view and projection, as the frame's uniforms have them.
    view_projection: Mat4,
    /// Whether the mesh draws leave out clusters out of sight or facing away.
    cull_clusters: bool,
    /// Whether this is the first frame, which also uploads the meshes and textures.
    upload: bool,
    /// Whether the frame draws the shadow maps: the first frame does, and each frame
    /// after it unless they are reused ([`FrameOptions::reuse_shadow_maps`]).
    draw_shadow_maps: bool,
}

impl FrameRecording<'_> {
    /// Records the depth passes, one per shadow-casting light into its tile of the
    /// atlas, with the depth-only shadow pipeline, and leaves the maps ready to be
    /// read. Without a shadow-casting light (no shadow pipeline) the atlas is only
    /// cleared. Frames that reuse the maps record none of it: the first frame's barrier
    /// into `SHADER_READ` orders its writes before every later submission's reads on
    /// the queue, and the atlas stays in that layout.
    fn record_shadow_maps(&self, rec: &Recorder<'_>) {
        let (shadows, scene, pipelines) = (self.shadows, self.gpu_scene, self.pipelines);
        // The previous frame's lighting may still be reading the maps.
        rec.transition_discarding(shadows.atlas(), ImageState::DEPTH_ATTACHMENT);
        let casting = shadows
            .slots()
            .iter()
            .enumerate()
            .filter_map(|(light, slot)| slot.as_ref().map(|s| (light, s)));
        match pipelines.shadow.as_deref() {
            Some(pipeline) if shadows.slots().iter().any(Option::is_some) => {
                for (light, slot) in casting {
                    rec.begin_depth_rendering(shadows.atlas(), shadows.tile_area(slot.tile));
                    rec.bind_pipeline(pipeline);
                    for draw in scene.draws() {
                        let constants = DrawConstants {
                            shadow_light: light as u32,
                            ..draw.constants
                        };
                        rec.push_constants(&pipelines.layout, &constants);
                        scene.record_draw(rec, draw);
                    }
                    rec.end_rendering();
                }
            }
            _ => {
                rec.begin_depth_rendering(shadows.atlas(), shadows.tile_area(0));
                rec.end_rendering();
            }
        }
        rec.transition(shadows.atlas(), ImageState::SHADER_READ);
    }

    /// Records one frame: uploads and shadow maps (the first frame only, unless the maps
    /// are drawn every frame), the background, the meshes (opaque, then transparent
    /// back to front), the wireframe, the resolve, and the copy back; with timestamps
    /// between the passes and statistics over the meshes.
    fn record(&self, rec: &Recorder<'_>) {
        let (frame, pipelines, gpu_scene) = (self.frame, self.pipelines, self.gpu_scene);
        let stamp = |query: u32| {
            if let Some(pool) = &frame.timestamps {
                rec.write_timestamp(pool, query, vk::PipelineStageFlags2::ALL_COMMANDS);
            }
        };
        if let Some(pool) = &frame.timestamps {
            rec.reset_queries(pool);
        }
        if let Some(pool) = &frame.statistics {
            rec.reset_queries(pool);
        }
        if self.upload {
            gpu_scene.record_uploads(rec);
            self.textures.record_uploads(rec);
        }
        stamp(0);
        let layout = &pipelines.layout;
        rec.bind_descriptor_set(layout, 0, gpu_scene.descriptor_set(self.slot));
        if self.draw_shadow_maps {
            self.record_shadow_maps(rec);
        }
        stamp(1);
        self.targets
            .begin(rec, self.clear.extend(1.0).to_array(), self.picture);
        // The opaque meshes first, then the background where none of them drew (its
        // depth test against the far plane), so its pixels are shaded once at most;
        // then what lets it show through. The statistics count the mesh draws alone.
        let (opaque, transparent) = gpu_scene.draws_from(self.eye);
        let mut meshes = MeshRecording {
            rec,
            pipelines,
            gpu_scene,
            view: self
                .cull_clusters
                .then_some((self.eye, self.view_projection)),
            bound: None,
            material: None,
        };
        // A query for each non-empty group (the pool has as many). lavapipe (Mesa 22.3)
        // crashes on a statistics query begun before any mesh pipeline is bound, or
        // one that counts no draw: each query begins with its group's first pipeline.
        let statistics = frame.statistics.as_ref();
        let mut query = 0;
        let mut count = |meshes: &mut MeshRecording<'_, '_>, draws: &[&Draw]| {
            let (Some(pool), Some(first)) = (statistics, draws.first()) else {
                meshes.record(draws);
                return;
            };
            meshes.bind(first);
            rec.begin_query(pool, query);
            meshes.record(draws);
            rec.end_query(pool, query);
            query += 1;
        };
        let draw_background = |meshes: &mut MeshRecording<'_, '_>| {
            if let Some(background) = &pipelines.background {
                rec.bind_pipeline(background);
                rec.draw(3);
                meshes.bound = None;
            }
        };
        // lavapipe (Mesa 22.3) crashes drawing the background after a mesh whose model
        // evaluates the Fresnel equation (glass, the original Cook-Torrance) in a
        // command buffer that counts pipeline statistics: such frames draw it first,
        // shading all of it, as frames did before it moved behind the meshes.
        let background_first = statistics.is_some()
            && opaque
                .iter()
                .any(|d| matches!(d.variant.brdf, Brdf::Glass | Brdf::CookTorranceBeckmann));
        if background_first {
            draw_background(&mut meshes);
        }
        count(&mut meshes, &opaque);
        if !background_first {
            draw_background(&mut meshes);
        }
        count(&mut meshes, &transparent);
        if let Some(wireframe) = &pipelines.wireframe {
            rec.bind_pipeline(wireframe);
            for draw in gpu_scene.draws() {
                rec.push_constants(layout, &draw.constants);
                gpu_scene.record_wireframe(rec, draw);
            }
        }
        self.targets.end(rec);
        stamp(2);
        if let Some(readback) = &frame.readback {
            readback.record_read_back(rec, self.picture);
        }
        stamp(3);
    }
}

/// The mesh draws of one frame: pipelines and material sets bound as they change.
struct MeshRecording<'a, 'r> {
    rec: &'a Recorder<'r>,
    pipelines: &'a FramePipelines,
    gpu_scene: &'a GpuScene,
    /// The eye and view projection the draws leave out clusters out of sight of or
    /// facing away from, if they do.
    view: Option<(Vec3, Mat4)>,
    /// The variant whose pipeline is bound, while a mesh pipeline is.
    bound: Option<DrawVariant>,
    /// The material whose descriptor set is bound.
    material: Option<u32>,
}

impl MeshRecording<'_, '_> {
    /// Binds `draw`'s pipeline unless it is bound.
    fn bind(&mut self, draw: &Draw) {
        if self.bound != Some(draw.variant) {
            self.rec
                .bind_pipeline(&self.pipelines.meshes[&draw.variant]);
            self.bound = Some(draw.variant);
        }
    }

    fn record(&mut self, draws: &[&Draw]) {
        let (rec, layout) = (self.rec, &self.pipelines.layout);
        for draw in draws {
            self.bind(draw);
            if self.material != Some(draw.constants.material_index) {
                let set = self.gpu_scene.material_set(draw);
                rec.bind_descriptor_set(layout, si::SET_MATERIAL, set);
                self.material = Some(draw.constants.material_index);
            }
            rec.push_constants(layout, &draw.constants);
            match self.view {
                Some((eye, view_projection)) => {
                    self.gpu_scene
                        .record_draw_seen_from(rec, draw, eye, view_projection)
                }
                None => self.gpu_scene.record_draw(rec, draw),
            }
        }
    }
}
