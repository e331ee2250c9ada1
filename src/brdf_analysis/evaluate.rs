//! Who evaluates the reflection models: the renderer's GLSL on the GPU
//! ([`super::GpuEvaluator`]), the CPU reference ([`CpuEvaluator`]), or the GPU with
//! every value checked against the reference ([`CrossChecked`]).

use glam::Vec3;

use super::directions::DirectionPair;
use crate::error::Result;
use crate::reference::brdf::{Frame, Lobes, reflect_light};
use crate::scene::Material;

/// The surface frame the directions are given in: normal +z, tangent +x, bitangent +y.
pub const SURFACE_FRAME: Frame = Frame {
    n: Vec3::Z,
    t: Vec3::X,
    b: Vec3::Y,
};

/// Evaluates reflection models at pairs of directions.
pub trait Evaluator {
    /// The lobes (cosine of incidence applied, as the renderer computes them) of every
    /// material at every pair: `result[m][k]` for material m and pair k.
    fn evaluate(
        &mut self,
        materials: &[Material],
        pairs: &[DirectionPair],
    ) -> Result<Vec<Vec<Lobes>>>;

    /// Who evaluates, in words, for reports.
    fn name(&self) -> String;
}

/// The CPU reference of `src/reference/brdf.rs`.
#[derive(Debug, Default)]
pub struct CpuEvaluator;

impl Evaluator for CpuEvaluator {
    fn evaluate(
        &mut self,
        materials: &[Material],
        pairs: &[DirectionPair],
    ) -> Result<Vec<Vec<Lobes>>> {
        Ok(materials
            .iter()
            .map(|m| {
                pairs
                    .iter()
                    .map(|p| reflect_light(m, &SURFACE_FRAME, p.s, p.v))
                    .collect()
            })
            .collect())
    }

    fn name(&self) -> String {
        "the CPU reference (src/reference/brdf.rs)".into()
    }
}

/// How far one evaluator's values were from the reference's.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct Agreement {
    /// Values compared (lobes × channels × pairs × materials).
    pub values: u64,
    /// The largest |evaluated − reference| of a material's value, divided by the
    /// largest value the reference gave that material in the same call.
    pub max_relative_difference: f64,
}

/// Evaluates with `inner` and checks every value against the CPU reference, keeping
/// the largest difference: the renderer's GLSL and the reference were written apart
/// (the reference uses other forms of the same formulas), so agreement is evidence
/// that both are the formula of `docs/models/`.
pub struct CrossChecked<E> {
    inner: E,
    agreement: Agreement,
}

impl<E: Evaluator> CrossChecked<E> {
    /// Checks `inner`.
    pub fn new(inner: E) -> Self {
        CrossChecked {
            inner,
            agreement: Agreement::default(),
        }
    }

    /// Everything compared so far.
    pub fn agreement(&self) -> Agreement {
        self.agreement
    }

    /// The evaluator checked.
    pub fn inner(&self) -> &E {
        &self.inner
    }
}

impl<E: Evaluator> Evaluator for CrossChecked<E> {
    fn evaluate(
        &mut self,
        materials: &[Material],
        pairs: &[DirectionPair],
    ) -> Result<Vec<Vec<Lobes>>> {
        let values = self.inner.evaluate(materials, pairs)?;
        let reference = CpuEvaluator.evaluate(materials, pairs)?;
        for (evaluated, expected) in values.iter().zip(&reference) {
            let peak = expected
                .iter()
                .map(|l| l.diffuse.max_element().max(l.specular.max_element()))
                .fold(0.0f32, f32::max);
            let largest = evaluated
                .iter()
                .zip(expected)
                .map(|(a, b)| {
                    if !(a.diffuse.is_finite() && a.specular.is_finite()) {
                        return f32::INFINITY;
                    }
                    (a.diffuse - b.diffuse)
                        .abs()
                        .max_element()
                        .max((a.specular - b.specular).abs().max_element())
                })
                .fold(0.0f32, f32::max);
            let relative = if peak > 0.0 {
                f64::from(largest / peak)
            } else {
                f64::from(largest)
            };
            self.agreement.max_relative_difference =
                self.agreement.max_relative_difference.max(relative);
            self.agreement.values += 6 * expected.len() as u64;
        }
        Ok(values)
    }

    fn name(&self) -> String {
        format!("{}, checked against the CPU reference", self.inner.name())
    }
}
