//! Summaries of measured samples (median, 95th percentile, extremes) and the
//! least-squares line through a sweep's points.

use serde::{Deserialize, Serialize};

/// A distribution of samples, in the unit they were given in.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// The middle sample (the mean of the middle two for an even count).
    pub median: f64,
    /// The 95th percentile, interpolated between the nearest ranks.
    pub p95: f64,
    /// The smallest sample.
    pub min: f64,
    /// The largest sample.
    pub max: f64,
    /// The arithmetic mean.
    pub mean: f64,
}

impl Summary {
    /// The summary of `samples`; `None` when there are none.
    pub fn of(samples: &[f64]) -> Option<Summary> {
        if samples.is_empty() {
            return None;
        }
        let mut sorted = samples.to_vec();
        sorted.sort_by(f64::total_cmp);
        Some(Summary {
            median: percentile(&sorted, 0.5),
            p95: percentile(&sorted, 0.95),
            min: sorted[0],
            max: sorted[sorted.len() - 1],
            mean: sorted.iter().sum::<f64>() / sorted.len() as f64,
        })
    }
}

/// The `q` quantile of sorted samples, linearly interpolated between closest ranks
/// (the definition spreadsheets and NumPy use by default).
fn percentile(sorted: &[f64], q: f64) -> f64 {
    let rank = q * (sorted.len() - 1) as f64;
    let (below, above) = (rank.floor() as usize, rank.ceil() as usize);
    let t = rank - below as f64;
    sorted[below] * (1.0 - t) + sorted[above] * t
}

/// The line y = intercept + slope·x that fits points best in the least-squares sense,
/// and how much of the variation of y it explains.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LinearFit {
    /// Change of y per unit of x.
    pub slope: f64,
    /// y at x = 0.
    pub intercept: f64,
    /// The coefficient of determination R² = 1 − SS_res / SS_tot (1 for a perfect
    /// line; 1 also when every y is the same and the line matches them).
    pub r_squared: f64,
}

impl LinearFit {
    /// The fit through `(x, y)` points; `None` for fewer than two distinct x.
    pub fn of(points: &[(f64, f64)]) -> Option<LinearFit> {
        let n = points.len() as f64;
        if points.len() < 2 {
            return None;
        }
        let mean_x = points.iter().map(|p| p.0).sum::<f64>() / n;
        let mean_y = points.iter().map(|p| p.1).sum::<f64>() / n;
        let sxx: f64 = points.iter().map(|p| (p.0 - mean_x).powi(2)).sum();
        if sxx == 0.0 {
            return None;
        }
        let sxy: f64 = points.iter().map(|p| (p.0 - mean_x) * (p.1 - mean_y)).sum();
        let slope = sxy / sxx;
        let intercept = mean_y - slope * mean_x;
        let ss_tot: f64 = points.iter().map(|p| (p.1 - mean_y).powi(2)).sum();
        let ss_res: f64 = points
            .iter()
            .map(|p| (p.1 - (intercept + slope * p.0)).powi(2))
            .sum();
        let r_squared = if ss_tot == 0.0 {
            1.0
        } else {
            1.0 - ss_res / ss_tot
        };
        Some(LinearFit {
            slope,
            intercept,
            r_squared,
        })
    }

    /// The line's value at `x`.
    pub fn at(&self, x: f64) -> f64 {
        self.intercept + self.slope * x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summaries_use_interpolated_ranks() {
        let s = Summary::of(&[4.0, 1.0, 3.0, 2.0]).unwrap();
        assert_eq!((s.median, s.min, s.max, s.mean), (2.5, 1.0, 4.0, 2.5));
        // Rank 0.95 × 3 = 2.85: 3 + 0.85 × (4 − 3).
        assert!((s.p95 - 3.85).abs() < 1e-12);
        let one = Summary::of(&[7.0]).unwrap();
        assert_eq!(
            (one.median, one.p95, one.min, one.max),
            (7.0, 7.0, 7.0, 7.0)
        );
        assert!(Summary::of(&[]).is_none());
    }

    #[test]
    fn a_line_is_fitted_exactly_and_noise_lowers_r_squared() {
        let exact: Vec<(f64, f64)> = (0..5).map(|i| (i as f64, 2.0 + 0.5 * i as f64)).collect();
        let fit = LinearFit::of(&exact).unwrap();
        assert!((fit.slope - 0.5).abs() < 1e-12 && (fit.intercept - 2.0).abs() < 1e-12);
        assert!((fit.r_squared - 1.0).abs() < 1e-12);
        assert!((fit.at(10.0) - 7.0).abs() < 1e-12);
        let noisy = [(0.0, 0.0), (1.0, 2.0), (2.0, 1.0), (3.0, 3.0)];
        let fit = LinearFit::of(&noisy).unwrap();
        // Σ(x−x̄)(y−ȳ) = 4, Σ(x−x̄)² = 5: slope 0.8, intercept 1.5 − 0.8·1.5 = 0.3.
        assert!((fit.slope - 0.8).abs() < 1e-12 && (fit.intercept - 0.3).abs() < 1e-12);
        // SS_res = 0.09 + 0.81 + 0.81 + 0.09 = 1.8 of SS_tot = 5: R² = 0.64.
        assert!((fit.r_squared - 0.64).abs() < 1e-12);
        assert!(LinearFit::of(&[(1.0, 1.0), (1.0, 2.0)]).is_none());
    }
}
