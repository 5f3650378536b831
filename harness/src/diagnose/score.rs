//! Scoring a candidate: its parameters fitted on every window, then four fold fits that
//! each leave a fold out and predict it (blocked cross-validation with multiple shooting);
//! the held-out error is what the verdict compares. A fold fit is one Gauss-Newton step
//! from the all-window fit on the training rows (approximate cross-validation), except for
//! a candidate with places (a grade section), whose other values restart from the file's so
//! that a stretch only the held-out windows see is not learnt from them.

use toml::Table;

use super::candidates::{Candidate, Method};
use super::grade_section;
use crate::estimation::lm::{gauss_newton_step, minimise, LmOptions};
use crate::estimation::parameters::{table_with, ParamSpec};
use crate::estimation::problem::{Problem, SignalSse, FOLDS};
use crate::estimation::EstimationError;
use crate::measured::Recording;
use crate::replay::playback::{ModelRun, Sources};

/// Weighted sum of squares.
pub(super) fn sse(r: &[f64]) -> f64 {
    r.iter().map(|v| v * v).sum()
}

/// A candidate scored by its method.
fn score(
    recorded: &Recording,
    base: &Table,
    candidate: &Candidate,
    sources: Sources,
) -> Result<Scored, EstimationError> {
    match candidate.method {
        Method::LeastSquares | Method::GradeSection | Method::LeastSquaresFromGrid(_) => {
            score_least_squares(recorded, base, candidate, sources)
        }
        Method::Grid(factors) => score_grid(recorded, base, candidate, factors, sources),
    }
}

/// A candidate's fit on all windows and its cross-validated held-out error.
#[derive(Clone)]
pub(super) struct Scored {
    pub(super) name: String,
    pub(super) meaning: String,
    /// Vehicle-file keys of the fitted values.
    pub(super) keys: Vec<String>,
    pub(super) values: Vec<f64>,
    pub(super) ci95: Vec<[f64; 2]>,
    pub(super) cv_sse: f64,
    /// Held-out RMSE per signal from the fold fits (user units).
    pub(super) held_out_rmse: [f64; 3],
    /// The values fitted without each fold, by fold.
    pub(super) fold_values: Vec<Vec<f64>>,
    /// Each key's bounds (lower, upper).
    pub(super) bounds: Vec<(f64, f64)>,
    /// Whether the method can refit the values together with others (least squares; a grid
    /// search cannot).
    pub(super) refittable: bool,
    /// Whether a fitted value ended on its bound (the fit wanted to go further: the term
    /// is more likely making up for another than measuring itself).
    pub(super) at_bound: bool,
}

/// Whether any value sits on its bound (within a thousandth of the range); with
/// `zero_is_absence`, a lower bound of 0 is a value, not a bound.
fn on_a_bound(values: &[f64], bounds: &[(f64, f64)], zero_is_absence: bool) -> bool {
    values.iter().zip(bounds).any(|(&v, &(lo, hi))| {
        let tol = 1e-3 * (hi - lo);
        (v <= lo + tol && !(zero_is_absence && lo == 0.0)) || v >= hi - tol
    })
}

fn lm_options() -> LmOptions {
    LmOptions {
        max_iterations: 12,
        cost_tolerance: 1e-4,
        ..LmOptions::default()
    }
}

/// Held-out RMSE per signal pooled over the folds' squared errors.
fn pooled(per_fold: &[SignalSse]) -> [f64; 3] {
    SignalSse::sum(per_fold).rmse()
}

/// The parameters a least-squares candidate fits, parsed against `base` (the grade section
/// started where the data says).
fn specs_of(
    recorded: &Recording,
    base: &Table,
    candidate: &Candidate,
    sources: Sources,
) -> Result<Vec<ParamSpec>, EstimationError> {
    let route_m = recorded.distance_m().last().copied().unwrap_or(0.0).ceil() + 1.0;
    let mut specs = candidate
        .params
        .iter()
        .map(|p| {
            let p = p
                .replace("{route_m}", &format!("{route_m:.0}"))
                .replace("{route_beyond_m}", &format!("{:.0}", route_m + 100.0));
            ParamSpec::parse(&p, base)
        })
        .collect::<Result<Vec<_>, _>>()?;
    match candidate.method {
        Method::GradeSection => {
            let s = grade_section::search(recorded, base, sources)?;
            for (spec, v) in specs.iter_mut().zip([s.grade_pct, s.start_m, s.end_m]) {
                spec.initial = v.clamp(spec.lower, spec.upper);
            }
        }
        Method::LeastSquaresFromGrid(factors) => {
            for spec in specs.iter_mut() {
                spec.initial = grid_start(recorded, base, spec, factors, sources)?;
            }
        }
        Method::LeastSquares | Method::Grid(_) => {}
    }
    Ok(specs)
}

