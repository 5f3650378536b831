//! The shiftbench plant: a physical model of a front-drive vehicle with a 6-speed
//! clutch-to-clutch automatic transmission (the seed papers' A6-type gearbox), from solenoid
//! currents and driver inputs to shaft speeds.
//!
//! Architecture invariant: the plant is pure and deterministic. It knows nothing of CAN,
//! clocks, files or the TCM; the same inputs from the same state give bit-identical outputs.
//! Everything inside is SI; parameters arrive as [`VehicleParams`] (the vehicle file).

pub mod a6_powertrain;
pub mod body;
pub mod box_lcp;
pub mod brakes;
pub mod converter;
pub mod dct;
pub mod driveline;
pub mod element;
pub mod engine;
pub mod extensions;
pub mod friction;
pub mod gear_train;
pub mod hydraulics;
pub mod mechanics;
pub mod numerics;
pub mod plant;
pub mod powertrain;
pub mod stability;
pub mod table;
pub mod tire;
pub mod units;
pub mod vehicle;

pub use element::{Element, ELEMENT_COUNT, SOLENOID_COUNT};
pub use plant::{InitialConditions, Plant, PlantDiverged, PlantInputs, PlantSignals};
pub use vehicle::VehicleParams;
