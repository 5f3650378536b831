//! Levenberg-Marquardt with bounds for least squares `min 1/2 |r(z)|^2` in normalised
//! coordinates `z` (the caller maps them to parameters). Forward-difference Jacobian, its
//! columns evaluated on worker threads; Marquardt's diagonal scaling (floored, so that a
//! barely felt parameter does not take huge steps); Nielsen's update of the damping; steps
//! projected onto the bounds; a trial point where the model diverges counts as a step that
//! does not lower the cost. Records the trajectory of every iteration.

use nalgebra::{DMatrix, DVector};

use super::EstimationError;

/// Solver settings.
#[derive(Debug, Clone, Copy)]
pub struct LmOptions {
    pub max_iterations: usize,
    /// Finite-difference step in normalised coordinates.
    pub fd_step: f64,
    /// Stop when the cost falls by less than this fraction in an iteration.
    pub cost_tolerance: f64,
    /// Stop when the step is shorter than this (normalised).
    pub step_tolerance: f64,
    pub threads: usize,
}

impl Default for LmOptions {
    fn default() -> Self {
        LmOptions {
            max_iterations: 30,
            fd_step: 5e-3,
            cost_tolerance: 1e-5,
            step_tolerance: 1e-5,
            threads: 2,
        }
    }
}

/// One accepted iterate.
#[derive(Debug, Clone, PartialEq)]
pub struct Iterate {
    pub z: Vec<f64>,
    pub cost: f64,
    pub lambda: f64,
    /// RMS change of the residuals per unit of each normalised parameter (the Jacobian's
    /// column norms over the square root of the residual count) at this iterate.
    pub sensitivity: Vec<f64>,
}

fn sensitivity(j: &DMatrix<f64>) -> Vec<f64> {
    let n = (j.nrows().max(1)) as f64;
    j.column_iter().map(|c| c.norm() / n.sqrt()).collect()
}

/// The outcome.
#[derive(Debug, Clone)]
pub struct LmResult {
    pub z: Vec<f64>,
    pub cost: f64,
    /// The start and every accepted step.
    pub trajectory: Vec<Iterate>,
    /// Jacobian at the solution (rows: residuals, columns: normalised parameters).
    pub jacobian: DMatrix<f64>,
    pub residuals: Vec<f64>,
    pub evaluations: usize,
    /// Why it stopped.
    pub stop: String,
}

fn cost(r: &[f64]) -> f64 {
    0.5 * r.iter().map(|v| v * v).sum::<f64>()
}

/// Forward-difference Jacobian at `z` with residuals `r0`.
fn jacobian<F>(
    f: &F,
    z: &[f64],
    r0: &[f64],
    hi: &[f64],
    opts: &LmOptions,
) -> Result<DMatrix<f64>, EstimationError>
where
    F: Fn(&[f64]) -> Result<Vec<f64>, EstimationError> + Sync,
{
    let k = z.len();
    let cols: Vec<Result<Vec<f64>, EstimationError>> = std::thread::scope(|s| {
        let chunks: Vec<Vec<usize>> = (0..opts.threads.max(1))
            .map(|t| (0..k).filter(|i| i % opts.threads.max(1) == t).collect())
            .collect();
        let handles: Vec<_> = chunks
            .into_iter()
            .map(|idx| {
                s.spawn(move || {
                    idx.into_iter()
                        .map(|i| {
                            // Step inward when at the upper bound.
                            let h = if z[i] + opts.fd_step <= hi[i] {
                                opts.fd_step
                            } else {
                                -opts.fd_step
                            };
                            let mut zi = z.to_vec();
                            zi[i] += h;
                            // Where the step diverges the model, the other side.
                            let (h, ri) = match f(&zi) {
                                Err(EstimationError::Diverged(_)) => {
                                    zi[i] = z[i] - h;
                                    (-h, f(&zi)?)
                                }
                                r => (h, r?),
                            };
                            Ok((
                                i,
                                ri.iter()
                                    .zip(r0)
                                    .map(|(a, b)| (a - b) / h)
                                    .collect::<Vec<f64>>(),
                            ))
                        })
                        .collect::<Vec<Result<(usize, Vec<f64>), EstimationError>>>()
                })
            })
            .collect();
        let mut out: Vec<Result<Vec<f64>, EstimationError>> =
            (0..k).map(|_| Ok(Vec::new())).collect();
        for h in handles {
            for r in h.join().expect("a Jacobian worker panicked") {
                match r {
                    Ok((i, col)) => out[i] = Ok(col),
                    Err(e) => return vec![Err(e)],
                }
            }
        }
        out
    });
    let n = r0.len();
    let mut j = DMatrix::zeros(n, k);
    for (i, c) in cols.into_iter().enumerate() {
        let c = c?;
        if c.len() != n {
            return Err(EstimationError::Solver(
                "the residual vector changed length".into(),
            ));
        }
        j.set_column(i, &DVector::from_vec(c));
    }
    Ok(j)
}

