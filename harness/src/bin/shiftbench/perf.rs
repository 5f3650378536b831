//! `shiftbench perf`: the performance figures, measured on this machine (a benchmark, not a
//! test: the README quotes its figures). `shiftbench bench` is its old name, kept for one
//! release.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use harness::perf::{self, load_maneuver, BenchOptions};

use crate::common::{default_jobs, fail, signal_map, INVALID_INPUT};

/// Measure performance: by default the closed-loop real-time factor of one maneuver on one
/// core, its trace written as CSV, and the wall time of a suite; the subcommands measure
/// one figure each.
#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct Args {
    #[command(subcommand)]
    figure: Option<Figure>,
    #[command(flatten)]
    closed_loop: ClosedLoopArgs,
}

#[derive(clap::Args)]
struct ClosedLoopArgs {
    /// The maneuver timed on one core.
    #[arg(long, default_value = DEFAULT_CASE)]
    case: PathBuf,
    /// The suite timed on `--jobs` threads.
    #[arg(long, default_value = "cases")]
    suite: PathBuf,
    /// Repetitions of the maneuver (best and median are reported).
    #[arg(long, default_value_t = 10)]
    repeat: usize,
    /// Worker threads for the suite (default: number of cores).
    #[arg(short = 'j', long)]
    jobs: Option<usize>,
}

const DEFAULT_CASE: &str = "cases/seed/upshift-1-6-light.toml";
const DEFAULT_VEHICLE: &str = "cases/vehicles/seed-6at.toml";

#[derive(clap::Subcommand)]
enum Figure {
    /// Lockstep over the userspace bus (the reference TCM behind it, in this process over
    /// loopback TCP) and the bus's throughput to three listeners.
    Bus {
        #[arg(long, default_value = DEFAULT_CASE)]
        case: PathBuf,
        /// Repetitions of the lockstep run.
        #[arg(long, default_value_t = 3)]
        repeat: usize,
        /// Signal map (default: the bench's own, built in).
        #[arg(long)]
        signal_map: Option<PathBuf>,
    },
    /// Play-back of a recording through the model, best and median.
    Replay {
        /// The recording (CSV).
        data: PathBuf,
        #[arg(long, default_value = DEFAULT_VEHICLE)]
        vehicle: PathBuf,
        #[arg(long, default_value_t = 10)]
        repeat: usize,
    },
    /// One full diagnosis of a recording.
    Diagnose {
        /// The recording (CSV).
        data: PathBuf,
        #[arg(long, default_value = DEFAULT_VEHICLE)]
        vehicle: PathBuf,
    },
    /// What a results store (records, no traces) adds to the suite's wall time, paired run
    /// by run, and the time to load and compare two stores of `--compare-cases` cases.
    Store {
        #[arg(long, default_value = "cases")]
        suite: PathBuf,
        /// Pairs of suite runs (plain, with a store).
        #[arg(long, default_value_t = 5)]
        repeat: usize,
        #[arg(long, default_value_t = 1000)]
        compare_cases: usize,
        /// Worker threads for the suite (default: number of cores).
        #[arg(short = 'j', long)]
        jobs: Option<usize>,
    },
    /// The tractor plant on the seed's 45 s drive at 1 ms under scripted currents, and a
    /// tractor case closed-loop with the reference tractor TCU; best and median of each.
    Tractor {
        /// The tractor's powertrain description.
        #[arg(long, default_value = "cases/vehicles/dct-tractor-powertrain.toml")]
        powertrain: PathBuf,
        /// The tractor case run closed-loop.
        #[arg(long, default_value = "cases/tractor/seed-drive-1-8-1.toml")]
        case: PathBuf,
        #[arg(long, default_value_t = 10)]
        repeat: usize,
    },
    /// The real-time loop: the maneuver stretched to `--seconds`, the plant paced at its
    /// step by the wall clock, the reference TCM free-running behind the bus; jitter and
    /// overruns. A tractor case (`--case cases/tractor/...`) runs against the reference
    /// tractor TCU the same way.
    Realtime {
        #[arg(long, default_value = DEFAULT_CASE)]
        case: PathBuf,
        /// Wall-clock length of the run, s.
        #[arg(long, default_value_t = 60.0)]
        seconds: f64,
        /// Signal map (default: the bench's own, built in).
        #[arg(long)]
        signal_map: Option<PathBuf>,
    },
}

pub fn main(a: Args) -> ExitCode {
    match a.figure {
        None => closed_loop(&a.closed_loop),
        Some(Figure::Bus {
            case,
            repeat,
            signal_map,
        }) => bus(&case, repeat, signal_map.as_deref()),
        Some(Figure::Replay {
            data,
            vehicle,
            repeat,
        }) => replay(&data, &vehicle, repeat),
        Some(Figure::Diagnose { data, vehicle }) => diagnose(&data, &vehicle),
        Some(Figure::Store {
            suite,
            repeat,
            compare_cases,
            jobs,
        }) => {
            let jobs = jobs.unwrap_or_else(default_jobs);
            match perf::store::run(&suite, jobs, repeat, compare_cases) {
                Ok(r) => {
                    print!("{}", r.render());
                    ExitCode::SUCCESS
                }
                Err(e) => fail(INVALID_INPUT, e),
            }
        }
        Some(Figure::Realtime {
            case,
            seconds,
            signal_map,
        }) => realtime(&case, seconds, signal_map.as_deref()),
        Some(Figure::Tractor {
            powertrain,
            case,
            repeat,
        }) => {
            let figures = perf::tractor::run(&powertrain, repeat).and_then(|plant| {
                perf::tractor::run_case(&case, repeat).map(|closed| (plant, closed))
            });
            match figures {
                Ok((plant, closed)) => {
                    print!("{}{}", plant.render(), closed.render());
                    ExitCode::SUCCESS
                }
                Err(e) => fail(INVALID_INPUT, e),
            }
        }
    }
}

