//! What changed between two drives of the same car (`diagnose --baseline BASE --data NEW`).
//!
//! The vehicle file is first calibrated on BASE ([`super::calibrate`]). What the calibrated
//! model still misses there is structure the model lacks, and NEW shares it: its error is
//! not at the measurement noise, and judging it against the noise would name that shared
//! gap, or, raised to the floor, hide a real change under it. Two things keep the gap out:
//! - Where the gap is made in the shifts (another car's shifts: the calibrated model makes
//!   at least [`GAP_GROWTH_SHARE`] of a signal's error growth in the upshift or downshift
//!   phases, [`GAP_CONCENTRATION`] times their share of the samples), those phases are left
//!   out of both drives ([`structural_gap`]): not compared, and the car put back on the
//!   recording where each ends.
//! - Every candidate is fitted on top of the calibrated file on BASE and on NEW, and asked
//!   on NEW itself: it stands for a change when, refitted on NEW, it predicts NEW's
//!   held-out windows better than its values fitted on BASE do (and better than the file's)
//!   by at least [`MIN_CHANGE_GAIN`] of NEW's held-out error (what a term explains of the
//!   shared gap its baseline values explain too), its values moved by at least
//!   [`MIN_SHIFT_Z`] standard errors of the difference (both fits' intervals pooled), and
//!   its fit on NEW does not end on a bound.
//!
//! With no such candidate, NEW is `no_deficiency` (nothing changed) when each signal's
//! held-out error is within [`BASELINE_BAND`] of what the calibrated file leaves on BASE
//! (on the same footing: the file itself, outside what is left out), else `unexplained` (a
//! change no candidate stands for).

use serde::Serialize;
use toml::Table;

use super::calibrate::{self, Calibration};
use super::candidates::Candidate;
use super::report::ParamEstimate;
use super::residual::Residual;
use super::score::{on_two_workers, score_all, sse, Scored};
use super::{params_of, Progress};
use crate::estimation::parameters::{key_of, ParamSpec};
use crate::estimation::problem::{Problem, FOLDS};
use crate::estimation::EstimationError;
use crate::measured::Recording;
use crate::replay::playback::Sources;
use crate::replay::regimes::ShiftPhases;

/// Share of the later drive's held-out error a candidate refitted on it must remove beyond
/// what its baseline values (or the file's) remove there.
pub const MIN_CHANGE_GAIN: f64 = 0.1;
/// Standard errors by which a candidate's values must move between the drives. (On second
/// drives of an unchanged car, another take of the same route by the driver, no candidate
/// moved more than 0.2; at 2, a heavier car on the test track was named a speed-sensor
/// scale at 2.4, `tests/tests/other_car.rs`: the intervals assume independent residuals,
/// and what the model misses is not.)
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
    /// The shift phases both drives are compared without ([`structural_gap`]).
    pub left_out: ShiftPhases,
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
        let candidates = &super::candidates::acting(candidates, &sources, recorded);
        let mut calibration =
            calibrate::calibrate(recorded, vehicle_name, base, sources, candidates, progress)?;
        if let Some(p) = progress {
            p(&calibration.render());
            p("the candidates on the baseline drive, on top of the calibrated file:");
        }
        let table = calibration.table(base)?;
        let left_out = structural_gap(&calibration.calibrated);
        let sources = Sources {
            left_out,
            ..sources
        };
        if let (Some(p), Some(line)) = (progress, left_out_line(&left_out.names())) {
            p(&line);
        }
        // The calibrated file itself, outside what is left out (every fold held out): the
        // floor on the same footing as the later drive is judged, and what the candidates'
        // gains on this drive are shares of.
        let nominal = Problem::new(recorded, table.clone(), Vec::new(), sources);
        let run = nominal.simulate(&[])?;
        let all: Vec<usize> = (0..FOLDS).collect();
        calibration.floor = nominal.rmse(&run, &all);
        let sse0 = sse(&nominal.residuals(&run, &all));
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
            left_out,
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

