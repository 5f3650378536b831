//! Play-back mode: the plant driven by a recording's inputs, as the Delphi bench replayed
//! vehicle data. The engine is a speed source at the recorded engine speed (as the papers
//! did) or a torque source at the recorded ECM torque; the brakes are asked for the recorded
//! calculated brake torque; the gear comes from the recorded commanded gear, executed by the
//! reference TCM (the recorded gear overrides its shift schedule, its shift control fills,
//! ramps and releases the elements), or, when the recording has every solenoid current, from
//! those currents directly. The model's TISS, TOSS, engine and vehicle speeds are kept for
//! comparison with the recorded ones.
//!
//! Play-back is the bench's one closed loop ([`crate::closed_loop`]) with the recording as
//! its stimulus ([`RecordingStimulus`]), the same bench I/O and break-out box (no faults) as
//! a case, and the model's series as its observer; the recorded currents, when they drive
//! the hydraulics, are a TCM link of their own ([`RecordedCurrents`]).

use contract::io::{TcmInputs, TcmOutputs};
use fault_injection::{BreakoutBox, WiringParams};
use plant::{InitialConditions, Plant, VehicleParams};
use tcm::Variant;

use super::converter_state::{lock_mask, plan, recorded_lock, scheduled_lock};
use super::regimes::ShiftPhases;
use crate::case::model::Prndl;
use crate::closed_loop::driver::DriverState;
use crate::closed_loop::{self, Observer, Resync, StepView, Stimulus};
use crate::link::{reference_calibration, InProcess, LinkError, TcmLink, TcmRequest};
use crate::measured::Recording;

/// What drives the engine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EngineSource {
    /// Engine speed prescribed from the recording.
    Speed,
    /// Engine torque prescribed from the recording's ECM torque.
    Torque,
}

/// Where the solenoid currents come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CurrentSource {
    /// The reference TCM executing the recorded commanded gear.
    ReferenceTcm,
    /// The recorded currents (needs all six).
    Recorded,
}

/// What drives the converter clutch in play-back with the reference TCM.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ConverterSource {
    /// The recording's: applied where the recorded engine and turbine turn together
    /// ([`super::converter_state`]).
    #[default]
    Recorded,
    /// The reference TCM's own lock-up schedule.
    Schedule,
}

/// What a play-back takes from the recording and what from the model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Sources {
    pub engine: EngineSource,
    /// `None`: the recorded currents when all six are there, else the reference TCM.
    pub currents: Option<CurrentSource>,
    pub converter: ConverterSource,
    /// Shift phases an estimation leaves out of the comparison, the car re-synchronised
    /// where each ends (none but against a baseline drive whose calibrated model misses
    /// them; play-back itself runs through them either way).
    pub left_out: ShiftPhases,
}

impl Default for Sources {
    fn default() -> Self {
        Sources {
            engine: EngineSource::Speed,
            currents: None,
            converter: ConverterSource::Recorded,
            left_out: ShiftPhases::NONE,
        }
    }
}

impl Sources {
    /// With the current source decided for `rec`.
    pub fn resolved(self, rec: &Recording) -> Sources {
        Sources {
            currents: Some(self.current_source(rec)),
            ..self
        }
    }

    /// The current source for `rec`: as chosen, or the recorded currents when all six are
    /// there, else the reference TCM.
    pub fn current_source(&self, rec: &Recording) -> CurrentSource {
        self.currents.unwrap_or(if rec.has_all_currents() {
            CurrentSource::Recorded
        } else {
            CurrentSource::ReferenceTcm
        })
    }
}

/// The model's outputs, one value per recording sample.
#[derive(Debug, Clone, Default)]
pub struct ModelRun {
    pub tiss_rad_s: Vec<f64>,
    pub toss_rad_s: Vec<f64>,
    pub engine_rad_s: Vec<f64>,
    pub speed_mps: Vec<f64>,
    /// Whether the converter clutch had torque capacity (applied, or applying and slipping).
    pub tcc_engaged: Vec<bool>,
    /// Set when the plant diverged; the series stop there.
    pub error: Option<String>,
}

/// The lever for a recorded gear command.
fn prndl_for(gear: i8) -> Prndl {
    match gear {
        -1 => Prndl::Reverse,
        0 => Prndl::Neutral,
        _ => Prndl::Drive,
    }
}

/// The recording as the closed loop's stimulus: each step's driver inputs are the
/// recording's sample (already on the plant's step), and the car is put back on the recorded
/// speed and position at the shooting instants.
pub struct RecordingStimulus<'r> {
    rec: &'r Recording,
    engine: EngineSource,
    resync_at: &'r [usize],
    next_resync: usize,
    distance_m: Vec<f64>,
    /// Per sample, the converter-clutch state to ask of the TCM (`None`: its schedule).
    tcc_plan: Option<&'r [Option<bool>]>,
}

