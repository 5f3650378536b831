//! The closed set of check kinds and the keys each one takes (besides `name` and `kind`).

use crate::case::raw::CHECK_KEYS;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    ShiftOccurs,
    ShiftTime,
    Phases,
    PhaseAgreement,
    SpeedRatio,
    Flare,
    TieUp,
    PeakJerk,
    PeakAccel,
    FinalGear,
    Signal,
    Dtc,
    ShiftSpeed,
    RatioProgress,
    TorqueExcursion,
}

/// A kind's name in case files and its keys.
#[derive(Debug)]
pub(crate) struct KindDef {
    pub kind: Kind,
    pub name: &'static str,
    pub keys: &'static [&'static str],
}

const SHIFT: [&str; 3] = ["from", "to", "occurrence"];

pub(crate) const KINDS: &[KindDef] = &[
    KindDef {
        kind: Kind::ShiftOccurs,
        name: "shift_occurs",
        keys: &[SHIFT[0], SHIFT[1], SHIFT[2], "window_s"],
    },
    KindDef {
        kind: Kind::ShiftTime,
        name: "shift_time",
        keys: &[SHIFT[0], SHIFT[1], SHIFT[2], "max_s"],
    },
    KindDef {
        kind: Kind::Phases,
        name: "phases",
        keys: &[
            SHIFT[0],
            SHIFT[1],
            SHIFT[2],
            "order",
            "fill_s",
            "torque_s",
            "inertia_s",
            "end_s",
        ],
    },
    KindDef {
        kind: Kind::PhaseAgreement,
        name: "phase_agreement",
        keys: &[SHIFT[0], SHIFT[1], SHIFT[2], "tolerance_ms"],
    },
    KindDef {
        kind: Kind::SpeedRatio,
        name: "speed_ratio",
        keys: &["tolerance_pct", "window_s", "min_toss_rpm"],
    },
    KindDef {
        kind: Kind::Flare,
        name: "flare",
        keys: &[SHIFT[0], SHIFT[1], SHIFT[2], "max_rpm"],
    },
    KindDef {
        kind: Kind::TieUp,
        name: "tie_up",
        keys: &[SHIFT[0], SHIFT[1], SHIFT[2], "max_nm"],
    },
    KindDef {
        kind: Kind::PeakJerk,
        name: "peak_jerk",
        keys: &["max_mps3", "window_s"],
    },
    KindDef {
        kind: Kind::PeakAccel,
        name: "peak_accel",
        keys: &["max_mps2", "window_s"],
    },
    KindDef {
        kind: Kind::FinalGear,
        name: "final_gear",
        keys: &["gear"],
    },
    KindDef {
        kind: Kind::Signal,
        name: "signal",
        keys: &["signal", "min", "max", "mode", "window_s"],
    },
    KindDef {
        kind: Kind::Dtc,
        name: "dtc",
        keys: &["code", "set", "window_s"],
    },
    KindDef {
        kind: Kind::ShiftSpeed,
        name: "shift_speed",
        keys: &[SHIFT[0], SHIFT[1], SHIFT[2], "min_kph", "max_kph"],
    },
    KindDef {
        kind: Kind::RatioProgress,
        name: "ratio_progress",
        keys: &[SHIFT[0], SHIFT[1], SHIFT[2], "max_reversal_pct"],
    },
    KindDef {
        kind: Kind::TorqueExcursion,
        name: "torque_excursion",
        keys: &[SHIFT[0], SHIFT[1], SHIFT[2], "max_swell_pct", "max_dip_pct"],
    },
];

/// Looks a kind up by name.
pub(crate) fn find(name: &str) -> Option<&'static KindDef> {
    KINDS.iter().find(|k| k.name == name)
}

/// The names of all kinds.
pub(crate) fn names() -> impl Iterator<Item = &'static str> {
    KINDS.iter().map(|k| k.name)
}

/// The keys to list for an unknown key: `name`, `kind` and the kind's keys when the kind is
/// known, else every check key.
pub(crate) fn expected_keys(kind: Option<&str>) -> Vec<&'static str> {
    match kind.and_then(find) {
        Some(def) => ["name", "kind"]
            .into_iter()
            .chain(def.keys.iter().copied())
            .collect(),
        None => CHECK_KEYS.to_vec(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinds_cover_exactly_the_raw_check_keys() {
        let mut keys: Vec<&str> = KINDS
            .iter()
            .flat_map(|k| k.keys.iter().copied())
            .chain(["name", "kind"])
            .collect();
        keys.sort_unstable();
        keys.dedup();
        let mut all = CHECK_KEYS.to_vec();
        all.sort_unstable();
        assert_eq!(keys, all);
    }
}
