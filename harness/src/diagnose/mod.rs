//! `shiftbench diagnose`: given only a vehicle file and measured data, what the simulation
//! gets wrong (the replay report), which cause explains it (each candidate extension fitted
//! and ranked by blocked cross-validation with multiple shooting), the extended model (the
//! vehicle-file change) and its gain on held-out windows.
//!
//! First the noise test ([`residual`]): is the nominal model's held-out error at the level
//! of the measurement? Then every candidate is ranked: the recording's 8 s windows are dealt
//! to four folds; for every candidate, four fits each leave one fold out and predict it; its
//! score is how much of the nominal model's held-out error (weighted SSE) it removes. Then
//! the [`chain`]: further candidates fitted on top of the best, kept while they add held-out
//! gain; against a baseline, a pair of changes that explains as much with fewer values takes
//! the place of a longer chain ([`chain::sparser_pair`]) and settles an ambiguity. Verdicts:
//! - `no_deficiency` when the nominal residual is consistent with the measurement noise;
//! - `unexplained` when it is not, and no candidate removes [`SIGNIFICANT_GAIN`] of it
//!   (the residual signature then says where it lives);
//! - `ambiguous` when another candidate's held-out SSE is within [`AMBIGUITY_RATIO`] of the
//!   best's (the data cannot tell them apart; against a baseline, when another change's
//!   excess gain is, [`change`]);
//! - `cause` otherwise (`causes`: every step of the chain).
//!
//! - [`candidates`]: the causes and how each is estimated; [`score`]: fitting and
//!   cross-validating one; [`grade_section`]: where the grade candidate's fit starts.
//! - [`residual`]: the noise test and the residual signature; [`chain`]: several causes.
//! - [`verdict`]: the verdict; [`report`]: the JSON contract and text; [`gain_plots`] and
//!   [`outputs`]: the files `--out` writes.

pub mod calibrate;
pub mod candidates;
pub mod chain;
pub mod change;
pub mod gain_plots;
pub mod grade_section;
pub mod outputs;
pub mod report;
pub mod residual;
pub mod score;
pub mod user_candidates;
pub mod verdict;

use toml::Table;

use crate::estimation::parameters::ParamSpec;
use crate::estimation::problem::{Problem, FOLDS, SIGNALS};
use crate::estimation::EstimationError;
use crate::measured::Recording;
use crate::replay::playback::ModelRun;
use crate::replay::playback::Sources;
use crate::replay::regimes::Regimes;
use crate::replay::{replay, ReplayOptions};
use candidates::{separating_drive, Candidate};
use report::{CandidateReport, ChainStep, DiagnoseReport, ParamEstimate, RegimeGain, SignalGain};
use score::{score_all, sse, Scored};
pub use verdict::Verdict;

/// Where a diagnosis reports what it has done so far (a line at a time; `None`: silent).
pub type Progress<'a> = Option<&'a (dyn Fn(&str) + Sync)>;

/// Share of the nominal held-out error the best candidate must remove to count.
pub const SIGNIFICANT_GAIN: f64 = 0.5;
/// Held-out SSE ratio within which two candidates cannot be told apart.
pub const AMBIGUITY_RATIO: f64 = 1.15;

/// Held-out RMSE per regime and signal before (nominal) and after (the extension's last
/// step, each window predicted by the fit that did not see it), and its plots.
fn held_out_gain(
    problem: &Problem,
    runs: &[ModelRun],
    nominal: &ModelRun,
) -> (Vec<RegimeGain>, Vec<gain_plots::Plot>) {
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
    let plots = gain_plots::held_out_plots(problem, nominal, runs);
    (out, plots)
}

