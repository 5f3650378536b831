//! `shiftbench diagnose`: given only a vehicle file and measured data, what the simulation
//! gets wrong (the replay report), which cause explains it (each candidate extension fitted
//! and ranked by blocked cross-validation with multiple shooting), the extended model (the
//! vehicle-file change) and its gain on held-out windows.
//!
//! Ranking: the recording's 8 s windows are dealt to four folds; for every candidate, four
//! fits each leave one fold out and predict it; the candidate's score is how much of the
//! nominal model's held-out error (weighted SSE) it removes. Verdicts:
//! - `no_deficiency` when the best candidate removes less than [`SIGNIFICANT_GAIN`] of it;
//! - `ambiguous` when another candidate's held-out SSE is within [`AMBIGUITY_RATIO`] of the
//!   best's (the data cannot tell them apart);
//! - `cause` otherwise.

pub mod candidates;
pub mod gain_plots;
pub mod grade_section;
pub mod outputs;
pub mod report;

use toml::Table;

use crate::estimation::lm::{minimise, LmOptions};
use crate::estimation::parameters::ParamSpec;
use crate::estimation::problem::{Problem, SignalSse, FOLDS, SIGNALS};
use crate::measured::Recording;
use crate::replay::playback::ModelRun;
use crate::replay::playback::{CurrentSource, EngineSource};
use crate::replay::regimes::Regimes;
use crate::replay::{replay, ReplayOptions};
use candidates::{separating_drive, Candidate, Start, CANDIDATES};
use report::{CandidateReport, DiagnoseReport, ParamEstimate, RegimeGain, SignalGain};

/// Share of the nominal held-out error the best candidate must remove to count.
pub const SIGNIFICANT_GAIN: f64 = 0.5;
/// Held-out SSE ratio within which two candidates cannot be told apart.
pub const AMBIGUITY_RATIO: f64 = 1.15;

fn sse(r: &[f64]) -> f64 {
    r.iter().map(|v| v * v).sum()
}

