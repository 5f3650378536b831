//! The real-time figure of `shiftbench bench --realtime`: one maneuver, stretched to the
//! measured duration, run with the plant paced by the wall clock at its 1 ms step against the
//! reference TCM free-running behind the userspace bus; the loop's jitter and overruns.
//!
//! As in `bench_bus`, the bus and the TCM run on threads of their own in this process and talk
//! over loopback TCP; the plant loop runs on the calling thread.

use std::path::Path;
use std::sync::Arc;
use std::time::Duration;

use plant::VehicleParams;
use tcm::Variant;

use crate::bench_bus::start_bus;
use crate::can::signal_map::SignalMap;
use crate::can::socketcand_client::Url;
use crate::can::transport::BusAddress;
use crate::case::model::Case;
use crate::pacing::RealTimeStats;
use crate::runner::simulate_full;
use crate::tcm_link::TcmSpec;
use crate::tcm_process::{spawn, Clocking};

/// Runs `case` for `seconds` of wall-clock time in real time and returns its jitter.
pub fn run(
    case: &Case,
    vehicle: &VehicleParams,
    signal_map: &Path,
    seconds: f64,
) -> Result<RealTimeStats, String> {
    let map = Arc::new(SignalMap::load(signal_map).map_err(|e| e.join("\n"))?);
    let addr = start_bus()?;
    let bus = BusAddress::Socketcand(Url::parse(&format!("socketcand://{addr}/bench"))?);
    let period = Duration::from_millis(10);
    spawn(
        bus.clone(),
        map.clone(),
        Variant::Reference,
        Clocking::FreeRunning { period },
    );
    // The TCM joins the bus and its post-rawmode hold passes before the first reset.
    std::thread::sleep(Duration::from_millis(400));
    let spec = TcmSpec::BusRealTime {
        bus,
        map,
        max_overruns: usize::MAX,
    };
    let mut long = case.clone();
    long.duration_s = seconds;
    let run = simulate_full(&long, vehicle, &spec);
    if let Some(e) = run.error {
        return Err(format!("real-time run: {e}"));
    }
    run.real_time
        .ok_or_else(|| "the run was not paced (bench bug)".to_string())
}