/// One damped Gauss-Newton step from `z` (where the residuals are `r` and their Jacobian
/// `j`) for the least squares of the rows `keep` admits alone, projected onto `[lo, hi]`:
/// the one-step approximation of refitting on part of the data (approximate
/// cross-validation). The damping is the solver's starting one, so a parameter those rows
/// do not feel stays where it is.
pub fn gauss_newton_step(
    j: &DMatrix<f64>,
    r: &[f64],
    keep: &[bool],
    z: &[f64],
    lo: &[f64],
    hi: &[f64],
) -> Vec<f64> {
    let k = z.len();
    let mut a = DMatrix::<f64>::zeros(k, k);
    let mut g = DVector::<f64>::zeros(k);
    for (row, (&ri, &kept)) in r.iter().zip(keep).enumerate() {
        if !kept {
            continue;
        }
        let jr = j.row(row);
        for p in 0..k {
            g[p] += jr[p] * ri;
            for q in 0..k {
                a[(p, q)] += jr[p] * jr[q];
            }
        }
    }
    let floor = 1e-6 * (0..k).map(|i| a[(i, i)]).fold(1e-12, f64::max);
    for i in 0..k {
        a[(i, i)] += 1e-3 * a[(i, i)].max(floor);
    }
    let delta = a.lu().solve(&(-g)).unwrap_or_else(|| DVector::zeros(k));
    (0..k)
        .map(|i| (z[i] + delta[i]).clamp(lo[i], hi[i]))
        .collect()
}

