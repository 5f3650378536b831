//! Tolerance bands of a comparison: how far a metric may move between two runs before it
//! counts, and which way is worse. Defaults per metric (the shift figures of
//! [`crate::checks::shift_metrics`] and each check kind's value as `check.KIND`), overridden
//! by a tolerance file for every case or for one case, and by a case file's own
//! `[tolerances]` (between the two: a tolerance file's band for the case beats it, it beats
//! the file's band for every case):
//!
//! ```toml
//! [metrics.flare_rpm]            # every case
//! abs = 50.0                     # rpm
//! rel = 0.2                      # of the baseline's value
//! [cases."kickdown-5-3".metrics.shift_time_s]
//! abs = 0.1
//! ```
//!
//! A value moves out of its band when `|candidate - baseline| > max(abs, rel * |baseline|)`.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::toml_source::{Located, SourceText};

/// Which way a metric gets worse.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Worse {
    /// Any move out of the band is a regression (a calibration that moved).
    Either,
    /// Only a rise is a regression; a fall out of the band is an improvement.
    Higher,
}

/// One band.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Band {
    #[serde(default)]
    pub abs: f64,
    #[serde(default)]
    pub rel: f64,
}

/// What a band's `abs` or `rel` must be, as the errors say it.
pub const BAND_VALUE_EXPECTED: &str = "a finite number >= 0";

/// Whether `v` can be a band's `abs` or `rel`.
pub fn band_value_ok(v: f64) -> bool {
    v.is_finite() && v >= 0.0
}

/// The error for a metric name this bench does not know, found `place` (" in [tolerances]",
/// or nothing): the known ones and the nearest; tolerance files and case files say it alike.
pub fn unknown_metric(metric: &str, place: &str) -> String {
    format!(
        "unknown metric `{metric}`{place}; expected one of: {}{}",
        metric_names().join(", "),
        crate::case::suggest::did_you_mean(metric, metric_names())
    )
}

impl Band {
    /// Whether both sides are finite and >= 0.
    pub fn is_valid(&self) -> bool {
        band_value_ok(self.abs) && band_value_ok(self.rel)
    }

    /// The allowed move from `baseline`.
    pub fn allowed(&self, baseline: f64) -> f64 {
        self.abs.max(self.rel * baseline.abs())
    }

    /// The band as written in reports.
    pub fn describe(&self, unit: &str) -> String {
        match (self.abs > 0.0, self.rel > 0.0) {
            (true, true) => format!("+/- max({} {unit}, {} %)", self.abs, self.rel * 100.0),
            (true, false) => format!("+/- {} {unit}", self.abs),
            (false, true) => format!("+/- {} %", self.rel * 100.0),
            (false, false) => "exact".into(),
        }
    }
}

/// The built-in bands: (metric, abs, rel, which way is worse).
const DEFAULTS: &[(&str, f64, f64, Worse)] = &[
    ("command_s", 0.1, 0.0, Worse::Either),
    ("vehicle_speed_kph_at_command", 1.0, 0.03, Worse::Either),
    ("throttle_pct_at_command", 2.0, 0.0, Worse::Either),
    ("toss_rpm_at_command", 30.0, 0.03, Worse::Either),
    ("shift_time_s", 0.05, 0.1, Worse::Either),
    ("fill_phase_s", 0.03, 0.15, Worse::Either),
    ("torque_phase_s", 0.03, 0.15, Worse::Either),
    ("inertia_phase_s", 0.03, 0.15, Worse::Either),
    ("flare_rpm", 30.0, 0.2, Worse::Higher),
    ("tie_up_nm", 20.0, 0.2, Worse::Higher),
    ("ratio_reversal_pct", 2.0, 0.0, Worse::Higher),
    ("output_torque_before_nm", 20.0, 0.1, Worse::Either),
    ("output_torque_after_nm", 20.0, 0.1, Worse::Either),
    ("output_torque_dip_nm", 25.0, 0.2, Worse::Higher),
    ("output_torque_swell_nm", 25.0, 0.2, Worse::Higher),
    ("peak_jerk_mps3", 1.0, 0.2, Worse::Higher),
    ("peak_accel_mps2", 0.2, 0.1, Worse::Either),
    ("check.shift_occurs", 0.1, 0.0, Worse::Either),
    ("check.shift_time", 0.05, 0.1, Worse::Higher),
    ("check.phase_agreement", 0.01, 0.2, Worse::Higher),
    ("check.speed_ratio", 0.5, 0.2, Worse::Higher),
    ("check.flare", 30.0, 0.2, Worse::Higher),
    ("check.tie_up", 20.0, 0.2, Worse::Higher),
    ("check.peak_jerk", 1.0, 0.2, Worse::Higher),
    ("check.peak_accel", 0.2, 0.1, Worse::Higher),
    ("check.final_gear", 0.0, 0.0, Worse::Either),
    ("check.dtc", 0.1, 0.0, Worse::Either),
    ("check.signal", 0.0, 0.05, Worse::Either),
    ("check.shift_speed", 1.0, 0.03, Worse::Either),
    ("check.ratio_progress", 2.0, 0.0, Worse::Higher),
    ("check.torque_excursion", 10.0, 0.0, Worse::Higher),
];

/// The band of a metric nobody named (a check kind added later): 5 %.
const FALLBACK: Band = Band {
    abs: 0.0,
    rel: 0.05,
};

