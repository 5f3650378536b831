//! The tractor's play-back: a recording's valve currents, range command and driver's inputs
//! drive the tractor plant open-loop (no TCU, no break-out box: what the recording says the
//! TCU commanded is what reaches the valves), and every measured signal the recording has is
//! compared with the model's (RMSE, largest error and when, fit %, over the whole recording
//! and per regime: standing, in gear, shifting), with each signal's worst one-second
//! windows. This is the seed's playback mode for the tractor: what the model gets wrong shows
//! where it differs from the machine that made the recording.
//!
//! The plant steps at `step_s` (1 ms unless told). A row's commands and inputs drive the
//! plant over the interval that ends at the row's time, and the model is read at each row's
//! time: the bench's own traces are written so (a row holds the state after a step and what
//! drove that step), so the play-back of a trace retraces it; for a logger's samples it is
//! within one sample of when the TCU changed a command. The tractor starts at rest one step
//! before the first row, its engine at idle or stopped as that row says; a recording that
//! starts moving is refused (the plant's state at its start is not known).

use std::f64::consts::PI;

use plant::dct::{TractorInputs, TractorParams, TractorPlant};
use plant::powertrain::Powertrain;
use serde::Serialize;

use super::recording::TractorRecording;
use super::run::BodyRows;
use super::signals::{self as sig, TractorSignalId, TRACTOR_SIGNALS};
use crate::replay::metrics::{signal_error, worst_windows, SignalError, Window};

const RPM_PER_RAD_S: f64 = 30.0 / PI;
/// A signal whose RMSE is below this share of its range is not a miss worth a window.
const MISS_NRMSE: f64 = 1e-4;
/// Nor one whose RMSE is below this, in its unit (rpm, km/h, kPa, mm): the resolution of a
/// trace's three decimals.
const MISS_RMSE: f64 = 0.01;
/// Below this the tractor stands, km/h; and its axle, rpm.
const STANDING_KPH: f64 = 0.5;
const STANDING_AXLE_RPM: f64 = 1.0;
/// The plant's step a play-back takes, s.
pub const MIN_STEP_S: f64 = 1e-5;
pub const MAX_STEP_S: f64 = 0.1;
/// The most plant steps a play-back takes (an hour at 1 ms, about a minute of wall time).
const MAX_STEPS: f64 = 3.6e6;

/// The measured signals a play-back compares, when the recording has them.
pub const COMPARED: [TractorSignalId; 15] = [
    sig::ENGINE_RPM,
    sig::ODD_SHAFT_RPM,
    sig::EVEN_SHAFT_RPM,
    sig::RANGE_SHAFT_RPM,
    sig::REAR_SHAFT_RPM,
    sig::AXLE_RPM,
    sig::VEHICLE_SPEED_KPH,
    sig::FWD_KPA,
    sig::REV_KPA,
    sig::ODD_KPA,
    sig::EVEN_KPA,
    sig::SLEEVE13_MM,
    sig::SLEEVE24_MM,
    sig::SLEEVE57_MM,
    sig::SLEEVE68_MM,
];

/// The regimes errors are split by.
pub const REGIMES: [&str; 3] = ["standing", "in gear", "shifting"];

/// One compared signal.
#[derive(Debug, Clone, Serialize)]
pub struct ComparedSignal {
    pub name: &'static str,
    #[serde(skip)]
    pub model: Vec<f64>,
    #[serde(skip)]
    pub measured: Vec<f64>,
    pub all: SignalError,
    /// Per regime of [`REGIMES`], `None` where the recording has no sample in it.
    pub by_regime: Vec<Option<SignalError>>,
    pub worst: Vec<Window>,
}

impl ComparedSignal {
    /// Whether the model misses this signal by more than the recording's resolution: by
    /// [`MISS_NRMSE`] of its range and [`MISS_RMSE`] of its unit.
    pub fn missed(&self) -> bool {
        self.all.nrmse >= MISS_NRMSE && self.all.rmse >= MISS_RMSE
    }
}

