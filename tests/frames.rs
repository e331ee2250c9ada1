//! Frames in flight: a prepared scene drawn frame after frame with several frames
//! queued gives exactly the pictures single renders give, in order; the frames measure
//! their passes with timestamps and count shader invocations that match the geometry.

mod common;

use common::{TestGpu, gpu, save_failure};
use glam::{Mat4, Vec3};
use shadelab::image::{Pixels, PngCompression};
use shadelab::render::{FrameOptions, Frames, MAX_SPARES, Picture};
use shadelab::scene::{
    Background, Brdf, Camera, ImageSettings, Light, LightKind, Material, Param, SceneObject,
    Shading, Shape,
};
use shadelab::{Image, PixelFormat, Scene};
use std::sync::Arc;

/// A lit sphere on a floor with a shadow, small enough to render many times.
fn orbit_scene() -> Scene {
    let mut scene = common::sphere_scene(48, Vec::new());
    scene.lights = Some(vec![Light {
        shadows: true,
        ..Light::new(LightKind::Directional {
            direction: Vec3::new(0.3, -1.0, -0.2),
        })
    }]);
    scene.objects.push(SceneObject {
        name: "floor".into(),
        mesh: Arc::new(
            Shape::Plane {
                size: 6.0,
                segments: 1,
            }
            .mesh(),
        ),
        transform: Mat4::from_translation(Vec3::new(0.0, -1.0, 0.0)),
        material: 0,
    });
    scene.camera = Some(Camera {
        position: Vec3::new(0.0, 1.5, 4.0),
        target: Vec3::ZERO,
        up: Vec3::Y,
        fov_y_degrees: 50.0,
        near: 0.5,
        far: 20.0,
    });
    scene
}

#[test]
fn frames_in_flight_give_the_pictures_single_renders_give() {
    // Copied out, and lent in their readback buffers while every one is still held
    // (the frames drawing into spare buffers meanwhile); the shadow maps drawn by the
    // first frame alone and read by the six after it, and drawn by every frame.
    for (lend_pictures, reuse_shadow_maps) in [(0, true), (7, true), (0, false)] {
        frames_give_the_pictures_single_renders_give(lend_pictures, reuse_shadow_maps);
    }
}

#[test]
fn the_orbit_scene_shows_its_shadow() {
    // What the frames test checks of the shadow maps is only there if the shadow is.
    let scene = orbit_scene();
    let mut unshadowed = scene.clone();
    for light in unshadowed.lights.iter_mut().flatten() {
        light.shadows = false;
    }
    let mut gpu = gpu();
    let shadowed = gpu.render(&scene, PixelFormat::Srgb8);
    let lit = gpu.render(&unshadowed, PixelFormat::Srgb8);
    gpu.assert_clean();
    let (Pixels::Srgb8(a), Pixels::Srgb8(b)) = (shadowed.pixels(), lit.pixels()) else {
        panic!("8-bit pictures");
    };
    let darker = a
        .chunks_exact(4)
        .zip(b.chunks_exact(4))
        .filter(|(s, l)| s[..3].iter().zip(&l[..3]).all(|(s, l)| s < l))
        .count();
    assert!(
        darker * 50 > a.len() / 4,
        "only {darker} of {} pixels darker in the shadow; {}",
        a.len() / 4,
        save_failure("orbit-shadow", &shadowed, Some(&lit))
    );
}

