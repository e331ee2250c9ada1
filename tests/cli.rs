//! The `shadelab` binary end to end: what it writes, what it prints, and how it
//! refuses bad input (one clear message, a non-zero exit, no panic, no file).

mod common;

use std::path::Path;

use common::cli::{
    assert_refused, files_in, repo, scratch, shadelab, shadelab_with_env, stderr, stdout,
};

#[test]
fn render_without_arguments_draws_the_default_scene() {
    let dir = scratch("default");
    // The default scene at a small size: the full 1280×720 is what `make render` shows.
    let output = shadelab(&dir, &["render", "--size", "160x90"]);
    assert!(output.status.success(), "{}", stderr(&output));
    assert!(
        stdout(&output).contains("wrote render.png (160x90"),
        "{}",
        stdout(&output)
    );
    assert_eq!(files_in(&dir), ["render.png"]);
    let image = image::open(dir.join("render.png")).unwrap().into_rgba8();
    assert_eq!(image.dimensions(), (160, 90));
    // The gold bunny is in the middle of the frame (red well above blue), before a
    // neutral sky.
    let centre = image.get_pixel(80, 50).0;
    let corner = image.get_pixel(2, 2).0;
    assert!(
        centre[0] > centre[2] + 20 && corner[0].abs_diff(corner[2]) < 10,
        "centre {centre:?}, corner {corner:?}"
    );
}

#[test]
fn render_a_mesh_at_a_size_and_a_scene_file() {
    let dir = scratch("mesh-and-scene");
    let bunny = repo().join("assets/bunny.obj");
    let output = shadelab(
        &dir,
        &[
            "render",
            "--mesh",
            bunny.to_str().unwrap(),
            "--out",
            "bunny.png",
            "--size",
            "80x60",
        ],
    );
    assert!(output.status.success(), "{}", stderr(&output));
    assert_eq!(
        image::open(dir.join("bunny.png"))
            .unwrap()
            .into_rgba8()
            .dimensions(),
        (80, 60)
    );

    let scene = repo().join("assets/scenes/spheres.toml");
    let output = shadelab(
        &dir,
        &[
            "render",
            "--scene",
            scene.to_str().unwrap(),
            "--out",
            "spheres.exr",
            "--size",
            "96x40",
            "--msaa",
            "1",
        ],
    );
    assert!(output.status.success(), "{}", stderr(&output));
    let exr = image::open(dir.join("spheres.exr")).unwrap().into_rgba32f();
    assert_eq!(exr.dimensions(), (96, 40));

    let output = shadelab(
        &dir,
        &[
            "render",
            "--mesh",
            "sphere:stacks=8,slices=16",
            "--out",
            "s.png",
            "--size",
            "32x32",
        ],
    );
    assert!(output.status.success(), "{}", stderr(&output));
    assert_eq!(files_in(&dir), ["bunny.png", "s.png", "spheres.exr"]);
}

#[test]
fn png_compression_changes_the_files_never_the_pictures() {
    let dir = scratch("png-compression");
    let render = |extra: &[&str]| {
        let mut args = vec!["render", "--size", "96x64", "--msaa", "1"];
        args.extend(extra);
        let output = shadelab(&dir, &args);
        assert!(output.status.success(), "{args:?}: {}", stderr(&output));
    };
    let bytes = |name: &str| std::fs::read(dir.join(name)).unwrap();
    let pixels = |name: &str| image::open(dir.join(name)).unwrap().into_rgba8();

    render(&["--out", "plain.png"]);
    for level in ["fast", "default", "best"] {
        render(&["--out", &format!("{level}.png"), "--png-compression", level]);
        assert!(
            pixels(&format!("{level}.png")) == pixels("plain.png"),
            "{level}"
        );
    }
    // A single image is written at `default`; the levels reach the encoder.
    assert!(bytes("plain.png") == bytes("default.png"));
    assert!(bytes("fast.png") != bytes("default.png"));
    assert!(bytes("best.png") != bytes("fast.png"));

    // A sequence is written at `fast` unless told otherwise, the same pictures.
    render(&["--frames", "2", "--out", "seq.png"]);
    render(&[
        "--frames",
        "2",
        "--out",
        "fast-seq.png",
        "--png-compression",
        "fast",
    ]);
    render(&[
        "--frames",
        "2",
        "--out",
        "zlib-seq.png",
        "--png-compression",
        "default",
    ]);
    for k in ["0000", "0001"] {
        let (plain, fast, zlib) = (
            format!("seq-{k}.png"),
            format!("fast-seq-{k}.png"),
            format!("zlib-seq-{k}.png"),
        );
        assert!(bytes(&plain) == bytes(&fast), "frame {k}");
        assert!(bytes(&plain) != bytes(&zlib), "frame {k}");
        assert!(pixels(&plain) == pixels(&zlib), "frame {k}");
    }

    // An unknown level is a usage error (clap's exit code 2) that names the levels.
    let output = shadelab(&dir, &["render", "--png-compression", "fastest"]);
    assert_eq!(output.status.code(), Some(2));
    assert!(
        stderr(&output).contains("fast, default, best"),
        "{}",
        stderr(&output)
    );
    assert!(!dir.join("render.png").exists());
}

