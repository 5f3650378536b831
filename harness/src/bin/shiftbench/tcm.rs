//! `shiftbench tcm`: the reference TCM as its own process behind a bus.

use std::process::ExitCode;

use clap::builder::PossibleValuesParser;
use harness::can_bench::tcm_process::{serve_clocked, Clocking};
use harness::transport::BusAddress;
use tcm::{Calibration, Variant};

use crate::common::{fail, signal_map, tractor_signal_map, INVALID_INPUT};

/// Run the reference TCM as its own process behind a bus, seeing only frames (lockstep: one
/// task per SYNC frame, unless `--free-running`).
#[derive(clap::Args)]
pub struct Args {
    /// The bus: `socketcand://HOST:PORT/BUS` (e.g. the one `shiftbench bus` serves) or
    /// `socketcan:IFACE` (kernel CAN).
    #[arg(long, value_parser = BusAddress::parse)]
    bus: BusAddress,
    /// Faulty variant (default: none, the reference TCM; with `--tractor`, one of the
    /// tractor TCU's: late-release, no-preselect, sync-current-low).
    #[arg(long, value_parser = variant_names())]
    variant: Option<String>,
    /// Serve the reference tractor TCU (the DCT tractor's, over the bench's built-in tractor
    /// DBC or the one `--signal-map` names; in lockstep one task per driver message, or
    /// `--free-running`) instead of the car's TCM.
    #[arg(long)]
    tractor: bool,
    /// Signal map (which DBC signal carries which TCM input and output; default: the bench's
    /// own, built in). With `--tractor`: a tractor signal map.
    #[arg(long)]
    signal_map: Option<std::path::PathBuf>,
    /// Run a task every 10 ms on the process's own clock with the latest inputs, as a module
    /// in a car does (for `run --realtime`), instead of one task per SYNC frame (with
    /// `--tractor`: per driver message).
    #[arg(long)]
    free_running: bool,
}

/// `--variant`: a faulty variant's name, the car TCM's or the tractor TCU's (which of them
/// is checked against `--tractor`).
fn variant_names() -> PossibleValuesParser {
    let mut names: Vec<&'static str> = Variant::NAMES.to_vec();
    for n in tcm::tractor::TractorVariant::NAMES {
        if !names.contains(n) {
            names.push(n);
        }
    }
    PossibleValuesParser::new(names)
}

pub fn main(a: Args) -> ExitCode {
    if a.tractor {
        return tractor(&a);
    }
    let variant = match a.variant.as_deref().map(Variant::parse) {
        None => Variant::default(),
        Some(Some(v)) => v,
        Some(None) => {
            return fail(
                INVALID_INPUT,
                format!(
                    "unknown variant `{}`; expected one of: {}",
                    a.variant.as_deref().unwrap_or_default(),
                    Variant::NAMES.join(", ")
                ),
            )
        }
    };
    let map = match signal_map(a.signal_map.as_deref()) {
        Ok(m) => m,
        Err(code) => return code,
    };
    let runtime = match harness::transport::runtime() {
        Ok(r) => r,
        Err(e) => return fail(INVALID_INPUT, format!("cannot start the runtime: {e}")),
    };
    match runtime.block_on(serve_clocked(
        &a.bus,
        &map,
        variant,
        Calibration::default(),
        clocking(&a),
    )) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("shiftbench tcm: {e}");
            ExitCode::from(1)
        }
    }
}

/// `--free-running` or lockstep.
fn clocking(a: &Args) -> Clocking {
    if a.free_running {
        Clocking::FreeRunning {
            period: std::time::Duration::from_millis(10),
        }
    } else {
        Clocking::Lockstep
    }
}

/// `--tractor`: the reference tractor TCU on the bus until it closes.
fn tractor(a: &Args) -> ExitCode {
    use tcm::tractor::TractorVariant;
    let variant = match a.variant.as_deref().map(TractorVariant::parse) {
        None => TractorVariant::Reference,
        Some(Some(v)) => v,
        Some(None) => {
            return fail(
                INVALID_INPUT,
                format!(
                    "unknown tractor TCU variant `{}`; expected one of: {}",
                    a.variant.as_deref().unwrap_or_default(),
                    TractorVariant::NAMES.join(", ")
                ),
            )
        }
    };
    let map = match tractor_signal_map(a.signal_map.as_deref()) {
        Ok(m) => m,
        Err(code) => return code,
    };
    let dbc = harness::tractor::can_frames::TractorDbc::new(map);
    let runtime = match harness::transport::runtime() {
        Ok(r) => r,
        Err(e) => return fail(INVALID_INPUT, format!("cannot start the runtime: {e}")),
    };
    match runtime.block_on(harness::tractor::tcu_process::serve_tractor_clocked(
        &a.bus,
        &dbc,
        variant,
        clocking(a),
    )) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("shiftbench tcm --tractor: {e}");
            ExitCode::from(1)
        }
    }
}
