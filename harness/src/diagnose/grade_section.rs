//! Where the `grade` candidate's fit starts: the stretch of the route that most looks like
//! a climb or a descent. A grade section's start and end move the residuals only where the
//! car crosses them, so a fit started from "the whole route" barely feels them; this search
//! gives it a start near the answer instead.
//!
//! With multiple shooting every window starts from the recorded speed and position, so a
//! grade acts on a window's residuals alone and, for small grades, linearly. Two model runs
//! (the file's grade and one percent more) give every window's sensitivity `j_w` and
//! residual `r_w`; a grade `g` over a run of windows `I` removes
//! `(sum_I j_w.r_w)^2 / sum_I j_w.j_w` of the weighted SSE at `g = -sum_I j.r / sum_I j.j`.
//! The run of consecutive windows that removes the most is the starting section.

use plant::extensions::SECTION_RAMP_M;
use toml::Table;

use crate::estimation::parameters::ParamSpec;
use crate::estimation::problem::Problem;
use crate::estimation::EstimationError;
use crate::measured::Recording;
use crate::replay::playback::Sources;

/// Grade perturbation of the sensitivity run, %.
const PROBE_PCT: f64 = 1.0;

/// A starting grade section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SectionStart {
    pub grade_pct: f64,
    pub start_m: f64,
    pub end_m: f64,
}

/// The best run `[first, last]` of consecutive windows given each window's `j.r` and `j.j`:
/// the one maximising `(sum j.r)^2 / sum j.j`, with its least-squares grade step.
fn best_run(jr: &[f64], jj: &[f64]) -> Option<(usize, usize, f64)> {
    let mut best: Option<(usize, usize, f64, f64)> = None;
    for first in 0..jr.len() {
        let (mut sr, mut sj) = (0.0, 0.0);
        for last in first..jr.len() {
            sr += jr[last];
            sj += jj[last];
            if sj <= 0.0 {
                continue;
            }
            let removed = sr * sr / sj;
            if best.is_none_or(|b| removed > b.3) {
                best = Some((first, last, -sr / sj, removed));
            }
        }
    }
    best.map(|(a, b, step, _)| (a, b, step))
}

/// The starting section for `recorded` against the vehicle file `base`.
pub fn search(
    recorded: &Recording,
    base: &Table,
    sources: Sources,
) -> Result<SectionStart, EstimationError> {
    // The probe section spans the whole route.
    let specs = [
        "road.section_grade_pct=-100:100",
        "road.section_start_m=-1:1@0",
        "road.section_end_m=0:1e12@1e12",
    ]
    .iter()
    .map(|s| ParamSpec::parse(s, base))
    .collect::<Result<Vec<_>, _>>()?;
    let file_pct = specs[0].initial;
    let problem = Problem::new(recorded, base.clone(), specs, sources);
    let run0 = problem.simulate(&[file_pct, 0.0, 1e12])?;
    let run1 = problem.simulate(&[file_pct + PROBE_PCT, 0.0, 1e12])?;
    let n = problem.windows.len();
    let (mut jr, mut jj) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for w in 0..n {
        let r0 = problem.window_residuals(&run0, w);
        let r1 = problem.window_residuals(&run1, w);
        let j: Vec<f64> = r1
            .iter()
            .zip(&r0)
            .map(|(a, b)| (a - b) / PROBE_PCT)
            .collect();
        jr.push(j.iter().zip(&r0).map(|(a, b)| a * b).sum());
        jj.push(j.iter().map(|a| a * a).sum());
    }
    let (first, last, step) = best_run(&jr, &jj)
        .ok_or_else(|| EstimationError::Solver("no window feels a grade".into()))?;
    let distance_m = problem.rec.distance_m();
    let at = |k: usize| distance_m[k.min(distance_m.len() - 1)];
    // A run from the first or to the last window may go on beyond the recording: the
    // section then starts (ends) a ramp before (after) it, at full grade where data is.
    let start_m = match first {
        0 => -SECTION_RAMP_M,
        _ => at(problem.windows[first].start),
    };
    let end_m = at(problem.windows[last].end.saturating_sub(1))
        + if last + 1 == n { SECTION_RAMP_M } else { 0.0 };
    Ok(SectionStart {
        grade_pct: file_pct + step,
        start_m,
        end_m,
    })
}

#[cfg(test)]
mod tests {
    use super::best_run;

    #[test]
    fn the_best_run_is_the_stretch_whose_residuals_a_grade_explains() {
        // Windows 2..=4 want a grade step of -2 (j.r = 2 j.j); the rest want nothing.
        let jj = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0];
        let jr = [0.1, -0.1, 2.0, 2.0, 2.0, 0.0];
        let (a, b, step) = best_run(&jr, &jj).unwrap();
        assert_eq!((a, b), (2, 4));
        assert!((step + 2.0).abs() < 1e-12);
        assert!(best_run(&[], &[]).is_none());
    }
}
