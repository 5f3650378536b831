//! Running cases: which TCM they run against, one case closed-loop and judged, and a suite of
//! them on worker threads with traces written as they finish.
//!
//! - [`tcm_spec`]: `--tcm` (the reference TCM and its variants, a TCM on a bus).
//! - [`case_run`]: one case through the closed loop, then its checks.
//! - [`suite`]: many cases, vehicle files loaded once, results in case order.
//! - [`interrupt`]: a run stopped by SIGINT or SIGTERM, a case stopped at its wall-clock
//!   limit.
//! - [`partition`]: the part of a suite one job of a CI matrix runs.

pub mod case_run;
pub mod interrupt;
pub mod partition;
pub mod suite;
pub mod tcm_spec;
