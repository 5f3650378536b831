//! `shiftbench fit`: parameter estimation as the seed did it with Simulink Design
//! Optimization, on the bench's own model: Levenberg-Marquardt over chosen vehicle-file
//! parameters, with bounds and scaling, against a recording, judged on windows it did not see.
//!
//! - [`parameters`]: which vehicle-file numbers, with bounds, and the vehicle with new values.
//! - [`problem`]: the residuals (multiple shooting over windows, blocked folds).
//! - [`lm`]: the solver.
//! - [`report`]: the report.

pub mod lm;
pub mod parameters;
pub mod problem;
pub mod report;

use nalgebra::DMatrix;
use toml::Table;

use crate::measured::Recording;
use crate::replay::playback::{CurrentSource, EngineSource};
use lm::{minimise, LmOptions};
use parameters::ParamSpec;
use problem::{Problem, FOLDS};
use report::{BeforeAfter, FitReport, FittedParam, IterationRecord};

/// The fold held out from fitting.
pub const HELD_OUT_FOLD: usize = FOLDS - 1;

/// Lag-1 autocorrelation of the residuals.
fn lag1_autocorrelation(r: &[f64]) -> f64 {
    let n = r.len();
    if n < 3 {
        return 0.0;
    }
    let mean = r.iter().sum::<f64>() / n as f64;
    let var: f64 = r.iter().map(|v| (v - mean).powi(2)).sum();
    if var == 0.0 {
        return 0.0;
    }
    let cov: f64 = r.windows(2).map(|w| (w[0] - mean) * (w[1] - mean)).sum();
    cov / var
}

/// Covariance of the normalised parameters, s^2 (J^T J)^-1, inflated by N / N_eff for
/// residuals that are correlated in time (N_eff = N (1 - rho1) / (1 + rho1)); `None` if
/// singular. A parameter the data does not feel at all (a zero Jacobian column, e.g. a road
/// section's end beyond the recording) gets an infinite variance and no correlation, and the
/// others their covariance without it.
pub(crate) fn covariance(j: &DMatrix<f64>, residuals: &[f64]) -> Option<DMatrix<f64>> {
    let (n, k) = (j.nrows(), j.ncols());
    if n <= k {
        return None;
    }
    let norms: Vec<f64> = j.column_iter().map(|c| c.norm()).collect();
    let largest = norms.iter().copied().fold(0.0, f64::max);
    let felt: Vec<usize> = (0..k).filter(|&i| norms[i] > 1e-12 * largest).collect();
    let s2 = residuals.iter().map(|r| r * r).sum::<f64>() / (n - felt.len()) as f64;
    let rho = lag1_autocorrelation(residuals).clamp(0.0, 0.999);
    let inflation = (1.0 + rho) / (1.0 - rho);
    let sub = j.select_columns(&felt);
    let inv = (sub.transpose() * &sub).try_inverse()?;
    let mut cov = DMatrix::zeros(k, k);
    for i in 0..k {
        cov[(i, i)] = f64::INFINITY;
    }
    for (a, &ia) in felt.iter().enumerate() {
        for (b, &ib) in felt.iter().enumerate() {
            cov[(ia, ib)] = inv[(a, b)] * s2 * inflation;
        }
    }
    Some(cov)
}

/// Standard error of each parameter in its own unit from the normalised covariance
/// (infinite when the covariance is singular).
pub(crate) fn std_errors(cov: Option<&DMatrix<f64>>, params: &[ParamSpec]) -> Vec<f64> {
    params
        .iter()
        .enumerate()
        .map(|(i, p)| cov.map_or(f64::INFINITY, |c| c[(i, i)].max(0.0).sqrt() * p.scale()))
        .collect()
}

/// 1 / sqrt(lambda_min) of S^T S with S the Jacobian's columns scaled to unit length.
/// Columns the data does not feel at all (zero sensitivity) are left out: their parameters
/// show as unidentified by their infinite intervals instead.
fn collinearity_index(j: &DMatrix<f64>) -> f64 {
    let felt: Vec<usize> = (0..j.ncols())
        .filter(|&i| j.column(i).norm() > 0.0)
        .collect();
    let mut s = j.select_columns(&felt);
    for mut c in s.column_iter_mut() {
        let n = c.norm();
        if n > 0.0 {
            c /= n;
        }
    }
    let eig = (s.transpose() * &s).symmetric_eigenvalues();
    let min = eig.iter().copied().fold(f64::INFINITY, f64::min);
    if min > 0.0 {
        1.0 / min.sqrt()
    } else {
        f64::INFINITY
    }
}

