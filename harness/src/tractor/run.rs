//! One tractor case closed-loop: the tractor plant ([`plant::dct::TractorPlant`]) every
//! plant step, the tractor TCU behind a [`TractorLink`] (the reference or a faulty variant
//! in process, or a module on a bus) every 10 ms task,
//! the break-out box between them (the sensors the TCU reads, the valve currents the plant
//! gets), the case's timeline setting the driver's and the field's inputs; every step a
//! trace row, and at the end the checks.
//!
//! A button press is latched until the next task reads it (a press is an event, not a
//! level). The harness owns the clock: the plant and the TCU are stepped with the case's
//! times only, so the same case gives the same trace, bit for bit. A TCU on its own clock
//! ([`TractorLink::paced`]) is the exception: the plant then keeps the wall clock
//! (`crate::closed_loop::pacing`, from the first task's answer on), takes the TCU's
//! commands the step they arrive, and the result carries the loop's jitter; a run with
//! more overruns than its limit is an invalid bench run.

use std::f64::consts::PI;
use std::time::Instant;

use contract::timing::TASK_PERIOD_S;
use contract::tractor::{Shuttle, TcuInputs, TcuOutputs};
use fault_injection::tractor::{TractorBox, TractorSensors, TractorValves, TractorWiringParams};
use plant::dct::{SyncState, TractorInputs, TractorParams, TractorPlant, TractorSignals};
use plant::powertrain::Powertrain;

use super::case::{ShuttleLever, TractorCase, TractorInput};
use super::checks;
use super::design::TractorDesign;
use super::link::TractorLink;
use super::signals as sig;
use super::trace::{TractorRow, TractorTrace};
use crate::closed_loop::pacing::Pacer;
use crate::result::CaseResult;
use crate::run::interrupt::Limits;

const RPM_PER_RAD_S: f64 = 30.0 / PI;

/// A run: the result and the trace (empty when the case could not start).
#[derive(Debug, Clone)]
pub struct TractorRun {
    pub result: CaseResult,
    pub trace: TractorTrace,
}

/// The driver's and the field's inputs now.
#[derive(Debug, Clone, Copy)]
struct Driver {
    engine_target_rpm: f64,
    shuttle: ShuttleLever,
    range: Option<usize>,
    grade_pct: f64,
    work_force_kn: f64,
    brake_nm: f64,
    key_start: bool,
    upshift: bool,
    downshift: bool,
}

impl Driver {
    fn apply(&mut self, input: TractorInput) {
        match input {
            TractorInput::EngineTargetRpm(v) => self.engine_target_rpm = v,
            TractorInput::Shuttle(v) => self.shuttle = v,
            TractorInput::Range(v) => self.range = v,
            TractorInput::Shift { up: true } => self.upshift = true,
            TractorInput::Shift { up: false } => self.downshift = true,
            TractorInput::GradePct(v) => self.grade_pct = v,
            TractorInput::WorkForceKn(v) => self.work_force_kn = v,
            TractorInput::BrakeNm(v) => self.brake_nm = v,
            TractorInput::Key { start } => self.key_start = start,
        }
    }
}

fn range_code(r: Option<usize>) -> f64 {
    r.map_or(-1.0, |r| r as f64)
}

fn sync_code(sides: &[SyncState; 2]) -> f64 {
    let code = |s: &SyncState| match s {
        SyncState::Open => 0.0,
        SyncState::Synchronizing { .. } => 1.0,
        SyncState::Indexing => 2.0,
        SyncState::Engaged => 3.0,
    };
    let (a, b) = (code(&sides[0]), code(&sides[1]));
    if a >= b && a > 0.0 {
        -a
    } else {
        b
    }
}

/// The bodies whose speeds the sensors read, in the box's order (engine, odd, even, range,
/// rear), then the axle.
const MEASURED_BODIES: [&str; 6] = [
    "engine",
    "odd_shaft",
    "even_shaft",
    "range_shaft",
    "rear_shaft",
    "axle",
];

/// Each measured body's row over the powertrain's independent speeds, derived once.
pub(super) struct BodyRows(Vec<Vec<f64>>);

impl BodyRows {
    pub(super) fn of(pt: &Powertrain) -> Result<BodyRows, String> {
        MEASURED_BODIES
            .iter()
            .map(|b| {
                pt.body_row(b)
                    .ok_or_else(|| format!("the powertrain has no body `{b}`"))
            })
            .collect::<Result<_, _>>()
            .map(BodyRows)
    }

    /// The shaft speeds in the box's order and the axle's, rad/s.
    pub(super) fn speeds(&self, plant: &TractorPlant) -> ([f64; 5], f64) {
        let x = plant.speeds_rad_s();
        let v = |k: usize| -> f64 { self.0[k].iter().zip(x).map(|(a, b)| a * b).sum() };
        ([v(0), v(1), v(2), v(3), v(4)], v(5))
    }
}

