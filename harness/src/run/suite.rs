//! Running many cases: vehicle files loaded once each, cases spread over worker threads,
//! results collected in case order, traces written per case as they finish.

use std::collections::BTreeMap;
use std::panic::AssertUnwindSafe;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use plant::VehicleParams;

use super::case_run::{run_case_stoppable, DEFAULT_STEP_S};
use super::tcm_spec::TcmSpec;
use crate::case::model::Case;
use crate::report::{trace_file_name, write_atomic, write_trace_csv, write_trace_mdf, Progress};
use crate::result::CaseResult;
use crate::toml_source::{LoadErrors, Located, SourceText};
use crate::vehicle_file::load_vehicle;

/// How to run a suite.
#[derive(Debug, Clone)]
pub struct SuiteOptions {
    pub tcm: TcmSpec,
    /// The `--tcm` text, for reports.
    pub tcm_name: String,
    pub jobs: usize,
    /// Where each case's trace (and candump log) is written as it finishes: `--trace-dir`,
    /// a results store's `traces/`, or both.
    pub trace_dirs: Vec<PathBuf>,
    /// Which files a trace is written as.
    pub trace_format: TraceFormat,
    pub progress: bool,
    /// Set from outside to stop: no further case starts, and on a second signal the running
    /// ones stop too ([`super::interrupt`]).
    pub interrupt: super::interrupt::Interrupt,
    /// Wall-clock time a case may take before it is stopped and reported as timed out.
    pub case_timeout: Option<std::time::Duration>,
    /// Times a case that does not pass is run again (`--retries`); one that passes on a
    /// retry is flaky.
    pub retries: u32,
}

/// The files of a case's trace.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TraceFormat {
    /// `<case>.csv`.
    #[default]
    Csv,
    /// `<case>.mf4` (ASAM MDF 4).
    Mf4,
    /// Both.
    Both,
    /// No trace file (a results store of records only).
    None,
}

impl TraceFormat {
    pub const NAMES: &'static [&'static str] = &["csv", "mf4", "both", "none"];

    pub fn parse(s: &str) -> Option<TraceFormat> {
        Some(match s {
            "csv" => TraceFormat::Csv,
            "mf4" => TraceFormat::Mf4,
            "both" => TraceFormat::Both,
            "none" => TraceFormat::None,
            _ => return None,
        })
    }

    fn csv(self) -> bool {
        matches!(self, TraceFormat::Csv | TraceFormat::Both)
    }

    fn mf4(self) -> bool {
        matches!(self, TraceFormat::Mf4 | TraceFormat::Both)
    }
}

/// Why a suite could not be loaded.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SuiteError {
    /// Problems in case or vehicle files, each located.
    #[error(transparent)]
    Files(#[from] LoadErrors),
    /// The paths hold no case file.
    #[error("no cases found in {0}")]
    NoCases(String),
}

/// Cases and the vehicles they name, keyed by vehicle path.
pub type Loaded = (Vec<Case>, BTreeMap<PathBuf, VehicleParams>);

/// Loads and validates the cases under `paths` and every vehicle file they name. Every
/// problem is one located message; no cases at all is a problem too.
pub fn load_suite(paths: &[PathBuf]) -> Result<Loaded, SuiteError> {
    let cases = crate::case::load_paths(paths).map_err(LoadErrors)?;
    if cases.is_empty() {
        return Err(no_cases(paths));
    }
    let vehicles = load_vehicles(&cases)?;
    Ok((cases, vehicles))
}

/// A suite of the cars' cases and the tractor's, with the vehicle files and powertrain
/// descriptions they name (each loaded once).
#[derive(Debug, Clone)]
pub struct FullSuite {
    pub cases: Vec<Case>,
    pub vehicles: BTreeMap<PathBuf, VehicleParams>,
    pub tractor: Vec<crate::tractor::TractorCase>,
    pub powertrains: BTreeMap<PathBuf, plant::powertrain::Powertrain>,
}

