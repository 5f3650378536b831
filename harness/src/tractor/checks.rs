//! The tractor's checks: each reads the trace (and the powertrain's design for the ratios)
//! and gives a [`CheckResult`] with what it measured, its limit and, on a failure, what
//! went wrong and when. A handover is where the TCU commands it (a shift clutch's current,
//! as the TCU puts it out before the break-out box, rising while the other is applied);
//! what the tractor did then comes from the plant's side of the trace (the synchronizers'
//! states, the speeds, the acceleration), so that a TCU's intent is judged by what its
//! tractor did.

use plant::dct::TractorParams;

use super::case::{Mode, TractorCase, TractorCheck, TractorCheckKind};
use super::design::TractorDesign;
use super::signals::{self as sig, TRACTOR_SIGNALS};
use super::trace::TractorTrace;
use crate::result::{CheckResult, Quantity};

/// Time a gear is held before its ratio counts as steady, s.
const SETTLE_S: f64 = 0.5;
/// Slowest axle at which a ratio is measured, rpm (about 0.3 km/h).
const MOVING_AXLE_RPM: f64 = 1.0;
/// Longest a shift's shock is looked for after its handover, s.
const SHOCK_WINDOW_S: f64 = 2.0;

/// Every check of `case` on `trace`.
pub fn evaluate(
    case: &TractorCase,
    trace: &TractorTrace,
    design: &TractorDesign,
) -> Vec<CheckResult> {
    case.checks
        .iter()
        .map(|c| evaluate_one(c, case, trace, design))
        .collect()
}

/// Makes the results of one check.
struct Judge<'a>(&'a TractorCheck);

impl Judge<'_> {
    fn result(
        &self,
        passed: bool,
        measured: String,
        limit: String,
        detail: String,
        value: Option<(f64, &'static str)>,
    ) -> CheckResult {
        CheckResult {
            name: self.0.name.clone(),
            kind: self.0.kind.name(),
            passed,
            measured,
            limit,
            detail,
            value: value.map(|(value, unit)| Quantity { value, unit }),
        }
    }

    /// The failure of a check about shifts in a trace without one.
    fn no_shift(&self, limit: String) -> CheckResult {
        self.result(
            false,
            "no shift".into(),
            limit,
            "no shift clutch took over from the other".into(),
            None,
        )
    }
}

