//! Checks on states rather than shifts: the speed relation TISS/TOSS = ratio while in gear,
//! the final gear, and signal bounds over a window (always / eventually / never).

use crate::case::model::{BoundMode, Window};
use crate::checks::shifts::gear_ratio;
use crate::checks::{gear_name, rows, Gearbox, Outcome};
use crate::signals::*;
use crate::trace::Trace;

/// Time after a shift (or lever change) before the speed relation must hold, s.
const SETTLE_S: f64 = 0.3;

/// TISS/TOSS equals the engaged gear's ratio while in gear: gear attained equals gear
/// commanded, no shift phase, settled, TOSS above the minimum. 1st in D while the turbine
/// does not drive is skipped: the one-way clutch overruns by design there.
pub fn speed_ratio(
    trace: &Trace,
    gb: &Gearbox,
    window: Option<&Window>,
    tol_frac: f64,
    min_toss_rad_s: f64,
) -> Outcome {
    let limit = format!("within {:.2} % of the gear ratio", tol_frac * 100.0);
    let min_toss_rpm = min_toss_rad_s * 30.0 / std::f64::consts::PI;
    let (gear, cmd, phase) = (
        trace.column(GEAR),
        trace.column(GEAR_CMD),
        trace.column(TCM_PHASE),
    );
    let (tiss, toss, prndl) = (
        trace.column(TISS_RPM),
        trace.column(TOSS_RPM),
        trace.column(PRNDL),
    );
    let (turbine_nm, time) = (trace.column(TURBINE_TORQUE_NM), trace.time());
    let settle_rows = (SETTLE_S / trace.step_s).round() as usize;
    let mut last_change = 0usize;
    let mut worst = (0.0_f64, 0.0, 0i8);
    let mut samples = 0usize;
    let range = rows(trace, window);
    for i in 0..range.end {
        if i > 0
            && (gear[i] != gear[i - 1]
                || cmd[i] != cmd[i - 1]
                || phase[i] != 0.0
                || prndl[i] != prndl[i - 1])
        {
            last_change = i;
        }
        if i < range.start || i < last_change + settle_rows {
            continue;
        }
        let g = gear[i] as i8;
        if g == 0 || gear[i] != cmd[i] || phase[i] != 0.0 || toss[i].abs() < min_toss_rpm.max(1e-6)
        {
            continue;
        }
        if g == 1 && prndl[i] != 4.0 && turbine_nm[i] <= 0.0 {
            continue;
        }
        let r = gear_ratio(&gb.ratios, gb.reverse_ratio, g);
        let dev = ((tiss[i] / toss[i]) - r).abs() / r.abs();
        // A NaN deviation is as bad as it gets.
        let dev = if dev.is_nan() { f64::INFINITY } else { dev };
        samples += 1;
        if dev > worst.0 {
            worst = (dev, time[i], g);
        }
    }
    if samples == 0 {
        return Outcome::missing(limit, "no in-gear samples in the window to check");
    }
    let ok = worst.0 <= tol_frac;
    let detail = if ok {
        String::new()
    } else {
        format!(
            "speed relation: TISS/TOSS off the gear-{} ratio by {:.2} % at {:.3} s",
            gear_name(worst.2),
            worst.0 * 100.0,
            worst.1
        )
    };
    Outcome::new(
        ok,
        format!("{:.4} % worst of {samples} samples", worst.0 * 100.0),
        limit,
        detail,
    )
    .with_value(worst.0 * 100.0, "%")
}

pub fn final_gear(trace: &Trace, want: i8) -> Outcome {
    let limit = format!("gear {}", gear_name(want));
    let Some(&g) = trace.column(GEAR).last() else {
        return Outcome::missing(limit, "empty trace");
    };
    let g = g as i8;
    let ok = g == want;
    let detail = if ok {
        String::new()
    } else {
        format!(
            "ended in gear {}, expected {}",
            gear_name(g),
            gear_name(want)
        )
    };
    Outcome::new(ok, format!("gear {}", gear_name(g)), limit, detail).with_value(g as f64, "gear")
}

