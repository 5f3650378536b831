//! The estimation problem: a recording, the parameters, and the residuals of the model
//! against it. The model runs the whole recording once per evaluation with multiple shooting
//! (re-synchronised to the recorded vehicle speed at the start of every window, so that an
//! error does not carry from one window into the next); windows are assigned to folds in
//! turn, and a fit uses some folds and is judged on the others (blocked cross-validation).
//!
//! Residuals are TISS, TOSS (where the recorded sensor reads, above 150 rpm) and vehicle
//! speed, every 20 ms, each divided by its noise level estimated from the recording; shift
//! phases the sources leave out ([`Sources::left_out`]) are not compared, and the car is
//! re-synchronised where each ends.

use plant::units::{mps_to_kph, rad_s_to_rpm};
use toml::Table;

use super::parameters::{vehicle_with, ParamSpec};
use super::EstimationError;
use crate::measured::resample::resample;
use crate::measured::Recording;
use crate::replay::playback::{converter_plan, play_back_shooting, ModelRun, Sources};

/// Shooting window length, s.
pub const WINDOW_S: f64 = 8.0;
/// Folds of the blocked cross-validation.
pub const FOLDS: usize = 4;
/// The plant step the estimation plays back at, s: twice the closed-loop default, where
/// every bundled case still gives the same verdicts (`tests/step_size.rs`), and half the
/// work of a fit.
pub const STEP_S: f64 = 0.002;
/// Residual spacing, samples at [`STEP_S`] (20 ms).
pub const DECIMATE: usize = 10;
/// The compared signals, in the order of the residuals and of the reports.
pub const SIGNALS: [&str; 3] = ["tiss_rpm", "toss_rpm", "vehicle_speed_kph"];

/// One shooting window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Window {
    pub start: usize,
    pub end: usize,
    pub fold: usize,
}

/// The problem.
pub struct Problem {
    pub rec: Recording,
    pub base: Table,
    pub params: Vec<ParamSpec>,
    pub step_s: f64,
    pub windows: Vec<Window>,
    resync: Vec<usize>,
    /// Per sample: left out of the comparison ([`Sources::left_out`]).
    left_out: Vec<bool>,
    /// Noise level per signal, user units.
    pub sigma: [f64; 3],
    pub sources: Sources,
    /// Where play-back overrides the reference TCM's converter-clutch schedule with the
    /// recording's (found once, with the file's vehicle).
    tcc_plan: Option<Vec<Option<bool>>>,
    /// The recorded compared signals in user units (converted once).
    measured: [Vec<f64>; 3],
}

/// One residual sample: where it is (window, sample on the problem's step) and the model's
/// and the recorded value of each compared signal, user units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ComparedSample {
    pub window: usize,
    pub k: usize,
    pub model: [f64; 3],
    pub measured: [f64; 3],
    /// Whether the signal takes part here (a speed sensor reads only above 150 rpm).
    pub usable: [bool; 3],
}

/// Squared errors and sample counts per compared signal (user units).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SignalSse {
    pub sse: [f64; 3],
    pub count: [usize; 3],
}

impl SignalSse {
    pub fn rmse(&self) -> [f64; 3] {
        std::array::from_fn(|j| (self.sse[j] / self.count[j].max(1) as f64).sqrt())
    }

    /// Pooled over several sets of samples.
    pub fn sum<'a>(parts: impl IntoIterator<Item = &'a SignalSse>) -> SignalSse {
        let mut out = SignalSse::default();
        for p in parts {
            for j in 0..3 {
                out.sse[j] += p.sse[j];
                out.count[j] += p.count[j];
            }
        }
        out
    }
}

/// Measured series of the compared signals in user units.
fn measured(rec: &Recording) -> [Vec<f64>; 3] {
    [
        rec.tiss_rad_s.iter().map(|&v| rad_s_to_rpm(v)).collect(),
        rec.toss_rad_s.iter().map(|&v| rad_s_to_rpm(v)).collect(),
        rec.speed_mps.iter().map(|&v| mps_to_kph(v)).collect(),
    ]
}

/// The model's value of compared signal `j` at sample `k`, user units.
pub(crate) fn modelled(run: &ModelRun, j: usize, k: usize) -> f64 {
    match j {
        0 => rad_s_to_rpm(run.tiss_rad_s[k]),
        1 => rad_s_to_rpm(run.toss_rad_s[k]),
        _ => mps_to_kph(run.speed_mps[k]),
    }
}

