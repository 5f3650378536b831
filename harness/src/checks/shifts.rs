//! Shift events found in a trace, with the phase instants derived from the PLANT's speeds,
//! element torques and pressures, and the instants the TCM published.
//!
//! Plant-derived instants of a shift from gear `a` to gear `b` commanded at `cmd`:
//! - torque onset: the on-coming element first carries, in the direction it holds in the new
//!   gear, 30 % of the torque it holds once the shift is over (at least 15 N m) - more than
//!   the drag of a stroked, slipping pack;
//! - off-going release: the off-going element's torque first falls below 5 % of its torque
//!   at the command (at least 15 N m);
//! - inertia start: TISS leaves the old ratio line toward the new one by the band
//!   (30 rpm or 1.5 % of the line, whichever is larger);
//! - sync: TISS within the band of the new ratio line for 20 ms;
//! - end: the on-coming element's pressure reaches 95 % of its highest value before the
//!   next shift command (for the one-way clutch as on-coming: sync).

use plant::gear_train::chart;
use plant::Element;

use crate::case::model::ShiftSel;
use crate::checks::shift_name;
use crate::signals::*;
use crate::trace::Trace;

/// A commanded shift.
#[derive(Debug, Clone)]
pub struct ShiftEvent {
    pub from: i8,
    pub to: i8,
    /// Row of the command (first row with the new gear_cmd).
    pub cmd: usize,
    /// Row where this shift's window ends (next command or end of trace).
    pub window_end: usize,
    pub plant: PlantInstants,
    pub tcm: TcmInstants,
    pub r_old: f64,
    pub r_new: f64,
}

/// Rows of the plant-derived instants (None: did not happen).
#[derive(Debug, Clone, Default)]
pub struct PlantInstants {
    pub torque_onset: Option<usize>,
    pub offgoing_release: Option<usize>,
    pub inertia_start: Option<usize>,
    pub sync: Option<usize>,
    pub end: Option<usize>,
    pub oncoming: Option<Element>,
    pub offgoing: Option<Element>,
    /// The on-coming element's torque once the shift is over (mean of the window's last
    /// 50 ms), which sets the direction it holds in.
    pub oncoming_settled_nm: f64,
}

impl PlantInstants {
    /// Whether the on-coming element carries torque `v` in the direction it holds in the new
    /// gear, above 30 % of its settled torque (at least 15 N m) - more than the drag of a
    /// stroked, slipping pack. When it holds next to nothing afterwards (coast at the
    /// drive/coast crossover), the direction is meaningless and the magnitude counts.
    pub fn oncoming_carries(&self, v: f64) -> bool {
        let settled = self.oncoming_settled_nm;
        let thr = (0.3 * settled.abs()).max(15.0);
        if settled.abs() < thr {
            v.abs() > thr
        } else {
            v * settled.signum() > thr
        }
    }
}

/// Rows where the TCM entered each phase, dropped back to none, and raised its flags.
#[derive(Debug, Clone, Default)]
pub struct TcmInstants {
    pub torque: Option<usize>,
    pub inertia: Option<usize>,
    pub end: Option<usize>,
    pub finish: Option<usize>,
    pub shift_begin: Option<usize>,
    pub syr: Option<usize>,
}

/// Torque column of an element.
pub fn torque_column(e: Element) -> SignalId {
    match e {
        Element::Ud => UD_TORQUE_NM,
        Element::Od => OD_TORQUE_NM,
        Element::B26 => B26_TORQUE_NM,
        Element::C35r => C35R_TORQUE_NM,
        Element::Lr => LR_TORQUE_NM,
        Element::Tcc => TCC_TORQUE_NM,
        Element::F1 | Element::Park => F1_TORQUE_NM,
    }
}

/// Pressure column of a hydraulic element.
pub fn pressure_column(e: Element) -> Option<SignalId> {
    match e {
        Element::F1 | Element::Park => None,
        _ => Some(torque_column(e) - 2),
    }
}

/// Ratio of a gear from the vehicle's ratios (0 for neutral).
pub fn gear_ratio(ratios: &[f64; 6], reverse: f64, gear: i8) -> f64 {
    match gear {
        1..=6 => ratios[gear as usize - 1],
        -1 => -reverse,
        _ => 0.0,
    }
}

/// Elements of a forward gear as engaged with this lever: 1st in D is UD + F1.
fn elements(gear: i8, low: bool) -> Vec<Element> {
    chart(gear)
        .map(|c| {
            c.iter()
                .map(|&e| {
                    if e == Element::Lr && gear == 1 && !low {
                        Element::F1
                    } else {
                        e
                    }
                })
                .collect()
        })
        .unwrap_or_default()
}

fn first_from(
    trace: &Trace,
    from: usize,
    to: usize,
    pred: impl Fn(usize) -> bool,
) -> Option<usize> {
    (from..to.min(trace.len())).find(|&i| pred(i))
}

fn band_rpm(line_rpm: f64, frac: f64) -> f64 {
    (line_rpm.abs() * frac).max(30.0)
}

