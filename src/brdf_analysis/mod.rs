//! `shadelab brdf`: the lecture's two properties of a BRDF, checked numerically for
//! each reflection model, with the renderer's own GLSL doing the evaluating.
//!
//! - **Energy conservation**: the directional albedo a(ωi) = ∫ f_r(ωi, ωo) cos θo dωo
//!   over the outgoing hemisphere is at most 1 (no more light leaves than arrives), for
//!   incoming directions from the normal to grazing. Integrated numerically by
//!   [`directions::about_mirror`].
//! - **Reciprocity**: f_r(ωi, ωo) = f_r(ωo, ωi) (Helmholtz), measured as the largest
//!   difference over many random pairs of directions.
//!
//! The renderer's models return f_r·cos θi (the cosine of incidence applied, see
//! `shaders/include/brdf.glsl`), so f_r is the lobe divided by cos θi. For the classic
//! Phong and Blinn-Phong models, whose specular term has no cosine, that division is
//! exactly what makes them neither reciprocal nor energy-conserving.
//!
//! Mirror and glass are left out: their BRDFs are Dirac deltas, with nothing to
//! integrate numerically.

pub mod directions;
pub mod evaluate;
pub mod fit;
pub mod gpu;
pub mod plot;

use std::fmt;
use std::str::FromStr;

use glam::Vec3;

pub use directions::DirectionPair;
pub use evaluate::{Agreement, CpuEvaluator, CrossChecked, Evaluator};
pub use fit::{BlinnFit, fit_blinn};
pub use gpu::GpuEvaluator;

use crate::error::{Error, Result};
use crate::reference::brdf::Lobes;
use crate::scene::{Brdf, Family, Material, ParamValue};

/// A material to measure, as written on the command line: `MODEL[:KEY=VALUE]...`, e.g.
/// `cook-torrance:roughness=0.4:metallic=1:base_color=1`. Parameters not given keep
/// [`Material::new`]'s defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct Subject {
    /// The spec as written, which names the row of the table.
    pub label: String,
    /// The material it describes.
    pub material: Material,
}

impl FromStr for Subject {
    type Err = Error;

    fn from_str(text: &str) -> Result<Self> {
        let (name, options) = crate::spec::split(text)?;
        let brdf: Brdf = name.parse().map_err(Error::InvalidSetting)?;
        if brdf.family() == Family::Environment {
            return Err(Error::InvalidSetting(format!(
                "{brdf} has a Dirac-delta BRDF (light leaves in one direction only): there is \
                 nothing to integrate or compare numerically"
            )));
        }
        let mut material = Material::new(name, brdf);
        for (key, value) in options {
            let value: ParamValue = value.parse().map_err(Error::InvalidSetting)?;
            material
                .set(key, value)
                .map_err(|e| Error::InvalidSetting(e.0))?;
        }
        material.check().map_err(|e| Error::InvalidSetting(e.0))?;
        Ok(Subject {
            label: text.trim().to_owned(),
            material,
        })
    }
}

impl fmt::Display for Subject {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.label)
    }
}

/// The materials `shadelab brdf` measures when none are named: mostly each lobe alone
/// with full reflectance (kd = 0, ks = 1; metals of white base colour, whose Fresnel
/// term is 1), so that an albedo is the model's own and any loss or gain is the
/// model's; Lambert and Oren-Nayar have ρ = 1. One classic Phong material splits its
/// reflectance kd + ks = 1 as a scene would, to show its diffuse term without 1/π.
pub const DEFAULT_SUBJECTS: &[&str] = &[
    "lambert:diffuse=1",
    "phong:diffuse=0.5:specular=0.5:shininess=32",
    "phong:diffuse=0:specular=1:shininess=1",
    "phong:diffuse=0:specular=1:shininess=8",
    "phong:diffuse=0:specular=1:shininess=64",
    "blinn-phong:diffuse=0:specular=1:shininess=32",
    "phong-normalized:diffuse=0:specular=1:shininess=8",
    "phong-normalized:diffuse=0:specular=1:shininess=64",
    "blinn-phong-normalized:diffuse=0:specular=1:shininess=32",
    "blinn-phong-normalized:diffuse=0:specular=1:shininess=256",
    "oren-nayar:diffuse=1:sigma=0.3",
    "oren-nayar:diffuse=1:sigma=0.8",
    "cook-torrance:base_color=1:metallic=1:roughness=0.2",
    "cook-torrance:base_color=1:metallic=1:roughness=0.4",
    "cook-torrance:base_color=1:metallic=1:roughness=0.6",
    "cook-torrance:base_color=1:metallic=1:roughness=0.8",
    "cook-torrance:base_color=1:metallic=1:roughness=1",
    "cook-torrance-beckmann:base_color=1:metallic=1:roughness=0.3",
    "cook-torrance-beckmann:base_color=1:metallic=1:roughness=0.7",
    "aniso-ggx:base_color=1:metallic=1:alpha_x=0.3:alpha_y=0.08",
    "ward:diffuse=0:specular=1:alpha_x=0.3:alpha_y=0.08",
];

