//! `shiftbench perf`: the performance figures the README quotes, measured on this machine.
//!
//! - closed-loop real-time factor of one maneuver on one core (plant, TCM, recorder and
//!   checks), best and median of several repetitions;
//! - the same maneuver's trace written as CSV, timed separately;
//! - wall time of a whole suite on `jobs` worker threads;
//! - with `--bus`, the bus figures of [`bus`]; [`replay`] and [`realtime`] the figures of
//!   `--replay`, `--diagnose` and `--realtime`; [`store`] what a results store adds to a
//!   suite and the time of a compare; [`tractor`] the tractor plant on the seed's drive.

pub mod bus;
pub mod realtime;
pub mod replay;
pub mod store;
pub mod tractor;

use std::path::PathBuf;
use std::time::{Duration, Instant};

use crate::case::model::Case;
use crate::checks::{self, Gearbox};
use crate::report::{write_csv, write_trace_csv};
use crate::run::case_run::simulate;
use crate::run::suite::{load_suite, run_suite, SuiteOptions};
use crate::run::tcm_spec::TcmSpec;

/// What to measure.
#[derive(Debug, Clone)]
pub struct BenchOptions {
    pub case: PathBuf,
    pub suite: PathBuf,
    pub repeat: usize,
    pub jobs: usize,
}

/// Measured figures.
#[derive(Debug, Clone)]
pub struct BenchReport {
    pub case_name: String,
    pub sim_s: f64,
    pub step_s: f64,
    pub closed_loop_best: Duration,
    pub closed_loop_median: Duration,
    pub trace_write: Duration,
    /// The same CSV formatted into memory, best of several (the formatting alone).
    pub trace_format: Duration,
    pub trace_bytes: u64,
    pub suite_cases: usize,
    pub suite_jobs: usize,
    pub suite_wall: Duration,
}

impl BenchReport {
    /// Human-readable table.
    pub fn render(&self) -> String {
        let rtf = |d: Duration| self.sim_s / d.as_secs_f64();
        let steps = self.sim_s / self.step_s;
        format!(
            "closed loop, one core: {} ({:.0} s at {:.0} ms step, plant + TCM + recorder + checks)\n\
             \x20 best   {:>8.1} ms   {:>7.0}x real time   {:.0} ns per plant step\n\
             \x20 median {:>8.1} ms   {:>7.0}x real time\n\
             trace CSV written separately: {:.1} ms for {:.1} MB (to disk, synced); formatting alone {:.1} ms ({:.0} MB/s)\n\
             suite: {} cases on {} threads in {:.2} s wall\n",
            self.case_name,
            self.sim_s,
            self.step_s * 1000.0,
            self.closed_loop_best.as_secs_f64() * 1000.0,
            rtf(self.closed_loop_best),
            self.closed_loop_best.as_secs_f64() * 1e9 / steps,
            self.closed_loop_median.as_secs_f64() * 1000.0,
            rtf(self.closed_loop_median),
            self.trace_write.as_secs_f64() * 1000.0,
            self.trace_bytes as f64 / 1e6,
            self.trace_format.as_secs_f64() * 1000.0,
            self.trace_bytes as f64 / 1e6 / self.trace_format.as_secs_f64(),
            self.suite_cases,
            self.suite_jobs,
            self.suite_wall.as_secs_f64(),
        )
    }
}

/// The maneuver a figure times: the first case of `path` and its vehicle.
pub fn load_maneuver(path: &std::path::Path) -> Result<(Case, plant::VehicleParams), String> {
    let (cases, vehicles) = load_suite(&[path.to_path_buf()]).map_err(|e| e.to_string())?;
    let case = cases
        .into_iter()
        .next()
        .ok_or("no case in the benchmark file")?;
    let vehicle = vehicles[&case.vehicle].clone();
    Ok((case, vehicle))
}

/// Runs the measurements.
pub fn run(opts: &BenchOptions) -> Result<BenchReport, String> {
    let (case, vehicle) = load_maneuver(&opts.case)?;
    let (case, vehicle) = (&case, &vehicle);
    let spec = TcmSpec::Reference(tcm::Variant::Reference);
    let gb = Gearbox {
        ratios: vehicle.gearbox.ratios,
        reverse_ratio: vehicle.gearbox.reverse_ratio,
    };
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..opts.repeat.max(1) {
        let t0 = Instant::now();
        let (trace, error) = simulate(case, vehicle, &spec);
        if let Some(e) = error {
            return Err(e);
        }
        let results = checks::evaluate(&case.checks, &trace, &gb);
        times.push(t0.elapsed());
        std::hint::black_box(&results);
        last = Some(trace);
    }
    times.sort();
    let trace = last.expect("at least one repetition");
    let dir = std::env::temp_dir().join(format!("shiftbench-bench-{}", std::process::id()));
    let path = dir.join("trace.csv");
    let t0 = Instant::now();
    write_trace_csv(&trace, &path).map_err(|e| format!("writing the trace: {e}"))?;
    let trace_write = t0.elapsed();
    let mut formats = Vec::new();
    for _ in 0..3 {
        let mut sink = std::io::sink();
        let t0 = Instant::now();
        write_csv(&trace, &mut sink).map_err(|e| format!("formatting the trace: {e}"))?;
        formats.push(t0.elapsed());
    }
    let trace_format = formats.into_iter().min().expect("three runs");
    let trace_bytes = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
    let _ = std::fs::remove_dir_all(&dir);

    let (suite, suite_vehicles) =
        load_suite(std::slice::from_ref(&opts.suite)).map_err(|e| e.to_string())?;
    let suite_opts = SuiteOptions {
        tcm: spec,
        tcm_name: "reference".into(),
        jobs: opts.jobs,
        trace_dirs: Vec::new(),
        trace_format: Default::default(),
        case_timeout: None,
        retries: 0,
        progress: false,
        interrupt: Default::default(),
    };
    let t0 = Instant::now();
    let results = run_suite(&suite, &suite_vehicles, &suite_opts);
    let suite_wall = t0.elapsed();
    std::hint::black_box(&results);
    Ok(BenchReport {
        case_name: case.name.clone(),
        sim_s: case.duration_s,
        step_s: trace.step_s,
        closed_loop_best: times[0],
        closed_loop_median: times[times.len() / 2],
        trace_write,
        trace_format,
        trace_bytes,
        suite_cases: suite.len(),
        suite_jobs: opts.jobs,
        suite_wall,
    })
}
