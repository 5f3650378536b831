//! The bench's break-out box: what sits between the bench I/O (the simulated sensors and the
//! plant's solenoid coils) and the TCM's pins, and the electrical faults an engineer puts on
//! it for a diagnostics test: an open circuit, a short to ground or to battery, a short
//! between two pins, each steady, switched periodically, or chattering like a loose contact.
//!
//! - [`pin`]: the TCM pins the box reaches and the kind of circuit behind each.
//! - [`fault`]: one fault, when it acts and how it switches.
//! - [`wiring`]: what the TCM reads and what the coils carry with the faults acting now.
//! - [`tractor`]: the DCT tractor TCU's pins and box (speed sensors, sleeve position and
//!   clutch pressure sensors, clutch and synchronizer valves), with the same fault kinds.
//!
//! Pure and deterministic: the harness passes the time; a chattering contact is a function
//! of its seed and the time, with no state.

pub mod fault;
pub mod pin;
pub mod tractor;
pub mod wiring;

pub use fault::{Fault, FaultKind, Pattern};
pub use pin::{Pin, PinClass};
pub use wiring::{BreakoutBox, CoilSide, SensorSide, WiringParams};
