//! The files `diagnose --out DIR` writes: the report (`report.txt`, `diagnose.json`), the
//! held-out gain plots (`gain/`), and replays of the nominal model (`before/`) and of the
//! extended one (`after/`), each with its report and overlays.

use std::path::Path;

use super::extended_vehicle;
use super::report::DiagnoseReport;
use crate::measured::inputs::MeasuredInputs;
use crate::replay::{replay, report::write_outputs, ReplayOptions};
use crate::report::write_files;

/// Writes everything into `dir`; the error names what could not be written.
pub fn write(
    dir: &Path,
    report: &DiagnoseReport,
    inputs: &MeasuredInputs,
    opts: &ReplayOptions,
) -> Result<(), String> {
    write_files(
        dir,
        &[
            ("report.txt".into(), report.render()),
            ("diagnose.json".into(), report.to_json()),
        ],
    )?;
    if !report.held_out_plots.is_empty() {
        write_files(&dir.join("gain"), &report.held_out_plots)?;
    }
    let extended = extended_vehicle(&inputs.base, report).map_err(|e| e.to_string())?;
    for (sub, vehicle) in [("before", &inputs.params), ("after", &extended)] {
        let r = replay(&inputs.recording, vehicle, opts);
        write_outputs(&r, &dir.join(sub))
            .map_err(|e| format!("cannot write into {}: {e}", dir.display()))?;
    }
    Ok(())
}
