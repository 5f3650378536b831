//! `shiftbench diagnose`: what the model gets wrong on a recording, and why.

use std::process::ExitCode;

use crate::common::{estimation_failed, invalid};
use crate::measured_args::{CandidateArgs, MeasuredArgs};

/// Find what the model gets wrong on a recording and why: the replay report, every
/// candidate cause fitted and ranked by blocked cross-validation, the verdict (cause,
/// ambiguous or no deficiency), the vehicle-file change and its held-out gain; exit 0, 1 if
/// the analysis fails, 2 on bad input.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    m: MeasuredArgs,
    /// A drive of the same car before the change (same channel map): the vehicle file is
    /// first calibrated on it, then `--data` is diagnosed against the calibrated file, with
    /// what the calibrated model misses on this baseline as the level nothing needs to
    /// explain. Reports both steps.
    #[arg(long)]
    baseline: Option<std::path::PathBuf>,
    #[command(flatten)]
    candidates: CandidateArgs,
}

pub fn main(a: Args) -> ExitCode {
    let inputs = match a.m.load() {
        Ok(m) => m,
        Err(code) => return code,
    };
    let candidates = match a.candidates.load(&inputs.base) {
        Ok(c) => c,
        Err(code) => return code,
    };
    let vehicle = a.m.vehicle.display().to_string();
    // On a terminal, what is done so far on standard error (nothing when piped).
    let tell = |line: &str| eprintln!("{line}");
    let progress: harness::diagnose::Progress<'_> =
        std::io::IsTerminal::is_terminal(&std::io::stderr()).then_some(&tell);
    let diagnosed = match &a.baseline {
        Some(path) => {
            let before = match a.m.load_recording(path) {
                Ok(r) => r,
                Err(code) => return code,
            };
            harness::diagnose::diagnose_against_baseline(
                &before,
                &inputs.recording,
                &vehicle,
                inputs.base.clone(),
                a.m.sources(),
                &candidates,
                progress,
            )
        }
        None => harness::diagnose::diagnose_with(
            &inputs.recording,
            &vehicle,
            inputs.base.clone(),
            a.m.sources(),
            &candidates,
            progress,
        ),
    };
    let report = match diagnosed {
        Ok(r) => r,
        Err(e) => return estimation_failed("the diagnosis", &a.m.input.data, &e),
    };
    print!("{}", report.render());
    if let Err(code) = a.m.write(&report.to_json(), &[]) {
        return code;
    }
    if let Some(dir) = &a.m.out {
        let opts = a.m.replay_options();
        if let Err(e) = harness::diagnose::outputs::write(dir, &report, &inputs, &opts) {
            return invalid([e]);
        }
    }
    ExitCode::SUCCESS
}