fn closed_loop(a: &ClosedLoopArgs) -> ExitCode {
    match perf::run(&BenchOptions {
        case: a.case.clone(),
        suite: a.suite.clone(),
        repeat: a.repeat,
        jobs: a.jobs.unwrap_or_else(default_jobs),
    }) {
        Ok(report) => {
            print!("{}", report.render());
            ExitCode::SUCCESS
        }
        Err(e) => fail(INVALID_INPUT, e),
    }
}

fn bus(case: &Path, repeat: usize, map: Option<&Path>) -> ExitCode {
    let map = match signal_map(map) {
        Ok(m) => m,
        Err(code) => return code,
    };
    let figure = load_maneuver(case)
        .and_then(|(case, vehicle)| perf::bus::run(&case, &vehicle, map, repeat.max(1)));
    match figure {
        Ok(r) => {
            print!("{}", r.render());
            ExitCode::SUCCESS
        }
        Err(e) => fail(INVALID_INPUT, e),
    }
}

fn replay(data: &Path, vehicle: &Path, repeat: usize) -> ExitCode {
    match perf::replay::run(data, vehicle, repeat) {
        Ok(r) => {
            print!("{}", r.render());
            ExitCode::SUCCESS
        }
        Err(e) => fail(INVALID_INPUT, e),
    }
}

fn diagnose(data: &Path, vehicle: &Path) -> ExitCode {
    match perf::replay::run_diagnose(data, vehicle) {
        Ok((seconds, wall, verdict)) => {
            println!(
                "diagnose of a {seconds:.0} s recording, every candidate, four folds: {:.2} s wall (verdict {verdict})",
                wall.as_secs_f64()
            );
            ExitCode::SUCCESS
        }
        Err(e) => fail(INVALID_INPUT, e),
    }
}

fn realtime(case: &Path, seconds: f64, map: Option<&Path>) -> ExitCode {
    if !(seconds > 0.0 && seconds.is_finite()) {
        return fail(
            INVALID_INPUT,
            format!("--seconds: expected a positive number of seconds, got {seconds}"),
        );
    }
    if harness::tractor::case_load::is_tractor_file(case) {
        return match perf::realtime::run_tractor(case, seconds) {
            Ok((name, stats, passed)) => {
                let verdict = match passed {
                    Some(true) => ", its checks passed",
                    Some(false) => ", its checks FAILED",
                    None => "",
                };
                println!(
                    "real time over the userspace bus, {seconds:.0} s of {name} (tractor TCU \
                     free-running at 10 ms{verdict})"
                );
                println!("  {}", stats.describe());
                ExitCode::SUCCESS
            }
            Err(e) => fail(INVALID_INPUT, e),
        };
    }
    let map = match signal_map(map) {
        Ok(m) => m,
        Err(code) => return code,
    };
    let (case, vehicle) = match load_maneuver(case) {
        Ok(x) => x,
        Err(e) => return fail(INVALID_INPUT, e),
    };
    match perf::realtime::run(&case, &vehicle, map, seconds) {
        Ok(stats) => {
            println!(
                "real time over the userspace bus, {seconds:.0} s of {} (TCM free-running at 10 ms)",
                case.name
            );
            println!("  {}", stats.describe());
            ExitCode::SUCCESS
        }
        Err(e) => fail(INVALID_INPUT, e),
    }
}

/// `shiftbench bench`'s flags, as they were before `perf` took its place.
#[derive(clap::Args)]
pub struct LegacyArgs {
    #[arg(long, default_value = DEFAULT_CASE)]
    case: PathBuf,
    #[arg(long, default_value = "cases")]
    suite: PathBuf,
    #[arg(long, default_value_t = 10)]
    repeat: usize,
    #[arg(short = 'j', long)]
    jobs: Option<usize>,
    #[arg(long)]
    bus: bool,
    #[arg(long)]
    signal_map: Option<PathBuf>,
    #[arg(long)]
    realtime: bool,
    #[arg(long, default_value_t = 60.0)]
    seconds: f64,
    #[arg(long)]
    replay: Option<PathBuf>,
    #[arg(long, default_value = DEFAULT_VEHICLE)]
    vehicle: PathBuf,
    #[arg(long)]
    diagnose: Option<PathBuf>,
}

/// `shiftbench bench ...`: a note, then the `perf` figure its flags chose.
pub fn legacy_main(a: LegacyArgs) -> ExitCode {
    eprintln!(
        "note: `shiftbench bench` is now `shiftbench perf` (`perf bus`, `perf replay DATA`, \
         `perf diagnose DATA`, `perf realtime`); the old name goes in the next release"
    );
    if let Some(data) = &a.diagnose {
        return diagnose(data, &a.vehicle);
    }
    if let Some(data) = &a.replay {
        return replay(data, &a.vehicle, a.repeat);
    }
    if a.realtime {
        return realtime(&a.case, a.seconds, a.signal_map.as_deref());
    }
    let code = closed_loop(&ClosedLoopArgs {
        case: a.case.clone(),
        suite: a.suite,
        repeat: a.repeat,
        jobs: a.jobs,
    });
    if a.bus && code == ExitCode::SUCCESS {
        return bus(&a.case, a.repeat.clamp(1, 3), a.signal_map.as_deref());
    }
    code
}
