//! `shadelab brdf`: energy conservation and reciprocity of every model, measured with
//! the renderer's GLSL on the Vulkan device (under the validation layer), checked
//! against closed forms, against an integration of the CPU reference written here
//! apart from the tool's, and against the lecture's claims; the Blinn-Phong fit; the
//! polar plot; and what the command refuses.

mod common;

use std::f64::consts::PI;
use std::path::Path;

use common::cli::{assert_refused, scratch, shadelab, stderr, stdout};
use glam::Vec3;
use serde_json::Value;
use shadelab::brdf_analysis::Subject;
use shadelab::reference::brdf::{Frame, reflect_light};

/// Runs `shadelab brdf ARGS --json out.json` in `dir`; the JSON it wrote.
fn brdf_json(dir: &Path, args: &[&str]) -> (Value, String) {
    let mut all = vec!["brdf", "--json", "out.json"];
    all.extend_from_slice(args);
    let output = shadelab(dir, &all);
    assert!(
        output.status.success(),
        "{all:?} failed:\n{}",
        stderr(&output)
    );
    let text = std::fs::read_to_string(dir.join("out.json")).unwrap();
    (serde_json::from_str(&text).unwrap(), stdout(&output))
}

fn row<'a>(table: &'a Value, label: &str) -> &'a Value {
    table["rows"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["label"] == label)
        .unwrap_or_else(|| panic!("no row {label}"))
}

fn albedo(row: &Value, i: usize) -> f64 {
    row["albedo"][i].as_f64().unwrap()
}

fn assert_close(what: &str, got: f64, expected: f64, tolerance: f64) {
    assert!(
        (got - expected).abs() <= tolerance,
        "{what}: {got} against {expected} (± {tolerance})"
    );
}

