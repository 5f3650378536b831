//! Calibration: the vehicle file fitted to one drive of the car, by the same forward
//! selection as the chain of causes, without the bar a cause must clear: every candidate
//! that removes at least [`super::chain::MIN_STEP_GAIN`] of the held-out error joins, on
//! top of the ones before. What the calibrated model still misses on that drive, held out,
//! is the floor a later drive of the same car is judged against (`diagnose --baseline`):
//! a structural gap both drives share is in the floor, not in the verdict.
//!
//! The calibrated file is the original text with the fitted values edited in place
//! (comments and layout kept; keys the file lacks are added to their table).

use serde::Serialize;
use toml::Table;

use super::chain::{self, MIN_STEP_GAIN};
use super::report::ChainStep;
use super::residual::{self, Residual};
use super::score::{score_all, sse};
use super::{fold_runs, params_of, step_at_noise};
use crate::estimation::parameters::table_with;
use crate::estimation::problem::{Problem, FOLDS};
use crate::estimation::EstimationError;
use crate::measured::Recording;
use crate::replay::playback::Sources;

/// A calibration of a vehicle file on one drive.
#[derive(Debug, Clone, Serialize)]
pub struct Calibration {
    pub recording: String,
    pub vehicle: String,
    /// The candidates that joined, in order, each with the share of the nominal held-out
    /// error removed up to it.
    pub steps: Vec<ChainStep>,
    /// The noise test and signature of the file as given.
    pub nominal: Residual,
    /// The same of the calibrated file, held out.
    pub calibrated: Residual,
    /// Held-out RMSE per compared signal of the calibrated file, user units: the floor of
    /// a later drive.
    pub floor: [f64; 3],
}

impl Calibration {
    /// The fitted values at their dotted keys (a key refitted by a later step at its later
    /// value).
    pub fn changes(&self) -> Vec<(String, f64)> {
        let mut out: Vec<(String, f64)> = Vec::new();
        for p in self.steps.iter().rev().flat_map(|s| s.parameters.iter()) {
            if !out.iter().any(|(k, _)| *k == p.name) {
                out.push((p.name.clone(), p.value));
            }
        }
        out
    }

    /// The calibrated vehicle file's table.
    pub fn table(&self, base: &Table) -> Result<Table, EstimationError> {
        let (keys, values): (Vec<String>, Vec<f64>) = self.changes().into_iter().unzip();
        table_with(base, &keys, &values)
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("the calibration serialises") + "\n"
    }

    /// The terminal report.
    pub fn render(&self) -> String {
        use std::fmt::Write;
        let mut s = format!("calibration of {} on {}\n", self.vehicle, self.recording);
        if self.steps.is_empty() {
            let _ = writeln!(
                s,
                "  no candidate removes {:.0} % of the held-out error: the file stays as it is",
                MIN_STEP_GAIN * 100.0
            );
        }
        for st in &self.steps {
            let params: Vec<String> = st
                .parameters
                .iter()
                .map(|p| format!("{} = {:.6}", p.name, p.value))
                .collect();
            let _ = writeln!(
                s,
                "  {:<24} {:>5.1} % of the held-out error removed  {}",
                st.cause,
                st.gain * 100.0,
                params.join("; ")
            );
        }
        let _ = writeln!(s, "  held-out RMSE      as given    calibrated");
        for (n, c) in self.nominal.noise.iter().zip(&self.calibrated.noise) {
            let _ = writeln!(
                s,
                "  {:<16} {:>10.3} {:>12.3}",
                n.signal, n.held_out_rmse, c.held_out_rmse
            );
        }
        s
    }
}

