//! End-to-end PNG sequence throughput against render-only, for each PNG compression
//! and encoder thread count, with the configurations interleaved round by round so
//! that a shared machine's load falls on all of them alike (docs/png-output.md).
//!
//!     cargo run --release --example png_throughput -- real 1920x1080 40 3 [OUTPUTS]
//!     cargo run --release --example png_throughput -- synthetic 1920x1080 120 3 25 [OUTPUTS]
//!     cargo run --release --example png_throughput -- save 1920x1080 20
//!
//! `real` draws the default scene's orbit on the Vulkan device (1× MSAA) as
//! `render --frames` does: render only, read back, or read back and written as PNG.
//! `synthetic` stands in for a renderer `MS` milliseconds a frame on an idle machine:
//! a fixed amount of arithmetic split over one thread per core (as lavapipe splits a
//! frame), the next frame's work overlapping the copy and hand-over of the last (as
//! frames in flight do), the frames being a real rendered picture. Its point is the
//! competition for the cores between the rasterizer and the encoders when frames come
//! faster than the renderer of today gives them. `save` times `Image::save_with` of one
//! frame at each level (encoding, writing, the fsync of the atomic write). The arguments
//! are the size, frames per configuration, rounds, (synthetic) the frame time to stand
//! in for, and the outputs, comma-separated: none, readback, LEVEL:THREADS (default
//! none,readback,fast:1,fast:2,fast:CORES,default:1,default:2). Each output's frames
//! per second and CPU time a frame (all threads, from /proc) are printed per round,
//! then their medians: on a busy machine the CPU time is the steadier figure.

use std::hint::black_box;
use std::path::Path;
use std::sync::{Arc, Barrier};
use std::time::Instant;

use shadelab::image::{Pixels, PngCompression};
use shadelab::render::{FrameOptions, Picture};
use shadelab::sequence::EncoderPool;
use shadelab::{Image, PixelFormat, Renderer, RendererOptions, Scene};

type BoxError = Box<dyn std::error::Error>;

/// One measurement: the frames per second of an output.
type Run = Box<dyn FnMut(Output) -> Result<f64, BoxError>>;

#[derive(Clone, Copy, Debug)]
enum Output {
    None,
    Readback,
    Png(PngCompression, usize),
}

impl std::fmt::Display for Output {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Output::None => write!(f, "none"),
            Output::Readback => write!(f, "readback"),
            Output::Png(level, workers) => write!(f, "png {level} x{workers}"),
        }
    }
}

