//! Loading many paths: files and recursively walked directories (sorted, `*.toml`, skipping
//! `vehicles` directories; a directory reached again through a symbolic link is walked once),
//! and the checks that case names are unique across all of them and so are the trace files
//! they name.

use std::collections::{HashMap, HashSet};
use std::fs;
use std::io::ErrorKind;
use std::path::{Path, PathBuf};

use crate::case::error::CaseError;
use crate::case::file_name;
use crate::case::load::{self, NameAt};
use crate::case::model::Case;
use crate::toml_source::SourceText;
use crate::tractor::case_load::is_tractor_case;
use crate::tractor::TractorCase;

/// Cases one run may hold, matrix points included.
pub const MAX_CASES: usize = 10_000;

/// Directories with these names hold vehicle files and CAN databases and signal maps, not
/// cases.
const SKIPPED_DIRS: &[&str] = &["vehicles", "can"];

/// The cases of a walk: the cars' and the tractor's.
#[derive(Debug, Default)]
pub struct Walked {
    pub cases: Vec<Case>,
    pub tractor: Vec<TractorCase>,
}

/// See [`crate::case::load_paths`].
pub(crate) fn load_paths(paths: &[PathBuf]) -> Result<Vec<Case>, Vec<CaseError>> {
    load_all(paths).map(|w| w.cases)
}

/// See [`crate::case::load_all_paths`].
pub(crate) fn load_all(paths: &[PathBuf]) -> Result<Walked, Vec<CaseError>> {
    let mut errors = Vec::new();
    let mut files = Vec::new();
    let mut walked = HashSet::new();
    for path in paths {
        collect(path, &mut files, &mut walked, &mut errors);
    }
    let mut seen = HashSet::new();
    files.retain(|f| seen.insert(fs::canonicalize(f).unwrap_or_else(|_| f.clone())));

    let mut names: HashMap<String, (PathBuf, NameAt)> = HashMap::new();
    let mut stems: HashMap<String, (PathBuf, String)> = HashMap::new();
    let mut cases = Vec::new();
    let mut tractor = Vec::new();
    for file in files {
        let src = match SourceText::read(&file, "case file") {
            Ok(src) => src,
            Err(e) => {
                errors.push(CaseError {
                    file: e.file,
                    line: e.line,
                    col: e.col,
                    message: e.message,
                });
                continue;
            }
        };
        let loaded = if is_tractor_case(src.text()) {
            let t = crate::tractor::case_load::load_source(&src);
            let name = t.name.map(|(name, offset)| {
                let (line, col) = crate::toml_source::line_col(src.text(), offset);
                NameAt { name, line, col }
            });
            let mut errors = t.errors;
            if let Some(case) = t.case {
                if let Some(message) = file_clash(&case.name, &file, &mut stems) {
                    let (line, col) = name.as_ref().map_or((1, 1), |a| (a.line, a.col));
                    errors.push(CaseError {
                        file: file.clone(),
                        line,
                        col,
                        message,
                    });
                }
                tractor.push(case);
            }
            load::Loaded {
                cases: Vec::new(),
                name,
                errors,
            }
        } else {
            load::load_source(src.text(), &file)
        };
        let mut file_errors = loaded.errors;
        let (line, col) = loaded.name.as_ref().map_or((1, 1), |a| (a.line, a.col));
        for case in &loaded.cases {
            if let Some(message) = file_clash(&case.name, &file, &mut stems) {
                file_errors.push(CaseError {
                    file: file.clone(),
                    line,
                    col,
                    message,
                });
            }
        }
        if let Some(at) = loaded.name {
            match names.get(&at.name) {
                Some((first_file, first)) => file_errors.push(CaseError {
                    file: file.clone(),
                    line: at.line,
                    col: at.col,
                    message: format!(
                        "duplicate case name `{}`; first defined at {}:{}:{}",
                        at.name,
                        first_file.display(),
                        first.line,
                        first.col
                    ),
                }),
                None => {
                    names.insert(at.name.clone(), (file.clone(), at));
                }
            }
        }
        file_errors.sort_by_key(|e| (e.line, e.col));
        errors.extend(file_errors);
        cases.extend(loaded.cases);
    }
    let total = cases.len() + tractor.len();
    if total > MAX_CASES {
        let first_over = cases
            .get(MAX_CASES)
            .map(|c| &c.source)
            .or_else(|| tractor.get(MAX_CASES - cases.len()).map(|c| &c.source))
            .expect("a case past the limit");
        errors.push(CaseError::whole_file(
            first_over,
            format!(
                "the run has {total} cases (matrices counted point by point); at most \
                 {MAX_CASES}: split it"
            ),
        ));
    }
    if errors.is_empty() {
        Ok(Walked { cases, tractor })
    } else {
        Err(errors)
    }
}