#[test]
fn info_lists_the_devices_and_the_pick() {
    let dir = scratch("info");
    let output = shadelab(&dir, &["info"]);
    assert!(output.status.success(), "{}", stderr(&output));
    let out = stdout(&output);
    assert!(
        out.contains("[0] ") && out.contains("<- picked") && out.contains("would use ["),
        "{out}"
    );
    for field in ["type:", "driver:", "API:", "UUID:"] {
        assert!(out.contains(field), "`{field}` missing from:\n{out}");
    }
    if out.contains("llvmpipe") {
        assert!(
            stderr(&output).contains("software rasterizer"),
            "{}",
            stderr(&output)
        );
    }
}

#[test]
fn device_can_be_picked_by_index_name_and_uuid() {
    let dir = scratch("device");
    let list = shadelab::list_devices(&shadelab::DeviceSelector::Auto).unwrap();
    let adapter = &list.adapters[list.picked.unwrap()];
    let index = adapter.index.to_string();
    let name_part = adapter
        .name
        .split_whitespace()
        .next()
        .unwrap()
        .to_lowercase();
    let uuid = adapter.uuid_string();
    for selector in [index.as_str(), name_part.as_str(), uuid.as_str()] {
        let output = shadelab(&dir, &["--device", selector, "info"]);
        assert!(
            output.status.success(),
            "--device {selector}: {}",
            stderr(&output)
        );
        assert!(
            stdout(&output).contains(&format!("would use [{index}]")),
            "--device {selector}"
        );
        let output = shadelab(
            &dir,
            &[
                "render", "--device", selector, "--size", "8x8", "--out", "d.png",
            ],
        );
        assert!(
            output.status.success(),
            "--device {selector}: {}",
            stderr(&output)
        );
    }
    std::fs::remove_file(dir.join("d.png")).unwrap();
    assert_refused(
        &dir,
        &["--device", "no-such-gpu", "info"],
        &[],
        &[],
        &["no-such-gpu", "shadelab info"],
    );
    assert_refused(
        &dir,
        &["render", "--device", "99"],
        &[],
        &[],
        &["matches `99`"],
    );
}

#[test]
fn help_gives_an_example_for_every_flag() {
    let dir = scratch("help");
    for command in [
        &["render", "--help"][..],
        &["bench", "--help"],
        &["info", "--help"],
        &["--help"],
    ] {
        let output = shadelab(&dir, command);
        assert!(output.status.success());
        let help = stdout(&output);
        // Each option's entry runs from its `--flag` line to the next one.
        let mut entries: Vec<String> = Vec::new();
        for line in help.lines() {
            // Options start two spaces in; their wrapped text is indented further.
            let starts_option = line.starts_with("  -") || line.starts_with("      --");
            let builtin = line.contains("--help") || line.contains("--version");
            if starts_option && !builtin {
                entries.push(String::new());
            } else if (starts_option && builtin) || line.trim().is_empty() {
                entries.push("Example: (built-in, or not an option)".into());
            }
            if let Some(entry) = entries.last_mut() {
                entry.push_str(line);
            }
        }
        for entry in &entries {
            assert!(
                entry.contains("Example:"),
                "{command:?}: no example in `{}`",
                entry.trim()
            );
        }
    }
}

