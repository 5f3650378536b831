//! What every shift of a run measured, whether a check asks for it or not: the figures a
//! calibrator compares release to release (shift speed and pedal, shift time, phase
//! durations, flare, tie-up, ratio reversal, output-torque dip and swell, peak jerk). They
//! go into the results store ([`crate::results`]) and are what `compare` holds against
//! tolerance bands. Instants are the plant's ([`super::shifts`]); values in the trace's
//! user units, named with their unit.

use serde::{Deserialize, Serialize};

use crate::case::model::Phase;
use crate::checks::phases::plant_phases;
use crate::checks::quality::{flare_of, span, tie_up_of};
use crate::checks::shift_name;
use crate::checks::shifts::ShiftEvent;
use crate::signals::*;
use crate::trace::Trace;

/// How long before the command and after the end the steady output torque is averaged, s.
const STEADY_S: f64 = 0.1;

/// Below this output speed the speed ratio is not read (as the trace's `speed_ratio`), rpm.
const MIN_TOSS_RPM: f64 = 50.0;

/// One shift's figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShiftMetrics {
    /// `1->2`, `N->D`-style name, as in check messages.
    pub shift: String,
    pub from: i8,
    pub to: i8,
    /// Which of the case's shifts of this type it is (1 for the first).
    pub occurrence: u32,
    pub command_s: f64,
    pub vehicle_speed_kph_at_command: f64,
    pub throttle_pct_at_command: f64,
    pub toss_rpm_at_command: f64,
    /// Command to synchronous ratio.
    pub shift_time_s: Option<f64>,
    pub fill_phase_s: Option<f64>,
    pub torque_phase_s: Option<f64>,
    pub inertia_phase_s: Option<f64>,
    pub flare_rpm: f64,
    pub tie_up_nm: f64,
    /// How far the ratio went back toward the old one in the inertia phase, as a share of
    /// the ratio step (0 for a monotone progress).
    pub ratio_reversal_pct: Option<f64>,
    /// Output torque averaged over 0.1 s before the command and after the end.
    pub output_torque_before_nm: f64,
    pub output_torque_after_nm: f64,
    /// How far the output torque fell below the lower of the two steady levels, and rose
    /// above the higher, during the shift.
    pub output_torque_dip_nm: f64,
    pub output_torque_swell_nm: f64,
    pub peak_jerk_mps3: f64,
    pub peak_accel_mps2: f64,
}

/// The figures of every shift in `shifts` (found in `trace`).
pub fn shift_metrics(shifts: &[ShiftEvent], trace: &Trace) -> Vec<ShiftMetrics> {
    let mut seen: Vec<(i8, i8)> = Vec::new();
    shifts
        .iter()
        .map(|ev| {
            seen.push((ev.from, ev.to));
            let occurrence = seen.iter().filter(|&&k| k == (ev.from, ev.to)).count() as u32;
            one(ev, occurrence, trace)
        })
        .collect()
}

fn one(ev: &ShiftEvent, occurrence: u32, trace: &Trace) -> ShiftMetrics {
    let t = trace.time();
    let at = |id: SignalId| trace.column(id)[ev.cmd];
    let dt = |a: usize, b: usize| t[b] - t[a];
    let phases = plant_phases(ev).ok();
    let phase_s = |p: Phase| {
        phases
            .as_ref()
            .and_then(|spans| spans.iter().find(|s| s.phase == p))
            .map(|s| dt(s.start, s.end))
    };
    let rows = span(ev);
    let torque = trace.column(OUTPUT_TORQUE_NM);
    let steady = (STEADY_S / trace.step_s).round().max(1.0) as usize;
    let mean = |r: std::ops::Range<usize>| {
        let r = r.start.min(trace.len())..r.end.min(trace.len());
        if r.is_empty() {
            torque[ev.cmd]
        } else {
            torque[r.clone()].iter().sum::<f64>() / r.len() as f64
        }
    };
    let before = mean(ev.cmd.saturating_sub(steady)..ev.cmd);
    let after_start = ev.plant.end.unwrap_or(ev.window_end.saturating_sub(steady));
    let after = mean(after_start..(after_start + steady).min(ev.window_end));
    let (lo, hi) = rows
        .clone()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), i| {
            (lo.min(torque[i]), hi.max(torque[i]))
        });
    let peak = |id: SignalId| {
        let col = trace.column(id);
        rows.clone().map(|i| col[i].abs()).fold(0.0, f64::max)
    };
    ShiftMetrics {
        shift: shift_name(ev.from, ev.to),
        from: ev.from,
        to: ev.to,
        occurrence,
        command_s: t[ev.cmd],
        vehicle_speed_kph_at_command: at(VEHICLE_SPEED_KPH),
        throttle_pct_at_command: at(THROTTLE_PCT),
        toss_rpm_at_command: at(TOSS_RPM),
        shift_time_s: ev.plant.sync.map(|s| dt(ev.cmd, s)),
        fill_phase_s: phase_s(Phase::Fill),
        torque_phase_s: phase_s(Phase::Torque),
        inertia_phase_s: phase_s(Phase::Inertia),
        flare_rpm: flare_of(ev, trace).0,
        tie_up_nm: tie_up_of(ev, trace).0,
        ratio_reversal_pct: ratio_reversal_pct(ev, trace),
        output_torque_before_nm: before,
        output_torque_after_nm: after,
        output_torque_dip_nm: if lo.is_finite() {
            (before.min(after) - lo).max(0.0)
        } else {
            0.0
        },
        output_torque_swell_nm: if hi.is_finite() {
            (hi - before.max(after)).max(0.0)
        } else {
            0.0
        },
        peak_jerk_mps3: peak(JERK_MPS3),
        peak_accel_mps2: peak(ACCEL_MPS2),
    }
}