/// The DTCs the TCM set, each time it set them (again after a tester cleared them), and
/// when limp home began: `P0715 at 3.51 s, P0730 at 3.60 s; limp home from 3.51 s`; `None`
/// when it set none.
pub fn dtc_summary(trace: &Trace) -> Option<String> {
    let bits = trace.column(DTC_BITS);
    let time = trace.column(TIME_S);
    let mut before = 0u32;
    let mut parts = Vec::new();
    for (k, &b) in bits.iter().enumerate() {
        let new = (b as u32) & !before;
        for code in contract::dtc::codes(new) {
            let name = if code == contract::dtc::UNLISTED {
                "a DTC outside the vocabulary"
            } else {
                code
            };
            parts.push(format!("{name} at {:.2} s", time[k]));
        }
        before = b as u32;
    }
    if parts.is_empty() {
        return None;
    }
    let limp = trace.column(LIMP_HOME).iter().position(|&v| v >= 0.5);
    let mut s = parts.join(", ");
    if let Some(k) = limp {
        s.push_str(&format!("; limp home from {:.2} s", time[k]));
    }
    Some(s)
}

/// The times the DTC `code` (any DTC for `None`) became set: its first setting, and each
/// time it was set again after a tester cleared it.
fn dtc_set_events_s(trace: &Trace, code: Option<&str>) -> Vec<f64> {
    let Some(mask) = dtc_mask(code) else {
        return Vec::new();
    };
    let time = trace.column(TIME_S);
    let mut was = false;
    let mut events = Vec::new();
    for (k, &b) in trace.column(DTC_BITS).iter().enumerate() {
        let is = (b as u32) & mask != 0;
        if is && !was {
            events.push(time[k]);
        }
        was = is;
    }
    events
}

fn dtc_mask(code: Option<&str>) -> Option<u32> {
    match code {
        Some(c) => Some(1u32 << contract::dtc::bit_of(c)?),
        None => Some(u32::MAX),
    }
}

/// The DTC set inside the window (`set`: it became set there, not before and kept), or not
/// set at any moment of the window (`!set`). Without a window, the whole case.
pub fn dtc(trace: &Trace, code: Option<&str>, set: bool, window: Option<&Window>) -> Outcome {
    let name = match code {
        None => "any DTC",
        Some(c) if c == contract::dtc::UNLISTED => "a DTC outside the vocabulary",
        Some(c) => c,
    };
    let time = trace.column(TIME_S);
    let end_s = time.last().copied().unwrap_or(0.0);
    let (from, to) = window.map_or((0.0, end_s), |w| (w.start_s, w.end_s));
    let inside = |t: f64| t >= from - 1e-9 && t <= to + 1e-9;
    let events = dtc_set_events_s(trace, code);
    let in_window = events.iter().copied().find(|&t| inside(t));
    let all = trace
        .column(DTC_BITS)
        .last()
        .map_or(Vec::new(), |&b| contract::dtc::codes(b as u32));
    let cleared = events.len() > 1;
    if set {
        let shown = in_window.or_else(|| events.first().copied());
        let measured = match shown {
            Some(t) => format!("{name} set at {t:.2} s"),
            None => format!("{name} not set"),
        };
        let limit = format!("{name} set within [{from:.2}, {to:.2}] s");
        let ok = in_window.is_some();
        let before = events.iter().copied().rfind(|&t| t < from - 1e-9);
        let after = events.iter().copied().find(|&t| t > to + 1e-9);
        let detail = match (before, after) {
            _ if ok => String::new(),
            (Some(t), _) => format!("{name} was set at {t:.2} s, before the window"),
            (None, Some(t)) => format!("{name} came late, at {t:.2} s"),
            _ if all.is_empty() => "the TCM set no DTC".to_string(),
            _ => format!("the TCM set {} instead", all.join(", ")),
        };
        with_set_at(Outcome::new(ok, measured, limit, detail), shown)
    } else {
        // Set at some moment of the window: set there, or set before and still set at its start.
        let mask = dtc_mask(code).unwrap_or(0);
        let set_at = time
            .iter()
            .zip(trace.column(DTC_BITS))
            .find(|(t, b)| inside(**t) && (**b as u32) & mask != 0)
            .map(|(t, _)| *t);
        let limit = if window.is_some() {
            format!("{name} not set within [{from:.2}, {to:.2}] s")
        } else {
            format!("{name} not set by {to:.2} s")
        };
        let measured = match set_at {
            Some(t) => format!("{name} set at {t:.2} s"),
            None if cleared || !events.is_empty() => format!("{name} not set in the window"),
            None => format!("{name} not set"),
        };
        let detail = match set_at {
            None => String::new(),
            Some(t) => format!("set at {t:.2} s ({})", all.join(", ")),
        };
        with_set_at(
            Outcome::new(set_at.is_none(), measured, limit, detail),
            set_at,
        )
    }
}

