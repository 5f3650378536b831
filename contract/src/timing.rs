//! The bench's clocks: the TCM task period and the plant's default step.

/// The TCM task period every TCM on the bench runs at, s (lockstep sends a SYNC every
/// period; the reference TCM's calibration and the bus links use it).
pub const TASK_PERIOD_S: f64 = 0.010;

/// The plant step when a case does not state one, s.
pub const DEFAULT_STEP_S: f64 = 0.001;
