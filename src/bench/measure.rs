//! Running one benchmark scene: warm-up frames, then frames in flight for a duration
//! or a count, each frame's GPU pass times, host time and the interval at which frames
//! retire; and the time to the first frame with a cold and a warm pipeline cache.

use std::path::Path;
use std::time::{Duration, Instant};

use super::scenes::{BuiltScene, Output};
use crate::error::Result;
use crate::render::{FrameOptions, FrameResult, PassTimes, PipelineCounts};
use crate::resources::Series;
use crate::sequence::EncoderPool;
use crate::{PixelFormat, Renderer, RendererOptions, Scene};

/// How a scene is measured: for how long, and with which of the renderer's savings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Measure for this long…
    pub duration: Duration,
    /// …or this many frames, when set.
    pub frames: Option<u32>,
    /// Frames drawn and waited for before anything is counted.
    pub warmup: u32,
    /// Frames the GPU may have queued at once.
    pub frames_in_flight: usize,
    /// [`FrameOptions::cull_clusters`]: off, every draw sends its whole mesh.
    pub cull_clusters: bool,
    /// [`FrameOptions::fixed_values`]: off, the shaders read the lights and materials
    /// from their uniform blocks.
    pub fixed_values: bool,
    /// [`FrameOptions::draw_into_readback`]: off, every picture read back is copied.
    pub draw_into_readback: bool,
    /// [`FrameOptions::reuse_shadow_maps`]: off, every frame draws its shadow maps.
    pub reuse_shadow_maps: bool,
}

/// One measured frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameSample {
    /// From the previous frame's retirement to this one's, as the host saw it.
    pub interval: Duration,
    /// GPU time per pass, where the device has timestamps.
    pub gpu: Option<PassTimes>,
    /// Host time spent on the frame: uniforms, recording, submission, and copying the
    /// picture out of mapped memory.
    pub host: Duration,
}

/// A measured scene.
#[derive(Debug, Clone)]
pub struct SceneRun {
    /// The frames counted, in order.
    pub samples: Vec<FrameSample>,
    /// From the first counted submission until the last frame was retired (and, for
    /// PNG output, written).
    pub wall: Duration,
    /// Triangles one frame's mesh draws rasterize.
    pub triangles: u64,
    /// What the mesh draws of the last frame made the GPU do.
    pub counts: Option<PipelineCounts>,
}

impl SceneRun {
    /// Adds `later`'s frames, wall time and counts (a later round of the same scene).
    pub fn join(&mut self, later: SceneRun) {
        self.samples.extend(later.samples);
        self.wall += later.wall;
        self.counts = later.counts.or(self.counts);
    }

    /// Frames per second over the measured wall time.
    pub fn fps(&self) -> f64 {
        self.samples.len() as f64 / self.wall.as_secs_f64().max(f64::EPSILON)
    }
}

/// Frames per turn of the orbiting camera: every device sees the same dozen views in
/// turn, so runs of different lengths (a slow device's 40 frames, a fast one's 4000)
/// measure the same mix of views.
const ORBIT_VIEWS: u64 = 12;

/// How the meshes of a measured scene are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pipelines {
    /// With their materials, lights, shadows and background: the scene itself.
    Lit,
    /// With the floor pipeline (`FrameOptions::floor`): transformed, the normal written,
    /// the same raster state and nothing else. The same frames at the least cost the
    /// driver allows.
    Floor,
}

/// What every benchmark frame is drawn into: what `render` writes as PNG.
pub(crate) const FORMAT: PixelFormat = PixelFormat::Srgb8;