fn main() -> Result<(), BoxError> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mode = args.first().map_or("real", String::as_str);
    let (width, height) = args
        .get(1)
        .and_then(|s| s.split_once('x'))
        .and_then(|(w, h)| Some((w.parse().ok()?, h.parse().ok()?)))
        .unwrap_or((1920, 1080));
    let frames: u32 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(40);
    let rounds: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(3);
    let synthetic_mode = mode == "synthetic";
    let frame_ms: f64 = match synthetic_mode {
        true => args.get(4).and_then(|s| s.parse().ok()).unwrap_or(25.0),
        false => 0.0,
    };
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    // Outputs as none, readback or LEVEL:THREADS, comma-separated.
    let list = args
        .get(if synthetic_mode { 5 } else { 4 })
        .cloned()
        .unwrap_or_else(|| format!("none,readback,fast:1,fast:2,fast:{cores},default:1,default:2"));
    let outputs = list
        .split(',')
        .map(|o| match o {
            "none" => Ok(Output::None),
            "readback" => Ok(Output::Readback),
            _ => {
                let (level, workers) = o.split_once(':').ok_or(format!("`{o}`"))?;
                Ok(Output::Png(
                    level.parse()?,
                    workers.parse().map_err(|_| format!("`{o}`"))?,
                ))
            }
        })
        .collect::<Result<Vec<Output>, String>>()?;

    let mut scene = Scene::default_scene()?;
    scene.image.width = width;
    scene.image.height = height;
    scene.image.msaa = 1;
    let dir = std::env::temp_dir().join(format!("png-throughput-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;

    let mut run: Run = match mode {
        "real" => {
            let mut renderer = Renderer::new(&RendererOptions::default())?;
            println!(
                "real: {width}x{height} on {}, {frames} frames",
                renderer.adapter().name
            );
            let dir = dir.clone();
            Box::new(move |output| real(&mut renderer, &scene, output, frames, &dir))
        }
        "synthetic" => {
            let picture =
                Renderer::new(&RendererOptions::default())?.render(&scene, PixelFormat::Srgb8)?;
            let work = calibrate(frame_ms, cores);
            println!(
                "synthetic: {width}x{height}, {frame_ms} ms a frame on {cores} threads idle, {frames} frames"
            );
            let dir = dir.clone();
            Box::new(move |output| Ok(synthetic(&picture, work, cores, output, frames, &dir)))
        }
        "save" => {
            // One frame saved again and again at each level: encoding, writing and
            // the fsync of the atomic write, on one thread.
            let picture =
                Renderer::new(&RendererOptions::default())?.render(&scene, PixelFormat::Srgb8)?;
            for level in PngCompression::ALL {
                let cpu_before = thread_cpu_seconds();
                let mut times: Vec<f64> = (0..frames)
                    .map(|k| {
                        let started = Instant::now();
                        picture
                            .save_with(dir.join(format!("{k}.png")), level)
                            .map(|()| started.elapsed().as_secs_f64() * 1e3)
                    })
                    .collect::<Result<_, _>>()?;
                let cpu = (thread_cpu_seconds() - cpu_before) * 1e3 / f64::from(frames);
                times.sort_by(f64::total_cmp);
                let size = std::fs::metadata(dir.join("0.png"))?.len();
                println!(
                    "save {:<8} median {:7.2} ms, min {:7.2} ms, {cpu:6.2} CPU ms, {size} bytes",
                    level.to_string(),
                    times[times.len() / 2],
                    times[0]
                );
            }
            return Ok(std::fs::remove_dir_all(&dir)?);
        }
        other => return Err(format!("mode `{other}` is real, synthetic or save").into()),
    };

    let mut fps: Vec<Vec<f64>> = vec![Vec::new(); outputs.len()];
    let mut cpu: Vec<Vec<f64>> = vec![Vec::new(); outputs.len()];
    for round in 0..rounds {
        for (k, &output) in outputs.iter().enumerate() {
            let before = cpu_seconds();
            let f = run(output)?;
            // CPU time a frame, every thread of the process (lavapipe's included):
            // what a frame costs, whatever else the machine is running.
            let per_frame = (cpu_seconds() - before) * 1e3 / f64::from(frames);
            println!(
                "round {round} {:<16} {f:7.2} frames/s {per_frame:7.1} CPU ms a frame",
                output.to_string()
            );
            fps[k].push(f);
            cpu[k].push(per_frame);
        }
    }
    let median = |v: &[f64]| {
        let mut v = v.to_vec();
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let none = median(&fps[0]);
    println!(
        "\n{:<16} {:>9} {:>9} {:>13}",
        "output", "frames/s", "of none", "CPU ms/frame"
    );
    for ((output, f), c) in outputs.iter().zip(&fps).zip(&cpu) {
        let m = median(f);
        println!(
            "{:<16} {m:9.2} {:8.1}% {:13.1}",
            output.to_string(),
            100.0 * m / none,
            median(c)
        );
    }
    std::fs::remove_dir_all(&dir)?;
    Ok(())
}

/// Frames per second of the default scene's orbit with `output`.
fn real(
    renderer: &mut Renderer,
    scene: &Scene,
    output: Output,
    frames: u32,
    dir: &Path,
) -> Result<f64, BoxError> {
    let camera = scene.resolved_camera();
    let mut prepared = renderer.prepare(
        scene,
        PixelFormat::Srgb8,
        FrameOptions {
            frames_in_flight: 3,
            readback: !matches!(output, Output::None),
            lend_pictures: match output {
                Output::Png(_, workers) => EncoderPool::most_held(workers),
                _ => 0,
            },
            ..FrameOptions::default()
        },
    )?;
    // The first frame uploads the scene: not counted.
    prepared.submit(&camera)?;
    prepared.finish()?;
    let mut pool = match output {
        Output::Png(level, workers) => Some(EncoderPool::with_png_compression(workers, level)),
        _ => None,
    };
    let started = Instant::now();
    let mut retire = |k: u64, picture: Option<Picture>| -> shadelab::Result<()> {
        match (&mut pool, picture) {
            (Some(pool), Some(picture)) => pool.save(dir.join(format!("{k}.png")), picture),
            _ => Ok(()),
        }
    };
    for k in 0..frames {
        if let Some(done) = prepared.submit(&camera.orbit(k as f32 / frames as f32))? {
            retire(done.index, done.picture)?;
        }
    }
    for done in prepared.finish()? {
        retire(done.index, done.picture)?;
    }
    drop(prepared);
    if let Some(pool) = pool {
        pool.finish()?;
    }
    Ok(f64::from(frames) / started.elapsed().as_secs_f64())
}

/// Iterations of [`burn`] that take `frame_ms` on `threads` threads of an idle machine.
fn calibrate(frame_ms: f64, threads: usize) -> u64 {
    let probe = 2_000_000;
    let mut best = f64::MAX;
    for _ in 0..5 {
        let started = Instant::now();
        burn(probe);
        best = best.min(started.elapsed().as_secs_f64());
    }
    // The fastest probe is the one the machine's other load disturbed least.
    (probe as f64 * frame_ms / 1000.0 / best * threads as f64) as u64
}

/// Arithmetic the optimiser cannot remove: a stand-in for rasterizing.
fn burn(iterations: u64) -> u64 {
    let mut x = 0x9e37_79b9_7f4a_7c15_u64;
    for _ in 0..iterations {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
    }
    black_box(x)
}

/// The tiles of a stand-in frame: 64 × 64 pixel tiles of 1920 × 1080.
const TILES: u64 = 30 * 17;

/// Frames per second of the stand-in renderer with `output`: each frame is `work`
/// iterations shared by `threads` threads; frame k + 1 is drawn while frame k is
/// copied out (the readback) and handed to the encoders.
fn synthetic(
    picture: &Image,
    work: u64,
    threads: usize,
    output: Output,
    frames: u32,
    dir: &Path,
) -> f64 {
    let start = Arc::new(Barrier::new(threads + 1));
    let end = Arc::new(Barrier::new(threads + 1));
    let stop = Arc::new(std::sync::atomic::AtomicBool::new(false));
    let next_tile = Arc::new(std::sync::atomic::AtomicU64::new(0));
    let rasterizers: Vec<_> = (0..threads)
        .map(|_| {
            let (start, end, stop) = (Arc::clone(&start), Arc::clone(&end), Arc::clone(&stop));
            let next_tile = Arc::clone(&next_tile);
            std::thread::spawn(move || {
                loop {
                    start.wait();
                    if stop.load(std::sync::atomic::Ordering::Relaxed) {
                        return;
                    }
                    // Tiles taken from a shared counter, as llvmpipe's threads take
                    // bins: a thread an encoder slows takes fewer, none waits idle.
                    while next_tile.fetch_add(1, std::sync::atomic::Ordering::Relaxed) < TILES {
                        burn(work / TILES);
                    }
                    end.wait();
                }
            })
        })
        .collect();
    let mut pool = match output {
        Output::Png(level, workers) => Some(EncoderPool::with_png_compression(workers, level)),
        _ => None,
    };
    let Pixels::Srgb8(pixels) = picture.pixels() else {
        unreachable!("rendered as sRGB")
    };
    let started = Instant::now();
    start.wait();
    for k in 0..frames {
        end.wait();
        // Frame k is drawn: start k + 1 (if any), then read k back.
        if k + 1 < frames {
            next_tile.store(0, std::sync::atomic::Ordering::Relaxed);
            start.wait();
        }
        if matches!(output, Output::None) {
            continue;
        }
        let copy = Image::new(
            picture.width(),
            picture.height(),
            Pixels::Srgb8(pixels.to_vec()),
        )
        .expect("same size");
        if let Some(pool) = &mut pool {
            pool.save(dir.join(format!("{k}.png")), copy)
                .expect("saves");
        }
    }
    if let Some(pool) = pool {
        pool.finish().expect("saves");
    }
    let fps = f64::from(frames) / started.elapsed().as_secs_f64();
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    start.wait();
    for r in rasterizers {
        r.join().expect("no panic");
    }
    fps
}

/// User and system CPU time of this process so far, from /proc/self/stat (Linux; 0
/// elsewhere), in clock ticks taken as 1/100 s, the Linux default.
fn cpu_seconds() -> f64 {
    stat_cpu_seconds("/proc/self/stat")
}

/// [`cpu_seconds`] of the calling thread alone.
fn thread_cpu_seconds() -> f64 {
    stat_cpu_seconds("/proc/thread-self/stat")
}

fn stat_cpu_seconds(file: &str) -> f64 {
    let Ok(stat) = std::fs::read_to_string(file) else {
        return 0.0;
    };
    // Fields after the command name, which is in parentheses and may hold spaces:
    // utime and stime are the 14th and 15th fields of the line.
    let after = stat.rsplit_once(')').map_or("", |(_, rest)| rest);
    let fields: Vec<&str> = after.split_whitespace().collect();
    let ticks = |i: usize| {
        fields
            .get(i)
            .and_then(|f| f.parse::<f64>().ok())
            .unwrap_or(0.0)
    };
    (ticks(11) + ticks(12)) / 100.0
}