/// The file's value of `spec` times the factor of `factors` with the lowest error on all
/// windows (the others at the file's values), within the bounds.
fn grid_start(
    recorded: &Recording,
    base: &Table,
    spec: &ParamSpec,
    factors: &[f64],
    sources: Sources,
) -> Result<f64, EstimationError> {
    let problem = Problem::new(recorded, base.clone(), vec![spec.clone()], sources);
    let all: Vec<usize> = (0..FOLDS).collect();
    let mut best = (f64::INFINITY, spec.initial);
    for &m in factors {
        let v = (spec.initial * m).clamp(spec.lower, spec.upper);
        let cost = sse(&problem.residuals(&problem.simulate(&[v])?, &all));
        if cost < best.0 {
            best = (cost, v);
        }
    }
    Ok(best.1)
}

fn score_least_squares(
    recorded: &Recording,
    base: &Table,
    candidate: &Candidate,
    sources: Sources,
) -> Result<Scored, EstimationError> {
    let specs = specs_of(recorded, base, candidate, sources)?;
    let file_values = specs
        .iter()
        .map(|p| ParamSpec::parse(&p.name, base).map(|f| f.initial))
        .collect::<Result<Vec<_>, _>>()?;
    cross_validate(
        recorded,
        base,
        candidate,
        specs,
        &file_values,
        &candidate.place_params,
        sources,
    )
}

/// `candidate` fitted together with the least-squares steps `earlier` (refitted from their
/// values), on `base` with the other steps' values set: a chain step that can correct the
/// steps before it (a brake level that made up for a mass is set right when the mass joins).
pub(super) fn score_on_top(
    recorded: &Recording,
    base: &Table,
    earlier: &[&Scored],
    candidate: &Candidate,
    sources: Sources,
) -> Result<(Scored, Table), EstimationError> {
    let (fixed, joint): (Vec<&&Scored>, Vec<&&Scored>) = earlier
        .iter()
        .partition(|s| !s.refittable || !candidate.method.least_squares());
    let (keys, values): (Vec<String>, Vec<f64>) = fixed
        .iter()
        .flat_map(|s| s.keys.iter().cloned().zip(s.values.iter().copied()))
        .unzip();
    let on_top = table_with(base, &keys, &values)?;
    if joint.is_empty() || !candidate.method.least_squares() {
        return Ok((score(recorded, &on_top, candidate, sources)?, on_top));
    }
    let mut specs: Vec<ParamSpec> = Vec::new();
    let mut file_values = Vec::new();
    for s in &joint {
        for ((k, &v), &(lo, hi)) in s.keys.iter().zip(&s.values).zip(&s.bounds) {
            file_values.push(ParamSpec::parse(k, &on_top)?.initial);
            specs.push(ParamSpec {
                name: k.clone(),
                initial: v.clamp(lo, hi),
                lower: lo,
                upper: hi,
            });
        }
    }
    let offset = specs.len();
    for p in specs_of(recorded, &on_top, candidate, sources)? {
        file_values.push(ParamSpec::parse(&p.name, &on_top)?.initial);
        specs.push(p);
    }
    let places: Vec<usize> = candidate.place_params.iter().map(|i| i + offset).collect();
    let scored = cross_validate(
        recorded,
        &on_top,
        candidate,
        specs,
        &file_values,
        &places,
        sources,
    )?;
    Ok((scored, on_top))
}

