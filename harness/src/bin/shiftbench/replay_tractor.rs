//! `shiftbench replay-tractor`: a tractor's recording played back through the tractor plant,
//! and what the model misses.

use std::path::PathBuf;
use std::process::ExitCode;

use harness::tractor::recording::TractorRecording;
use harness::tractor::replay::replay;

use crate::common::invalid;

/// Play a tractor's recording back through the tractor plant (its valve currents, range
/// command and driver's inputs drive the plant open-loop) and show what the model gets
/// wrong: per signal and regime RMSE, largest error, fit and worst windows; with `--fit`,
/// which parameter explains it; exit 0, or 2 on bad input.
#[derive(clap::Args)]
pub struct Args {
    /// The tractor's powertrain description.
    #[arg(long, default_value = "cases/vehicles/dct-tractor-powertrain.toml")]
    powertrain: PathBuf,
    /// The recording: CSV with the tractor trace's column names, or MDF 4 (`.mf4`) with
    /// channels of those names (a trace `run` wrote, in either format, is one).
    #[arg(long)]
    data: PathBuf,
    /// A channel map: `[channels]`, each of the trace's column names = the recorder's
    /// channel name for it (columns left out keep their names).
    #[arg(long)]
    map: Option<PathBuf>,
    /// The plant's step, ms.
    #[arg(long, default_value_t = 1.0)]
    step_ms: f64,
    /// Write the report as JSON here.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Write the model's signals next to the measured ones as one CSV here.
    #[arg(long)]
    trace: Option<PathBuf>,
    /// Also fit the plant's candidate parameters to the recording, one at a time, and name
    /// the cause when one explains the miss.
    #[arg(long)]
    fit: bool,
}

pub fn main(a: Args) -> ExitCode {
    let (lo, hi) = (
        harness::tractor::replay::MIN_STEP_S * 1e3,
        harness::tractor::replay::MAX_STEP_S * 1e3,
    );
    if !(lo..=hi).contains(&a.step_ms) {
        return invalid([format!(
            "--step-ms: expected {lo} to {hi} ms, got {}",
            a.step_ms
        )]);
    }
    let pt = match harness::vehicle_file::load_powertrain(&a.powertrain) {
        Ok(p) => p,
        Err(e) => return invalid(e.0),
    };
    let map = match a.map.as_deref().map(TractorRecording::load_channel_map) {
        None => Default::default(),
        Some(Ok(m)) => m,
        Some(Err(e)) => return invalid(e.0),
    };
    let rec = match TractorRecording::read_mapped(&a.data, &map) {
        Ok(r) => r,
        Err(errors) => return invalid(errors),
    };
    let r = match replay(&rec, &pt, a.step_ms * 1e-3) {
        Ok(r) => r,
        Err(e) => return invalid([e]),
    };
    print!("{}", r.render());
    let fitted = if a.fit {
        let params = plant::dct::TractorParams::tractor();
        match harness::tractor::fit::fit(&rec, &pt, &params, a.step_ms * 1e-3) {
            Ok(f) => {
                print!("{}", f.render());
                Some(f)
            }
            Err(e) => return invalid([e]),
        }
    } else {
        None
    };
    let json = serde_json::json!({ "replay": r, "fit": fitted });
    let files = [
        (
            a.json.as_ref(),
            serde_json::to_string_pretty(&json).expect("a report serializes"),
        ),
        (a.trace.as_ref(), r.comparison_csv()),
    ];
    for (path, text) in files {
        let Some(path) = path else { continue };
        if let Err(e) = harness::report::write_atomic(path, text.as_bytes()) {
            return invalid([format!("cannot write {}: {e}", path.display())]);
        }
    }
    ExitCode::SUCCESS
}
