//! `shiftbench compare BASELINE CANDIDATE`: two results stores ([`crate::store`]) side by
//! side. [`diff`] finds what changed (status changes, checks, every shift's figures against
//! [`tolerance`] bands, distributions per shift type); [`summary`] writes it for a person
//! and [`junit`] for CI. A regression makes the command exit 1.

pub mod diff;
pub mod junit;
pub mod summary;
pub mod tolerance;

pub use diff::{compare, CaseStatus, Comparison, Finding, Severity};
pub use tolerance::Tolerances;