/// Fits `specs` on every window, then four times leaving a fold out; `place_params` are held
/// at the all-window fit in the fold fits (the others restart from `file_values`).
fn cross_validate(
    recorded: &Recording,
    base: &Table,
    candidate: &Candidate,
    specs: Vec<ParamSpec>,
    file_values: &[f64],
    place_params: &[usize],
    sources: Sources,
) -> Result<Scored, EstimationError> {
    let bounds: Vec<(f64, f64)> = specs.iter().map(|p| (p.lower, p.upper)).collect();
    let problem = Problem::new(recorded, base.clone(), specs, sources);
    let k = problem.params.len();
    let (lo, hi) = problem.bounds();
    let all: Vec<usize> = (0..FOLDS).collect();
    let full = minimise(
        &|z: &[f64]| Ok(problem.residuals(&problem.simulate(&problem.values(z))?, &all)),
        &vec![0.0; k],
        &lo,
        &hi,
        &lm_options(),
    )?;
    let values = problem.values(&full.z);
    let cov = crate::estimation::covariance::covariance(&full.jacobian, &full.residuals);
    let ci95 = crate::estimation::covariance::std_errors(cov.as_ref(), &problem.params)
        .iter()
        .zip(&values)
        .map(|(se, v)| [v - 1.96 * se, v + 1.96 * se])
        .collect();
    // Fold fits: every parameter but the candidate's places; those stay at the all-window
    // fit and the others then start from the file's values (so that what the training
    // windows cannot tell is not taken from the held-out ones). Without places, every
    // parameter is refitted from the all-window fit (below).
    let free: Vec<usize> = (0..k).filter(|i| !place_params.contains(i)).collect();
    let start: Vec<f64> = (0..k)
        .map(|i| {
            if place_params.is_empty() || place_params.contains(&i) {
                full.z[i]
            } else {
                let p = &problem.params[i];
                (file_values[i] - p.initial) / p.scale()
            }
        })
        .collect();
    let expand = |sub: &[f64]| -> Vec<f64> {
        let mut z = start.clone();
        for (&i, &v) in free.iter().zip(sub) {
            z[i] = v;
        }
        z
    };
    let pick = |v: &[f64]| -> Vec<f64> { free.iter().map(|&i| v[i]).collect() };
    let mut cv_sse = 0.0;
    let mut per_fold = Vec::new();
    let mut fold_values = Vec::new();
    // Without places, each fold's fit is one Gauss-Newton step from the all-window fit on
    // the training rows of its Jacobian (the one-step approximation of the refit: no model
    // run but the one that predicts the held-out fold).
    let row_folds = problem.residual_folds(&all);
    let one_step = place_params.is_empty() && row_folds.len() == full.residuals.len();
    for f in 0..FOLDS {
        let z = if one_step {
            let keep: Vec<bool> = row_folds.iter().map(|&g| g != f).collect();
            gauss_newton_step(&full.jacobian, &full.residuals, &keep, &full.z, &lo, &hi)
        } else {
            let train: Vec<usize> = all.iter().copied().filter(|&g| g != f).collect();
            let r = minimise(
                &|sub: &[f64]| {
                    let z = expand(sub);
                    Ok(problem.residuals(&problem.simulate(&problem.values(&z))?, &train))
                },
                &pick(&start),
                &pick(&lo),
                &pick(&hi),
                &lm_options(),
            )?;
            expand(&r.z)
        };
        let (z, run) = if one_step {
            run_or_back_off(&problem, z, &full.z)?
        } else {
            let run = problem.simulate(&problem.values(&z))?;
            (z, run)
        };
        cv_sse += sse(&problem.residuals(&run, &[f]));
        per_fold.push(problem.errors(&run, &[f]));
        fold_values.push(problem.values(&z));
    }
    let at_bound = on_a_bound(&values, &bounds, candidate.zero_is_absence);
    Ok(Scored {
        name: candidate.name.clone(),
        meaning: candidate.meaning.clone(),
        keys: problem.params.iter().map(|p| p.name.clone()).collect(),
        values,
        ci95,
        cv_sse,
        held_out_rmse: pooled(&per_fold),
        fold_values,
        bounds,
        refittable: true,
        at_bound,
    })
}

/// The model run at `z`, a one-step fold fit; where the model diverges there (the step left
/// what it can represent at its plant step), the point halfway back to the all-window fit
/// `from`, and at last `from` itself (which ran).
fn run_or_back_off(
    problem: &Problem,
    z: Vec<f64>,
    from: &[f64],
) -> Result<(Vec<f64>, ModelRun), EstimationError> {
    let half: Vec<f64> = z.iter().zip(from).map(|(a, b)| 0.5 * (a + b)).collect();
    for candidate in [z, half] {
        match problem.simulate(&problem.values(&candidate)) {
            Ok(run) => return Ok((candidate, run)),
            Err(EstimationError::Diverged(_)) => continue,
            Err(e) => return Err(e),
        }
    }
    let run = problem.simulate(&problem.values(from))?;
    Ok((from.to_vec(), run))
}

/// Per grid value: weighted SSE per fold, and squared errors per fold and signal.
type GridPoint = (Vec<f64>, Vec<SignalSse>);

/// SSE of a grid point over every fold but `skip`.
fn grid_total(v: &GridPoint, skip: Option<usize>) -> f64 {
    v.0.iter()
        .enumerate()
        .filter(|(f, _)| Some(*f) != skip)
        .map(|(_, x)| x)
        .sum()
}