fn evaluate_one(
    check: &TractorCheck,
    case: &TractorCase,
    trace: &TractorTrace,
    design: &TractorDesign,
) -> CheckResult {
    let judge = Judge(check);
    let r = |passed, measured, limit, detail, value| {
        judge.result(passed, measured, limit, detail, value)
    };
    match &check.kind {
        TractorCheckKind::RatioInGear { tolerance_pct } => {
            let (worst, at) = steady_errors(trace, design, |row, ratio| {
                let axle = trace.column(sig::AXLE_RPM)[row];
                (trace.column(sig::ENGINE_RPM)[row] / axle - ratio) / ratio
            });
            in_tolerance(&judge, worst, at, *tolerance_pct, "engine-to-axle ratio")
        }
        TractorCheckKind::VehicleSpeedInGear { tolerance_pct } => {
            let (worst, at) = vehicle_speed_errors(trace, design);
            in_tolerance(&judge, worst, at, *tolerance_pct, "mean vehicle speed")
        }
        TractorCheckKind::EngineRecovery { within_s, band_pct } => {
            engine_recovery(&judge, case, trace, *within_s, *band_pct)
        }
        TractorCheckKind::PreselectBeforeHandover => {
            let hs = handovers(trace);
            let bad: Vec<&Handover> = hs
                .iter()
                .filter(|h| !preselected(trace, design, h))
                .collect();
            let limit = "every handover".to_string();
            if hs.is_empty() {
                return judge.result(
                    false,
                    "no handover".into(),
                    limit,
                    "no shift clutch took over from the other".into(),
                    None,
                );
            }
            let detail = bad
                .first()
                .map(|h| {
                    format!(
                        "the {} clutch took over at {:.2} s without the target gear engaged \
                         on its shaft ({} of {} handovers)",
                        if h.clutch == 2 { "odd" } else { "even" },
                        trace.time()[h.row],
                        bad.len(),
                        hs.len()
                    )
                })
                .unwrap_or_default();
            r(
                bad.is_empty(),
                format!("{} of {} pre-selected", hs.len() - bad.len(), hs.len()),
                limit,
                detail,
                Some((bad.len() as f64, "handovers")),
            )
        }
        TractorCheckKind::ShiftTime { max_s } => shift_time(&judge, trace, *max_s),
        TractorCheckKind::SynchronizationTime { max_s } => {
            let syncs = synchronizations(trace);
            let limit = format!("<= {max_s:.3} s");
            let done: Vec<&Sync> = syncs.iter().filter(|s| s.engaged).collect();
            let aborted = syncs.iter().filter(|s| !s.engaged).count();
            let Some(longest) = done
                .iter()
                .max_by(|a, b| a.duration_s.total_cmp(&b.duration_s))
            else {
                return r(
                    false,
                    "no synchronization".into(),
                    limit,
                    if aborted > 0 {
                        format!("{aborted} synchronization(s) began and none completed")
                    } else {
                        "no synchronizer came into contact".into()
                    },
                    None,
                );
            };
            let passed = longest.duration_s <= *max_s && aborted == 0;
            let detail = if aborted > 0 {
                format!("{aborted} synchronization(s) did not complete")
            } else if !passed {
                format!(
                    "the {} synchronizer took {:.3} s from {:.2} s",
                    sleeve_name(longest.sleeve),
                    longest.duration_s,
                    longest.from_s
                )
            } else {
                String::new()
            };
            r(
                passed,
                format!(
                    "{:.3} s ({} synchronizations)",
                    longest.duration_s,
                    done.len()
                ),
                limit,
                detail,
                Some((longest.duration_s, "s")),
            )
        }
        TractorCheckKind::SleeveBlocked { expect, hold_s } => {
            let longest = synchronizations(trace)
                .into_iter()
                .max_by(|a, b| a.hold_s.total_cmp(&b.hold_s));
            let hold = longest.as_ref().map_or(0.0, |s| s.hold_s);
            let blocked = hold > *hold_s;
            let limit = if *expect {
                format!("a sleeve held > {hold_s:.2} s")
            } else {
                format!("no sleeve held > {hold_s:.2} s")
            };
            let detail = match (&longest, blocked == *expect) {
                (_, true) => String::new(),
                (Some(s), false) if blocked => format!(
                    "the {} sleeve was held at its blocker ring for {:.2} s from {:.2} s",
                    sleeve_name(s.sleeve),
                    s.hold_s,
                    s.from_s
                ),
                _ => "no sleeve was held at its blocker ring that long".into(),
            };
            r(
                blocked == *expect,
                format!("{hold:.3} s"),
                limit,
                detail,
                Some((hold, "s")),
            )
        }
        TractorCheckKind::PeakAccel { max_mps2, window_s } => {
            let (from, to) = rows(trace, *window_s);
            let accel = trace.column(sig::ACCEL_MPS2);
            let (peak, at) = (from..to)
                .map(|i| (accel[i].abs(), i))
                .fold((0.0, from), |m, x| if x.0 > m.0 { x } else { m });
            let passed = peak <= *max_mps2 && to > from;
            r(
                passed,
                format!("{peak:.2} m/s^2"),
                format!("<= {max_mps2:.2} m/s^2"),
                if passed {
                    String::new()
                } else if to <= from {
                    "the window holds no sample".into()
                } else {
                    format!("{peak:.2} m/s^2 at {:.2} s", trace.time()[at])
                },
                Some((peak, "m/s^2")),
            )
        }
        TractorCheckKind::ShiftShock {
            max_mps2,
            rising_with_gear,
        } => shift_shock(&judge, trace, *max_mps2, *rising_with_gear),
        TractorCheckKind::GearReached { gear } => {
            let g = *gear as f64;
            let at = trace.column(sig::GEAR).iter().position(|&x| x == g);
            let top = trace
                .column(sig::GEAR)
                .iter()
                .fold(0.0_f64, |m, &x| m.max(x));
            r(
                at.is_some(),
                match at {
                    Some(i) => format!("at {:.2} s", trace.time()[i]),
                    None => "not reached".into(),
                },
                format!("gear {gear}"),
                if at.is_some() {
                    String::new()
                } else {
                    format!("the TCU never reported gear {gear} (highest {top})")
                },
                at.map(|i| (trace.time()[i], "s")),
            )
        }
        TractorCheckKind::FinalGear { gear } => {
            let last = trace.column(sig::GEAR).last().copied();
            let passed = last == Some(*gear as f64);
            r(
                passed,
                last.map_or("no sample".into(), |g| format!("gear {g}")),
                format!("gear {gear}"),
                if passed {
                    String::new()
                } else {
                    "the case ends in another gear".into()
                },
                last.map(|g| (g, "gear")),
            )
        }
        TractorCheckKind::Signal {
            signal,
            min,
            max,
            mode,
            window_s,
        } => signal_bound(&judge, trace, *signal, *min, *max, *mode, *window_s),
    }
}

