//! `shiftbench tcm`: the reference TCM as its own process behind a bus.

use std::process::ExitCode;

use clap::builder::{PossibleValuesParser, TypedValueParser};
use harness::can_bench::tcm_process::{serve_clocked, Clocking};
use harness::transport::BusAddress;
use tcm::{Calibration, Variant};

use crate::common::{fail, signal_map, INVALID_INPUT};

/// Run the reference TCM as its own process behind a bus, seeing only frames (lockstep: one
/// task per SYNC frame, unless `--free-running`).
#[derive(clap::Args)]
pub struct Args {
    /// The bus: `socketcand://HOST:PORT/BUS` (e.g. the one `shiftbench bus` serves) or
    /// `socketcan:IFACE` (kernel CAN).
    #[arg(long, value_parser = BusAddress::parse)]
    bus: BusAddress,
    /// Faulty variant (default: none, the reference TCM).
    #[arg(long, value_parser = variant_parser())]
    variant: Option<Variant>,
    /// Signal map (which DBC signal carries which TCM input and output; default: the bench's
    /// own, built in).
    #[arg(long)]
    signal_map: Option<std::path::PathBuf>,
    /// Run a task every 10 ms on the process's own clock with the latest inputs, as a module
    /// in a car does (for `run --realtime`), instead of one task per SYNC frame.
    #[arg(long)]
    free_running: bool,
}

/// `--variant`: one of the reference TCM's faulty variants, by name.
fn variant_parser() -> impl TypedValueParser<Value = Variant> {
    PossibleValuesParser::new(Variant::NAMES)
        .map(|name| Variant::parse(&name).expect("a listed variant parses"))
}

pub fn main(a: Args) -> ExitCode {
    let map = match signal_map(a.signal_map.as_deref()) {
        Ok(m) => m,
        Err(code) => return code,
    };
    let runtime = match harness::transport::runtime() {
        Ok(r) => r,
        Err(e) => return fail(INVALID_INPUT, format!("cannot start the runtime: {e}")),
    };
    let clocking = if a.free_running {
        Clocking::FreeRunning {
            period: std::time::Duration::from_millis(10),
        }
    } else {
        Clocking::Lockstep
    };
    let variant = a.variant.unwrap_or_default();
    match runtime.block_on(serve_clocked(
        &a.bus,
        &map,
        variant,
        Calibration::default(),
        clocking,
    )) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("shiftbench tcm: {e}");
            ExitCode::from(1)
        }
    }
}