/// A chain step's problem (its parameters on the vehicle file it was fitted on) and its four
/// fold runs (each fold predicted by the fit that did not see it).
fn fold_runs(
    recorded: &Recording,
    step: &chain::Step,
    sources: Sources,
) -> Result<(Problem, Vec<ModelRun>), EstimationError> {
    let specs = step
        .scored
        .keys
        .iter()
        .map(|k| ParamSpec::parse(k, &step.base))
        .collect::<Result<Vec<_>, _>>()?;
    let problem = Problem::new(recorded, step.base.clone(), specs, sources);
    let runs = step
        .scored
        .fold_values
        .iter()
        .map(|v| problem.simulate(v))
        .collect::<Result<Vec<_>, _>>()?;
    Ok((problem, runs))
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
    sources: Sources,
) -> Result<DiagnoseReport, EstimationError> {
    diagnose_with(
        recorded,
        vehicle_name,
        base,
        sources,
        &candidates::builtin(),
        None,
    )
}

/// [`diagnose`] among `candidates` (the built-in ones and a user's), reporting what it has
/// done so far to `progress`.
pub fn diagnose_with(
    recorded: &Recording,
    vehicle_name: &str,
    base: Table,
    sources: Sources,
    candidates: &[Candidate],
    progress: Progress<'_>,
) -> Result<DiagnoseReport, EstimationError> {
    diagnose_core(
        recorded,
        vehicle_name,
        base,
        sources,
        candidates,
        None,
        progress,
    )
}

/// Diagnoses `recorded` (the drive after) against the vehicle file `base` calibrated on
/// `baseline` (a drive of the same car before): what changed between the two
/// ([`change`]).
pub fn diagnose_against_baseline(
    baseline: &Recording,
    recorded: &Recording,
    vehicle_name: &str,
    base: Table,
    sources: Sources,
    candidates: &[Candidate],
    progress: Progress<'_>,
) -> Result<DiagnoseReport, EstimationError> {
    let fitted =
        change::Baseline::fit(baseline, vehicle_name, &base, sources, candidates, progress)?;
    diagnose_change(&fitted, recorded, vehicle_name, sources, progress)
}

/// Diagnoses `recorded` against a baseline drive already calibrated and fitted.
pub fn diagnose_change(
    baseline: &change::Baseline,
    recorded: &Recording,
    vehicle_name: &str,
    sources: Sources,
    progress: Progress<'_>,
) -> Result<DiagnoseReport, EstimationError> {
    let sources = Sources {
        left_out: baseline.left_out,
        ..sources
    };
    let mut report = diagnose_core(
        recorded,
        vehicle_name,
        baseline.table.clone(),
        sources,
        &baseline.candidates,
        Some(baseline),
        progress,
    )?;
    report.baseline = Some(baseline.calibration.clone());
    Ok(report)
}