/// Minimises `1/2 |f(z)|^2` from `z0` within `[lo, hi]`.
pub fn minimise<F>(
    f: &F,
    z0: &[f64],
    lo: &[f64],
    hi: &[f64],
    opts: &LmOptions,
) -> Result<LmResult, EstimationError>
where
    F: Fn(&[f64]) -> Result<Vec<f64>, EstimationError> + Sync,
{
    let k = z0.len();
    let clamp = |z: &mut [f64]| {
        for i in 0..k {
            z[i] = z[i].clamp(lo[i], hi[i]);
        }
    };
    let mut z = z0.to_vec();
    clamp(&mut z);
    let mut r = f(&z)?;
    let mut c = cost(&r);
    let mut evaluations = 1;
    let mut lambda = 1e-3;
    let mut nu = 2.0;
    let mut stop = format!("{} iterations", opts.max_iterations);
    let mut j = jacobian(f, &z, &r, hi, opts)?;
    evaluations += k;
    let mut trajectory = vec![Iterate {
        z: z.clone(),
        cost: c,
        lambda,
        sensitivity: sensitivity(&j),
    }];
    'outer: for _ in 0..opts.max_iterations {
        let jt = j.transpose();
        let a = &jt * &j;
        let g = &jt * DVector::from_column_slice(&r);
        if g.amax() < 1e-12 {
            stop = "gradient vanished".into();
            break;
        }
        // Marquardt's scaling floored at a millionth of the largest diagonal: a parameter
        // the residuals barely feel is damped like the others instead of taking a step
        // of gradient noise over a vanishing curvature (it stays where it is).
        let floor = 1e-6 * (0..k).map(|i| a[(i, i)]).fold(1e-12, f64::max);
        loop {
            let mut m = a.clone();
            for i in 0..k {
                m[(i, i)] += lambda * a[(i, i)].max(floor);
            }
            let Some(delta) = m.lu().solve(&(-&g)) else {
                lambda *= 10.0;
                continue;
            };
            let mut z_new: Vec<f64> = (0..k).map(|i| z[i] + delta[i]).collect();
            clamp(&mut z_new);
            let step: Vec<f64> = (0..k).map(|i| z_new[i] - z[i]).collect();
            let step_norm = step.iter().map(|s| s * s).sum::<f64>().sqrt();
            if step_norm < opts.step_tolerance {
                stop = "step below tolerance".into();
                break 'outer;
            }
            // A trial step into a region where the model diverges is a step that does not
            // lower the cost (the region is outside what the model can represent at its
            // step); only the start and accepted points must run.
            let (r_new, c_new) = match f(&z_new) {
                Ok(r_new) => {
                    let c_new = cost(&r_new);
                    (r_new, c_new)
                }
                Err(EstimationError::Diverged(_)) => (Vec::new(), f64::INFINITY),
                Err(e) => return Err(e),
            };
            evaluations += 1;
            // Predicted decrease of the local quadratic model.
            let s = DVector::from_vec(step);
            let predicted = -(g.dot(&s) + 0.5 * s.dot(&(&a * &s)));
            if c_new < c {
                let rho = if predicted > 0.0 {
                    (c - c_new) / predicted
                } else {
                    1.0
                };
                lambda *= (1.0 - (2.0 * rho - 1.0).powi(3)).max(1.0 / 3.0);
                nu = 2.0;
                let relative = (c - c_new) / c.max(1e-300);
                z = z_new;
                r = r_new;
                c = c_new;
                j = jacobian(f, &z, &r, hi, opts)?;
                evaluations += k;
                trajectory.push(Iterate {
                    z: z.clone(),
                    cost: c,
                    lambda,
                    sensitivity: sensitivity(&j),
                });
                if relative < opts.cost_tolerance {
                    stop = "cost change below tolerance".into();
                    break 'outer;
                }
                break;
            }
            lambda *= nu;
            nu *= 2.0;
            if lambda > 1e12 {
                stop = "no step lowers the cost".into();
                break 'outer;
            }
        }
    }
    Ok(LmResult {
        z,
        cost: c,
        trajectory,
        jacobian: j,
        residuals: r,
        evaluations,
        stop,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fits_an_exponential_and_respects_bounds() {
        // y = a exp(-b t) with a = 2, b = 0.5.
        let t: Vec<f64> = (0..40).map(|i| i as f64 * 0.25).collect();
        let y: Vec<f64> = t.iter().map(|&t| 2.0 * (-0.5 * t).exp()).collect();
        let f = |z: &[f64]| -> Result<Vec<f64>, EstimationError> {
            Ok(t.iter()
                .zip(&y)
                .map(|(&t, &y)| z[0] * (-z[1] * t).exp() - y)
                .collect())
        };
        let opts = LmOptions::default();
        let r = minimise(&f, &[1.0, 1.0], &[0.0, 0.0], &[10.0, 10.0], &opts).unwrap();
        assert!(
            (r.z[0] - 2.0).abs() < 1e-4 && (r.z[1] - 0.5).abs() < 1e-4,
            "{:?}",
            r.z
        );
        assert!(r.trajectory.len() > 2 && r.trajectory.windows(2).all(|w| w[1].cost < w[0].cost));
        // With a bound below the true a, the fit stops at the bound.
        let r = minimise(&f, &[1.0, 1.0], &[0.0, 0.0], &[1.5, 10.0], &opts).unwrap();
        assert!((r.z[0] - 1.5).abs() < 1e-9, "{:?}", r.z);
    }

    #[test]
    fn a_trial_point_where_the_model_diverges_is_a_rejected_step() {
        // min (z - 3)^2, but the model diverges above 2: the fit ends just below 2 instead
        // of failing.
        let f = |z: &[f64]| -> Result<Vec<f64>, EstimationError> {
            if z[0] > 2.0 {
                Err(EstimationError::Diverged("above 2".into()))
            } else {
                Ok(vec![z[0] - 3.0])
            }
        };
        let r = minimise(&f, &[0.0], &[-10.0], &[10.0], &LmOptions::default()).unwrap();
        assert!(r.z[0] > 1.9 && r.z[0] <= 2.0, "{:?}", r.z);
    }

    #[test]
    fn one_gauss_newton_step_refits_a_linear_model_on_the_rows_kept() {
        // r_i = z - y_i: the least squares of the kept rows is their mean.
        let y = [1.0, 2.0, 3.0, 10.0];
        let z = [y.iter().sum::<f64>() / 4.0];
        let r: Vec<f64> = y.iter().map(|v| z[0] - v).collect();
        let j = DMatrix::from_element(4, 1, 1.0);
        let keep = [true, true, true, false];
        let step = gauss_newton_step(&j, &r, &keep, &z, &[-100.0], &[100.0]);
        assert!((step[0] - 2.0).abs() < 0.01, "{step:?}");
        // Projected onto the bounds.
        let step = gauss_newton_step(&j, &r, &keep, &z, &[-100.0], &[1.5]);
        assert_eq!(step, vec![1.5]);
        // Rows that do not feel the parameter leave it where it is.
        let flat = DMatrix::from_element(4, 1, 0.0);
        assert_eq!(
            gauss_newton_step(&flat, &r, &keep, &z, &[-100.0], &[100.0]),
            z
        );
    }
}
