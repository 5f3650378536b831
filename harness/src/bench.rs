//! `shiftbench bench`: the performance figures the README quotes, measured on this machine.
//!
//! - closed-loop real-time factor of one maneuver on one core (plant, TCM, recorder and
//!   checks), best and median of several repetitions;
//! - the same maneuver's trace written as CSV, timed separately;
//! - wall time of a whole suite on `jobs` worker threads;
//! - with a signal map, the bus figures of `bench_bus`.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use crate::case::load_paths;
use crate::checks::{self, Gearbox};
use crate::report::write_trace_csv;
use crate::runner::simulate;
use crate::suite::{load_vehicles, run_suite, SuiteOptions};
use crate::tcm_link::TcmSpec;

/// What to measure.
#[derive(Debug, Clone)]
pub struct BenchOptions {
    pub case: PathBuf,
    pub suite: PathBuf,
    pub repeat: usize,
    pub jobs: usize,
    /// Measure the lockstep bus figures too, with this signal map.
    pub bus_signal_map: Option<PathBuf>,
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
    pub trace_bytes: u64,
    pub suite_cases: usize,
    pub suite_jobs: usize,
    pub suite_wall: Duration,
    pub bus: Option<crate::bench_bus::BusBenchReport>,
}

impl BenchReport {
    /// Human-readable table.
    pub fn render(&self) -> String {
        let rtf = |d: Duration| self.sim_s / d.as_secs_f64();
        let steps = self.sim_s / self.step_s;
        let mut text = format!(
            "closed loop, one core: {} ({:.0} s at {:.0} ms step, plant + TCM + recorder + checks)\n\
             \x20 best   {:>8.1} ms   {:>7.0}x real time   {:.0} ns per plant step\n\
             \x20 median {:>8.1} ms   {:>7.0}x real time\n\
             trace CSV written separately: {:.1} ms for {:.1} MB\n\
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
            self.suite_cases,
            self.suite_jobs,
            self.suite_wall.as_secs_f64(),
        );
        if let Some(bus) = &self.bus {
            text.push_str(&bus.render());
        }
        text
    }
}

/// Runs the measurements.
pub fn run(opts: &BenchOptions) -> Result<BenchReport, String> {
    let fmt_errors = |e: Vec<crate::case::CaseError>| {
        e.iter()
            .map(|x| x.to_string())
            .collect::<Vec<_>>()
            .join("\n")
    };
    let cases = load_paths(std::slice::from_ref(&opts.case)).map_err(fmt_errors)?;
    let case = cases.first().ok_or("no case in the benchmark file")?;
    let vehicles = load_vehicles(&cases).map_err(|e| e.join("\n"))?;
    let vehicle = &vehicles[&case.vehicle];
    let spec = TcmSpec::parse("reference")?;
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
    let trace_bytes = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
    let _ = std::fs::remove_dir_all(&dir);

    let suite = load_paths(std::slice::from_ref(&opts.suite)).map_err(fmt_errors)?;
    let suite_vehicles = load_vehicles(&suite).map_err(|e| e.join("\n"))?;
    let suite_opts = SuiteOptions {
        tcm: spec,
        tcm_name: "reference".into(),
        jobs: opts.jobs,
        trace_dir: None,
        progress: false,
    };
    let t0 = Instant::now();
    let results = run_suite(&suite, &suite_vehicles, &suite_opts);
    let suite_wall = t0.elapsed();
    std::hint::black_box(&results);
    let bus = match &opts.bus_signal_map {
        Some(map) => Some(crate::bench_bus::run(
            case,
            vehicle,
            map,
            opts.repeat.clamp(1, 3),
        )?),
        None => None,
    };
    Ok(BenchReport {
        case_name: case.name.clone(),
        sim_s: case.duration_s,
        step_s: trace.step_s,
        closed_loop_best: times[0],
        closed_loop_median: times[times.len() / 2],
        trace_write,
        trace_bytes,
        suite_cases: suite.len(),
        suite_jobs: opts.jobs,
        suite_wall,
        bus,
    })
}
