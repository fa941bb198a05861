//! Stiffness from measured force–displacement data: the horizontal linear
//! guides of Basdogan & Royston §3.3, whose stiffness "can be obtained by
//! applying a linear curve fit to the experimental data", repeated several
//! times and averaged (their Table 1).
//!
//! Ordinary least squares of force y (N) on displacement x (m), N points:
//!
//! - with intercept (default; preload offsets are common), `y = k x + c`:
//!   `k = Sxy / Sxx`, `c = ȳ − k x̄`, `s² = SSE / (N − 2)`, `se(k) = s / √Sxx`,
//!   `R² = 1 − SSE / Syy` (Sxx, Sxy, Syy about the means);
//! - through the origin, `y = k x`: `k = Σxy / Σx²`, `s² = SSE / (N − 1)`,
//!   `se(k) = s / √Σx²`, and the uncentred `R² = 1 − SSE / Σy²`.
//!
//! Repeated tests: each is fitted alone, the stiffness is the mean slope and
//! the spread is the sample standard deviation of the slopes (N − 1), with
//! the standard error of the mean `sd / √n`.

use super::ComponentError;

/// One straight-line fit of force on displacement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineFit {
    /// Slope k, N/m: the stiffness.
    pub slope_n_per_m: f64,
    /// Intercept c, N (0 for a fit through the origin).
    pub intercept_n: f64,
    /// Standard error of the slope, N/m (0 when N leaves no degree of freedom).
    pub slope_std_error: f64,
    /// Coefficient of determination R² (uncentred through the origin).
    pub r_squared: f64,
    /// Number of points N.
    pub points: usize,
}

/// Repeated tests fitted one by one and averaged.
#[derive(Debug, Clone, PartialEq)]
pub struct RepeatedFit {
    /// Each test's fit, in order.
    pub fits: Vec<LineFit>,
    /// Mean slope, N/m: the stiffness to use.
    pub mean_slope_n_per_m: f64,
    /// Sample standard deviation of the slopes, N/m (0 for one test).
    pub slope_spread: f64,
    /// Standard error of the mean slope, `spread / √n`, N/m.
    pub mean_std_error: f64,
}

/// Fits `force` (N) against `displacement` (m); `field` names the data set
/// in errors.
pub fn fit_line(
    field: &str,
    displacement: &[f64],
    force: &[f64],
    with_intercept: bool,
) -> Result<LineFit, ComponentError> {
    let n = displacement.len();
    if force.len() != n {
        return Err(ComponentError::BadData {
            field: format!("{field}.force"),
            reason: "it must have as many entries as `displacement`",
            value: force.len() as f64,
        });
    }
    let needed = if with_intercept { 2 } else { 1 };
    if n < needed {
        return Err(ComponentError::BadData {
            field: field.into(),
            reason: "too few points (two with an intercept, one without)",
            value: n as f64,
        });
    }
    for (name, data) in [("displacement", displacement), ("force", force)] {
        if let Some(v) = data.iter().find(|v| !v.is_finite()) {
            return Err(ComponentError::BadData {
                field: format!("{field}.{name}"),
                reason: "every entry must be finite",
                value: *v,
            });
        }
    }
    let nf = n as f64;
    let (mx, my) = if with_intercept {
        (
            displacement.iter().sum::<f64>() / nf,
            force.iter().sum::<f64>() / nf,
        )
    } else {
        (0.0, 0.0)
    };
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for (x, y) in displacement.iter().zip(force) {
        let (dx, dy) = (x - mx, y - my);
        sxx += dx * dx;
        sxy += dx * dy;
        syy += dy * dy;
    }
    if sxx <= 0.0 {
        return Err(ComponentError::BadData {
            field: format!("{field}.displacement"),
            reason: "the displacements do not vary, so no slope is defined (their spread is shown)",
            value: sxx,
        });
    }
    let slope = sxy / sxx;
    let intercept = my - slope * mx;
    let sse = (syy - slope * sxy).max(0.0);
    let dof = n - needed;
    let slope_std_error = if dof > 0 {
        (sse / dof as f64 / sxx).sqrt()
    } else {
        0.0
    };
    let r_squared = if syy > 0.0 { 1.0 - sse / syy } else { 1.0 };
    Ok(LineFit {
        slope_n_per_m: slope,
        intercept_n: intercept,
        slope_std_error,
        r_squared,
        points: n,
    })
}

