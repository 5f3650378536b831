//! The reference transmission control module (TCM) for the seed 6-speed automatic.
//!
//! Architecture invariant: pure logic stepped at its own task period (default 10 ms). It
//! sees only what a real TCM sees - TISS, TOSS, throttle, brake switch, PRNDL, TFT, engine
//! speed and torque, its solenoid drivers' current feedback ([`TcmInputs`]) - and commands
//! a current for every solenoid ([`TcmOutputs`]), with on-board diagnostics
//! ([`diagnostics`]) that set trouble codes and limp home. No I/O, clocks or randomness: the harness owns time.

pub mod calibration;
pub mod converter_model;
pub mod diagnostics;
pub mod garage;
pub mod gears;
pub mod io;
pub mod pressure;
pub mod schedule;
pub mod schedule_speed;
pub mod shift;
pub mod tcc;
pub mod tcm;
pub mod tractor;
pub mod uds_server;
pub mod variant;

pub use calibration::Calibration;
pub use io::{Lever, ShiftPhase, Solenoid, TcmInputs, TcmOutputs, SOLENOID_COUNT};
pub use tcm::Tcm;
pub use variant::Variant;
