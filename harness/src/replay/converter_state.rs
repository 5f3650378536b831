//! The converter clutch as a recording shows it: applied where the engine and the turbine
//! turn together, open where they slip. Play-back follows it (a car's lock-up schedule is the
//! car's, not the reference TCM's), and diagnose compares it with the schedule.
//!
//! Applied: slip below [`LOCK_SLIP_RPM`] for [`LOCK_HOLD_S`] with the turbine above
//! [`MIN_TURBINE_RPM`]; open again when the slip stays above [`OPEN_SLIP_RPM`] for
//! [`OPEN_HOLD_S`] (an applied clutch may slip briefly in a shift), or the turbine stops.
//! Both changes are dated back to when the slip first crossed.
//!
//! Slip alone does not say whether the clutch is commanded: an applied clutch slips while it
//! limits torque in a shift. So play-back does not replace the schedule by the recording;
//! it runs the schedule once and overrides it only where the two disagree for longer than
//! [`MIN_DISAGREEMENT_S`] ([`plan`]): applied where the recording locks and the schedule
//! does not (from the clutch's ramp time before), open where the schedule locks and the
//! recording does not. Where the recording is open away from its lock-ups (more than the
//! ramp and the shortest disagreement before or after one), the plan asks for open whatever that one
//! run did: a model with other values (a calibrated file, a candidate's fit) may lock where
//! the plan's run did not. A car without lock-up, or with another schedule, is followed; a
//! recording of the reference TCM's own schedule changes nothing (asking for open where the
//! schedule is open is what it does).

use plant::units::rad_s_to_rpm;

use crate::measured::Recording;

/// Slip below which the clutch counts as applied, rpm (sensor noise is a few rpm).
pub const LOCK_SLIP_RPM: f64 = 20.0;
/// Slip above which it is open again, rpm.
pub const OPEN_SLIP_RPM: f64 = 30.0;
/// How long the slip must stay low to count as a lock-up, s.
pub const LOCK_HOLD_S: f64 = 0.5;
/// How long it must stay high to count as open again, s.
pub const OPEN_HOLD_S: f64 = 0.5;
/// Below this turbine speed engine and turbine together mean nothing (standstill), rpm.
pub const MIN_TURBINE_RPM: f64 = 500.0;

/// Share of the turning samples that must sit at one engine/turbine ratio for it to be taken
/// as the lock-up ratio.
const MODE_SHARE: f64 = 0.15;
/// Width of a ratio bin, relative.
const RATIO_BIN: f64 = 0.005;

/// How widely the engine speed must range at the peak ratio (relative to its mean): a lock-up
/// holds one ratio over the whole speed range, an open converter at a steady operating point
/// only over a narrow one.
const MODE_SPAN: f64 = 0.3;

/// The engine/turbine speed ratio of a locked converter as the recording reads it: 1, unless
/// a turbine sensor that reads off by a constant factor (another tone wheel) puts a sharp
/// peak of the ratio elsewhere, held over a wide range of engine speeds. Open-converter
/// driving spreads the ratio or holds it only near one operating point; lock-up stacks it.
pub fn lock_ratio(engine_rad_s: &[f64], turbine_rad_s: &[f64]) -> f64 {
    // Per ratio bin: samples, lowest and highest engine speed, sum of engine speeds.
    let mut bins = std::collections::BTreeMap::<i64, (usize, f64, f64, f64)>::new();
    let mut turning = 0usize;
    for (&e, &t) in engine_rad_s.iter().zip(turbine_rad_s) {
        if rad_s_to_rpm(t) > 1000.0 && e > 0.0 {
            turning += 1;
            let r = e / t;
            if (0.7..1.4).contains(&r) {
                let b = bins.entry((r.ln() / RATIO_BIN).round() as i64).or_insert((
                    0,
                    f64::INFINITY,
                    f64::NEG_INFINITY,
                    0.0,
                ));
                b.0 += 1;
                b.1 = b.1.min(e);
                b.2 = b.2.max(e);
                b.3 += e;
            }
        }
    }
    let peak = bins.iter().max_by_key(|(_, b)| b.0);
    match peak {
        Some((&b, &(n, lo, hi, sum)))
            if turning > 0
                && n as f64 >= MODE_SHARE * turning as f64
                && (hi - lo) / (sum / n as f64) >= MODE_SPAN =>
        {
            let r = (b as f64 * RATIO_BIN).exp();
            if (r - 1.0).abs() <= RATIO_BIN {
                1.0
            } else {
                r
            }
        }
        _ => 1.0,
    }
}

