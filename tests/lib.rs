//! Shared helpers for the workspace tests: where the bundled cases live.

use std::path::PathBuf;

/// The repository's `cases/` directory.
pub fn cases_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../cases")
}

pub mod fuzz;
pub mod other_car;
pub mod recording_gen;

/// Runs libtest-mimic trials, or, when `skip` gives a reason (a tool or a kernel feature
/// the tests need is missing), prints "skipped: <reason>" and reports every trial as
/// ignored: never as passed.
pub fn run_or_skip(trials: Vec<libtest_mimic::Trial>, skip: Option<String>) -> ! {
    let args = libtest_mimic::Arguments::from_args();
    let trials = match skip {
        Some(reason) => {
            println!("skipped: {reason}");
            trials
                .into_iter()
                .map(|t| t.with_ignored_flag(true))
                .collect()
        }
        None => trials,
    };
    libtest_mimic::run(&args, trials).exit()
}
