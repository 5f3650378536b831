//! shiftbench harness: the case language, the closed-loop runner, the checks and the
//! reporters. The harness owns time, threads and files; the plant and the TCM it drives are
//! pure.

pub mod case;
pub mod report;
pub mod result;
pub mod signals;
pub mod trace;