fn frames_give_the_pictures_single_renders_give(lend_pictures: usize, reuse_shadow_maps: bool) {
    let scene = orbit_scene();
    let camera = scene.camera.unwrap();
    let mut gpu = gpu();
    let frames_wanted: usize = 7;
    let mut frames = prepare(
        &mut gpu,
        &scene,
        FrameOptions {
            frames_in_flight: 3,
            readback: true,
            lend_pictures,
            measure: true,
            reuse_shadow_maps,
            ..FrameOptions::default()
        },
    );
    assert_eq!(frames.frames_in_flight(), 3);
    let mut done = Vec::new();
    for k in 0..frames_wanted {
        let view = camera.orbit(k as f32 / frames_wanted as f32);
        done.extend(frames.submit(&view).unwrap());
        // With three slots, nothing comes back until the fourth frame goes in.
        assert_eq!(done.len(), (k + 1).saturating_sub(3));
    }
    done.extend(frames.finish().unwrap());
    drop(frames);
    gpu.assert_clean();

    assert_eq!(done.len(), frames_wanted);
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("frames-lent");
    std::fs::create_dir_all(&dir).unwrap();
    let mut pictures = Vec::new();
    for (k, frame) in done.into_iter().enumerate() {
        assert_eq!(frame.index, k as u64, "frames come back in order");
        let picture = frame.picture.expect("read back");
        assert_eq!(
            picture.is_lent(),
            lend_pictures > 0,
            "frame {k}: {picture:?}"
        );
        let mut single = scene.clone();
        single.camera = Some(camera.orbit(k as f32 / frames_wanted as f32));
        let expected = gpu.render(&single, PixelFormat::Srgb8);
        let actual = if k == 0 {
            // Saved as sequences save it (a lent one straight from its buffer).
            let path = dir.join(format!("lent-{lend_pictures}.png"));
            picture.save_with(&path, PngCompression::Fast).unwrap();
            let decoded = image::open(&path).unwrap().into_rgba8();
            Image::new(
                decoded.width(),
                decoded.height(),
                Pixels::Srgb8(decoded.into_raw()),
            )
            .unwrap()
        } else {
            picture.into_image().unwrap()
        };
        assert!(
            actual == expected,
            "frame {k} (shadow maps reused: {reuse_shadow_maps}) differs from its single render; {}",
            save_failure(
                &format!("frame-{k}-{lend_pictures}-{reuse_shadow_maps}"),
                &actual,
                Some(&expected)
            )
        );
        pictures.push(actual);
    }
    // The orbit moves: consecutive frames differ.
    assert!(pictures[1] != pictures[2]);
}

#[test]
fn pictures_drawn_into_host_memory_are_the_pictures_copied_back() {
    // On a device whose memory is the host's (lavapipe), frames draw their pictures
    // straight into the host-visible images they are read from; copied back, as on a
    // GPU, they must be the same pictures, byte for byte: 8-bit and float, with and
    // without MSAA (resolved into the host image), at a width whose rows a linear
    // image may pad, lent and copied out, and saved as PNG from where they lie.
    let mut gpu = gpu();
    let on_cpu = gpu.renderer().adapter().kind == shadelab::DeviceKind::Cpu;
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("frames-drawn-into");
    std::fs::create_dir_all(&dir).unwrap();
    // 8-bit at 48 wide has packed rows (192 bytes, lavapipe's row alignment), which a
    // PNG is encoded from in place; at 37 its rows are padded, and copied out first.
    for (format, msaa, width) in [
        (PixelFormat::Srgb8, 1, 37),
        (PixelFormat::Srgb8, 1, 48),
        (PixelFormat::Srgb8, 4, 40),
        (PixelFormat::LinearF32, 1, 40),
        (PixelFormat::LinearF32, 4, 37),
    ] {
        let mut scene = orbit_scene();
        (scene.image.width, scene.image.height, scene.image.msaa) = (width, 23, msaa);
        let camera = scene.camera.unwrap();
        let mut run = |draw_into_readback: bool| {
            let mut frames = gpu
                .renderer()
                .prepare(
                    &scene,
                    format,
                    FrameOptions {
                        frames_in_flight: 2,
                        readback: true,
                        draw_into_readback,
                        lend_pictures: 1,
                        ..FrameOptions::default()
                    },
                )
                .unwrap();
            let drawn_into = frames.draws_into_readback();
            let mut done = Vec::new();
            for k in 0..4 {
                done.extend(frames.submit(&camera.orbit(k as f32 / 4.0)).unwrap());
            }
            done.extend(frames.finish().unwrap());
            let mut lent = 0;
            let mut pictures = Vec::new();
            for (k, frame) in done.into_iter().enumerate() {
                let picture = frame.picture.expect("read back");
                lent += usize::from(picture.is_lent());
                let image = if k == 0 && format == PixelFormat::Srgb8 {
                    let path = dir.join(format!("{width}x23-{msaa}-{draw_into_readback}.png"));
                    picture.save_with(&path, PngCompression::Fast).unwrap();
                    let decoded = image::open(&path).unwrap().into_rgba8();
                    let (w, h) = decoded.dimensions();
                    Image::new(w, h, Pixels::Srgb8(decoded.into_raw())).unwrap()
                } else {
                    picture.into_image().unwrap()
                };
                pictures.push(image);
            }
            assert!(lent > 0, "no picture was lent");
            (drawn_into, pictures)
        };
        let (drawn_into, drawn) = run(true);
        let (copied_into, copied) = run(false);
        gpu.assert_clean();
        assert!(
            !copied_into,
            "asked to copy, the frames drew into the readback"
        );
        assert_eq!(
            drawn_into, on_cpu,
            "{format:?} {msaa}x: frames draw into host memory exactly on a CPU device"
        );
        assert_eq!((drawn.len(), copied.len()), (4, 4));
        for (k, (actual, expected)) in drawn.iter().zip(&copied).enumerate() {
            assert!(
                actual == expected,
                "{format:?} {msaa}x frame {k}: drawn into host memory, not the picture copied back; {}",
                save_failure(&format!("drawn-into-{k}"), actual, Some(expected))
            );
        }
        // The orbit moves, so the pictures compared are not all one picture.
        assert!(drawn[0] != drawn[2]);
    }
}