/// A play-back's outcome.
#[derive(Debug, Clone, Serialize)]
pub struct TractorReplay {
    pub source: String,
    pub duration_s: f64,
    pub samples: usize,
    pub step_s: f64,
    /// Whether the recording said when the TCU was shifting (`tcu_phase`); without it every
    /// moving sample counts as in gear.
    pub knows_shifts: bool,
    #[serde(skip)]
    pub time_s: Vec<f64>,
    pub signals: Vec<ComparedSignal>,
}

fn range_of(code: f64) -> Option<usize> {
    (-0.5..3.5).contains(&code).then_some(code.round() as usize)
}

/// Plays `rec` back through the tractor plant built on `pt` with its nominal parameters, the
/// plant stepping at `step_s`.
pub fn replay(
    rec: &TractorRecording,
    pt: &Powertrain,
    step_s: f64,
) -> Result<TractorReplay, String> {
    replay_with(rec, pt, &TractorParams::tractor(), step_s)
}

/// [`replay`] with the plant built from `params`.
pub fn replay_with(
    rec: &TractorRecording,
    pt: &Powertrain,
    params: &TractorParams,
    step_s: f64,
) -> Result<TractorReplay, String> {
    if !(MIN_STEP_S..=MAX_STEP_S).contains(&step_s) {
        return Err(format!(
            "the plant's step must be {} to {} ms, got {} ms",
            MIN_STEP_S * 1e3,
            MAX_STEP_S * 1e3,
            step_s * 1e3
        ));
    }
    // At rest: the vehicle's speed, else the axle's, in the first row.
    let v0 = rec.at(sig::VEHICLE_SPEED_KPH, 0, 0.0);
    let axle0 = rec.at(sig::AXLE_RPM, 0, 0.0);
    if v0.abs() > STANDING_KPH || axle0.abs() > STANDING_AXLE_RPM {
        return Err(format!(
            "{}:2: the recording starts moving ({v0:.2} km/h, axle {axle0:.1} rpm); a \
             play-back starts the tractor at rest, so its recording must too",
            rec.source
        ));
    }
    let rows = BodyRows::of(pt).map_err(|e| format!("the powertrain is not a tractor's: {e}"))?;
    let plant = TractorPlant::new(pt.clone(), params.clone())
        .map_err(|e| format!("cannot build the tractor plant: {e}"))?;
    let mut plant = if rec.at(sig::ENGINE_RUNNING, 0, 1.0) < 0.5 {
        plant.with_engine_stopped()
    } else {
        plant
    };
    let t0 = rec.time_s[0];
    let end = rec.time_s[rec.len() - 1] - t0;
    // Step k ends at t0 + k step_s: the first at the first row.
    let steps_f = (end / step_s).round() + 1.0;
    if steps_f > MAX_STEPS {
        return Err(format!(
            "{}: {end:.1} s at {} ms is {steps_f:.0} plant steps, more than the {MAX_STEPS:.0} a \
             play-back takes (is `time_s` in seconds?)",
            rec.source,
            step_s * 1e3
        ));
    }
    let steps = steps_f as usize;
    // The step whose end each row's time is (the model is kept at those steps only).
    let at_sample: Vec<usize> = rec
        .time_s
        .iter()
        .map(|t| (((t - t0) / step_s).round() as usize).min(steps - 1))
        .collect();
    let wanted: Vec<TractorSignalId> = COMPARED
        .into_iter()
        .filter(|&id| rec.column(id).is_some())
        .collect();
    // The model's value of each compared signal after each step a row is read at.
    let mut model: Vec<Vec<f64>> = vec![Vec::with_capacity(rec.len()); wanted.len()];
    let mut read = |plant: &TractorPlant, s: &plant::dct::TractorSignals| {
        let (shaft, axle) = rows.speeds(plant);
        for (m, &id) in model.iter_mut().zip(&wanted) {
            let v = match id {
                sig::ENGINE_RPM => shaft[0] * RPM_PER_RAD_S,
                sig::ODD_SHAFT_RPM => shaft[1] * RPM_PER_RAD_S,
                sig::EVEN_SHAFT_RPM => shaft[2] * RPM_PER_RAD_S,
                sig::RANGE_SHAFT_RPM => shaft[3] * RPM_PER_RAD_S,
                sig::REAR_SHAFT_RPM => shaft[4] * RPM_PER_RAD_S,
                sig::AXLE_RPM => axle * RPM_PER_RAD_S,
                sig::VEHICLE_SPEED_KPH => s.vehicle_mps * 3.6,
                id if (sig::CLUTCH_KPA..sig::CLUTCH_KPA + 4).contains(&id) => {
                    s.clutch_kpa[id - sig::CLUTCH_KPA]
                }
                id => s.sleeve_mm[id - sig::SLEEVE_MM],
            };
            m.push(v);
        }
    };
    let mut row = 0;
    let mut next_read = 0;
    for k in 0..steps {
        // The row whose interval holds this step's end (times from the first row, so that
        // epoch-second stamps keep their resolution).
        let t = k as f64 * step_s;
        while row + 1 < rec.len() && rec.time_s[row] - t0 < t - 1e-6 * step_s {
            row += 1;
        }
        let at = |id, default| rec.at(id, row, default);
        let ma = |id: TractorSignalId| at(id, 0.0);
        let inp = TractorInputs {
            clutch_ma: [0, 1, 2, 3].map(|c| ma(sig::CLUTCH_MA + c)),
            sync_ma: [0, 1, 2, 3].map(|s| [ma(sig::SYNC_MA + 2 * s), ma(sig::SYNC_MA + 2 * s + 1)]),
            range: range_of(at(sig::RANGE_CMD, -1.0)),
            engine_target_rad_s: at(sig::ENGINE_TARGET_RPM, 0.0) / RPM_PER_RAD_S,
            brake_nm: at(sig::BRAKE_NM, 0.0),
            grade_frac: at(sig::GRADE_PCT, 0.0) / 100.0,
            work_force_n: at(sig::WORK_FORCE_KN, 0.0) * 1e3,
            starter: at(sig::KEY_START, 0.0) > 0.5,
        };
        let s = plant
            .step(&inp, step_s)
            .map_err(|e| format!("the tractor plant failed at {t:.3} s: {e}"))?;
        let (shaft, axle) = rows.speeds(&plant);
        if !shaft
            .iter()
            .chain([&axle, &s.vehicle_mps])
            .all(|v| v.is_finite())
        {
            return Err(format!(
                "the tractor plant diverged at {t:.3} s of the recording"
            ));
        }
        while next_read < at_sample.len() && at_sample[next_read] == k {
            read(&plant, &s);
            next_read += 1;
        }
    }
    let regime = regimes(rec);
    let width = (1.0 / sample_step(rec)).round().max(1.0) as usize;
    let signals = wanted
        .iter()
        .zip(model)
        .map(|(&id, model)| {
            let measured = rec.column(id).expect("wanted").to_vec();
            // A signal that hardly moves is normalised by its unit's least span instead.
            let range = (measured.iter().copied().fold(f64::NEG_INFINITY, f64::max)
                - measured.iter().copied().fold(f64::INFINITY, f64::min))
            .max(least_span(id));
            let all = signal_error(&model, &measured, None, range, &rec.time_s)
                .expect("two samples or more");
            let by_regime = (0..REGIMES.len())
                .map(|r| {
                    let mask: Vec<bool> = regime.iter().map(|&g| g == r).collect();
                    signal_error(&model, &measured, Some(&mask), range, &rec.time_s)
                })
                .collect();
            let worst = worst_windows(&model, &measured, width, 3, sample_step(rec));
            ComparedSignal {
                name: TRACTOR_SIGNALS[id].name,
                model,
                measured,
                all,
                by_regime,
                worst,
            }
        })
        .collect();
    Ok(TractorReplay {
        source: rec.source.clone(),
        duration_s: end,
        samples: rec.len(),
        step_s,
        knows_shifts: rec.column(sig::TCU_PHASE).is_some(),
        time_s: rec.time_s.iter().map(|t| t - t0).collect(),
        signals,
    })
}

