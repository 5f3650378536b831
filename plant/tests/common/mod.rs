//! Helpers shared by the plant's integration tests.
#![allow(dead_code)]

pub mod tractor;

use plant::{Element, InitialConditions, Plant, PlantInputs, VehicleParams, SOLENOID_COUNT};

pub fn seed_vehicle() -> VehicleParams {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../cases/vehicles/seed-6at.toml"
    );
    let text = std::fs::read_to_string(path).expect("seed vehicle file");
    toml::from_str(&text).expect("seed vehicle parses")
}

/// Normally-high solenoids (UD, OD, 35R) apply at low current.
pub fn normally_high(e: Element) -> bool {
    matches!(e, Element::Ud | Element::Od | Element::C35r)
}

/// Currents that apply exactly `applied` and release everything else.
pub fn currents(applied: &[Element]) -> [f64; SOLENOID_COUNT] {
    let mut out = [0.0; SOLENOID_COUNT];
    for (i, e) in Element::HYDRAULIC.iter().enumerate() {
        let on = applied.contains(e);
        out[i] = match (normally_high(*e), on) {
            (true, true) => 0.05,
            (true, false) => 0.85,
            (false, true) => 0.85,
            (false, false) => 0.0,
        };
    }
    out
}

pub fn plant(speed_mps: f64, gear: i8, applied: &[Element]) -> (Plant, PlantInputs) {
    let mut p = Plant::new(
        seed_vehicle(),
        1e-3,
        InitialConditions {
            speed_mps,
            gear,
            throttle_frac: 0.0,
        },
    )
    .expect("plant builds");
    let inputs = PlantInputs {
        solenoid_current_a: currents(applied),
        ..PlantInputs::default()
    };
    p.settle_hydraulics(&inputs.solenoid_current_a, inputs.tft_c);
    (p, inputs)
}
