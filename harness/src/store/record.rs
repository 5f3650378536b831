//! The records of a results store, as JSON: the run and one record per case. Fields are
//! only ever added (a reader of this format ignores what it does not know).

use std::path::Path;

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::case::model::Case;
use crate::checks::shift_metrics::ShiftMetrics;
use crate::result::{CaseResult, CheckResult, Verdict};

/// `run.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    pub format: String,
    pub bench_version: String,
    /// The TCM as given (`reference`, `reference:late-release`, `bus:URL`).
    pub tcm: String,
    /// What the TCM says it is, where it says so (none yet for the in-process TCM).
    #[serde(default)]
    pub tcm_identity: Option<String>,
    pub host: String,
    pub started_utc: String,
    pub finished_utc: String,
    /// The signal that stopped the run early, if one did.
    #[serde(default)]
    pub interrupted_by_signal: Option<i32>,
    pub vehicles: Vec<FileHash>,
    pub cases: Vec<CaseEntry>,
    pub passed: usize,
    pub failed: usize,
    pub errors: usize,
}

/// A file and its SHA-256 (hex), `None` when it could not be read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FileHash {
    pub path: String,
    pub sha256: Option<String>,
}

/// One case in `run.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseEntry {
    pub name: String,
    pub file: String,
    pub file_sha256: Option<String>,
    /// `pass`, `fail` or `error`.
    pub verdict: String,
    /// The case record, relative to the store.
    pub record: String,
    /// The trace files (CSV, MDF 4, the candump log of a bus run), relative to the store.
    #[serde(default)]
    pub traces: Vec<String>,
}

/// `cases/<case>.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseRecord {
    pub name: String,
    pub file: String,
    pub file_sha256: Option<String>,
    pub vehicle: String,
    pub tcm: String,
    pub verdict: String,
    pub error: Option<String>,
    pub step_s: f64,
    pub sim_duration_s: f64,
    pub wall_time_s: f64,
    pub checks: Vec<CheckRecord>,
    pub shifts: Vec<ShiftMetrics>,
    pub faults: Vec<FaultRecord>,
    pub dtcs: Option<String>,
    /// The real-time line of a paced run.
    pub real_time: Option<String>,
    /// The outcomes of the attempts before the recorded one (`--retries`).
    #[serde(default)]
    pub earlier_attempts: Vec<String>,
    /// Passed on a retry.
    #[serde(default)]
    pub flaky: bool,
    /// The case file's own `[tolerances]` for `compare`, by metric.
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub tolerances: std::collections::BTreeMap<String, crate::compare::tolerance::Band>,
}

/// One check of a case record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CheckRecord {
    pub name: String,
    pub kind: String,
    pub passed: bool,
    pub measured: String,
    pub limit: String,
    pub detail: String,
    /// The unrounded measured number and its unit, when the check measured one.
    pub value: Option<f64>,
    pub unit: Option<String>,
}

/// A break-out-box fault of the case and when it acted.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FaultRecord {
    pub pin: String,
    pub kind: String,
    pub from_s: f64,
    /// `None`: to the end of the case.
    pub until_s: Option<f64>,
    pub pattern: String,
}

/// What the store keeps of a case besides its result: the case's name and file, the
/// vehicle file (or the tractor's powertrain description) it ran on, its faults and its own
/// tolerances.
#[derive(Debug, Clone, PartialEq)]
pub struct StoredCase {
    pub name: String,
    pub source: std::path::PathBuf,
    pub vehicle: std::path::PathBuf,
    pub faults: Vec<FaultRecord>,
    pub tolerances: std::collections::BTreeMap<String, crate::compare::tolerance::Band>,
}

impl StoredCase {
    pub fn of_case(case: &Case) -> StoredCase {
        StoredCase {
            name: case.name.clone(),
            source: case.source.clone(),
            vehicle: case.vehicle.clone(),
            faults: case
                .faults
                .iter()
                .map(|f| {
                    FaultRecord::of(f.pin.name(), f.kind.name(), f.from_s, f.until_s, &f.pattern)
                })
                .collect(),
            tolerances: case.tolerances.clone(),
        }
    }

    pub fn of_tractor(case: &crate::tractor::TractorCase) -> StoredCase {
        StoredCase {
            name: case.name.clone(),
            source: case.source.clone(),
            vehicle: case.powertrain.clone(),
            faults: case
                .faults
                .iter()
                .map(|f| {
                    FaultRecord::of(f.pin.name(), f.kind.name(), f.from_s, f.until_s, &f.pattern)
                })
                .collect(),
            tolerances: Default::default(),
        }
    }
}

impl FaultRecord {
    /// The record of a fault on `pin` of `kind` over `[from_s, until_s)` with its contact
    /// `pattern`.
    pub fn of(
        pin: &str,
        kind: &str,
        from_s: f64,
        until_s: f64,
        pattern: &fault_injection::Pattern,
    ) -> FaultRecord {
        FaultRecord {
            pin: pin.into(),
            kind: kind.into(),
            from_s,
            until_s: until_s.is_finite().then_some(until_s),
            pattern: format!("{pattern:?}"),
        }
    }
}

/// `pass`, `fail` or `error`.
pub fn verdict_name(v: Verdict) -> &'static str {
    match v {
        Verdict::Pass => "pass",
        Verdict::Fail => "fail",
        Verdict::Error => "error",
    }
}

/// The SHA-256 of a file, hex; `None` when it cannot be read.
pub fn sha256_of(path: &Path) -> Option<String> {
    let bytes = std::fs::read(path).ok()?;
    let digest = Sha256::digest(&bytes);
    Some(digest.iter().map(|b| format!("{b:02x}")).collect())
}

impl CheckRecord {
    pub fn of(c: &CheckResult) -> CheckRecord {
        CheckRecord {
            name: c.name.clone(),
            kind: c.kind.to_string(),
            passed: c.passed,
            measured: c.measured.clone(),
            limit: c.limit.clone(),
            detail: c.detail.clone(),
            value: c.value.map(|q| q.value).filter(|v| v.is_finite()),
            unit: c.value.map(|q| q.unit.to_string()),
        }
    }
}

impl CaseRecord {
    /// The record of `result`, the run of `case` (the case gives the faults).
    pub fn of(result: &CaseResult, case: &StoredCase, file_sha256: Option<String>) -> CaseRecord {
        CaseRecord {
            name: result.case_name.clone(),
            file: result.source.display().to_string(),
            file_sha256,
            vehicle: result.vehicle.clone(),
            tcm: result.tcm.clone(),
            verdict: verdict_name(result.verdict()).into(),
            error: result.error.clone(),
            step_s: result.step_s,
            sim_duration_s: result.sim_duration_s,
            wall_time_s: result.wall_time_s,
            checks: result.checks.iter().map(CheckRecord::of).collect(),
            shifts: result.shifts.clone(),
            faults: case.faults.clone(),
            dtcs: result.dtcs.clone(),
            real_time: result.real_time.as_ref().map(|r| r.describe()),
            earlier_attempts: result.earlier_attempts.clone(),
            flaky: result.flaky(),
            tolerances: case.tolerances.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sha256_of_a_file_is_the_standard_one() {
        let dir = crate::report::test_support::TestDir::new("sha");
        let p = dir.path().join("abc");
        std::fs::write(&p, "abc").unwrap();
        assert_eq!(
            sha256_of(&p).unwrap(),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
        assert_eq!(sha256_of(&dir.path().join("missing")), None);
    }
}