/// The diagnosis; with `baseline`, of what changed since it: the noise levels are raised to
/// what the calibrated model misses on the baseline drive (its floor), and a cause must be a
/// change ([`change::compare`]).
fn diagnose_core(
    recorded: &Recording,
    vehicle_name: &str,
    base: Table,
    sources: Sources,
    candidates: &[Candidate],
    baseline: Option<&change::Baseline>,
    progress: Progress<'_>,
) -> Result<DiagnoseReport, EstimationError> {
    let candidates = &candidates::acting(candidates, &sources, recorded);
    let floor = baseline.map(|b| b.calibration.floor);
    let nominal_vehicle = crate::estimation::parameters::vehicle_with(&base, &[], &[])?;
    let what_is_wrong = replay(
        recorded,
        &nominal_vehicle,
        &ReplayOptions {
            sources,
            ..ReplayOptions::default()
        },
    )
    .report;
    if let Some(p) = progress {
        p(&what_is_wrong.render());
    }
    // The nominal model's held-out error: with no parameters, every fold is held out.
    let nominal = Problem::new(recorded, base.clone(), Vec::new(), sources);
    nominal.check_folds()?;
    let run0 = nominal.simulate(&[])?;
    let all: Vec<usize> = (0..FOLDS).collect();
    let nominal_sse = sse(&nominal.residuals(&run0, &all));
    let nominal_rmse = nominal.rmse(&run0, &all);
    let nominal_samples = nominal.compared_samples(&|_| &run0);
    let nominal_residual = residual::analyse(&nominal, &nominal_samples, "nominal", floor);
    // Gains are shares of this recording's own held-out error (against a baseline too: a
    // change may take it below the floor, which is itself one drive's figure).
    let explainable_sse = nominal_sse.max(1e-300);
    let mut report = DiagnoseReport {
        recording: recorded.source.clone(),
        vehicle: vehicle_name.to_string(),
        verdict: Verdict::NoDeficiency,
        cause: None,
        causes: Vec::new(),
        ambiguous_between: Vec::new(),
        separating_drive: None,
        nominal_held_out_sse: nominal_sse,
        candidates: Vec::new(),
        chain: Vec::new(),
        gain: SIGNALS
            .iter()
            .enumerate()
            .map(|(j, name)| SignalGain {
                signal: name.to_string(),
                before_rmse: nominal_rmse[j],
                after_rmse: nominal_rmse[j],
            })
            .collect(),
        gain_by_regime: Vec::new(),
        held_out_plots: Vec::new(),
        extension: None,
        residual_nominal: nominal_residual.clone(),
        residual: nominal_residual,
        baseline: None,
        changes: Vec::new(),
        left_out: baseline.map_or_else(Vec::new, |b| {
            b.left_out.names().into_iter().map(String::from).collect()
        }),
        what_is_wrong,
    };
    // At the level of the measurement: nothing to explain. Against a baseline the floor is
    // not noise: whether anything changed is asked of the candidates.
    if baseline.is_none() && report.residual_nominal.consistent_with_noise {
        return Ok(report);
    }
    if let Some(p) = progress {
        p("scoring the candidates (each fitted on every window and four times held out):");
    }
    let mut scored = score_all(recorded, &base, sources, candidates, progress)?;
    scored.sort_by(|a, b| a.cv_sse.total_cmp(&b.cv_sse));
    let gain_of = |cv_sse: f64| (nominal_sse - cv_sse) / explainable_sse;
    report.candidates = scored
        .iter()
        .map(|s| candidate_report(s, gain_of(s.cv_sse)))
        .collect();
    if let Some(b) = baseline {
        report.changes = change::compare(b, recorded, sources, &scored, nominal_sse)?;
        let changed: Vec<&str> = report
            .changes
            .iter()
            .filter(|c| c.changed)
            .map(|c| c.cause.as_str())
            .collect();
        if changed.is_empty() {
            report.verdict = if b.within_band(&nominal_rmse) {
                Verdict::NoDeficiency
            } else {
                Verdict::Unexplained
            };
            return Ok(report);
        }
        let changed: Vec<String> = changed.into_iter().map(str::to_string).collect();
        scored.retain(|s| changed.contains(&s.name));
    }
    // Against a baseline, what changed most first: the candidate whose refit explains most
    // of the later drive's error beyond its baseline values (the chain starts from it).
    let excess_of = |name: &str| {
        report
            .changes
            .iter()
            .find(|c| c.cause == name)
            .map_or(0.0, |c| c.excess_gain)
    };
    if baseline.is_some() {
        scored.sort_by(|a, b| excess_of(&b.name).total_cmp(&excess_of(&a.name)));
    }
    let best_gain = gain_of(scored[0].cv_sse);
    // A rival whose fit ends on a bound of its values is making up for something else (as
    // in the chain): it does not make the best one ambiguous. Against a baseline, two
    // changes are told apart by what each explains beyond its baseline values.
    let close_to_best = |s: &Scored| match baseline {
        Some(_) => excess_of(&s.name) * AMBIGUITY_RATIO >= excess_of(&scored[0].name),
        None => s.cv_sse <= scored[0].cv_sse * AMBIGUITY_RATIO,
    };
    let close: Vec<String> = scored
        .iter()
        .enumerate()
        .filter(|(i, s)| close_to_best(s) && (*i == 0 || !s.at_bound))
        .map(|(_, s)| s.name.to_string())
        .collect();
    if baseline.is_none() && best_gain < SIGNIFICANT_GAIN {
        // A deficiency beyond the noise that no candidate removes a significant share of
        // (a chain is only built on a first cause that is one: small gains of compensating
        // terms do not add up to an explanation).
        report.verdict = Verdict::Unexplained;
        return Ok(report);
    }
    // Against a baseline the chain goes on while a changed candidate adds gain: the band
    // of an unchanged car is wide enough to hide the second of two changes.
    let at_noise = |step: &chain::Step| match baseline {
        Some(_) => Ok(false),
        None => step_at_noise(recorded, step, sources, floor),
    };
    let changed = baseline.is_some().then(|| scored.clone());
    let mut steps = chain::build(
        recorded,
        &base,
        sources,
        candidates,
        scored,
        explainable_sse,
        &at_noise,
    )?;
    // Against a baseline, two changes that explain as much with fewer values than a chain
    // grown from one that made up for both take its place, and settle which changed.
    let mut close = close;
    if let Some(changed) = changed.filter(|_| steps.len() >= 2) {
        if let Some(pair) = chain::sparser_pair(
            recorded,
            &base,
            sources,
            candidates,
            &changed,
            &steps,
            explainable_sse,
        )? {
            steps = pair;
            close.clear();
        }
    }
    let last = steps.last().expect("the best candidate is the first step");
    report.chain = steps
        .iter()
        .map(|s| ChainStep {
            cause: s.scored.name.to_string(),
            meaning: s.scored.meaning.to_string(),
            held_out_sse: s.scored.cv_sse,
            gain: gain_of(s.scored.cv_sse),
            parameters: params_of(&s.scored),
        })
        .collect();
    report.causes = report.chain.iter().map(|s| s.cause.clone()).collect();
    if close.len() > 1 {
        report.verdict = Verdict::Ambiguous;
        report.separating_drive = Some(separating_drive(&close[0], &close[1]).to_string());
        report.ambiguous_between = close;
    } else {
        report.verdict = Verdict::Cause;
        report.cause = report.causes.first().cloned();
    }
    for (j, g) in report.gain.iter_mut().enumerate() {
        g.after_rmse = last.scored.held_out_rmse[j];
    }
    let (problem, runs) = fold_runs(recorded, last, sources)?;
    report.residual = residual::analyse(
        &problem,
        &problem.compared_samples(&|f| &runs[f]),
        "extended",
        floor,
    );
    (report.gain_by_regime, report.held_out_plots) = held_out_gain(&problem, &runs, &run0);
    let (keys, values) = chain::extension_values(&steps);
    report.extension = Some(extension(&keys, &values));
    Ok(report)
}