fn sleeve_name(s: usize) -> &'static str {
    ["1-3", "2-4", "5-7", "6-8"][s]
}

/// The rows of `window_s` (the whole trace when none).
fn rows(trace: &TractorTrace, window_s: Option<(f64, f64)>) -> (usize, usize) {
    match window_s {
        None => (0, trace.len()),
        Some((a, b)) => (trace.index_at(a), trace.index_at(b)),
    }
}

/// A steady gear: rows `from..to` held `SETTLE_S` after the last change of the gear, the
/// shuttle, the range or the shuttle clutches' commands, out of any shift, the tractor
/// moving; with the gear, the range and the designed engine-to-axle ratio.
#[derive(Debug, Clone, Copy)]
struct Stretch {
    from: usize,
    to: usize,
    gear: u8,
    range: usize,
    ratio: f64,
}

fn steady_stretches(trace: &TractorTrace, design: &TractorDesign) -> Vec<Stretch> {
    let t = trace.time();
    let col = |id| trace.column(id);
    let key = |i: usize| {
        (
            col(sig::GEAR)[i],
            col(sig::TARGET_GEAR)[i],
            col(sig::SHUTTLE)[i],
            col(sig::RANGE_ENGAGED)[i],
            col(sig::FWD_MA)[i],
            col(sig::REV_MA)[i],
        )
    };
    let mut out: Vec<Stretch> = Vec::new();
    let mut since = 0.0;
    for (i, &ti) in t.iter().enumerate() {
        if i == 0 || key(i) != key(i - 1) || col(sig::TCU_PHASE)[i] != 0.0 {
            since = ti;
        }
        let (gear, target, shuttle, range, _, _) = key(i);
        if ti - since < SETTLE_S
            || gear != target
            || shuttle == 0.0
            || range < 0.0
            || col(sig::AXLE_RPM)[i].abs() < MOVING_AXLE_RPM
        {
            continue;
        }
        let Some(ratio) = design.ratio(shuttle < 0.0, gear as u8, range as usize) else {
            continue;
        };
        match out.last_mut() {
            Some(s) if s.to == i && s.gear == gear as u8 && s.ratio == ratio => s.to = i + 1,
            _ => out.push(Stretch {
                from: i,
                to: i + 1,
                gear: gear as u8,
                range: range as usize,
                ratio,
            }),
        }
    }
    out
}

/// The worst relative error `err(row, designed ratio)` over the steady rows of every gear,
/// and the row, gear and range where it is; `None` when no gear was steady.
fn steady_errors(
    trace: &TractorTrace,
    design: &TractorDesign,
    err: impl Fn(usize, f64) -> f64,
) -> (Option<f64>, Option<(usize, u8, usize)>) {
    let mut worst: Option<f64> = None;
    let mut at = None;
    for s in steady_stretches(trace, design) {
        for i in s.from..s.to {
            let e = err(i, s.ratio).abs();
            if worst.is_none_or(|w| e > w) {
                worst = Some(e);
                at = Some((i, s.gear, s.range));
            }
        }
    }
    (worst, at)
}

/// The worst relative error of each steady gear's mean vehicle speed against the mean of
/// the engine's over the designed ratio at the tires' radius. The mean, not each sample: the
/// tractor's mass swings about the axle on the tires' compliance after a shift (a lightly
/// damped 1-3 Hz mode), and only the mean over the hold is the gear's speed.
fn vehicle_speed_errors(
    trace: &TractorTrace,
    design: &TractorDesign,
) -> (Option<f64>, Option<(usize, u8, usize)>) {
    let radius_m = TractorParams::tractor().body.tire_radius_m;
    let rpm_to_kph = std::f64::consts::PI / 30.0 * radius_m * 3.6;
    let mut worst: Option<f64> = None;
    let mut at = None;
    for s in steady_stretches(trace, design) {
        let n = (s.to - s.from) as f64;
        let v: f64 = trace.column(sig::VEHICLE_SPEED_KPH)[s.from..s.to]
            .iter()
            .sum::<f64>()
            / n;
        let e: f64 = trace.column(sig::ENGINE_RPM)[s.from..s.to]
            .iter()
            .sum::<f64>()
            / n;
        let expected = e / s.ratio * rpm_to_kph;
        let err = ((v - expected) / expected).abs();
        if worst.is_none_or(|w| err > w) {
            worst = Some(err);
            at = Some((s.from, s.gear, s.range));
        }
    }
    (worst, at)
}

