//! `shiftbench compare`: a candidate run's results store against a baseline's.

use std::path::PathBuf;
use std::process::ExitCode;

use harness::compare::junit::write_comparison_junit;
use harness::compare::summary::summary_text;
use harness::compare::{compare, Tolerances};
use harness::report::check_writable;
use harness::store::load_store;

use crate::common::{fail, INVALID_INPUT};

/// Compare a candidate run with a baseline run (both written by `run --results DIR`): status
/// changes, every check's value and every shift's figures against tolerance bands, each shift
/// type's figures side by side. Exit 0 no regression, 1 a regression, 2 bad input.
#[derive(clap::Args)]
pub struct Args {
    /// The baseline's results store (the previous release).
    baseline: PathBuf,
    /// The candidate's results store (the release under test).
    candidate: PathBuf,
    /// Tolerance bands that replace the built-in ones, for every case or per case (TOML:
    /// `[metrics.flare_rpm] abs = 50.0, rel = 0.2`, `[cases."NAME".metrics.X]`).
    #[arg(long, value_name = "FILE")]
    tolerances: Option<PathBuf>,
    /// Write the comparison as JUnit XML here (a test case per case, failed on a regression).
    #[arg(long, value_name = "FILE")]
    junit: Option<PathBuf>,
}

pub fn main(a: Args) -> ExitCode {
    let tol = match &a.tolerances {
        Some(p) => match Tolerances::load(p) {
            Ok(t) => t,
            Err(e) => return fail(INVALID_INPUT, e),
        },
        None => Tolerances::default(),
    };
    if let Some(path) = &a.junit {
        if let Err(e) = check_writable(path) {
            return fail(
                INVALID_INPUT,
                format!("cannot write JUnit report {}: {e}", path.display()),
            );
        }
    }
    let (baseline, candidate) = match (load_store(&a.baseline), load_store(&a.candidate)) {
        (Ok(b), Ok(c)) => (b, c),
        (Err(e), _) | (_, Err(e)) => return fail(INVALID_INPUT, e),
    };
    let c = compare(&baseline, &candidate, &tol);
    print!("{}", summary_text(&c));
    if let Some(path) = &a.junit {
        if let Err(e) = write_comparison_junit(&c, path) {
            return fail(
                INVALID_INPUT,
                format!("cannot write JUnit report {}: {e}", path.display()),
            );
        }
    }
    if c.regressions().next().is_some() {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}