/// The default subjects, parsed.
pub fn default_subjects() -> Vec<Subject> {
    DEFAULT_SUBJECTS
        .iter()
        .map(|s| s.parse().expect("the default subjects parse"))
        .collect()
}

/// The incidence angles θi (degrees) of the albedo: normal to grazing.
pub const DEFAULT_INCIDENCES: &[f64] = &[0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 85.0, 89.0];

/// How finely the properties are measured.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Settings {
    /// θi of each albedo, degrees, in [0, 90).
    pub incidences: Vec<f64>,
    /// Rings of the hemisphere quadrature (2·rings² nodes before the horizon cut).
    pub rings: usize,
    /// Random direction pairs for reciprocity.
    pub pairs: usize,
    /// Seed of the random pairs.
    pub seed: u64,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            incidences: DEFAULT_INCIDENCES.to_vec(),
            rings: 96,
            pairs: 4096,
            seed: 1,
        }
    }
}

impl Settings {
    /// The reason these settings cannot be used, if any.
    pub fn check(&self) -> Result<()> {
        if let Some(bad) = self
            .incidences
            .iter()
            .find(|t| !(t.is_finite() && (0.0..90.0).contains(*t)))
        {
            return Err(Error::InvalidSetting(format!(
                "an incidence angle must be in [0, 90) degrees, not {bad}"
            )));
        }
        if self.incidences.is_empty() || !(32..=1024).contains(&self.rings) || self.pairs == 0 {
            return Err(Error::InvalidSetting(
                "the albedo needs an incidence angle and 32 to 1024 rings (fewer would blur \
                 the verdicts); reciprocity a pair"
                    .into(),
            ));
        }
        // Each pair: its two directions, and per material two lobes each way and their
        // values on the GPU (a generous 256 bytes).
        crate::memory::reserve(
            || format!("{} direction pairs", self.pairs),
            (self.pairs as u64).saturating_mul(256),
        )?;
        Ok(())
    }
}

/// Albedo above 1 + this is energy created: the quadrature's error, which for
/// Lambert's exact 1 is at most 7·10⁻⁴ from 32 rings up (1.5·10⁻⁴ at the default 96).
pub const ENERGY_TOLERANCE: f64 = 1e-3;

/// The largest relative reciprocity error a reciprocal model shows in 32-bit floats:
/// the two orders round differently (most in pow of a large exponent); a model that is
/// not reciprocal is off by tens of percent.
pub const RECIPROCITY_TOLERANCE: f64 = 1e-3;

/// What was measured of one material.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Properties {
    /// The material, as specified.
    pub label: String,
    /// Its model's name.
    pub model: String,
    /// Directional albedo at each incidence of [`Settings::incidences`]: the largest
    /// colour channel's.
    pub albedo: Vec<f64>,
    /// The largest of `albedo`.
    pub max_albedo: f64,
    /// max |f(ωi, ωo) − f(ωo, ωi)| over the random pairs, in 1/sr.
    pub reciprocity_error: f64,
    /// `reciprocity_error` relative to the largest value of f over the pairs: the
    /// scale-free measure (a relative error pair by pair would count the rounding of
    /// values that underflow, like (n·h)^256 far from the peak).
    pub reciprocity_relative_error: f64,
    /// `max_albedo` ≤ 1 + [`ENERGY_TOLERANCE`].
    pub energy_conserving: bool,
    /// `reciprocity_relative_error` ≤ [`RECIPROCITY_TOLERANCE`].
    pub reciprocal: bool,
}

/// Everything `shadelab brdf` measured, as its table and `--json` show it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Report {
    /// Who evaluated the models.
    pub evaluator: String,
    /// How finely.
    pub settings: Settings,
    /// One row per material.
    pub rows: Vec<Properties>,
    /// What the lecture says, checked against the rows.
    pub claims: Vec<Claim>,
}

/// f_r itself: the lobes summed, the cosine of incidence divided out.
fn brdf_value(lobes: &Lobes, cos_i: f32) -> Vec3 {
    (lobes.diffuse + lobes.specular) / cos_i
}