/// A DTC check's number: when the code was set, if it was.
fn with_set_at(o: Outcome, set_s: Option<f64>) -> Outcome {
    match set_s {
        Some(t) => o.with_value(t, "s"),
        None => o,
    }
}

pub fn bounds(
    trace: &Trace,
    id: SignalId,
    min: Option<f64>,
    max: Option<f64>,
    mode: BoundMode,
    window: Option<&Window>,
) -> Outcome {
    let name = signal_name(id);
    let lo = min.unwrap_or(f64::NEG_INFINITY);
    let hi = max.unwrap_or(f64::INFINITY);
    let range_text = match (min, max) {
        (Some(a), Some(b)) => format!("[{a}, {b}]"),
        (Some(a), None) => format!(">= {a}"),
        (None, Some(b)) => format!("<= {b}"),
        (None, None) => "any".into(),
    };
    let verb = match mode {
        BoundMode::Always => "always",
        BoundMode::Eventually => "eventually",
        BoundMode::Never => "never",
    };
    let limit = format!("{name} {verb} {range_text}");
    let (col, time) = (trace.column(id), trace.time());
    let r = rows(trace, window);
    if r.is_empty() {
        return Outcome::missing(limit, "window holds no samples");
    }
    let (mut vmin, mut vmax) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut first_in = None;
    let mut first_out = None;
    for i in r {
        let v = col[i];
        vmin = vmin.min(v);
        vmax = vmax.max(v);
        let inside = v >= lo && v <= hi;
        if inside && first_in.is_none() {
            first_in = Some(i);
        }
        if !inside && first_out.is_none() {
            first_out = Some(i);
        }
    }
    let measured = format!("{name} in [{vmin:.4}, {vmax:.4}]");
    let (ok, detail) = match mode {
        BoundMode::Always => (
            first_out.is_none(),
            first_out.map(|i| {
                format!(
                    "{name} = {:.4} at {:.3} s is outside {range_text}",
                    col[i], time[i]
                )
            }),
        ),
        BoundMode::Eventually => (
            first_in.is_some(),
            Some(format!("{name} never entered {range_text}")),
        ),
        BoundMode::Never => (
            first_in.is_none(),
            first_in.map(|i| {
                format!(
                    "{name} = {:.4} at {:.3} s is inside {range_text}",
                    col[i], time[i]
                )
            }),
        ),
    };
    // The extreme nearer the limit that bounds it (the upper one when both do).
    let extreme = if max.is_some() { vmax } else { vmin };
    Outcome::new(
        ok,
        measured,
        limit,
        if ok {
            String::new()
        } else {
            detail.unwrap_or_default()
        },
    )
    .with_value(extreme, signal_unit(id))
}