/// A square seen head on, filling the whole image, and nothing else: every pixel is
/// covered exactly once.
fn full_screen_square(size: u32, shading: Shading) -> Scene {
    Scene {
        image: ImageSettings {
            width: size,
            height: size,
            background: Background::Color(Vec3::ZERO),
            msaa: 1,
            ..ImageSettings::default()
        },
        camera: Some(Camera {
            position: Vec3::new(0.0, 0.0, 1.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fov_y_degrees: 90.0,
            near: 0.1,
            far: 10.0,
        }),
        ambient_light: Vec3::splat(0.1),
        lights: None,
        materials: vec![Material {
            shading,
            ..Material::new("plain", Brdf::BlinnPhong)
        }],
        objects: vec![SceneObject {
            name: "square".into(),
            // Edge 4 at distance 1 under a 90° field of view: twice the view's width.
            mesh: Arc::new(
                Shape::Plane {
                    size: 4.0,
                    segments: 4,
                }
                .mesh(),
            ),
            transform: Mat4::from_rotation_x(std::f32::consts::FRAC_PI_2),
            material: 0,
        }],
    }
}

/// `scene` prepared for 8-bit pictures with `options`.
fn prepare(gpu: &mut TestGpu, scene: &Scene, options: FrameOptions) -> Frames {
    gpu.renderer()
        .prepare(scene, PixelFormat::Srgb8, options)
        .unwrap()
}

/// `scene` prepared to be measured, without readback, every triangle drawn (no
/// cluster left out: the counts are the geometry's); `None` (with a note) on a device
/// without pipeline statistics, where there is nothing to count.
fn counting_frames(gpu: &mut TestGpu, scene: &Scene, frames_in_flight: usize) -> Option<Frames> {
    let frames = prepare(
        gpu,
        scene,
        FrameOptions {
            frames_in_flight,
            readback: false,
            measure: true,
            cull_clusters: false,
            ..FrameOptions::default()
        },
    );
    if !frames.has_counts() {
        eprintln!("note: the device has no pipeline statistics; nothing to check");
        return None;
    }
    Some(frames)
}

#[test]
fn pipeline_statistics_count_the_work_of_each_shading_mode() {
    let mut gpu = gpu();
    let size = 40;
    let mut counts = Vec::new();
    for shading in [Shading::Gouraud, Shading::Phong, Shading::Flat] {
        let scene = full_screen_square(size, shading);
        let Some(mut frames) = counting_frames(&mut gpu, &scene, 2) else {
            return;
        };
        // 4 × 4 quads: 32 triangles, 25 shared vertices (96 corners when faceted).
        assert_eq!(frames.triangles(), 32);
        let camera = scene.camera.unwrap();
        for _ in 0..3 {
            frames.submit(&camera).unwrap();
        }
        let results = frames.finish().unwrap();
        let last = results.last().unwrap();
        let c = last.counts.unwrap();
        let gpu_time = last.gpu.expect("lavapipe and every GPU have timestamps");
        assert!(gpu_time.main > std::time::Duration::ZERO, "{gpu_time:?}");
        assert_eq!(gpu_time.readback, std::time::Duration::ZERO);
        eprintln!("{shading}: {c:?}, {gpu_time:?}");
        assert_eq!(c.input_primitives, 32, "{shading}: {c:?}");
        assert_eq!(c.clipping_invocations, 32, "{shading}: {c:?}");
        // Every pixel is covered once; a device may also count the helper invocations
        // of partly covered 2×2 quads along the triangles' edges (lavapipe does).
        let pixels = u64::from(size * size);
        assert!(
            (pixels..=pixels * 3 / 2).contains(&c.fragment_invocations),
            "{shading}: {c:?}"
        );
        counts.push(c);
        drop(frames);
        gpu.assert_clean();
    }
    // Each vertex is shaded at least once; never more often than the triangles' corners.
    for (c, vertices) in counts.iter().zip([25, 25, 96]) {
        assert!(
            c.vertex_invocations >= vertices && c.vertex_invocations <= 96,
            "{c:?}"
        );
    }
    // The same pixels are shaded whichever mode lights them.
    assert!(
        counts
            .windows(2)
            .all(|w| w[0].fragment_invocations == w[1].fragment_invocations)
    );
}

#[test]
fn a_uv_sphere_shades_each_vertex_little_more_than_once() {
    let mut gpu = gpu();
    let mut scene = common::sphere_scene(24, Vec::new());
    scene.materials[0].shading = Shading::Gouraud;
    let mesh = scene.objects[0].mesh.clone();
    let (vertices, triangles) = (mesh.vertices.len() as u64, mesh.indices.len() as u64 / 3);
    let Some(mut frames) = counting_frames(&mut gpu, &scene, 1) else {
        return;
    };
    frames.submit(&scene.camera.unwrap()).unwrap();
    let c = frames.finish().unwrap().last().unwrap().counts.unwrap();
    drop(frames);
    let per_triangle = c.vertex_invocations as f64 / triangles as f64;
    eprintln!("{vertices} vertices, {triangles} triangles: {c:?}, {per_triangle:.3} a triangle");
    assert!(c.vertex_invocations >= vertices, "{c:?}");
    // Listed row by row, the sphere's vertices are shaded about once a triangle on
    // lavapipe (each named again a row later, after its 1,023-index segment has
    // ended); in the order the renderer uploads them (scene::vertex_order), about 0.63
    // times. A GPU's cache behaves otherwise: checked on lavapipe only.
    if gpu.renderer().adapter().driver_name == "llvmpipe" {
        assert!(
            per_triangle < 0.7,
            "{per_triangle:.3} vertices a triangle: {c:?}"
        );
    }
    gpu.assert_clean();
}

#[test]
fn clusters_out_of_sight_or_facing_away_are_left_out_and_the_pictures_are_the_same() {
    // A closed sphere (its back faces culled) on an open floor (not culled), a shadow
    // drawn from the light's side: seen from around it, close up, close up at its
    // edge (part of it out of sight) and looking away at the floor (none of it).
    let scene = orbit_scene();
    let camera = scene.camera.unwrap();
    let looking = |position: Vec3, target: Vec3| Camera {
        position,
        target,
        ..camera
    };
    let views: Vec<Camera> = [0.0, 0.2, 0.45, 0.7]
        .iter()
        .map(|&turn| camera.orbit(turn))
        .chain([
            looking(Vec3::new(0.3, 0.2, 1.4), Vec3::ZERO),
            looking(Vec3::new(0.0, 0.3, 1.8), Vec3::new(1.2, 0.0, 0.0)),
            looking(Vec3::new(0.0, 1.5, 2.5), Vec3::new(0.0, -1.0, 3.5)),
        ])
        .collect();
    let mut gpu = gpu();
    let mut runs = Vec::new();
    for cull_clusters in [false, true] {
        let mut frames = prepare(
            &mut gpu,
            &scene,
            FrameOptions {
                measure: true,
                cull_clusters,
                ..FrameOptions::default()
            },
        );
        let mut done = Vec::new();
        for view in &views {
            done.extend(frames.submit(view).unwrap());
        }
        done.extend(frames.finish().unwrap());
        drop(frames);
        gpu.assert_clean();
        runs.push(done);
    }
    let culled_runs = runs.pop().unwrap();
    for (k, (all, culled)) in runs.pop().unwrap().into_iter().zip(culled_runs).enumerate() {
        let expected = all.picture.unwrap().into_image().unwrap();
        let actual = culled.picture.unwrap().into_image().unwrap();
        assert!(
            actual == expected,
            "view {k}: leaving clusters out changed the picture; {}",
            save_failure(&format!("clusters-{k}"), &actual, Some(&expected))
        );
        let (Some(all), Some(culled)) = (all.counts, culled.counts) else {
            continue;
        };
        // The sphere's 36,480 triangles and the floor's 2, every one sent; with the
        // clusters facing away or out of sight left out, well under the sphere's
        // front half more (seen from 4.3 away, 62% of its triangles face away; close
        // up, 84%).
        eprintln!("view {k}: {all:?} against {culled:?}");
        assert_eq!(all.input_primitives, 36_482, "{all:?}");
        assert!(
            culled.input_primitives < all.input_primitives * 3 / 5,
            "view {k}: {culled:?}"
        );
        assert!(
            culled.vertex_invocations < all.vertex_invocations,
            "{culled:?}"
        );
        assert_eq!(culled.fragment_invocations, all.fragment_invocations);
    }
}

/// The largest difference between two 8-bit pictures of one size, in codes.
fn largest_code_difference(a: &Image, b: &Image) -> u8 {
    let (Pixels::Srgb8(a), Pixels::Srgb8(b)) = (a.pixels(), b.pixels()) else {
        panic!("8-bit pictures expected");
    };
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| x.abs_diff(*y))
        .max()
        .unwrap_or(0)
}

