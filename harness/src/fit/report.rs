//! The fit report, the shape of the seed's table 3 (each parameter before and after) with
//! what the seed showed in its figures 17 and 18 (the parameters and their sensitivities over
//! the iterations), the uncertainty from J^T J, the correlations, and the error before and
//! after on the fitted windows and on held-out ones. Text for the terminal, JSON for scripts.

use std::fmt::Write;

use serde::Serialize;

/// One fitted parameter.
#[derive(Debug, Clone, Serialize)]
pub struct FittedParam {
    pub name: String,
    pub initial: f64,
    pub fitted: f64,
    pub lower: f64,
    pub upper: f64,
    /// Standard error from s^2 (J^T J)^-1.
    pub std_error: f64,
    /// 95 % interval (fitted +- 1.96 standard errors).
    pub ci95: [f64; 2],
    /// The fit ended on a bound (the interval then understates the uncertainty).
    pub at_bound: bool,
}

/// One iteration's values.
#[derive(Debug, Clone, Serialize)]
pub struct IterationRecord {
    pub iteration: usize,
    pub cost: f64,
    pub values: Vec<f64>,
    /// RMS change of the weighted residuals per 100 % change of each parameter.
    pub sensitivities: Vec<f64>,
}

/// RMSE per signal, user units.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct SignalRmse {
    pub tiss_rpm: f64,
    pub toss_rpm: f64,
    pub vehicle_speed_kph: f64,
}

impl From<[f64; 3]> for SignalRmse {
    fn from(v: [f64; 3]) -> Self {
        SignalRmse {
            tiss_rpm: v[0],
            toss_rpm: v[1],
            vehicle_speed_kph: v[2],
        }
    }
}

/// Before and after.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct BeforeAfter {
    pub before: SignalRmse,
    pub after: SignalRmse,
}

/// The whole fit report.
#[derive(Debug, Clone, Serialize)]
pub struct FitReport {
    pub recording: String,
    pub vehicle: String,
    pub parameters: Vec<FittedParam>,
    /// Correlation matrix of the estimates, in parameter order.
    pub correlations: Vec<Vec<f64>>,
    /// 1 / sqrt(smallest eigenvalue of the normalised sensitivity matrix's S^T S); below
    /// about 20 the parameters are identifiable together.
    pub collinearity_index: f64,
    pub iterations: Vec<IterationRecord>,
    /// Windows the fit used.
    pub fitted: BeforeAfter,
    /// Windows it never saw.
    pub held_out: BeforeAfter,
    pub windows: usize,
    pub held_out_windows: usize,
    pub evaluations: usize,
    pub stop: String,
}

impl FitReport {
    /// The seed's figures 17 and 18 as SVG: each parameter over the iterations
    /// (`<name>.trajectory.svg`), and every parameter's sensitivity over the iterations
    /// (`sensitivities.svg`).
    pub fn plots(&self) -> Vec<(String, String)> {
        use crate::report::plot::{render_lines, Lines};
        let x: Vec<f64> = self.iterations.iter().map(|i| i.iteration as f64).collect();
        let mut out = Vec::new();
        for (k, p) in self.parameters.iter().enumerate() {
            let v: Vec<f64> = self.iterations.iter().map(|i| i.values[k]).collect();
            let svg = render_lines(&Lines {
                title: &format!("{} over the iterations", p.name),
                x_label: "iteration",
                y_label: &p.name,
                x: &x,
                series: &[(p.name.as_str(), &v)],
                marked: &[],
                shades: &[],
            });
            out.push((format!("{}.trajectory.svg", p.name), svg));
        }
        let sens: Vec<Vec<f64>> = (0..self.parameters.len())
            .map(|k| self.iterations.iter().map(|i| i.sensitivities[k]).collect())
            .collect();
        let series: Vec<(&str, &[f64])> = self
            .parameters
            .iter()
            .zip(&sens)
            .map(|(p, s)| (p.name.as_str(), s.as_slice()))
            .collect();
        let svg = render_lines(&Lines {
            title: "sensitivity of the weighted residuals per 100 % parameter change",
            x_label: "iteration",
            y_label: "RMS change of the residuals",
            x: &x,
            series: &series,
            marked: &[],
            shades: &[],
        });
        out.push(("sensitivities.svg".to_string(), svg));
        out
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("the report serialises") + "\n"
    }

    pub fn render(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "fit of {} to {} ({} windows, {} held out; {} model runs; stopped: {})",
            self.vehicle,
            self.recording,
            self.windows,
            self.held_out_windows,
            self.evaluations,
            self.stop
        );
        let _ = writeln!(
            s,
            "\n  {:<28} {:>12} {:>12} {:>26}",
            "parameter", "before", "after", "95 % interval"
        );
        for p in &self.parameters {
            let _ = writeln!(
                s,
                "  {:<28} {:>12.5} {:>12.5}   [{:.5}, {:.5}]{}",
                p.name,
                p.initial,
                p.fitted,
                p.ci95[0],
                p.ci95[1],
                if p.at_bound { " (at a bound)" } else { "" }
            );
        }
        if self.parameters.len() > 1 {
            let _ = writeln!(s, "\n  correlations:");
            for (p, row) in self.parameters.iter().zip(&self.correlations) {
                let cells: Vec<String> = row.iter().map(|c| format!("{c:>6.2}")).collect();
                let _ = writeln!(s, "  {:<28} {}", p.name, cells.join(" "));
            }
            let _ = writeln!(
                s,
                "  collinearity index {:.1} ({})",
                self.collinearity_index,
                if self.collinearity_index < 20.0 {
                    "identifiable together"
                } else {
                    "poorly identifiable together on this data"
                }
            );
        }
        let _ = writeln!(
            s,
            "\n  RMSE            {:>14} {:>14} {:>18}",
            "TISS rpm", "TOSS rpm", "speed km/h"
        );
        for (label, ba) in [("fitted", &self.fitted), ("held out", &self.held_out)] {
            for (when, r) in [("before", &ba.before), ("after", &ba.after)] {
                let _ = writeln!(
                    s,
                    "  {:<8} {:<6} {:>14.2} {:>14.2} {:>18.3}",
                    label, when, r.tiss_rpm, r.toss_rpm, r.vehicle_speed_kph
                );
            }
        }
        let _ = writeln!(s, "\n  iterations (cost, values):");
        for it in &self.iterations {
            let v: Vec<String> = it.values.iter().map(|v| format!("{v:.5}")).collect();
            let _ = writeln!(
                s,
                "  {:>3} {:>14.1}  {}",
                it.iteration,
                it.cost,
                v.join("  ")
            );
        }
        s
    }
}
