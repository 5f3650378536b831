//! `shiftbench report`: a results store as one static HTML file.

use std::path::PathBuf;
use std::process::ExitCode;

use harness::compare::{compare, Tolerances};
use harness::report::{check_writable, write_atomic};
use harness::store::load_store;

use crate::common::{fail, INVALID_INPUT};

/// Write a results store (`run --results DIR`) as one HTML file that opens offline: the
/// summary with filters, every case's checks, shifts and trace plots (shifts and fault
/// windows shaded); with --compare, each case's findings against the baseline and the two
/// releases overlaid. Exit 0, or 2 on bad input.
#[derive(clap::Args)]
pub struct Args {
    /// The results store.
    results: PathBuf,
    /// A baseline results store to compare with.
    #[arg(long, value_name = "BASELINE")]
    compare: Option<PathBuf>,
    /// Tolerance bands for the comparison (as `shiftbench compare --tolerances`).
    #[arg(long, value_name = "FILE")]
    tolerances: Option<PathBuf>,
    /// The HTML file.
    #[arg(short, long)]
    out: PathBuf,
}

pub fn main(a: Args) -> ExitCode {
    if let Err(e) = check_writable(&a.out) {
        return fail(
            INVALID_INPUT,
            format!("cannot write {}: {e}", a.out.display()),
        );
    }
    let store = match load_store(&a.results) {
        Ok(s) => s,
        Err(e) => return fail(INVALID_INPUT, e),
    };
    let tol = match &a.tolerances {
        Some(p) => match Tolerances::load(p) {
            Ok(t) => t,
            Err(e) => return fail(INVALID_INPUT, e),
        },
        None => Tolerances::default(),
    };
    let baseline = match a.compare.as_deref().map(load_store).transpose() {
        Ok(b) => b,
        Err(e) => return fail(INVALID_INPUT, e),
    };
    let comparison = baseline.as_ref().map(|b| compare(b, &store, &tol));
    let html =
        match harness::html_report::render(&store, baseline.as_ref().zip(comparison.as_ref())) {
            Ok(h) => h,
            Err(e) => return fail(INVALID_INPUT, e),
        };
    match write_atomic(&a.out, html.as_bytes()) {
        Ok(()) => {
            println!(
                "{}: {} cases, {} bytes",
                a.out.display(),
                store.cases.len(),
                html.len()
            );
            ExitCode::SUCCESS
        }
        Err(e) => fail(
            INVALID_INPUT,
            format!("cannot write {}: {e}", a.out.display()),
        ),
    }
}
