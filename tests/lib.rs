//! Shared helpers for the workspace tests: where the bundled cases live.

use std::path::PathBuf;

/// The repository's `cases/` directory.
pub fn cases_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../cases")
}

pub mod recording_gen;
