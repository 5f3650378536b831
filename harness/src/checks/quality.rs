//! Shift quality checks: flare (turbine above both ratio lines), tie-up (output torque below
//! the lower of the torques the input torque makes through the old and the new ratio, while
//! both swapping elements are loaded and the turbine is not flaring), peak jerk and peak
//! acceleration.

use crate::case::model::{ShiftSel, Window};
use crate::checks::shifts::{covered, torque_column, ShiftEvent};
use crate::checks::{rows, shift_name, Outcome};
use crate::signals::*;
use crate::trace::Trace;

/// Turbine speed above both ratio lines by more than this is flaring, rpm.
const FLARE_BAND_RPM: f64 = 30.0;

/// Rows a shift's quality is judged over: command to end of its end phase (or window).
pub fn span(ev: &ShiftEvent) -> std::ops::Range<usize> {
    ev.cmd
        ..ev.plant
            .end
            .map_or(ev.window_end, |e| (e + 1).min(ev.window_end))
}

/// The largest flare of one shift (turbine above both ratio lines, rpm; 0 when none) and
/// when, s.
pub fn flare_of(ev: &ShiftEvent, trace: &Trace) -> (f64, f64) {
    let (tiss, toss, time) = (trace.column(TISS_RPM), trace.column(TOSS_RPM), trace.time());
    let top = ev.r_old.max(ev.r_new);
    let mut worst = (0.0_f64, 0.0);
    for i in span(ev) {
        let f = tiss[i] - top * toss[i];
        if f > worst.0 {
            worst = (f, time[i]);
        }
    }
    worst
}

pub fn flare(
    shifts: &[ShiftEvent],
    trace: &Trace,
    sel: Option<&ShiftSel>,
    max_rad_s: f64,
) -> Outcome {
    let max_rpm = max_rad_s * 30.0 / std::f64::consts::PI;
    let limit = format!("<= {max_rpm:.0} rpm");
    let list = match covered(shifts, sel, |e| (e.from, e.to)) {
        Ok(l) => l,
        Err(m) => return Outcome::missing(limit, m),
    };
    let mut worst = (0.0_f64, 0.0, String::new());
    for ev in list {
        let (f, t) = flare_of(ev, trace);
        if f > worst.0 {
            worst = (f, t, shift_name(ev.from, ev.to));
        }
    }
    let ok = worst.0 <= max_rpm;
    let detail = if ok {
        String::new()
    } else {
        format!("flare: turbine {:.0} rpm above the ratio line in shift {} at {:.3} s (off-going released before the on-coming held)", worst.0, worst.2, worst.1)
    };
    Outcome::new(ok, format!("{:.0} rpm", worst.0), limit, detail).with_value(worst.0, "rpm")
}

/// The largest tie-up of one shift (output torque below the lower of the torques the input
/// torque makes through either ratio, while both swapping elements are loaded, N m; 0 when
/// none) and when, s.
pub fn tie_up_of(ev: &ShiftEvent, trace: &Trace) -> (f64, f64) {
    let (torque, time) = (trace.column(OUTPUT_TORQUE_NM), trace.time());
    let (tiss, toss) = (trace.column(TISS_RPM), trace.column(TOSS_RPM));
    // Torque into the gearbox: through the fluid and through the converter clutch.
    let (fluid, lockup) = (trace.column(TURBINE_TORQUE_NM), trace.column(TCC_TORQUE_NM));
    let mut worst = (0.0_f64, 0.0);
    let until = ev.plant.sync.map_or_else(|| span(ev).end, |s| s + 1);
    // A tie-up is both elements loaded at once: the off-going still holding, the
    // on-coming already taking torque in its own direction. A dip with the off-going
    // free is the torque hole of a flare (the flare check judges it); a dip before the
    // on-coming takes over is the torque hole of a power-on downshift.
    let offgoing = ev.plant.offgoing.map(|x| trace.column(torque_column(x)));
    let oncoming = ev.plant.oncoming.map(|y| trace.column(torque_column(y)));
    let loaded_above = offgoing.map_or(0.0, |col| (0.05 * col[ev.cmd].abs()).max(15.0));
    let top = ev.r_old.max(ev.r_new);
    for i in ev.cmd..until {
        if offgoing.is_some_and(|col| col[i].abs() < loaded_above) {
            continue;
        }
        if oncoming.is_some_and(|col| !ev.plant.oncoming_carries(col[i])) {
            continue;
        }
        // Nor is a dip while the turbine flares above both ratio lines: the off-going
        // is slipping, not holding against the on-coming.
        if tiss[i] > top * toss[i] + FLARE_BAND_RPM {
            continue;
        }
        // The lower of the output torques the input torque makes in either gear.
        let input = fluid[i] + lockup[i];
        let lower = (ev.r_old * input).min(ev.r_new * input);
        let dip = lower - torque[i];
        if dip > worst.0 {
            worst = (dip, time[i]);
        }
    }
    worst
}

