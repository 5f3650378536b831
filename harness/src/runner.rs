//! The closed loop for one case: plant steps at its fixed step, the TCM link runs once per
//! task period on sampled inputs and its outputs are held in between (zero-order hold), the
//! timeline drives the inputs, the recorder writes every step, and the checks judge the trace.

use std::time::Instant;

use plant::{InitialConditions, Plant, VehicleParams};

use crate::bench_io;
use crate::case::model::{Case, Prndl};
use crate::checks::{self, Gearbox};
use crate::driver::{DriverState, Timeline};
use crate::pacing::{Pacer, RealTimeStats};
use crate::recorder::{PinReadings, Recorder};
use crate::result::CaseResult;
use crate::tcm_link::TcmSpec;
use crate::trace::Trace;
use fault_injection::{BreakoutBox, WiringParams};

/// Default plant step, s.
pub const DEFAULT_STEP_S: f64 = 0.001;

/// A finished case: its verdicts and its trace.
pub struct CaseRun {
    pub result: CaseResult,
    pub trace: Trace,
    /// The frames on the bus as candump lines (empty for an in-process TCM).
    pub bus_log: Vec<String>,
}

/// What one closed-loop run produced.
pub struct SimRun {
    pub trace: Trace,
    /// Set when the run could not go on to the end.
    pub error: Option<String>,
    /// The frames on the bus as candump lines (empty for an in-process TCM).
    pub bus_log: Vec<String>,
    /// Jitter and overruns of a real-time run (`None` when not paced by the wall clock).
    pub real_time: Option<RealTimeStats>,
}

/// Whether a check of the case reads the TCM's DTCs or limp home.
fn needs_diagnostics(case: &Case) -> bool {
    use crate::case::model::CheckKind;
    use crate::signals::{DTC_BITS, DTC_COUNT, LIMP_HOME};
    case.checks.iter().any(|c| match &c.kind {
        CheckKind::Dtc { .. } => true,
        CheckKind::Bounds { signal, .. } => [DTC_BITS, DTC_COUNT, LIMP_HOME].contains(signal),
        _ => false,
    })
}

/// Runs the closed loop without judging it (benchmarks and tests use this directly).
pub fn simulate(case: &Case, vehicle: &VehicleParams, tcm: &TcmSpec) -> (Trace, Option<String>) {
    let run = simulate_full(case, vehicle, tcm);
    (run.trace, run.error)
}

