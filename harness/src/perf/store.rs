//! The results-store and compare figures: what `--results` (records only, no traces) adds to
//! a suite's wall time, paired run by run, and the time to load and compare two stores of
//! many cases (the bundled suite's records repeated under new names).

use std::path::Path;
use std::time::{Duration, Instant};

use crate::compare::{compare, Tolerances};
use crate::report::write_atomic;
use crate::run::suite::{load_suite, run_suite, SuiteOptions, TraceFormat};
use crate::run::tcm_spec::TcmSpec;
use crate::store::staging::RunMeta;
use crate::store::{load_store, CaseEntry, Staging, Store, CASES_DIR, RUN_FILE};

/// Measured figures.
#[derive(Debug, Clone)]
pub struct StoreFigures {
    pub suite_cases: usize,
    pub jobs: usize,
    pub plain_median: Duration,
    pub with_store_median: Duration,
    /// Median of the per-pair ratios (store / plain).
    pub overhead_ratio: f64,
    pub compare_cases: usize,
    pub compare: Duration,
    pub findings: usize,
}

impl StoreFigures {
    pub fn render(&self) -> String {
        format!(
            "suite: {} cases on {} threads: {:.3} s plain, {:.3} s with a results store (records, no traces): \
             {:.3}x, paired median\n\
             compare of two stores of {} cases each (load both, compare, {} findings): {:.3} s\n",
            self.suite_cases,
            self.jobs,
            self.plain_median.as_secs_f64(),
            self.with_store_median.as_secs_f64(),
            self.overhead_ratio,
            self.compare_cases,
            self.findings,
            self.compare.as_secs_f64()
        )
    }
}

fn median<T: Copy + PartialOrd>(mut v: Vec<T>) -> T {
    v.sort_by(|a, b| a.partial_cmp(b).expect("no NaN"));
    v[v.len() / 2]
}

/// Runs the figures: `repeat` pairs of suite runs, then a compare of `compare_cases`.
pub fn run(
    suite: &Path,
    jobs: usize,
    repeat: usize,
    compare_cases: usize,
) -> Result<StoreFigures, String> {
    let (cases, vehicles) = load_suite(&[suite.to_path_buf()]).map_err(|e| e.to_string())?;
    let scratch =
        std::env::temp_dir().join(format!("shiftbench-perf-store-{}", std::process::id()));
    let store_dir = scratch.join("store");
    let opts = |dirs: Vec<std::path::PathBuf>| SuiteOptions {
        tcm: TcmSpec::Reference(tcm::Variant::Reference),
        tcm_name: "reference".into(),
        jobs,
        trace_dirs: dirs,
        trace_format: TraceFormat::None,
        progress: false,
        interrupt: Default::default(),
        case_timeout: None,
        retries: 0,
    };
    let meta = RunMeta {
        tcm: "reference".into(),
        tcm_identity: None,
        interrupted_by_signal: None,
    };
    let (mut plain, mut stored, mut ratios) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..repeat.max(1) {
        let t = Instant::now();
        run_suite(&cases, &vehicles, &opts(Vec::new()));
        let p = t.elapsed();
        let t = Instant::now();
        let staging = Staging::create(&store_dir).map_err(|e| e.to_string())?;
        let results = run_suite(&cases, &vehicles, &opts(vec![staging.traces_dir()]));
        staging
            .finish(&cases, &results, &meta)
            .map_err(|e| e.to_string())?;
        let s = t.elapsed();
        plain.push(p);
        stored.push(s);
        ratios.push(s.as_secs_f64() / p.as_secs_f64());
    }
    let base = load_store(&store_dir).map_err(|e| e.to_string())?;
    let (a, b) = (scratch.join("a"), scratch.join("b"));
    write_repeated(&base, &a, compare_cases)?;
    write_repeated(&base, &b, compare_cases)?;
    let t = Instant::now();
    let (sa, sb) = (
        load_store(&a).map_err(|e| e.to_string())?,
        load_store(&b).map_err(|e| e.to_string())?,
    );
    let c = compare(&sa, &sb, &Tolerances::default());
    let compare_time = t.elapsed();
    let _ = std::fs::remove_dir_all(&scratch);
    Ok(StoreFigures {
        suite_cases: cases.len(),
        jobs,
        plain_median: median(plain),
        with_store_median: median(stored),
        overhead_ratio: median(ratios),
        compare_cases: sa.cases.len(),
        compare: compare_time,
        findings: c.findings.len(),
    })
}

/// A store of `n` cases at `dir`: `base`'s records over and over, each copy renamed.
fn write_repeated(base: &Store, dir: &Path, n: usize) -> Result<(), String> {
    let mut run = base.run.clone();
    run.cases.clear();
    for k in 0..n {
        let mut record = base.cases[k % base.cases.len()].clone();
        record.name = format!("{}-{k:05}", record.name);
        let file = format!("{CASES_DIR}/{}.json", record.name);
        let body = serde_json::to_vec(&record).map_err(|e| e.to_string())?;
        write_atomic(&dir.join(&file), &body).map_err(|e| e.to_string())?;
        run.cases.push(CaseEntry {
            name: record.name.clone(),
            file: record.file.clone(),
            file_sha256: record.file_sha256.clone(),
            verdict: record.verdict.clone(),
            record: file,
            traces: Vec::new(),
        });
    }
    let body = serde_json::to_vec_pretty(&run).map_err(|e| e.to_string())?;
    write_atomic(&dir.join(RUN_FILE), &body).map_err(|e| e.to_string())
}
