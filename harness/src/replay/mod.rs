//! `shiftbench replay`: play a recording back through the model and show what the model
//! gets wrong, per signal and per regime, with the worst windows and overlay plots.
//!
//! - [`playback`]: the plant driven by the recording's inputs.
//! - [`regimes`]: launch, steady gear, shifts, braking, coast, converter open / locked.
//! - [`metrics`]: RMSE, normalised RMSE, largest error, fit %, worst windows.
//! - [`report`]: the report (text and JSON contract) and its files (overlay plots drawn by
//!   [`crate::report::plot`]).

pub mod converter_state;
pub mod metrics;
pub mod playback;
pub mod regimes;
pub mod report;

use plant::units::{mps_to_kph, rad_s_to_rpm};
use plant::VehicleParams;

use crate::measured::resample::resample;
use crate::measured::Recording;
use metrics::{signal_error, worst_windows};
use playback::{play_back, ConverterSource, CurrentSource, EngineSource, ModelRun, Sources};
use regimes::Regimes;
use report::{ReplayReport, SignalReport};

/// Width of the worst-window search, s.
pub const WORST_WINDOW_S: f64 = 2.0;

/// How to replay.
#[derive(Debug, Clone, Copy)]
pub struct ReplayOptions {
    pub step_s: f64,
    pub sources: Sources,
}

impl Default for ReplayOptions {
    fn default() -> Self {
        ReplayOptions {
            step_s: 0.001,
            sources: Sources::default(),
        }
    }
}

/// A compared signal: model and measured series in the user unit.
pub struct Compared {
    pub name: &'static str,
    pub label: &'static str,
    pub model: Vec<f64>,
    pub measured: Vec<f64>,
}

/// Everything a replay produced (the report and what its plots need).
pub struct Replay {
    pub recording: Recording,
    pub model: ModelRun,
    pub compared: Vec<Compared>,
    pub regimes: Regimes,
    pub report: ReplayReport,
}

/// The series compared for this engine source, in user units.
fn compared(rec: &Recording, run: &ModelRun, engine: EngineSource) -> Vec<Compared> {
    let rpm = |s: &[f64]| s.iter().map(|&v| rad_s_to_rpm(v)).collect::<Vec<_>>();
    let kph = |s: &[f64]| s.iter().map(|&v| mps_to_kph(v)).collect::<Vec<_>>();
    let n = run.tiss_rad_s.len();
    let mut out = vec![
        Compared {
            name: "tiss_rpm",
            label: "TISS (rpm)",
            model: rpm(&run.tiss_rad_s),
            measured: rpm(&rec.tiss_rad_s[..n]),
        },
        Compared {
            name: "toss_rpm",
            label: "TOSS (rpm)",
            model: rpm(&run.toss_rad_s),
            measured: rpm(&rec.toss_rad_s[..n]),
        },
        Compared {
            name: "vehicle_speed_kph",
            label: "vehicle speed (km/h)",
            model: kph(&run.speed_mps),
            measured: kph(&rec.speed_mps[..n]),
        },
    ];
    if engine == EngineSource::Torque {
        out.push(Compared {
            name: "engine_rpm",
            label: "engine speed (rpm)",
            model: rpm(&run.engine_rad_s),
            measured: rpm(&rec.engine_rad_s[..n]),
        });
    }
    out
}

/// Replays a recording (at any sample rate) through `vehicle`.
pub fn replay(recorded: &Recording, vehicle: &VehicleParams, opts: &ReplayOptions) -> Replay {
    let rec = resample(recorded, opts.step_s);
    let sources = opts.sources.resolved(&rec);
    let currents = sources.current_source(&rec);
    let run = play_back(&rec, vehicle, opts.step_s, &sources);
    let regimes = Regimes::find(&rec, opts.step_s);
    let compared = compared(&rec, &run, sources.engine);
    let width = (WORST_WINDOW_S / opts.step_s).round() as usize;
    let signals = compared
        .iter()
        .map(|c| {
            let (lo, hi) = c
                .measured
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                    (a.min(v), b.max(v))
                });
            let range = if hi > lo { hi - lo } else { 0.0 };
            let n = c.model.len();
            let per_regime = regimes
                .masks
                .iter()
                .filter_map(|(r, m)| {
                    signal_error(&c.model, &c.measured, Some(&m[..n]), range, &rec.time_s)
                        .map(|e| (r.name().to_string(), e))
                })
                .collect();
            SignalReport {
                name: c.name.to_string(),
                overall: signal_error(&c.model, &c.measured, None, range, &rec.time_s),
                regimes: per_regime,
                worst_windows: worst_windows(&c.model, &c.measured, width, 3, opts.step_s),
            }
        })
        .collect();
    let report = ReplayReport {
        recording: rec.source.clone(),
        duration_s: rec.duration_s(),
        step_s: opts.step_s,
        engine_source: match sources.engine {
            EngineSource::Speed => "speed",
            EngineSource::Torque => "torque",
        },
        current_source: match currents {
            CurrentSource::Recorded => "recorded",
            CurrentSource::ReferenceTcm => "reference_tcm",
        },
        converter_source: match (currents, sources.converter) {
            (CurrentSource::Recorded, _) => "recorded_currents",
            (_, ConverterSource::Recorded) => "recorded",
            (_, ConverterSource::Schedule) => "schedule",
        },
        signals,
        error: run.error.clone(),
    };
    Replay {
        recording: rec,
        model: run,
        compared,
        regimes,
        report,
    }
}
