//! Joining the results stores of a CI job matrix (`shiftbench merge results`): the parts'
//! case records and traces copied into one new store, `run.json` listing every case in the
//! order of the parts, totals summed, the earliest start and the latest end. The parts must
//! come from the same TCM; a case in two parts is an error naming both.

use std::path::{Path, PathBuf};

use super::read::load_store;
use super::record::RunRecord;
use super::staging::Staging;

/// Merges the stores at `parts` into a new store at `out`.
pub fn merge_stores(parts: &[PathBuf], out: &Path) -> Result<RunRecord, String> {
    let stores = parts
        .iter()
        .map(|p| load_store(p).map_err(|e| e.to_string()))
        .collect::<Result<Vec<_>, _>>()?;
    let first = stores.first().ok_or("no results store to merge")?;
    if let Some(other) = stores.iter().find(|s| s.run.tcm != first.run.tcm) {
        return Err(format!(
            "{} ran `{}` and {} ran `{}`: a merged store holds one TCM's run",
            first.dir.display(),
            first.run.tcm,
            other.dir.display(),
            other.run.tcm
        ));
    }
    let staging = Staging::create(out)
        .map_err(|e| format!("cannot keep results in {}: {e}", out.display()))?;
    let mut run = first.run.clone();
    run.cases.clear();
    run.vehicles.clear();
    (run.passed, run.failed, run.errors) = (0, 0, 0);
    let mut seen: Vec<(String, PathBuf)> = Vec::new();
    for store in &stores {
        let r = &store.run;
        for c in &r.cases {
            if let Some((_, earlier)) = seen.iter().find(|(n, _)| *n == c.name) {
                return Err(format!(
                    "case `{}` is in {} and in {}: the parts of a partition hold each case once",
                    c.name,
                    earlier.display(),
                    store.dir.display()
                ));
            }
            seen.push((c.name.clone(), store.dir.clone()));
            for rel in std::iter::once(&c.record).chain(&c.traces) {
                let to = staging.path_of(rel);
                if let Some(dir) = to.parent() {
                    std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
                }
                std::fs::copy(store.dir.join(rel), &to)
                    .map_err(|e| format!("{}: {e}", store.dir.join(rel).display()))?;
            }
            run.cases.push(c.clone());
        }
        for v in &r.vehicles {
            if !run.vehicles.contains(v) {
                run.vehicles.push(v.clone());
            }
        }
        run.passed += r.passed;
        run.failed += r.failed;
        run.errors += r.errors;
        run.started_utc = run.started_utc.clone().min(r.started_utc.clone());
        run.finished_utc = run.finished_utc.clone().max(r.finished_utc.clone());
        run.interrupted_by_signal = run.interrupted_by_signal.or(r.interrupted_by_signal);
        if run.host != r.host && !run.host.split(", ").any(|h| h == r.host) {
            run.host = format!("{}, {}", run.host, r.host);
        }
    }
    staging
        .finish_with(&run)
        .map_err(|e| format!("cannot write the results store {}: {e}", out.display()))?;
    Ok(run)
}