impl<'r> RecordingStimulus<'r> {
    /// `tcc_plan`: the converter-clutch request per sample, when play-back follows the
    /// recording's converter clutch ([`super::converter_state::plan`]).
    pub fn new(
        rec: &'r Recording,
        engine: EngineSource,
        resync_at: &'r [usize],
        tcc_plan: Option<&'r [Option<bool>]>,
    ) -> Self {
        RecordingStimulus {
            rec,
            engine,
            resync_at,
            next_resync: 0,
            distance_m: if resync_at.is_empty() {
                Vec::new()
            } else {
                rec.distance_m()
            },
            tcc_plan,
        }
    }

    /// The driver inputs of sample `k`.
    pub fn driver_at(&self, k: usize) -> DriverState {
        let rec = self.rec;
        let gear = rec.gear_cmd[k];
        DriverState {
            throttle_frac: rec.throttle_frac[k],
            brake_pedal_force_n: 0.0,
            brake_switch: rec.brake_on[k],
            lever: prndl_for(gear),
            grade_frac: rec.grade_frac.as_ref().map_or(0.0, |g| g[k]),
            tft_c: rec.tft_c.as_ref().map_or(80.0, |t| t[k]),
            engine_speed_rad_s: (self.engine == EngineSource::Speed).then(|| rec.engine_rad_s[k]),
            engine_torque_nm: (self.engine == EngineSource::Torque)
                .then(|| rec.engine_torque_nm[k]),
            brake_demand_nm: Some(rec.brake_torque_nm[k]),
            request: TcmRequest {
                gear: (gear >= 1).then_some(gear),
                tcc_applied: self.tcc_plan.and_then(|p| p.get(k).copied().flatten()),
            },
            uds: None,
        }
    }
}

impl Stimulus for RecordingStimulus<'_> {
    fn resync(&mut self, step: usize) -> Option<Resync> {
        if self.resync_at.get(self.next_resync) != Some(&step) {
            return None;
        }
        self.next_resync += 1;
        Some(Resync {
            speed_mps: self.rec.speed_mps[step],
            distance_m: self.distance_m.get(step).copied().unwrap_or(0.0),
        })
    }

    fn apply(&mut self, step: usize, _time_s: f64, driver: &mut DriverState, _engine: f64) {
        *driver = self.driver_at(step);
    }
}

/// The recorded solenoid currents as the TCM: one "task" per plant step that answers with
/// the currents of that sample (the seed's play-back of recorded TCM outputs).
pub struct RecordedCurrents<'r> {
    rec: &'r Recording,
    step_s: f64,
    next: usize,
}

impl<'r> RecordedCurrents<'r> {
    pub fn new(rec: &'r Recording, step_s: f64) -> Self {
        RecordedCurrents {
            rec,
            step_s,
            next: 0,
        }
    }

    fn at(&self, k: usize) -> TcmOutputs {
        TcmOutputs {
            solenoid_current_a: std::array::from_fn(|i| {
                self.rec.current_a[i].as_ref().map_or(0.0, |c| c[k])
            }),
            ..TcmOutputs::default()
        }
    }
}

impl TcmLink for RecordedCurrents<'_> {
    fn period_s(&self) -> f64 {
        self.step_s
    }

    fn initial_outputs(&self) -> TcmOutputs {
        self.at(0)
    }

    fn step(&mut self, _inputs: &TcmInputs) -> Result<TcmOutputs, LinkError> {
        let k = self.next.min(self.rec.len().saturating_sub(1));
        self.next += 1;
        Ok(self.at(k))
    }

    fn request(&mut self, _request: &TcmRequest) -> Result<(), LinkError> {
        // The recorded currents already are the recorded gear and converter clutch.
        Ok(())
    }
}

/// Torque capacity above which the converter clutch counts as engaged, N m: a released
/// clutch's residual pressure holds a few N m, an engaged one a share of the engine's torque.
const TCC_ENGAGED_NM: f64 = 30.0;

/// The model's series as the closed loop's observer: what the speed sensors report (the
/// model's sensor scale, 1 unless extended), the engine and the vehicle speed.
struct ModelObserver {
    run: ModelRun,
    speed_scale: f64,
}

impl Observer for ModelObserver {
    fn observe(&mut self, v: &StepView) {
        let s = v.signals;
        self.run.tiss_rad_s.push(s.turbine_rad_s * self.speed_scale);
        self.run.toss_rad_s.push(s.output_rad_s * self.speed_scale);
        self.run.engine_rad_s.push(s.engine_rad_s);
        self.run.speed_mps.push(s.speed_mps);
        self.run
            .tcc_engaged
            .push(s.element_capacity_nm[plant::Element::Tcc as usize] > TCC_ENGAGED_NM);
    }
}

