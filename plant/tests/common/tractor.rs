//! What the tractor's tests share: its powertrain from the bundled description and the
//! design the description's header states (the tests check the derivation against these
//! numbers, not against how the file spells them out).

use plant::powertrain::{Powertrain, PowertrainDescription};

pub const MAIN: [f64; 8] = [2.872, 2.414, 2.028, 1.705, 1.432, 1.204, 1.011, 0.850];
pub const RANGES: [(&str, f64); 4] = [
    ("creep", 30.0),
    ("low", 9.6),
    ("middle", 3.1),
    ("high", 1.0),
];
pub const FINAL_DRIVE: f64 = 21.2;
pub const REVERSE: f64 = -0.909;
pub const TIRE_RADIUS_M: f64 = 0.87;

/// The powertrain of `cases/vehicles/dct-tractor-powertrain.toml`.
pub fn tractor() -> Powertrain {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../cases/vehicles/dct-tractor-powertrain.toml"
    );
    let file: toml::Table = std::fs::read_to_string(path).unwrap().parse().unwrap();
    let desc: PowertrainDescription = file["powertrain"].clone().try_into().unwrap();
    Powertrain::build(&desc).unwrap()
}
