//! The loosely typed shape of a case file, as serde reads it: every key optional, values
//! spanned for error locations, numbers possibly `"$variable"`s. Semantic rules (required
//! keys, ranges, which keys go together) are checked later, by the validators.
//!
//! Each struct has a key list next to it; the document reader uses the lists to report every
//! unknown key itself (serde's `deny_unknown_fields` stops at the first).

use serde::Deserialize;
use toml::Spanned;

use crate::case::value::{GearValue, Num};

/// A number (or variable) with its span.
pub(crate) type SNum = Spanned<Num>;
/// A list of numbers such as a window `[start, end]`.
pub(crate) type SNumList = Spanned<Vec<SNum>>;
/// A string with its span.
pub(crate) type SStr = Spanned<String>;

/// The top-level tables.
pub(crate) const TOP_KEYS: &[&str] = &[
    "case",
    "initial",
    "timeline",
    "fault",
    "check",
    "matrix",
    "tolerances",
];

/// `[case]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawCase {
    pub name: Option<SStr>,
    pub description: Option<SStr>,
    pub vehicle: Option<SStr>,
    pub duration_s: Option<SNum>,
    pub step_ms: Option<SNum>,
    pub tags: Option<Vec<SStr>>,
}

pub(crate) const CASE_KEYS: &[&str] = &[
    "name",
    "description",
    "vehicle",
    "duration_s",
    "step_ms",
    "tags",
];

/// `[initial]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawInitial {
    pub speed_kph: Option<SNum>,
    pub gear: Option<SNum>,
    pub prndl: Option<SStr>,
    pub tft_c: Option<SNum>,
    pub grade_pct: Option<SNum>,
    pub throttle_pct: Option<SNum>,
}

pub(crate) const INITIAL_KEYS: &[&str] = &[
    "speed_kph",
    "gear",
    "prndl",
    "tft_c",
    "grade_pct",
    "throttle_pct",
];

/// One `[[fault]]` on the break-out box.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawFault {
    pub pin: Option<SStr>,
    pub kind: Option<SStr>,
    pub to: Option<SStr>,
    pub from_s: Option<SNum>,
    pub until_s: Option<SNum>,
    pub period_s: Option<SNum>,
    pub on_s: Option<SNum>,
    pub slot_s: Option<SNum>,
    pub duty: Option<SNum>,
    pub seed: Option<SNum>,
}

pub(crate) const FAULT_KEYS: &[&str] = &[
    "pin", "kind", "to", "from_s", "until_s", "period_s", "on_s", "slot_s", "duty", "seed",
];

/// One `[[timeline]]` entry.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawEvent {
    pub at_s: Option<SNum>,
    pub when: Option<SStr>,
    pub delay_s: Option<SNum>,
    pub set: Option<SStr>,
    pub ramp: Option<SStr>,
    pub lever: Option<SStr>,
    pub engine: Option<SStr>,
    pub uds: Option<SStr>,
    pub value: Option<SNum>,
    pub to: Option<SNum>,
    pub over_s: Option<SNum>,
    pub profile: Option<SStr>,
    pub points: Option<Spanned<Vec<Spanned<Vec<SNum>>>>>,
}

pub(crate) const EVENT_KEYS: &[&str] = &[
    "at_s", "when", "delay_s", "set", "ramp", "lever", "engine", "uds", "value", "to", "over_s",
    "profile", "points",
];

/// One `[[check]]`: the union of every kind's keys.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawCheck {
    pub name: Option<SStr>,
    pub kind: Option<SStr>,
    pub from: Option<Spanned<GearValue>>,
    pub to: Option<Spanned<GearValue>>,
    pub occurrence: Option<SNum>,
    pub window_s: Option<SNumList>,
    pub max_s: Option<SNum>,
    pub order: Option<Spanned<Vec<SStr>>>,
    pub fill_s: Option<SNumList>,
    pub torque_s: Option<SNumList>,
    pub inertia_s: Option<SNumList>,
    pub end_s: Option<SNumList>,
    pub tolerance_ms: Option<SNum>,
    pub tolerance_pct: Option<SNum>,
    pub min_toss_rpm: Option<SNum>,
    pub max_rpm: Option<SNum>,
    pub max_nm: Option<SNum>,
    pub max_mps3: Option<SNum>,
    pub max_mps2: Option<SNum>,
    pub gear: Option<Spanned<GearValue>>,
    pub signal: Option<SStr>,
    pub min: Option<SNum>,
    pub max: Option<SNum>,
    pub mode: Option<SStr>,
    pub code: Option<SStr>,
    pub set: Option<Spanned<bool>>,
    pub min_kph: Option<SNum>,
    pub max_kph: Option<SNum>,
    pub max_reversal_pct: Option<SNum>,
    pub max_swell_pct: Option<SNum>,
    pub max_dip_pct: Option<SNum>,
}

pub(crate) const CHECK_KEYS: &[&str] = &[
    "name",
    "kind",
    "from",
    "to",
    "occurrence",
    "window_s",
    "max_s",
    "order",
    "fill_s",
    "torque_s",
    "inertia_s",
    "end_s",
    "tolerance_ms",
    "tolerance_pct",
    "min_toss_rpm",
    "max_rpm",
    "max_nm",
    "max_mps3",
    "max_mps2",
    "gear",
    "signal",
    "min",
    "max",
    "mode",
    "code",
    "set",
    "min_kph",
    "max_kph",
    "max_reversal_pct",
    "max_swell_pct",
    "max_dip_pct",
];

#[cfg(test)]
mod tests {
    use super::*;

    /// The fields serde knows for `T`, read from its unknown-field error.
    fn serde_fields<T: for<'de> Deserialize<'de>>() -> Vec<String> {
        let message = match toml::from_str::<T>("zzz_not_a_field = 1") {
            Ok(_) => String::new(),
            Err(e) => e.message().to_string(),
        };
        let expected = message.split("expected").nth(1).unwrap_or_default();
        expected
            .split('`')
            .skip(1)
            .step_by(2)
            .map(str::to_string)
            .collect()
    }

    fn sorted(keys: &[&str]) -> Vec<String> {
        let mut v: Vec<String> = keys.iter().map(|k| k.to_string()).collect();
        v.sort();
        v
    }

    #[test]
    fn key_lists_match_the_structs() {
        let check = |mut fields: Vec<String>, keys: &[&str]| {
            fields.sort();
            assert_eq!(fields, sorted(keys));
        };
        check(serde_fields::<RawCase>(), CASE_KEYS);
        check(serde_fields::<RawInitial>(), INITIAL_KEYS);
        check(serde_fields::<RawEvent>(), EVENT_KEYS);
        check(serde_fields::<RawCheck>(), CHECK_KEYS);
    }
}