/// Plays `rec` (already on the plant's step `step_s`) through the plant of `vehicle`
/// (following the recording's converter clutch when `sources` say so: a first run with the
/// schedule decides where).
pub fn play_back(
    rec: &Recording,
    vehicle: &VehicleParams,
    step_s: f64,
    sources: &Sources,
) -> ModelRun {
    let plan = converter_plan(rec, vehicle, step_s, sources);
    play_back_shooting(rec, vehicle, step_s, sources, &[], plan.as_deref())
}

/// Where play-back with `sources` overrides the reference TCM's converter-clutch schedule:
/// `None` when it does not follow the recording's clutch (recorded currents, or the
/// schedule asked for); else one schedule run compared with the recording.
pub fn converter_plan(
    rec: &Recording,
    vehicle: &VehicleParams,
    step_s: f64,
    sources: &Sources,
) -> Option<Vec<Option<bool>>> {
    let follows = sources.current_source(rec) == CurrentSource::ReferenceTcm
        && sources.converter == ConverterSource::Recorded;
    if !follows {
        return None;
    }
    let schedule = Sources {
        converter: ConverterSource::Schedule,
        ..*sources
    };
    let run = play_back_shooting(rec, vehicle, step_s, &schedule, &[], None);
    let n = run.engine_rad_s.len();
    let locked = lock_mask(&rec.time_s[..n], &run.engine_rad_s, &run.tiss_rad_s);
    let lead_s = reference_calibration(vehicle).tcc_ramp_s;
    // Where the schedule's clutch is engaged and holds the turbine closer to the engine than
    // the car's converter did (the car's slip larger by more than an applied clutch slips).
    let holds_tighter: Vec<bool> = (0..n)
        .map(|k| {
            let slip = |e: f64, t: f64| plant::units::rad_s_to_rpm(e - t).abs();
            run.tcc_engaged[k]
                && slip(rec.engine_rad_s[k], rec.tiss_rad_s[k])
                    > slip(run.engine_rad_s[k], run.tiss_rad_s[k])
                        + super::converter_state::OPEN_SLIP_RPM
        })
        .collect();
    let scheduled = scheduled_lock(&locked, &holds_tighter, step_s);
    Some(plan(&recorded_lock(rec), &scheduled, step_s, lead_s))
}

/// [`play_back`] with the car re-synchronised to the recorded vehicle speed and position
/// along the route at the samples `resync_at` (increasing): multiple shooting, so that an
/// error in one window does not carry into the next.
pub fn play_back_shooting(
    rec: &Recording,
    vehicle: &VehicleParams,
    step_s: f64,
    sources: &Sources,
    resync_at: &[usize],
    tcc_plan: Option<&[Option<bool>]>,
) -> ModelRun {
    let n = rec.len();
    let mut observer = ModelObserver {
        run: ModelRun {
            tiss_rad_s: Vec::with_capacity(n),
            toss_rad_s: Vec::with_capacity(n),
            engine_rad_s: Vec::with_capacity(n),
            speed_mps: Vec::with_capacity(n),
            tcc_engaged: Vec::with_capacity(n),
            error: None,
        },
        speed_scale: vehicle.sensors.speed_scale,
    };
    let g0 = rec.gear_cmd[0];
    let ic = InitialConditions {
        speed_mps: rec.speed_mps[0],
        gear: g0,
        throttle_frac: rec.throttle_frac[0],
    };
    let mut plant = match Plant::new(vehicle.clone(), step_s, ic) {
        Ok(p) => p,
        Err(e) => {
            observer.run.error = Some(format!("cannot build the plant: {e}"));
            return observer.run;
        }
    };
    let currents = sources.current_source(rec);
    let mut stimulus = RecordingStimulus::new(rec, sources.engine, resync_at, tcc_plan);
    let mut link: Box<dyn TcmLink + '_> = match currents {
        CurrentSource::Recorded => Box::new(RecordedCurrents::new(rec, step_s)),
        CurrentSource::ReferenceTcm => {
            let lever = crate::closed_loop::bench_io::lever(prndl_for(g0));
            // The reference TCM's control without its diagnostics: it executes the gears the
            // car's own TCM chose. Its ratio and speed-sensor monitors would judge the model
            // against a car of another structure (a model that slips where the car did not
            // trips an incorrect-ratio code) and drop it into limp home, which the car never
            // did: the recording's gear command says what the car's TCM did.
            Box::new(InProcess::new(
                vehicle,
                Variant::NoDiagnostics,
                lever,
                g0.max(1),
            ))
        }
    };
    let bob = BreakoutBox::new(Vec::new(), WiringParams::default())
        .expect("a box without faults is valid");
    let end = closed_loop::run(
        &mut plant,
        link.as_mut(),
        &bob,
        stimulus.driver_at(0),
        n,
        &mut stimulus,
        &mut observer,
    );
    observer.run.error = end.error;
    observer.run
}