/// Measures energy conservation and reciprocity of every subject with `evaluator`;
/// `progress` is called after each subject with the number done.
pub fn measure(
    evaluator: &mut dyn Evaluator,
    subjects: &[Subject],
    settings: &Settings,
    progress: &mut dyn FnMut(usize),
) -> Result<Vec<Properties>> {
    settings.check()?;
    // The nodes of every incidence, then the random pairs and the same swapped: one
    // evaluation per material covers both properties.
    let mut pairs = Vec::new();
    let mut albedo_nodes = Vec::new();
    for &degrees in &settings.incidences {
        let omega_i = directions::incoming(degrees.to_radians());
        let q = directions::about_mirror(omega_i, settings.rings);
        let start = pairs.len();
        pairs.extend(q.directions.iter().map(|&v| DirectionPair {
            s: omega_i.as_vec3(),
            v,
        }));
        albedo_nodes.push((start, q.weights, omega_i.z as f32));
    }
    let random = directions::random_pairs(settings.pairs, settings.seed);
    let forward = pairs.len();
    pairs.extend(&random);
    let backward = pairs.len();
    pairs.extend(random.iter().map(|p| p.swapped()));

    let mut rows = Vec::with_capacity(subjects.len());
    for (done, subject) in subjects.iter().enumerate() {
        let values = evaluator.evaluate(std::slice::from_ref(&subject.material), &pairs)?;
        let values = &values[0];
        let albedo: Vec<f64> = albedo_nodes
            .iter()
            .map(|(start, weights, cos_i)| {
                let mut sum = glam::DVec3::ZERO;
                for (j, weight) in weights.iter().enumerate() {
                    sum += brdf_value(&values[start + j], *cos_i).as_dvec3() * *weight;
                }
                sum.max_element()
            })
            .collect();
        let (mut error, mut peak) = (0.0f64, 0.0f64);
        for (k, pair) in random.iter().enumerate() {
            let there = brdf_value(&values[forward + k], pair.s.z);
            let back = brdf_value(&values[backward + k], pair.v.z);
            error = error.max(f64::from((there - back).abs().max_element()));
            peak = peak.max(f64::from(there.max(back).max_element()));
        }
        let relative = if peak > 0.0 { error / peak } else { error };
        let max_albedo = albedo.iter().copied().fold(0.0, f64::max);
        rows.push(Properties {
            label: subject.label.clone(),
            model: subject.material.brdf.name().to_owned(),
            energy_conserving: max_albedo <= 1.0 + ENERGY_TOLERANCE,
            reciprocal: relative <= RECIPROCITY_TOLERANCE,
            albedo,
            max_albedo,
            reciprocity_error: error,
            reciprocity_relative_error: relative,
        });
        progress(done + 1);
    }
    Ok(rows)
}

/// One statement of the lecture and whether the measurements bear it out.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Claim {
    /// Who makes the statement: the lecture's slides, or the physics of the models
    /// that the lecture names but does not spell out.
    pub source: ClaimSource,
    /// The statement.
    pub statement: String,
    /// The numbers behind the verdict.
    pub evidence: String,
    /// Whether the rows bear it out; `None` when no row measures it.
    pub holds: Option<bool>,
}

/// Who makes a [`Claim`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ClaimSource {
    /// The lecture's slides say it (../shared/seed/).
    Lecture,
    /// Not on the slides, but what the models named there are known for.
    Physics,
}

impl fmt::Display for ClaimSource {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            ClaimSource::Lecture => "the lecture",
            ClaimSource::Physics => "physics",
        })
    }
}

