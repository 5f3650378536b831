//! What several subcommands share: printing errors, exit codes, loading cases, the number of
//! worker threads, the signal map and the TCM choice as arguments.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;

use harness::can_bench::defaults::load_signal_map;
use harness::can_bench::signal_map::SignalMap;
use harness::run::suite::{load_full_suite, FullSuite, SuiteError};

/// Exit status of invalid input.
pub const INVALID_INPUT: u8 = 2;

/// Prints every error (`error: ...`) and returns the invalid-input exit code.
pub fn invalid(errors: impl IntoIterator<Item = impl std::fmt::Display>) -> ExitCode {
    for e in errors {
        eprintln!("error: {e}");
    }
    ExitCode::from(INVALID_INPUT)
}

/// Prints `error: {e}` and returns `code`.
pub fn fail(code: u8, e: impl std::fmt::Display) -> ExitCode {
    eprintln!("error: {e}");
    ExitCode::from(code)
}

/// The exit of an estimate (`what`: "the fit", "the diagnosis") that could not be made: bad
/// input, 2, when the recording at `data` cannot carry it; 1 otherwise.
pub fn estimation_failed(
    what: &str,
    data: &Path,
    e: &harness::estimation::EstimationError,
) -> ExitCode {
    match e {
        harness::estimation::EstimationError::Data(why) => {
            fail(INVALID_INPUT, format!("{}: {why}", data.display()))
        }
        _ => fail(1, format!("{what} failed: {e}")),
    }
}

/// [`load_cases`] with the tractor's cases and their powertrain descriptions.
pub fn load_full(paths: &[PathBuf]) -> Result<FullSuite, ExitCode> {
    load_full_suite(paths).map_err(suite_error)
}

fn suite_error(e: SuiteError) -> ExitCode {
    match e {
        SuiteError::Files(errors) => {
            let code = invalid(&errors.0);
            eprintln!("{} error(s); nothing was run", errors.0.len());
            code
        }
        no_cases @ SuiteError::NoCases(_) => invalid([no_cases]),
    }
}

/// Worker threads when not told: every core.
pub fn default_jobs() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// The signal map at `path`, or the built-in one.
pub fn signal_map(path: Option<&Path>) -> Result<Arc<SignalMap>, ExitCode> {
    load_signal_map(path).map_err(|e| invalid(e.0))
}

/// The tractor signal map at `path`, or the bench's own; its errors printed (exit 2).
pub fn tractor_signal_map(
    path: Option<&Path>,
) -> Result<Arc<harness::tractor::signal_map::TractorSignalMap>, ExitCode> {
    use harness::tractor::signal_map::TractorSignalMap;
    match path {
        Some(p) => TractorSignalMap::load(p)
            .map(Arc::new)
            .map_err(|e| invalid(e.0)),
        None => Ok(TractorSignalMap::built_in()),
    }
}