pub fn tie_up(
    shifts: &[ShiftEvent],
    trace: &Trace,
    sel: Option<&ShiftSel>,
    max_nm: f64,
) -> Outcome {
    let limit = format!("<= {max_nm:.0} N m");
    let list = match covered(shifts, sel, |e| (e.from, e.to)) {
        Ok(l) => l,
        Err(m) => return Outcome::missing(limit, m),
    };
    let mut worst = (0.0_f64, 0.0, String::new());
    for ev in list {
        let (dip, t) = tie_up_of(ev, trace);
        if dip > worst.0 {
            worst = (dip, t, shift_name(ev.from, ev.to));
        }
    }
    let ok = worst.0 <= max_nm;
    let detail = if ok {
        String::new()
    } else {
        format!("tie-up: output torque dipped {:.0} N m below its expected level in shift {} at {:.3} s (off-going held while the on-coming applied)", worst.0, worst.2, worst.1)
    };
    Outcome::new(ok, format!("{:.0} N m", worst.0), limit, detail).with_value(worst.0, "N m")
}

/// Largest |value| of a signal in the window and when; `None` for an empty window.
fn peak(trace: &Trace, id: SignalId, window: Option<&Window>) -> Option<(f64, f64)> {
    let (col, time) = (trace.column(id), trace.time());
    let r = rows(trace, window);
    if r.is_empty() {
        return None;
    }
    Some(r.fold((0.0, 0.0), |(m, t), i| {
        // A NaN is the worst value there is.
        let v = if col[i].is_nan() {
            f64::INFINITY
        } else {
            col[i].abs()
        };
        if v > m {
            (v, time[i])
        } else {
            (m, t)
        }
    }))
}

pub fn peak_jerk(trace: &Trace, window: Option<&Window>, max_mps3: f64) -> Outcome {
    let limit = format!("<= {max_mps3:.2} m/s^3");
    let Some((v, t)) = peak(trace, JERK_MPS3, window) else {
        return Outcome::missing(limit, "window holds no samples");
    };
    let ok = v <= max_mps3;
    let detail = if ok {
        String::new()
    } else {
        format!("jerk {v:.2} m/s^3 at {t:.3} s")
    };
    Outcome::new(ok, format!("{v:.2} m/s^3"), limit, detail).with_value(v, "m/s^3")
}

pub fn peak_accel(trace: &Trace, window: Option<&Window>, max_mps2: f64) -> Outcome {
    let limit = format!("<= {max_mps2:.2} m/s^2");
    let Some((v, t)) = peak(trace, ACCEL_MPS2, window) else {
        return Outcome::missing(limit, "window holds no samples");
    };
    let ok = v <= max_mps2;
    let detail = if ok {
        String::new()
    } else {
        format!("acceleration {v:.2} m/s^2 at {t:.3} s")
    };
    Outcome::new(ok, format!("{v:.2} m/s^2"), limit, detail).with_value(v, "m/s^2")
}