#[test]
fn values_fixed_in_the_pipelines_give_the_pictures_the_uniform_blocks_give() {
    // Every model per fragment, two per vertex and per face (the tests against the
    // CPU reference check every pairing, with the values fixed), lit by a light of
    // each kind (a spot light casting shadows, an attenuated point light, a directional
    // one), on a sphere whose material is its variant's only one (so its pipeline
    // fixes it) and two floors that share a variant with two materials (so theirs
    // reads the blocks). Per fragment a fixed whole specular exponent below 1024 is
    // multiplied out by squaring, any other taken by pow: the sphere's, for each model
    // that has one, goes through one whose bits are all set, one with every other bit
    // set, 1024 and a fraction per fragment, then the other every-other-bit one and 77
    // per vertex.
    let mut gpu = gpu();
    let mut scene = orbit_scene();
    scene.image.width = 40;
    scene.image.height = 40;
    scene.lights = Some(vec![
        Light {
            shadows: true,
            color: Vec3::new(1.0, 0.8, 0.6),
            ..Light::new(LightKind::Spot {
                position: Vec3::new(1.5, 3.0, 2.0),
                direction: Vec3::new(-0.4, -1.0, -0.5),
                cutoff_degrees: 40.0,
                exponent: 4.0,
            })
        },
        Light {
            attenuation: shadelab::scene::Attenuation {
                k0: 1.0,
                k1: 0.2,
                k2: 0.05,
            },
            color: Vec3::new(0.4, 0.6, 1.0),
            intensity: 2.0,
            ..Light::new(LightKind::Point {
                position: Vec3::new(-2.0, 1.0, 1.5),
            })
        },
        Light::new(LightKind::Directional {
            direction: Vec3::new(0.3, -1.0, -0.2),
        }),
    ]);
    let floor = scene.objects[1].clone();
    scene.objects.push(SceneObject {
        name: "far floor".into(),
        transform: Mat4::from_translation(Vec3::new(0.0, -1.2, -4.0)),
        material: 2,
        ..floor
    });
    scene.objects[1].material = 1;
    // A sky seen behind the floors and in the mirror and the glass, and an exposure
    // that scales what they show: the environment is fixed too.
    scene.image.background = Background::Sky(shadelab::scene::Sky {
        zenith: Vec3::new(0.1, 0.25, 0.7),
        horizon: Vec3::new(0.8, 0.75, 0.6),
        ground: Vec3::new(0.25, 0.2, 0.1),
    });
    scene.image.exposure = 1.3;
    let camera = scene.camera.unwrap();
    let mut largest = 0u8;
    let per_vertex = [Brdf::BlinnPhong, Brdf::CookTorrance];
    let pairs = Brdf::ALL
        .iter()
        .map(|&brdf| (brdf, Shading::Phong))
        .chain(per_vertex.iter().map(|&brdf| (brdf, Shading::Gouraud)))
        .chain(per_vertex.iter().map(|&brdf| (brdf, Shading::Flat)));
    let mut sphere_exponents = [1023.0, 341.0, 1024.0, 63.5, 682.0, 77.0].into_iter();
    for (brdf, shading) in pairs {
        let sphere_exponent = if brdf.params().contains(&Param::Shininess) {
            sphere_exponents
                .next()
                .expect("an exponent for each model that reads one")
        } else {
            24.0
        };
        let material = |shininess: f32, diffuse: Vec3| Material {
            shading,
            shininess,
            diffuse,
            roughness: 0.4,
            alpha_x: 0.2,
            alpha_y: 0.5,
            ..Material::new("fixed", brdf)
        };
        scene.materials = vec![
            material(sphere_exponent, Vec3::new(0.7, 0.3, 0.2)),
            material(12.0, Vec3::new(0.2, 0.6, 0.3)),
            material(48.0, Vec3::new(0.3, 0.3, 0.8)),
        ];
        let mut pictures = Vec::new();
        for fixed_values in [false, true] {
            let built = gpu.renderer().pipelines_built();
            let mut frames = prepare(
                &mut gpu,
                &scene,
                FrameOptions {
                    fixed_values,
                    ..FrameOptions::default()
                },
            );
            let built = gpu.renderer().pipelines_built() - built;
            let mut done = frames
                .submit(&camera)
                .unwrap()
                .into_iter()
                .collect::<Vec<_>>();
            done.extend(frames.finish().unwrap());
            drop(frames);
            gpu.assert_clean();
            let picture = done.pop().unwrap().picture.unwrap().into_image().unwrap();
            pictures.push((picture, built));
        }
        let (fixed, fixed_built) = pictures.pop().unwrap();
        let (read, read_built) = pictures.pop().unwrap();
        // The sphere's variant and the floors' (back faces culled on the one, not
        // on the other), and the sky's the first time (its pipeline fixes the
        // environment, so it is not the one read from the block): within a scene,
        // fixing values adds no pipeline to those it draws.
        let sky_built = usize::from(brdf == Brdf::ALL[0] && shading == Shading::Phong);
        assert_eq!(
            fixed_built,
            2 + sky_built,
            "{brdf:?}, {shading:?}: pipelines built"
        );
        assert!(read_built >= fixed_built, "{brdf:?}, {shading:?}");
        let difference = largest_code_difference(&fixed, &read);
        // Folding constants may round a product once differently: at most a code.
        assert!(
            difference <= 1,
            "{brdf:?}, {shading:?}: fixed values differ by {difference} codes; {}",
            save_failure(&format!("fixed-{brdf:?}-{shading:?}"), &fixed, Some(&read))
        );
        largest = largest.max(difference);
    }
    assert_eq!(sphere_exponents.next(), None, "every exponent drawn");
    eprintln!("largest difference between fixed values and uniform blocks: {largest} codes");
}