/// A [`Method::Grid`] candidate: each parameter alone, searched on the grid of factors;
/// cross-validated by choosing, for each held-out fold, the grid value best on the other
/// folds. The parameter with the lowest held-out error stands for the candidate.
fn score_grid(
    recorded: &Recording,
    base: &Table,
    candidate: &Candidate,
    grid_factors: &[f64],
    sources: Sources,
) -> Result<Scored, EstimationError> {
    let mut best: Option<Scored> = None;
    for key in &candidate.params {
        let spec = ParamSpec::parse(key, base)?;
        let problem = Problem::new(recorded, base.clone(), vec![spec.clone()], sources);
        let mut grid: Vec<GridPoint> = Vec::new();
        for &m in grid_factors {
            let run = problem.simulate(&[spec.initial * m])?;
            let fold_sse = (0..FOLDS)
                .map(|f| sse(&problem.residuals(&run, &[f])))
                .collect();
            let sq = (0..FOLDS).map(|f| problem.errors(&run, &[f])).collect();
            grid.push((fold_sse, sq));
        }
        let mut cv_sse = 0.0;
        let mut per_fold = Vec::new();
        let mut fold_values = Vec::new();
        for f in 0..FOLDS {
            let g = (0..grid.len())
                .min_by(|&a, &b| {
                    grid_total(&grid[a], Some(f)).total_cmp(&grid_total(&grid[b], Some(f)))
                })
                .expect("a grid");
            cv_sse += grid[g].0[f];
            per_fold.push(grid[g].1[f]);
            fold_values.push(vec![spec.initial * grid_factors[g]]);
        }
        let i = (0..grid.len())
            .min_by(|&a, &b| grid_total(&grid[a], None).total_cmp(&grid_total(&grid[b], None)))
            .expect("a grid");
        let lo = spec.initial * grid_factors[i.saturating_sub(1)];
        let hi = spec.initial * grid_factors[(i + 1).min(grid_factors.len() - 1)];
        let scored = Scored {
            name: candidate.name.clone(),
            meaning: candidate.meaning.clone(),
            keys: vec![key.clone()],
            values: vec![spec.initial * grid_factors[i]],
            ci95: vec![[lo, hi]],
            cv_sse,
            held_out_rmse: pooled(&per_fold),
            fold_values,
            bounds: vec![(spec.lower, spec.upper)],
            refittable: false,
            at_bound: i == 0 || i + 1 == grid_factors.len(),
        };
        if best.as_ref().is_none_or(|b| scored.cv_sse < b.cv_sse) {
            best = Some(scored);
        }
    }
    best.ok_or_else(|| {
        EstimationError::Parameter(format!("{}: no parameter to search", candidate.name))
    })
}

/// Every candidate scored, on two worker threads (most candidates have one parameter, so
/// their fits alone would leave the second core idle). Each result is deterministic and
/// they come back in candidate order.
pub(super) fn score_all(
    recorded: &Recording,
    base: &Table,
    sources: Sources,
    candidates: &[Candidate],
    progress: super::Progress<'_>,
) -> Result<Vec<Scored>, EstimationError> {
    let t0 = std::time::Instant::now();
    on_two_workers(candidates.len(), |i| {
        let r = score(recorded, base, &candidates[i], sources);
        if let (Some(p), Ok(s)) = (progress, &r) {
            p(&format!(
                "  {:<24} held-out error {:>12.0}  ({:.1} s)",
                s.name,
                s.cv_sse,
                t0.elapsed().as_secs_f64()
            ));
        }
        r
    })
    .into_iter()
    .collect()
}

/// `work(0..jobs)` on two worker threads (most candidates have one parameter, so their fits
/// alone would leave the second core idle); results in job order, each deterministic.
pub(super) fn on_two_workers<T: Send>(jobs: usize, work: impl Fn(usize) -> T + Sync) -> Vec<T> {
    let next = std::sync::atomic::AtomicUsize::new(0);
    let worker = || {
        let mut done = Vec::new();
        loop {
            let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            if i >= jobs {
                return done;
            }
            done.push((i, work(i)));
        }
    };
    let mut results: Vec<(usize, T)> = std::thread::scope(|s| {
        let workers: Vec<_> = (0..2).map(|_| s.spawn(worker)).collect();
        workers
            .into_iter()
            .flat_map(|w| w.join().expect("a diagnosis worker panicked"))
            .collect()
    });
    results.sort_by_key(|(i, _)| *i);
    results.into_iter().map(|(_, r)| r).collect()
}

#[cfg(test)]
mod tests {
    use super::on_a_bound;

    #[test]
    fn a_fit_at_zero_is_a_value_only_where_zero_is_the_terms_absence() {
        let bounds = [(0.0, 0.05)];
        // A fit that ended at zero (within a thousandth of the range).
        assert!(on_a_bound(&[0.00001], &bounds, false));
        assert!(!on_a_bound(&[0.00001], &bounds, true));
        // The upper bound stays a bound either way, and so does a lower one that is not 0.
        assert!(on_a_bound(&[0.04999], &bounds, true));
        assert!(on_a_bound(&[0.8], &[(0.8, 1.0)], true));
        assert!(!on_a_bound(&[0.02], &bounds, false));
    }
}
