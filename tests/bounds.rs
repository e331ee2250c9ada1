//! Sizes the user controls are checked before memory is taken: each case that used to
//! abort the process (`memory allocation of … failed`, `capacity overflow`) or was
//! silently clamped, driven through the binary, is refused with one message that says
//! what it would take, or is measured as asked.

mod common;

use common::cli::{assert_refused, scratch};

#[test]
fn requests_bigger_than_the_memory_are_refused_before_allocating() {
    let dir = scratch("memory-bounds");
    // Brdf: 10^11 pairs would take 25.6 TB; u64::MAX pairs overflow any product.
    for pairs in ["100000000000", "18446744073709551615"] {
        assert_refused(
            &dir,
            &["brdf", "--backend", "cpu", "--pairs", pairs],
            &[],
            &[],
            &["direction pairs would take about", "--max-memory"],
        );
    }
    // The CPU reference's samples: 16384² pixels at 8 samples, about 38 GB.
    assert_refused(
        &dir,
        &[
            "render",
            "--backend",
            "cpu",
            "--size",
            "16384x16384",
            "--msaa",
            "8",
            "--max-memory",
            "8G",
            "--out",
            "big.png",
        ],
        &[],
        &[],
        &[
            "16384x16384 picture at 8 samples",
            "would take about",
            "8.0 GB that --max-memory allows",
        ],
    );
    // The largest documented shape: 8192 × 8192 quads of a torus.
    assert_refused(
        &dir,
        &[
            "render",
            "--backend",
            "cpu",
            "--mesh",
            "torus:rings=8192,sides=8192",
            "--max-memory",
            "2G",
            "--out",
            "torus.png",
        ],
        &[],
        &[],
        &["the shape `torus:rings=8192,sides=8192` would take about"],
    );
    // An OBJ file is counted before tobj reads it: 100,000 faces of 30 corners
    // (2.8 million triangles) in 10 MB of text.
    let corners = vec!["1"; 30].join(" ");
    let faces = format!("f {corners}\n").repeat(100_000);
    std::fs::write(dir.join("fans.obj"), format!("v 0 0 0\n{faces}")).unwrap();
    assert_refused(
        &dir,
        &[
            "render",
            "--backend",
            "cpu",
            "--mesh",
            "fans.obj",
            "--max-memory",
            "256M",
            "--out",
            "fans.png",
        ],
        &[],
        &["fans.obj"],
        &["the OBJ file fans.obj (2800000 triangles) would take about"],
    );
    // The GPU path's frame: lavapipe's attachments are host memory, and every device's
    // picture is read back into it.
    assert_refused(
        &dir,
        &[
            "render",
            "--size",
            "4000x4000",
            "--mesh",
            "cube",
            "--max-memory",
            "50M",
            "--out",
            "gpu.png",
        ],
        &[],
        &["fans.obj"],
        &[
            "a 4000x4000 picture at 4 samples per pixel on",
            "would take about",
        ],
    );
    // The benchmark's own meshes: the vertex scene's sphere and the peer's.
    for (scene, what) in [
        (
            "vertex:triangles=10M",
            "the sphere of `vertex:triangles=10000000` would take about",
        ),
        (
            "sphere-blinn:stacks=2000:slices=2000",
            "the sphere of `sphere-blinn:stacks=2000:slices=2000` would take about",
        ),
    ] {
        assert_refused(
            &dir,
            &["bench", "-b", scene, "--no-floor", "--max-memory", "100M"],
            &[],
            &["fans.obj"],
            &[what, "100.0 MB that --max-memory allows"],
        );
    }
    // A texture's texels are counted from its header before it is decoded.
    image::RgbImage::new(2048, 2048)
        .save(dir.join("wide.png"))
        .unwrap();
    assert_refused(
        &dir,
        &[
            "render",
            "--backend",
            "cpu",
            "--texture",
            "wide.png",
            "--max-memory",
            "16M",
            "--out",
            "t.png",
        ],
        &[],
        &["fans.obj", "wide.png"],
        &["the texture wide.png (2048x2048) would take about 29.4 MB"],
    );
}

#[test]
fn a_benchmark_sweep_too_big_for_the_memory_is_refused_before_anything_is_measured() {
    let dir = scratch("memory-sweep");
    // Measured first, the scene before the sweep would take a minute; refused up front,
    // the run ends in the time it takes to open the device.
    let started = std::time::Instant::now();
    assert_refused(
        &dir,
        &[
            "bench",
            "-b",
            "fragment:duration=60",
            "--no-floor",
            "--sweep",
            "size=256..16384",
            "--msaa",
            "4",
            "--max-memory",
            "1G",
        ],
        &[],
        &[],
        &[
            "a 16384x16384 picture at 4 samples per pixel on",
            "more than the 1.0 GB that --max-memory allows",
        ],
    );
    assert!(started.elapsed().as_secs() < 30, "{:?}", started.elapsed());
}

#[test]
fn a_size_within_the_limit_still_renders() {
    let dir = scratch("memory-within");
    let out = common::cli::shadelab(
        &dir,
        &[
            "render",
            "--backend",
            "cpu",
            "--size",
            "32x24",
            "--max-memory",
            "64M",
            "--out",
            "small.png",
        ],
    );
    assert!(out.status.success(), "{}", common::cli::stderr(&out));
}

#[test]
fn counts_out_of_a_scenes_range_are_refused_not_clamped() {
    let dir = scratch("bench-clamp");
    for triangles in ["1e9", "4"] {
        let scene = format!("vertex:triangles={triangles}");
        assert_refused(
            &dir,
            &[
                "bench",
                "-b",
                &scene,
                "--frames",
                "1",
                "--warmup",
                "1",
                "--no-floor",
            ],
            &[],
            &[],
            &["has 16 to 67108864 triangles", triangles],
        );
    }
}

#[test]
fn a_shard_that_selects_no_frame_is_refused() {
    let dir = scratch("empty-shard");
    assert_refused(
        &dir,
        &[
            "render", "--frames", "2", "--shard", "3/4", "--size", "16x12", "--out", "x.png",
        ],
        &[],
        &[],
        &["--shard 3/4 selects no frame of 2"],
    );
}
