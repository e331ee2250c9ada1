//! A soak in small: a prepared scene drawn a few hundred frames, with frames in flight,
//! timestamps, statistics and readback, holds at its last frame exactly the device
//! memory it held after its first twenty, and (on Linux) as many open files; dropped,
//! it gives back all it took. `scripts/soak.sh` runs the 10,000-frame version through
//! the command line (docs/soak.md).
//!
//! One test in a binary of its own: open files are counted for the whole process, and
//! another test running beside it would open and close its own.

mod common;

use glam::Vec3;
use shadelab::render::FrameOptions;
use shadelab::resources::ResourceSample;
use shadelab::scene::{Light, LightKind};
use shadelab::{PixelFormat, Renderer};

/// Frames drawn before the figures are taken to compare with: pools and caches of
/// the driver and the validation layer fill over the first few.
const WARM_UP: u64 = 20;
/// Frames drawn in all.
const FRAMES: u64 = 300;

fn sample(frame: u64, renderer: &Renderer) -> ResourceSample {
    ResourceSample::now(frame, renderer.device_memory())
}

#[test]
fn frame_after_frame_nothing_is_allocated_or_opened_that_stays() {
    // Shadow maps, MSAA and its resolve: every pass a frame can have.
    let mut scene = common::sphere_scene(
        32,
        vec![Light {
            shadows: true,
            ..Light::new(LightKind::Directional {
                direction: Vec3::new(0.3, -1.0, -0.4),
            })
        }],
    );
    scene.image.msaa = 4;
    let camera = scene.resolved_camera();
    let mut gpu = common::gpu();
    let before = gpu.renderer().device_memory();
    let mut frames = gpu
        .renderer()
        .prepare(
            &scene,
            PixelFormat::Srgb8,
            // Read back (pictures lent, with two spare buffers) and measured: every
            // buffer and query a frame can use.
            FrameOptions {
                frames_in_flight: 3,
                measure: true,
                lend_pictures: 2,
                ..FrameOptions::default()
            },
        )
        .unwrap();
    let mut warm = None;
    let mut retired = 0;
    for k in 0..FRAMES {
        let view = camera.orbit((k % 12) as f32 / 12.0);
        if let Some(done) = frames.submit(&view).unwrap() {
            assert!(
                done.picture.is_some(),
                "frame {} was not read back",
                done.index
            );
            retired += 1;
        }
        if k + 1 == WARM_UP {
            warm = Some(sample(WARM_UP, gpu.renderer()));
        }
    }
    retired += frames.finish().unwrap().len() as u64;
    let end = sample(FRAMES, gpu.renderer());
    let warm = warm.expect("the warm-up is shorter than the run");
    assert_eq!(retired, FRAMES);
    assert!(warm.device.allocations > before.allocations, "{warm:?}");
    assert_eq!(
        end.device, warm.device,
        "device memory after frame {WARM_UP} and after frame {FRAMES}"
    );
    // Where the system counts open files (Linux); elsewhere there is nothing to compare.
    if let (Some(warm_fds), Some(end_fds)) = (warm.open_fds, end.open_fds) {
        assert_eq!(
            end_fds, warm_fds,
            "open file descriptors after frame {WARM_UP} and after frame {FRAMES}"
        );
    }

    drop(frames);
    assert_eq!(
        gpu.renderer().device_memory().allocations,
        before.allocations,
        "the frames' allocations outlive them"
    );
    gpu.assert_clean();
}