/// The statements about BRDF properties the table tests, checked against the `rows`
/// measured of `subjects`: the lecture's (Phong is neither reciprocal nor
/// energy-conserving) and those its models are known for; each is decided by the
/// measured numbers, and left undecided where no row measures it.
pub fn lecture_claims(
    subjects: &[Subject],
    rows: &[Properties],
    settings: &Settings,
) -> Vec<Claim> {
    let of = |model: Brdf| -> Vec<&Properties> {
        rows.iter().filter(|r| r.model == model.name()).collect()
    };
    let mut claims = Vec::new();

    let phong = of(Brdf::Phong);
    claims.push(Claim {
        source: ClaimSource::Lecture,
        statement: "Phong's model is neither reciprocal nor energy-conserving".into(),
        evidence: phong
            .iter()
            .map(|r| {
                format!(
                    "{}: albedo up to {:.3}, reciprocity off by {:.0}%",
                    r.label,
                    r.max_albedo,
                    100.0 * r.reciprocity_relative_error
                )
            })
            .collect::<Vec<_>>()
            .join("; "),
        // One parameter set that breaks a property is enough to show the model lacks it.
        holds: (!phong.is_empty()).then(|| {
            phong.iter().any(|r| !r.reciprocal) && phong.iter().any(|r| !r.energy_conserving)
        }),
    });

    for (model, statement) in [
        (
            Brdf::BlinnPhongNormalized,
            "normalised Blinn-Phong is reciprocal",
        ),
        (Brdf::CookTorrance, "Cook-Torrance (GGX) is reciprocal"),
        (
            Brdf::CookTorranceBeckmann,
            "Cook-Torrance (Beckmann, the original) is reciprocal",
        ),
    ] {
        let measured = of(model);
        claims.push(Claim {
            source: ClaimSource::Physics,
            statement: statement.into(),
            evidence: measured
                .iter()
                .map(|r| {
                    format!(
                        "{}: largest relative difference {:.1e}",
                        r.label, r.reciprocity_relative_error
                    )
                })
                .collect::<Vec<_>>()
                .join("; "),
            holds: (!measured.is_empty()).then(|| measured.iter().all(|r| r.reciprocal)),
        });
    }

    // Single scattering: with a white metal (F = 1) nothing is absorbed, so whatever
    // the albedo lacks of 1 is light that would leave after more than one bounce
    // between microfacets, which the model drops.
    let mut metals: Vec<(f32, &Properties)> = subjects
        .iter()
        .zip(rows)
        .filter_map(|(subject, r)| {
            let m = &subject.material;
            (m.brdf == Brdf::CookTorrance && m.metallic == 1.0 && m.diffuse == Vec3::ONE)
                .then_some((m.roughness, r))
        })
        .collect();
    metals.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mean = |r: &Properties| r.albedo.iter().sum::<f64>() / r.albedo.len().max(1) as f64;
    let last = settings.incidences.len().saturating_sub(1);
    claims.push(Claim {
        source: ClaimSource::Physics,
        statement: "single-scattering Cook-Torrance loses energy as roughness grows".into(),
        evidence: format!(
            "white metal (F = 1), albedo at θi = {}° / mean over the incidences / at {}°, \
             by roughness: {}",
            settings.incidences.first().copied().unwrap_or_default(),
            settings.incidences.get(last).copied().unwrap_or_default(),
            metals
                .iter()
                .map(|(roughness, r)| format!(
                    "{roughness}: {:.3} / {:.3} / {:.3}",
                    r.albedo[0],
                    mean(r),
                    r.albedo[last]
                ))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        // Energy is lost, never made, and less of it is left the rougher the surface,
        // head-on and on average over the incidences. (Near grazing the smoothest lose
        // some too: their microfacets send part of a sharp lobe below the horizon.)
        holds: (metals.len() >= 2).then(|| {
            metals
                .windows(2)
                .all(|w| mean(w[1].1) < mean(w[0].1) && w[1].1.albedo[0] < w[0].1.albedo[0])
                && metals
                    .iter()
                    .all(|(_, r)| r.max_albedo <= 1.0 + ENERGY_TOLERANCE)
        }),
    });
    claims
}

/// Measures `subjects` and checks the lecture's claims: the whole of `shadelab brdf`'s
/// table.
pub fn analyse(
    evaluator: &mut dyn Evaluator,
    subjects: &[Subject],
    settings: &Settings,
    progress: &mut dyn FnMut(usize),
) -> Result<Report> {
    let rows = measure(evaluator, subjects, settings, progress)?;
    Ok(Report {
        evaluator: evaluator.name(),
        claims: lecture_claims(subjects, &rows, settings),
        settings: settings.clone(),
        rows,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn subjects_parse_their_parameters_and_refuse_deltas_and_strangers() {
        let s: Subject = "cook-torrance:roughness=0.25:base_color=1,0.5,0"
            .parse()
            .unwrap();
        assert_eq!(s.material.brdf, Brdf::CookTorrance);
        assert_eq!(s.material.roughness, 0.25);
        assert_eq!(s.material.diffuse, Vec3::new(1.0, 0.5, 0.0));
        for bad in [
            "mirror",
            "glass:ior=1.5",
            "phong:roughness=0.3",
            "phong:shininess",
            "velvet",
            "cook-torrance:roughness=2",
        ] {
            assert!(bad.parse::<Subject>().is_err(), "{bad}");
        }
        assert_eq!(default_subjects().len(), DEFAULT_SUBJECTS.len());
    }

    #[test]
    fn the_reference_bears_out_every_claim_of_the_lecture() {
        let settings = Settings {
            rings: 48,
            pairs: 512,
            ..Settings::default()
        };
        let report = analyse(
            &mut CpuEvaluator,
            &default_subjects(),
            &settings,
            &mut |_| {},
        )
        .unwrap();
        for claim in &report.claims {
            assert_eq!(claim.holds, Some(true), "{claim:?}");
        }
        let lambert = &report.rows[0];
        for a in &lambert.albedo {
            assert!((a - 1.0).abs() < 2e-3, "Lambert's albedo {a}");
        }
        assert!(lambert.reciprocal && lambert.energy_conserving);
    }
}
