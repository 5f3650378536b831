//! `shiftbench replay`: a recording played back through the model, and what it misses.

use std::process::ExitCode;

use harness::replay::{replay, report::write_outputs};

use crate::common::invalid;
use crate::measured_args::MeasuredArgs;

/// Play a recording back through the model (engine as speed or torque source, the recorded
/// gear executed by the reference TCM or the recorded currents) and show what the model gets
/// wrong: per signal and regime RMSE, fit and worst windows; exit 0, or 2 on bad input.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    m: MeasuredArgs,
    /// Write the model's signals next to the measured ones as one CSV here (time, then each
    /// compared signal measured and modelled), to inspect the miss in any tool.
    #[arg(long)]
    trace: Option<std::path::PathBuf>,
}

pub fn main(a: Args) -> ExitCode {
    let inputs = match a.m.load() {
        Ok(m) => m,
        Err(code) => return code,
    };
    let r = replay(&inputs.recording, &inputs.params, &a.m.replay_options());
    print!("{}", r.report.render());
    if let Err(code) = a.m.write(&r.report.to_json(), &[]) {
        return code;
    }
    if let Some(path) = &a.trace {
        let csv = harness::replay::report::comparison_csv(&r);
        if let Err(e) = harness::report::write_atomic(path, csv.as_bytes()) {
            return invalid([format!("cannot write {}: {e}", path.display())]);
        }
    }
    if let Some(dir) = &a.m.out {
        if let Err(e) = write_outputs(&r, dir) {
            return invalid([format!("cannot write into {}: {e}", dir.display())]);
        }
    }
    ExitCode::SUCCESS
}
