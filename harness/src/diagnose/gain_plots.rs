//! The gain, drawn: for TISS, TOSS and vehicle speed, the measurement, the nominal model and
//! the extended model as the cross-validation saw it (every 8 s window predicted by the fit
//! that did not see it, both models re-synchronised at each window's start), with the three
//! windows the extension improves most shaded. Written as `gain/<signal>.svg` under
//! `diagnose --out`.

use crate::estimation::problem::{modelled, Problem};
use crate::replay::playback::ModelRun;
use crate::report::plot::{render_lines, Lines};

/// A plot file: name and SVG text.
pub type Plot = (String, String);

/// Windows shaded per plot.
const MARKED: usize = 3;

/// Compared signal `j` of a model run, user units.
fn series(run: &ModelRun, j: usize) -> Vec<f64> {
    (0..run.tiss_rad_s.len())
        .map(|k| modelled(run, j, k))
        .collect()
}

/// `(file name, SVG)` per compared signal; `fold_runs[f]` is the extended model fitted
/// without fold `f`, `nominal` the nominal model, both with multiple shooting.
pub fn held_out_plots(problem: &Problem, nominal: &ModelRun, fold_runs: &[ModelRun]) -> Vec<Plot> {
    let n = nominal.tiss_rad_s.len().min(
        fold_runs
            .iter()
            .map(|r| r.tiss_rad_s.len())
            .min()
            .unwrap_or(0),
    );
    let time_s = &problem.rec.time_s[..n];
    let measured = problem.measured();
    let labels = [
        ("tiss_rpm", "TISS (rpm)"),
        ("toss_rpm", "TOSS (rpm)"),
        ("vehicle_speed_kph", "vehicle speed (km/h)"),
    ];
    let mut out = Vec::new();
    for (j, (name, y_label)) in labels.iter().enumerate() {
        let before = series(nominal, j);
        let per_fold: Vec<Vec<f64>> = fold_runs.iter().map(|r| series(r, j)).collect();
        let mut after = before.clone();
        // Per window: squared error removed by the extension.
        let mut gains: Vec<(f64, f64, f64)> = Vec::new();
        for w in &problem.windows {
            let end = w.end.min(n);
            if w.start >= end {
                continue;
            }
            after[w.start..end].copy_from_slice(&per_fold[w.fold][w.start..end]);
            let sq = |m: &[f64]| -> f64 {
                (w.start..end)
                    .map(|k| (m[k] - measured[j][k]).powi(2))
                    .sum()
            };
            gains.push((sq(&before) - sq(&after), time_s[w.start], time_s[end - 1]));
        }
        gains.sort_by(|a, b| b.0.total_cmp(&a.0));
        let marked: Vec<(f64, f64)> = gains
            .iter()
            .take(MARKED)
            .filter(|g| g.0 > 0.0)
            .map(|g| (g.1, g.2))
            .collect();
        let title = format!(
            "{name}: extended model on windows its fit did not see (shaded: most improved)"
        );
        let svg = render_lines(&Lines {
            title: &title,
            x_label: "time (s)",
            y_label,
            x: time_s,
            series: &[
                ("measured", &measured[j][..n]),
                ("nominal", &before[..n]),
                ("extended, held out", &after[..n]),
            ],
            marked: &marked,
            shades: &[],
        });
        out.push((format!("{name}.svg"), svg));
    }
    out
}