/// Noise level of a series: the robust spread of its second differences (6 sigma^2 for white
/// noise on a locally linear signal), floored so that a quantised flat signal keeps weight.
fn noise_level(y: &[f64], every: usize) -> f64 {
    let s: Vec<f64> = y.iter().step_by(every).copied().collect();
    let mut d: Vec<f64> = s
        .windows(3)
        .map(|w| (w[2] - 2.0 * w[1] + w[0]).abs())
        .collect();
    if d.is_empty() {
        return 1.0;
    }
    d.sort_by(f64::total_cmp);
    let mad = d[d.len() / 2] * 1.4826;
    let (lo, hi) = y
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    (mad / 6f64.sqrt()).max(1e-3 * (hi - lo)).max(1e-6)
}

/// Which samples of signal `j` take part: the speed sensors only where they read.
fn usable(j: usize, meas: &[Vec<f64>; 3], k: usize) -> bool {
    j == 2 || meas[j][k] > 150.0
}

impl Problem {
    /// Sets up the problem on `recorded` (any sample rate) with the vehicle file's `base`.
    pub fn new(
        recorded: &Recording,
        base: Table,
        params: Vec<ParamSpec>,
        sources: Sources,
    ) -> Problem {
        let step_s = STEP_S;
        let rec = resample(recorded, step_s);
        let per = (WINDOW_S / step_s).round() as usize;
        let n = rec.len();
        let windows: Vec<Window> = (0..n.div_ceil(per))
            .map(|i| Window {
                start: i * per,
                end: ((i + 1) * per).min(n),
                fold: i % FOLDS,
            })
            .filter(|w| w.end > w.start + per / 4)
            .collect();
        // Left-out shift phases: not compared, and the car put back on the recording where
        // each ends (so that what the model misses in them stays in them).
        let left_out = sources.left_out.mask(&rec, step_s);
        let mut resync: Vec<usize> = windows.iter().map(|w| w.start).filter(|&s| s > 0).collect();
        resync.extend((1..n).filter(|&k| left_out[k - 1] && !left_out[k]));
        resync.sort_unstable();
        resync.dedup();
        let measured = measured(&rec);
        let sigma = std::array::from_fn(|j| noise_level(&measured[j], DECIMATE));
        let sources = sources.resolved(&rec);
        let tcc_plan = vehicle_with(&base, &[], &[])
            .ok()
            .and_then(|v| converter_plan(&rec, &v, step_s, &sources));
        Problem {
            rec,
            base,
            params,
            step_s,
            windows,
            resync,
            left_out,
            sigma,
            sources,
            tcc_plan,
            measured,
        }
    }

    /// An error unless every fold has a window to hold out: a recording shorter than
    /// `FOLDS - 1` windows and a quarter cannot be cross-validated.
    pub fn check_folds(&self) -> Result<(), EstimationError> {
        if self.windows.len() >= FOLDS {
            return Ok(());
        }
        let duration_s = self.rec.time_s.last().copied().unwrap_or(0.0)
            - self.rec.time_s.first().copied().unwrap_or(0.0);
        Err(EstimationError::Data(format!(
            "the recording is {duration_s:.2} s long; an estimate needs {FOLDS} windows of \
             {WINDOW_S} s, one per fold of its cross-validation (at least {:.0} s)",
            (FOLDS - 1) as f64 * WINDOW_S + WINDOW_S / 4.0
        )))
    }