/// [`load_suite`] with the tractor's cases (files whose `[case]` names a `powertrain`).
pub fn load_full_suite(paths: &[PathBuf]) -> Result<FullSuite, SuiteError> {
    let walked = crate::case::load_all_paths(paths).map_err(LoadErrors)?;
    if walked.cases.is_empty() && walked.tractor.is_empty() {
        return Err(no_cases(paths));
    }
    let vehicles = load_vehicles(&walked.cases);
    let mut powertrains = BTreeMap::new();
    let mut errors = vehicles.as_ref().err().map_or(Vec::new(), |e| e.0.clone());
    for c in &walked.tractor {
        if powertrains.contains_key(&c.powertrain) {
            continue;
        }
        match crate::vehicle_file::load_powertrain(&c.powertrain) {
            Ok(pt) => {
                powertrains.insert(c.powertrain.clone(), pt);
            }
            Err(found) => extend_unique(&mut errors, found),
        }
    }
    match vehicles {
        Ok(vehicles) if errors.is_empty() => Ok(FullSuite {
            cases: walked.cases,
            vehicles,
            tractor: walked.tractor,
            powertrains,
        }),
        _ => Err(SuiteError::Files(LoadErrors(errors))),
    }
}

/// Every vehicle file the cases name, parsed and validated; errors name file, line, column.
pub fn load_vehicles(cases: &[Case]) -> Result<BTreeMap<PathBuf, VehicleParams>, LoadErrors> {
    let mut out = BTreeMap::new();
    let mut errors = Vec::new();
    for c in cases {
        if out.contains_key(&c.vehicle) {
            continue;
        }
        match load_vehicle(&c.vehicle) {
            Ok(v) => {
                out.insert(c.vehicle.clone(), v);
            }
            Err(found) => extend_unique(&mut errors, found),
        }
    }
    for c in cases {
        if let Some(v) = out.get(&c.vehicle) {
            if let Some(e) = step_too_long(c, v) {
                errors.push(e);
            }
        }
    }
    if errors.is_empty() {
        Ok(out)
    } else {
        Err(LoadErrors(errors))
    }
}

/// "no cases found in" the paths.
fn no_cases(paths: &[PathBuf]) -> SuiteError {
    SuiteError::NoCases(
        paths
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", "),
    )
}

/// Adds the errors of `found` that `errors` does not hold yet (two cases naming one broken
/// file report it once).
fn extend_unique(errors: &mut Vec<Located>, found: LoadErrors) {
    for e in found.0 {
        if !errors.contains(&e) {
            errors.push(e);
        }
    }
}

/// A located error when case `c`'s plant step is longer than its vehicle `v` is stable at
/// (at the case's `step_ms`, or at its file when it takes the default step).
fn step_too_long(c: &Case, v: &VehicleParams) -> Option<Located> {
    let step_s = c.step_s.unwrap_or(DEFAULT_STEP_S);
    let longest = plant::stability::longest_stable_step_s(v);
    if step_s <= longest {
        return None;
    }
    let message = format!(
        "a plant step of {} ms is too long for {}: its axle spring and damper are stable up to \
         {:.3} ms (set step_ms at most that, or check driveline.axle_damping_nms_per_rad)",
        step_s * 1e3,
        c.vehicle.display(),
        longest * 1e3
    );
    Some(match SourceText::read(&c.source, "case file") {
        Ok(src) => {
            let at = src.key_offset("case.step_ms").unwrap_or(0);
            src.at(at, message)
        }
        Err(_) => Located::whole_file(&c.source, message),
    })
}

/// Runs every case; returns results in case order. A trace that cannot be written turns
/// its case into an error verdict (nothing is silently lost).
pub fn run_suite(
    cases: &[Case],
    vehicles: &BTreeMap<PathBuf, VehicleParams>,
    opts: &SuiteOptions,
) -> Vec<CaseResult> {
    let progress = opts.progress.then(|| Progress::new(cases.len()));
    let results = on_workers(cases, opts, |case| {
        let vehicle = &vehicles[&case.vehicle];
        let (mut result, mut run) = with_retries(opts, || run_isolated(case, vehicle, opts));
        let stopped = |e: &String| e.starts_with(super::interrupt::STOPPED);
        if result.error.as_ref().is_some_and(stopped) {
            run = None; // a trace cut short is not written as the case's trace
        }
        if let Some((trace, bus_log)) = run.filter(|_| opts.trace_format != TraceFormat::None) {
            for dir in &opts.trace_dirs {
                let written = write_trace(dir, &case.name, &trace, &bus_log, opts.trace_format);
                if let Err(e) = written {
                    add_error(
                        &mut result,
                        format!("cannot write trace into {}: {e}", dir.display()),
                    );
                }
            }
        }
        if let Some(p) = &progress {
            p.finished(&result);
        }
        result
    });
    if let Some(p) = &progress {
        p.done();
    }
    results
        .into_iter()
        .zip(cases)
        .map(|(r, case)| r.unwrap_or_else(|| not_run(case, opts)))
        .collect()
}