fn in_tolerance(
    judge: &Judge<'_>,
    worst: Option<f64>,
    at: Option<(usize, u8, usize)>,
    tolerance_pct: f64,
    what: &str,
) -> CheckResult {
    let limit = format!("<= {tolerance_pct:.2} %");
    match (worst, at) {
        (Some(w), Some((_, gear, range))) => {
            let pct = 100.0 * w;
            let passed = pct <= tolerance_pct;
            judge.result(
                passed,
                format!("{pct:.3} %"),
                limit,
                if passed {
                    String::new()
                } else {
                    format!(
                        "the {what} in gear {gear}, range {} is {pct:.2} % off its design",
                        super::case::RANGE_NAMES[range]
                    )
                },
                Some((pct, "%")),
            )
        }
        _ => judge.result(
            false,
            "no steady gear".into(),
            limit,
            format!(
                "no gear was held {SETTLE_S} s with the shuttle engaged, a range in and the \
                 tractor moving"
            ),
            None,
        ),
    }
}

fn engine_recovery(
    judge: &Judge<'_>,
    case: &TractorCase,
    trace: &TractorTrace,
    within_s: f64,
    band_pct: f64,
) -> CheckResult {
    let t = trace.time();
    let shuttle = trace.column(sig::SHUTTLE);
    let engine = trace.column(sig::ENGINE_RPM);
    let target = trace.column(sig::ENGINE_TARGET_RPM);
    let limit = format!("<= {within_s:.2} s to within {band_pct} %");
    // The TCU starts in neutral: a shuttle in F or R from the first row is an engagement
    // there.
    let engagements: Vec<usize> = (0..trace.len())
        .filter(|&i| shuttle[i] != 0.0 && (i == 0 || shuttle[i] != shuttle[i - 1]))
        .collect();
    if engagements.is_empty() {
        return judge.result(
            false,
            "no engagement".into(),
            limit,
            "the shuttle was never put into F or R".into(),
            None,
        );
    }
    // A recovery is watched until the next input of the timeline after the engagement.
    let mut worst = 0.0_f64;
    let mut detail = String::new();
    let mut passed = true;
    for &i in &engagements {
        let t0 = t[i];
        let next_input = case
            .timeline
            .iter()
            .map(|e| e.at_s)
            .find(|&a| a > t0 + 1e-9)
            .unwrap_or(case.duration_s);
        let end = trace.index_at(next_input);
        if t.get(end.saturating_sub(1))
            .is_none_or(|&te| te - t0 < within_s + 0.2)
        {
            passed = false;
            detail = format!(
                "the engagement at {t0:.2} s is followed by another input within {:.2} s; the \
                 recovery cannot be judged",
                within_s + 0.2
            );
            continue;
        }
        let last_out = (i..end)
            .rev()
            .find(|&k| (engine[k] - target[k]).abs() > band_pct / 100.0 * target[k])
            .map_or(0.0, |k| t[k] - t0);
        if last_out > within_s && passed {
            detail = format!(
                "after the engagement at {t0:.2} s the engine was off its target by more than \
                 {band_pct} % until {:.2} s",
                t0 + last_out
            );
        }
        passed &= last_out <= within_s;
        worst = worst.max(last_out);
    }
    judge.result(
        passed,
        format!("{worst:.2} s"),
        limit,
        if passed { String::new() } else { detail },
        Some((worst, "s")),
    )
}

/// One handover: the shift clutch `clutch` (2 odd, 3 even) began to rise at `row` while
/// the other was applied.
#[derive(Debug, Clone, Copy)]
struct Handover {
    row: usize,
    clutch: usize,
}

fn handovers(trace: &TractorTrace) -> Vec<Handover> {
    let odd = trace.column(sig::ODD_MA);
    let even = trace.column(sig::EVEN_MA);
    (1..trace.len())
        .filter_map(|i| {
            if odd[i - 1] == 0.0 && odd[i] > 0.0 && even[i] > 0.0 {
                Some(Handover { row: i, clutch: 2 })
            } else if even[i - 1] == 0.0 && even[i] > 0.0 && odd[i] > 0.0 {
                Some(Handover { row: i, clutch: 3 })
            } else {
                None
            }
        })
        .collect()
}

