//! Image sequences: a camera orbit rendered frame after frame to numbered files, with
//! the GPU drawing frame k + 1 while frame k is read back, and PNG (or EXR) encoding
//! on worker threads, so the GPU, the copy and the encoders overlap. A sequence can
//! be split across machines: shard K of M renders frames K, K + M, K + 2M, …, as a
//! batch scheduler's indexed jobs (a Kubernetes Indexed Job, a Slurm array) expect.

use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::sync::mpsc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crate::error::{Error, Result};
use crate::image::{PixelFormat, PngCompression};
use crate::render::{FrameOptions, FrameResult, Picture, Renderer};
use crate::resources::Series;
use crate::scene::Scene;

/// Which frames of a sequence one job renders: those whose number is `index` modulo
/// `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This job's number, from 0.
    pub index: u32,
    /// How many jobs share the sequence.
    pub count: u32,
}

impl Shard {
    /// The whole sequence.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// The frame numbers of this shard among `frames`.
    pub fn frames(self, frames: u32) -> impl Iterator<Item = u32> {
        (self.index..frames).step_by(self.count as usize)
    }
}

impl FromStr for Shard {
    type Err = String;

    /// `K/M` with 0 ≤ K < M.
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        let bad = || format!("`{s}` is not K/M with 0 <= K < M, e.g. 0/4");
        let (k, m) = s.split_once('/').ok_or_else(bad)?;
        let (index, count): (u32, u32) = (
            k.trim().parse().map_err(|_| bad())?,
            m.trim().parse().map_err(|_| bad())?,
        );
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

/// The file of frame `frame` of a sequence of `frames` named after `out`:
/// `orbit.png` → `orbit-0007.png`, with at least four digits and as many as the last
/// frame needs.
pub fn frame_path(out: &Path, frame: u32, frames: u32) -> PathBuf {
    let digits = frames.saturating_sub(1).max(1).ilog10() as usize + 1;
    let width = digits.max(4);
    let stem = out
        .file_stem()
        .map_or_else(|| "frame".into(), |s| s.to_string_lossy().into_owned());
    let name = match out.extension() {
        Some(ext) => format!("{stem}-{frame:0width$}.{}", ext.to_string_lossy()),
        None => format!("{stem}-{frame:0width$}"),
    };
    out.with_file_name(name)
}

/// Worker threads that save images, fed through a bounded queue, at idle priority: they
/// take only the CPU the renderer leaves (on lavapipe the rasterizer's own threads want
/// every core, and an encoder at the normal priority takes its time out of theirs).
/// When the queue is full — the encoders are behind, or something else on the machine
/// leaves them no idle time — the caller saves the image itself, at its own priority,
/// so a sequence always progresses, a slow disk or encoder holds the renderer back
/// instead of filling memory, and no more images are held than the queue has room for.
pub struct EncoderPool {
    queue: Option<mpsc::SyncSender<(PathBuf, Picture)>>,
    workers: Vec<JoinHandle<Result<()>>>,
    png: PngCompression,
    saved_by_caller: u64,
}

impl EncoderPool {
    /// `workers` threads (at least one), with room for two images each in the queue,
    /// writing PNGs at [`PngCompression::SEQUENCE`].
    pub fn new(workers: usize) -> EncoderPool {
        EncoderPool::with_png_compression(workers, PngCompression::SEQUENCE)
    }

    /// [`EncoderPool::new`] writing PNGs at `png`.
    pub fn with_png_compression(workers: usize, png: PngCompression) -> EncoderPool {
        let workers = workers.max(1);
        EncoderPool::with_queue(workers, queue_capacity(workers), png)
    }

