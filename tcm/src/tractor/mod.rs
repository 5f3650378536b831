//! The reference TCU of the DCT tractor (the third seed), with the seed's interface: the
//! driver's inputs of its table 2 (shift up and down, range lever, FWD/REV shuttle, target
//! engine speed), the exchange signals of its table 3 to the HCU (clutch and synchronizer
//! valve currents, the range dog command) and the feedback of its table 4 (shaft speeds,
//! sleeve positions, clutch pressures). It pre-selects the next main gear on the idle shaft
//! and waits for its sleeve, hands over between the odd and even clutches with a torque phase
//! (the on-coming takes the torque as the off-going lets go) and an inertia phase (the
//! on-coming pulls the engine to the new gear's speed), engages the shuttle on a ramp and
//! refuses a range change while the tractor moves (its dogs have no synchronizer).
//!
//! Pure: stepped every task by the caller with the inputs; no I/O, clocks or randomness.

mod gears;
mod io;
mod tcu;

pub use gears::{shaft_of, sleeve_of, Shaft};
pub use io::{Shuttle, TcuInputs, TcuOutputs, TractorPhase};
pub use tcu::{TractorTcu, TractorVariant};