/// What is wrong with the files case `name` (in `file`) would write: a stem too long for a
/// file name, or one another case's files already take (`stems`: clash key to the file and
/// name of the case that has it).
fn file_clash(
    name: &str,
    file: &Path,
    stems: &mut HashMap<String, (PathBuf, String)>,
) -> Option<String> {
    let stem = file_name::stem(name);
    if stem.len() > file_name::MAX_STEM_BYTES {
        return Some(format!(
            "case name of {} characters; at most {} (its trace file is named after it)",
            name.chars().count(),
            file_name::MAX_STEM_BYTES
        ));
    }
    let key = file_name::clash_key(&stem);
    match stems.get(&key) {
        // The same name twice is reported as a duplicate name.
        Some((_, other)) if other == name => None,
        Some((other_file, other)) => Some(format!(
            "case `{name}` would write the same trace file `{stem}.csv` as case `{other}` ({}); \
             rename one (names are compared as file names: characters other than letters, \
             digits and `_.+=,-[]` count as `_`, upper and lower case alike)",
            other_file.display()
        )),
        None => {
            stems.insert(key, (file.to_path_buf(), name.to_string()));
            None
        }
    }
}

/// Adds `path` (a file) or the case files under it (a directory) to `files`; `walked` holds
/// the directories walked so far (canonical), so that a link back up the tree ends the walk.
fn collect(
    path: &Path,
    files: &mut Vec<PathBuf>,
    walked: &mut HashSet<PathBuf>,
    errors: &mut Vec<CaseError>,
) {
    match fs::metadata(path) {
        Err(e) if e.kind() == ErrorKind::NotFound => {
            errors.push(CaseError::whole_file(path, "no such file or directory"));
        }
        Err(e) => errors.push(CaseError::whole_file(path, format!("cannot access: {e}"))),
        Ok(meta) if meta.is_dir() => walk_dir(path, files, walked, errors),
        Ok(_) => files.push(path.to_path_buf()),
    }
}

fn walk_dir(
    dir: &Path,
    files: &mut Vec<PathBuf>,
    walked: &mut HashSet<PathBuf>,
    errors: &mut Vec<CaseError>,
) {
    if !walked.insert(fs::canonicalize(dir).unwrap_or_else(|_| dir.to_path_buf())) {
        return;
    }
    let entries = match fs::read_dir(dir) {
        Ok(entries) => entries,
        Err(e) => {
            errors.push(CaseError::whole_file(
                dir,
                format!("cannot read the directory: {e}"),
            ));
            return;
        }
    };
    let mut paths = Vec::new();
    for entry in entries {
        match entry {
            Ok(entry) => paths.push(entry.path()),
            Err(e) => errors.push(CaseError::whole_file(
                dir,
                format!("cannot read the directory: {e}"),
            )),
        }
    }
    paths.sort();
    for path in paths {
        if path.is_dir() {
            if path
                .file_name()
                .is_some_and(|n| !SKIPPED_DIRS.iter().any(|d| n == *d))
            {
                walk_dir(&path, files, walked, errors);
            }
        } else if path.is_file() && path.extension().is_some_and(|e| e == "toml") {
            files.push(path);
        }
    }
}
