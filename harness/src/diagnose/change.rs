//! What changed between two drives of the same car (`diagnose --baseline BASE --data NEW`).
//!
//! The vehicle file is first calibrated on BASE ([`super::calibrate`]). What the calibrated
//! model still misses there is structure the model lacks, and NEW shares it: its error is
//! not at the measurement noise, and judging it against the noise would name that shared
//! gap, or, raised to the floor, hide a real change under it. So the question is asked of
//! each candidate directly, on both drives: every candidate is fitted on top of the
//! calibrated file on BASE as well as on NEW, and it stands for a change when
//! - it removes at least [`MIN_CHANGE_GAIN`] more of NEW's held-out error than of BASE's
//!   (a term that only helps with the shared gap helps on both), and
//! - its values on NEW differ from its values on BASE by at least [`MIN_SHIFT_Z`] standard
//!   errors of the difference (both fits' intervals pooled).
//!
//! With no such candidate, NEW is `no_deficiency` (nothing changed) when each signal's
//! held-out error is within [`BASELINE_BAND`] of what the calibrated model left on BASE,
//! else `unexplained` (a change no candidate stands for).

use serde::Serialize;
use toml::Table;

use super::calibrate::{self, Calibration};
use super::candidates::Candidate;
use super::report::ParamEstimate;
use super::score::{score_all, sse, Scored};
use super::{params_of, Progress};
use crate::estimation::problem::{Problem, FOLDS};
use crate::estimation::EstimationError;
use crate::measured::Recording;
use crate::replay::playback::Sources;

/// Share of the later drive's held-out error a candidate must remove beyond what it removes
/// on the baseline drive.
pub const MIN_CHANGE_GAIN: f64 = 0.1;
/// Standard errors by which a candidate's values must move between the drives.
pub const MIN_SHIFT_Z: f64 = 3.0;
/// Ratio of the later drive's held-out RMSE to the baseline's calibrated one, per signal, up
/// to which two drives of an unchanged car differ (noise, traffic, the driver).
pub const BASELINE_BAND: f64 = 1.2;

/// One candidate fitted on the baseline drive on top of the calibrated file.
#[derive(Debug, Clone, Serialize)]
pub struct BaselineFit {
    pub cause: String,
    /// Share of the calibrated file's held-out error on the baseline drive it removes.
    pub gain: f64,
    pub parameters: Vec<ParamEstimate>,
}

/// The baseline drive, calibrated and with every candidate fitted on top.
#[derive(Debug, Clone, Serialize)]
pub struct Baseline {
    pub calibration: Calibration,
    pub fits: Vec<BaselineFit>,
    /// The calibrated vehicle file.
    #[serde(skip)]
    pub table: Table,
    /// The candidates fitted (a later drive is asked about the same ones).
    #[serde(skip)]
    pub candidates: Vec<Candidate>,
}

impl Baseline {
    /// Calibrates `base` (named `vehicle_name`) on `recorded` and fits every candidate on
    /// top of the calibrated file.
    pub fn fit(
        recorded: &Recording,
        vehicle_name: &str,
        base: &Table,
        sources: Sources,
        candidates: &[Candidate],
        progress: Progress<'_>,
    ) -> Result<Baseline, EstimationError> {
        let candidates = &super::candidates::acting(candidates, &sources);
        let calibration =
            calibrate::calibrate(recorded, vehicle_name, base, sources, candidates, progress)?;
        if let Some(p) = progress {
            p(&calibration.render());
            p("the candidates on the baseline drive, on top of the calibrated file:");
        }
        let table = calibration.table(base)?;
        let sse0 = nominal_sse(recorded, &table, sources)?;
        let fits = score_all(recorded, &table, sources, candidates, progress)?
            .iter()
            .map(|s| BaselineFit {
                cause: s.name.to_string(),
                gain: 1.0 - s.cv_sse / sse0,
                parameters: params_of(s),
            })
            .collect();
        Ok(Baseline {
            calibration,
            fits,
            table,
            candidates: candidates.to_vec(),
        })
    }

    /// Whether each signal's held-out RMSE `rmse` (user units) is within the band of an
    /// unchanged car.
    pub fn within_band(&self, rmse: &[f64]) -> bool {
        rmse.iter()
            .zip(&self.calibration.floor)
            .all(|(r, f)| *r <= BASELINE_BAND * f)
    }
}