/// Every gear_cmd change in the trace, analysed.
pub fn find_shifts(trace: &Trace, ratios: &[f64; 6], reverse: f64) -> Vec<ShiftEvent> {
    let cmd = trace.column(GEAR_CMD);
    let mut starts = Vec::new();
    for i in 1..trace.len() {
        if cmd[i] != cmd[i - 1] {
            starts.push((i, cmd[i - 1] as i8, cmd[i] as i8));
        }
    }
    let mut out = Vec::new();
    for (k, &(at, from, to)) in starts.iter().enumerate() {
        let window_end = starts.get(k + 1).map_or(trace.len(), |s| s.0);
        let r_old = gear_ratio(ratios, reverse, from);
        let r_new = gear_ratio(ratios, reverse, to);
        let mut ev = ShiftEvent {
            from,
            to,
            cmd: at,
            window_end,
            plant: PlantInstants::default(),
            tcm: tcm_instants(trace, at, window_end),
            r_old,
            r_new,
        };
        if (1..=6).contains(&from) && (1..=6).contains(&to) {
            ev.plant = plant_instants(trace, &ev);
        }
        out.push(ev);
    }
    out
}

fn tcm_instants(trace: &Trace, cmd: usize, end: usize) -> TcmInstants {
    let phase = trace.column(TCM_PHASE);
    let find = |v: f64| first_from(trace, cmd, end, |i| phase[i] == v);
    let end_row = find(4.0);
    let finish = end_row.and_then(|e| first_from(trace, e, end, |i| phase[i] == 0.0));
    let begin = trace.column(SHIFT_BEGIN);
    let syr = trace.column(SYR);
    TcmInstants {
        torque: find(2.0),
        inertia: find(3.0),
        end: end_row,
        finish,
        shift_begin: first_from(trace, cmd, end, |i| begin[i] > 0.5),
        syr: first_from(trace, cmd, end, |i| syr[i] > 0.5),
    }
}

fn plant_instants(trace: &Trace, ev: &ShiftEvent) -> PlantInstants {
    let low = trace.column(PRNDL)[ev.cmd] == 4.0;
    let old = elements(ev.from, low);
    let new = elements(ev.to, low);
    let oncoming = new.iter().copied().find(|e| !old.contains(e));
    let offgoing = old.iter().copied().find(|e| !new.contains(e));
    let (tiss, toss) = (trace.column(TISS_RPM), trace.column(TOSS_RPM));
    let (cmd, end) = (ev.cmd, ev.window_end);
    let mut p = PlantInstants {
        oncoming,
        offgoing,
        ..Default::default()
    };
    if let Some(y) = oncoming {
        let col = trace.column(torque_column(y));
        let tail = (0.05 / trace.step_s).round().max(1.0) as usize;
        let from = end.saturating_sub(tail).max(cmd);
        p.oncoming_settled_nm = col[from..end].iter().sum::<f64>() / (end - from).max(1) as f64;
        let carries = |v: f64| p.oncoming_carries(v);
        p.torque_onset = first_from(trace, cmd, end, |i| carries(col[i]));
    }
    if let Some(x) = offgoing {
        let col = trace.column(torque_column(x));
        let thr = (0.05 * col[cmd].abs()).max(15.0);
        p.offgoing_release = first_from(trace, cmd, end, |i| col[i].abs() < thr);
    }
    let dir = (ev.r_new - ev.r_old).signum();
    p.inertia_start = first_from(trace, cmd, end, |i| {
        let line = ev.r_old * toss[i];
        (tiss[i] - line) * dir > band_rpm(line, 0.015)
    });
    let hold_rows = (0.020 / trace.step_s).round().max(1.0) as usize;
    if let Some(start) = p.inertia_start {
        let near = |i: usize| {
            let line = ev.r_new * toss[i];
            (tiss[i] - line).abs() < band_rpm(line, 0.015)
        };
        p.sync = first_from(trace, start, end, |i| {
            (i..(i + hold_rows).min(end)).all(near) && i + hold_rows <= end
        });
    }
    p.end = match (oncoming, p.sync) {
        (Some(y), Some(sync)) => match pressure_column(y) {
            Some(pc) => {
                let col = trace.column(pc);
                let peak = col[sync..end].iter().fold(f64::MIN, |m, v| m.max(*v));
                first_from(trace, sync, end, |i| col[i] >= 0.95 * peak)
            }
            None => Some(sync),
        },
        _ => None,
    };
    p
}

/// What a shift check covers, of `items` (each shift's events or figures, `gears` giving
/// an item's from and to gear): the selected shift's (its `occurrence`-th, 1-based), or every
/// shift between forward gears; the message when there is none.
pub fn covered<'a, T>(
    items: &'a [T],
    sel: Option<&ShiftSel>,
    gears: impl Fn(&T) -> (i8, i8),
) -> Result<Vec<&'a T>, String> {
    match sel {
        Some(s) => items
            .iter()
            .filter(|i| gears(i) == (s.from, s.to))
            .nth(s.occurrence.saturating_sub(1) as usize)
            .map(|i| vec![i])
            .ok_or_else(|| format!("shift {} was never commanded", shift_name(s.from, s.to))),
        None => {
            let forward: Vec<&T> = items
                .iter()
                .filter(|i| {
                    let (from, to) = gears(i);
                    from >= 1 && to >= 1
                })
                .collect();
            if forward.is_empty() {
                Err("no shift between forward gears in the trace to judge".into())
            } else {
                Ok(forward)
            }
        }
    }
}

/// The `occurrence`-th (1-based) shift from -> to.
pub fn select(shifts: &[ShiftEvent], from: i8, to: i8, occurrence: u32) -> Option<&ShiftEvent> {
    shifts
        .iter()
        .filter(|s| s.from == from && s.to == to)
        .nth(occurrence.saturating_sub(1) as usize)
}
