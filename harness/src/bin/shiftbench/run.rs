//! `shiftbench run`: cases closed-loop against a TCM, a summary, JUnit.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::builder::PossibleValuesParser;
use harness::report::{check_listing, check_writable, summary_table, write_junit};
use harness::result::Verdict;
use harness::run::interrupt::Interrupt;
use harness::run::partition::Partition;
use harness::run::suite::{run_suite, SuiteOptions, TraceFormat};
use harness::run::tcm_spec::{TcmChoice, TcmSpec};
use harness::store::staging::RunMeta;
use harness::store::Staging;

use harness::store::record::StoredCase;
use harness::tractor::run_tractor_suite;

use crate::common::{default_jobs, fail, load_full, signal_map, tractor_signal_map, INVALID_INPUT};

/// Run cases closed-loop against a TCM; exit 0 all pass, 1 a check failed or a case could
/// not run, 2 bad input, 128 + the signal when SIGINT or SIGTERM stopped it (the cases that
/// ran reported, the rest marked interrupted).
#[derive(clap::Args)]
pub struct Args {
    /// Case files or directories (searched recursively; `vehicles/` is skipped).
    #[arg(required = true)]
    paths: Vec<PathBuf>,
    #[arg(long, default_value = "reference", value_parser = TcmChoice::parse, help = tcm_help())]
    tcm: TcmChoice,
    /// Write a JUnit XML report here (written to a temporary file, then renamed).
    #[arg(long)]
    junit: Option<PathBuf>,
    /// Write one CSV trace per case into this directory (DIR/<case name>.csv).
    #[arg(long)]
    trace_dir: Option<PathBuf>,
    /// Keep this run as a results store in DIR (run.json, a record per case with every
    /// check's value and every shift's figures, the traces), for `shiftbench compare`. DIR
    /// must be empty, absent or an earlier store, which it replaces when the run ends.
    #[arg(long, value_name = "DIR")]
    results: Option<PathBuf>,
    /// What a trace is written as, under --trace-dir and in a results store: csv, mf4 (ASAM
    /// MDF 4, for asammdf and calibration tools), both, or none (a store of records only).
    #[arg(long, default_value = "csv", value_parser = PossibleValuesParser::new(TraceFormat::NAMES))]
    trace_format: String,
    /// Stop a case that takes longer than this many seconds of wall-clock time (a hung TCM
    /// or bus) and report it as an error, `timed out: ...`; the suite goes on.
    #[arg(long, value_name = "SECONDS", value_parser = positive_seconds)]
    case_timeout: Option<f64>,
    /// Run only a part of the suite, for a CI job matrix: `hash:K/N` (the cases whose name
    /// hashes to bucket K of N; a case keeps its bucket when others are added) or `slice:K/N`
    /// (the K-th of N contiguous slices). `shiftbench merge` joins the parts' reports.
    #[arg(long, value_name = "SPEC", value_parser = Partition::parse)]
    partition: Option<Partition>,
    /// Run a case that fails or errors again, up to N more times; one that passes on a retry
    /// is reported flaky (it passes, unless --fail-on-flaky).
    #[arg(long, value_name = "N", default_value_t = 0)]
    retries: u32,
    /// With --retries: a flaky case fails the run (exit 1).
    #[arg(long)]
    fail_on_flaky: bool,
    /// Cases run in parallel (default: number of cores).
    #[arg(short = 'j', long)]
    jobs: Option<usize>,
    /// List every check with its measured value and limit, not only the failures.
    #[arg(short, long)]
    verbose: bool,
    /// Signal map used with `--tcm bus:...` (which bench signal is which DBC signal; default:
    /// the bench's own, built in).
    #[arg(long)]
    signal_map: Option<PathBuf>,
    /// Tractor signal map used with `--tcm bus:...` for the tractor's cases (which of the
    /// tractor TCU's signals is which DBC signal; default: the bench's own, built in).
    #[arg(long)]
    tractor_signal_map: Option<PathBuf>,
    /// Real time (needs `--tcm bus:...` and a free-running TCM): the plant keeps the wall
    /// clock, the TCM runs on its own; each case reports its loop jitter and overruns.
    #[arg(long)]
    realtime: bool,
    /// With `--realtime`: overruns a case may have and still be a valid bench run.
    #[arg(long, default_value_t = 0)]
    max_overruns: usize,
}

