//! `shiftbench check`: cases and their vehicle files validated, nothing run.

use std::path::PathBuf;
use std::process::ExitCode;

use crate::common::load_full;

/// Validate cases and their vehicle files (and the tractor's cases and powertrain
/// descriptions) without running them; exit 0 valid, 2 invalid.
#[derive(clap::Args)]
pub struct Args {
    /// Case files or directories.
    #[arg(required = true)]
    paths: Vec<PathBuf>,
}

pub fn main(a: Args) -> ExitCode {
    match load_full(&a.paths) {
        Ok(suite) => {
            if suite.tractor.is_empty() {
                println!("{} cases valid", suite.cases.len());
            } else {
                println!(
                    "{} cases valid ({} of them the tractor's)",
                    suite.cases.len() + suite.tractor.len(),
                    suite.tractor.len()
                );
            }
            ExitCode::SUCCESS
        }
        Err(code) => code,
    }
}
