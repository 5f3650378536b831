//! The DCT tractor of the third seed on the bench (issue 11): its case language, its trace,
//! its checks and its runner. A tractor case file names a `powertrain` description where a
//! car's names a `vehicle`; `shiftbench run` runs both kinds from one directory, into one
//! summary, one JUnit report and one results store.
//!
//! - [`case`], [`case_load`]: the validated case and its loader (located errors).
//! - [`signals`], [`trace`]: the trace's columns and the trace with its CSV file.
//! - [`design`]: the gears' ratios and shafts as the powertrain description gives them.
//! - [`checks`]: the tractor's check kinds.
//! - [`link`]: the seam to the TCU; [`in_process`] the reference tractor TCU, [`bus_link`]
//!   a TCU on a bus in lockstep and [`realtime_link`] one on its own clock, over the
//!   tractor DBC's frames ([`can_frames`]); [`tcu_process`] the reference tractor TCU
//!   serving a bus (`shiftbench tcm --tractor [--free-running]`).
//! - [`run`]: one case closed-loop (plant, break-out box, TCU);
//!   [`suite`] many, on worker threads, traces written as they finish.
//! - [`recording`], [`replay`]: a tractor's recording and its play-back through the plant
//!   open-loop, with what the model misses; [`fit`] the plant's parameters fitted to it, one
//!   at a time, and the cause named when one explains the miss.

pub mod bus_link;
pub mod can_frames;
pub mod case;
pub mod case_load;
pub mod checks;
pub mod design;
pub mod fit;
pub mod in_process;
pub mod link;
pub mod realtime_link;
pub mod recording;
mod recording_mdf;
pub mod replay;
pub mod run;
pub mod signal_map;
pub mod signals;
pub mod suite;
pub mod tcu_process;
pub mod trace;

#[cfg(test)]
mod tests;

pub use case::TractorCase;
pub use in_process::{run_against_reference, InProcessTractor};
pub use link::TractorLink;
pub use run::{run_tractor_case, TractorRun};
pub use suite::run_tractor_suite;
