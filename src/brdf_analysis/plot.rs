//! `--plot FILE.svg`: the lobes of chosen materials in polar form, in the plane of
//! incidence. The distance from the centre in direction ωo is the light reflected
//! towards ωo per unit incident radiance, f_r(ωi, ωo)·cos θi (what the renderer adds
//! for one light), each lobe scaled to its own peak so the shapes compare.

use std::path::Path;

use glam::Vec3;
use plotters::prelude::*;

use super::Subject;
use super::directions::{self, DirectionPair};
use super::evaluate::Evaluator;
use crate::error::Result;

const SIZE: (u32, u32) = (1120, 400);
/// Width of the polar chart; the legend takes the rest.
const CHART_WIDTH: u32 = 660;
/// The chart's ranges: x and y in one scale (the pixels of the chart area, less its
/// margins and caption, have the same aspect), so a Lambert lobe is a half circle.
const X_RANGE: (f64, f64) = (-1.2, 1.2);
const Y_RANGE: (f64, f64) = (-0.04, 1.16);
/// Outgoing directions per lobe, from one horizon to the other.
const STEPS: usize = 721;

/// One lobe as drawn: the outgoing polar angle (signed: negative on the light's side)
/// and the value there.
#[derive(Debug, Clone, PartialEq)]
pub struct Lobe {
    /// The material.
    pub label: String,
    /// (θo in degrees, f_r·cos θi) from −90° (the light's side) to 90°.
    pub samples: Vec<(f64, f64)>,
}

impl Lobe {
    /// The largest value.
    pub fn peak(&self) -> f64 {
        self.samples.iter().map(|s| s.1).fold(0.0, f64::max)
    }

    /// θo of the largest value, degrees: the mean angle of the samples within 0.1%
    /// of it, so a flat lobe (Lambert's) peaks at the normal.
    pub fn peak_angle(&self) -> f64 {
        let peak = self.peak();
        let near: Vec<f64> = self
            .samples
            .iter()
            .filter(|s| s.1 >= peak * 0.999)
            .map(|s| s.0)
            .collect();
        near.iter().sum::<f64>() / near.len().max(1) as f64
    }
}

/// The lobes of `subjects` for light arriving at `incidence` degrees, sampled in the
/// plane of incidence (the normal and the tangent) by `evaluator`.
pub fn lobes(
    evaluator: &mut dyn Evaluator,
    subjects: &[Subject],
    incidence: f64,
) -> Result<Vec<Lobe>> {
    let omega_i = directions::incoming(incidence.to_radians()).as_vec3();
    // The light is on the +x side; the mirror direction leans to −x. θo runs from the
    // light's horizon (+x) to the far one, so positive angles are on the mirror's side.
    let angles: Vec<f64> = (0..STEPS)
        .map(|i| -90.0 + 180.0 * i as f64 / (STEPS - 1) as f64)
        .collect();
    let pairs: Vec<DirectionPair> = angles
        .iter()
        .map(|&degrees| {
            let t = degrees.to_radians();
            DirectionPair {
                s: omega_i,
                // Just above the horizon at ±90°, where the lobes close.
                v: Vec3::new(-t.sin() as f32, 0.0, t.cos().max(1e-4) as f32).normalize(),
            }
        })
        .collect();
    let materials: Vec<_> = subjects.iter().map(|s| s.material.clone()).collect();
    let values = evaluator.evaluate(&materials, &pairs)?;
    Ok(subjects
        .iter()
        .zip(values)
        .map(|(subject, values)| Lobe {
            label: subject.label.clone(),
            samples: angles
                .iter()
                .zip(values)
                .map(|(&a, l)| (a, f64::from((l.diffuse + l.specular).max_element())))
                .collect(),
        })
        .collect())
}

/// Draws `lobes` (light at `incidence` degrees) as SVG into `path`.
pub fn plot_svg(lobes: &[Lobe], incidence: f64, path: &Path) -> Result<()> {
    let fail = |e: String| crate::error::OutputError::Encode {
        path: path.to_owned(),
        message: e,
    };
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        draw(lobes, incidence, &root).map_err(|e| fail(e.to_string()))?;
        root.present().map_err(|e| fail(e.to_string()))?;
    }
    crate::image::write_text(path, &svg)
}