    /// `workers` threads fed through a queue of `capacity` images.
    fn with_queue(workers: usize, capacity: usize, png: PngCompression) -> EncoderPool {
        let (queue, jobs) = mpsc::sync_channel::<(PathBuf, Picture)>(capacity);
        let jobs = std::sync::Arc::new(std::sync::Mutex::new(jobs));
        let workers = (0..workers)
            .map(|_| {
                let jobs = std::sync::Arc::clone(&jobs);
                std::thread::spawn(move || -> Result<()> {
                    // Where the system refuses, the worker encodes at the normal
                    // priority, as it did before.
                    lower_to_idle_priority();
                    loop {
                        // Holding the lock only while taking a job lets the others encode.
                        let job = jobs
                            .lock()
                            .unwrap_or_else(|poisoned| poisoned.into_inner())
                            .recv();
                        let Ok((path, picture)) = job else {
                            return Ok(());
                        };
                        picture.save_with(&path, png)?;
                    }
                })
            })
            .collect();
        EncoderPool {
            queue: Some(queue),
            workers,
            png,
            saved_by_caller: 0,
        }
    }

    /// The most pictures a pool of `workers` threads holds at once: its queue full and
    /// one being saved by each worker. (One the caller saves itself is saved before
    /// `save` returns.)
    pub fn most_held(workers: usize) -> usize {
        let workers = workers.max(1);
        queue_capacity(workers) + workers
    }

    /// The number of encoder threads for this machine: one per core, leaving one for
    /// the renderer where there are more than two. At [`PngCompression::SEQUENCE`] one
    /// thread would keep up with lavapipe on two cores, and a second costs no CPU
    /// (1 and 2 measured alike, docs/png-output.md); it is kept because it waits out
    /// the other's fsync on a slow disk and doubles the rate at the slower levels,
    /// where encoding, not rendering, bounds a sequence.
    pub fn default_workers() -> usize {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        if cores > 2 { cores - 1 } else { cores }
    }

    /// Queues `picture` (an image, or a frame's picture lent in its readback buffer,
    /// which is then drawn into again once saved) to be saved as `path`, or saves it
    /// here where the queue is full. When a worker has stopped, its error (which file,
    /// and why: a full disk) is returned and the pool is finished.
    pub fn save(&mut self, path: PathBuf, picture: impl Into<Picture>) -> Result<()> {
        let job = match &self.queue {
            Some(queue) => queue.try_send((path, picture.into())),
            None => return self.stopped(),
        };
        match job {
            Ok(()) => Ok(()),
            Err(mpsc::TrySendError::Full((path, picture))) => {
                self.saved_by_caller += 1;
                picture.save_with(&path, self.png)
            }
            Err(mpsc::TrySendError::Disconnected(_)) => self.stopped(),
        }
    }

    /// How many images [`EncoderPool::save`] saved itself, the queue being full.
    pub fn saved_by_caller(&self) -> u64 {
        self.saved_by_caller
    }

    /// The error of the worker that stopped, the pool finished.
    fn stopped(&mut self) -> Result<()> {
        match self.join_workers() {
            Err(e) => Err(e),
            Ok(()) => Err(Error::Internal(
                "the image encoders stopped without an error",
            )),
        }
    }

    /// Waits for every queued image to be saved; the first error of any worker.
    pub fn finish(mut self) -> Result<()> {
        self.join_workers()
    }