/// Per sample: whether the recording shows the converter clutch applied (engine and
/// turbine at the lock-up ratio, see [`lock_ratio`]).
pub fn recorded_lock(rec: &Recording) -> Vec<bool> {
    let r = lock_ratio(&rec.engine_rad_s, &rec.tiss_rad_s);
    if r == 1.0 {
        return lock_mask(&rec.time_s, &rec.engine_rad_s, &rec.tiss_rad_s);
    }
    let turbine: Vec<f64> = rec.tiss_rad_s.iter().map(|t| t * r).collect();
    lock_mask(&rec.time_s, &rec.engine_rad_s, &turbine)
}

/// Lock-up where `engine` and `turbine` (rad/s) turn together at the times `time_s`.
pub fn lock_mask(time_s: &[f64], engine_rad_s: &[f64], turbine_rad_s: &[f64]) -> Vec<bool> {
    let n = time_s
        .len()
        .min(engine_rad_s.len())
        .min(turbine_rad_s.len());
    let mut out = vec![false; n];
    let mut locked = false;
    let mut low_since: Option<f64> = None;
    let mut high_since: Option<f64> = None;
    for k in 0..n {
        let slip = rad_s_to_rpm(engine_rad_s[k] - turbine_rad_s[k]).abs();
        let turning = rad_s_to_rpm(turbine_rad_s[k]) > MIN_TURBINE_RPM;
        if locked {
            if !turning {
                locked = false;
                low_since = None;
            } else if slip > OPEN_SLIP_RPM {
                let since = *high_since.get_or_insert(time_s[k]);
                if time_s[k] - since >= OPEN_HOLD_S {
                    locked = false;
                    low_since = None;
                    high_since = None;
                    let first = time_s.partition_point(|&t| t < since);
                    out[first..k].iter_mut().for_each(|v| *v = false);
                }
            } else {
                high_since = None;
            }
        } else if slip < LOCK_SLIP_RPM && turning {
            let since = *low_since.get_or_insert(time_s[k]);
            if time_s[k] - since >= LOCK_HOLD_S {
                locked = true;
                // The lock began when the slip first fell low.
                let first = time_s.partition_point(|&t| t < since);
                out[first..k].iter_mut().for_each(|v| *v = true);
            }
        } else {
            low_since = None;
        }
        out[k] = locked;
    }
    out
}

/// How long the schedule's clutch must hold the turbine tighter than the car's converter
/// before it counts as applied against the recording, s: over its ramp a lock-up is on its
/// way, and the recording dates its own from its low slip.
pub const HELD_SLIPPING_S: f64 = 1.0;

/// The schedule's converter clutch per sample, from one run of it: applied where the run's
/// engine and turbine turn together (`locked`), and also where its clutch has carried torque
/// while the car's converter slipped more (`engaged`) for longer than [`HELD_SLIPPING_S`]. A
/// clutch the schedule holds slipping passes torque the slip alone would hide; one that
/// slips as the car's does (a controlled slip the car has too) is no disagreement.
pub fn scheduled_lock(locked: &[bool], engaged: &[bool], step_s: f64) -> Vec<bool> {
    let ramp = (HELD_SLIPPING_S / step_s).round() as usize;
    let mut since = 0usize;
    locked
        .iter()
        .zip(engaged)
        .map(|(&l, &e)| {
            since = if e { since + 1 } else { 0 };
            l || since > ramp
        })
        .collect()
}

/// Disagreements between recording and schedule shorter than this are left to the
/// schedule, s.
pub const MIN_DISAGREEMENT_S: f64 = 0.5;

