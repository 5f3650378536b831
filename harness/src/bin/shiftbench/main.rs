//! The `shiftbench` command line: parses the arguments and hands them to the subcommand's
//! module, whose exit code it returns. Nothing else happens here.

mod bus;
mod calibrate;
mod can;
mod check;
mod common;
mod compare;
mod completions;
mod diagnose;
mod fit;
mod heap;
mod measured_args;
mod merge;
mod panic_report;
mod perf;
mod powertrain;
mod replay;
mod replay_tractor;
mod report;
mod run;
mod tcm;
mod uds;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Closed-loop HIL-style test bench for transmission control modules.
#[derive(Parser)]
#[command(name = "shiftbench", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    Run(run::Args),
    Check(check::Args),
    Compare(compare::Args),
    Merge(merge::Args),
    Replay(replay::Args),
    ReplayTractor(replay_tractor::Args),
    Report(report::Args),
    Fit(fit::Args),
    Diagnose(diagnose::Args),
    Calibrate(calibrate::Args),
    Tcm(tcm::Args),
    Bus(bus::Args),
    Can(can::Args),
    Uds(uds::Args),
    Perf(perf::Args),
    Powertrain(powertrain::Args),
    /// Deprecated name of `perf` (kept for one release; its flags map onto perf's).
    #[command(hide = true)]
    Bench(perf::LegacyArgs),
    Completions(completions::Args),
}

fn main() -> ExitCode {
    panic_report::install();
    heap::keep_freed_pages();
    match Cli::parse().command {
        Command::Run(a) => run::main(a),
        Command::Check(a) => check::main(a),
        Command::Compare(a) => compare::main(a),
        Command::Merge(a) => merge::main(a),
        Command::Replay(a) => replay::main(a),
        Command::ReplayTractor(a) => replay_tractor::main(a),
        Command::Report(a) => report::main(a),
        Command::Fit(a) => fit::main(a),
        Command::Diagnose(a) => diagnose::main(a),
        Command::Calibrate(a) => calibrate::main(a),
        Command::Tcm(a) => tcm::main(a),
        Command::Bus(a) => bus::main(a),
        Command::Can(a) => can::main(a),
        Command::Uds(a) => uds::main(a),
        Command::Perf(a) => perf::main(a),
        Command::Powertrain(a) => powertrain::main(a),
        Command::Bench(a) => perf::legacy_main(a),
        Command::Completions(a) => completions::main(a),
    }
}
