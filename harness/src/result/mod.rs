//! Results of running cases: per check and per case. The public contract between the runner,
//! the checks and every reporter (summary table, JUnit).

use std::path::PathBuf;

pub mod real_time;

pub use real_time::RealTimeStats;

/// Outcome of one check.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckResult {
    /// The check's name from the case file.
    pub name: String,
    /// The check's kind as written in the case file (`shift_time`, `flare`, ...).
    pub kind: &'static str,
    pub passed: bool,
    /// What was measured, with unit (`0.62 s`, `143 rpm`, `not found`).
    pub measured: String,
    /// The limit it was held against, with unit (`<= 0.80 s`, `[0.10, 0.40] s`).
    pub limit: String,
    /// A sentence explaining a failure (names the effect: "flare", "tie-up", ...); may be
    /// empty on a pass.
    pub detail: String,
    /// The measured number behind `measured`, unrounded, in its unit (what a comparison of
    /// two runs holds against a tolerance); `None` when nothing was measured.
    pub value: Option<Quantity>,
}

/// A number and its unit as the user reads it (`s`, `rpm`, `N m`, `m/s^3`, `%`, `gear`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quantity {
    pub value: f64,
    pub unit: &'static str,
}

/// Overall verdict of a case.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    Pass,
    /// At least one check failed.
    Fail,
    /// The case could not run to the end (plant diverged, bench error); not a TCM verdict.
    Error,
}

/// Outcome of one case (one matrix point).
#[derive(Debug, Clone)]
pub struct CaseResult {
    pub case_name: String,
    /// The case file.
    pub source: PathBuf,
    /// TCM under test, as given on the command line (`reference`, `reference:late-release`).
    pub tcm: String,
    /// Vehicle file.
    pub vehicle: String,
    pub step_s: f64,
    /// Simulated time actually run.
    pub sim_duration_s: f64,
    /// Wall-clock time of the run (plant, TCM, checks).
    pub wall_time_s: f64,
    pub checks: Vec<CheckResult>,
    /// Set when the case could not complete, or ran in real time with too many overruns (an
    /// invalid bench run); checks are then empty, partial or not a verdict on the TCM.
    pub error: Option<String>,
    /// Loop jitter and overruns of a real-time run.
    pub real_time: Option<RealTimeStats>,
    /// The DTCs the TCM set and when, and limp home (`None` when it set none).
    pub dtcs: Option<String>,
    /// What each shift of the run measured (empty when the case did not run to its end).
    pub shifts: Vec<crate::checks::shift_metrics::ShiftMetrics>,
    /// The outcomes of the attempts before this one (`--retries`), one line each; empty when
    /// the first attempt is the result.
    pub earlier_attempts: Vec<String>,
    /// What the TCM reported about itself over UDS before the case (part number, software
    /// version, serial number); `None` when it could not be asked.
    pub tcm_identity: Option<String>,
}

/// The TCM identities the cases of a run read, distinct, in order (`; ` between two: a TCM
/// replaced mid-run); `None` when no case could ask.
pub fn run_tcm_identity(results: &[CaseResult]) -> Option<String> {
    let mut seen: Vec<&str> = Vec::new();
    for id in results.iter().filter_map(|r| r.tcm_identity.as_deref()) {
        if !seen.contains(&id) {
            seen.push(id);
        }
    }
    (!seen.is_empty()).then(|| seen.join("; "))
}

impl CaseResult {
    /// The result of a case before it has run: who and what, nothing measured.
    pub fn unrun(
        case_name: &str,
        source: &std::path::Path,
        tcm: &str,
        vehicle: &std::path::Path,
        step_s: f64,
    ) -> CaseResult {
        CaseResult {
            case_name: case_name.to_string(),
            source: source.to_path_buf(),
            tcm: tcm.to_string(),
            vehicle: vehicle.display().to_string(),
            step_s,
            sim_duration_s: 0.0,
            wall_time_s: 0.0,
            checks: Vec::new(),
            error: None,
            real_time: None,
            dtcs: None,
            shifts: Vec::new(),
            earlier_attempts: Vec::new(),
            tcm_identity: None,
        }
    }

    /// Passed on a retry after failing: a flaky case.
    pub fn flaky(&self) -> bool {
        !self.earlier_attempts.is_empty() && self.verdict() == Verdict::Pass
    }

    /// One line for a later report of this attempt: `fail: CHECK, CHECK` or `error: ...`.
    pub fn attempt_line(&self) -> String {
        match self.verdict() {
            Verdict::Pass => "pass".into(),
            Verdict::Fail => {
                let failed: Vec<&str> = self
                    .checks
                    .iter()
                    .filter(|c| !c.passed)
                    .map(|c| c.name.as_str())
                    .collect();
                format!("fail: {}", failed.join(", "))
            }
            Verdict::Error => format!("error: {}", self.error.as_deref().unwrap_or_default()),
        }
    }

    pub fn verdict(&self) -> Verdict {
        if self.error.is_some() {
            Verdict::Error
        } else if self.checks.iter().all(|c| c.passed) {
            Verdict::Pass
        } else {
            Verdict::Fail
        }
    }
}
