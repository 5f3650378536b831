//! The replay report: what the JSON file holds (a contract for scripts; see README), how it
//! reads in a terminal, and the files `--out` gets (report.txt, one SVG overlay per signal,
//! replay.json), each written to a temporary file and renamed.

use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::Path;

use serde::Serialize;

use super::metrics::{SignalError, Window};
use super::Replay;
use crate::report::plot::{render, Overlay};
use crate::report::write_atomic;

/// One compared signal.
#[derive(Debug, Clone, Serialize)]
pub struct SignalReport {
    pub name: String,
    /// Over every sample (`None` only for an empty run).
    pub overall: Option<SignalError>,
    /// Per regime that has samples, by its stable name.
    pub regimes: BTreeMap<String, SignalError>,
    /// The worst 2 s windows, worst first.
    pub worst_windows: Vec<Window>,
}

/// The whole report.
#[derive(Debug, Clone, Serialize)]
pub struct ReplayReport {
    pub recording: String,
    pub duration_s: f64,
    pub step_s: f64,
    /// `speed` or `torque`.
    pub engine_source: &'static str,
    /// `recorded` or `reference_tcm`.
    pub current_source: &'static str,
    /// With the reference TCM: `recorded` (the converter clutch follows the recording's
    /// slip) or `schedule` (the reference TCM's lock-up schedule); with recorded currents
    /// `recorded_currents`.
    pub converter_source: &'static str,
    pub signals: Vec<SignalReport>,
    /// Set when the model diverged before the end of the recording.
    pub error: Option<String>,
}

impl ReplayReport {
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("the report serialises") + "\n"
    }

    /// The terminal report.
    pub fn render(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "replay of {} ({:.1} s at {:.0} ms; engine as {} source, currents from {}, converter clutch {})",
            self.recording,
            self.duration_s,
            self.step_s * 1e3,
            self.engine_source,
            self.current_source.replace('_', " "),
            match self.converter_source {
                "recorded" => "as recorded",
                "schedule" => "by the reference TCM's schedule",
                _ => "by the recorded currents",
            }
        );
        if let Some(e) = &self.error {
            let _ = writeln!(s, "  the model stopped early: {e}");
        }
        for sig in &self.signals {
            let Some(o) = &sig.overall else { continue };
            let _ = writeln!(
                s,
                "\n{}: RMSE {:.2}, NRMSE {:.2} %, max {:.2} at {:.2} s, fit {:.1} %",
                sig.name,
                o.rmse,
                o.nrmse * 100.0,
                o.max_abs,
                o.max_at_s,
                o.fit_pct
            );
            let _ = writeln!(
                s,
                "  {:<22} {:>8} {:>9} {:>9} {:>8}",
                "regime", "samples", "RMSE", "max", "fit %"
            );
            let mut rows: Vec<(&String, &SignalError)> = sig.regimes.iter().collect();
            rows.sort_by(|a, b| b.1.rmse.total_cmp(&a.1.rmse));
            for (name, e) in rows {
                let _ = writeln!(
                    s,
                    "  {:<22} {:>8} {:>9.2} {:>9.2} {:>8.1}",
                    name, e.samples, e.rmse, e.max_abs, e.fit_pct
                );
            }
            let worst: Vec<String> = sig
                .worst_windows
                .iter()
                .map(|w| format!("{:.1}-{:.1} s (RMSE {:.2})", w.start_s, w.end_s, w.rmse))
                .collect();
            let _ = writeln!(s, "  worst windows: {}", worst.join(", "));
        }
        s
    }
}

/// Writes `report.txt`, `replay.json` and one `<signal>.svg` per compared signal into `dir`.
pub fn write_outputs(replay: &Replay, dir: &Path) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    write_atomic(&dir.join("report.txt"), replay.report.render().as_bytes())?;
    write_atomic(&dir.join("replay.json"), replay.report.to_json().as_bytes())?;
    let t0 = replay.recording.time_s.first().copied().unwrap_or(0.0);
    let time: Vec<f64> = replay.recording.time_s.iter().map(|t| t - t0).collect();
    for (c, sig) in replay.compared.iter().zip(&replay.report.signals) {
        let marked: Vec<(f64, f64)> = sig
            .worst_windows
            .iter()
            .map(|w| (w.start_s, w.end_s))
            .collect();
        let n = c.model.len();
        let svg = render(&Overlay {
            title: &format!("{}: model vs measured", c.label),
            y_label: c.label,
            time_s: &time[..n],
            measured: &c.measured,
            model: &c.model,
            marked: &marked,
        });
        write_atomic(&dir.join(format!("{}.svg", c.name)), svg.as_bytes())?;
    }
    Ok(())
}

/// The model next to the measurement as one CSV: `time_s`, then for each compared signal its
/// measured and its model column (`tiss_rpm_measured`, `tiss_rpm_model`, ...), one row per
/// play-back step (the recording resampled onto it), numbers as the trace CSV prints them.
pub fn comparison_csv(replay: &Replay) -> String {
    use std::fmt::Write;
    let mut out = String::from("time_s");
    for c in &replay.compared {
        let _ = write!(out, ",{0}_measured,{0}_model", c.name);
    }
    out.push('\n');
    let n = replay
        .compared
        .iter()
        .map(|c| c.model.len())
        .min()
        .unwrap_or(0);
    for k in 0..n {
        let _ = write!(out, "{:.6}", replay.recording.time_s[k]);
        for c in &replay.compared {
            let _ = write!(out, ",{},{}", c.measured[k], c.model[k]);
        }
        out.push('\n');
    }
    out
}