fn shift_time(judge: &Judge<'_>, trace: &TractorTrace, max_s: f64) -> CheckResult {
    let t = trace.time();
    let gear = trace.column(sig::GEAR);
    let target = trace.column(sig::TARGET_GEAR);
    let limit = format!("<= {max_s:.2} s");
    let hs = handovers(trace);
    if hs.is_empty() {
        return judge.no_shift(limit);
    }
    // (duration, handover time, from, to); a shift never reported ends at the trace's end.
    let mut worst = (0.0, 0.0, 0.0, 0.0);
    let mut unfinished = None;
    for h in &hs {
        let to = target[h.row];
        let done = (h.row..trace.len()).find(|&i| gear[i] == to);
        let end = done.unwrap_or(trace.len() - 1);
        if done.is_none() && unfinished.is_none() {
            unfinished = Some((t[h.row], gear[h.row], to));
        }
        let d = t[end] - t[h.row];
        if d > worst.0 {
            worst = (d, t[h.row], gear[h.row], to);
        }
    }
    let passed = worst.0 <= max_s && unfinished.is_none();
    let detail = match unfinished {
        Some((at, from, to)) => format!("the {from}->{to} from {at:.2} s never ended"),
        None if !passed => format!(
            "the {}->{} from {:.2} s took {:.2} s",
            worst.2, worst.3, worst.1, worst.0
        ),
        None => String::new(),
    };
    judge.result(
        passed,
        format!("{:.2} s ({} shifts)", worst.0, hs.len()),
        limit,
        detail,
        Some((worst.0, "s")),
    )
}

/// Whether the gear the TCU is shifting to was engaged on the on-coming clutch's shaft at
/// the handover (the gear a shift left on that shaft is not a pre-selection).
fn preselected(trace: &TractorTrace, design: &TractorDesign, h: &Handover) -> bool {
    let target = trace.column(sig::TARGET_GEAR)[h.row];
    design.gears_on(h.clutch).any(|(gear, sleeve, side)| {
        let code = trace.column(sig::SYNC_STATE + sleeve)[h.row];
        gear as f64 == target && code == if side == 0 { -3.0 } else { 3.0 }
    })
}

/// One synchronization: a sleeve's side from first contact (synchronizing) to engaged, or
/// back to open (`engaged` false); `hold_s` the time the blocker ring held it.
#[derive(Debug, Clone, Copy)]
struct Sync {
    sleeve: usize,
    from_s: f64,
    duration_s: f64,
    hold_s: f64,
    engaged: bool,
}

fn synchronizations(trace: &TractorTrace) -> Vec<Sync> {
    let t = trace.time();
    let mut out = Vec::new();
    for sleeve in 0..4 {
        let code = trace.column(sig::SYNC_STATE + sleeve);
        let mut start: Option<usize> = None;
        let mut hold_from: Option<usize> = None;
        let mut hold_s = 0.0_f64;
        for i in 0..code.len() {
            let c = code[i].abs();
            if c == 1.0 {
                start.get_or_insert(i);
                hold_from.get_or_insert(i);
            } else if let Some(h) = hold_from.take() {
                hold_s = hold_s.max(t[i] - t[h]);
            }
            if let Some(s) = start {
                if c == 3.0 || c == 0.0 {
                    out.push(Sync {
                        sleeve,
                        from_s: t[s],
                        duration_s: t[i] - t[s],
                        hold_s,
                        engaged: c == 3.0,
                    });
                    start = None;
                    hold_s = 0.0;
                }
            }
        }
        if let Some(s) = start {
            let last = code.len() - 1;
            let held = hold_from.map_or(0.0, |h| t[last] - t[h]);
            out.push(Sync {
                sleeve,
                from_s: t[s],
                duration_s: t[last] - t[s],
                hold_s: hold_s.max(held),
                engaged: false,
            });
        }
    }
    out
}

