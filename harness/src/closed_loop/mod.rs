//! The closed loop: the one engine every mode of the bench runs. A case (`run`), a
//! play-back of measured data (`replay`, `fit`, `diagnose`) and the performance figures all
//! step the same plant through the same bench I/O and break-out box against a TCM link:
//!
//! ```text
//! stimulus -> driver state -+-> bench I/O (sensors) -> break-out box -> TCM link (per task)
//!                           |                                              |
//!                           +-> plant <- bench I/O (coils) <- break-out box <- outputs (held)
//!                                 |
//!                                 +-> observer (trace recorder, or the model's series)
//! ```
//!
//! The plant steps at its fixed step; the link runs once per task period on inputs sampled
//! then, and its outputs are held in between (zero-order hold). What differs between modes
//! is only the [`Stimulus`] (a case's [`timeline::Timeline`], or a recording) and the
//! [`Observer`] (the trace recorder, or the few series a replay compares). A link that is
//! [`paced`](crate::link::TcmLink::paced) makes the loop keep the wall clock
//! ([`pacing`]); nothing else here reads a clock.
//!
//! - [`driver`]: the inputs a stimulus sets at a step.
//! - [`timeline`]: a case's timeline as a stimulus.
//! - [`bench_io`]: sensor simulation and coil currents through the break-out box.
//! - [`pacing`]: wall-clock pacing and real-time statistics.
//! - [`tester`]: the bench's diagnostic tester (UDS requests of a timeline, DTCs polled from
//!   a TCM that reports them only over UDS).

pub mod bench_io;
pub mod driver;
pub mod pacing;
pub mod tester;
pub mod timeline;

use contract::io::TcmOutputs;
use fault_injection::BreakoutBox;
use plant::{Plant, PlantSignals};

use crate::link::TcmLink;
use crate::result::RealTimeStats;
use crate::signals::SIGNAL_COUNT;
use driver::DriverState;
use pacing::Pacer;

/// One trace row: every signal of the registry at one step, user units.
pub type Row = [f64; SIGNAL_COUNT];

/// Where multiple shooting puts the car back on the recording before a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resync {
    pub speed_mps: f64,
    pub distance_m: f64,
}

/// What drives the loop: the driver and environment inputs at every step.
pub trait Stimulus {
    /// Before `step`: whether the plant is re-synchronised to measured data first.
    fn resync(&mut self, _step: usize) -> Option<Resync> {
        None
    }
    /// At a TCM task, before the inputs are sampled: `latest` is the observer's last row
    /// (conditions of a timeline are evaluated on it).
    fn at_task(&mut self, _time_s: f64, _latest: Option<&Row>) {}
    /// The inputs of `step` at `time_s`; `engine_now_rad_s` is the plant's engine speed (a
    /// ramp of the engine speed starts from it).
    fn apply(&mut self, step: usize, time_s: f64, driver: &mut DriverState, engine_now_rad_s: f64);
}

/// What the break-out box did this step, for the trace.
#[derive(Debug, Clone, Copy, Default)]
pub struct PinReadings {
    /// The speeds the TCM's sensor pins last read.
    pub tiss_rad_s: f64,
    pub toss_rad_s: f64,
    pub faults_acting: usize,
}

/// The state of the loop after a step, as an observer sees it.
pub struct StepView<'a> {
    pub signals: &'a PlantSignals,
    pub outputs: &'a TcmOutputs,
    pub driver: &'a DriverState,
    pub pins: &'a PinReadings,
}

/// What watches the loop.
pub trait Observer {
    /// Once before the first step, with the initial state.
    fn start(&mut self, _view: &StepView) {}
    /// After every plant step.
    fn observe(&mut self, view: &StepView);
    /// The latest full row, for a stimulus whose conditions read signals.
    fn latest_row(&self) -> Option<&Row> {
        None
    }
    /// Why the loop is to stop before its end, asked at every TCM task (the harness's
    /// interrupt); `None` to go on.
    fn stop_reason(&self) -> Option<&'static str> {
        None
    }
}