/// The largest step back of the ratio's progress from the old ratio to the new one between
/// the inertia start and sync, % of the step; `None` without both instants.
fn ratio_reversal_pct(ev: &ShiftEvent, trace: &Trace) -> Option<f64> {
    let (start, sync) = (ev.plant.inertia_start?, ev.plant.sync?);
    let step = ev.r_new - ev.r_old;
    if step.abs() < 1e-9 {
        return None;
    }
    let (tiss, toss) = (trace.column(TISS_RPM), trace.column(TOSS_RPM));
    let mut best = f64::NEG_INFINITY;
    let mut reversal = 0.0_f64;
    for i in start..=sync.min(trace.len().saturating_sub(1)) {
        if toss[i].abs() < MIN_TOSS_RPM {
            continue;
        }
        let progress = (tiss[i] / toss[i] - ev.r_old) / step;
        best = best.max(progress);
        reversal = reversal.max(best - progress);
    }
    Some(100.0 * reversal)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::checks::shifts::{PlantInstants, TcmInstants};
    use crate::signals::SIGNAL_COUNT;

    /// A 1->2 (ratios 3 and 2) at 1 s in a 3 s trace at 10 ms, its ratio following
    /// `ratio(t)`, output torque `torque(t)`.
    fn trace_of(ratio: impl Fn(f64) -> f64, torque: impl Fn(f64) -> f64) -> (Trace, ShiftEvent) {
        let dt = 0.01;
        let mut trace = Trace::with_capacity(dt, 300);
        for k in 0..300 {
            let t = k as f64 * dt;
            let mut row = [0.0; SIGNAL_COUNT];
            row[TIME_S] = t;
            row[TOSS_RPM] = 1000.0;
            row[TISS_RPM] = 1000.0 * ratio(t);
            row[OUTPUT_TORQUE_NM] = torque(t);
            row[VEHICLE_SPEED_KPH] = 30.0;
            row[THROTTLE_PCT] = 25.0;
            trace.push(&row);
        }
        let ev = ShiftEvent {
            from: 1,
            to: 2,
            cmd: 100,
            window_end: 300,
            plant: PlantInstants {
                torque_onset: Some(120),
                offgoing_release: Some(130),
                inertia_start: Some(140),
                sync: Some(180),
                end: Some(200),
                ..PlantInstants::default()
            },
            tcm: TcmInstants::default(),
            r_old: 3.0,
            r_new: 2.0,
        };
        (trace, ev)
    }

    fn ramp(t: f64) -> f64 {
        (3.0 - (t - 1.4) / 0.4).clamp(2.0, 3.0)
    }

    #[test]
    fn a_clean_shift_has_its_phases_no_reversal_and_no_torque_excursion() {
        let (trace, ev) = trace_of(ramp, |_| 400.0);
        let m = &shift_metrics(&[ev], &trace)[0];
        assert_eq!(m.shift, "1->2");
        assert!((m.shift_time_s.unwrap() - 0.8).abs() < 1e-9);
        assert!((m.torque_phase_s.unwrap() - 0.2).abs() < 1e-9);
        assert!((m.inertia_phase_s.unwrap() - 0.4).abs() < 1e-9);
        assert!(m.ratio_reversal_pct.unwrap() < 1e-9);
        assert_eq!(m.output_torque_dip_nm, 0.0);
        assert_eq!(m.output_torque_swell_nm, 0.0);
        assert_eq!(m.vehicle_speed_kph_at_command, 30.0);
    }

    #[test]
    fn a_ratio_that_moves_back_and_a_torque_swell_are_measured() {
        // The ratio goes 22.5 % of the way, falls back to 12.5 %, then finishes.
        let back = |t: f64| {
            if (1.495..1.6).contains(&t) {
                3.0 - 0.125
            } else {
                ramp(t)
            }
        };
        let swell = |t: f64| {
            if (1.45..1.55).contains(&t) {
                650.0
            } else {
                400.0
            }
        };
        let (trace, ev) = trace_of(back, swell);
        let m = &shift_metrics(&[ev], &trace)[0];
        let r = m.ratio_reversal_pct.unwrap();
        assert!((r - 10.0).abs() < 1e-6, "reversal {r} %");
        assert!((m.output_torque_swell_nm - 250.0).abs() < 1e-9);
        assert_eq!(m.output_torque_dip_nm, 0.0);
    }
}
