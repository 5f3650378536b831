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
/// singular.
pub(crate) fn covariance(j: &DMatrix<f64>, residuals: &[f64]) -> Option<DMatrix<f64>> {
    let (n, k) = (j.nrows(), j.ncols());
    if n <= k {
        return None;
    }
    let s2 = residuals.iter().map(|r| r * r).sum::<f64>() / (n - k) as f64;
    let rho = lag1_autocorrelation(residuals).clamp(0.0, 0.999);
    let inflation = (1.0 + rho) / (1.0 - rho);
    (j.transpose() * j)
        .try_inverse()
        .map(|m| m * s2 * inflation)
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
fn collinearity_index(j: &DMatrix<f64>) -> f64 {
    let mut s = j.clone();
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
                        c[(a, b)] / (c[(a, a)] * c[(b, b)]).sqrt().max(1e-300)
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