    /// The residual samples of the windows `keep` admits, for a run of `len` samples: the
    /// window's fold and the sample index, every 20 ms.
    fn samples_of<'a>(
        &'a self,
        keep: impl Fn(usize, &Window) -> bool + 'a,
        len: usize,
    ) -> impl Iterator<Item = (usize, usize)> + 'a {
        self.windows
            .iter()
            .enumerate()
            .filter(move |(i, w)| keep(*i, w))
            .flat_map(move |(_, w)| {
                (w.start..w.end.min(len))
                    .step_by(DECIMATE)
                    .filter(|&k| !self.left_out[k])
                    .map(|k| (w.fold, k))
            })
    }

    /// The residual samples of the windows of `folds`.
    fn samples(&self, folds: &[usize], len: usize) -> impl Iterator<Item = (usize, usize)> + '_ {
        let folds = folds.to_vec();
        self.samples_of(move |_, w| folds.contains(&w.fold), len)
    }

    /// Parameter values from normalised coordinates.
    pub fn values(&self, z: &[f64]) -> Vec<f64> {
        self.params
            .iter()
            .zip(z)
            .map(|(p, &z)| p.initial + z * p.scale())
            .collect()
    }

    /// Bounds in normalised coordinates.
    pub fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        let lo = self
            .params
            .iter()
            .map(|p| (p.lower - p.initial) / p.scale())
            .collect();
        let hi = self
            .params
            .iter()
            .map(|p| (p.upper - p.initial) / p.scale())
            .collect();
        (lo, hi)
    }

    /// Runs the model with parameter `values`.
    pub fn simulate(&self, values: &[f64]) -> Result<ModelRun, EstimationError> {
        let vehicle = vehicle_with(&self.base, &self.params, values)?;
        let run = play_back_shooting(
            &self.rec,
            &vehicle,
            self.step_s,
            &self.sources,
            &self.resync,
            self.tcc_plan.as_deref(),
        );
        match run.error {
            Some(e) => Err(EstimationError::Diverged(e)),
            None => Ok(run),
        }
    }

    /// The recorded compared signals ([`SIGNALS`]) in user units, on the problem's step.
    pub fn measured(&self) -> &[Vec<f64>; 3] {
        &self.measured
    }

    /// Weighted residuals over the windows of `folds`, signal by signal (each signal's in
    /// time order, so that neighbours in the vector are neighbours in time).
    pub fn residuals(&self, run: &ModelRun, folds: &[usize]) -> Vec<f64> {
        let len = run.tiss_rad_s.len();
        self.weighted(run, self.samples(folds, len))
    }

    /// Weighted residuals of window `i` alone, in the order of [`Problem::residuals`].
    pub fn window_residuals(&self, run: &ModelRun, i: usize) -> Vec<f64> {
        let len = run.tiss_rad_s.len();
        self.weighted(run, self.samples_of(move |w, _| w == i, len))
    }

    fn weighted(&self, run: &ModelRun, samples: impl Iterator<Item = (usize, usize)>) -> Vec<f64> {
        let meas = &self.measured;
        let samples: Vec<usize> = samples.map(|(_, k)| k).collect();
        let mut r = Vec::new();
        for j in 0..3 {
            for &k in &samples {
                if usable(j, meas, k) {
                    r.push((modelled(run, j, k) - meas[j][k]) / self.sigma[j]);
                }
            }
        }
        r
    }

    /// The fold of each entry of [`Problem::residuals`] over `folds` for a run as long as the
    /// recording, in the same order.
    pub fn residual_folds(&self, folds: &[usize]) -> Vec<usize> {
        let meas = &self.measured;
        let samples: Vec<(usize, usize)> = self.samples(folds, meas[0].len()).collect();
        (0..3)
            .flat_map(|j| {
                samples
                    .iter()
                    .filter(move |&&(_, k)| usable(j, meas, k))
                    .map(|&(fold, _)| fold)
            })
            .collect()
    }

    /// Squared errors per signal over the windows of `folds` where `mask` holds (all samples
    /// when `None`), each window judged on `run_for(fold of the window)`.
    pub fn errors_where<'r>(
        &self,
        run_for: &dyn Fn(usize) -> &'r ModelRun,
        folds: &[usize],
        mask: Option<&[bool]>,
    ) -> SignalSse {
        let meas = &self.measured;
        let len = meas[0].len();
        let mut out = SignalSse::default();
        for (fold, k) in self.samples(folds, len) {
            if mask.is_some_and(|m| !m[k]) {
                continue;
            }
            let run = run_for(fold);
            if k >= run.tiss_rad_s.len() {
                continue;
            }
            for j in 0..3 {
                if usable(j, meas, k) {
                    out.sse[j] += (modelled(run, j, k) - meas[j][k]).powi(2);
                    out.count[j] += 1;
                }
            }
        }
        out
    }

    /// Every residual sample of every window, each window judged on `run_for(its fold)`: the
    /// model's and the recorded value of each compared signal ([`SIGNALS`], user units).
    pub fn compared_samples<'r>(
        &self,
        run_for: &dyn Fn(usize) -> &'r ModelRun,
    ) -> Vec<ComparedSample> {
        let meas = &self.measured;
        let len = meas[0].len();
        let mut out = Vec::new();
        for (i, w) in self.windows.iter().enumerate() {
            let run = run_for(w.fold);
            for k in (w.start..w.end.min(len).min(run.tiss_rad_s.len()))
                .step_by(DECIMATE)
                .filter(|&k| !self.left_out[k])
            {
                out.push(ComparedSample {
                    window: i,
                    k,
                    model: std::array::from_fn(|j| modelled(run, j, k)),
                    measured: std::array::from_fn(|j| meas[j][k]),
                    usable: std::array::from_fn(|j| usable(j, meas, k)),
                });
            }
        }
        out
    }

    /// Squared errors per signal of one run over the windows of `folds`.
    pub fn errors(&self, run: &ModelRun, folds: &[usize]) -> SignalSse {
        self.errors_where(&|_| run, folds, None)
    }

    /// RMSE per signal (user units) over the windows of `folds`.
    pub fn rmse(&self, run: &ModelRun, folds: &[usize]) -> [f64; 3] {
        self.errors(run, folds).rmse()
    }
}