fn write(dir: &Path, name: &str, contents: &str) {
    std::fs::write(dir.join(name), contents).unwrap();
}

#[test]
fn bad_meshes_are_refused_with_one_clear_message() {
    let dir = scratch("bad-mesh");
    write(
        &dir,
        "corrupt.obj",
        "v 0 0 0\nv 1 oops 0\nv 0 1 0\nf 1 2 3\n",
    );
    write(&dir, "range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n");
    write(&dir, "nan.obj", "v 0 0 0\nv NaN 0 0\nv 0 1 0\nf 1 2 3\n");
    write(&dir, "empty.obj", "# no geometry\n");
    std::fs::write(dir.join("binary.obj"), [0u8, 159, 146, 150, 255, 0, 1]).unwrap();
    let inputs = [
        "corrupt.obj",
        "range.obj",
        "nan.obj",
        "empty.obj",
        "binary.obj",
    ];
    let cases: &[(&str, &[&str])] = &[
        ("missing.obj", &["missing.obj", "No such file"]),
        ("corrupt.obj", &["corrupt.obj", "not a valid OBJ", "line 2"]),
        (
            "range.obj",
            &["range.obj", "vertex 7 does not exist", "line 4"],
        ),
        ("nan.obj", &["nan.obj", "line 2", "finite"]),
        ("empty.obj", &["empty.obj", "no triangles"]),
        ("binary.obj", &["binary.obj", "not UTF-8"]),
    ];
    for (file, expected) in cases {
        assert_refused(
            &dir,
            &["render", "--mesh", file, "--out", "out.png"],
            &[],
            &inputs,
            expected,
        );
    }
    assert_refused(
        &dir,
        &["render", "--mesh", "sphere:stacks=1"],
        &[],
        &inputs,
        &["stacks", "2..="],
    );
}

#[test]
fn bad_scene_files_are_refused_with_one_clear_message() {
    let dir = scratch("bad-scene");
    let sphere = "[[mesh]]\nshape = \"sphere\"\n";
    write(
        &dir,
        "unknown-key.toml",
        &format!("[image]\nwidht = 100\n{sphere}"),
    );
    write(
        &dir,
        "unknown-light-key.toml",
        &format!("[[light]]\ntype = \"point\"\nposition = [0, 1, 0]\nradius = 2\n{sphere}"),
    );
    write(&dir, "syntax.toml", "[image\nwidth = 100\n");
    write(
        &dir,
        "no-material.toml",
        "[[mesh]]\nshape = \"sphere\"\nmaterial = \"gold\"\n",
    );
    write(
        &dir,
        "missing-obj.toml",
        "[[mesh]]\nfile = \"nowhere.obj\"\n",
    );
    write(
        &dir,
        "bad-msaa.toml",
        &format!("[image]\nmsaa = 3\n{sphere}"),
    );
    let inputs = [
        "unknown-key.toml",
        "unknown-light-key.toml",
        "syntax.toml",
        "no-material.toml",
        "missing-obj.toml",
        "bad-msaa.toml",
    ];
    let cases: &[(&str, &[&str])] = &[
        ("absent.toml", &["absent.toml", "No such file"]),
        (
            "unknown-key.toml",
            &["unknown-key.toml", "unknown field `widht`"],
        ),
        (
            "unknown-light-key.toml",
            &["unknown-light-key.toml", "unknown field `radius`"],
        ),
        ("syntax.toml", &["syntax.toml", "line 1"]),
        ("no-material.toml", &["no-material.toml", "material `gold`"]),
        ("missing-obj.toml", &["nowhere.obj", "No such file"]),
        (
            "bad-msaa.toml",
            &["bad-msaa.toml", "msaa must be 1, 2, 4 or 8"],
        ),
    ];
    for (file, expected) in cases {
        assert_refused(
            &dir,
            &["render", "--scene", file, "--out", "out.png"],
            &[],
            &inputs,
            expected,
        );
    }
}

