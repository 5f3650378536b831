//! `shiftbench merge`: the partial reports of a CI job matrix (`run --partition`) joined.

use std::path::PathBuf;
use std::process::ExitCode;

use harness::report::{check_writable, merge_junit, write_atomic};
use harness::store::merge::merge_stores;

use crate::common::{fail, INVALID_INPUT};

/// Join the JUnit reports or results stores of the parts of a partitioned run (`run
/// --partition hash:K/N`): one report, or one store, for the whole suite. Exit 0, or 2 on bad
/// input.
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    what: What,
}

#[derive(clap::Subcommand)]
enum What {
    /// JUnit reports: every suite under one root, the totals summed.
    Junit {
        /// The merged report.
        #[arg(short, long)]
        out: PathBuf,
        /// The parts' reports.
        #[arg(required = true)]
        parts: Vec<PathBuf>,
    },
    /// Results stores: every case's record and traces in one new store (the same TCM in
    /// every part; a case in two parts is an error).
    Results {
        /// The merged store (absent, empty or an earlier store).
        #[arg(short, long)]
        out: PathBuf,
        /// The parts' stores.
        #[arg(required = true)]
        parts: Vec<PathBuf>,
    },
}

pub fn main(a: Args) -> ExitCode {
    match a.what {
        What::Junit { out, parts } => {
            if let Err(e) = check_writable(&out) {
                return fail(
                    INVALID_INPUT,
                    format!("cannot write {}: {e}", out.display()),
                );
            }
            let mut texts = Vec::new();
            for p in &parts {
                match std::fs::read_to_string(p) {
                    Ok(t) => texts.push((p.display().to_string(), t)),
                    Err(e) => {
                        return fail(INVALID_INPUT, format!("{}: cannot read: {e}", p.display()))
                    }
                }
            }
            match merge_junit(&texts) {
                Ok(xml) => match write_atomic(&out, xml.as_bytes()) {
                    Ok(()) => {
                        println!("merged {} reports into {}", parts.len(), out.display());
                        ExitCode::SUCCESS
                    }
                    Err(e) => fail(
                        INVALID_INPUT,
                        format!("cannot write {}: {e}", out.display()),
                    ),
                },
                Err(e) => fail(INVALID_INPUT, e),
            }
        }
        What::Results { out, parts } => match merge_stores(&parts, &out) {
            Ok(run) => {
                println!(
                    "merged {} stores into {}: {} cases, {} passed, {} failed, {} errors",
                    parts.len(),
                    out.display(),
                    run.cases.len(),
                    run.passed,
                    run.failed,
                    run.errors
                );
                ExitCode::SUCCESS
            }
            Err(e) => fail(INVALID_INPUT, e),
        },
    }
}
