//! The results store (`shiftbench run --results DIR`): a self-describing record of one run
//! that a later run is compared with (`shiftbench compare`). It owns the layout and the
//! records; the runner fills it, the comparison reads it.
//!
//! Layout: `DIR/run.json` (the run: bench version, TCM, host, start and end, vehicles and
//! case files with their SHA-256, each case's verdict and where its record is),
//! `DIR/cases/<case>.json` (verdict, every check's measured value and limit, every shift's
//! figures, the faults and their timings, the DTCs) and `DIR/traces/<case>.csv` (with the
//! candump log for a TCM on a bus). The store is built in a hidden directory beside `DIR`
//! and renamed into place when the run ends (interrupted runs included), so `DIR` is always
//! a whole store: the previous one or the new one.

pub mod merge;
pub mod read;
pub mod record;
pub mod staging;

pub use read::{load_store, Store, StoreError};
pub use record::{CaseEntry, CaseRecord, CheckRecord, FaultRecord, RunRecord};
pub use staging::RunMeta;
pub use staging::Staging;

/// What `run.json`'s `format` says; a reader refuses another.
pub const FORMAT: &str = "shiftbench-results/1";

/// The run's record in a store.
pub const RUN_FILE: &str = "run.json";

/// The directory of the case records.
pub const CASES_DIR: &str = "cases";

/// The directory of the traces.
pub const TRACES_DIR: &str = "traces";
