//! The diagnosis report: the JSON contract (README) and its text form.

use std::fmt::Write;

use serde::Serialize;

use super::residual::Residual;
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

/// One step of the chain of causes.
#[derive(Debug, Clone, Serialize)]
pub struct ChainStep {
    pub cause: String,
    pub meaning: String,
    /// Held-out weighted SSE with this step and the ones before it.
    pub held_out_sse: f64,
    /// Share of the nominal model's held-out error removed up to this step.
    pub gain: f64,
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
    /// The first cause (`cause` verdict).
    pub cause: Option<String>,
    /// Every cause of the chain, first first (also for `ambiguous`, whose first is one of
    /// the confusable ones).
    pub causes: Vec<String>,
    pub ambiguous_between: Vec<String>,
    /// For `ambiguous`: the driving that would tell the causes apart.
    pub separating_drive: Option<String>,
    pub nominal_held_out_sse: f64,
    /// Best first (empty for `no_deficiency`: nothing to explain).
    pub candidates: Vec<CandidateReport>,
    /// The chain of causes, with each step's held-out gain.
    pub chain: Vec<ChainStep>,
    /// Per signal, on held-out windows.
    pub gain: Vec<SignalGain>,
    /// Per regime and signal, on held-out windows (empty for `no_deficiency`).
    pub gain_by_regime: Vec<RegimeGain>,
    /// `(file name, SVG)` of the held-out gain per signal (`gain/` under `--out`; empty
    /// for `no_deficiency`; not in the JSON).
    #[serde(skip)]
    pub held_out_plots: Vec<(String, String)>,
    /// The vehicle-file change (TOML) of every step of the chain; absent for
    /// `no_deficiency` and `unexplained`.
    pub extension: Option<String>,
    /// The noise test and residual signature of the nominal model.
    pub residual_nominal: Residual,
    /// The same of the extended model (of the nominal one when there is no extension).
    pub residual: Residual,
    /// With `--baseline`: the calibration on the baseline drive; the vehicle file diagnosed
    /// is the calibrated one, and the noise levels are raised to its floor.
    pub baseline: Option<super::calibrate::Calibration>,
    /// With `--baseline`: every candidate fitted on both drives, and whether it stands for a
    /// change (`cause`, `causes` are taken from those that do).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub changes: Vec<super::change::CandidateChange>,
    /// With `--baseline`: the shift phases both drives are compared without (where the
    /// calibrated model's error on the baseline drive is made: a structure it lacks).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub left_out: Vec<String>,
    /// What the nominal model gets wrong (the replay report).
    pub what_is_wrong: ReplayReport,
}