/// Every band of a comparison.
#[derive(Debug, Clone, Default)]
pub struct Tolerances {
    everywhere: BTreeMap<String, Band>,
    per_case: BTreeMap<String, BTreeMap<String, Band>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    #[serde(default)]
    metrics: BTreeMap<String, Band>,
    #[serde(default)]
    cases: BTreeMap<String, CaseFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CaseFile {
    #[serde(default)]
    metrics: BTreeMap<String, Band>,
}

/// Whether `metric` is one this bench knows (a default exists for it).
pub fn known(metric: &str) -> bool {
    DEFAULTS.iter().any(|d| d.0 == metric)
}

/// The metric names a tolerance file may use.
pub fn metric_names() -> Vec<&'static str> {
    DEFAULTS.iter().map(|d| d.0).collect()
}

impl Tolerances {
    /// Reads a tolerance file; an unknown metric, a negative band or a wrong type is an
    /// error at its line and column.
    pub fn load(path: &Path) -> Result<Tolerances, Located> {
        let src = SourceText::read(path, "tolerance file")?;
        Self::parse(&src)
    }

    pub fn parse(src: &SourceText) -> Result<Tolerances, Located> {
        let file: File = src.deserialize()?;
        let check = |key: &[&str], metrics: &BTreeMap<String, Band>| -> Result<(), Located> {
            for (name, band) in metrics {
                let path: Vec<&str> = key.iter().copied().chain([name.as_str()]).collect();
                let at = src.key_path_offset(&path).unwrap_or(0);
                if !known(name) {
                    return Err(src.at(at, unknown_metric(name, "")));
                }
                if !band.is_valid() {
                    return Err(src.at(
                        at,
                        format!("`{name}`: abs and rel must each be {BAND_VALUE_EXPECTED}"),
                    ));
                }
            }
            Ok(())
        };
        check(&["metrics"], &file.metrics)?;
        for (case, c) in &file.cases {
            check(&["cases", case, "metrics"], &c.metrics)?;
        }
        Ok(Tolerances {
            everywhere: file.metrics,
            per_case: file
                .cases
                .into_iter()
                .map(|(k, v)| (k, v.metrics))
                .collect(),
        })
    }

    /// The band of `metric` in `case`, and which way is worse. `case_file` holds the bands
    /// of the case file's own `[tolerances]`: this file's band for the case comes first,
    /// then the case file's, then this file's band for every case, then the default.
    pub fn band(
        &self,
        case: &str,
        metric: &str,
        case_file: &BTreeMap<String, Band>,
    ) -> (Band, Worse) {
        let default = DEFAULTS.iter().find(|d| d.0 == metric);
        let worse = default.map_or(Worse::Either, |d| d.3);
        let band = self
            .per_case
            .get(case)
            .and_then(|m| m.get(metric))
            .or_else(|| case_file.get(metric))
            .or_else(|| self.everywhere.get(metric))
            .copied()
            .or_else(|| default.map(|d| Band { abs: d.1, rel: d.2 }))
            .unwrap_or(FALLBACK);
        (band, worse)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Tolerances, Located> {
        Tolerances::parse(&SourceText::new(Path::new("t.toml"), text))
    }

    #[test]
    fn a_case_band_beats_the_file_band_which_beats_the_default() {
        let t = parse(
            "[metrics.flare_rpm]\nabs = 50.0\n[cases.\"kd\".metrics.flare_rpm]\nabs = 80.0\n",
        )
        .unwrap();
        let none = BTreeMap::new();
        assert_eq!(t.band("kd", "flare_rpm", &none).0.abs, 80.0);
        assert_eq!(t.band("other", "flare_rpm", &none).0.abs, 50.0);
        assert_eq!(t.band("other", "tie_up_nm", &none).0.abs, 20.0);
        assert_eq!(t.band("other", "tie_up_nm", &none).1, Worse::Higher);
        assert_eq!(t.band("x", "check.new_kind", &none).0, FALLBACK);
    }

    #[test]
    fn a_case_files_own_band_sits_between_the_files_case_band_and_its_every_case_band() {
        let t = parse(
            "[metrics.flare_rpm]\nabs = 50.0\n[cases.\"kd\".metrics.flare_rpm]\nabs = 80.0\n",
        )
        .unwrap();
        let own: BTreeMap<String, Band> = [
            (
                "flare_rpm".to_string(),
                Band {
                    abs: 65.0,
                    rel: 0.0,
                },
            ),
            ("tie_up_nm".to_string(), Band { abs: 5.0, rel: 0.1 }),
        ]
        .into();
        assert_eq!(t.band("kd", "flare_rpm", &own).0.abs, 80.0);
        assert_eq!(t.band("other", "flare_rpm", &own).0.abs, 65.0);
        assert_eq!(
            t.band("other", "tie_up_nm", &own).0,
            Band { abs: 5.0, rel: 0.1 }
        );
        assert_eq!(
            Tolerances::default().band("x", "tie_up_nm", &own).0.abs,
            5.0
        );
    }

    #[test]
    fn an_unknown_metric_is_located() {
        let e = parse("[metrics.flair_rpm]\nabs = 5.0\n").unwrap_err();
        let text = e.to_string();
        assert!(
            text.contains("t.toml:1:") && text.contains("unknown metric `flair_rpm`"),
            "{text}"
        );
        let e = parse("[metrics.flare_rpm]\nabs = -5.0\n").unwrap_err();
        assert!(e.to_string().contains(">= 0"), "{e}");
    }

    #[test]
    fn the_allowed_move_is_the_larger_of_the_two() {
        let b = Band { abs: 1.0, rel: 0.1 };
        assert_eq!(b.allowed(5.0), 1.0);
        assert_eq!(b.allowed(-50.0), 5.0);
    }
}