fn shift_shock(
    judge: &Judge<'_>,
    trace: &TractorTrace,
    max_mps2: f64,
    rising_with_gear: bool,
) -> CheckResult {
    let t = trace.time();
    let accel = trace.column(sig::ACCEL_MPS2);
    let gear = trace.column(sig::GEAR);
    let target = trace.column(sig::TARGET_GEAR);
    let hs = handovers(trace);
    let mut limit = format!("<= {max_mps2:.2} m/s^2");
    if rising_with_gear {
        limit.push_str(", rising with the gear");
    }
    if hs.is_empty() {
        return judge.no_shift(limit);
    }
    // (from gear, up, peak, time of the handover)
    let mut shocks: Vec<(f64, bool, f64, f64)> = Vec::new();
    for (k, h) in hs.iter().enumerate() {
        let end_t = hs
            .get(k + 1)
            .map_or(f64::INFINITY, |n| t[n.row])
            .min(t[h.row] + SHOCK_WINDOW_S);
        let end = trace.index_at(end_t);
        let peak = (h.row..end).map(|i| accel[i].abs()).fold(0.0, f64::max);
        shocks.push((gear[h.row], target[h.row] > gear[h.row], peak, t[h.row]));
    }
    let (worst, at) =
        shocks
            .iter()
            .map(|s| (s.2, s.3))
            .fold((0.0, 0.0), |m, x| if x.0 > m.0 { x } else { m });
    let mut passed = worst <= max_mps2;
    let mut detail = if passed {
        String::new()
    } else {
        format!("{worst:.2} m/s^2 in the shift at {at:.2} s")
    };
    if rising_with_gear {
        for up in [true, false] {
            // The largest shock from each gear, in gear order (a gear shifted from twice
            // counts once).
            let mut these: Vec<(f64, bool, f64, f64)> = Vec::new();
            for s in shocks.iter().filter(|s| s.1 == up) {
                match these.iter_mut().find(|t| t.0 == s.0) {
                    Some(t) if s.2 > t.2 => *t = *s,
                    Some(_) => {}
                    None => these.push(*s),
                }
            }
            these.sort_by(|a, b| a.0.total_cmp(&b.0));
            if let Some(w) = these.windows(2).find(|w| w[1].2 <= w[0].2) {
                if passed {
                    detail = format!(
                        "the {} from gear {} peaks at {:.2} m/s^2, not above the one from gear \
                         {} ({:.2})",
                        if up { "upshift" } else { "downshift" },
                        w[1].0,
                        w[1].2,
                        w[0].0,
                        w[0].2
                    );
                }
                passed = false;
            }
        }
    }
    judge.result(
        passed,
        format!("{worst:.2} m/s^2 ({} shifts)", shocks.len()),
        limit,
        detail,
        Some((worst, "m/s^2")),
    )
}

fn signal_bound(
    judge: &Judge<'_>,
    trace: &TractorTrace,
    signal: sig::TractorSignalId,
    min: Option<f64>,
    max: Option<f64>,
    mode: Mode,
    window_s: Option<(f64, f64)>,
) -> CheckResult {
    let name = TRACTOR_SIGNALS[signal].name;
    let (from, to) = rows(trace, window_s);
    let v = &trace.column(signal)[from.min(to)..to];
    let t = &trace.time()[from.min(to)..to];
    let inside = |x: f64| min.is_none_or(|m| x >= m) && max.is_none_or(|m| x <= m);
    let limit = match (min, max) {
        (Some(a), Some(b)) => format!("{name} in [{a}, {b}]"),
        (Some(a), None) => format!("{name} >= {a}"),
        (None, Some(b)) => format!("{name} <= {b}"),
        (None, None) => unreachable!("the loader needs a bound"),
    };
    let limit = match mode {
        Mode::Always => format!("always {limit}"),
        Mode::Ever => format!("at some time {limit}"),
    };
    if v.is_empty() {
        return judge.result(
            false,
            "no sample".into(),
            limit,
            "the window holds no sample".into(),
            None,
        );
    }
    let (lo, hi) = v
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    let (passed, detail) = match mode {
        Mode::Always => match v.iter().position(|&x| !inside(x)) {
            None => (true, String::new()),
            Some(i) => (false, format!("{name} = {:.3} at {:.3} s", v[i], t[i])),
        },
        Mode::Ever => (
            v.iter().any(|&x| inside(x)),
            format!("{name} stayed in [{lo:.3}, {hi:.3}]"),
        ),
    };
    // The extreme the bound is about: the highest under a `max` that must always hold, the
    // lowest a `max` was ever met at, and the other way round for a `min`.
    let measured_value = match mode {
        Mode::Always if max.is_some() => hi,
        Mode::Always => lo,
        Mode::Ever if min.is_some() => hi,
        Mode::Ever => lo,
    };
    judge.result(
        passed,
        format!("{name} in [{lo:.3}, {hi:.3}]"),
        limit,
        if passed { String::new() } else { detail },
        Some((measured_value, "")),
    )
}