    /// Closes the queue and waits for the workers: the first error of any.
    fn join_workers(&mut self) -> Result<()> {
        self.queue = None;
        let mut first = Ok(());
        for worker in self.workers.drain(..) {
            let outcome = worker
                .join()
                .unwrap_or(Err(Error::Internal("an image encoder panicked")));
            if first.is_ok() {
                first = outcome;
            }
        }
        first
    }
}

/// Room for two pictures a worker in a pool's queue.
fn queue_capacity(workers: usize) -> usize {
    2 * workers
}

/// Moves the calling thread to the idle scheduling class (Linux's `SCHED_IDLE`): it
/// runs only where no thread of the normal class wants the core, and a waking one takes
/// the core back at once (a nice value of 19 does not: the scheduler still lets it run
/// out its slice). Returns whether the system took it; elsewhere than Linux, nothing.
fn lower_to_idle_priority() -> bool {
    #[cfg(target_os = "linux")]
    {
        let param = libc::sched_param { sched_priority: 0 };
        // SAFETY: sched_setscheduler only reads `param`, a live local, during the call;
        // pid 0 is the calling thread.
        let status = unsafe { libc::sched_setscheduler(0, libc::SCHED_IDLE, &param) };
        status == 0
    }
    #[cfg(not(target_os = "linux"))]
    {
        false
    }
}

impl Drop for EncoderPool {
    fn drop(&mut self) {
        // Closing the queue ends the workers; an unfinished pool's errors are lost.
        self.queue = None;
        for worker in self.workers.drain(..) {
            let _ = worker.join();
        }
    }
}

/// How an orbit is rendered.
#[derive(Debug, Clone)]
pub struct OrbitOptions {
    /// Frames in the whole orbit (one full turn).
    pub frames: u32,
    /// Which of them this job renders.
    pub shard: Shard,
    /// Named like `frame_path` says after this file; its extension picks PNG or EXR.
    pub out: PathBuf,
    /// Frames the GPU may have queued at once.
    pub frames_in_flight: usize,
    /// Encoder threads.
    pub encoders: usize,
    /// How hard PNG frames are compressed.
    pub png_compression: PngCompression,
}

/// What an orbit took.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitStats {
    /// Frames written.
    pub frames: u32,
    /// From the first submission to the last file written.
    pub elapsed: Duration,
    /// Frames the rendering thread saved itself, the encoders being behind
    /// ([`EncoderPool::save`]).
    pub saved_by_renderer: u64,
}

impl OrbitStats {
    /// Frames written per second.
    pub fn frames_per_second(&self) -> f64 {
        f64::from(self.frames) / self.elapsed.as_secs_f64().max(f64::EPSILON)
    }
}

