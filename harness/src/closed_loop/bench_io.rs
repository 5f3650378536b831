//! Bench I/O: what the bench's sensor simulation presents to the TCM (speed sensors, pedal,
//! brake switch, PRNDL, TFT, the ECM's engine speed and torque) and how the TCM's solenoid
//! drivers reach the plant's hydraulics, through the break-out box (`fault_injection`): the
//! sensor side before the TCM link, the coil side before the plant. The TCM's torque
//! intervention reaches the plant's ECM as CAN does, past the break-out box.

use contract::io::{Lever, TcmInputs};
use fault_injection::{BreakoutBox, SensorSide};
use plant::{PlantInputs, PlantSignals, SOLENOID_COUNT};

use super::driver::DriverState;
use crate::case::model::Prndl;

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

/// TCM inputs sampled from the plant and the driver as the TCM's pins read them through the
/// break-out box at `time_s`; `sense_a` is what the coils carried (the drivers' feedback);
/// `speed_scale` is what the speed sensors report over the true shaft speed (the vehicle
/// file's `[sensors] speed_scale`, 1 unless a tone wheel reads off).
pub fn tcm_inputs(
    s: &PlantSignals,
    d: &DriverState,
    sense_a: &[f64; SOLENOID_COUNT],
    bob: &BreakoutBox,
    time_s: f64,
    speed_scale: f64,
) -> TcmInputs {
    let pins = bob.sensors(
        time_s,
        SensorSide {
            tiss_rad_s: s.turbine_rad_s * speed_scale,
            toss_rad_s: s.output_rad_s * speed_scale,
            tft_c: d.tft_c,
            brake_switch: d.brake_switch_closed(),
        },
    );
    TcmInputs {
        tiss_rad_s: pins.tiss_rad_s,
        toss_rad_s: pins.toss_rad_s,
        throttle_frac: d.throttle_frac,
        brake_switch: pins.brake_switch,
        lever: lever(d.lever),
        tft_c: pins.tft_c,
        engine_rad_s: s.engine_rad_s,
        engine_torque_nm: s.engine_torque_nm,
        solenoid_sense_a: *sense_a,
    }
}

/// Plant inputs from the coil currents (the TCM's held commands through the break-out box),
/// the engine torque reduction the TCM asks the ECM for over CAN, and the driver. The TCM's
/// solenoid order is the plant's hydraulic element order (UD, OD, 2-6, 3-5-R, LR, TCC).
pub fn plant_inputs(
    coil_a: &[f64; SOLENOID_COUNT],
    torque_reduction_nm: f64,
    d: &DriverState,
) -> PlantInputs {
    debug_assert!(solenoids_drive_the_plants_elements());
    let current = *coil_a;
    PlantInputs {
        solenoid_current_a: current,
        throttle_frac: d.throttle_frac,
        brake_pedal_force_n: d.brake_pedal_force_n,
        brake_switch: d.brake_switch,
        park: d.lever == Prndl::Park,
        grade_frac: d.grade_frac,
        tft_c: d.tft_c,
        engine_speed_rad_s: d.engine_speed_rad_s,
        engine_torque_nm: d.engine_torque_nm,
        brake_demand_nm: d.brake_demand_nm,
        engine_torque_reduction_nm: torque_reduction_nm,
    }
}

/// Whether the contract's solenoid order is the plant's hydraulic element order (the coil
/// currents pass from one to the other by index).
pub fn solenoids_drive_the_plants_elements() -> bool {
    contract::io::Solenoid::ALL
        .iter()
        .zip(plant::Element::HYDRAULIC)
        .all(|(s, e)| s.element_name() == e.name())
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_contracts_solenoid_order_is_the_plants_hydraulic_order() {
        assert!(super::solenoids_drive_the_plants_elements());
    }
}