/// The converter-clutch request per sample: `None` where the schedule agrees with the
/// recording (`recorded` and `scheduled` lock masks on the step `step_s`), else the
/// recording's state; a requested lock-up starts `lead_s` before the recorded one.
pub fn plan(recorded: &[bool], scheduled: &[bool], step_s: f64, lead_s: f64) -> Vec<Option<bool>> {
    let n = recorded.len().min(scheduled.len());
    let min_len = (MIN_DISAGREEMENT_S / step_s).round() as usize;
    let lead = (lead_s / step_s).round() as usize;
    let mut out = vec![None; n];
    let mut k = 0;
    while k < n {
        if recorded[k] == scheduled[k] {
            k += 1;
            continue;
        }
        let start = k;
        while k < n && recorded[k] != scheduled[k] && recorded[k] == recorded[start] {
            k += 1;
        }
        if k - start >= min_len {
            // The clutch ramps for `lead` before it locks: a lock-up the recording has and the
            // schedule has not is requested that much earlier, and so is the opening where the
            // schedule ramps one on that the car does not (over samples where both are open).
            let mut from = start;
            while from > 0
                && start - from < lead
                && !recorded[from - 1]
                && !scheduled[from - 1]
                && out[from - 1].is_none()
            {
                from -= 1;
            }
            out[from..k]
                .iter_mut()
                .for_each(|v| *v = Some(recorded[start]));
        }
    }
    // Where the recording is open away from its lock-ups, open whatever the schedule did in
    // the run the plan was made from: a model with other values (a calibrated file, a
    // candidate's fit) locks where that run did not, and the car did not lock there either.
    // Near a recorded lock-up the schedule keeps its own timing: before one, over the
    // clutch's ramp and the shortest disagreement; after one, as long again (an applied
    // clutch slips through a shift, and the recording reads that as open).
    let guard = lead + min_len;
    let mut next_lock = vec![usize::MAX; n];
    let mut next = usize::MAX;
    for k in (0..n).rev() {
        if recorded[k] && (k == 0 || !recorded[k - 1]) {
            next = k;
        }
        next_lock[k] = next;
    }
    let mut last_end: Option<usize> = None;
    for k in 0..n {
        if k > 0 && recorded[k - 1] && !recorded[k] {
            last_end = Some(k);
        }
        let after_lock = last_end.is_some_and(|e| k - e <= guard);
        let before_lock = next_lock[k].saturating_sub(k) <= guard;
        if !recorded[k] && out[k].is_none() && !after_lock && !before_lock {
            out[k] = Some(false);
        }
    }
    out
}

/// Seconds during which two masks on the same time base disagree.
pub fn disagreement_s(a: &[bool], b: &[bool], step_s: f64) -> f64 {
    a.iter().zip(b).filter(|(x, y)| x != y).count() as f64 * step_s
}

#[cfg(test)]
mod tests {
    use super::*;
    use plant::units::rpm_to_rad_s;

    #[test]
    fn a_lock_up_is_found_from_its_first_low_slip_and_ends_when_it_slips() {
        let dt = 0.01;
        let time: Vec<f64> = (0..1000).map(|k| k as f64 * dt).collect();
        let turbine: Vec<f64> = time.iter().map(|_| rpm_to_rad_s(1500.0)).collect();
        // Slipping 200 rpm, then 5 rpm (noise) from 3 s, then 150 rpm from 7 s (and a 0.2 s
        // slip of 100 rpm at 5 s that an applied clutch rides through).
        let engine: Vec<f64> = time
            .iter()
            .map(|&t| {
                let slip = if (5.0..5.2).contains(&t) {
                    100.0
                } else if (3.0..7.0).contains(&t) {
                    5.0
                } else {
                    200.0
                };
                rpm_to_rad_s(1500.0 + slip)
            })
            .collect();
        let m = lock_mask(&time, &engine, &turbine);
        assert!(!m[299] && m[300] && m[699] && !m[700], "{:?}", &m[295..305]);
    }