/// [`simulate`] with the bus log and, for a real-time TCM, the plant paced by the wall clock
/// and its jitter.
pub fn simulate_full(case: &Case, vehicle: &VehicleParams, tcm: &TcmSpec) -> SimRun {
    let dt = case.step_s.unwrap_or(DEFAULT_STEP_S);
    let init = &case.initial;
    let forward = matches!(init.prndl, Prndl::Drive | Prndl::Low);
    let plant_gear = match init.prndl {
        Prndl::Drive | Prndl::Low => init.gear as i8,
        Prndl::Reverse => -1,
        Prndl::Park | Prndl::Neutral => 0,
    };
    let steps = (case.duration_s / dt).round() as usize;
    let mut run = SimRun {
        trace: Trace::with_capacity(dt, steps),
        error: None,
        bus_log: Vec::new(),
        real_time: None,
    };
    let ic = InitialConditions {
        speed_mps: init.speed_mps,
        gear: plant_gear,
        throttle_frac: init.throttle_frac,
    };
    let mut plant = match Plant::new(vehicle.clone(), dt, ic) {
        Ok(p) => p,
        Err(e) => {
            run.error = Some(format!("cannot build the plant: {e}"));
            return run;
        }
    };
    let lever = bench_io::lever(init.prndl);
    let tcm_gear = if forward { init.gear as i8 } else { 0 };
    let mut link = match tcm.build(lever, tcm_gear, vehicle) {
        Ok(link) => link,
        Err(e) => {
            run.error = Some(format!("cannot reach the TCM: {e}"));
            return run;
        }
    };
    if !link.reports_diagnostics() && needs_diagnostics(case) {
        run.error = Some(
            "the case judges the TCM's DTCs or limp home, but this TCM link does not report \
             them (the signal map has no outputs.dtc_bits and outputs.limp_home)"
                .into(),
        );
        return run;
    }
    let wiring = WiringParams::default();
    let (tft_lo, tft_hi) = link.tft_range_c();
    let tft_fault = case
        .faults
        .iter()
        .any(|f| f.pin == fault_injection::Pin::Tft);
    if tft_fault && (tft_lo > wiring.tft_high_rail_c || tft_hi < wiring.tft_low_rail_c) {
        run.error = Some(format!(
            "the case puts a fault on the TFT pin, but this TCM link carries {tft_lo}..{tft_hi} deg C \
             only (the signal map's TFT curve); the input's rails ({} and {} deg C) would arrive \
             clamped into range",
            wiring.tft_high_rail_c, wiring.tft_low_rail_c
        ));
        return run;
    }
    let bob = match BreakoutBox::new(case.faults.clone(), wiring) {
        Ok(b) => b,
        Err(e) => {
            run.error = Some(format!("break-out box: {e}"));
            return run;
        }
    };
    let mut outputs = link.initial_outputs();
    let mut coils = bob.coils(0.0, &outputs.solenoid_current_a);
    plant.settle_hydraulics(&coils.coil_a, init.tft_c);
    let mut driver = DriverState::from_initial(init);
    let mut timeline = Timeline::new(&case.timeline);
    let mut recorder = Recorder::new(dt);
    let tcm_every = ((link.period_s() / dt).round() as usize).max(1);
    let mut signals = plant.signals();
    let mut pins = PinReadings {
        tiss_rad_s: signals.turbine_rad_s,
        toss_rad_s: signals.output_rad_s,
        faults_acting: 0,
    };
    let mut row = recorder.row(&signals, &outputs, &driver, &pins);
    let paced = link.paced();
    let mut pacer = paced.then(|| Pacer::start(dt, steps));
    for step in 0..steps {
        if let Some(p) = pacer.as_mut() {
            p.wait_for(step);
        }
        let t = step as f64 * dt;
        if step % tcm_every == 0 {
            timeline.evaluate_conditions(t, &row);
            timeline.apply(t, &mut driver, signals.engine_rad_s);
            let inputs = bench_io::tcm_inputs(&signals, &driver, &coils.sense_a, &bob, t);
            pins.tiss_rad_s = inputs.tiss_rad_s;
            pins.toss_rad_s = inputs.toss_rad_s;
            match link.step(&inputs) {
                Ok(o) => outputs = o,
                Err(e) => {
                    run.error = Some(format!("TCM link failed at t = {t:.3} s: {e}"));
                    break;
                }
            }
        } else {
            timeline.apply(t, &mut driver, signals.engine_rad_s);
            if paced {
                match link.poll() {
                    Ok(Some(o)) => outputs = o,
                    Ok(None) => {}
                    Err(e) => {
                        run.error = Some(format!("TCM link failed at t = {t:.3} s: {e}"));
                        break;
                    }
                }
            }
        }
        coils = bob.coils(t, &outputs.solenoid_current_a);
        pins.faults_acting = bob.acting(t).count();
        if let Err(e) = plant.step(&bench_io::plant_inputs(&coils.coil_a, &driver)) {
            run.error = Some(e.to_string());
            break;
        }
        signals = plant.signals();
        row = recorder.row(&signals, &outputs, &driver, &pins);
        run.trace.push(&row);
    }
    run.real_time = pacer.map(|p| p.stats());
    run.bus_log = link.take_bus_log();
    run
}

/// Runs a case and evaluates its checks.
pub fn run_case(case: &Case, vehicle: &VehicleParams, tcm: &TcmSpec, tcm_name: &str) -> CaseRun {
    let start = Instant::now();
    let max_overruns = tcm.max_overruns();
    let SimRun {
        trace,
        error,
        bus_log,
        real_time,
    } = simulate_full(case, vehicle, tcm);
    let gb = Gearbox {
        ratios: vehicle.gearbox.ratios,
        reverse_ratio: vehicle.gearbox.reverse_ratio,
    };
    let checks = if error.is_none() {
        checks::evaluate(&case.checks, &trace, &gb)
    } else {
        Vec::new()
    };
    // A run that could not keep real time is an invalid bench run, whatever its checks say.
    let error = error.or_else(|| {
        real_time
            .as_ref()
            .and_then(|s| s.invalid_reason(max_overruns))
    });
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
        real_time,
        dtcs: crate::checks::state_checks::dtc_summary(&trace),
    };
    CaseRun {
        result,
        trace,
        bus_log,
    }
}