/// The held-out weighted SSE of the file `table` on `recorded` (no parameters: every fold
/// held out).
pub(super) fn nominal_sse(
    recorded: &Recording,
    table: &Table,
    sources: Sources,
) -> Result<f64, EstimationError> {
    let p = Problem::new(recorded, table.clone(), Vec::new(), sources);
    let run = p.simulate(&[])?;
    let all: Vec<usize> = (0..FOLDS).collect();
    Ok(sse(&p.residuals(&run, &all)))
}

/// One candidate compared between the drives.
#[derive(Debug, Clone, Serialize)]
pub struct CandidateChange {
    pub cause: String,
    /// Share of the held-out error it removes on the baseline drive and on the later one.
    pub gain_baseline: f64,
    pub gain_after: f64,
    /// `gain_after - gain_baseline`.
    pub excess_gain: f64,
    /// The largest move of one of its values between the drives, in standard errors of
    /// the difference (infinite for a grid search that chose another value or key).
    pub shift_z: f64,
    pub before: Vec<ParamEstimate>,
    pub after: Vec<ParamEstimate>,
    /// Both tests passed: the candidate stands for a change.
    pub changed: bool,
}

/// Standard error of an estimate from its 95 % interval.
fn std_error(p: &ParamEstimate) -> f64 {
    (p.ci95[1] - p.ci95[0]) / (2.0 * 1.96)
}

/// The largest move of `after`'s values from `before`'s, in pooled standard errors.
fn shift_z(before: &[ParamEstimate], after: &[ParamEstimate]) -> f64 {
    let mut z: f64 = 0.0;
    for a in after {
        let Some(b) = before.iter().find(|b| b.name == a.name) else {
            // A grid search that chose another key.
            return f64::INFINITY;
        };
        let se = std_error(a).hypot(std_error(b));
        let moved = (a.value - b.value).abs();
        let zi = if se.is_nan() {
            0.0
        } else if se == 0.0 {
            if moved > 0.0 {
                f64::INFINITY
            } else {
                0.0
            }
        } else {
            moved / se
        };
        z = z.max(zi);
    }
    z
}

/// Every candidate of `scored` (fitted on the later drive, whose calibrated file leaves the
/// held-out SSE `sse0`) against its fit on the baseline drive, in `scored`'s order.
pub(super) fn compare(baseline: &Baseline, scored: &[Scored], sse0: f64) -> Vec<CandidateChange> {
    scored
        .iter()
        .filter_map(|s| {
            let b = baseline.fits.iter().find(|f| f.cause == s.name)?;
            let after = params_of(s);
            let gain_after = 1.0 - s.cv_sse / sse0;
            let excess = gain_after - b.gain;
            let z = shift_z(&b.parameters, &after);
            Some(CandidateChange {
                cause: s.name.to_string(),
                gain_baseline: b.gain,
                gain_after,
                excess_gain: excess,
                shift_z: z,
                before: b.parameters.clone(),
                // A fit that ends on a bound of its values is making up for something
                // else (a fill delay at the grid's end on both drives, of two elements).
                changed: excess >= MIN_CHANGE_GAIN && z >= MIN_SHIFT_Z && !s.at_bound,
                after,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn est(name: &str, value: f64, half: f64) -> ParamEstimate {
        ParamEstimate::new(name.into(), value, [value - half, value + half])
    }

    #[test]
    fn a_shift_is_counted_in_pooled_standard_errors() {
        // Both intervals +-1.96: standard errors 1, pooled sqrt(2).
        let z = shift_z(&[est("m", 10.0, 1.96)], &[est("m", 14.0, 1.96)]);
        assert!((z - 4.0 / 2f64.sqrt()).abs() < 1e-12, "{z}");
        // A grid value (no interval) that moved, or another key: infinite; unmoved: zero.
        assert_eq!(
            shift_z(&[est("f", 0.1, 0.0)], &[est("f", 0.2, 0.0)]),
            f64::INFINITY
        );
        assert_eq!(shift_z(&[est("f", 0.1, 0.0)], &[est("f", 0.1, 0.0)]), 0.0);
        assert_eq!(
            shift_z(&[est("f", 0.1, 0.0)], &[est("g", 0.1, 0.0)]),
            f64::INFINITY
        );
    }
}
