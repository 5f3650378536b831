//! Loader tests: helpers here; `valid` checks the produced model, `errors` one test per
//! error class (file, line, column, message), `files` the path walking and cross-file rules.

mod errors;
mod faults;
mod files;
mod valid;

use std::fs;
use std::path::{Path, PathBuf};

use super::{load_str, model::Case, CaseError};

/// The checked-in fixtures: a vehicle under `vehicles/` and one complete case.
pub(super) fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/case_fixtures")
}

/// A (not necessarily existing) case file next to the fixture vehicles, for `load_str`.
pub(super) fn inline_file() -> PathBuf {
    fixtures().join("inline.toml")
}

/// Four lines of valid `[case]`, so test bodies start on line 5.
pub(super) const HEADER: &str = "[case]\nname = \"t\"\nvehicle = \"vehicles/seed-6at.toml\"\n\
                                 duration_s = 40\n";

pub(super) fn load_ok(src: &str) -> Vec<Case> {
    match load_str(src, &inline_file()) {
        Ok(cases) => cases,
        Err(errors) => panic!("unexpected errors:\n{}", render(&errors)),
    }
}

pub(super) fn load_err(src: &str) -> Vec<CaseError> {
    match load_str(src, &inline_file()) {
        Ok(cases) => panic!("expected errors, loaded {} cases", cases.len()),
        Err(errors) => errors,
    }
}

/// The single error of `src` as (line, col, message), checking it names the file.
pub(super) fn only_error(src: &str) -> (usize, usize, String) {
    let errors = load_err(src);
    assert_eq!(errors.len(), 1, "expected one error:\n{}", render(&errors));
    let e = &errors[0];
    assert_eq!(e.file, inline_file());
    (e.line, e.col, e.message.clone())
}

pub(super) fn render(errors: &[CaseError]) -> String {
    errors
        .iter()
        .map(|e| e.to_string())
        .collect::<Vec<_>>()
        .join("\n")
}

/// A scratch directory under the system temp dir, removed on drop.
pub(super) struct TempDir(tempfile::TempDir);

impl TempDir {
    pub(super) fn new(tag: &str) -> TempDir {
        let dir = tempfile::Builder::new()
            .prefix(&format!("shiftbench-case-{tag}-"))
            .tempdir()
            .expect("create temp dir");
        TempDir(dir)
    }

    pub(super) fn path(&self) -> &Path {
        self.0.path()
    }

    /// Writes `contents` to `rel` (creating directories) and returns the full path.
    pub(super) fn write(&self, rel: &str, contents: &str) -> PathBuf {
        let path = self.0.path().join(rel);
        if let Some(parent) = path.parent() {
            fs::create_dir_all(parent).expect("create dirs");
        }
        fs::write(&path, contents).expect("write file");
        path
    }
}
