//! Play-back mode: the plant driven by a recording's inputs, as the Delphi bench replayed
//! vehicle data. The engine is a speed source at the recorded engine speed (as the papers
//! did) or a torque source at the recorded ECM torque; the brakes are asked for the recorded
//! calculated brake torque; the gear comes from the recorded commanded gear, executed by the
//! reference TCM (the recorded gear overrides its shift schedule, its shift control fills,
//! ramps and releases the elements), or, when the recording has every solenoid current, from
//! those currents directly. The model's TISS, TOSS, engine and vehicle speeds are kept for
//! comparison with the recorded ones.

use plant::{InitialConditions, Plant, PlantInputs, VehicleParams};
use tcm::{Lever, Tcm, TcmInputs, Variant, SOLENOID_COUNT};

use crate::measured::Recording;
use crate::tcm_link::reference_calibration;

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

/// The model's outputs, one value per recording sample.
#[derive(Debug, Clone, Default)]
pub struct ModelRun {
    pub tiss_rad_s: Vec<f64>,
    pub toss_rad_s: Vec<f64>,
    pub engine_rad_s: Vec<f64>,
    pub speed_mps: Vec<f64>,
    /// Set when the plant diverged; the series stop there.
    pub error: Option<String>,
}

/// Lever for a recorded gear command.
fn lever_for(gear: i8) -> Lever {
    match gear {
        -1 => Lever::Reverse,
        0 => Lever::Neutral,
        _ => Lever::Drive,
    }
}

/// Plays `rec` (already on the plant's step `step_s`) through the plant of `vehicle`.
pub fn play_back(
    rec: &Recording,
    vehicle: &VehicleParams,
    step_s: f64,
    engine: EngineSource,
    currents: CurrentSource,
) -> ModelRun {
    play_back_shooting(rec, vehicle, step_s, engine, currents, &[])
}

/// [`play_back`] with the car re-synchronised to the recorded vehicle speed and position
/// along the route at the samples
/// `resync_at` (increasing): multiple shooting, so that an error in one window does not
/// carry into the next.
pub fn play_back_shooting(
    rec: &Recording,
    vehicle: &VehicleParams,
    step_s: f64,
    engine: EngineSource,
    currents: CurrentSource,
    resync_at: &[usize],
) -> ModelRun {
    let n = rec.len();
    let mut run = ModelRun {
        tiss_rad_s: Vec::with_capacity(n),
        toss_rad_s: Vec::with_capacity(n),
        engine_rad_s: Vec::with_capacity(n),
        speed_mps: Vec::with_capacity(n),
        error: None,
    };
    let g0 = rec.gear_cmd[0];
    let tft = |k: usize| rec.tft_c.as_ref().map_or(80.0, |t| t[k]);
    let grade = |k: usize| rec.grade_frac.as_ref().map_or(0.0, |g| g[k]);
    let ic = InitialConditions {
        speed_mps: rec.speed_mps[0],
        gear: g0,
        throttle_frac: rec.throttle_frac[0],
    };
    let mut plant = match Plant::new(vehicle.clone(), step_s, ic) {
        Ok(p) => p,
        Err(e) => {
            run.error = Some(format!("cannot build the plant: {e}"));
            return run;
        }
    };
    let cal = reference_calibration(vehicle);
    let tcm_every = ((cal.period_s / step_s).round() as usize).max(1);
    let mut tcm = Tcm::new(cal, Variant::Reference, lever_for(g0), g0.max(1));
    let recorded = |k: usize| -> [f64; SOLENOID_COUNT] {
        std::array::from_fn(|i| rec.current_a[i].as_ref().map_or(0.0, |c| c[k]))
    };
    let mut current_a = match currents {
        CurrentSource::Recorded => recorded(0),
        CurrentSource::ReferenceTcm => tcm.outputs_now().solenoid_current_a,
    };
    plant.settle_hydraulics(&current_a, tft(0));
    let mut signals = plant.signals();
    let mut next_resync = resync_at.iter().peekable();
    let distance_m = if resync_at.is_empty() {
        Vec::new()
    } else {
        rec.distance_m()
    };
    for k in 0..n {
        if next_resync.next_if(|&&r| r == k).is_some() {
            plant.resync_vehicle_speed(rec.speed_mps[k]);
            plant.resync_distance(distance_m.get(k).copied().unwrap_or(0.0));
            signals = plant.signals();
        }
        let gear = rec.gear_cmd[k];
        if currents == CurrentSource::Recorded {
            current_a = recorded(k);
        } else if k % tcm_every == 0 {
            tcm.request_gear((gear >= 1).then_some(gear));
            let out = tcm.step(&TcmInputs {
                tiss_rad_s: signals.turbine_rad_s,
                toss_rad_s: signals.output_rad_s,
                throttle_frac: rec.throttle_frac[k],
                brake_switch: rec.brake_on[k],
                lever: lever_for(gear),
                tft_c: tft(k),
                engine_rad_s: signals.engine_rad_s,
                engine_torque_nm: signals.engine_torque_nm,
                // Ideal wiring: the coils carried the previous command.
                solenoid_sense_a: current_a,
            });
            current_a = out.solenoid_current_a;
        }
        let inputs = PlantInputs {
            solenoid_current_a: current_a,
            throttle_frac: rec.throttle_frac[k],
            brake_pedal_force_n: 0.0,
            brake_switch: rec.brake_on[k],
            park: false,
            grade_frac: grade(k),
            tft_c: tft(k),
            engine_speed_rad_s: (engine == EngineSource::Speed).then(|| rec.engine_rad_s[k]),
            engine_torque_nm: (engine == EngineSource::Torque).then(|| rec.engine_torque_nm[k]),
            brake_demand_nm: Some(rec.brake_torque_nm[k]),
        };
        if let Err(e) = plant.step(&inputs) {
            run.error = Some(e.to_string());
            break;
        }
        signals = plant.signals();
        // What the speed sensors report (the model's sensor scale, 1 unless extended).
        let scale = vehicle.sensors.speed_scale;
        run.tiss_rad_s.push(signals.turbine_rad_s * scale);
        run.toss_rad_s.push(signals.output_rad_s * scale);
        run.engine_rad_s.push(signals.engine_rad_s);
        run.speed_mps.push(signals.speed_mps);
    }
    run
}
