//! `--plot FILE.svg`: the median frame time of every scene as bars (with the GPU's part
//! of it, and the floor's frame time beside it), and each sweep's measured points with
//! its fitted line.

use std::path::Path;

use plotters::prelude::*;

use super::report::{Report, SweepReport};
use crate::error::Result;

const WIDTH: u32 = 1100;
const ROW: u32 = 22;
const SWEEP_HEIGHT: u32 = 380;

/// Writes the plot of `report` as SVG to `path`.
pub fn plot_svg(report: &Report, path: &Path) -> Result<()> {
    let has_floor = report.scenes.iter().any(|s| s.floor.is_some());
    // A row more for the legend of the floor.
    let bars = 90 + ROW * (report.scenes.len().max(1) as u32 + u32::from(has_floor));
    let height = bars + SWEEP_HEIGHT * report.sweeps.len() as u32;
    let fail = |e: String| crate::error::OutputError::Encode {
        path: path.to_owned(),
        message: e,
    };
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (WIDTH, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
        let (top, rest) = root.split_vertically(bars);
        frame_times(report, &top).map_err(|e| fail(e.to_string()))?;
        let mut area = rest;
        for sweep in &report.sweeps {
            let (this, below) = area.split_vertically(SWEEP_HEIGHT);
            sweep_chart(sweep, &this).map_err(|e| fail(e.to_string()))?;
            area = below;
        }
        root.present().map_err(|e| fail(e.to_string()))?;
    }
    crate::image::write_text(path, &svg)
}

type Area<'a> = DrawingArea<SVGBackend<'a>, plotters::coord::Shift>;
type DrawResult = std::result::Result<(), Box<dyn std::error::Error>>;

/// One bar per scene, top to bottom in the order run: the median time between frames,
/// inside it the median GPU time of the frame, and under it, thinner, the median time
/// between the same frames drawn with the floor pipeline.
fn frame_times(report: &Report, area: &Area<'_>) -> DrawResult {
    let n = report.scenes.len().max(1);
    let has_floor = report.scenes.iter().any(|s| s.floor.is_some());
    let rows = n as f64 + if has_floor { 1.0 } else { 0.0 };
    let longest = report
        .scenes
        .iter()
        .flat_map(|s| [Some(s.frame_ms.median), s.floor.map(|f| f.frame_ms.median)])
        .flatten()
        .fold(0.0f64, f64::max)
        .max(1e-3);
    let title = format!(
        "median frame time per scene — {} ({}x{}, score {})",
        report.device.name, report.settings.size.0, report.settings.size.1, report.score
    );
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(30)
        .y_label_area_size(10)
        // The labels are written after each bar: leave room for them on the right.
        .build_cartesian_2d(0.0..longest * 1.9, rows..0.0)?;
    chart
        .configure_mesh()
        .disable_y_mesh()
        .disable_y_axis()
        .x_desc("milliseconds")
        .x_label_formatter(&|x| format!("{x:.0}"))
        .draw()?;
    let frame = RGBColor(90, 120, 200);
    let gpu = RGBColor(230, 140, 50);
    let floor = RGBColor(80, 170, 90);
    chart.draw_series(report.scenes.iter().enumerate().map(|(i, s)| {
        let y = i as f64;
        Rectangle::new(
            [(0.0, y + 0.1), (s.frame_ms.median, y + 0.65)],
            frame.filled(),
        )
    }))?;
    chart.draw_series(report.scenes.iter().enumerate().filter_map(|(i, s)| {
        let y = i as f64;
        s.gpu_ms
            .as_ref()
            .map(|g| Rectangle::new([(0.0, y + 0.3), (g.total.median, y + 0.45)], gpu.filled()))
    }))?;
    chart.draw_series(report.scenes.iter().enumerate().filter_map(|(i, s)| {
        let y = i as f64;
        s.floor.as_ref().map(|f| {
            Rectangle::new(
                [(0.0, y + 0.7), (f.frame_ms.median, y + 0.9)],
                floor.filled(),
            )
        })
    }))?;
    chart.draw_series(report.scenes.iter().enumerate().map(|(i, s)| {
        let floor = s.floor.as_ref().map_or(String::new(), |f| {
            format!(
                "  (floor {:.2} ms, ×{:.2})",
                f.frame_ms.median, f.frame_ratio
            )
        });
        Text::new(
            format!("{}  {:.2} ms{floor}", s.id, s.frame_ms.median),
            (s.frame_ms.median + longest * 0.01, i as f64 + 0.15),
            ("sans-serif", 12),
        )
    }))?;
    if has_floor {
        let legend = [
            ("between frames", frame),
            ("GPU, whole frame", gpu),
            ("floor: the same frames, transform and normal only", floor),
        ];
        chart.draw_series(legend.iter().enumerate().map(|(k, (label, color))| {
            // In the row under the last bar, left to right.
            let x = longest * 1.9 * (0.02 + 0.3 * k as f64);
            EmptyElement::at((x, n as f64 + 0.5))
                + Rectangle::new([(0, -5), (10, 5)], color.filled())
                + Text::new(*label, (14, -6), ("sans-serif", 11))
        }))?;
    }
    Ok(())
}

