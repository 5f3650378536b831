//! Building a results store: a hidden directory beside the target collects the traces while
//! the run goes on; `finish` writes the records and renames it into place, so the target is
//! always a whole store (the previous run's until the rename, this run's after). A run that
//! ends before `finish` leaves nothing: the staging directory is removed when dropped.

use std::io;
use std::path::{Path, PathBuf};

use time::format_description::well_known::Rfc3339;
use time::OffsetDateTime;

use super::record::{
    sha256_of, verdict_name, CaseEntry, CaseRecord, FileHash, RunRecord, StoredCase,
};
use super::{CASES_DIR, FORMAT, RUN_FILE, TRACES_DIR};
use crate::case::file_name::stem;
use crate::case::model::Case;
use crate::result::{CaseResult, Verdict};

/// A results store under construction.
#[derive(Debug)]
pub struct Staging {
    target: PathBuf,
    dir: PathBuf,
    started_utc: String,
    committed: bool,
}

/// What the run was, for `run.json`.
#[derive(Debug, Clone)]
pub struct RunMeta {
    pub tcm: String,
    pub tcm_identity: Option<String>,
    pub interrupted_by_signal: Option<i32>,
}

fn now_utc() -> String {
    OffsetDateTime::now_utc()
        .format(&Rfc3339)
        .unwrap_or_else(|_| "unknown".into())
}

fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .or_else(|_| std::fs::read_to_string("/etc/hostname"))
        .map(|s| s.trim().to_string())
        .ok()
        .filter(|s| !s.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_else(|| "unknown".into())
}

/// Makes every file under `dir` durable: on Linux one `syncfs` of its filesystem (a single
/// journal commit for all the records, where a sync per file took as long as the suite's
/// checks), elsewhere each file synced.
fn sync_tree(dir: &Path) -> io::Result<()> {
    #[cfg(target_os = "linux")]
    {
        use std::os::fd::AsRawFd;
        let d = std::fs::File::open(dir)?;
        // SAFETY: syncfs reads only the descriptor, which `d` keeps open for the call.
        if unsafe { libc::syncfs(d.as_raw_fd()) } == 0 {
            return Ok(());
        }
    }
    fn each(dir: &Path) -> io::Result<()> {
        for entry in std::fs::read_dir(dir)? {
            let path = entry?.path();
            if path.is_dir() {
                each(&path)?;
            } else {
                std::fs::File::open(&path)?.sync_all()?;
            }
        }
        Ok(())
    }
    each(dir)
}

/// Whether `dir` holds a results store (its `run.json`).
pub fn is_store(dir: &Path) -> bool {
    dir.join(RUN_FILE).is_file()
}

