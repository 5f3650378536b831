//! The transmission fluid temperature sensor as the bench wires it and a TCM judges it.

/// What a cut thermistor or one shorted to battery reads (the pull-up's rail: coldest), deg C.
pub const HIGH_RAIL_C: f64 = -50.0;
/// What a thermistor shorted to ground reads (the ground rail: hottest), deg C.
pub const LOW_RAIL_C: f64 = 160.0;
/// Readings below this are out of the sensor's range (P0713, circuit high), deg C.
pub const PLAUSIBLE_MIN_C: f64 = -45.0;
/// Readings above this are out of the sensor's range (P0712, circuit low), deg C.
pub const PLAUSIBLE_MAX_C: f64 = 155.0;