/// Runs `case` on powertrain `pt` against the tractor TCU behind `link`; `tcm_name` names
/// it in the result. The TCU must run at the contract's task period (10 ms).
pub fn run_tractor_case(
    case: &TractorCase,
    pt: &Powertrain,
    link: &mut dyn TractorLink,
    tcm_name: &str,
) -> TractorRun {
    run_tractor_case_stoppable(case, pt, link, tcm_name, &Limits::default(), 0)
}

/// [`run_tractor_case`] that a second signal or its wall-clock limit (`limits`) stops at
/// the next TCU task (its result then an error that says which); a paced run with more
/// than `max_overruns` overruns is an invalid bench run.
pub fn run_tractor_case_stoppable(
    case: &TractorCase,
    pt: &Powertrain,
    link: &mut dyn TractorLink,
    tcm_name: &str,
    limits: &Limits,
    max_overruns: usize,
) -> TractorRun {
    let stop = limits.for_case();
    let started = Instant::now();
    let mut result = CaseResult::unrun(
        &case.name,
        &case.source,
        tcm_name,
        &case.powertrain,
        case.step_s,
    );
    let fail = |mut result: CaseResult, e: String| {
        result.error = Some(e);
        result.wall_time_s = started.elapsed().as_secs_f64();
        TractorRun {
            result,
            trace: TractorTrace::default(),
        }
    };
    let design = match TractorDesign::of(pt) {
        Ok(d) => d,
        Err(e) => return fail(result, format!("the powertrain is not a tractor's: {e}")),
    };
    let rows = match BodyRows::of(pt) {
        Ok(r) => r,
        Err(e) => return fail(result, format!("the powertrain is not a tractor's: {e}")),
    };
    let mut plant = match TractorPlant::new(pt.clone(), TractorParams::tractor()) {
        Ok(p) if !case.initial.engine_running => p.with_engine_stopped(),
        Ok(p) => p,
        Err(e) => return fail(result, format!("cannot build the tractor plant: {e}")),
    };
    let wiring = match TractorBox::new(case.faults.clone(), TractorWiringParams::default()) {
        Ok(b) => b,
        Err(e) => return fail(result, e),
    };
    let dt = case.step_s;
    let task_steps = ((TASK_PERIOD_S / dt).round() as usize).max(1);
    let steps = (case.duration_s / dt).round() as usize;
    let i = case.initial;
    let mut driver = Driver {
        engine_target_rpm: i.engine_target_rpm,
        shuttle: i.shuttle,
        range: i.range,
        grade_pct: i.grade_pct,
        work_force_kn: i.work_force_kn,
        brake_nm: i.brake_nm,
        key_start: false,
        upshift: false,
        downshift: false,
    };
    let mut events = case.timeline.iter().peekable();
    // The speeds the plant ends each step at (its state before the next).
    let (mut shaft_rad_s, _) = rows.speeds(&plant);
    // Room for a minute of rows at first; the trace grows past it.
    let mut trace = TractorTrace::with_capacity(steps.min(60_000));
    let mut signals: Option<TractorSignals> = None;
    let mut out = TcuOutputs::default();
    let paced = link.paced();
    let mut pacer: Option<Pacer> = None;
    for k in 0..steps {
        if let Some(p) = pacer.as_mut() {
            p.wait_for(k);
        }
        let t = k as f64 * dt;
        while let Some(e) = events.next_if(|e| e.at_s <= t + 0.5 * dt) {
            driver.apply(e.input);
        }
        let task = k % task_steps == 0;
        let (pressed_up, pressed_down) = (task && driver.upshift, task && driver.downshift);
        if task {
            if let Some(why) = stop.reason() {
                result.sim_duration_s = t;
                result.real_time = pacer.map(|p| p.stats());
                return fail(result, format!("{why} (at {t:.3} s of simulated time)"));
            }
            let ideal = TractorSensors {
                speed_rad_s: shaft_rad_s,
                sleeve_mm: signals.as_ref().map_or([0.0; 4], |s| s.sleeve_mm),
                clutch_kpa: signals.as_ref().map_or([0.0; 4], |s| s.clutch_kpa),
            };
            let read = wiring.sensors(t, &ideal);
            let inp = TcuInputs {
                upshift: driver.upshift,
                downshift: driver.downshift,
                range_lever: driver.range,
                shuttle: match driver.shuttle {
                    ShuttleLever::Forward => Shuttle::Forward,
                    ShuttleLever::Neutral => Shuttle::Neutral,
                    ShuttleLever::Reverse => Shuttle::Reverse,
                },
                target_engine_rad_s: driver.engine_target_rpm / RPM_PER_RAD_S,
                engine_rad_s: read.speed_rad_s[0],
                odd_shaft_rad_s: read.speed_rad_s[1],
                even_shaft_rad_s: read.speed_rad_s[2],
                range_shaft_rad_s: read.speed_rad_s[3],
                rear_shaft_rad_s: read.speed_rad_s[4],
                sleeve_mm: read.sleeve_mm,
                clutch_kpa: read.clutch_kpa,
            };
            out = match link.task(&inp) {
                Ok(out) => out,
                Err(e) => {
                    result.sim_duration_s = t;
                    result.real_time = pacer.map(|p| p.stats());
                    return fail(result, format!("at {t:.3} s: {e}"));
                }
            };
            driver.upshift = false;
            driver.downshift = false;
            if paced && pacer.is_none() {
                // The wall clock starts when the TCU has answered its power cycle.
                let mut p = Pacer::start(dt, steps);
                p.wait_for(k);
                pacer = Some(p);
            }
        } else if paced {
            match link.poll() {
                Ok(Some(o)) => out = o,
                Ok(None) => {}
                Err(e) => {
                    result.sim_duration_s = t;
                    result.real_time = pacer.map(|p| p.stats());
                    return fail(result, format!("at {t:.3} s: {e}"));
                }
            }
        }
        let valves = wiring.valves(
            t,
            &TractorValves {
                clutch_ma: out.clutch_ma,
                sync_ma: out.sync_ma,
            },
        );
        let inp = TractorInputs {
            clutch_ma: valves.clutch_ma,
            sync_ma: valves.sync_ma,
            range: out.range,
            engine_target_rad_s: out.engine_target_rad_s,
            brake_nm: driver.brake_nm,
            grade_frac: driver.grade_pct / 100.0,
            work_force_n: driver.work_force_kn * 1e3,
            starter: driver.key_start,
        };
        let s = match plant.step(&inp, dt) {
            Ok(s) => s,
            Err(e) => {
                result.sim_duration_s = t;
                result.real_time = pacer.map(|p| p.stats());
                return fail(result, format!("the tractor plant failed at {t:.3} s: {e}"));
            }
        };
        let (shaft, axle) = rows.speeds(&plant);
        shaft_rad_s = shaft;
        if !shaft.iter().chain([&axle]).all(|v| v.is_finite()) {
            result.sim_duration_s = t;
            result.real_time = pacer.map(|p| p.stats());
            return fail(result, format!("the tractor plant diverged at {t:.3} s"));
        }
        let mut row: TractorRow = [0.0; sig::TRACTOR_SIGNAL_COUNT];
        row[sig::TIME_S] = (k + 1) as f64 * dt;
        row[sig::SHUTTLE] = driver.shuttle.code();
        row[sig::RANGE_LEVER] = range_code(driver.range);
        row[sig::UPSHIFT] = pressed_up as u8 as f64;
        row[sig::DOWNSHIFT] = pressed_down as u8 as f64;
        row[sig::ENGINE_TARGET_RPM] = driver.engine_target_rpm;
        row[sig::GRADE_PCT] = driver.grade_pct;
        row[sig::WORK_FORCE_KN] = driver.work_force_kn;
        row[sig::BRAKE_NM] = driver.brake_nm;
        row[sig::KEY_START] = driver.key_start as u8 as f64;
        row[sig::ENGINE_RUNNING] = s.engine_running as u8 as f64;
        row[sig::GEAR] = out.gear as f64;
        row[sig::TARGET_GEAR] = out.target_gear as f64;
        row[sig::TCU_PHASE] = out.phase.code() as f64;
        row[sig::RANGE_CMD] = range_code(out.range);
        row[sig::RANGE_REFUSED] = out.range_refused as u8 as f64;
        row[sig::PRESELECT_FAILED] = out.preselect_failed as u8 as f64;
        for c in 0..4 {
            row[sig::CLUTCH_MA + c] = out.clutch_ma[c];
            row[sig::CLUTCH_KPA + c] = s.clutch_kpa[c];
            row[sig::SLEEVE_MM + c] = s.sleeve_mm[c];
            row[sig::SYNC_STATE + c] = sync_code(&s.sync_states[c]);
            row[sig::SYNC_MA + 2 * c] = out.sync_ma[c][0];
            row[sig::SYNC_MA + 2 * c + 1] = out.sync_ma[c][1];
        }
        row[sig::ENGINE_RPM] = shaft[0] * RPM_PER_RAD_S;
        row[sig::ENGINE_TORQUE_NM] = s.engine_torque_nm;
        row[sig::ODD_SHAFT_RPM] = shaft[1] * RPM_PER_RAD_S;
        row[sig::EVEN_SHAFT_RPM] = shaft[2] * RPM_PER_RAD_S;
        row[sig::RANGE_SHAFT_RPM] = shaft[3] * RPM_PER_RAD_S;
        row[sig::REAR_SHAFT_RPM] = shaft[4] * RPM_PER_RAD_S;
        row[sig::AXLE_RPM] = axle * RPM_PER_RAD_S;
        row[sig::VEHICLE_SPEED_KPH] = s.vehicle_mps * 3.6;
        row[sig::ACCEL_MPS2] = s.accel_mps2;
        row[sig::RANGE_ENGAGED] = range_code(s.range_engaged);
        trace.push(&row);
        signals = Some(s);
    }
    result.sim_duration_s = steps as f64 * dt;
    result.checks = checks::evaluate(case, &trace, &design);
    result.real_time = pacer.map(|p| p.stats());
    // A run that could not keep real time is an invalid bench run, whatever its checks say.
    result.error = result
        .real_time
        .as_ref()
        .and_then(|s| s.invalid_reason(max_overruns));
    result.wall_time_s = started.elapsed().as_secs_f64();
    TractorRun { result, trace }
}