/// Runs `work` on every case on the suite's worker threads (one for a TCM on a bus: it
/// serves one case at a time), each taking the next case when it is free and none starting
/// once a signal came; the results in case order, `None` for a case that did not run.
pub(crate) fn on_workers<C: Sync, R: Send>(
    cases: &[C],
    opts: &SuiteOptions,
    work: impl Fn(&C) -> R + Sync,
) -> Vec<Option<R>> {
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<R>>> = Mutex::new((0..cases.len()).map(|_| None).collect());
    let jobs = if opts.tcm.is_shared() {
        1
    } else {
        opts.jobs.clamp(1, cases.len().max(1))
    };
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| loop {
                if opts.interrupt.signal().is_some() {
                    break;
                }
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(case) = cases.get(i) else { break };
                let r = work(case);
                results.lock().expect("no worker panicked holding the lock")[i] = Some(r);
            });
        }
    });
    results.into_inner().expect("workers finished")
}

/// The first attempt's outcome, or a later one's (`--retries`) while it does not pass; the
/// attempts before it in its result.
pub(crate) fn with_retries<X>(
    opts: &SuiteOptions,
    attempt: impl Fn() -> (CaseResult, X),
) -> (CaseResult, X) {
    let (mut result, mut run) = attempt();
    let mut earlier = Vec::new();
    while result.verdict() != crate::result::Verdict::Pass
        && earlier.len() < opts.retries as usize
        && opts.interrupt.signal().is_none()
    {
        earlier.push(result.attempt_line());
        (result, run) = attempt();
    }
    result.earlier_attempts = earlier;
    (result, run)
}

/// Adds `msg` to a result's error (after one it has).
pub(crate) fn add_error(result: &mut CaseResult, msg: String) {
    result.error = Some(match result.error.take() {
        Some(prev) => format!("{prev}; {msg}"),
        None => msg,
    });
}

/// What a panic said.
pub(crate) fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// The result of a case an interruption kept from running.
fn not_run(case: &Case, opts: &SuiteOptions) -> CaseResult {
    error_result(case, opts, super::interrupt::NOT_RUN.to_string())
}

/// A result with no checks and `error`.
fn error_result(case: &Case, opts: &SuiteOptions, error: String) -> CaseResult {
    CaseResult {
        error: Some(error),
        ..CaseResult::unrun(
            &case.name,
            &case.source,
            &opts.tcm_name,
            &case.vehicle,
            case.step_s.unwrap_or(DEFAULT_STEP_S),
        )
    }
}

/// Runs one case; a panic inside it (a bench bug) becomes that case's error verdict instead
/// of taking the suite and its reports down.
fn run_isolated(
    case: &Case,
    vehicle: &VehicleParams,
    opts: &SuiteOptions,
) -> (CaseResult, Option<(crate::trace::Trace, Vec<String>)>) {
    let run = std::panic::catch_unwind(AssertUnwindSafe(|| {
        let limits = super::interrupt::Limits {
            interrupt: opts.interrupt.clone(),
            case_timeout: opts.case_timeout,
        };
        run_case_stoppable(case, vehicle, &opts.tcm, &opts.tcm_name, &limits)
    }));
    match run {
        Ok(run) => (run.result, Some((run.trace, run.bus_log))),
        Err(payload) => {
            let what = panic_text(payload.as_ref());
            let error = format!("internal error (bench bug, please report): {what}");
            (error_result(case, opts, error), None)
        }
    }
}

/// The case's trace (CSV, MDF 4 or both) and, for a TCM over a bus, its candump log next to
/// it (`<case>.candump.log`), each written to a temporary file and renamed.
fn write_trace(
    dir: &Path,
    case_name: &str,
    trace: &crate::trace::Trace,
    bus_log: &[String],
    format: TraceFormat,
) -> std::io::Result<()> {
    let csv = dir.join(trace_file_name(case_name));
    if format.csv() {
        write_trace_csv(trace, &csv)?;
    }
    if format.mf4() {
        write_trace_mdf(trace, &csv.with_extension("mf4"))?;
    }
    if !bus_log.is_empty() {
        let mut text = bus_log.join("\n");
        text.push('\n');
        write_atomic(&csv.with_extension("candump.log"), text.as_bytes())?;
    }
    Ok(())
}