/// A shift phase is left out of the comparison when the calibrated model makes at least
/// this share of a compared signal's error growth on the baseline drive in it ...
pub const GAP_GROWTH_SHARE: f64 = 0.5;
/// ... at least this many times its share of the samples.
pub const GAP_CONCENTRATION: f64 = 3.0;

/// The shift phases where the calibrated model's error on the baseline drive is made
/// (`calibrated`'s signature): a structure the model lacks there (another car's shifts), that
/// both drives share and that no candidate of the change list is about. Left in, every term
/// that moves a shift of the model would stand for a change the shift structure makes;
/// left out, with the car put back on the recording where each ends, the driving between
/// the shifts judges the change.
pub fn structural_gap(calibrated: &Residual) -> ShiftPhases {
    let made_there = |bin: &str| {
        calibrated.signature.iter().any(|g| {
            g.dimension == "phase"
                && g.bin == bin
                && g.growth_share >= GAP_GROWTH_SHARE
                && g.growth_share >= GAP_CONCENTRATION * g.sample_share
        })
    };
    ShiftPhases {
        upshifts: made_there("upshift"),
        downshifts: made_there("downshift"),
    }
}

/// The line that says which shift phases (by name) both drives are compared without, if
/// any (the progress and the report print it).
pub fn left_out_line<S: AsRef<str>>(names: &[S]) -> Option<String> {
    if names.is_empty() {
        return None;
    }
    let names: Vec<&str> = names.iter().map(AsRef::as_ref).collect();
    Some(format!(
        "left out of both drives: the {} phases (the calibrated model's error on the baseline \
         drive is made there; the car re-synchronised where each ends)",
        names.join(" and ")
    ))
}

