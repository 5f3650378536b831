//! `shiftbench fit`: vehicle-file parameters estimated from a recording.

use std::process::ExitCode;

use harness::estimation::parameters::ParamSpec;

use crate::common::{estimation_failed, invalid};
use crate::measured_args::MeasuredArgs;

/// Estimate vehicle-file parameters from a recording (Levenberg-Marquardt with bounds,
/// multiple shooting over 8 s windows, every fourth window held out): before and after
/// values, 95 % intervals, correlations, iterations, and the error before and after on
/// fitted and held-out windows; exit 0, 1 if the fit fails, 2 on bad input.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    m: MeasuredArgs,
    /// Parameters: dotted vehicle-file keys, optionally with bounds and a start
    /// (`body.mass_kg=2000:4000@3000`; default bounds 0.2x to 5x the file's value).
    #[arg(long, required = true, num_args = 1..)]
    param: Vec<String>,
}

pub fn main(a: Args) -> ExitCode {
    let inputs = match a.m.load() {
        Ok(m) => m,
        Err(code) => return code,
    };
    let (specs, errors): (Vec<_>, Vec<_>) = a
        .param
        .iter()
        .map(|p| ParamSpec::parse(p, &inputs.base).map_err(|e| format!("--param {e}")))
        .partition(Result::is_ok);
    if !errors.is_empty() {
        return invalid(errors.into_iter().map(|e| e.unwrap_err()));
    }
    let specs = specs.into_iter().map(Result::unwrap).collect();
    let vehicle = a.m.vehicle.display().to_string();
    match harness::fit::fit(
        &inputs.recording,
        &vehicle,
        inputs.base,
        specs,
        a.m.sources(),
    ) {
        Ok(report) => {
            let text = report.render();
            print!("{text}");
            let json = report.to_json();
            let mut files = vec![
                ("report.txt".to_string(), text),
                ("fit.json".into(), json.clone()),
            ];
            files.extend(report.plots());
            match a.m.write(&json, &files) {
                Ok(()) => ExitCode::SUCCESS,
                Err(code) => code,
            }
        }
        Err(e) => estimation_failed("the fit", &a.m.input.data, &e),
    }
}
