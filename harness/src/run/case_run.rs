//! One case run and judged: the closed loop ([`crate::closed_loop`]) from the case's initial
//! state against the link the [`TcmSpec`] builds, its timeline as the stimulus and the
//! trace recorder as the observer; then the checks on the trace.

use std::time::Instant;

use fault_injection::{BreakoutBox, WiringParams};
use plant::{InitialConditions, Plant, VehicleParams};

use super::interrupt::{CaseStop, Limits};
use super::tcm_spec::TcmSpec;
use crate::case::model::{Case, Prndl};
use crate::checks::{self, Gearbox};
use crate::closed_loop::driver::DriverState;
use crate::closed_loop::timeline::Timeline;
use crate::closed_loop::{self, bench_io, Observer, Row, StepView};
use crate::link::TcmLink;
use crate::result::CaseResult;
use crate::result::RealTimeStats;
use crate::signals::SIGNAL_COUNT;
use crate::trace::recorder::Recorder;
use crate::trace::Trace;

/// Default plant step, s (the case language's default `step_ms`).
pub use crate::case::model::DEFAULT_STEP_S;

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
    /// What the TCM reported about itself over UDS before the run.
    pub tcm_identity: Option<String>,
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

/// The trace recorder as the closed loop's observer: one full row per step.
struct TraceObserver {
    recorder: Recorder,
    row: Row,
    trace: Trace,
    stop: CaseStop,
}

impl Observer for TraceObserver {
    fn start(&mut self, v: &StepView) {
        self.row = self.recorder.row(v.signals, v.outputs, v.driver, v.pins);
    }

    fn observe(&mut self, v: &StepView) {
        self.row = self.recorder.row(v.signals, v.outputs, v.driver, v.pins);
        self.trace.push(&self.row);
    }

    fn latest_row(&self) -> Option<&Row> {
        Some(&self.row)
    }

    fn stop_reason(&self) -> Option<&'static str> {
        self.stop.reason()
    }
}

/// Why a case cannot run against this link, before anything runs.
fn refuse(case: &Case, link: &dyn TcmLink, wiring: &WiringParams) -> Option<String> {
    if !link.reports_diagnostics() && needs_diagnostics(case) {
        return Some(
            "the case judges the TCM's DTCs or limp home, but this TCM link does not report \
             them (the signal map has no outputs.dtc_bits and outputs.limp_home, nor a [uds] \
             table with dtcs = \"uds\" and a limp_home_did)"
                .into(),
        );
    }
    let tester = case
        .timeline
        .iter()
        .any(|e| matches!(e.action, crate::case::model::Action::Uds(_)));
    if tester && !link.speaks_uds() {
        return Some(
            "the case's timeline sends UDS requests (`uds = ...`), but this TCM link has no \
             UDS (a bus link needs a [uds] table in its signal map)"
                .into(),
        );
    }
    let (tft_lo, tft_hi) = link.tft_range_c();
    let tft_fault = case
        .faults
        .iter()
        .any(|f| f.pin == fault_injection::Pin::Tft);
    if tft_fault && (tft_lo > wiring.tft_high_rail_c || tft_hi < wiring.tft_low_rail_c) {
        return Some(format!(
            "the case puts a fault on the TFT pin, but this TCM link carries {tft_lo}..{tft_hi} deg C \
             only (the signal map's TFT curve); the input's rails ({} and {} deg C) would arrive \
             clamped into range",
            wiring.tft_high_rail_c, wiring.tft_low_rail_c
        ));
    }
    None
}

/// [`simulate`] with the bus log and, for a real-time TCM, the plant paced by the wall clock
/// and its jitter.
pub fn simulate_full(case: &Case, vehicle: &VehicleParams, tcm: &TcmSpec) -> SimRun {
    simulate_stoppable(case, vehicle, tcm, &Limits::default())
}

/// [`simulate_full`] that stops at the next TCM task once a second signal came or the case
/// ran past its wall-clock limit (`limits`).
pub fn simulate_stoppable(
    case: &Case,
    vehicle: &VehicleParams,
    tcm: &TcmSpec,
    limits: &Limits,
) -> SimRun {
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
        trace: Trace::with_capacity(dt, 0),
        error: None,
        bus_log: Vec::new(),
        real_time: None,
        tcm_identity: None,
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
    let wiring = WiringParams::default();
    if let Some(why) = refuse(case, link.as_ref(), &wiring) {
        run.error = Some(why);
        return run;
    }
    let bob = match BreakoutBox::new(case.faults.clone(), wiring) {
        Ok(b) => b,
        Err(e) => {
            run.error = Some(format!("break-out box: {e}"));
            return run;
        }
    };
    let mut observer = TraceObserver {
        recorder: Recorder::new(dt),
        row: [0.0; SIGNAL_COUNT],
        trace: Trace::with_capacity(dt, steps),
        stop: limits.for_case(),
    };
    let mut timeline = Timeline::new(&case.timeline);
    run.tcm_identity = closed_loop::tester::read_identity(link.as_mut());
    let end = closed_loop::run(
        &mut plant,
        link.as_mut(),
        &bob,
        DriverState::from_initial(init),
        steps,
        &mut timeline,
        &mut observer,
    );
    run.trace = observer.trace;
    run.error = end.error;
    run.real_time = end.real_time;
    run.bus_log = link.take_bus_log();
    run
}

/// Runs a case and evaluates its checks.
pub fn run_case(case: &Case, vehicle: &VehicleParams, tcm: &TcmSpec, tcm_name: &str) -> CaseRun {
    run_case_stoppable(case, vehicle, tcm, tcm_name, &Limits::default())
}

/// [`run_case`] that a second signal or its wall-clock limit stops in flight (its result is
/// then an error).
pub fn run_case_stoppable(
    case: &Case,
    vehicle: &VehicleParams,
    tcm: &TcmSpec,
    tcm_name: &str,
    limits: &Limits,
) -> CaseRun {
    let start = Instant::now();
    let max_overruns = tcm.max_overruns();
    let SimRun {
        trace,
        error,
        bus_log,
        real_time,
        tcm_identity,
    } = simulate_stoppable(case, vehicle, tcm, limits);
    let gb = Gearbox {
        ratios: vehicle.gearbox.ratios,
        reverse_ratio: vehicle.gearbox.reverse_ratio,
    };
    let (checks, shifts) = if error.is_none() {
        checks::judge(&case.checks, &trace, &gb)
    } else {
        (Vec::new(), Vec::new())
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
        shifts,
        earlier_attempts: Vec::new(),
        tcm_identity,
    };
    CaseRun {
        result,
        trace,
        bus_log,
    }
}
