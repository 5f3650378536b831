//! Two results stores side by side: per case the verdict, every check's status and value and
//! every shift's figures, each move held against its tolerance band; per shift type the
//! figures' distributions. A finding is a regression (the candidate is worse or a calibrated
//! figure moved), an improvement, or a note (a case file changed, a new case).

use std::collections::BTreeMap;

use super::tolerance::{Tolerances, Worse};
use crate::store::{CaseRecord, Store};

/// What a finding means for the candidate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Severity {
    Regression,
    Improvement,
    Note,
}

/// One difference between the runs.
#[derive(Debug, Clone, PartialEq)]
pub struct Finding {
    pub severity: Severity,
    pub case: String,
    /// What moved: `verdict`, `check `NAME``, `shift 1->2 #1`.
    pub subject: String,
    /// The metric (`vehicle_speed_kph_at_command`, `check.flare`), empty for a status.
    pub metric: String,
    pub baseline: Option<f64>,
    pub candidate: Option<f64>,
    pub unit: String,
    /// The band the move was held against, as written.
    pub band: String,
    pub message: String,
}

/// A case's place in the comparison.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CaseStatus {
    Both,
    /// Only in the candidate.
    New,
    /// Only in the baseline.
    Missing,
}

/// One figure of one shift type over every case: count, median, min, max.
#[derive(Debug, Clone, PartialEq)]
pub struct Spread {
    pub count: usize,
    pub median: f64,
    pub min: f64,
    pub max: f64,
}

/// A shift type's figures in both runs.
#[derive(Debug, Clone, PartialEq)]
pub struct Distribution {
    pub shift: String,
    /// (metric, baseline, candidate).
    pub figures: Vec<(&'static str, Option<Spread>, Option<Spread>)>,
}

/// The comparison of two stores.
#[derive(Debug, Clone)]
pub struct Comparison {
    pub baseline_tcm: String,
    pub candidate_tcm: String,
    pub cases: Vec<(String, CaseStatus)>,
    pub findings: Vec<Finding>,
    pub distributions: Vec<Distribution>,
}

impl Comparison {
    pub fn regressions(&self) -> impl Iterator<Item = &Finding> {
        self.findings
            .iter()
            .filter(|f| f.severity == Severity::Regression)
    }

    /// The findings of one case.
    pub fn of_case<'a>(&'a self, case: &'a str) -> impl Iterator<Item = &'a Finding> + 'a {
        self.findings.iter().filter(move |f| f.case == case)
    }
}

/// The figures the distributions show, per shift type.
const SPREAD_FIGURES: &[&str] = &[
    "vehicle_speed_kph_at_command",
    "shift_time_s",
    "flare_rpm",
    "tie_up_nm",
    "peak_jerk_mps3",
];

/// The unit a metric's name ends in (`vehicle_speed_kph_at_command`: km/h).
pub fn unit_of(metric: &str) -> &'static str {
    crate::signals::unit_of_name(metric.trim_end_matches("_at_command"))
}

/// Compares `candidate` with `baseline`.
pub fn compare(baseline: &Store, candidate: &Store, tol: &Tolerances) -> Comparison {
    let mut findings = Vec::new();
    let mut cases = Vec::new();
    let by_name = |s: &Store| -> BTreeMap<String, usize> {
        s.cases
            .iter()
            .enumerate()
            .map(|(i, c)| (c.name.clone(), i))
            .collect()
    };
    let (base_ix, cand_ix) = (by_name(baseline), by_name(candidate));
    for b in &baseline.cases {
        match cand_ix.get(&b.name) {
            Some(&i) => {
                cases.push((b.name.clone(), CaseStatus::Both));
                compare_case(b, &candidate.cases[i], tol, &mut findings);
            }
            None => {
                cases.push((b.name.clone(), CaseStatus::Missing));
                findings.push(status(
                    Severity::Regression,
                    &b.name,
                    "case",
                    "missing from the candidate run (the baseline ran it)".into(),
                ));
            }
        }
    }
    for c in &candidate.cases {
        if !base_ix.contains_key(&c.name) {
            cases.push((c.name.clone(), CaseStatus::New));
            let (severity, how) = if c.verdict == "pass" {
                (Severity::Note, "passes")
            } else {
                (Severity::Regression, "does not pass")
            };
            findings.push(status(
                severity,
                &c.name,
                "case",
                format!("new in the candidate run; it {how} ({})", c.verdict),
            ));
        }
    }
    Comparison {
        baseline_tcm: baseline.run.tcm.clone(),
        candidate_tcm: candidate.run.tcm.clone(),
        cases,
        findings,
        distributions: distributions(baseline, candidate),
    }
}

