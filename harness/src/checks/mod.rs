//! Checks: each case's named pass/fail criteria evaluated on the recorded trace. Shift checks
//! use phase instants derived from the plant (not from what the TCM claims); every check
//! reports what it measured against its limit.

pub mod calibration_checks;
pub mod phases;
pub mod quality;
pub mod shift_checks;
pub mod shift_metrics;
pub mod shifts;
pub mod state_checks;
#[cfg(test)]
mod tests;

use crate::case::model::{CheckKind, CheckSpec, Window};
use crate::result::{CheckResult, Quantity};
use crate::trace::Trace;

/// What the checks need to know about the transmission.
#[derive(Debug, Clone, Copy)]
pub struct Gearbox {
    pub ratios: [f64; 6],
    pub reverse_ratio: f64,
}

/// Evaluates every check of a case on its trace.
pub fn evaluate(checks: &[CheckSpec], trace: &Trace, gb: &Gearbox) -> Vec<CheckResult> {
    judge(checks, trace, gb).0
}

/// Every check of a case evaluated on its trace, and what each shift in it measured.
pub fn judge(
    checks: &[CheckSpec],
    trace: &Trace,
    gb: &Gearbox,
) -> (Vec<CheckResult>, Vec<shift_metrics::ShiftMetrics>) {
    let shifts = shifts::find_shifts(trace, &gb.ratios, gb.reverse_ratio);
    let metrics = shift_metrics::shift_metrics(&shifts, trace);
    let results = evaluate_on(checks, &shifts, &metrics, trace, gb);
    (results, metrics)
}

fn evaluate_on(
    checks: &[CheckSpec],
    shifts: &[shifts::ShiftEvent],
    metrics: &[shift_metrics::ShiftMetrics],
    trace: &Trace,
    gb: &Gearbox,
) -> Vec<CheckResult> {
    checks
        .iter()
        .map(|c| {
            let (kind, outcome) = match &c.kind {
                CheckKind::ShiftOccurs { shift, window } => (
                    "shift_occurs",
                    shift_checks::occurs(shifts, trace, shift, window),
                ),
                CheckKind::ShiftTime { shift, max_s } => (
                    "shift_time",
                    shift_checks::shift_time(shifts, trace, shift, *max_s),
                ),
                CheckKind::Phases {
                    shift,
                    order,
                    windows,
                } => (
                    "phases",
                    shift_checks::phases(shifts, trace, shift, order, windows),
                ),
                CheckKind::PhaseAgreement { shift, tolerance_s } => (
                    "phase_agreement",
                    shift_checks::agreement(shifts, trace, shift, *tolerance_s),
                ),
                CheckKind::SpeedRatio {
                    window,
                    tolerance_frac,
                    min_toss_rad_s,
                } => (
                    "speed_ratio",
                    state_checks::speed_ratio(
                        trace,
                        gb,
                        window.as_ref(),
                        *tolerance_frac,
                        *min_toss_rad_s,
                    ),
                ),
                CheckKind::Flare { shift, max_rad_s } => (
                    "flare",
                    quality::flare(shifts, trace, shift.as_ref(), *max_rad_s),
                ),
                CheckKind::TieUp { shift, max_nm } => (
                    "tie_up",
                    quality::tie_up(shifts, trace, shift.as_ref(), *max_nm),
                ),
                CheckKind::PeakJerk { window, max_mps3 } => (
                    "peak_jerk",
                    quality::peak_jerk(trace, window.as_ref(), *max_mps3),
                ),
                CheckKind::PeakAccel { window, max_mps2 } => (
                    "peak_accel",
                    quality::peak_accel(trace, window.as_ref(), *max_mps2),
                ),
                CheckKind::ShiftSpeed {
                    shift,
                    min_mps,
                    max_mps,
                } => (
                    "shift_speed",
                    calibration_checks::shift_speed(metrics, shift, *min_mps, *max_mps),
                ),
                CheckKind::RatioProgress {
                    shift,
                    max_reversal_frac,
                } => (
                    "ratio_progress",
                    calibration_checks::ratio_progress(metrics, shift.as_ref(), *max_reversal_frac),
                ),
                CheckKind::TorqueExcursion {
                    shift,
                    max_swell_frac,
                    max_dip_frac,
                } => (
                    "torque_excursion",
                    calibration_checks::torque_excursion(
                        metrics,
                        shift.as_ref(),
                        *max_swell_frac,
                        *max_dip_frac,
                    ),
                ),
                CheckKind::FinalGear { gear } => {
                    ("final_gear", state_checks::final_gear(trace, *gear))
                }
                CheckKind::Dtc { code, set, window } => (
                    "dtc",
                    state_checks::dtc(trace, *code, *set, window.as_ref()),
                ),
                CheckKind::Bounds {
                    signal,
                    min,
                    max,
                    mode,
                    window,
                } => (
                    "signal",
                    state_checks::bounds(trace, *signal, *min, *max, *mode, window.as_ref()),
                ),
            };
            CheckResult {
                name: c.name.clone(),
                kind,
                passed: outcome.passed,
                measured: outcome.measured,
                limit: outcome.limit,
                detail: outcome.detail,
                value: outcome.value,
            }
        })
        .collect()
}

/// What one check found.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    pub passed: bool,
    pub measured: String,
    pub limit: String,
    pub detail: String,
    pub value: Option<Quantity>,
}

impl Outcome {
    pub fn new(passed: bool, measured: String, limit: String, detail: impl Into<String>) -> Self {
        Outcome {
            passed,
            measured,
            limit,
            detail: detail.into(),
            value: None,
        }
    }

    /// The outcome with the unrounded number behind its `measured` text.
    pub fn with_value(mut self, value: f64, unit: &'static str) -> Self {
        self.value = Some(Quantity { value, unit });
        self
    }

    pub fn missing(limit: String, detail: impl Into<String>) -> Self {
        Outcome {
            passed: false,
            measured: "not found".into(),
            limit,
            detail: detail.into(),
            value: None,
        }
    }
}

/// Row range of a window (whole trace when None).
pub fn rows(trace: &Trace, window: Option<&Window>) -> std::ops::Range<usize> {
    match window {
        Some(w) => trace.index_at(w.start_s)..trace.index_at(w.end_s + trace.step_s * 0.5),
        None => 0..trace.len(),
    }
}

/// Gear as written in messages.
pub fn gear_name(g: i8) -> String {
    match g {
        0 => "N".into(),
        -1 => "R".into(),
        g => g.to_string(),
    }
}

/// `from->to` as written in messages.
pub fn shift_name(from: i8, to: i8) -> String {
    format!("{}->{}", gear_name(from), gear_name(to))
}
