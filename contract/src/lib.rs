//! The bench contract: what every TCM on the bench is judged by, owned by the bench and not
//! by any one TCM. The reference TCM (`tcm`) implements it; the case language, the checks,
//! the CAN layer and the break-out box depend on it, never on the reference TCM.
//!
//! - [`io`]: the TCM's inputs and outputs (`TcmInputs`, `TcmOutputs`), its solenoids in the
//!   order of the plant's hydraulic elements ([`io::Solenoid::element_name`], checked by the
//!   harness against the plant), lever and shift phase.
//! - [`dtc`]: the DTC vocabulary (code, meaning, limp home, the pins a fault shows on), the
//!   bit of each in `TcmOutputs::dtc_bits`, and its UDS number.
//! - [`timing`]: the TCM task period and the plant's default step.
//! - [`tft`]: the fluid-temperature sensor's rails and its plausible range.
//! - [`table`]: the piecewise-linear lookup every curve of the bench uses.
//! - [`tractor`]: the DCT tractor TCU's inputs and outputs (the third seed's tables 2-4).
//!
//! Pure: no I/O, no clocks.

pub mod dtc;
pub mod io;
pub mod table;
pub mod tft;
pub mod timing;
pub mod tractor;