#[test]
fn bad_sizes_outputs_and_timeouts_are_refused() {
    let dir = scratch("bad-settings");
    let mesh = ["--mesh", "sphere:stacks=8,slices=16"];
    let with = |extra: &[&'static str]| -> Vec<&'static str> {
        let mut args = vec!["render", mesh[0], mesh[1]];
        args.extend_from_slice(extra);
        args
    };
    assert_refused(
        &dir,
        &with(&["--size", "0x0"]),
        &[],
        &[],
        &["0x0", "at least 1"],
    );
    assert_refused(
        &dir,
        &with(&["--size", "20000x64"]),
        &[],
        &[],
        &["20000x64", "maxImageDimension2D"],
    );
    assert_refused(
        &dir,
        &with(&["--size", "100000x100000"]),
        &[],
        &[],
        &["100000x100000", "pixels"],
    );
    assert_refused(
        &dir,
        &with(&["--out", "picture.jpg"]),
        &[],
        &[],
        &["picture.jpg", ".png", ".exr"],
    );
    assert_refused(
        &dir,
        &with(&["--out", "no/such/folder/x.png"]),
        &[],
        &[],
        &["does not exist"],
    );
    assert_refused(&dir, &with(&["--exposure", "-1"]), &[], &[], &["exposure"]);
    // A frame that cannot finish in a microsecond counts as hung: an error, not a wait.
    assert_refused(
        &dir,
        &with(&["--size", "1024x1024", "--timeout", "0.000001"]),
        &[],
        &[],
        &["did not finish within"],
    );
}

#[test]
fn no_vulkan_driver_says_how_to_install_lavapipe() {
    let dir = scratch("no-driver");
    // A folder of no manifests: the loader finds no driver at all.
    std::fs::create_dir(dir.join("drivers")).unwrap();
    let folder = dir.join("drivers").display().to_string();
    let nothing = [
        ("VK_DRIVER_FILES", &folder[..]),
        ("VK_ICD_FILENAMES", &folder[..]),
    ];
    for command in [&["render", "--size", "8x8"][..], &["info"]] {
        assert_refused(
            &dir,
            command,
            &nothing,
            &["drivers"],
            &["no Vulkan driver", "mesa-vulkan-drivers"],
        );
    }
}

#[test]
fn a_broken_driver_manifest_is_named_with_what_is_wrong() {
    let dir = scratch("broken-manifest");
    std::fs::write(dir.join("garbage.json"), "garbage{").unwrap();
    std::fs::write(
        dir.join("missing.json"),
        r#"{"file_format_version": "1.0.0", "ICD": {"library_path": "/nonexistent/libvulkan_x.so", "api_version": "1.3.0"}}"#,
    )
    .unwrap();
    let cases = [
        ("garbage.json", "which is not a driver manifest: not JSON"),
        (
            "missing.json",
            "whose driver library /nonexistent/libvulkan_x.so does not exist",
        ),
        ("absent.json", "which cannot be read"),
    ];
    for (file, expected) in cases {
        let path = dir.join(file).display().to_string();
        let named = format!("VK_DRIVER_FILES names {path}, {expected}");
        assert_refused(
            &dir,
            &["render", "--size", "8x8"],
            &[("VK_DRIVER_FILES", &path), ("VK_ICD_FILENAMES", &path)],
            &["garbage.json", "missing.json"],
            &["Vulkan cannot start", &named, "mesa-vulkan-drivers"],
        );
    }
}

#[test]
fn brdf_list_names_every_model_and_its_parameters() {
    let dir = scratch("brdf-list");
    let output = shadelab(&dir, &["render", "--brdf", "list"]);
    assert!(output.status.success(), "{}", stderr(&output));
    let out = stdout(&output);
    for brdf in shadelab::scene::Brdf::ALL {
        assert!(
            out.contains(brdf.name()),
            "`{}` missing from:\n{out}",
            brdf.name()
        );
        for param in brdf.params() {
            assert!(
                out.contains(param.key()),
                "`{}` missing from:\n{out}",
                param.key()
            );
        }
    }
    assert!(files_in(&dir).is_empty(), "--brdf list renders nothing");
}

#[test]
fn models_shading_modes_components_and_parameters_from_the_command_line() {
    let dir = scratch("model-flags");
    let output = shadelab(
        &dir,
        &[
            "render",
            "--brdf",
            "cook-torrance",
            "--param",
            "roughness=0.2",
            "--param",
            "metallic=1",
            "--param",
            "base_color=0.95,0.64,0.54",
            "--shading",
            "gouraud",
            "--component",
            "specular",
            "--size",
            "32x24",
            "--out",
            "ct.png",
        ],
    );
    assert!(output.status.success(), "{}", stderr(&output));
    assert_eq!(files_in(&dir), ["ct.png"]);
    std::fs::remove_file(dir.join("ct.png")).unwrap();
    let refused: &[(&[&str], &[&str])] = &[
        (
            &["--brdf", "cook-torrance", "--param", "shininess=3"],
            &["shininess", "not a parameter of cook-torrance", "roughness"],
        ),
        (
            &["--brdf", "cook-torrance", "--param", "roughness=2"],
            &["--param roughness: `roughness` must be in [0, 1], not 2"],
        ),
        (
            &["--param", "base_color=1,-1,0"],
            &[
                "--param base_color: `base_color` must be a finite number ≥ 0 in each channel, not -1",
            ],
        ),
        (
            &["--brdf", "velvet"],
            &["unknown BRDF `velvet`", "cook-torrance"],
        ),
        (&["--param", "shininess"], &["KEY=VALUE"]),
        (&["--param", "diffuse=1,2"], &["R,G,B"]),
    ];
    for (args, expected) in refused {
        let mut all = vec!["render", "--size", "8x8"];
        all.extend_from_slice(args);
        let output = shadelab(&dir, &all);
        let err = stderr(&output);
        assert_ne!(output.status.code(), Some(0), "{all:?}");
        assert!(!err.contains("panicked"), "{all:?}: {err}");
        for fragment in *expected {
            assert!(
                err.contains(fragment),
                "{all:?}: `{err}` lacks `{fragment}`"
            );
        }
    }
    assert!(files_in(&dir).is_empty());
}

#[test]
fn the_cpu_backend_needs_no_vulkan_and_draws_what_the_gpu_draws() {
    let dir = scratch("cpu-backend");
    let nothing = [
        ("VK_DRIVER_FILES", "/nonexistent/icd.json"),
        ("VK_ICD_FILENAMES", "/nonexistent/icd.json"),
    ];
    let args = [
        "render",
        "--mesh",
        "sphere:stacks=16,slices=32",
        "--size",
        "48x40",
        "--msaa",
        "1",
        "--brdf",
        "ward",
    ];
    let mut cpu = args.to_vec();
    cpu.extend(["--backend", "cpu", "--out", "cpu.exr"]);
    let output = shadelab_with_env(&dir, &cpu, &nothing);
    assert!(output.status.success(), "{}", stderr(&output));
    assert!(
        stdout(&output).contains("CPU reference"),
        "{}",
        stdout(&output)
    );
    let mut vulkan = args.to_vec();
    vulkan.extend(["--out", "gpu.exr"]);
    let output = shadelab(&dir, &vulkan);
    assert!(output.status.success(), "{}", stderr(&output));

    let cpu = image::open(dir.join("cpu.exr")).unwrap().into_rgba32f();
    let gpu = image::open(dir.join("gpu.exr")).unwrap().into_rgba32f();
    let differences: Vec<f32> = cpu
        .pixels()
        .zip(gpu.pixels())
        .map(|(a, b)| (0..3).map(|c| (a.0[c] - b.0[c]).abs()).fold(0.0, f32::max))
        .collect();
    // Silhouette pixels may differ; the rest agree to a fraction of 1/255.
    let close = differences.iter().filter(|&&d| d < 1e-3).count();
    assert!(
        close as f32 >= 0.97 * differences.len() as f32,
        "{close} of {} pixels agree",
        differences.len()
    );
}

/// A PNG whose header declares `width`×`height` RGBA texels, followed by a scrap of
/// compressed data: the shape of a decompression bomb, refused before decoding.
fn png_header_only(width: u32, height: u32) -> Vec<u8> {
    fn crc32(bytes: &[u8]) -> u32 {
        let mut crc = 0xffff_ffffu32;
        for &b in bytes {
            crc ^= u32::from(b);
            for _ in 0..8 {
                crc = if crc & 1 != 0 {
                    (crc >> 1) ^ 0xedb8_8320
                } else {
                    crc >> 1
                };
            }
        }
        !crc
    }
    let mut png = vec![0x89, b'P', b'N', b'G', b'\r', b'\n', 0x1a, b'\n'];
    let mut chunk = |kind: &[u8], data: &[u8]| {
        png.extend((data.len() as u32).to_be_bytes());
        let mut body = kind.to_vec();
        body.extend_from_slice(data);
        png.extend(&body);
        png.extend(crc32(&body).to_be_bytes());
    };
    let mut ihdr = Vec::new();
    ihdr.extend(width.to_be_bytes());
    ihdr.extend(height.to_be_bytes());
    ihdr.extend([8, 6, 0, 0, 0]); // 8 bits, RGBA, deflate, no filter, no interlace
    chunk(b"IHDR", &ihdr);
    chunk(b"IDAT", &[0x78, 0x9c, 0x63, 0x00, 0x00]);
    chunk(b"IEND", &[]);
    png
}

#[test]
fn bad_textures_and_material_libraries_are_refused_with_one_clear_message() {
    let dir = scratch("bad-textures");
    std::fs::write(
        dir.join("corrupt.png"),
        b"\x89PNG\r\n\x1a\nthis is not a png at all",
    )
    .unwrap();
    std::fs::write(dir.join("bomb.png"), png_header_only(100_000, 100_000)).unwrap();
    std::fs::write(dir.join("text.png"), "hello").unwrap();
    let quad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nf 1/1 2/2 3/3\n";
    write(
        &dir,
        "no-mtl.obj",
        &format!("mtllib missing.mtl\nusemtl paint\n{quad}"),
    );
    write(
        &dir,
        "no-map.mtl",
        "newmtl paint\nKd 1 0 0\nmap_Kd nowhere.png\n",
    );
    write(
        &dir,
        "no-map.obj",
        &format!("mtllib no-map.mtl\nusemtl paint\n{quad}"),
    );
    let sphere = "[[mesh]]\nshape = \"sphere\"\n";
    write(
        &dir,
        "corrupt.toml",
        &format!("[material.m]\ndiffuse_map = \"corrupt.png\"\n{sphere}material = \"m\"\n"),
    );
    write(
        &dir,
        "bomb.toml",
        &format!("[image]\nbackdrop = \"bomb.png\"\n{sphere}"),
    );
    write(
        &dir,
        "missing.toml",
        &format!("[environment]\nfile = \"gone.exr\"\n{sphere}"),
    );
    write(&dir, "obj-no-map.toml", "[[mesh]]\nfile = \"no-map.obj\"\n");
    let inputs = [
        "corrupt.png",
        "bomb.png",
        "text.png",
        "no-mtl.obj",
        "no-map.mtl",
        "no-map.obj",
        "corrupt.toml",
        "bomb.toml",
        "missing.toml",
        "obj-no-map.toml",
    ];
    let cases: &[(&[&str], &[&str])] = &[
        (
            &["--texture", "corrupt.png"],
            &["corrupt.png", "not a readable image"],
        ),
        (
            &["--texture", "text.png"],
            &["text.png", "not a readable image"],
        ),
        (
            &["--texture", "bomb.png"],
            &["bomb.png", "100000x100000", "16384x16384"],
        ),
        (
            &["--environment", "absent.exr"],
            &["absent.exr", "No such file"],
        ),
        (&["--scene", "corrupt.toml"], &["corrupt.png"]),
        (&["--scene", "bomb.toml"], &["bomb.png", "100000x100000"]),
        (&["--scene", "missing.toml"], &["gone.exr", "No such file"]),
        (
            &["--mesh", "no-mtl.obj"],
            &["no-mtl.obj", "missing.mtl", "No such file"],
        ),
        (&["--mesh", "no-map.obj"], &["nowhere.png", "No such file"]),
        (
            &["--scene", "obj-no-map.toml"],
            &["nowhere.png", "No such file"],
        ),
    ];
    for (args, expected) in cases {
        let mut all = vec!["render", "--size", "16x16", "--out", "out.png"];
        all.extend_from_slice(args);
        assert_refused(&dir, &all, &[], &inputs, expected);
    }
}

#[test]
fn an_obj_with_an_mtl_library_brings_its_materials_and_textures() {
    let dir = scratch("obj-mtl");
    let crate_obj = repo().join("assets/models/crate.obj");
    let output = shadelab(
        &dir,
        &[
            "render",
            "--mesh",
            crate_obj.to_str().unwrap(),
            "--size",
            "64x64",
            "--out",
            "crate.png",
        ],
    );
    assert!(output.status.success(), "{}", stderr(&output));
    // Seen from above and in front: the top face (paint) above, the front (checker) below.
    write(
        &dir,
        "crate.toml",
        &format!(
            "[image]\nwidth = 64\nheight = 64\nmsaa = 1\n[camera]\nposition = [0, 2.2, 1.6]\ntarget = [0, 0, 0]\n\
             [[mesh]]\nfile = \"{}\"\n",
            crate_obj.display()
        ),
    );
    let output = shadelab(
        &dir,
        &["render", "--scene", "crate.toml", "--out", "above.png"],
    );
    assert!(output.status.success(), "{}", stderr(&output));
    let image = image::open(dir.join("above.png")).unwrap().into_rgba8();
    let top = image.get_pixel(32, 22).0;
    assert!(
        top[0] > top[1] + 40 && top[0] > top[2] + 40,
        "the red paint on top: {top:?}"
    );
    let front: Vec<[u8; 4]> = (30..34).map(|x| image.get_pixel(x, 48).0).collect();
    assert!(
        front.iter().all(|p| p[0].abs_diff(p[2]) < 60),
        "the checker in front: {front:?}"
    );
    let model = shadelab::scene::obj::load_obj_model(&crate_obj).unwrap();
    // The sides, the top and bottom, the other sides: one part per `usemtl` run, two
    // materials between them.
    assert_eq!(model.parts.len(), 3);
    assert_eq!(
        model.parts.iter().map(|p| p.material).collect::<Vec<_>>(),
        [Some(0), Some(1), Some(0)]
    );
    assert_eq!(model.materials.len(), 2);
    let wood = model.materials.iter().find(|m| m.name == "wood").unwrap();
    assert_eq!(
        (wood.shininess, wood.specular),
        (24.0, glam::Vec3::splat(0.2))
    );
    assert!(
        wood.diffuse_map
            .as_ref()
            .is_some_and(|m| m.texture.width == 256)
    );
    let paint = model.materials.iter().find(|m| m.name == "paint").unwrap();
    assert_eq!(paint.diffuse, glam::Vec3::new(0.6, 0.15, 0.1));
    assert!(paint.diffuse_map.is_none());
}

#[test]
fn textures_shadows_wireframes_and_environments_from_the_command_line() {
    let dir = scratch("surroundings");
    let textures = repo().join("assets/textures/checker.png");
    let sky = repo().join("assets/environments/sky.exr");
    let output = shadelab(
        &dir,
        &[
            "render",
            "--mesh",
            "torus",
            "--size",
            "48x32",
            "--texture",
            textures.to_str().unwrap(),
            "--blend",
            "decal",
            "--texture-filter",
            "nearest",
            "--environment",
            sky.to_str().unwrap(),
            "--shadows",
            "--wireframe",
            "--out",
            "all.png",
        ],
    );
    assert!(output.status.success(), "{}", stderr(&output));
    let output = shadelab(
        &dir,
        &[
            "render",
            "--mesh",
            "cube",
            "--size",
            "32x32",
            "--backend",
            "cpu",
            "--environment",
            sky.to_str().unwrap(),
            "--out",
            "cpu.png",
        ],
    );
    assert!(output.status.success(), "{}", stderr(&output));
    assert_eq!(files_in(&dir), ["all.png", "cpu.png"]);
}