/// How a loop ended.
#[derive(Debug, Clone, Default)]
pub struct LoopEnd {
    /// Set when the run could not go on to the end (the plant diverged, the link failed).
    pub error: Option<String>,
    /// Jitter and overruns when the loop was paced by the wall clock.
    pub real_time: Option<RealTimeStats>,
}

/// Runs `steps` plant steps from `driver`: the plant as built (its initial conditions set),
/// the link connected and at its power-up outputs.
pub fn run<S: Stimulus + ?Sized, O: Observer + ?Sized>(
    plant: &mut Plant,
    link: &mut dyn TcmLink,
    bob: &BreakoutBox,
    mut driver: DriverState,
    steps: usize,
    stimulus: &mut S,
    observer: &mut O,
) -> LoopEnd {
    let dt = plant.dt_s();
    // What the speed sensors report over the true shaft speeds (1 unless the vehicle file
    // says a tone wheel reads off): the TCM, the trace's pin columns and a replay see it.
    let speed_scale = plant.params().sensors.speed_scale;
    let mut end = LoopEnd::default();
    let mut outputs = link.initial_outputs();
    let mut coils = bob.coils(0.0, &outputs.solenoid_current_a);
    plant.settle_hydraulics(&coils.coil_a, driver.tft_c);
    let tcm_every = ((link.period_s() / dt).round() as usize).max(1);
    let mut signals = plant.signals();
    let mut pins = PinReadings {
        tiss_rad_s: signals.turbine_rad_s * speed_scale,
        toss_rad_s: signals.output_rad_s * speed_scale,
        faults_acting: 0,
    };
    observer.start(&StepView {
        signals: &signals,
        outputs: &outputs,
        driver: &driver,
        pins: &pins,
    });
    let paced = link.paced();
    let mut tester = tester::Tester::new(link);
    let mut pacer = paced.then(|| Pacer::start(dt, steps));
    for step in 0..steps {
        if let Some(p) = pacer.as_mut() {
            p.wait_for(step);
        }
        let t = step as f64 * dt;
        if let Some(r) = stimulus.resync(step) {
            plant.resync_vehicle_speed(r.speed_mps);
            plant.resync_distance(r.distance_m);
            signals = plant.signals();
        }
        if step % tcm_every == 0 {
            if let Some(why) = observer.stop_reason() {
                end.error = Some(format!("{why} at t = {t:.3} s"));
                break;
            }
            stimulus.at_task(t, observer.latest_row());
            stimulus.apply(step, t, &mut driver, signals.engine_rad_s);
            let inputs =
                bench_io::tcm_inputs(&signals, &driver, &coils.sense_a, bob, t, speed_scale);
            pins.tiss_rad_s = inputs.tiss_rad_s;
            pins.toss_rad_s = inputs.toss_rad_s;
            let answered = link
                .request(&driver.request)
                .and_then(|()| link.step(&inputs))
                .and_then(|mut o| {
                    tester.after_task(t, link, driver.uds.take(), &mut o)?;
                    Ok(o)
                });
            match answered {
                Ok(o) => outputs = o,
                Err(e) => {
                    end.error = Some(format!("TCM link failed at t = {t:.3} s: {e}"));
                    break;
                }
            }
        } else {
            stimulus.apply(step, t, &mut driver, signals.engine_rad_s);
            if paced {
                match link.poll() {
                    Ok(Some(mut o)) => {
                        tester.overlay(&mut o);
                        outputs = o;
                    }
                    Ok(None) => {}
                    Err(e) => {
                        end.error = Some(format!("TCM link failed at t = {t:.3} s: {e}"));
                        break;
                    }
                }
            }
        }
        coils = bob.coils(t, &outputs.solenoid_current_a);
        pins.faults_acting = bob.acting(t).count();
        if let Err(e) = plant.step(&bench_io::plant_inputs(
            &coils.coil_a,
            outputs.engine_torque_reduction_nm,
            &driver,
        )) {
            end.error = Some(e.to_string());
            break;
        }
        signals = plant.signals();
        observer.observe(&StepView {
            signals: &signals,
            outputs: &outputs,
            driver: &driver,
            pins: &pins,
        });
    }
    end.real_time = pacer.map(|p| p.stats());
    end
}