/// One candidate compared between the drives.
#[derive(Debug, Clone, Serialize)]
pub struct CandidateChange {
    pub cause: String,
    /// Share of the held-out error it removes on the baseline drive and on the later one.
    pub gain_baseline: f64,
    pub gain_after: f64,
    /// Share of the later drive's held-out error its values fitted on the baseline drive
    /// remove there (nothing refitted).
    pub gain_transferred: f64,
    /// `gain_after - max(gain_transferred, 0)`: what refitting it on the later drive adds
    /// to the better of the file's and the baseline's values.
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

/// An estimate as its value and standard error, on the reciprocal scale if `reciprocal`
/// (to first order: 1/v with the standard error over v squared).
fn on_its_scale(p: &ParamEstimate, reciprocal: bool) -> (f64, f64) {
    if reciprocal {
        (1.0 / p.value, std_error(p) / (p.value * p.value))
    } else {
        (p.value, std_error(p))
    }
}

/// The largest move of `after`'s values from `before`'s, in pooled standard errors; the
/// values named in `reciprocal` compared as their reciprocals
/// ([`Candidate::reciprocal_params`]).
fn shift_z(before: &[ParamEstimate], after: &[ParamEstimate], reciprocal: &[&str]) -> f64 {
    let mut z: f64 = 0.0;
    for a in after {
        let Some(b) = before.iter().find(|b| b.name == a.name) else {
            // A grid search that chose another key.
            return f64::INFINITY;
        };
        let inverse = reciprocal.contains(&a.name.as_str());
        let ((va, sa), (vb, sb)) = (on_its_scale(a, inverse), on_its_scale(b, inverse));
        let se = sa.hypot(sb);
        let moved = (va - vb).abs();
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

/// The vehicle-file keys the candidate `name` of `baseline` compares as reciprocals (a
/// stiffness as a compliance).
fn reciprocal_keys<'a>(baseline: &'a Baseline, name: &str) -> Vec<&'a str> {
    baseline
        .candidates
        .iter()
        .find(|c| c.name == name)
        .map(|c| {
            c.reciprocal_params
                .iter()
                .filter_map(|&i| c.params.get(i))
                .map(|p| key_of(p))
                .collect()
        })
        .unwrap_or_default()
}

/// The weighted SSE on the later drive `recorded` of the calibrated file with each
/// baseline fit's values set (nothing refitted), by candidate name: what the baseline's
/// values of a term already explain of the later drive.
fn transferred_sse(
    baseline: &Baseline,
    recorded: &Recording,
    sources: Sources,
) -> Result<Vec<(String, f64)>, EstimationError> {
    let all: Vec<usize> = (0..FOLDS).collect();
    on_two_workers(baseline.fits.len(), |i| {
        let fit = &baseline.fits[i];
        // On the calibrated file with the values as parameters, as the candidates are
        // fitted (the same converter-clutch plan).
        let specs = fit
            .parameters
            .iter()
            .map(|p| ParamSpec::parse(&p.name, &baseline.table))
            .collect::<Result<Vec<_>, _>>()?;
        let values: Vec<f64> = fit.parameters.iter().map(|p| p.value).collect();
        let p = Problem::new(recorded, baseline.table.clone(), specs, sources);
        Ok((
            fit.cause.clone(),
            sse(&p.residuals(&p.simulate(&values)?, &all)),
        ))
    })
    .into_iter()
    .collect()
}

/// Every candidate of `scored` (fitted on the later drive `recorded`, whose calibrated file
/// leaves the held-out SSE `sse0`) against its fit on the baseline drive, in `scored`'s
/// order.
pub(super) fn compare(
    baseline: &Baseline,
    recorded: &Recording,
    sources: Sources,
    scored: &[Scored],
    sse0: f64,
) -> Result<Vec<CandidateChange>, EstimationError> {
    let transferred = transferred_sse(baseline, recorded, sources)?;
    Ok(scored
        .iter()
        .filter_map(|s| {
            let b = baseline.fits.iter().find(|f| f.cause == s.name)?;
            let after = params_of(s);
            let gain_after = 1.0 - s.cv_sse / sse0;
            let gain_transferred = transferred
                .iter()
                .find(|(name, _)| *name == s.name)
                .map_or(0.0, |(_, t)| 1.0 - t / sse0);
            // Beyond the better of the file's values and the baseline's: what the term
            // explains on both drives (the shared gap) the baseline's values explain too.
            let excess = gain_after - gain_transferred.max(0.0);
            let z = shift_z(&b.parameters, &after, &reciprocal_keys(baseline, &s.name));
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
                gain_transferred,
                after,
            })
        })
        .collect())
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
        let z = shift_z(&[est("m", 10.0, 1.96)], &[est("m", 14.0, 1.96)], &[]);
        assert!((z - 4.0 / 2f64.sqrt()).abs() < 1e-12, "{z}");
        // A grid value (no interval) that moved, or another key: infinite; unmoved: zero.
        assert_eq!(
            shift_z(&[est("f", 0.1, 0.0)], &[est("f", 0.2, 0.0)], &[]),
            f64::INFINITY
        );
        assert_eq!(
            shift_z(&[est("f", 0.1, 0.0)], &[est("f", 0.1, 0.0)], &[]),
            0.0
        );
        assert_eq!(
            shift_z(&[est("f", 0.1, 0.0)], &[est("g", 0.1, 0.0)], &[]),
            f64::INFINITY
        );
    }

    #[test]
    fn a_stiffness_is_compared_as_a_compliance() {
        // A stiff spring the first drive bounds only from below (31.6k +- 18k: the
        // interval reaches past zero), a soft one the second pins (6k +- 250). In
        // stiffness the move is 1.4 pooled standard errors; in compliance the first is
        // 3.2e-5 +- 1.8e-5 and the second 1.65e-4 +- 6.8e-6, 6.9 apart.
        let k = "driveline.axle_stiffness_nm_per_rad";
        let (before, after) = (
            [est(k, 31_600.0, 1.96 * 18_000.0)],
            [est(k, 6_050.0, 1.96 * 250.0)],
        );
        let linear = shift_z(&before, &after, &[]);
        assert!((linear - 1.42).abs() < 0.01, "{linear}");
        let compliance = shift_z(&before, &after, &[k]);
        assert!((compliance - 6.93).abs() < 0.02, "{compliance}");
    }
}