impl DiagnoseReport {
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("the report serialises") + "\n"
    }

    pub fn render(&self) -> String {
        let mut s = String::new();
        if let Some(b) = &self.baseline {
            s.push_str(&b.render());
            s.push_str("\nthe drive after, against the calibrated file:\n");
        }
        s.push_str(&self.what_is_wrong.render());
        let _ = writeln!(
            s,
            "\ndiagnosis of {} against {}",
            self.recording, self.vehicle
        );
        let _ = writeln!(
            s,
            "  noise test (held-out error against the data's own noise level):"
        );
        render_noise(&mut s, &self.residual_nominal);
        match self.verdict {
            Verdict::Cause => {
                let first = self.causes.first();
                let c = self
                    .candidates
                    .iter()
                    .find(|c| Some(&c.name) == first)
                    .unwrap_or(&self.candidates[0]);
                let _ = writeln!(
                    s,
                    "  cause: {} ({}); it removes {:.0} % of the held-out error",
                    c.name,
                    c.meaning,
                    c.score * 100.0
                );
                for step in self.chain.iter().skip(1) {
                    let _ = writeln!(
                        s,
                        "  and: {} ({}); with it {:.0} % of the held-out error is removed",
                        step.cause,
                        step.meaning,
                        step.gain * 100.0
                    );
                }
                let loose: Vec<&str> = self
                    .chain
                    .iter()
                    .flat_map(|c| c.parameters.iter())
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
            Verdict::NoDeficiency if self.baseline.is_some() => {
                let _ = writeln!(
                    s,
                    "  no deficiency: nothing changed since the baseline drive (no candidate stands \
                     for a change, and the held-out error is within {} x the baseline's)",
                    super::change::BASELINE_BAND
                );
            }
            Verdict::NoDeficiency => {
                let _ = writeln!(
                    s,
                    "  no deficiency: the held-out error is at the level of the measurement noise"
                );
            }
            Verdict::Unexplained if self.baseline.is_some() => {
                let _ = writeln!(
                    s,
                    "  unexplained: the car changed since the baseline drive (held-out error beyond \
                     {} x the baseline's) and no candidate stands for the change",
                    super::change::BASELINE_BAND
                );
            }
            Verdict::Unexplained => {
                let _ = writeln!(
                    s,
                    "  unexplained: the model misses the car beyond the measurement noise, and no \
                     candidate removes {:.0} % of the held-out error",
                    super::SIGNIFICANT_GAIN * 100.0
                );
            }
        }
        if self.verdict != Verdict::NoDeficiency {
            let r = &self.residual;
            if self.residual.model == "extended" {
                let _ = writeln!(s, "\n  after the extension:");
                render_noise(&mut s, r);
            }
            if !r.signature.is_empty() {
                let _ = writeln!(
                    s,
                    "\n  where the {} model's error lives (share of the error / of its growth / of the samples):",
                    r.model
                );
                for g in &r.signature {
                    let _ = writeln!(
                        s,
                        "  {:<18} {}={:<20} {:>4.0} % / {:>3.0} % / {:>3.0} %  {}; look at: {}",
                        g.signal,
                        g.dimension,
                        g.bin,
                        g.error_share * 100.0,
                        g.growth_share * 100.0,
                        g.sample_share * 100.0,
                        g.sign,
                        g.terms.join(", ")
                    );
                }
            }
        }
        if !self.candidates.is_empty() {
            let _ = writeln!(
                s,
                "\n  {:<24} {:>8}  parameters (95 % interval)",
                "candidate", "score"
            );
        }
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
                "  {:<24} {:>7.1}%  {}",
                c.name,
                c.score * 100.0,
                params.join("; ")
            );
        }
        if !self.changes.is_empty() {
            render_changes(&mut s, &self.changes, &self.left_out);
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

fn render_changes(s: &mut String, changes: &[super::change::CandidateChange], left_out: &[String]) {
    let _ = writeln!(
        s,
        "\n  against the baseline drive (a change: refitted on this drive it removes {:.0} % more \
         of the error than its baseline values do, and its values moved {} standard errors):",
        super::change::MIN_CHANGE_GAIN * 100.0,
        super::change::MIN_SHIFT_Z
    );
    if let Some(line) = super::change::left_out_line(left_out) {
        let _ = writeln!(s, "  {line}");
    }
    let _ = writeln!(
        s,
        "  {:<24} {:>9} {:>9} {:>9} {:>9} {:>8}  values before -> after",
        "candidate", "gain base", "base vals", "refitted", "excess", "shift z"
    );
    for c in changes {
        let moved: Vec<String> = c
            .after
            .iter()
            .map(|a| match c.before.iter().find(|b| b.name == a.name) {
                Some(b) => format!("{} {:.4} -> {:.4}", a.name, b.value, a.value),
                None => format!("{} -> {:.4}", a.name, a.value),
            })
            .collect();
        let _ = writeln!(
            s,
            "  {:<24} {:>8.1}% {:>8.1}% {:>8.1}% {:>8.1}% {:>8.1}  {}{}",
            c.cause,
            c.gain_baseline * 100.0,
            c.gain_transferred * 100.0,
            c.gain_after * 100.0,
            c.excess_gain * 100.0,
            c.shift_z,
            moved.join("; "),
            if c.changed { "  CHANGED" } else { "" }
        );
    }
}

fn render_noise(s: &mut String, r: &Residual) {
    for n in &r.noise {
        let _ = writeln!(
            s,
            "    {:<18} noise {:>8.3}  held-out RMSE {:>8.3} ({:>5.1} x, limit {})  window bias {:>5.2} (limit {})  {}",
            n.signal,
            n.sigma,
            n.held_out_rmse,
            n.z,
            super::residual::Z_MAX,
            n.window_bias,
            super::residual::BIAS_MAX,
            if n.consistent { "noise" } else { "beyond the noise" }
        );
    }
}

fn indent(t: &str) -> String {
    t.lines().map(|l| format!("    {l}\n")).collect()
}
