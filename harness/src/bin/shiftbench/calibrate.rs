//! `shiftbench calibrate`: the vehicle file fitted to a drive of the car, written out.

use std::path::PathBuf;
use std::process::ExitCode;

use harness::diagnose::calibrate::{calibrate, edited_vehicle_file};
use harness::report::write_atomic;

use crate::common::{estimation_failed, invalid};
use crate::measured_args::{CandidateArgs, InputArgs};

/// Calibrate a vehicle file on a recording (every candidate cause that removes held-out error,
/// fitted on top of the ones before, as diagnose's chain) and write the calibrated file, the
/// original with the fitted values edited in; exit 0, 1 if the analysis fails, 2 on bad input.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    input: InputArgs,
    /// Where the calibrated vehicle file goes (written to a temporary file, then renamed).
    #[arg(long)]
    out: PathBuf,
    /// Write the calibration report as JSON here.
    #[arg(long)]
    json: Option<PathBuf>,
    #[command(flatten)]
    candidates: CandidateArgs,
}

pub fn main(a: Args) -> ExitCode {
    let inputs = match a.input.load() {
        Ok(m) => m,
        Err(code) => return code,
    };
    let candidates = match a.candidates.load(&inputs.base) {
        Ok(c) => c,
        Err(code) => return code,
    };
    let vehicle = a.input.vehicle.display().to_string();
    let tell = |line: &str| eprintln!("{line}");
    let progress: harness::diagnose::Progress<'_> =
        std::io::IsTerminal::is_terminal(&std::io::stderr()).then_some(&tell);
    let c = match calibrate(
        &inputs.recording,
        &vehicle,
        &inputs.base,
        a.input.sources(),
        &candidates,
        progress,
    ) {
        Ok(c) => c,
        Err(e) => return estimation_failed("the calibration", &a.input.data, &e),
    };
    print!("{}", c.render());
    let text = match std::fs::read_to_string(&a.input.vehicle)
        .map_err(|e| e.to_string())
        .and_then(|t| edited_vehicle_file(&t, &c.changes()))
    {
        Ok(t) => t,
        Err(e) => return invalid([format!("{}: {e}", a.input.vehicle.display())]),
    };
    if let Err(e) = write_atomic(&a.out, text.as_bytes()) {
        return invalid([format!("cannot write {}: {e}", a.out.display())]);
    }
    if let Some(path) = &a.json {
        if let Err(e) = write_atomic(path, c.to_json().as_bytes()) {
            return invalid([format!("cannot write {}: {e}", path.display())]);
        }
    }
    println!("calibrated vehicle file: {}", a.out.display());
    ExitCode::SUCCESS
}
