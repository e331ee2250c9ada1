//! `--fit-blinn P`: the Blinn-Phong exponent whose highlight best matches Phong's at
//! exponent P, by least squares over the lobe, to test the lecture's rule that
//! Blinn-Phong needs two to four times Phong's exponent.
//!
//! For each incidence θi the specular terms as the renderer adds them per light,
//! ks·max(r·v, 0)^P and ks·max(n·h, 0)^q with ks = 1, are compared over the outgoing
//! hemisphere: q minimises E(q) = ∫ (phong_P(ωo) − blinn_q(ωo))² dωo, found by golden-
//! section search over ln q (E is smooth and has one minimum in the bracket).

use super::directions::{self, DirectionPair};
use super::evaluate::Evaluator;
use super::{Claim, ClaimSource, Subject};
use crate::error::{Error, Result};

/// The lecture's rule: Blinn-Phong's exponent is two to four times Phong's.
pub const RULE: (f64, f64) = (2.0, 4.0);

/// The bracket of the search, as multiples of P: wide enough that the rule can fail.
const BRACKET: (f64, f64) = (0.5, 16.0);

/// The best Blinn-Phong exponent at one incidence.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct IncidenceFit {
    /// θi, degrees.
    pub incidence: f64,
    /// The best exponent q.
    pub exponent: f64,
    /// q / P.
    pub ratio: f64,
    /// √(E(q)/∫ phong² dω): what the best Blinn-Phong lobe still misses, relative to
    /// Phong's.
    pub relative_residual: f64,
}

/// What `--fit-blinn P` found.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct BlinnFit {
    /// Phong's exponent P.
    pub phong_exponent: f64,
    /// The fit at each incidence.
    pub fits: Vec<IncidenceFit>,
    /// The lecture's rule, checked.
    pub claim: Claim,
}

/// Fits the Blinn-Phong exponent to Phong's `phong_exponent` at each of `incidences`
/// (degrees), integrating with `rings` rings.
pub fn fit_blinn(
    evaluator: &mut dyn Evaluator,
    phong_exponent: f64,
    incidences: &[f64],
    rings: usize,
) -> Result<BlinnFit> {
    if !(phong_exponent.is_finite() && (0.5..=10_000.0).contains(&phong_exponent)) {
        return Err(Error::InvalidSetting(format!(
            "--fit-blinn takes a Phong exponent from 0.5 to 10000, not {phong_exponent}"
        )));
    }
    let lobe = |model: &str, exponent: f64| -> Result<Subject> {
        format!("{model}:diffuse=0:specular=1:shininess={exponent}").parse()
    };
    let phong = lobe("phong", phong_exponent)?;
    let mut fits = Vec::with_capacity(incidences.len());
    for &incidence in incidences {
        let omega_i = directions::incoming(incidence.to_radians());
        let q = directions::about_mirror(omega_i, rings);
        let pairs: Vec<DirectionPair> = q
            .directions
            .iter()
            .map(|&v| DirectionPair {
                s: omega_i.as_vec3(),
                v,
            })
            .collect();
        let target: Vec<f64> = evaluator.evaluate(std::slice::from_ref(&phong.material), &pairs)?
            [0]
        .iter()
        .map(|l| f64::from(l.specular.x))
        .collect();
        let energy: f64 = target
            .iter()
            .zip(&q.solid_angles)
            .map(|(t, w)| t * t * w)
            .sum();
        let mut error = |exponent: f64| -> Result<f64> {
            let blinn = lobe("blinn-phong", exponent)?;
            let values = evaluator.evaluate(&[blinn.material], &pairs)?;
            Ok(values[0]
                .iter()
                .zip(&target)
                .zip(&q.solid_angles)
                .map(|((l, t), w)| (f64::from(l.specular.x) - t).powi(2) * w)
                .sum())
        };
        let (low, high) = (
            (BRACKET.0 * phong_exponent).ln(),
            (BRACKET.1 * phong_exponent).ln(),
        );
        let best = golden_section(low, high, 1e-4, |x| error(x.exp()))?.exp();
        let residual = error(best)?;
        fits.push(IncidenceFit {
            incidence,
            exponent: best,
            ratio: best / phong_exponent,
            relative_residual: if energy > 0.0 {
                (residual / energy).sqrt()
            } else {
                0.0
            },
        });
    }
    let within = |f: &IncidenceFit| f.ratio >= RULE.0 && f.ratio <= RULE.1;
    let claim = Claim {
        source: ClaimSource::Lecture,
        statement: format!(
            "Blinn-Phong needs {} to {} times Phong's exponent for the same highlight",
            RULE.0, RULE.1
        ),
        evidence: format!(
            "P = {phong_exponent}: best q/P {}; within the rule at {}",
            fits.iter()
                .map(|f| format!("{:.2} at {}°", f.ratio, f.incidence))
                .collect::<Vec<_>>()
                .join(", "),
            match fits
                .iter()
                .filter(|f| within(f))
                .map(|f| format!("{}°", f.incidence))
                .collect::<Vec<_>>()
            {
                inside if inside.is_empty() => "no incidence".to_owned(),
                inside => inside.join(", "),
            }
        ),
        holds: (!fits.is_empty()).then(|| fits.iter().all(within)),
    };
    Ok(BlinnFit {
        phong_exponent,
        fits,
        claim,
    })
}

/// The minimum of `f` on [low, high] to within `tolerance` in x, for a function with
/// one minimum there.
fn golden_section(
    mut low: f64,
    mut high: f64,
    tolerance: f64,
    mut f: impl FnMut(f64) -> Result<f64>,
) -> Result<f64> {
    let ratio = (5f64.sqrt() - 1.0) / 2.0;
    let mut a = high - ratio * (high - low);
    let mut b = low + ratio * (high - low);
    let (mut fa, mut fb) = (f(a)?, f(b)?);
    while high - low > tolerance {
        if fa < fb {
            high = b;
            (b, fb) = (a, fa);
            a = high - ratio * (high - low);
            fa = f(a)?;
        } else {
            low = a;
            (a, fa) = (b, fb);
            b = low + ratio * (high - low);
            fb = f(b)?;
        }
    }
    Ok((low + high) / 2.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::brdf_analysis::CpuEvaluator;

    #[test]
    fn golden_section_finds_the_minimum_of_a_parabola() {
        let x = golden_section(-3.0, 5.0, 1e-6, |x| Ok((x - 1.25f64).powi(2) + 2.0)).unwrap();
        assert!((x - 1.25).abs() < 1e-5, "{x}");
    }

    #[test]
    fn blinn_phong_fits_phong_at_normal_incidence_with_four_times_the_exponent() {
        // At θi = 0 the angle between n and h is half that between r and v, so for a
        // large P, cos^q(θ/2) ≈ cos^P(θ) needs q ≈ 4P (both ≈ exp(−Pθ²/2)).
        let fit = fit_blinn(&mut CpuEvaluator, 200.0, &[0.0], 64).unwrap();
        let ratio = fit.fits[0].ratio;
        assert!((ratio - 4.0).abs() < 0.1, "q/P = {ratio}");
        assert!(fit.fits[0].relative_residual < 0.05);
    }
}