/// The least span a signal is normalised by: 10 rpm, 0.1 km/h, 10 kPa, 0.1 mm.
fn least_span(id: TractorSignalId) -> f64 {
    match id {
        sig::VEHICLE_SPEED_KPH => 0.1,
        id if (sig::CLUTCH_KPA..sig::CLUTCH_KPA + 4).contains(&id) => 10.0,
        id if (sig::SLEEVE_MM..sig::SLEEVE_MM + 4).contains(&id) => 0.1,
        _ => 10.0,
    }
}

/// The recording's mean sample step, s.
fn sample_step(rec: &TractorRecording) -> f64 {
    (rec.time_s[rec.len() - 1] - rec.time_s[0]) / (rec.len() - 1) as f64
}

/// Each sample's regime (an index into [`REGIMES`]): standing below 0.5 km/h (the measured
/// speed, else the axle's), shifting while the TCU's phase is not idle, else in gear.
fn regimes(rec: &TractorRecording) -> Vec<usize> {
    (0..rec.len())
        .map(|k| {
            let kph = rec.column(sig::VEHICLE_SPEED_KPH).map(|c| c[k]);
            let standing = kph.map_or(rec.at(sig::AXLE_RPM, k, 0.0).abs() < 1.0, |v| {
                v.abs() < STANDING_KPH
            });
            if standing {
                0
            } else if rec.at(sig::TCU_PHASE, k, 0.0) != 0.0 {
                2
            } else {
                1
            }
        })
        .collect()
}