#[test]
fn lent_pictures_are_copied_once_the_spares_run_out() {
    let mut gpu = gpu();
    let scene = full_screen_square(8, Shading::Gouraud);
    let before = gpu.renderer().device_memory();
    let spares = 5;
    let mut frames = prepare(
        &mut gpu,
        &scene,
        FrameOptions {
            frames_in_flight: 2,
            lend_pictures: spares,
            ..FrameOptions::default()
        },
    );
    let prepared = gpu.renderer().device_memory();
    let camera = scene.camera.unwrap();
    let wanted = spares + 6;
    let mut held = Vec::new();
    for _ in 0..wanted {
        held.extend(frames.submit(&camera).unwrap());
    }
    held.extend(frames.finish().unwrap());
    let pictures: Vec<_> = held.into_iter().map(|f| f.picture.unwrap()).collect();
    // Every picture still held: the first five lent (a spare took each one's place in
    // its slot), the rest copied out of their slots' buffers.
    assert_eq!(pictures.len(), wanted);
    let lent: Vec<bool> = pictures.iter().map(|p| p.is_lent()).collect();
    assert!(
        lent[..spares].iter().all(|&l| l) && !lent[spares..].iter().any(|&l| l),
        "{pictures:?}"
    );
    // Every byte read where the picture is held, lent or copied, sums the same (the
    // benchmark's readback output reads its pictures so).
    let sums: Vec<u64> = pictures.iter().map(|p| p.word_sum().unwrap()).collect();
    let images: Vec<_> = pictures
        .into_iter()
        .map(|p| p.into_image().unwrap())
        .collect();
    let copied_sum = Picture::from(images[0].clone()).word_sum().unwrap();
    let Pixels::Srgb8(bytes) = images[0].pixels() else {
        panic!("an 8-bit picture");
    };
    let expected_sum = bytes
        .chunks(8)
        .map(|w| {
            let mut word = [0u8; 8];
            word[..w.len()].copy_from_slice(w);
            u64::from_ne_bytes(word)
        })
        .fold(0, u64::wrapping_add);
    assert_ne!(expected_sum, 0);
    assert_eq!(copied_sum, expected_sum);
    assert!(
        sums.iter().all(|&s| s == copied_sum),
        "{sums:?} {copied_sum}"
    );
    // The same camera: every picture, lent or copied, is the same.
    assert!(images.windows(2).all(|w| w[0] == w[1]));
    // The spares were made with the frames: nothing is allocated as pictures are lent,
    // and once they are dropped the frames lend the spares again.
    assert_eq!(gpu.renderer().device_memory(), prepared);
    frames.submit(&camera).unwrap();
    let again = frames.finish().unwrap();
    assert!(
        again
            .iter()
            .all(|f| f.picture.as_ref().is_some_and(|p| p.is_lent()))
    );
    drop(again);
    drop(frames);
    assert_eq!(
        gpu.renderer().device_memory().allocations,
        before.allocations
    );

    // However many the caller asks to hold, no more than MAX_SPARES are made.
    let frames = prepare(
        &mut gpu,
        &scene,
        FrameOptions {
            frames_in_flight: 1,
            lend_pictures: usize::MAX,
            ..FrameOptions::default()
        },
    );
    let made = gpu.renderer().device_memory().allocations - before.allocations;
    // The frames' own buffers and images, one readback buffer, and the spares.
    assert!(made > MAX_SPARES && made <= MAX_SPARES + 16, "{made}");
    drop(frames);
    gpu.assert_clean();
}
