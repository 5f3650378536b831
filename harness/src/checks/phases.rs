//! Phase intervals of a shift from the plant-derived instants: which phase started when and
//! how long it lasted, in the order the plant went through them.
//!
//! Upshifts and power-off downshifts (the on-coming takes torque before the speed changes):
//! fill = command -> torque onset, torque = onset -> inertia start, inertia = inertia start ->
//! sync, end = sync -> on-coming at full pressure. Power-on downshifts (the speed changes
//! first): fill = command -> inertia start, inertia = inertia start -> sync, torque = sync ->
//! off-going release (or on-coming onset if later), end = that -> on-coming at full pressure.

use crate::case::model::Phase;
use crate::checks::shifts::ShiftEvent;

/// One phase: start and end row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseSpan {
    pub phase: Phase,
    pub start: usize,
    pub end: usize,
}

/// The plant's phases of a shift in the order the plant went through them (which of the two
/// orders above follows from whether the torque onset came before the inertia start), or
/// the name of the instant that is missing.
pub fn plant_phases(ev: &ShiftEvent) -> Result<Vec<PhaseSpan>, &'static str> {
    let p = &ev.plant;
    let onset = p
        .torque_onset
        .ok_or("on-coming torque onset (the on-coming element never carried torque)")?;
    let inertia = p
        .inertia_start
        .ok_or("inertia phase start (TISS never left the old ratio line)")?;
    let sync = p
        .sync
        .ok_or("synchronous ratio (TISS never reached the new ratio line)")?;
    let end = p
        .end
        .ok_or("end of the end phase (on-coming pressure never settled)")?;
    let spans = if onset <= inertia {
        vec![
            PhaseSpan {
                phase: Phase::Fill,
                start: ev.cmd,
                end: onset,
            },
            PhaseSpan {
                phase: Phase::Torque,
                start: onset,
                end: inertia,
            },
            PhaseSpan {
                phase: Phase::Inertia,
                start: inertia,
                end: sync,
            },
            PhaseSpan {
                phase: Phase::End,
                start: sync,
                end: end.max(sync),
            },
        ]
    } else {
        let release = p.offgoing_release.unwrap_or(sync).max(onset).max(sync);
        vec![
            PhaseSpan {
                phase: Phase::Fill,
                start: ev.cmd,
                end: inertia,
            },
            PhaseSpan {
                phase: Phase::Inertia,
                start: inertia,
                end: sync,
            },
            PhaseSpan {
                phase: Phase::Torque,
                start: sync,
                end: release,
            },
            PhaseSpan {
                phase: Phase::End,
                start: release,
                end: end.max(release),
            },
        ]
    };
    Ok(spans)
}

/// One instant as the TCM published it and as the plant shows it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InstantPair {
    pub what: &'static str,
    pub tcm: Option<usize>,
    pub plant: usize,
}

/// The instants to compare for agreement.
pub fn agreement_pairs(ev: &ShiftEvent) -> Result<Vec<InstantPair>, &'static str> {
    let spans = plant_phases(ev)?;
    let start = |ph: Phase| {
        spans
            .iter()
            .find(|s| s.phase == ph)
            .map(|s| s.start)
            .expect("all four phases")
    };
    let last_end = spans.last().map(|s| s.end).expect("four phases");
    let t = &ev.tcm;
    Ok(vec![
        InstantPair {
            what: "torque phase start",
            tcm: t.torque,
            plant: start(Phase::Torque),
        },
        InstantPair {
            what: "inertia phase start",
            tcm: t.inertia,
            plant: start(Phase::Inertia),
        },
        InstantPair {
            what: "end phase start",
            tcm: t.end,
            plant: start(Phase::End),
        },
        InstantPair {
            what: "shift finish",
            tcm: t.finish,
            plant: last_end,
        },
        InstantPair {
            what: "shift begin flag",
            tcm: t.shift_begin,
            plant: start(Phase::Inertia),
        },
        InstantPair {
            what: "SYR flag",
            tcm: t.syr,
            plant: ev.plant.sync.expect("sync present when phases are"),
        },
    ])
}