type DrawResult = std::result::Result<(), Box<dyn std::error::Error>>;

fn draw(
    lobes: &[Lobe],
    incidence: f64,
    root: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
) -> DrawResult {
    root.fill(&WHITE)?;
    let (left, right) = root.split_horizontally(CHART_WIDTH);
    let mut chart = ChartBuilder::on(&left)
        .caption(
            format!("lobes in the plane of incidence, light at θi = {incidence}°"),
            ("sans-serif", 18),
        )
        .margin(16)
        .build_cartesian_2d(X_RANGE.0..X_RANGE.1, Y_RANGE.0..Y_RANGE.1)?;
    let grid = RGBColor(200, 200, 200);
    // Polar grid: quarter circles of radius and rays every 30° from the normal.
    for radius in [0.25, 0.5, 0.75, 1.0] {
        chart.draw_series(LineSeries::new(
            (0..=180).map(|i| {
                let a = (i as f64).to_radians();
                (radius * a.cos(), radius * a.sin())
            }),
            grid,
        ))?;
    }
    for degrees in (-60..=60).step_by(30) {
        let a = f64::from(degrees).to_radians();
        chart.draw_series(LineSeries::new([(0.0, 0.0), (a.sin(), a.cos())], grid))?;
    }
    // The surface, the light's direction and its mirror direction.
    chart.draw_series(LineSeries::new(
        [(X_RANGE.0, 0.0), (X_RANGE.1, 0.0)],
        BLACK.stroke_width(2),
    ))?;
    let t = incidence.to_radians();
    let light = RGBColor(220, 170, 0);
    chart.draw_series(LineSeries::new(
        [(0.0, 0.0), (1.05 * t.sin(), 1.05 * t.cos())],
        light.stroke_width(2),
    ))?;
    chart.draw_series([Text::new(
        "light (ωi)",
        (1.08 * t.sin(), 1.08 * t.cos()),
        ("sans-serif", 14).into_font().color(&light),
    )])?;
    chart.draw_series(DashedLineSeries::new(
        [(0.0, 0.0), (-1.05 * t.sin(), 1.05 * t.cos())],
        6,
        4,
        RGBColor(120, 120, 120).into(),
    ))?;
    chart.draw_series([Text::new(
        "mirror (r)",
        (-1.05 * t.sin() - 0.12, 1.08 * t.cos()),
        ("sans-serif", 14)
            .into_font()
            .color(&RGBColor(120, 120, 120)),
    )])?;
    // The legend, beside the chart: what each colour is and its scale.
    let font = ("sans-serif", 14).into_font();
    right.draw(&Text::new(
        "each lobe scaled to its own peak, f_r·cos θi:",
        (0, 48),
        font.clone(),
    ))?;
    for (i, lobe) in lobes.iter().enumerate() {
        let color = Palette99::pick(i).to_rgba();
        let peak = lobe.peak().max(f64::MIN_POSITIVE);
        chart.draw_series(LineSeries::new(
            lobe.samples.iter().map(|&(degrees, value)| {
                let a = degrees.to_radians();
                let radius = value / peak;
                (-radius * a.sin(), radius * a.cos())
            }),
            color.stroke_width(2),
        ))?;
        let y = 80 + 44 * i as i32;
        right.draw(&PathElement::new(
            [(0, y + 7), (24, y + 7)],
            color.stroke_width(3),
        ))?;
        right.draw(&Text::new(lobe.label.clone(), (32, y), font.clone()))?;
        right.draw(&Text::new(
            format!(
                "peak {:.4} at θo = {:.0}° (+: the mirror's side)",
                lobe.peak(),
                lobe.peak_angle()
            ),
            (32, y + 18),
            font.clone().color(&RGBColor(90, 90, 90)),
        ))?;
    }
    Ok(())
}
