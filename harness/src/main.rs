//! The `shiftbench` command line: run cases closed-loop against a TCM, or check them.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use harness::case;
use harness::report::{check_listing, summary_table, write_junit};
use harness::result::Verdict;
use harness::suite::{load_vehicles, run_suite, SuiteOptions};
use harness::tcm_link::TcmSpec;

/// Closed-loop HIL-style test bench for transmission control modules.
#[derive(Parser)]
#[command(name = "shiftbench", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run cases closed-loop against a TCM; exit 0 all pass, 1 a check failed, 2 bad input.
    Run {
        /// Case files or directories (searched recursively; `vehicles/` is skipped).
        #[arg(required = true)]
        paths: Vec<PathBuf>,
        /// TCM under test: `reference`, or a faulty variant `reference:late-release`,
        /// `reference:early-release`, `reference:short-prefill`, `reference:no-diagnostics`,
        /// `reference:no-debounce`; or a TCM on a bus,
        /// `bus:socketcand://HOST:PORT/BUS` or `bus:socketcan:IFACE`.
        #[arg(long, default_value = "reference")]
        tcm: String,
        /// Write a JUnit XML report here (written to a temporary file, then renamed).
        #[arg(long)]
        junit: Option<PathBuf>,
        /// Write one CSV trace per case into this directory (DIR/<case name>.csv).
        #[arg(long)]
        trace_dir: Option<PathBuf>,
        /// Cases run in parallel (default: number of cores).
        #[arg(short = 'j', long)]
        jobs: Option<usize>,
        /// List every check with its measured value and limit, not only the failures.
        #[arg(short, long)]
        verbose: bool,
        /// Signal map used with `--tcm bus:...` (which bench signal is which DBC signal).
        #[arg(long, default_value = "cases/can/bench-signals.toml")]
        signal_map: PathBuf,
        /// Real time (needs `--tcm bus:...` and a free-running TCM): the plant keeps the wall
        /// clock, the TCM runs on its own; each case reports its loop jitter and overruns.
        #[arg(long)]
        realtime: bool,
        /// With `--realtime`: overruns a case may have and still be a valid bench run.
        #[arg(long, default_value_t = 0)]
        max_overruns: usize,
    },
    /// Run the reference TCM as its own process behind a bus, seeing only frames (lockstep:
    /// one task per SYNC frame, unless `--free-running`).
    Tcm {
        /// The bus: `socketcand://HOST:PORT/BUS` (e.g. the one `shiftbench bus` serves) or
        /// `socketcan:IFACE` (kernel CAN).
        #[arg(long)]
        bus: String,
        /// Faulty variant: `late-release`, `early-release`, `short-prefill` (default: none).
        #[arg(long, default_value = "")]
        variant: String,
        /// Signal map (which DBC signal carries which TCM input and output).
        #[arg(long, default_value = "cases/can/bench-signals.toml")]
        signal_map: PathBuf,
        /// Run a task every 10 ms on the process's own clock with the latest inputs, as a
        /// module in a car does (for `run --realtime`), instead of one task per SYNC frame.
        #[arg(long)]
        free_running: bool,
    },
    /// Measure performance: closed-loop real-time factor on one core, trace writing, and the
    /// wall time of a suite.
    Bench {
        /// The maneuver timed on one core.
        #[arg(long, default_value = "cases/seed/upshift-1-6-light.toml")]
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
        /// Also measure lockstep over the userspace bus (reference TCM behind it) and the
        /// bus's throughput with four clients.
        #[arg(long)]
        bus: bool,
        /// Signal map for `--bus` and `--realtime`.
        #[arg(long, default_value = "cases/can/bench-signals.toml")]
        signal_map: PathBuf,
        /// Measure only the real-time loop instead: `--case` stretched to `--seconds` with the
        /// plant paced at its step by the wall clock, the TCM free-running behind the bus;
        /// reports the loop's jitter and overruns.
        #[arg(long)]
        realtime: bool,
        /// Wall-clock length of the `--realtime` run, s.
        #[arg(long, default_value_t = 60.0)]
        seconds: f64,
        /// Measure only the replay of this recording instead (with `--vehicle`).
        #[arg(long)]
        replay: Option<PathBuf>,
        /// Vehicle file for `--replay` and `--diagnose`.
        #[arg(long, default_value = "cases/vehicles/seed-6at.toml")]
        vehicle: PathBuf,
        /// Measure only one `diagnose` of this recording instead (with `--vehicle`).
        #[arg(long)]
        diagnose: Option<PathBuf>,
    },
    /// Run the userspace CAN bus: a socketcand rawmode server that fans every frame out to
    /// every other client (for machines without kernel CAN).
    Bus {
        /// Address to listen on (loopback unless told otherwise).
        #[arg(long, default_value = "127.0.0.1:29536")]
        listen: std::net::SocketAddr,
    },
    /// Play a recording back through the model (engine as speed or torque source, the recorded
    /// gear executed by the reference TCM or the recorded currents) and show what the model
    /// gets wrong: per signal and regime RMSE, fit and worst windows; exit 0, or 2 on bad input.
    Replay {
        #[command(flatten)]
        args: MeasuredArgs,
    },
    /// Estimate vehicle-file parameters from a recording (Levenberg-Marquardt with bounds,
    /// multiple shooting over 8 s windows, every fourth window held out): before and after
    /// values, 95 % intervals, correlations, iterations, and the error before and after on
    /// fitted and held-out windows; exit 0, 1 if the fit fails, 2 on bad input.
    Fit {
        #[command(flatten)]
        args: MeasuredArgs,
        /// Parameters: dotted vehicle-file keys, optionally with bounds
        /// (`body.mass_kg=2000:4000`; default 0.2x to 5x the file's value).
        #[arg(long, required = true, num_args = 1..)]
        param: Vec<String>,
    },
    /// Find what the model gets wrong on a recording and why: the replay report, every
    /// candidate cause fitted and ranked by blocked cross-validation, the verdict (cause,
    /// ambiguous or no deficiency), the vehicle-file change and its held-out gain; exit 0, 1
    /// if the analysis fails, 2 on bad input.
    Diagnose {
        #[command(flatten)]
        args: MeasuredArgs,
    },
    /// Validate cases and their vehicle files without running them; exit 0 valid, 2 invalid.
    Check {
        /// Case files or directories.
        #[arg(required = true)]
        paths: Vec<PathBuf>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Bus { listen } => {
            // One thread: a frame's hop from reader to writers stays on it (no cross-thread
            // wake-ups), which is what lockstep latency is made of.
            let runtime = match tokio::runtime::Builder::new_current_thread()
                .enable_all()
                .build()
            {
                Ok(r) => r,
                Err(e) => {
                    eprintln!("error: cannot start the runtime: {e}");
                    return ExitCode::from(2);
                }
            };
            let served = runtime.block_on(async {
                let listener = tokio::net::TcpListener::bind(listen).await?;
                // The bound address (with the real port when 0 was asked for), for scripts.
                eprintln!(
                    "shiftbench bus: socketcand rawmode on {}",
                    listener.local_addr()?
                );
                harness::can::bus_server::serve(listener, Default::default()).await
            });
            match served {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) => {
                    eprintln!("error: bus on {listen}: {e}");
                    ExitCode::from(2)
                }
            }
        }
        Command::Bench {
            case,
            suite,
            repeat,
            jobs,
            bus,
            signal_map,
            realtime,
            seconds,
            replay,
            vehicle,
            diagnose,
        } => {
            if let Some(data) = diagnose {
                return match harness::bench_replay::run_diagnose(&data, &vehicle) {
                    Ok((seconds, wall, verdict)) => {
                        println!(
                            "diagnose of a {seconds:.0} s recording, every candidate, four folds: {:.2} s wall (verdict {verdict})",
                            wall.as_secs_f64()
                        );
                        ExitCode::SUCCESS
                    }
                    Err(e) => {
                        eprintln!("error: {e}");
                        ExitCode::from(2)
                    }
                };
            }
            if let Some(data) = replay {
                return match harness::bench_replay::run(&data, &vehicle, repeat) {
                    Ok(r) => {
                        print!("{}", r.render());
                        ExitCode::SUCCESS
                    }
                    Err(e) => {
                        eprintln!("error: {e}");
                        ExitCode::from(2)
                    }
                };
            }
            if realtime {
                return bench_realtime(&case, &signal_map, seconds);
            }
            let jobs = jobs.unwrap_or_else(default_jobs);
            match harness::bench::run(&harness::bench::BenchOptions {
                case,
                suite,
                repeat,
                jobs,
                bus_signal_map: bus.then_some(signal_map),
            }) {
                Ok(report) => {
                    print!("{}", report.render());
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::from(2)
                }
            }
        }
        Command::Replay { args } => replay_command(&args),
        Command::Fit { args, param } => fit_command(&args, &param),
        Command::Diagnose { args } => diagnose_command(&args),
        Command::Check { paths } => match load(&paths) {
            Ok((cases, _)) => {
                println!("{} cases valid", cases.len());
                ExitCode::SUCCESS
            }
            Err(code) => code,
        },
        Command::Tcm {
            bus,
            variant,
            signal_map,
            free_running,
        } => {
            let fail = |e: String| {
                eprintln!("error: {e}");
                ExitCode::from(2)
            };
            let address = match harness::can::transport::BusAddress::parse(&bus) {
                Ok(u) => u,
                Err(e) => return fail(format!("--bus: {e}")),
            };
            let Some(variant) = tcm::Variant::parse(&variant) else {
                return fail(format!(
                    "--variant: unknown `{variant}`; expected one of: {}",
                    tcm::Variant::NAMES.join(", ")
                ));
            };
            let map = match harness::can::signal_map::SignalMap::load(&signal_map) {
                Ok(m) => m,
                Err(errors) => return fail(errors.join("\nerror: ")),
            };
            let runtime = match tokio::runtime::Builder::new_current_thread()
                .enable_all()
                .build()
            {
                Ok(r) => r,
                Err(e) => return fail(format!("cannot start the runtime: {e}")),
            };
            let clocking = if free_running {
                harness::tcm_process::Clocking::FreeRunning {
                    period: std::time::Duration::from_millis(10),
                }
            } else {
                harness::tcm_process::Clocking::Lockstep
            };
            match runtime.block_on(harness::tcm_process::serve_clocked(
                &address,
                &map,
                variant,
                tcm::Calibration::default(),
                clocking,
            )) {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) => {
                    eprintln!("shiftbench tcm: {e}");
                    ExitCode::from(1)
                }
            }
        }
        Command::Run {
            paths,
            tcm,
            junit,
            trace_dir,
            jobs,
            verbose,
            signal_map,
            realtime,
            max_overruns,
        } => {
            let spec = match TcmSpec::parse_with_map(&tcm, &signal_map) {
                Ok(s) => s,
                Err(e) => {
                    eprintln!("error: --tcm: {e}");
                    return ExitCode::from(2);
                }
            };
            let spec = if realtime {
                match spec.real_time(max_overruns) {
                    Some(s) => s,
                    None => {
                        eprintln!(
                            "error: --realtime needs --tcm bus:URL (a TCM with a clock of its \
                             own, e.g. `shiftbench tcm --free-running`); `{tcm}` runs in process"
                        );
                        return ExitCode::from(2);
                    }
                }
            } else {
                spec
            };
            let (cases, vehicles) = match load(&paths) {
                Ok(x) => x,
                Err(code) => return code,
            };
            let jobs = jobs.unwrap_or_else(default_jobs);
            let opts = SuiteOptions {
                tcm: spec,
                tcm_name: tcm,
                jobs,
                trace_dir,
                progress: std::io::stderr().is_terminal(),
            };
            let results = run_suite(&cases, &vehicles, &opts);
            if verbose {
                print!("{}", check_listing(&results));
            }
            print!("{}", summary_table(&results));
            if let Some(path) = junit {
                if let Err(e) = write_junit(&results, &path) {
                    eprintln!("error: cannot write JUnit report {}: {e}", path.display());
                    return ExitCode::from(2);
                }
            }
            if results.iter().all(|r| r.verdict() == Verdict::Pass) {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(1)
            }
        }
    }
}

