//! The closed loop for one case: plant steps at its fixed step, the TCM link runs once per
//! task period on sampled inputs and its outputs are held in between (zero-order hold), the
//! timeline drives the inputs, the recorder writes every step, and the checks judge the trace.

use std::time::Instant;

use plant::{InitialConditions, Plant, VehicleParams};

use crate::bench_io;
use crate::case::model::{Case, Prndl};
use crate::checks::{self, Gearbox};
use crate::driver::{DriverState, Timeline};
use crate::recorder::Recorder;
use crate::result::CaseResult;
use crate::tcm_link::TcmSpec;
use crate::trace::Trace;

/// Default plant step, s.
pub const DEFAULT_STEP_S: f64 = 0.001;

/// A finished case: its verdicts and its trace.
pub struct CaseRun {
    pub result: CaseResult,
    pub trace: Trace,
    /// The frames on the bus as candump lines (empty for an in-process TCM).
    pub bus_log: Vec<String>,
}

/// Runs the closed loop without judging it (benchmarks and tests use this directly).
pub fn simulate(case: &Case, vehicle: &VehicleParams, tcm: &TcmSpec) -> (Trace, Option<String>) {
    let (trace, error, _) = simulate_logged(case, vehicle, tcm);
    (trace, error)
}

/// [`simulate`], also returning the bus log of a TCM over a bus (candump lines).
pub fn simulate_logged(
    case: &Case,
    vehicle: &VehicleParams,
    tcm: &TcmSpec,
) -> (Trace, Option<String>, Vec<String>) {
    let dt = case.step_s.unwrap_or(DEFAULT_STEP_S);
    let init = &case.initial;
    let forward = matches!(init.prndl, Prndl::Drive | Prndl::Low);
    let plant_gear = match init.prndl {
        Prndl::Drive | Prndl::Low => init.gear as i8,
        Prndl::Reverse => -1,
        Prndl::Park | Prndl::Neutral => 0,
    };
    let steps = (case.duration_s / dt).round() as usize;
    let mut trace = Trace::with_capacity(dt, steps);
    let mut plant = match Plant::new(
        vehicle.clone(),
        dt,
        InitialConditions {
            speed_mps: init.speed_mps,
            gear: plant_gear,
            throttle_frac: init.throttle_frac,
        },
    ) {
        Ok(p) => p,
        Err(e) => {
            return (
                trace,
                Some(format!("cannot build the plant: {e}")),
                Vec::new(),
            )
        }
    };
    let mut link = match tcm.build(
        bench_io::lever(init.prndl),
        if forward { init.gear as i8 } else { 0 },
        vehicle,
    ) {
        Ok(link) => link,
        Err(e) => {
            return (
                trace,
                Some(format!("cannot reach the TCM: {e}")),
                Vec::new(),
            )
        }
    };
    let mut outputs = link.initial_outputs();
    plant.settle_hydraulics(
        &bench_io::plant_inputs(&outputs, &DriverState::from_initial(init)).solenoid_current_a,
        init.tft_c,
    );
    let mut driver = DriverState::from_initial(init);
    let mut timeline = Timeline::new(&case.timeline);
    let mut recorder = Recorder::new(dt);
    let tcm_every = ((link.period_s() / dt).round() as usize).max(1);
    let mut signals = plant.signals();
    let mut row = recorder.row(&signals, &outputs, &driver);
    for step in 0..steps {
        let t = step as f64 * dt;
        if step % tcm_every == 0 {
            timeline.evaluate_conditions(t, &row);
            timeline.apply(t, &mut driver, signals.engine_rad_s);
            match link.step(&bench_io::tcm_inputs(&signals, &driver)) {
                Ok(o) => outputs = o,
                Err(e) => {
                    let error = format!("TCM link failed at t = {t:.3} s: {e}");
                    return (trace, Some(error), link.take_bus_log());
                }
            }
        } else {
            timeline.apply(t, &mut driver, signals.engine_rad_s);
        }
        if let Err(e) = plant.step(&bench_io::plant_inputs(&outputs, &driver)) {
            return (trace, Some(e.to_string()), link.take_bus_log());
        }
        signals = plant.signals();
        row = recorder.row(&signals, &outputs, &driver);
        trace.push(&row);
    }
    let log = link.take_bus_log();
    (trace, None, log)
}

/// Runs a case and evaluates its checks.
pub fn run_case(case: &Case, vehicle: &VehicleParams, tcm: &TcmSpec, tcm_name: &str) -> CaseRun {
    let start = Instant::now();
    let (trace, error, bus_log) = simulate_logged(case, vehicle, tcm);
    let gb = Gearbox {
        ratios: vehicle.gearbox.ratios,
        reverse_ratio: vehicle.gearbox.reverse_ratio,
    };
    let checks = if error.is_none() {
        checks::evaluate(&case.checks, &trace, &gb)
    } else {
        Vec::new()
    };
    let result = CaseResult {
        case_name: case.name.clone(),
        source: case.source.clone(),
        tcm: tcm_name.to_string(),
        vehicle: case.vehicle.display().to_string(),
        step_s: trace.step_s,
        sim_duration_s: trace.len() as f64 * trace.step_s,
        wall_time_s: start.elapsed().as_secs_f64(),
        checks,
        error,
    };
    CaseRun {
        result,
        trace,
        bus_log,
    }
}
