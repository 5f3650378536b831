//! Reporters: everything the harness writes for humans and CI once cases have run.
//!
//! - [`summary_table`]: the fixed-width table printed at the end of `shiftbench run`;
//! - [`Progress`]: the live one-line status on a terminal while cases run;
//! - [`junit_xml`] / [`write_junit`]: JUnit XML for CI, one suite per case file;
//! - [`write_trace_csv`] / [`write_csv`] / [`trace_file_name`]: a recorded trace as CSV;
//! - [`write_atomic`] / [`write_atomic_with`]: the atomic file replacement every file writer
//!   here goes through;
//! - [`plot`]: SVG line plots (replay overlays, fit trajectories, diagnose's gain).

mod atomic;
pub(crate) mod junit;
mod junit_merge;
mod junit_post;
mod number_text;
pub mod plot;
mod progress;
mod summary;
mod text;
mod trace_csv;
mod trace_mdf;

#[cfg(test)]
pub(crate) mod test_support;

pub use atomic::{check_writable, write_atomic, write_atomic_with, write_files};
pub use junit::{junit_xml, write_junit};
pub use junit_merge::merge_junit;
pub use progress::Progress;
pub use summary::{check_listing, summary_table};
pub use text::verdict_label;
pub use trace_csv::{trace_file_name, write_csv, write_trace_csv};
pub use trace_mdf::{write_columns_mdf, write_trace_mdf};