pub fn main(a: Args) -> ExitCode {
    let tcm_name = tcm_name(&a.tcm);
    let spec = match &a.tcm {
        TcmChoice::Bus(_) => match (
            signal_map(a.signal_map.as_deref()),
            tractor_signal_map(a.tractor_signal_map.as_deref()),
        ) {
            (Ok(map), Ok(tractor)) => TcmSpec::new(a.tcm.clone(), || map).with_tractor_map(tractor),
            (Err(code), _) | (_, Err(code)) => return code,
        },
        TcmChoice::Reference(_) | TcmChoice::ReferenceTractor(_) => {
            TcmSpec::new(a.tcm.clone(), || unreachable!())
        }
    };
    let spec = if a.realtime {
        match spec.real_time(a.max_overruns) {
            Some(s) => s,
            None => {
                return fail(
                    INVALID_INPUT,
                    format!(
                        "--realtime needs --tcm bus:URL (a TCM with a clock of its own, e.g. \
                         `shiftbench tcm --free-running`); `{tcm_name}` runs in process"
                    ),
                )
            }
        }
    } else {
        spec
    };
    let suite = match load_full(&a.paths) {
        Ok(x) => x,
        Err(code) => return code,
    };
    let (vehicles, powertrains) = (suite.vehicles, suite.powertrains);
    let (cases, tractor_cases) = match a.partition {
        Some(p) => {
            let all = suite.cases.len() + suite.tractor.len();
            let cases = p.select(suite.cases);
            let tractor = p.select_by(suite.tractor, |c| &c.name);
            eprintln!("partition: {} of {all} cases", cases.len() + tractor.len());
            (cases, tractor)
        }
        None => (suite.cases, suite.tractor),
    };
    // Where the reports go, before the first case runs.
    if let Some(path) = &a.junit {
        if let Err(e) = check_writable(path) {
            let why = format!("cannot write JUnit report {}: {e}", path.display());
            return fail(INVALID_INPUT, format!("{why}; nothing was run"));
        }
    }
    if let Some(dir) = &a.trace_dir {
        if let Err(e) = check_writable(&dir.join("trace.csv")) {
            let why = format!("cannot write traces into {}: {e}", dir.display());
            return fail(INVALID_INPUT, format!("{why}; nothing was run"));
        }
    }
    let trace_format = TraceFormat::parse(&a.trace_format).unwrap_or_default();
    if trace_format == TraceFormat::None && a.trace_dir.is_some() {
        return fail(
            INVALID_INPUT,
            "--trace-dir with --trace-format none would write nothing; nothing was run",
        );
    }
    let staging = match a.results.as_deref().map(Staging::create).transpose() {
        Ok(s) => s,
        Err(e) => {
            let dir = a
                .results
                .as_deref()
                .unwrap_or_else(|| "".as_ref())
                .display();
            return fail(
                INVALID_INPUT,
                format!("cannot keep results in {dir}: {e}; nothing was run"),
            );
        }
    };
    let interrupt = match Interrupt::on_signals() {
        Ok(i) => i,
        Err(e) => return fail(INVALID_INPUT, format!("cannot handle signals: {e}")),
    };
    let opts = SuiteOptions {
        tcm: spec,
        tcm_name,
        jobs: a.jobs.unwrap_or_else(default_jobs),
        trace_dirs: a
            .trace_dir
            .into_iter()
            .chain(staging.as_ref().map(Staging::traces_dir))
            .collect(),
        trace_format,
        case_timeout: a.case_timeout.map(std::time::Duration::from_secs_f64),
        retries: a.retries,
        progress: std::io::stderr().is_terminal(),
        interrupt: interrupt.clone(),
    };
    // The cars' cases, then the tractor's.
    let mut results = if cases.is_empty() {
        Vec::new()
    } else {
        run_suite(&cases, &vehicles, &opts)
    };
    if !tractor_cases.is_empty() {
        results.extend(run_tractor_suite(&tractor_cases, &powertrains, &opts));
    }
    let stored: Vec<StoredCase> = cases
        .iter()
        .map(StoredCase::of_case)
        .chain(tractor_cases.iter().map(StoredCase::of_tractor))
        .collect();
    if let (Some(store), Some(dir)) = (staging, &a.results) {
        let meta = RunMeta {
            tcm: opts.tcm_name.clone(),
            tcm_identity: harness::result::run_tcm_identity(&results),
            interrupted_by_signal: interrupt.signal(),
        };
        if let Err(e) = store.finish_stored(&stored, &results, &meta) {
            return fail(
                INVALID_INPUT,
                format!("cannot write the results store {}: {e}", dir.display()),
            );
        }
    }
    if a.verbose {
        print!("{}", check_listing(&results));
    }
    print!("{}", summary_table(&results));
    if let Some(path) = a.junit {
        if let Err(e) = write_junit(&results, &path) {
            return fail(
                INVALID_INPUT,
                format!("cannot write JUnit report {}: {e}", path.display()),
            );
        }
    }
    if let Some(status) = interrupt.exit_status() {
        use harness::run::interrupt::{NOT_RUN, STOPPED};
        let count = |p: &dyn Fn(&str) -> bool| {
            results
                .iter()
                .filter(|r| r.error.as_deref().is_some_and(p))
                .count()
        };
        let not_run = count(&|e| e == NOT_RUN);
        let stopped = count(&|e| e.starts_with(STOPPED));
        eprintln!(
            "interrupted (signal {}): {} of {} cases ran to their end, {not_run} not run, \
             {stopped} stopped by a second signal; all are in the reports",
            status - 128,
            results.len() - not_run - stopped,
            results.len()
        );
        return ExitCode::from(status);
    }
    if a.fail_on_flaky && results.iter().any(|r| r.flaky()) {
        eprintln!("flaky cases fail the run (--fail-on-flaky)");
        return ExitCode::from(1);
    }
    if results.iter().all(|r| r.verdict() == Verdict::Pass) {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}

/// A number of seconds above zero (and below a year).
fn positive_seconds(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v > 0.0 && v < 3.2e7 => Ok(v),
        _ => Err(format!("`{s}` is not a number of seconds above 0")),
    }
}

/// `--tcm`'s help, with every faulty variant the reference TCM has.
fn tcm_help() -> String {
    let variants: Vec<String> = tcm::Variant::NAMES
        .iter()
        .map(|v| format!("`reference:{v}`"))
        .collect();
    let tractor: Vec<String> = tcm::tractor::TractorVariant::NAMES
        .iter()
        .map(|v| format!("`reference:{v}`"))
        .collect();
    format!(
        "TCM under test: `reference`, or a faulty variant {} (the tractor's cases run the \
         tractor TCU's variant of that name; its own: {}); or a TCM on a bus, \
         `bus:socketcand://HOST:PORT/BUS` or `bus:socketcan:IFACE`",
        variants.join(", "),
        tractor.join(", ")
    )
}

/// The TCM as the reports name it (what `--tcm` said).
fn tcm_name(choice: &TcmChoice) -> String {
    match choice {
        TcmChoice::Reference(tcm::Variant::Reference) => "reference".into(),
        TcmChoice::Reference(v) => format!("reference:{}", v.name()),
        TcmChoice::ReferenceTractor(v) => format!("reference:{}", v.name()),
        TcmChoice::Bus(address) => format!("bus:{address}"),
    }
}
