//! Bench I/O: what the bench's sensor simulation presents to the TCM (speed sensors, pedal,
//! brake switch, PRNDL, TFT, the ECM's engine speed and torque) and how the TCM's solenoid
//! drivers reach the plant's hydraulics. Ideal sensors in this issue; the break-out box
//! (faults) will sit between these two functions and the TCM link.

use plant::{PlantInputs, PlantSignals, SOLENOID_COUNT};
use tcm::{Lever, TcmInputs, TcmOutputs};

use crate::case::model::Prndl;
use crate::driver::DriverState;

/// The lever as the TCM's PRNDL switch reports it.
pub fn lever(p: Prndl) -> Lever {
    match p {
        Prndl::Park => Lever::Park,
        Prndl::Reverse => Lever::Reverse,
        Prndl::Neutral => Lever::Neutral,
        Prndl::Drive => Lever::Drive,
        Prndl::Low => Lever::Low,
    }
}

/// TCM inputs sampled from the plant and the driver.
pub fn tcm_inputs(s: &PlantSignals, d: &DriverState) -> TcmInputs {
    TcmInputs {
        tiss_rad_s: s.turbine_rad_s,
        toss_rad_s: s.output_rad_s,
        throttle_frac: d.throttle_frac,
        brake_switch: d.brake_switch_closed(),
        lever: lever(d.lever),
        tft_c: d.tft_c,
        engine_rad_s: s.engine_rad_s,
        engine_torque_nm: s.engine_torque_nm,
    }
}

/// Plant inputs from the TCM's held outputs and the driver. The TCM's solenoid order is the
/// plant's hydraulic element order (UD, OD, 2-6, 3-5-R, LR, TCC).
pub fn plant_inputs(out: &TcmOutputs, d: &DriverState) -> PlantInputs {
    let mut current = [0.0; SOLENOID_COUNT];
    current.copy_from_slice(&out.solenoid_current_a);
    PlantInputs {
        solenoid_current_a: current,
        throttle_frac: d.throttle_frac,
        brake_pedal_force_n: d.brake_pedal_force_n,
        brake_switch: d.brake_switch,
        park: d.lever == Prndl::Park,
        grade_frac: d.grade_frac,
        tft_c: d.tft_c,
        engine_speed_rad_s: d.engine_speed_rad_s,
        engine_torque_nm: None,
        brake_demand_nm: None,
    }
}
