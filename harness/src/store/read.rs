//! Reading a results store back (for `compare`): `run.json` and every case record it lists,
//! each problem located (file, line, column, what was expected).

use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;

use super::record::{CaseRecord, RunRecord};
use super::{FORMAT, RUN_FILE};

/// A store as read.
#[derive(Debug, Clone)]
pub struct Store {
    pub dir: PathBuf,
    pub run: RunRecord,
    /// In the order of `run.cases`.
    pub cases: Vec<CaseRecord>,
}

/// Why a store cannot be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StoreError {
    #[error(
        "{0}: not a results store (no run.json; write one with `shiftbench run --results DIR`)"
    )]
    NotAStore(String),
    #[error("{file}: {message}")]
    File { file: String, message: String },
}

/// Reads the store at `dir`.
pub fn load_store(dir: &Path) -> Result<Store, StoreError> {
    let run_path = dir.join(RUN_FILE);
    if !run_path.is_file() {
        return Err(StoreError::NotAStore(dir.display().to_string()));
    }
    let run: RunRecord = read_json(&run_path)?;
    if run.format != FORMAT {
        return Err(StoreError::File {
            file: run_path.display().to_string(),
            message: format!(
                "format `{}` is not one this bench reads (expected `{FORMAT}`)",
                run.format
            ),
        });
    }
    let cases = run
        .cases
        .iter()
        .map(|c| read_json::<CaseRecord>(&dir.join(&c.record)))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Store {
        dir: dir.to_path_buf(),
        run,
        cases,
    })
}

/// A JSON file parsed, an error located at its line and column.
fn read_json<T: DeserializeOwned>(path: &Path) -> Result<T, StoreError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| StoreError::File {
        file: file.clone(),
        message: format!("cannot read: {e}"),
    })?;
    serde_json::from_str(&text).map_err(|e| StoreError::File {
        file: format!("{file}:{}:{}", e.line(), e.column()),
        message: {
            let m = e.to_string();
            m.rsplit_once(" at line ")
                .map_or(m.clone(), |(head, _)| head.to_string())
        },
    })
}
