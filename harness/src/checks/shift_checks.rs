//! Checks on one commanded shift: it occurs within a window, its shift time, its plant-derived
//! phases (order and durations), and the agreement of the TCM's published phase instants with
//! the plant-derived ones.

use crate::case::model::{Phase, PhaseWindow, ShiftSel, Window};
use crate::checks::phases::{agreement_pairs, plant_phases};
use crate::checks::shifts::{select, ShiftEvent};
use crate::checks::{shift_name, Outcome};
use crate::trace::Trace;

fn which(sel: &ShiftSel) -> String {
    if sel.occurrence == 1 {
        format!("shift {}", shift_name(sel.from, sel.to))
    } else {
        format!(
            "shift {} (occurrence {})",
            shift_name(sel.from, sel.to),
            sel.occurrence
        )
    }
}

fn not_commanded(sel: &ShiftSel, limit: String) -> Outcome {
    Outcome::missing(limit, format!("{} was never commanded", which(sel)))
}

pub fn occurs(shifts: &[ShiftEvent], trace: &Trace, sel: &ShiftSel, w: &Window) -> Outcome {
    let limit = format!("within [{:.2}, {:.2}] s", w.start_s, w.end_s);
    let Some(ev) = select(shifts, sel.from, sel.to, sel.occurrence) else {
        return not_commanded(sel, limit);
    };
    let t = trace.time()[ev.cmd];
    let ok = t >= w.start_s && t <= w.end_s;
    let detail = if ok {
        String::new()
    } else {
        format!("{} commanded at {t:.3} s, outside the window", which(sel))
    };
    Outcome::new(ok, format!("{t:.3} s"), limit, detail).with_value(t, "s")
}

pub fn shift_time(shifts: &[ShiftEvent], trace: &Trace, sel: &ShiftSel, max_s: f64) -> Outcome {
    let limit = format!("<= {max_s:.3} s");
    let Some(ev) = select(shifts, sel.from, sel.to, sel.occurrence) else {
        return not_commanded(sel, limit);
    };
    let Some(sync) = ev.plant.sync else {
        return Outcome::missing(
            limit,
            format!("{}: synchronous ratio never reached", which(sel)),
        );
    };
    let t = trace.time();
    let dt = t[sync] - t[ev.cmd];
    let detail = if dt <= max_s {
        String::new()
    } else {
        format!(
            "{}: command to synchronous ratio took {dt:.3} s",
            which(sel)
        )
    };
    Outcome::new(dt <= max_s, format!("{dt:.3} s"), limit, detail).with_value(dt, "s")
}

pub fn phases(
    shifts: &[ShiftEvent],
    trace: &Trace,
    sel: &ShiftSel,
    order: &[Phase],
    windows: &[PhaseWindow],
) -> Outcome {
    let order_text = order
        .iter()
        .map(|p| p.name())
        .collect::<Vec<_>>()
        .join(" -> ");
    let mut limit = order_text.clone();
    for w in windows {
        limit.push_str(&format!(
            "; {} in [{:.3}, {:.3}] s",
            w.phase.name(),
            w.min_s,
            w.max_s
        ));
    }
    let Some(ev) = select(shifts, sel.from, sel.to, sel.occurrence) else {
        return not_commanded(sel, limit);
    };
    let spans = match plant_phases(ev) {
        Ok(s) => s,
        Err(what) => return Outcome::missing(limit, format!("{}: no {what}", which(sel))),
    };
    let t = trace.time();
    let seen: Vec<Phase> = spans
        .iter()
        .map(|s| s.phase)
        .filter(|p| order.contains(p))
        .collect();
    let measured = spans
        .iter()
        .map(|s| format!("{} {:.3} s", s.phase.name(), t[s.end] - t[s.start]))
        .collect::<Vec<_>>()
        .join(", ");
    let mut problems = Vec::new();
    if seen != order {
        let got = seen
            .iter()
            .map(|p| p.name())
            .collect::<Vec<_>>()
            .join(" -> ");
        problems.push(format!(
            "phases came in the order {got}, expected {order_text}"
        ));
    }
    for w in windows {
        if let Some(s) = spans.iter().find(|s| s.phase == w.phase) {
            let d = t[s.end] - t[s.start];
            if d < w.min_s || d > w.max_s {
                problems.push(format!(
                    "{} phase lasted {d:.3} s, outside [{:.3}, {:.3}] s",
                    w.phase.name(),
                    w.min_s,
                    w.max_s
                ));
            }
        }
    }
    let detail = if problems.is_empty() {
        String::new()
    } else {
        format!("{}: {}", which(sel), problems.join("; "))
    };
    Outcome::new(problems.is_empty(), measured, limit, detail)
}

pub fn agreement(
    shifts: &[ShiftEvent],
    trace: &Trace,
    sel: &ShiftSel,
    tolerance_s: f64,
) -> Outcome {
    let limit = format!("|TCM - plant| <= {:.0} ms", tolerance_s * 1000.0);
    let Some(ev) = select(shifts, sel.from, sel.to, sel.occurrence) else {
        return not_commanded(sel, limit);
    };
    let pairs = match agreement_pairs(ev) {
        Ok(p) => p,
        Err(what) => {
            return Outcome::missing(limit, format!("{}: no plant-derived {what}", which(sel)))
        }
    };
    let t = trace.time();
    let mut worst = (0.0_f64, "");
    let mut missing = Vec::new();
    for pair in pairs {
        match pair.tcm {
            Some(r) => {
                let d = (t[r] - t[pair.plant]).abs();
                if d > worst.0 {
                    worst = (d, pair.what);
                }
            }
            None => missing.push(pair.what),
        }
    }
    if !missing.is_empty() {
        return Outcome::missing(
            limit,
            format!(
                "{}: the TCM never published: {}",
                which(sel),
                missing.join(", ")
            ),
        );
    }
    let ok = worst.0 <= tolerance_s;
    let measured = format!("{:.0} ms ({})", worst.0 * 1000.0, worst.1);
    let detail = if ok {
        String::new()
    } else {
        format!(
            "{}: TCM {} is {:.0} ms off the plant",
            which(sel),
            worst.1,
            worst.0 * 1000.0
        )
    };
    Outcome::new(ok, measured, limit, detail).with_value(worst.0, "s")
}