/// A sweep's points (GPU main pass and frame interval) and the line fitted to each.
fn sweep_chart(sweep: &SweepReport, area: &Area<'_>) -> DrawResult {
    let xs = sweep.points.iter().map(|p| p.x);
    let x_max = xs.clone().fold(0.0f64, f64::max).max(1.0);
    let y_max = sweep
        .points
        .iter()
        .flat_map(|p| [p.gpu_ms.unwrap_or(0.0), p.frame_ms])
        .fold(0.0f64, f64::max)
        .max(1e-3);
    let mut chart = ChartBuilder::on(area)
        .caption(
            format!("cost against {} ({})", sweep.variable, sweep.scene),
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..x_max * 1.05, 0.0..y_max * 1.1)?;
    chart
        .configure_mesh()
        .x_desc(sweep.variable.as_str())
        .y_desc("milliseconds")
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_label_formatter(&|y| format!("{y:.1}"))
        .draw()?;
    let series = [
        (
            "GPU, main pass",
            RGBColor(230, 140, 50),
            sweep.gpu_fit,
            true,
        ),
        (
            "between frames",
            RGBColor(90, 120, 200),
            sweep.frame_fit,
            false,
        ),
    ];
    for (label, color, fit, gpu) in series {
        let points: Vec<(f64, f64)> = sweep
            .points
            .iter()
            .filter_map(|p| if gpu { p.gpu_ms } else { Some(p.frame_ms) }.map(|y| (p.x, y)))
            .collect();
        chart
            .draw_series(points.iter().map(|&p| Circle::new(p, 4, color.filled())))?
            .label(label)
            .legend(move |(x, y)| Circle::new((x + 10, y), 4, color.filled()));
        if let Some(fit) = fit {
            chart
                .draw_series(LineSeries::new(
                    [0.0, x_max].map(|x| (x, fit.at(x))),
                    color.stroke_width(2),
                ))?
                .label(format!(
                    "{label}: {:.3} + {:.3e}·x ms, R² {:.3}",
                    fit.intercept, fit.slope, fit.r_squared
                ))
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], color.stroke_width(2))
                });
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bench::report::SweepPoint;
    use crate::bench::stats::LinearFit;

    #[test]
    fn the_plot_has_a_bar_per_scene_and_the_sweep_line() {
        let mut report = crate::bench::report::tests::sample_report(40.0);
        let points: Vec<SweepPoint> = (1..=4)
            .map(|i| SweepPoint {
                x: 1000.0 * i as f64,
                gpu_ms: Some(0.5 * i as f64),
                frame_ms: 0.6 * i as f64,
            })
            .collect();
        let fit = LinearFit::of(
            &points
                .iter()
                .map(|p| (p.x, p.gpu_ms.unwrap()))
                .collect::<Vec<_>>(),
        );
        report.sweeps.push(SweepReport {
            variable: "triangles".into(),
            scene: "vertex".into(),
            points,
            gpu_fit: fit,
            frame_fit: None,
        });
        let path = std::env::temp_dir().join(format!("shadelab-plot-{}.svg", std::process::id()));
        plot_svg(&report, &path).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        let _ = std::fs::remove_file(&path);
        assert!(svg.starts_with("<svg"), "{}", &svg[..80.min(svg.len())]);
        assert!(svg.contains("fragment:layers=2"), "the scene's label");
        assert!(svg.contains("(floor 6.25 ms, ×4.00)"), "the floor's label");
        // The floor's bar, in its own colour.
        assert!(svg.contains("#50AA5A"), "{svg}");
        assert!(svg.contains("cost against triangles"));
        assert!(svg.contains("R² 1.000"), "the fit's legend");
    }
}