/// Fits each `(displacement, force)` test and averages the slopes.
pub fn fit_repeated(
    tests: &[(Vec<f64>, Vec<f64>)],
    with_intercept: bool,
) -> Result<RepeatedFit, ComponentError> {
    if tests.is_empty() {
        return Err(ComponentError::BadData {
            field: "tests".into(),
            reason: "at least one test is needed",
            value: 0.0,
        });
    }
    let fits = tests
        .iter()
        .enumerate()
        .map(|(i, (x, y))| fit_line(&format!("tests[{i}]"), x, y, with_intercept))
        .collect::<Result<Vec<_>, _>>()?;
    let n = fits.len() as f64;
    let mean = fits.iter().map(|f| f.slope_n_per_m).sum::<f64>() / n;
    let spread = if fits.len() > 1 {
        (fits
            .iter()
            .map(|f| (f.slope_n_per_m - mean).powi(2))
            .sum::<f64>()
            / (n - 1.0))
            .sqrt()
    } else {
        0.0
    };
    Ok(RepeatedFit {
        fits,
        mean_slope_n_per_m: mean,
        slope_spread: spread,
        mean_std_error: spread / n.sqrt(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic "noise" in [−1, 1].
    fn noise(i: usize) -> f64 {
        ((i as f64 * 12.9898).sin() * 43758.5453).fract() * 2.0 - 1.0
    }

    #[test]
    fn exact_line_is_recovered() {
        let x: Vec<f64> = (0..10).map(|i| i as f64 * 2.0e-6).collect();
        let y: Vec<f64> = x.iter().map(|x| 3.5e7 * x + 12.0).collect();
        let f = fit_line("t", &x, &y, true).unwrap();
        assert!((f.slope_n_per_m / 3.5e7 - 1.0).abs() < 1e-12);
        assert!((f.intercept_n - 12.0).abs() < 1e-8);
        assert!((f.r_squared - 1.0).abs() < 1e-12);
        assert!(f.slope_std_error < 1e-6 * f.slope_n_per_m);
    }

    #[test]
    fn origin_fit_ignores_an_intercept_it_cannot_have() {
        let x = [1.0e-6, 2.0e-6, 3.0e-6];
        let y = [10.0, 20.0, 30.0];
        let f = fit_line("t", &x, &y, false).unwrap();
        assert!((f.slope_n_per_m - 1.0e7).abs() < 1e-5);
        assert_eq!(f.intercept_n, 0.0);
        // With an offset, the origin fit is biased and the intercept fit is not.
        let y2: Vec<f64> = y.iter().map(|v| v + 5.0).collect();
        let with = fit_line("t", &x, &y2, true).unwrap();
        let without = fit_line("t", &x, &y2, false).unwrap();
        assert!((with.slope_n_per_m - 1.0e7).abs() < 1e-5);
        assert!(without.slope_n_per_m > 1.0e7 * 1.05);
    }

    #[test]
    fn standard_error_matches_its_closed_form() {
        // Noisy data: se(k)² = SSE/(N−2)/Sxx, R² = 1 − SSE/Syy.
        let x: Vec<f64> = (0..20).map(|i| i as f64 * 1.0e-6).collect();
        let y: Vec<f64> = x
            .iter()
            .enumerate()
            .map(|(i, x)| 2.0e7 * x + 3.0 * noise(i))
            .collect();
        let f = fit_line("t", &x, &y, true).unwrap();
        let sse: f64 = x
            .iter()
            .zip(&y)
            .map(|(x, y)| (y - f.slope_n_per_m * x - f.intercept_n).powi(2))
            .sum();
        let mx = x.iter().sum::<f64>() / 20.0;
        let my = y.iter().sum::<f64>() / 20.0;
        let sxx: f64 = x.iter().map(|x| (x - mx).powi(2)).sum();
        let syy: f64 = y.iter().map(|y| (y - my).powi(2)).sum();
        assert!((f.slope_std_error / (sse / 18.0 / sxx).sqrt() - 1.0).abs() < 1e-9);
        assert!((f.r_squared - (1.0 - sse / syy)).abs() < 1e-12);
        assert!((f.slope_n_per_m / 2.0e7 - 1.0).abs() < 5.0 * f.slope_std_error / 2.0e7);
    }

    #[test]
    fn repeated_tests_average_the_slopes() {
        let slopes = [1.9e7, 2.0e7, 2.2e7];
        let tests: Vec<(Vec<f64>, Vec<f64>)> = slopes
            .iter()
            .enumerate()
            .map(|(t, k)| {
                let x: Vec<f64> = (0..8).map(|i| i as f64 * 1.0e-6).collect();
                let y = x.iter().map(|x| k * x + 4.0 * t as f64).collect();
                (x, y)
            })
            .collect();
        let r = fit_repeated(&tests, true).unwrap();
        let mean = slopes.iter().sum::<f64>() / 3.0;
        let sd = (slopes.iter().map(|k| (k - mean).powi(2)).sum::<f64>() / 2.0).sqrt();
        assert!((r.mean_slope_n_per_m / mean - 1.0).abs() < 1e-12);
        assert!((r.slope_spread / sd - 1.0).abs() < 1e-9);
        assert!((r.mean_std_error - sd / 3f64.sqrt()).abs() < 1e-6 * sd);
    }

    #[test]
    fn bad_data_is_named() {
        let e = fit_line("tests[0]", &[1.0, 1.0, 1.0], &[1.0, 2.0, 3.0], true).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("`tests[0].displacement` cannot be fitted"),
            "{e}"
        );
        let e = fit_line("tests[2]", &[1.0, 2.0], &[1.0], true)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("`tests[2].force` cannot be fitted"), "{e}");
        assert!(fit_line("t", &[1.0], &[1.0], true).is_err());
        assert!(fit_repeated(&[], true).is_err());
    }
}