fn status(severity: Severity, case: &str, subject: &str, message: String) -> Finding {
    Finding {
        severity,
        case: case.to_string(),
        subject: subject.to_string(),
        metric: String::new(),
        baseline: None,
        candidate: None,
        unit: String::new(),
        band: String::new(),
        message,
    }
}

fn compare_case(b: &CaseRecord, c: &CaseRecord, tol: &Tolerances, out: &mut Vec<Finding>) {
    let name = &b.name;
    if b.file_sha256 != c.file_sha256 {
        out.push(status(
            Severity::Note,
            name,
            "case file",
            "the case file differs between the runs (its SHA-256 changed)".into(),
        ));
    }
    if c.flaky {
        out.push(status(
            Severity::Note,
            name,
            "verdict",
            format!(
                "flaky: passed on a retry ({})",
                c.earlier_attempts.join("; ")
            ),
        ));
    }
    if b.verdict != c.verdict {
        let severity = match (b.verdict.as_str(), c.verdict.as_str()) {
            ("pass", _) => Severity::Regression,
            (_, "pass") => Severity::Improvement,
            // fail <-> error: the candidate could not even run, or now runs and fails.
            (_, "error") => Severity::Regression,
            _ => Severity::Note,
        };
        let why = c
            .error
            .as_ref()
            .map(|e| format!(": {e}"))
            .unwrap_or_default();
        out.push(status(
            severity,
            name,
            "verdict",
            format!("{} -> {}{why}", b.verdict, c.verdict),
        ));
    }
    for bc in &b.checks {
        let Some(cc) = c.checks.iter().find(|x| x.name == bc.name) else {
            out.push(status(
                Severity::Note,
                name,
                &format!("check `{}`", bc.name),
                "not in the candidate run".into(),
            ));
            continue;
        };
        let subject = format!("check `{}`", bc.name);
        match (bc.passed, cc.passed) {
            (true, false) => out.push(status(
                Severity::Regression,
                name,
                &subject,
                format!(
                    "new failure: measured {} against {}; {}",
                    cc.measured, cc.limit, cc.detail
                ),
            )),
            (false, true) => out.push(status(
                Severity::Improvement,
                name,
                &subject,
                format!("fixed: measured {} against {}", cc.measured, cc.limit),
            )),
            _ => {}
        }
        if let (Some(x), Some(y)) = (bc.value, cc.value) {
            let metric = format!("check.{}", bc.kind);
            let unit = cc.unit.clone().unwrap_or_default();
            if let Some(f) = moved(c, &subject, &metric, x, y, &unit, tol) {
                out.push(f);
            }
        }
    }
    compare_shifts(b, c, tol, out);
}

/// A finding when `y` is out of `metric`'s band around `x`, in the candidate's record `c`
/// (whose case file may hold bands of its own).
fn moved(
    c: &CaseRecord,
    subject: &str,
    metric: &str,
    x: f64,
    y: f64,
    unit: &str,
    tol: &Tolerances,
) -> Option<Finding> {
    let case = c.name.as_str();
    let (band, worse) = tol.band(case, metric, &c.tolerances);
    let delta = y - x;
    if delta.abs() <= band.allowed(x) || (x.is_nan() && y.is_nan()) {
        return None;
    }
    let severity = match worse {
        Worse::Either => Severity::Regression,
        Worse::Higher if delta > 0.0 => Severity::Regression,
        Worse::Higher => Severity::Improvement,
    };
    let rel = if x.abs() > 1e-12 {
        format!(" ({:+.1} %)", 100.0 * delta / x.abs())
    } else {
        String::new()
    };
    Some(Finding {
        severity,
        case: case.to_string(),
        subject: subject.to_string(),
        metric: metric.to_string(),
        baseline: Some(x),
        candidate: Some(y),
        unit: unit.to_string(),
        band: band.describe(unit),
        message: format!(
            "{metric} {} -> {} {unit}{rel}, band {}",
            short(x),
            short(y),
            band.describe(unit)
        ),
    })
}