/// Renders this shard's frames of one turn of the camera round the scene's target
/// and writes them as numbered files; `progress` is told of each frame written.
/// `resources`, when given, is sampled as frames are written (the frame: how many
/// this job has written) and once more when the last file is.
pub fn render_orbit(
    renderer: &mut Renderer,
    scene: &Scene,
    options: &OrbitOptions,
    mut resources: Option<&mut Series>,
    mut progress: impl FnMut(u32),
) -> Result<OrbitStats> {
    let format = PixelFormat::for_path(&options.out)?;
    let shard = options.shard;
    if shard.index >= options.frames {
        return Err(Error::InvalidSetting(format!(
            "--shard {}/{} selects no frame of {}: K must be below the number of frames",
            shard.index, shard.count, options.frames
        )));
    }
    let camera = scene.resolved_camera();
    let mut frames = renderer.prepare(
        scene,
        format,
        FrameOptions {
            frames_in_flight: options.frames_in_flight,
            readback: true,
            // Each picture the encoders may hold is saved from its readback buffer.
            lend_pictures: EncoderPool::most_held(options.encoders),
            ..FrameOptions::default()
        },
    )?;
    let renderer = &*renderer;
    if let Some(series) = resources.as_deref_mut() {
        series.frame(0, || renderer.device_memory());
    }
    // The k-th frame submitted is number index + k·count (nothing listed up front: a
    // sequence of 4 billion frames takes no memory before its first).
    let number_of = |k: u64| (u64::from(shard.index) + k * u64::from(shard.count)) as u32;
    let mut encoders = EncoderPool::with_png_compression(options.encoders, options.png_compression);
    let started = Instant::now();
    let mut written = 0;
    let mut save = |done: FrameResult| -> Result<()> {
        let number = number_of(done.index);
        let picture = done
            .picture
            .ok_or(Error::Internal("a frame of an orbit was not read back"))?;
        encoders.save(frame_path(&options.out, number, options.frames), picture)?;
        written += 1;
        if let Some(series) = resources.as_deref_mut() {
            series.frame(u64::from(written), || renderer.device_memory());
        }
        progress(number);
        Ok(())
    };
    for number in shard.frames(options.frames) {
        let view = camera.orbit(number as f32 / options.frames as f32);
        if let Some(done) = frames.submit(&view)? {
            save(done)?;
        }
    }
    for done in frames.finish()? {
        save(done)?;
    }
    let saved_by_renderer = encoders.saved_by_caller();
    encoders.finish()?;
    if let Some(series) = resources {
        // Every file is written and the frames are still on the GPU: what the run
        // holds at its end.
        series.finish(u64::from(written), renderer.device_memory());
    }
    drop(frames);
    Ok(OrbitStats {
        frames: written,
        elapsed: started.elapsed(),
        saved_by_renderer,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::image::Image;

    #[test]
    fn shards_split_a_sequence_without_gaps_or_overlaps() {
        let shards: Vec<Shard> = (0..3).map(|k| format!("{k}/3").parse().unwrap()).collect();
        let mut all: Vec<u32> = shards.iter().flat_map(|s| s.frames(10)).collect();
        all.sort_unstable();
        assert_eq!(all, (0..10).collect::<Vec<_>>());
        assert_eq!(shards[1].frames(10).collect::<Vec<_>>(), [1, 4, 7]);
        for bad in ["3/3", "1/0", "1", "a/b", "-1/2"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
    }

    #[test]
    fn frames_are_numbered_with_enough_digits() {
        let out = Path::new("out/orbit.png");
        assert_eq!(frame_path(out, 7, 120), Path::new("out/orbit-0007.png"));
        assert_eq!(
            frame_path(out, 12345, 20000),
            Path::new("out/orbit-12345.png")
        );
        assert_eq!(
            frame_path(Path::new("a.exr"), 0, 1),
            Path::new("a-0000.exr")
        );
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn encoders_run_at_idle_priority() {
        let policy = std::thread::spawn(|| {
            assert!(lower_to_idle_priority());
            // SAFETY: reads the calling thread's policy; no pointer is passed.
            unsafe { libc::sched_getscheduler(0) }
        })
        .join()
        .unwrap();
        assert_eq!(policy, libc::SCHED_IDLE);
    }

    #[test]
    fn encoder_pools_write_every_image_losslessly_and_leave_no_temporary_files() {
        let dir = std::env::temp_dir().join(format!("shadelab-pool-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let images: Vec<Image> = (0..6u8)
            .map(|k| {
                let pixels = (0..4 * 24 * 16)
                    .map(|i| (i as u8).wrapping_mul(k + 1))
                    .collect();
                Image::new(24, 16, crate::image::Pixels::Srgb8(pixels)).unwrap()
            })
            .collect();
        // The last pool's queue holds nothing: an image is handed over only to a
        // worker waiting for one, and the caller saves each one it finds busy.
        let pools = [
            (1, 2, PngCompression::SEQUENCE),
            (3, 6, PngCompression::Best),
            (1, 0, PngCompression::Default),
        ];
        for (workers, capacity, png) in pools {
            let mut pool = EncoderPool::with_queue(workers, capacity, png);
            for (k, image) in images.iter().enumerate() {
                pool.save(dir.join(format!("{png}-{k}.png")), image.clone())
                    .unwrap();
            }
            if capacity == 0 {
                assert!(pool.saved_by_caller() > 0);
            }
            pool.finish().unwrap();
            for (k, image) in images.iter().enumerate() {
                let decoded = image::open(dir.join(format!("{png}-{k}.png")))
                    .unwrap()
                    .into_rgba8();
                let crate::image::Pixels::Srgb8(expected) = image.pixels() else {
                    unreachable!()
                };
                assert!(decoded.as_raw() == expected, "{png} frame {k}");
            }
        }
        let mut names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(names.len(), 18, "{names:?}");
        assert!(names.iter().all(|n| !n.starts_with('.')), "{names:?}");
    }
}