/// Whether a chain step's held-out residual is at the noise level (raised to `floor`).
fn step_at_noise(
    recorded: &Recording,
    step: &chain::Step,
    sources: Sources,
    floor: Option<[f64; 3]>,
) -> Result<bool, EstimationError> {
    let (problem, runs) = fold_runs(recorded, step, sources)?;
    let samples = problem.compared_samples(&|f| &runs[f]);
    Ok(residual::analyse(&problem, &samples, "extended", floor).consistent_with_noise)
}

/// A candidate's fitted parameters with their intervals.
fn params_of(s: &Scored) -> Vec<ParamEstimate> {
    s.keys
        .iter()
        .zip(&s.values)
        .zip(&s.ci95)
        .map(|((k, &v), &ci)| ParamEstimate::new(k.clone(), v, ci))
        .collect()
}

fn candidate_report(s: &Scored, score: f64) -> CandidateReport {
    CandidateReport {
        name: s.name.to_string(),
        meaning: s.meaning.to_string(),
        score,
        held_out_sse: s.cv_sse,
        parameters: params_of(s),
    }
}

/// The vehicle with the diagnosis's extension applied (the nominal one for
/// `no_deficiency`).
pub fn extended_vehicle(
    base: &Table,
    report: &DiagnoseReport,
) -> Result<plant::VehicleParams, EstimationError> {
    let (keys, values): (Vec<String>, Vec<f64>) = report
        .chain
        .iter()
        .flat_map(|s| s.parameters.iter().map(|p| (p.name.clone(), p.value)))
        .unzip();
    let table = crate::estimation::parameters::table_with(base, &keys, &values)?;
    crate::estimation::parameters::vehicle_with(&table, &[], &[])
}