/// A candidate's fit on all windows and its cross-validated held-out error.
struct Scored {
    name: &'static str,
    meaning: &'static str,
    /// Vehicle-file keys of the fitted values.
    keys: Vec<String>,
    values: Vec<f64>,
    ci95: Vec<[f64; 2]>,
    cv_sse: f64,
    /// Held-out RMSE per signal from the fold fits (user units).
    held_out_rmse: [f64; 3],
    /// The values fitted without each fold, by fold.
    fold_values: Vec<Vec<f64>>,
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

fn score(
    recorded: &Recording,
    base: &Table,
    candidate: Candidate,
    engine: EngineSource,
    currents: Option<CurrentSource>,
) -> Result<Scored, String> {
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
    let file_values: Vec<f64> = specs.iter().map(|p| p.initial).collect();
    if candidate.start == Start::GradeSectionSearch {
        let s = grade_section::search(recorded, base, engine, currents)?;
        for (spec, v) in specs.iter_mut().zip([s.grade_pct, s.start_m, s.end_m]) {
            spec.initial = v.clamp(spec.lower, spec.upper);
        }
    }
    let problem = Problem::new(recorded, base.clone(), specs, engine, currents);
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
    // parameter is refitted, warm-started from the all-window fit.
    let free: Vec<usize> = (0..k)
        .filter(|i| !candidate.place_params.contains(i))
        .collect();
    let start: Vec<f64> = (0..k)
        .map(|i| {
            if candidate.place_params.is_empty() || candidate.place_params.contains(&i) {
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
    for f in 0..FOLDS {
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
        let z = expand(&r.z);
        let run = problem.simulate(&problem.values(&z))?;
        cv_sse += sse(&problem.residuals(&run, &[f]));
        per_fold.push(problem.errors(&run, &[f]));
        fold_values.push(problem.values(&z));
    }
    Ok(Scored {
        name: candidate.name,
        meaning: candidate.meaning,
        keys: problem.params.iter().map(|p| p.name.clone()).collect(),
        values,
        ci95,
        cv_sse,
        held_out_rmse: pooled(&per_fold),
        fold_values,
    })
}

/// Elements whose fill a `fill_delay` candidate may lengthen.
const FILL_ELEMENTS: [&str; 5] = ["ud", "od", "b26", "c35r", "lr"];
/// Fill-time multipliers searched: a delay makes the cost flat between shift-task instants,
/// so a grid replaces the gradient.
const FILL_GRID: [f64; 10] = [0.6, 0.8, 1.0, 1.25, 1.5, 1.75, 2.0, 2.5, 3.0, 4.0];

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

/// `fill_delay`: one element's fill time, searched on a grid per element; cross-validated by
/// choosing, for each held-out fold, the grid value best on the other folds. The element
/// with the lowest held-out error stands for the candidate.
fn score_fill_delay(
    recorded: &Recording,
    base: &Table,
    engine: EngineSource,
    currents: Option<CurrentSource>,
) -> Result<Scored, String> {
    let mut best: Option<Scored> = None;
    for e in FILL_ELEMENTS {
        let key = format!("elements.{e}.fill_time_s");
        let spec = ParamSpec::parse(&key, base)?;
        let problem = Problem::new(recorded, base.clone(), vec![spec.clone()], engine, currents);
        let mut grid: Vec<GridPoint> = Vec::new();
        for m in FILL_GRID {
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
            fold_values.push(vec![spec.initial * FILL_GRID[g]]);
        }
        let i = (0..grid.len())
            .min_by(|&a, &b| grid_total(&grid[a], None).total_cmp(&grid_total(&grid[b], None)))
            .expect("a grid");
        let lo = spec.initial * FILL_GRID[i.saturating_sub(1)];
        let hi = spec.initial * FILL_GRID[(i + 1).min(FILL_GRID.len() - 1)];
        let scored = Scored {
            name: "fill_delay",
            meaning: "one element fills late (its shifts start late)",
            keys: vec![key],
            values: vec![spec.initial * FILL_GRID[i]],
            ci95: vec![[lo, hi]],
            cv_sse,
            held_out_rmse: pooled(&per_fold),
            fold_values,
        };
        if best.as_ref().is_none_or(|b| scored.cv_sse < b.cv_sse) {
            best = Some(scored);
        }
    }
    best.ok_or_else(|| "no element to search".to_string())
}

/// Every candidate scored, on two worker threads (most candidates have one parameter, so
/// their fits alone would leave the second core idle). Each result is deterministic and
/// they come back in candidate order, `fill_delay` last.
fn score_all(
    recorded: &Recording,
    base: &Table,
    engine: EngineSource,
    currents: Option<CurrentSource>,
) -> Result<Vec<Scored>, String> {
    let jobs = CANDIDATES.len() + 1;
    let next = std::sync::atomic::AtomicUsize::new(0);
    let work = || {
        let mut done = Vec::new();
        loop {
            let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            if i >= jobs {
                return done;
            }
            let r = match CANDIDATES.get(i) {
                Some(c) => score(recorded, base, *c, engine, currents),
                None => score_fill_delay(recorded, base, engine, currents),
            };
            done.push((i, r));
        }
    };
    let mut results: Vec<(usize, Result<Scored, String>)> = std::thread::scope(|s| {
        let workers: Vec<_> = (0..2).map(|_| s.spawn(work)).collect();
        workers
            .into_iter()
            .flat_map(|w| w.join().expect("a diagnosis worker panicked"))
            .collect()
    });
    results.sort_by_key(|(i, _)| *i);
    results.into_iter().map(|(_, r)| r).collect()
}

/// Held-out RMSE per regime and signal before (nominal) and after (the chosen candidate,
/// each window predicted by the fit that did not see it), and its plots.
fn held_out_gain(
    recorded: &Recording,
    base: &Table,
    best: &Scored,
    engine: EngineSource,
    currents: Option<CurrentSource>,
    nominal: &ModelRun,
) -> Result<(Vec<RegimeGain>, Vec<gain_plots::Plot>), String> {
    let specs = best
        .keys
        .iter()
        .map(|k| ParamSpec::parse(k, base))
        .collect::<Result<Vec<_>, _>>()?;
    let problem = Problem::new(recorded, base.clone(), specs, engine, currents);
    let runs = best
        .fold_values
        .iter()
        .map(|v| problem.simulate(v))
        .collect::<Result<Vec<_>, _>>()?;
    let regimes = Regimes::find(&problem.rec, problem.step_s);
    let all: Vec<usize> = (0..FOLDS).collect();
    let mut out = Vec::new();
    for (regime, mask) in &regimes.masks {
        let before = problem.errors_where(&|_| nominal, &all, Some(mask));
        let after = problem.errors_where(&|f| &runs[f], &all, Some(mask)).rmse();
        let (n, before) = (before.count, before.rmse());
        for (j, signal) in SIGNALS.iter().enumerate() {
            if n[j] > 0 {
                out.push(RegimeGain {
                    regime: regime.name().to_string(),
                    signal: signal.to_string(),
                    samples: n[j],
                    before_rmse: before[j],
                    after_rmse: after[j],
                });
            }
        }
    }
    let plots = gain_plots::held_out_plots(&problem, nominal, &runs);
    Ok((out, plots))
}

/// The vehicle-file change for fitted values at dotted keys.
fn extension(keys: &[String], values: &[f64]) -> String {
    let mut by_table: Vec<(String, Vec<String>)> = Vec::new();
    for (key, v) in keys.iter().zip(values) {
        let (table, field) = key.rsplit_once('.').unwrap_or(("", key.as_str()));
        let line = format!("{field} = {v:.6}");
        match by_table.iter_mut().find(|(t, _)| t == table) {
            Some((_, lines)) => lines.push(line),
            None => by_table.push((table.to_string(), vec![line])),
        }
    }
    by_table
        .into_iter()
        .map(|(t, lines)| format!("[{t}]\n{}\n", lines.join("\n")))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Diagnoses `recorded` against the vehicle file `base` (named `vehicle_name`).
pub fn diagnose(
    recorded: &Recording,
    vehicle_name: &str,
    base: Table,
    engine: EngineSource,
    currents: Option<CurrentSource>,
) -> Result<DiagnoseReport, String> {
    let nominal_vehicle = crate::estimation::parameters::vehicle_with(&base, &[], &[])?;
    let what_is_wrong = replay(
        recorded,
        &nominal_vehicle,
        &ReplayOptions {
            engine,
            currents,
            ..ReplayOptions::default()
        },
    )
    .report;
    // The nominal model's held-out error: with no parameters, every fold is held out.
    let nominal = Problem::new(recorded, base.clone(), Vec::new(), engine, currents);
    let run0 = nominal.simulate(&[])?;
    let all: Vec<usize> = (0..FOLDS).collect();
    let nominal_sse = sse(&nominal.residuals(&run0, &all));
    let nominal_rmse = nominal.rmse(&run0, &all);
    let mut scored = score_all(recorded, &base, engine, currents)?;
    scored.sort_by(|a, b| a.cv_sse.total_cmp(&b.cv_sse));
    let best = &scored[0];
    let gain_of = |s: &Scored| 1.0 - s.cv_sse / nominal_sse.max(1e-300);
    let close: Vec<&Scored> = scored
        .iter()
        .filter(|s| s.cv_sse <= best.cv_sse * AMBIGUITY_RATIO)
        .collect();
    let (verdict, cause, ambiguous_between, separate) = if gain_of(best) < SIGNIFICANT_GAIN {
        ("no_deficiency", None, Vec::new(), None)
    } else if close.len() > 1 {
        let names: Vec<String> = close.iter().map(|s| s.name.to_string()).collect();
        let hint = separating_drive(&names[0], &names[1]).to_string();
        ("ambiguous", None, names, Some(hint))
    } else {
        ("cause", Some(best.name.to_string()), Vec::new(), None)
    };
    let candidates = scored
        .iter()
        .map(|s| CandidateReport {
            name: s.name.to_string(),
            meaning: s.meaning.to_string(),
            score: gain_of(s),
            held_out_sse: s.cv_sse,
            parameters: s
                .keys
                .iter()
                .zip(&s.values)
                .zip(&s.ci95)
                .map(|((k, &v), &ci)| ParamEstimate::new(k.clone(), v, ci))
                .collect(),
        })
        .collect();
    let chosen = (verdict != "no_deficiency").then_some(best);
    let gain = SIGNALS
        .iter()
        .enumerate()
        .map(|(j, name)| SignalGain {
            signal: name.to_string(),
            before_rmse: nominal_rmse[j],
            after_rmse: chosen.map_or(nominal_rmse[j], |b| b.held_out_rmse[j]),
        })
        .collect();
    let (gain_by_regime, held_out_plots) = match chosen {
        Some(b) => held_out_gain(recorded, &base, b, engine, currents, &run0)?,
        None => (Vec::new(), Vec::new()),
    };
    Ok(DiagnoseReport {
        recording: recorded.source.clone(),
        vehicle: vehicle_name.to_string(),
        verdict: verdict.to_string(),
        cause,
        ambiguous_between,
        separating_drive: separate,
        nominal_held_out_sse: nominal_sse,
        candidates,
        gain,
        gain_by_regime,
        held_out_plots,
        extension: chosen.map(|b| extension(&b.keys, &b.values)),
        what_is_wrong,
    })
}

/// The vehicle with the diagnosis's extension applied (the nominal one for
/// `no_deficiency`).
pub fn extended_vehicle(
    base: &Table,
    report: &DiagnoseReport,
) -> Result<plant::VehicleParams, String> {
    if report.extension.is_none() {
        return crate::estimation::parameters::vehicle_with(base, &[], &[]);
    }
    let best = &report.candidates[0];
    let specs: Vec<ParamSpec> = best
        .parameters
        .iter()
        .map(|p| ParamSpec {
            name: p.name.clone(),
            initial: p.value,
            lower: p.value,
            upper: p.value,
        })
        .collect();
    let values: Vec<f64> = best.parameters.iter().map(|p| p.value).collect();
    crate::estimation::parameters::vehicle_with(base, &specs, &values)
}