    #[test]
    fn the_plan_overrides_the_schedule_only_where_it_disagrees_for_long() {
        let dt = 0.01;
        // Recorded: locked 3-7 s. Schedule: locked 3.2-9 s and 10-12 s.
        let at = |a: f64, b: f64| -> Vec<bool> {
            (0..1500)
                .map(|k| (a..b).contains(&(k as f64 * dt)))
                .collect()
        };
        let recorded = at(3.0, 7.0);
        let scheduled: Vec<bool> = at(3.2, 9.0)
            .iter()
            .zip(at(10.0, 12.0))
            .map(|(a, b)| *a || b)
            .collect();
        let p = plan(&recorded, &scheduled, dt, 0.8);
        // 3.0-3.2 s disagrees for 0.2 s only: the schedule's.
        assert_eq!(p[250], None);
        // 7-9 s and 10-12 s: the schedule locks, the recording does not (the second from the
        // schedule's ramp before; the first follows a recorded lock-up, nothing to lead).
        assert_eq!(p[750], Some(false));
        assert_eq!(p[699], None);
        assert_eq!(p[1100], Some(false));
        assert_eq!(p[1000 - 80], Some(false));
        // Open in the recording away from its lock-ups: open, whatever this schedule run did
        // (a model with other values may lock there).
        assert_eq!(p[919], Some(false));
        assert_eq!(p[100], Some(false));
        assert_eq!(p[1400], Some(false));
        assert_eq!(disagreement_s(&recorded, &scheduled, dt), 0.2 + 2.0 + 2.0);
        // A lock-up only the recording has is requested from the lead before.
        let p = plan(&scheduled, &recorded, dt, 0.8);
        assert_eq!(p[1000 - 80], Some(true));
        // Before it, over the ramp and the shortest disagreement: the schedule's timing.
        assert_eq!(p[1000 - 81], None);
        assert_eq!(p[1000 - 100], None);
        assert_eq!(p[320 - 130], None);
        assert_eq!(p[320 - 131], Some(false));
        // After one, over the ramp and the shortest disagreement again (an applied clutch
        // slips through a shift), the schedule's: the lock-up of 10-12 s ends at 1200.
        assert_eq!(p[1200 + 130], None);
        assert_eq!(p[1200 + 131], Some(false));
    }

    #[test]
    fn a_turbine_sensor_that_reads_off_moves_the_lock_up_ratio_and_spread_does_not() {
        // Locked half the time over 1500-3000 rpm, the sensor reading 10 % high.
        let engine: Vec<f64> = (0..2000)
            .map(|k| rpm_to_rad_s(1500.0 + k as f64 * 0.75))
            .collect();
        let turbine: Vec<f64> = engine
            .iter()
            .enumerate()
            .map(|(k, e)| {
                if k % 2 == 0 {
                    e * 1.1
                } else {
                    e * (1.05 + 0.0001 * k as f64)
                }
            })
            .collect();
        assert!((lock_ratio(&engine, &turbine) - 1.0 / 1.1).abs() < 0.005);
        // An open converter only: the ratio spreads, no lock-up ratio.
        let open: Vec<f64> = engine
            .iter()
            .enumerate()
            .map(|(k, e)| e * (0.8 + 0.0001 * k as f64))
            .collect();
        assert_eq!(lock_ratio(&engine, &open), 1.0);
        // An open converter at one steady operating point: one ratio, one engine speed.
        let steady: Vec<f64> = vec![rpm_to_rad_s(1600.0); 2000];
        let turbine: Vec<f64> = steady.iter().map(|e| e * 1.07).collect();
        assert_eq!(lock_ratio(&steady, &turbine), 1.0);
    }

    #[test]
    fn a_brief_low_slip_or_standstill_is_no_lock_up() {
        let dt = 0.01;
        let time: Vec<f64> = (0..300).map(|k| k as f64 * dt).collect();
        let engine: Vec<f64> = time.iter().map(|_| rpm_to_rad_s(700.0)).collect();
        // Standstill: engine at idle, turbine at idle too (no load) but below 500 rpm.
        let turbine: Vec<f64> = time.iter().map(|_| rpm_to_rad_s(300.0)).collect();
        assert!(lock_mask(&time, &engine, &engine).iter().any(|&v| v));
        assert!(!lock_mask(&time, &engine, &turbine).iter().any(|&v| v));
        // Engine and turbine together for 0.2 s only.
        let turbine: Vec<f64> = time
            .iter()
            .map(|&t| {
                rpm_to_rad_s(if (1.0..1.2).contains(&t) {
                    1500.0
                } else {
                    1300.0
                })
            })
            .collect();
        let engine: Vec<f64> = time.iter().map(|_| rpm_to_rad_s(1500.0)).collect();
        assert!(!lock_mask(&time, &engine, &turbine).iter().any(|&v| v));
    }
}