impl Staging {
    /// Starts a store that will be `target`. Refused when `target` is a file, or a
    /// directory that is neither empty nor a results store (nothing of the user's is
    /// replaced but an earlier store).
    pub fn create(target: &Path) -> io::Result<Staging> {
        if target.exists() {
            if !target.is_dir() {
                return Err(io::Error::new(
                    io::ErrorKind::InvalidInput,
                    "exists and is not a directory",
                ));
            }
            let empty = std::fs::read_dir(target)?.next().is_none();
            if !empty && !is_store(target) {
                return Err(io::Error::new(
                    io::ErrorKind::InvalidInput,
                    "is a directory that holds files but no run.json; a results store \
                     replaces only an empty directory or an earlier store",
                ));
            }
        }
        let name = target
            .file_name()
            .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "has no directory name"))?
            .to_string_lossy()
            .into_owned();
        let parent = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        std::fs::create_dir_all(&parent)?;
        let dir = parent.join(format!(".{name}.tmp.{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join(CASES_DIR))?;
        std::fs::create_dir_all(dir.join(TRACES_DIR))?;
        Ok(Staging {
            target: target.to_path_buf(),
            dir,
            started_utc: now_utc(),
            committed: false,
        })
    }

    /// Where the suite writes the traces.
    pub fn traces_dir(&self) -> PathBuf {
        self.dir.join(TRACES_DIR)
    }

    /// Writes every case's record and `run.json`, then puts the store in place.
    /// `results` are in the order of `cases`.
    pub fn finish(self, cases: &[Case], results: &[CaseResult], meta: &RunMeta) -> io::Result<()> {
        let stored: Vec<StoredCase> = cases.iter().map(StoredCase::of_case).collect();
        self.finish_stored(&stored, results, meta)
    }

    /// [`Staging::finish`] of cases of any kind (the tractor's too), as the store keeps them.
    pub fn finish_stored(
        self,
        cases: &[StoredCase],
        results: &[CaseResult],
        meta: &RunMeta,
    ) -> io::Result<()> {
        let mut entries = Vec::with_capacity(results.len());
        let mut vehicles: Vec<FileHash> = Vec::new();
        for (case, result) in cases.iter().zip(results) {
            let file_sha256 = sha256_of(&case.source);
            let base = stem(&case.name);
            let record = format!("{CASES_DIR}/{base}.json");
            let body =
                serde_json::to_vec_pretty(&CaseRecord::of(result, case, file_sha256.clone()))
                    .map_err(io::Error::other)?;
            std::fs::write(self.dir.join(&record), &body)?;
            let traces = [".csv", ".mf4", ".candump.log"]
                .iter()
                .map(|ext| format!("{TRACES_DIR}/{base}{ext}"))
                .filter(|t| self.dir.join(t).is_file())
                .collect();
            entries.push(CaseEntry {
                name: case.name.clone(),
                file: case.source.display().to_string(),
                file_sha256,
                verdict: verdict_name(result.verdict()).into(),
                record,
                traces,
            });
            let vehicle = case.vehicle.display().to_string();
            if !vehicles.iter().any(|v| v.path == vehicle) {
                vehicles.push(FileHash {
                    sha256: sha256_of(&case.vehicle),
                    path: vehicle,
                });
            }
        }
        let count = |v: Verdict| results.iter().filter(|r| r.verdict() == v).count();
        let run = RunRecord {
            format: FORMAT.into(),
            bench_version: env!("CARGO_PKG_VERSION").into(),
            tcm: meta.tcm.clone(),
            tcm_identity: meta.tcm_identity.clone(),
            host: host_name(),
            started_utc: self.started_utc.clone(),
            finished_utc: now_utc(),
            interrupted_by_signal: meta.interrupted_by_signal,
            vehicles,
            cases: entries,
            passed: count(Verdict::Pass),
            failed: count(Verdict::Fail),
            errors: count(Verdict::Error),
        };
        self.finish_with(&run)
    }

    /// Where a case record or trace goes, relative path `rel` of the store.
    pub fn path_of(&self, rel: &str) -> PathBuf {
        self.dir.join(rel)
    }

    /// Writes `run` as `run.json` (the records and traces it lists already in place) and puts
    /// the store in place.
    pub fn finish_with(mut self, run: &RunRecord) -> io::Result<()> {
        let body = serde_json::to_vec_pretty(run).map_err(io::Error::other)?;
        std::fs::write(self.dir.join(RUN_FILE), &body)?;
        // The records are plain writes into the hidden directory; one sync makes them all
        // durable before the rename makes them visible.
        sync_tree(&self.dir)?;
        self.commit()
    }

    /// Renames the staging directory to the target, an earlier store there moved aside
    /// first and removed after.
    fn commit(&mut self) -> io::Result<()> {
        let old = self.target.exists().then(|| {
            let mut o = self.dir.clone().into_os_string();
            o.push(".old");
            PathBuf::from(o)
        });
        if let Some(old) = &old {
            let _ = std::fs::remove_dir_all(old);
            std::fs::rename(&self.target, old)?;
        }
        if let Err(e) = std::fs::rename(&self.dir, &self.target) {
            if let Some(old) = &old {
                let _ = std::fs::rename(old, &self.target);
            }
            return Err(e);
        }
        self.committed = true;
        // The rename itself made durable (best effort, as for every atomic write).
        let parent = match self.target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let _ = std::fs::File::open(parent).and_then(|d| d.sync_all());
        if let Some(old) = old {
            std::fs::remove_dir_all(old)?;
        }
        Ok(())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }
}