#[test]
fn the_default_table_meets_the_closed_forms_and_bears_out_the_lecture() {
    let dir = scratch("brdf-table");
    let (json, out) = brdf_json(&dir, &["--rings", "48", "--pairs", "1024"]);
    let table = &json["table"];
    assert_eq!(table["rows"].as_array().unwrap().len(), 21);
    let incidences: Vec<f64> = table["settings"]["incidences"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(incidences, [0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 85.0, 89.0]);

    // Closed forms at normal incidence (where the mirror direction is the normal):
    // Lambert with ρ = 1 reflects everything at every incidence;
    for i in 0..incidences.len() {
        assert_close(
            "Lambert",
            albedo(row(table, "lambert:diffuse=1"), i),
            1.0,
            2e-3,
        );
    }
    // classic Phong's specular term integrates to ks·2π/(p + 2), its diffuse to kd·π;
    let phong = |p: f64| 2.0 * PI / (p + 2.0);
    for p in [1.0, 8.0, 64.0] {
        let label = format!("phong:diffuse=0:specular=1:shininess={p}");
        assert_close(&label, albedo(row(table, &label), 0), phong(p), 2e-3);
    }
    let mixed = row(table, "phong:diffuse=0.5:specular=0.5:shininess=32");
    assert_close(
        "kd = ks = 0.5",
        albedo(mixed, 0),
        0.5 * PI + 0.5 * phong(32.0),
        3e-3,
    );
    // the (p + 2)/(2π) factor normalises exactly that to 1;
    let normalized = row(table, "phong-normalized:diffuse=0:specular=1:shininess=8");
    assert_close("normalised Phong", albedo(normalized, 0), 1.0, 2e-3);
    // GGX at α = 1 is D = 1/π, and with F = 1 and height-correlated Smith G the albedo
    // is ∫ G/(4π) dω with G = 2μ/(1 + μ): 1 − ln 2.
    let rough = row(table, "cook-torrance:base_color=1:metallic=1:roughness=1");
    assert_close("GGX at α = 1", albedo(rough, 0), 1.0 - 2f64.ln(), 2e-3);

    // The lecture's claims, decided by the numbers.
    for claim in table["claims"].as_array().unwrap() {
        assert_eq!(claim["holds"], Value::Bool(true), "{claim}");
    }
    for (label, conserving, reciprocal) in [
        ("phong:diffuse=0:specular=1:shininess=8", false, false),
        (
            "blinn-phong:diffuse=0:specular=1:shininess=32",
            false,
            false,
        ),
        (
            "phong-normalized:diffuse=0:specular=1:shininess=64",
            true,
            true,
        ),
        (
            "cook-torrance:base_color=1:metallic=1:roughness=0.4",
            true,
            true,
        ),
        (
            "ward:diffuse=0:specular=1:alpha_x=0.3:alpha_y=0.08",
            true,
            true,
        ),
    ] {
        let r = row(table, label);
        assert_eq!(r["energy_conserving"], Value::Bool(conserving), "{label}");
        assert_eq!(r["reciprocal"], Value::Bool(reciprocal), "{label}");
    }
    // The qualitative Oren-Nayar model makes a little light near grazing at small σ.
    let on = row(table, "oren-nayar:diffuse=1:sigma=0.3");
    assert!(
        albedo(on, 7) > 1.002 && on["energy_conserving"] == Value::Bool(false),
        "{on}"
    );
    // Reciprocal models are so to rounding; Phong is off by tens of percent.
    let error = |label| {
        row(table, label)["reciprocity_relative_error"]
            .as_f64()
            .unwrap()
    };
    assert!(error("blinn-phong-normalized:diffuse=0:specular=1:shininess=256") < 1e-5);
    assert!(error("phong:diffuse=0:specular=1:shininess=8") > 0.3);

    // Every value the GPU gave was checked against the CPU reference.
    let agreement = &json["agreement"];
    assert!(agreement["values"].as_u64().unwrap() > 1_000_000);
    assert!(agreement["max_relative_difference"].as_f64().unwrap() < 1e-3);
    for fragment in [
        "Phong's model is neither reciprocal nor energy-conserving: holds",
        "normalised Blinn-Phong is reciprocal: holds",
        "single-scattering Cook-Torrance loses energy as roughness grows: holds",
        "checked against the CPU reference",
    ] {
        assert!(
            out.contains(fragment),
            "the table lacks `{fragment}`:\n{out}"
        );
    }
}

/// The albedo of `spec` at incidence `degrees` by a plain midpoint rule in (θo, φo)
/// about the normal, on the CPU reference: written apart from the tool's quadrature.
fn independent_albedo(spec: &str, degrees: f64) -> f64 {
    let subject: Subject = spec.parse().unwrap();
    let frame = Frame {
        n: Vec3::Z,
        t: Vec3::X,
        b: Vec3::Y,
    };
    let t = degrees.to_radians();
    let s = Vec3::new(t.sin() as f32, 0.0, t.cos() as f32);
    let (rings, azimuths) = (600, 1200);
    let (d_theta, d_phi) = (PI / 2.0 / rings as f64, 2.0 * PI / azimuths as f64);
    let mut total = 0.0;
    for i in 0..rings {
        let theta = (i as f64 + 0.5) * d_theta;
        for j in 0..azimuths {
            let phi = (j as f64 + 0.5) * d_phi;
            let v = Vec3::new(
                (theta.sin() * phi.cos()) as f32,
                (theta.sin() * phi.sin()) as f32,
                theta.cos() as f32,
            );
            let lobes = reflect_light(&subject.material, &frame, s, v);
            let f = f64::from((lobes.diffuse + lobes.specular).max_element()) / t.cos();
            total += f * theta.cos() * theta.sin() * d_theta * d_phi;
        }
    }
    total
}

#[test]
fn the_gpus_albedo_matches_an_independent_integration_of_the_reference() {
    let dir = scratch("brdf-independent");
    let specs = [
        "cook-torrance:base_color=1:metallic=1:roughness=0.6",
        "oren-nayar:diffuse=1:sigma=0.8",
        "ward:diffuse=0:specular=1:alpha_x=0.3:alpha_y=0.08",
        "blinn-phong-normalized:diffuse=0:specular=1:shininess=32",
    ];
    let mut args = vec!["--incidence", "0", "--incidence", "60", "--pairs", "64"];
    for spec in &specs {
        args.extend(["--material", spec]);
    }
    let (json, _) = brdf_json(&dir, &args);
    for spec in specs {
        for (i, degrees) in [0.0, 60.0].into_iter().enumerate() {
            let expected = independent_albedo(spec, degrees);
            let got = albedo(row(&json["table"], spec), i);
            assert_close(
                &format!("{spec} at {degrees}°"),
                got,
                expected,
                5e-3 * expected.max(0.1),
            );
        }
    }
}

#[test]
fn the_cpu_backend_measures_the_same_without_vulkan() {
    let dir = scratch("brdf-cpu");
    let args = [
        "--material",
        "cook-torrance-beckmann:base_color=1:metallic=1:roughness=0.5",
        "--material",
        "aniso-ggx:base_color=1:metallic=1:alpha_x=0.4:alpha_y=0.1",
        "--rings",
        "32",
        "--pairs",
        "256",
    ];
    let (gpu, _) = brdf_json(&dir, &args);
    let mut cpu_args = args.to_vec();
    cpu_args.extend(["--backend", "cpu"]);
    let (cpu, out) = brdf_json(&dir, &cpu_args);
    assert!(cpu["agreement"].is_null() && out.contains("the CPU reference"));
    for (g, c) in gpu["table"]["rows"]
        .as_array()
        .unwrap()
        .iter()
        .zip(cpu["table"]["rows"].as_array().unwrap())
    {
        for i in 0..8 {
            assert_close("GPU against CPU", albedo(g, i), albedo(c, i), 1e-4);
        }
    }
}

#[test]
fn blinn_phong_needs_four_times_phongs_exponent_head_on_and_less_towards_grazing() {
    let dir = scratch("brdf-fit");
    let (json, out) = brdf_json(&dir, &["--fit-blinn", "8", "--rings", "48"]);
    assert!(json["table"].is_null(), "--fit-blinn alone prints no table");
    let fits = json["fit_blinn"]["fits"].as_array().unwrap();
    let ratios: Vec<f64> = fits.iter().map(|f| f["ratio"].as_f64().unwrap()).collect();
    assert_eq!(fits.len(), 6, "0° to 75° in steps of 15°");
    // Head on, the angle between n and h is half that between r and v: q ≈ 4P.
    assert!((3.9..4.5).contains(&ratios[0]), "{ratios:?}");
    // Towards grazing the Blinn-Phong lobe stretches and a smaller q fits better.
    assert!(ratios.windows(2).all(|w| w[1] < w[0]), "{ratios:?}");
    assert!((2.0..=4.0).contains(&ratios[3]), "at 45°: {ratios:?}");
    for f in fits {
        let q = f["exponent"].as_f64().unwrap();
        assert_close("q = ratio·P", q, 8.0 * f["ratio"].as_f64().unwrap(), 1e-9);
    }
    assert!(
        out.contains("Blinn-Phong needs 2 to 4 times Phong's exponent"),
        "{out}"
    );
}

#[test]
fn the_lobes_are_drawn_in_polar_form() {
    let dir = scratch("brdf-plot");
    let (json, out) = brdf_json(
        &dir,
        &[
            "--plot",
            "lobes.svg",
            "--plot-incidence",
            "30",
            "--material",
            "phong:shininess=8",
            "--material",
            "blinn-phong:shininess=32",
            "--pairs",
            "64",
            "--rings",
            "32",
        ],
    );
    let svg = std::fs::read_to_string(dir.join("lobes.svg")).unwrap();
    for label in ["phong:shininess=8", "blinn-phong:shininess=32", "θi = 30°"] {
        assert!(svg.contains(label), "the plot lacks `{label}`");
    }
    // Both highlights peak in the mirror direction, 30° on the far side of the normal
    // (the classic diffuse term kd·(n·s) is the same in every direction). Each lobe
    // is drawn as one polyline.
    let lobes = json["lobes"].as_array().unwrap();
    assert_eq!(lobes.len(), 2);
    for lobe in lobes {
        let angle = lobe["peak_angle"].as_f64().unwrap();
        assert!((angle - 30.0).abs() <= 0.5, "{lobe}");
    }
    assert!(svg.matches("<polyline").count() >= 2, "no lobe drawn");
    assert!(out.contains("lobes.svg"), "{out}");
}

#[test]
fn what_cannot_be_measured_is_refused() {
    let dir = scratch("brdf-refused");
    // Parse errors of a flag are clap's: exit 2, with the reason.
    for (spec, reason) in [
        ("mirror", "Dirac-delta"),
        ("phong:roughness=0.3", "not a parameter of phong"),
        ("cook-torrance:roughness=3", "roughness"),
    ] {
        let output = shadelab(&dir, &["brdf", "--material", spec]);
        assert_eq!(output.status.code(), Some(2), "{spec}");
        assert!(
            stderr(&output).contains(reason),
            "{spec}: {}",
            stderr(&output)
        );
    }
    assert_refused(&dir, &["brdf", "--incidence", "90"], &[], &[], &["[0, 90)"]);
    // A count out of its range is the flag's parse error, naming the flag.
    let output = shadelab(&dir, &["brdf", "--rings", "16"]);
    assert_eq!(output.status.code(), Some(2));
    assert!(
        stderr(&output).contains("'--rings <N>': 16 is not a whole number from 32 to 1024"),
        "{}",
        stderr(&output)
    );
    // 2·1024² directions at each of eight incidences: more than a storage buffer holds.
    assert_refused(
        &dir,
        &["brdf", "--rings", "1024", "--material", "lambert"],
        &[],
        &[],
        &["storage buffer", "fewer --rings"],
    );
    assert_refused(
        &dir,
        &["brdf", "--fit-blinn", "0"],
        &[],
        &[],
        &["--fit-blinn"],
    );
    assert_refused(
        &dir,
        &["brdf", "--plot", "x.svg", "--plot-incidence", "95"],
        &[],
        &[],
        &["--plot-incidence"],
    );
}

#[test]
fn a_list_longer_than_one_dispatch_is_evaluated_whole_under_validation() {
    use shadelab::brdf_analysis::{CpuEvaluator, Evaluator, GpuEvaluator, directions};

    let options = common::test_options();
    let mut gpu = GpuEvaluator::open(&options).unwrap();
    let log = gpu.validation_log();
    // 1000 pairs in dispatches of 128: eight of them, the last one partial; two
    // models, so two runs of materials.
    gpu.limit_pairs_per_dispatch(100);
    let pairs = directions::random_pairs(1000, 3);
    let materials: Vec<_> = [
        "ward:diffuse=0.2:specular=0.8",
        "ward:alpha_x=0.5:alpha_y=0.5",
        "oren-nayar:sigma=0.5",
    ]
    .iter()
    .map(|s| s.parse::<Subject>().unwrap().material)
    .collect();
    let got = gpu.evaluate(&materials, &pairs).unwrap();
    let expected = CpuEvaluator.evaluate(&materials, &pairs).unwrap();
    for (m, (g, e)) in got.iter().zip(&expected).enumerate() {
        assert_eq!(g.len(), 1000);
        for (k, (a, b)) in g.iter().zip(e).enumerate() {
            let scale = b
                .diffuse
                .max_element()
                .max(b.specular.max_element())
                .max(1e-3);
            let difference = (a.diffuse - b.diffuse)
                .abs()
                .max_element()
                .max((a.specular - b.specular).abs().max_element());
            assert!(
                difference <= 1e-3 * scale,
                "material {m}, pair {k}: {a:?} against {b:?}"
            );
        }
    }
    drop(gpu);
    assert!(log.report().is_clean(), "validation: {:?}", log.report());
}
