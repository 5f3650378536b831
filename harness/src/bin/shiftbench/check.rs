//! `shiftbench check`: cases and their vehicle files validated, nothing run.

use std::path::PathBuf;
use std::process::ExitCode;

use crate::common::load_cases;

/// Validate cases and their vehicle files without running them; exit 0 valid, 2 invalid.
#[derive(clap::Args)]
pub struct Args {
    /// Case files or directories.
    #[arg(required = true)]
    paths: Vec<PathBuf>,
}

pub fn main(a: Args) -> ExitCode {
    match load_cases(&a.paths) {
        Ok((cases, _)) => {
            println!("{} cases valid", cases.len());
            ExitCode::SUCCESS
        }
        Err(code) => code,
    }
}