/// Calibrates the vehicle file `base` (named `vehicle_name`) on `recorded` with
/// `candidates`.
pub fn calibrate(
    recorded: &Recording,
    vehicle_name: &str,
    base: &Table,
    sources: Sources,
    candidates: &[super::candidates::Candidate],
    progress: super::Progress<'_>,
) -> Result<Calibration, EstimationError> {
    let candidates = &super::candidates::acting(candidates, &sources, recorded);
    let nominal = Problem::new(recorded, base.clone(), Vec::new(), sources);
    nominal.check_folds()?;
    let run0 = nominal.simulate(&[])?;
    let all: Vec<usize> = (0..FOLDS).collect();
    let nominal_sse = sse(&nominal.residuals(&run0, &all));
    let nominal_residual = residual::analyse(
        &nominal,
        &nominal.compared_samples(&|_| &run0),
        "nominal",
        None,
    );
    let mut out = Calibration {
        recording: recorded.source.clone(),
        vehicle: vehicle_name.to_string(),
        steps: Vec::new(),
        floor: std::array::from_fn(|j| nominal_residual.noise[j].held_out_rmse),
        calibrated: nominal_residual.clone(),
        nominal: nominal_residual,
    };
    if out.nominal.consistent_with_noise {
        return Ok(out);
    }
    let mut scored = score_all(recorded, base, sources, candidates, progress)?;
    // A fit that ends on a bound does not calibrate anything.
    scored.retain(|s| !s.at_bound);
    scored.sort_by(|a, b| a.cv_sse.total_cmp(&b.cv_sse));
    if scored
        .first()
        .is_none_or(|s| nominal_sse - s.cv_sse < MIN_STEP_GAIN * nominal_sse)
    {
        return Ok(out);
    }
    let at_noise = |step: &chain::Step| step_at_noise(recorded, step, sources, None);
    let steps = chain::build(
        recorded,
        base,
        sources,
        candidates,
        scored,
        nominal_sse,
        &at_noise,
    )?;
    out.steps = steps
        .iter()
        .map(|s| ChainStep {
            cause: s.scored.name.to_string(),
            meaning: s.scored.meaning.to_string(),
            held_out_sse: s.scored.cv_sse,
            gain: 1.0 - s.scored.cv_sse / nominal_sse.max(1e-300),
            parameters: params_of(&s.scored),
        })
        .collect();
    let last = steps.last().expect("a first step");
    let (problem, runs) = fold_runs(recorded, last, sources)?;
    out.calibrated = residual::analyse(
        &problem,
        &problem.compared_samples(&|f| &runs[f]),
        "extended",
        None,
    );
    out.floor = std::array::from_fn(|j| out.calibrated.noise[j].held_out_rmse);
    Ok(out)
}

/// The vehicle file `text` with `changes` (dotted keys, values) edited in: existing values
/// replaced where they stand, missing keys (and optional tables) added.
pub fn edited_vehicle_file(text: &str, changes: &[(String, f64)]) -> Result<String, String> {
    let mut doc: toml_edit::DocumentMut = text.parse().map_err(|e| format!("{e}"))?;
    for (key, value) in changes {
        let parts: Vec<&str> = key.split('.').collect();
        let (last, tables) = parts.split_last().ok_or("an empty key")?;
        let mut item = doc.as_item_mut();
        for t in tables {
            if item.get(t).is_none() {
                item[*t] = toml_edit::table();
            }
            item = &mut item[*t];
        }
        let decor = item
            .get(last)
            .and_then(|i| i.as_value())
            .map(|v| v.decor().clone());
        let mut v = toml_edit::Value::from(*value);
        if let Some(d) = decor {
            *v.decor_mut() = d;
        }
        item[*last] = toml_edit::Item::Value(v);
    }
    Ok(doc.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edits_keep_comments_and_add_what_is_missing() {
        let text = "# the car\n[body]\nmass_kg = 2786.0   # seed\nf0_n = 300.0\n";
        let out = edited_vehicle_file(
            text,
            &[
                ("body.mass_kg".into(), 3100.5),
                ("brakes.torque_scale".into(), 0.85),
            ],
        )
        .unwrap();
        assert!(
            out.starts_with("# the car\n[body]\nmass_kg = 3100.5"),
            "{out}"
        );
        assert!(out.contains("# seed"), "{out}");
        assert!(out.contains("f0_n = 300.0"), "{out}");
        let t: Table = out.parse().unwrap();
        assert_eq!(t["brakes"]["torque_scale"].as_float(), Some(0.85));
    }
}
