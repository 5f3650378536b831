//! Shared fixtures for the reporter tests: a self-removing scratch directory and a mixed set
//! of case results (pass, fail, error across two case files).

use std::path::{Path, PathBuf};

use crate::result::{CaseResult, CheckResult};

/// A fresh directory under the system temp dir, removed (with its content) on drop.
pub struct TestDir(tempfile::TempDir);

impl TestDir {
    pub fn new(tag: &str) -> Self {
        let dir = tempfile::Builder::new()
            .prefix(&format!("shiftbench-report-{tag}-"))
            .tempdir()
            .expect("create test dir");
        TestDir(dir)
    }

    pub fn path(&self) -> &Path {
        self.0.path()
    }
}

pub fn check(name: &str, kind: &'static str, passed: bool, detail: &str) -> CheckResult {
    CheckResult {
        name: name.to_string(),
        kind,
        passed,
        measured: if passed { "0.62 s" } else { "1.10 s" }.to_string(),
        limit: "<= 0.80 s".to_string(),
        detail: detail.to_string(),
        value: Some(crate::result::Quantity {
            value: if passed { 0.62 } else { 1.10 },
            unit: "s",
        }),
    }
}

pub fn case(name: &str, source: &str, checks: Vec<CheckResult>, error: Option<&str>) -> CaseResult {
    CaseResult {
        case_name: name.to_string(),
        source: PathBuf::from(source),
        tcm: "reference".to_string(),
        vehicle: "vehicles/midsize.toml".to_string(),
        step_s: 0.001,
        sim_duration_s: 12.0,
        wall_time_s: 0.25,
        checks,
        error: error.map(str::to_string),
        real_time: None,
        dtcs: None,
        shifts: Vec::new(),
        earlier_attempts: Vec::new(),
        tcm_identity: None,
    }
}

/// Four results: two from `cases/upshift.toml` (pass, fail), two from
/// `cases/downshift.toml` (pass, error).
pub fn mixed_results() -> Vec<CaseResult> {
    vec![
        case(
            "upshift[tft_c=-20,throttle_pct=15]",
            "cases/upshift.toml",
            vec![check("time", "shift_time", true, "")],
            None,
        ),
        case(
            "upshift-1-2-heavy",
            "cases/upshift.toml",
            vec![
                check("time", "shift_time", true, ""),
                check("no_flare", "flare", false, "flare: turbine overshoot"),
                check("tieup", "tie_up", false, "tie-up during torque phase"),
            ],
            None,
        ),
        case(
            "kickdown-6-3",
            "cases/downshift.toml",
            vec![check("time", "shift_time", true, "")],
            None,
        ),
        case(
            "coastdown",
            "cases/downshift.toml",
            vec![],
            Some("plant diverged at t=3.2 s"),
        ),
    ]
}