/// Draws `built` frame after frame (the camera stepping round the scene, where the
/// scene orbits) with `pipelines` and measures it. `resources`, when given, is
/// sampled as frames retire (the frame: how many were drawn, warm-up included) and
/// once more when the last is written.
pub fn run_scene(
    renderer: &mut Renderer,
    built: &BuiltScene,
    limits: Limits,
    pipelines: Pipelines,
    mut resources: Option<&mut Series>,
) -> Result<SceneRun> {
    let scene = &built.scene;
    let camera = scene.resolved_camera();
    // The PNG output's encoder threads, and so the pictures they may hold at once.
    let encoder_threads = EncoderPool::default_workers();
    let mut frames = renderer.prepare(
        scene,
        FORMAT,
        FrameOptions {
            frames_in_flight: limits.frames_in_flight,
            readback: built.output != Output::None,
            draw_into_readback: limits.draw_into_readback,
            reuse_shadow_maps: limits.reuse_shadow_maps,
            // The PNG files are encoded from the buffers read back into, as
            // `render --frames` writes them; the readback scene reads each picture
            // there, every byte, and lets it go (one spare buffer is enough).
            lend_pictures: match built.output {
                Output::Png => EncoderPool::most_held(encoder_threads),
                Output::Readback => 1,
                Output::None => 0,
            },
            measure: true,
            floor: pipelines == Pipelines::Floor,
            cull_clusters: limits.cull_clusters,
            fixed_values: limits.fixed_values,
        },
    )?;
    let renderer = &*renderer;
    if let Some(series) = resources.as_deref_mut() {
        series.frame(0, || renderer.device_memory());
    }
    let view = |k: u64| {
        if built.orbit {
            camera.orbit((k % ORBIT_VIEWS) as f32 / ORBIT_VIEWS as f32)
        } else {
            camera
        }
    };
    // Warm-up: the first frame also uploads the scene; waiting for the warm-up frames
    // leaves the queue empty, so counting starts from a clean state.
    for k in 0..u64::from(limits.warmup.max(1)) {
        frames.submit(&view(k))?;
    }
    frames.finish()?;

    let output_dir = (built.output == Output::Png)
        .then(scratch_dir)
        .transpose()?;
    let mut encoders = output_dir
        .as_ref()
        .map(|_| EncoderPool::new(encoder_threads));
    let mut samples = Vec::new();
    let mut counts = None;
    let started = Instant::now();
    let mut last_retired = started;
    let mut retire = |done: FrameResult| -> Result<()> {
        let now = Instant::now();
        samples.push(FrameSample {
            interval: now - last_retired,
            gpu: done.gpu,
            host: done.host + done.host_readback,
        });
        last_retired = now;
        counts = done.counts.or(counts);
        if let (Output::Readback, Some(picture)) = (built.output, &done.picture) {
            std::hint::black_box(picture.word_sum()?);
        }
        if let (Some(pool), Some(dir), Some(picture)) = (&mut encoders, &output_dir, done.picture) {
            pool.save(dir.join(format!("{}.png", done.index)), picture)?;
        }
        if let Some(series) = resources.as_deref_mut() {
            series.frame(done.index + 1, || renderer.device_memory());
        }
        Ok(())
    };
    let mut k = u64::from(limits.warmup.max(1));
    let mut submitted = 0u32;
    loop {
        let enough = match limits.frames {
            Some(n) => submitted >= n,
            None => started.elapsed() >= limits.duration && submitted > 0,
        };
        if enough {
            break;
        }
        if let Some(done) = frames.submit(&view(k))? {
            retire(done)?;
        }
        k += 1;
        submitted += 1;
    }
    for done in frames.finish()? {
        retire(done)?;
    }
    if let Some(pool) = encoders {
        log::debug!(
            "{} frames saved by the rendering thread, the encoders behind",
            pool.saved_by_caller()
        );
        pool.finish()?;
    }
    let wall = started.elapsed();
    if let Some(series) = resources {
        series.finish(k, renderer.device_memory());
    }
    if let Some(dir) = output_dir {
        // Only our own numbered files are in it.
        let _ = std::fs::remove_dir_all(dir);
    }
    Ok(SceneRun {
        samples,
        wall,
        triangles: frames.triangles(),
        counts,
    })
}

/// A fresh folder under the system's temporary folder.
fn scratch_dir() -> Result<std::path::PathBuf> {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.subsec_nanos());
    let dir = std::env::temp_dir().join(format!("shadelab-bench-{}-{nanos}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| crate::error::OutputError::io(&dir, e))?;
    Ok(dir)
}

/// Time to the first frame of `scene`, from opening the device to the picture in host
/// memory, with an empty pipeline cache and then with the cache the first run left.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Startup {
    /// With an empty pipeline cache.
    pub cold: Duration,
    /// With the cache the cold run saved.
    pub warm: Duration,
    /// Pipelines the warm run's driver says it found in the cache.
    pub warm_cache_hits: usize,
    /// Pipelines built in each run.
    pub pipelines: usize,
}

/// Measures [`Startup`] with renderers made from `options` and a scratch cache folder.
pub fn startup(options: &RendererOptions, scene: &Scene) -> Result<Startup> {
    let dir = scratch_dir()?;
    let result = startup_in(options, scene, &dir);
    let _ = std::fs::remove_dir_all(&dir);
    result
}

fn startup_in(options: &RendererOptions, scene: &Scene, cache: &Path) -> Result<Startup> {
    let options = RendererOptions {
        pipeline_cache_dir: Some(cache.to_owned()),
        ..options.clone()
    };
    let first_frame = || -> Result<(Duration, usize, usize)> {
        let started = Instant::now();
        let mut renderer = Renderer::new(&options)?;
        renderer.render(scene, FORMAT)?;
        let elapsed = started.elapsed();
        renderer.save_pipeline_cache()?;
        Ok((
            elapsed,
            renderer.pipelines_built(),
            renderer.pipelines_from_cache(),
        ))
    };
    let (cold, pipelines, _) = first_frame()?;
    let (warm, _, warm_cache_hits) = first_frame()?;
    Ok(Startup {
        cold,
        warm,
        warm_cache_hits,
        pipelines,
    })
}