impl TractorReplay {
    /// The report as text: a row per signal, then the worst windows of the three signals
    /// the model misses most (by range-normalised RMSE).
    pub fn render(&self) -> String {
        let mut out = format!(
            "tractor play-back of {}: {:.1} s, {} samples, the plant at {:.1} ms{}\n\n",
            self.source,
            self.duration_s,
            self.samples,
            self.step_s * 1e3,
            if self.knows_shifts {
                ""
            } else {
                " (no tcu_phase: every moving sample counts as in gear)"
            }
        );
        out.push_str(&format!(
            "{:<20} {:>10} {:>10} {:>8} {:>7}  {:>10} {:>10} {:>10}\n",
            "SIGNAL", "RMSE", "MAX |E|", "AT s", "FIT %", "standing", "in gear", "shifting"
        ));
        for s in &self.signals {
            let regime = |r: usize| {
                s.by_regime[r].map_or_else(|| "-".to_string(), |e| format!("{:.3}", e.rmse))
            };
            out.push_str(&format!(
                "{:<20} {:>10.3} {:>10.3} {:>8.2} {:>7.1}  {:>10} {:>10} {:>10}\n",
                s.name,
                s.all.rmse,
                s.all.max_abs,
                s.all.max_at_s,
                s.all.fit_pct,
                regime(0),
                regime(1),
                regime(2)
            ));
        }
        let mut ranked: Vec<&ComparedSignal> = self.signals.iter().filter(|s| s.missed()).collect();
        ranked.sort_by(|a, b| b.all.nrmse.total_cmp(&a.all.nrmse));
        if ranked.is_empty() {
            out.push_str(&format!(
                "\nthe model retraces the recording: no signal misses by {} % of its range and \
                 {MISS_RMSE} of its unit (the recording's resolution)\n",
                MISS_NRMSE * 100.0
            ));
        } else {
            out.push_str("\nworst one-second windows (RMSE) of the signals missed most:\n");
        }
        for s in ranked.iter().take(3) {
            let w: Vec<String> = s
                .worst
                .iter()
                .map(|w| format!("{:.1}-{:.1} s {:.3}", w.start_s, w.end_s, w.rmse))
                .collect();
            out.push_str(&format!("  {:<20} {}\n", s.name, w.join(", ")));
        }
        out
    }

    /// Time, then each compared signal measured and modelled, as CSV.
    pub fn comparison_csv(&self) -> String {
        let mut out = String::from("time_s");
        for s in &self.signals {
            out.push_str(&format!(",{0}_measured,{0}_model", s.name));
        }
        out.push('\n');
        for (k, t) in self.time_s.iter().enumerate() {
            out.push_str(&format!("{t:.6}"));
            for s in &self.signals {
                out.push_str(&format!(",{},{}", s.measured[k], s.model[k]));
            }
            out.push('\n');
        }
        out
    }

    /// Whether the model retraces the recording: no signal missed.
    pub fn retraces(&self) -> bool {
        !self.signals.iter().any(ComparedSignal::missed)
    }

    /// A compared signal by name.
    pub fn signal(&self, name: &str) -> Option<&ComparedSignal> {
        self.signals.iter().find(|s| s.name == name)
    }
}