/// A number as reports write it: 4 significant digits or so.
pub fn short(v: f64) -> String {
    if v.abs() < 5e-7 {
        return "0".into();
    }
    if !v.is_finite() {
        return format!("{v}");
    }
    let digits = (3 - v.abs().log10().floor() as i32).clamp(0, 6) as usize;
    format!("{v:.digits$}")
}

/// A shift's numeric figures by name (the record's fields that carry a unit).
fn figures(s: &crate::checks::shift_metrics::ShiftMetrics) -> Vec<(String, f64)> {
    let Ok(serde_json::Value::Object(map)) = serde_json::to_value(s) else {
        return Vec::new();
    };
    map.into_iter()
        .filter(|(k, _)| super::tolerance::known(k))
        .filter_map(|(k, v)| v.as_f64().map(|x| (k, x)))
        .collect()
}

fn compare_shifts(b: &CaseRecord, c: &CaseRecord, tol: &Tolerances, out: &mut Vec<Finding>) {
    let name = &b.name;
    let key = |s: &crate::checks::shift_metrics::ShiftMetrics| (s.shift.clone(), s.occurrence);
    for bs in &b.shifts {
        let subject = format!("shift {} #{}", bs.shift, bs.occurrence);
        let Some(cs) = c.shifts.iter().find(|x| key(x) == key(bs)) else {
            // A run that did not finish has no shifts; its verdict already says so.
            if c.verdict != "error" {
                out.push(status(
                    Severity::Regression,
                    name,
                    &subject,
                    format!(
                        "no longer happens (the baseline commanded it at {} s)",
                        short(bs.command_s)
                    ),
                ));
            }
            continue;
        };
        let theirs = figures(cs);
        for (metric, x) in figures(bs) {
            if let Some(&(_, y)) = theirs.iter().find(|(m, _)| *m == metric) {
                if let Some(f) = moved(c, &subject, &metric, x, y, unit_of(&metric), tol) {
                    out.push(f);
                }
            }
        }
    }
    for cs in &c.shifts {
        if !b.shifts.iter().any(|x| key(x) == key(cs)) {
            out.push(status(
                Severity::Regression,
                name,
                &format!("shift {} #{}", cs.shift, cs.occurrence),
                format!(
                    "new: commanded at {} s at {} km/h, {} % pedal (the baseline had no such shift)",
                    short(cs.command_s),
                    short(cs.vehicle_speed_kph_at_command),
                    short(cs.throttle_pct_at_command)
                ),
            ));
        }
    }
}

fn spread(mut v: Vec<f64>) -> Option<Spread> {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let median = if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    };
    Some(Spread {
        count: n,
        median,
        min: v[0],
        max: v[n - 1],
    })
}

fn distributions(baseline: &Store, candidate: &Store) -> Vec<Distribution> {
    // Upshifts by their gear, then downshifts from the top, then garage shifts.
    let mut types: Vec<(i8, i8, String)> = Vec::new();
    for s in baseline
        .cases
        .iter()
        .chain(&candidate.cases)
        .flat_map(|c| &c.shifts)
    {
        if !types.iter().any(|t| t.2 == s.shift) {
            types.push((s.from, s.to, s.shift.clone()));
        }
    }
    let order = |&(from, to, _): &(i8, i8, String)| {
        let group = if from < 1 || to < 1 {
            2
        } else if to > from {
            0
        } else {
            1
        };
        (group, if group == 1 { -from } else { from }, -to)
    };
    types.sort_by_key(order);
    let types = types.into_iter().map(|t| t.2);
    // Every shift's figures once per store, then read per type and metric.
    let table = |store: &Store| -> Vec<(String, Vec<(String, f64)>)> {
        store
            .cases
            .iter()
            .flat_map(|c| &c.shifts)
            .map(|s| (s.shift.clone(), figures(s)))
            .collect()
    };
    let (base_table, cand_table) = (table(baseline), table(candidate));
    let values = |table: &[(String, Vec<(String, f64)>)], shift: &str, metric: &str| -> Vec<f64> {
        table
            .iter()
            .filter(|(s, _)| s == shift)
            .filter_map(|(_, f)| f.iter().find(|(m, _)| m == metric).map(|x| x.1))
            .collect()
    };
    types
        .map(|shift| Distribution {
            figures: SPREAD_FIGURES
                .iter()
                .map(|&m| {
                    (
                        m,
                        spread(values(&base_table, &shift, m)),
                        spread(values(&cand_table, &shift, m)),
                    )
                })
                .collect(),
            shift,
        })
        .collect()
}
