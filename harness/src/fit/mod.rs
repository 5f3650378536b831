//! `shiftbench fit`: parameter estimation as the seed did it with Simulink Design
//! Optimization, on the bench's own model: Levenberg-Marquardt over chosen vehicle-file
//! parameters, with bounds and scaling, against a recording, judged on windows it did not
//! see. The engine is [`crate::estimation`]; this module is its user for one set of
//! parameters, and [`report`] the table-3-shaped report.

pub mod report;

use toml::Table;

use crate::estimation::covariance::{collinearity_index, covariance, std_errors};
use crate::estimation::lm::{minimise, LmOptions};
use crate::estimation::parameters::ParamSpec;
use crate::estimation::problem::{Problem, FOLDS};
use crate::estimation::EstimationError;
use crate::measured::Recording;
use crate::replay::playback::Sources;
use report::{BeforeAfter, FitReport, FittedParam, IterationRecord};

/// The fold held out from fitting.
pub const HELD_OUT_FOLD: usize = FOLDS - 1;

/// Fits `params` of the vehicle file `base` to `recorded`.
pub fn fit(
    recorded: &Recording,
    vehicle_name: &str,
    base: Table,
    params: Vec<ParamSpec>,
    sources: Sources,
) -> Result<FitReport, EstimationError> {
    let problem = Problem::new(recorded, base, params, sources);
    problem.check_folds()?;
    let train: Vec<usize> = (0..FOLDS).filter(|&f| f != HELD_OUT_FOLD).collect();
    let test = [HELD_OUT_FOLD];
    let residuals = |z: &[f64]| -> Result<Vec<f64>, EstimationError> {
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
