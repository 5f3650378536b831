//! The diagnosis report: the JSON contract (README) and its text form.

use std::fmt::Write;

use serde::Serialize;

use super::verdict::Verdict;
use crate::replay::report::ReplayReport;

/// A fitted parameter of a candidate.
#[derive(Debug, Clone, Serialize)]
pub struct ParamEstimate {
    pub name: String,
    pub value: f64,
    /// 95 % interval; unbounded (JSON `null`) for a parameter the data does not feel.
    pub ci95: [f64; 2],
    /// Whether this data determines it: a finite 95 % interval whose half-width is under
    /// the value's size.
    pub identified: bool,
}

impl ParamEstimate {
    pub fn new(name: String, value: f64, ci95: [f64; 2]) -> ParamEstimate {
        let half = 0.5 * (ci95[1] - ci95[0]);
        ParamEstimate {
            identified: half.is_finite() && half < value.abs(),
            name,
            value,
            ci95,
        }
    }
}

/// One candidate cause, fitted and scored.
#[derive(Debug, Clone, Serialize)]
pub struct CandidateReport {
    pub name: String,
    pub meaning: String,
    /// Share of the nominal model's held-out error the candidate removes (cross-validated).
    pub score: f64,
    pub held_out_sse: f64,
    pub parameters: Vec<ParamEstimate>,
}

/// Held-out error of one signal before and after the extension.
#[derive(Debug, Clone, Serialize)]
pub struct SignalGain {
    pub signal: String,
    pub before_rmse: f64,
    pub after_rmse: f64,
}

/// Held-out error of one signal in one regime before and after the extension.
#[derive(Debug, Clone, Serialize)]
pub struct RegimeGain {
    pub regime: String,
    pub signal: String,
    pub samples: usize,
    pub before_rmse: f64,
    pub after_rmse: f64,
}

/// The whole diagnosis.
#[derive(Debug, Clone, Serialize)]
pub struct DiagnoseReport {
    pub recording: String,
    pub vehicle: String,
    pub verdict: Verdict,
    pub cause: Option<String>,
    pub ambiguous_between: Vec<String>,
    /// For `ambiguous`: the driving that would tell the causes apart.
    pub separating_drive: Option<String>,
    pub nominal_held_out_sse: f64,
    /// Best first.
    pub candidates: Vec<CandidateReport>,
    /// Per signal, on held-out windows.
    pub gain: Vec<SignalGain>,
    /// Per regime and signal, on held-out windows (empty for `no_deficiency`).
    pub gain_by_regime: Vec<RegimeGain>,
    /// `(file name, SVG)` of the held-out gain per signal (`gain/` under `--out`; empty
    /// for `no_deficiency`; not in the JSON).
    #[serde(skip)]
    pub held_out_plots: Vec<(String, String)>,
    /// The vehicle-file change (TOML) of the best candidate; absent for `no_deficiency`.
    pub extension: Option<String>,
    /// What the nominal model gets wrong (the replay report).
    pub what_is_wrong: ReplayReport,
}

impl DiagnoseReport {
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("the report serialises") + "\n"
    }

    pub fn render(&self) -> String {
        let mut s = self.what_is_wrong.render();
        let _ = writeln!(
            s,
            "\ndiagnosis of {} against {}",
            self.recording, self.vehicle
        );
        match self.verdict {
            Verdict::Cause => {
                let c = &self.candidates[0];
                let _ = writeln!(
                    s,
                    "  cause: {} ({}); it removes {:.0} % of the held-out error",
                    c.name,
                    c.meaning,
                    c.score * 100.0
                );
                let loose: Vec<&str> = c
                    .parameters
                    .iter()
                    .filter(|p| !p.identified)
                    .map(|p| p.name.as_str())
                    .collect();
                if !loose.is_empty() {
                    let _ = writeln!(
                        s,
                        "  not identified on this data (keep the file's value or drive more): {}",
                        loose.join(", ")
                    );
                }
            }
            Verdict::Ambiguous => {
                let _ = writeln!(
                    s,
                    "  ambiguous {{{}}}: this data cannot tell them apart; {}",
                    self.ambiguous_between.join(", "),
                    self.separating_drive.as_deref().unwrap_or("")
                );
            }
            Verdict::NoDeficiency => {
                let _ = writeln!(
                    s,
                    "  no significant deficiency: no candidate removes {:.0} % of the held-out error",
                    super::SIGNIFICANT_GAIN * 100.0
                );
            }
        }
        let _ = writeln!(
            s,
            "\n  {:<22} {:>8}  parameters (95 % interval)",
            "candidate", "score"
        );
        for c in &self.candidates {
            let params: Vec<String> = c
                .parameters
                .iter()
                .map(|p| {
                    if !(p.ci95[1] - p.ci95[0]).is_finite() {
                        format!("{} = {:.4} [not felt by this data]", p.name, p.value)
                    } else if !p.identified {
                        format!(
                            "{} = {:.4} [{:.4}, {:.4}] (not identified)",
                            p.name, p.value, p.ci95[0], p.ci95[1]
                        )
                    } else {
                        format!(
                            "{} = {:.4} [{:.4}, {:.4}]",
                            p.name, p.value, p.ci95[0], p.ci95[1]
                        )
                    }
                })
                .collect();
            let _ = writeln!(
                s,
                "  {:<22} {:>7.1}%  {}",
                c.name,
                c.score * 100.0,
                params.join("; ")
            );
        }
        let _ = writeln!(s, "\n  held-out RMSE      before      after");
        for g in &self.gain {
            let _ = writeln!(
                s,
                "  {:<16} {:>8.3} {:>10.3}",
                g.signal, g.before_rmse, g.after_rmse
            );
        }
        if !self.gain_by_regime.is_empty() {
            let _ = writeln!(
                s,
                "\n  held-out RMSE by regime  signal              before      after"
            );
            for g in &self.gain_by_regime {
                let _ = writeln!(
                    s,
                    "  {:<24} {:<17} {:>9.3} {:>10.3}",
                    g.regime, g.signal, g.before_rmse, g.after_rmse
                );
            }
        }
        if let Some(e) = &self.extension {
            let _ = writeln!(s, "\n  vehicle-file change:\n{}", indent(e));
        }
        s
    }
}

fn indent(t: &str) -> String {
    t.lines().map(|l| format!("    {l}\n")).collect()
}