/// Fits `params` of the vehicle file `base` to `recorded`.
pub fn fit(
    recorded: &Recording,
    vehicle_name: &str,
    base: Table,
    params: Vec<ParamSpec>,
    engine: EngineSource,
    currents: Option<CurrentSource>,
) -> Result<FitReport, String> {
    let problem = Problem::new(recorded, base, params, engine, currents);
    let train: Vec<usize> = (0..FOLDS).filter(|&f| f != HELD_OUT_FOLD).collect();
    let test = [HELD_OUT_FOLD];
    let residuals = |z: &[f64]| -> Result<Vec<f64>, String> {
        let run = problem.simulate(&problem.values(z))?;
        Ok(problem.residuals(&run, &train))
    };
    let k = problem.params.len();
    let (lo, hi) = problem.bounds();
    let result = minimise(&residuals, &vec![0.0; k], &lo, &hi, &LmOptions::default())?;
    let before_values = problem.values(&vec![0.0; k]);
    let after_values = problem.values(&result.z);
    let before = problem.simulate(&before_values)?;
    let after = problem.simulate(&after_values)?;
    let cov = covariance(&result.jacobian, &result.residuals);
    let se = std_errors(cov.as_ref(), &problem.params);
    let parameters = problem
        .params
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let (v, se) = (after_values[i], se[i]);
            let tol = 1e-6 * (p.upper - p.lower);
            FittedParam {
                name: p.name.clone(),
                initial: p.initial,
                fitted: v,
                lower: p.lower,
                upper: p.upper,
                std_error: se,
                ci95: [v - 1.96 * se, v + 1.96 * se],
                at_bound: v <= p.lower + tol || v >= p.upper - tol,
            }
        })
        .collect();
    let correlations = (0..k)
        .map(|a| {
            (0..k)
                .map(|b| {
                    cov.as_ref().map_or(f64::NAN, |c| {
                        let d = (c[(a, a)] * c[(b, b)]).sqrt();
                        if d.is_finite() {
                            c[(a, b)] / d.max(1e-300)
                        } else {
                            f64::NAN
                        }
                    })
                })
                .collect()
        })
        .collect();
    let iterations = result
        .trajectory
        .iter()
        .enumerate()
        .map(|(i, it)| IterationRecord {
            iteration: i,
            cost: it.cost,
            values: problem.values(&it.z),
            sensitivities: it.sensitivity.clone(),
        })
        .collect();
    Ok(FitReport {
        recording: recorded.source.clone(),
        vehicle: vehicle_name.to_string(),
        parameters,
        correlations,
        collinearity_index: collinearity_index(&result.jacobian),
        iterations,
        fitted: BeforeAfter {
            before: problem.rmse(&before, &train).into(),
            after: problem.rmse(&after, &train).into(),
        },
        held_out: BeforeAfter {
            before: problem.rmse(&before, &test).into(),
            after: problem.rmse(&after, &test).into(),
        },
        windows: problem.windows.len(),
        held_out_windows: problem
            .windows
            .iter()
            .filter(|w| w.fold == HELD_OUT_FOLD)
            .count(),
        evaluations: result.evaluations + 2,
        stop: result.stop,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_unfelt_parameter_gets_an_infinite_variance_and_the_others_theirs() {
        // Residuals 0.1, -0.1, ... ; column 0 felt, column 1 zero.
        let n = 40;
        let j = DMatrix::from_fn(n, 2, |r, c| if c == 0 { 1.0 + r as f64 } else { 0.0 });
        let res: Vec<f64> = (0..n)
            .map(|r| if r % 2 == 0 { 0.1 } else { -0.1 })
            .collect();
        let cov = covariance(&j, &res).unwrap();
        assert!(cov[(0, 0)].is_finite() && cov[(0, 0)] > 0.0);
        assert_eq!(cov[(1, 1)], f64::INFINITY);
        assert_eq!(cov[(0, 1)], 0.0);
        assert!(collinearity_index(&j).is_finite());
        // Two identical columns: singular, no covariance.
        let twin = DMatrix::from_fn(n, 2, |r, _| 1.0 + r as f64);
        assert!(covariance(&twin, &res).is_none());
        assert_eq!(collinearity_index(&twin), f64::INFINITY);
    }
}