type Loaded = (
    Vec<case::model::Case>,
    std::collections::BTreeMap<PathBuf, plant::VehicleParams>,
);

/// Loads and validates cases and vehicles; prints every error and returns exit code 2.
fn load(paths: &[PathBuf]) -> Result<Loaded, ExitCode> {
    let cases = case::load_paths(paths).map_err(|errors| {
        for e in &errors {
            eprintln!("error: {e}");
        }
        eprintln!("{} error(s); nothing was run", errors.len());
        ExitCode::from(2)
    })?;
    if cases.is_empty() {
        eprintln!(
            "error: no cases found in {}",
            paths
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
        return Err(ExitCode::from(2));
    }
    let vehicles = load_vehicles(&cases).map_err(|errors| {
        for e in &errors {
            eprintln!("error: {e}");
        }
        ExitCode::from(2)
    })?;
    Ok((cases, vehicles))
}

/// The arguments `replay` and `fit` share.
#[derive(clap::Args)]
struct MeasuredArgs {
    /// Vehicle file of the model.
    #[arg(long)]
    vehicle: PathBuf,
    /// The recording: CSV with the documented columns, or MDF4 (`.mf4`) with `--map`.
    #[arg(long)]
    data: PathBuf,
    /// Channel map: recorder channel names to bench columns (TOML `[channels]`).
    #[arg(long)]
    map: Option<PathBuf>,
    /// Write the report as JSON here.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Write the report, its JSON and (replay) SVG overlays of TISS, TOSS and vehicle speed
    /// into this directory.
    #[arg(long)]
    out: Option<PathBuf>,
    /// What drives the engine: `speed` (the recorded engine speed) or `torque` (the recorded
    /// ECM torque).
    #[arg(long, default_value = "speed")]
    engine: String,
    /// Where the solenoid currents come from: `auto` (recorded if all six are, else the
    /// reference TCM), `tcm` or `recorded`.
    #[arg(long, default_value = "auto")]
    currents: String,
}

/// What `replay` and `fit` load before they run.
struct Measured {
    params: plant::VehicleParams,
    /// The vehicle file as the TOML table fits edit.
    base: toml::Table,
    recording: harness::measured::Recording,
    engine: harness::replay::playback::EngineSource,
    currents: Option<harness::replay::playback::CurrentSource>,
}

fn print_errors(errors: Vec<String>) -> ExitCode {
    for e in errors {
        eprintln!("error: {e}");
    }
    ExitCode::from(2)
}

/// Parses the options and loads vehicle, channel map and recording; every problem is an
/// error with its location.
fn load_measured(a: &MeasuredArgs) -> Result<Measured, Vec<String>> {
    use harness::replay::playback::{CurrentSource, EngineSource};
    let engine = match a.engine.as_str() {
        "speed" => EngineSource::Speed,
        "torque" => EngineSource::Torque,
        other => {
            return Err(vec![format!(
                "--engine: expected `speed` or `torque`, got `{other}`"
            )])
        }
    };
    let currents = match a.currents.as_str() {
        "auto" => None,
        "tcm" => Some(CurrentSource::ReferenceTcm),
        "recorded" => Some(CurrentSource::Recorded),
        other => {
            return Err(vec![format!(
                "--currents: expected `auto`, `tcm` or `recorded`, got `{other}`"
            )])
        }
    };
    // Read once: validated into the plant's parameters, and kept as the TOML table fits edit.
    let text = std::fs::read_to_string(&a.vehicle).map_err(|e| {
        vec![format!(
            "{}: cannot read vehicle file: {e}",
            a.vehicle.display()
        )]
    })?;
    let params = harness::vehicle_file::parse_vehicle(&text, &a.vehicle)?;
    let base: toml::Table = text
        .parse()
        .map_err(|e| vec![format!("{}: {e}", a.vehicle.display())])?;
    let map = match &a.map {
        Some(p) => harness::measured::channel_map::ChannelMap::load(p)?,
        None => Default::default(),
    };
    let recording = harness::measured::mdf_reader::read_recording(&a.data, &map)?;
    if currents == Some(CurrentSource::Recorded) && !recording.has_all_currents() {
        return Err(vec![format!(
            "{}: --currents recorded needs all six <element>_current_ma columns",
            a.data.display()
        )]);
    }
    Ok(Measured {
        params,
        base,
        recording,
        engine,
        currents,
    })
}

/// Writes `json` to `--json` and `files` into `--out`, each atomically.
fn write_measured_outputs(
    a: &MeasuredArgs,
    json: &str,
    files: &[(&str, String)],
) -> Result<(), Vec<String>> {
    if let Some(path) = &a.json {
        harness::report::write_atomic(path, json.as_bytes())
            .map_err(|e| vec![format!("cannot write {}: {e}", path.display())])?;
    }
    if let Some(dir) = &a.out {
        let write = || -> std::io::Result<()> {
            std::fs::create_dir_all(dir)?;
            for (name, body) in files {
                harness::report::write_atomic(&dir.join(name), body.as_bytes())?;
            }
            Ok(())
        };
        write().map_err(|e| vec![format!("cannot write into {}: {e}", dir.display())])?;
    }
    Ok(())
}

/// `shiftbench replay`.
fn replay_command(a: &MeasuredArgs) -> ExitCode {
    let m = match load_measured(a) {
        Ok(m) => m,
        Err(e) => return print_errors(e),
    };
    let opts = harness::replay::ReplayOptions {
        engine: m.engine,
        currents: m.currents,
        ..Default::default()
    };
    let replay = harness::replay::replay(&m.recording, &m.params, &opts);
    print!("{}", replay.report.render());
    if let Err(e) = write_measured_outputs(a, &replay.report.to_json(), &[]) {
        return print_errors(e);
    }
    if let Some(dir) = &a.out {
        if let Err(e) = harness::replay::report::write_outputs(&replay, dir) {
            return print_errors(vec![format!("cannot write into {}: {e}", dir.display())]);
        }
    }
    ExitCode::SUCCESS
}

/// `shiftbench diagnose`.
fn diagnose_command(a: &MeasuredArgs) -> ExitCode {
    let m = match load_measured(a) {
        Ok(m) => m,
        Err(e) => return print_errors(e),
    };
    let base = m.base.clone();
    let vehicle = a.vehicle.display().to_string();
    let base_for_plots = base.clone();
    match harness::diagnose::diagnose(&m.recording, &vehicle, base, m.engine, m.currents) {
        Ok(report) => {
            let text = report.render();
            print!("{text}");
            let json = report.to_json();
            let files = [("report.txt", text), ("diagnose.json", json.clone())];
            if let Err(e) = write_measured_outputs(a, &json, &files) {
                return print_errors(e);
            }
            if let Some(dir) = &a.out {
                // Overlays of the nominal model (before/) and the extended one (after/).
                let opts = harness::replay::ReplayOptions {
                    engine: m.engine,
                    currents: m.currents,
                    ..Default::default()
                };
                let extended = match harness::diagnose::extended_vehicle(&base_for_plots, &report) {
                    Ok(v) => v,
                    Err(e) => return print_errors(vec![e]),
                };
                let gain_dir = dir.join("gain");
                let plots = if report.held_out_plots.is_empty() {
                    Ok(())
                } else {
                    std::fs::create_dir_all(&gain_dir)
                }
                .and_then(|()| {
                    report.held_out_plots.iter().try_for_each(|(name, svg)| {
                        harness::report::write_atomic(&gain_dir.join(name), svg.as_bytes())
                    })
                });
                if let Err(e) = plots {
                    return print_errors(vec![format!(
                        "cannot write into {}: {e}",
                        gain_dir.display()
                    )]);
                }
                for (sub, vehicle) in [("before", &m.params), ("after", &extended)] {
                    let r = harness::replay::replay(&m.recording, vehicle, &opts);
                    if let Err(e) = harness::replay::report::write_outputs(&r, &dir.join(sub)) {
                        return print_errors(vec![format!(
                            "cannot write into {}: {e}",
                            dir.display()
                        )]);
                    }
                }
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: the diagnosis failed: {e}");
            ExitCode::from(1)
        }
    }
}

/// `shiftbench fit`.
fn fit_command(a: &MeasuredArgs, param: &[String]) -> ExitCode {
    let m = match load_measured(a) {
        Ok(m) => m,
        Err(e) => return print_errors(e),
    };
    let base = m.base.clone();
    let mut specs = Vec::new();
    let mut errors = Vec::new();
    for p in param {
        match harness::fit::parameters::ParamSpec::parse(p, &base) {
            Ok(s) => specs.push(s),
            Err(e) => errors.push(format!("--param {e}")),
        }
    }
    if !errors.is_empty() {
        return print_errors(errors);
    }
    match harness::fit::fit(
        &m.recording,
        &a.vehicle.display().to_string(),
        base,
        specs,
        m.engine,
        m.currents,
    ) {
        Ok(report) => {
            let text = report.render();
            print!("{text}");
            let json = report.to_json();
            let plots = report.plots();
            let mut files: Vec<(&str, String)> =
                vec![("report.txt", text), ("fit.json", json.clone())];
            files.extend(plots.iter().map(|(n, s)| (n.as_str(), s.clone())));
            if let Err(e) = write_measured_outputs(a, &json, &files) {
                return print_errors(e);
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: the fit failed: {e}");
            ExitCode::from(1)
        }
    }
}

/// `shiftbench bench --realtime`.
fn bench_realtime(case: &std::path::Path, signal_map: &std::path::Path, seconds: f64) -> ExitCode {
    let (cases, vehicles) = match load(&[case.to_path_buf()]) {
        Ok(x) => x,
        Err(code) => return code,
    };
    let Some(case) = cases.first() else {
        eprintln!("error: no case in {}", case.display());
        return ExitCode::from(2);
    };
    if !(seconds > 0.0 && seconds.is_finite()) {
        eprintln!("error: --seconds: expected a positive number of seconds, got {seconds}");
        return ExitCode::from(2);
    }
    match harness::bench_realtime::run(case, &vehicles[&case.vehicle], signal_map, seconds) {
        Ok(stats) => {
            println!(
                "real time over the userspace bus, {seconds:.0} s of {} (TCM free-running at 10 ms)",
                case.name
            );
            println!("  {}", stats.describe());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

fn default_jobs() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}
