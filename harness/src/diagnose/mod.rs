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

//!
//! - [`candidates`]: the causes and how each is estimated; [`score`]: fitting and
//!   cross-validating one; [`grade_section`]: where the grade candidate's fit starts.
//! - [`verdict`]: the verdict; [`report`]: the JSON contract and text; [`gain_plots`] and
//!   [`outputs`]: the files `--out` writes.

pub mod candidates;
pub mod gain_plots;
pub mod grade_section;
pub mod outputs;
pub mod report;
pub mod score;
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
use candidates::separating_drive;
use report::{CandidateReport, DiagnoseReport, ParamEstimate, RegimeGain, SignalGain};
use score::{score_all, sse, Scored};
pub use verdict::Verdict;

/// Share of the nominal held-out error the best candidate must remove to count.
pub const SIGNIFICANT_GAIN: f64 = 0.5;
/// Held-out SSE ratio within which two candidates cannot be told apart.
pub const AMBIGUITY_RATIO: f64 = 1.15;

/// Held-out RMSE per regime and signal before (nominal) and after (the chosen candidate,
/// each window predicted by the fit that did not see it), and its plots.
fn held_out_gain(
    recorded: &Recording,
    base: &Table,
    best: &Scored,
    sources: Sources,
    nominal: &ModelRun,
) -> Result<(Vec<RegimeGain>, Vec<gain_plots::Plot>), EstimationError> {
    let specs = best
        .keys
        .iter()
        .map(|k| ParamSpec::parse(k, base))
        .collect::<Result<Vec<_>, _>>()?;
    let problem = Problem::new(recorded, base.clone(), specs, sources);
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
    sources: Sources,
) -> Result<DiagnoseReport, EstimationError> {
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
    // The nominal model's held-out error: with no parameters, every fold is held out.
    let nominal = Problem::new(recorded, base.clone(), Vec::new(), sources);
    let run0 = nominal.simulate(&[])?;
    let all: Vec<usize> = (0..FOLDS).collect();
    let nominal_sse = sse(&nominal.residuals(&run0, &all));
    let nominal_rmse = nominal.rmse(&run0, &all);
    let mut scored = score_all(recorded, &base, sources)?;
    scored.sort_by(|a, b| a.cv_sse.total_cmp(&b.cv_sse));
    let best = &scored[0];
    let gain_of = |s: &Scored| 1.0 - s.cv_sse / nominal_sse.max(1e-300);
    let close: Vec<&Scored> = scored
        .iter()
        .filter(|s| s.cv_sse <= best.cv_sse * AMBIGUITY_RATIO)
        .collect();
    let (verdict, cause, ambiguous_between, separate) = if gain_of(best) < SIGNIFICANT_GAIN {
        (Verdict::NoDeficiency, None, Vec::new(), None)
    } else if close.len() > 1 {
        let names: Vec<String> = close.iter().map(|s| s.name.to_string()).collect();
        let hint = separating_drive(&names[0], &names[1]).to_string();
        (Verdict::Ambiguous, None, names, Some(hint))
    } else {
        (
            Verdict::Cause,
            Some(best.name.to_string()),
            Vec::new(),
            None,
        )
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
    let chosen = (verdict != Verdict::NoDeficiency).then_some(best);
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
        Some(b) => held_out_gain(recorded, &base, b, sources, &run0)?,
        None => (Vec::new(), Vec::new()),
    };
    Ok(DiagnoseReport {
        recording: recorded.source.clone(),
        vehicle: vehicle_name.to_string(),
        verdict,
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
) -> Result<plant::VehicleParams, EstimationError> {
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
