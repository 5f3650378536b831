//! The real-time figure of `shiftbench perf --realtime`: one maneuver, stretched to the
//! measured duration, run with the plant paced by the wall clock at its 1 ms step against the
//! reference TCM free-running behind the userspace bus; the loop's jitter and overruns.
//!
//! As in [`super::bus`], the bus and the TCM run on threads of their own in this process and talk
//! over loopback TCP; the plant loop runs on the calling thread.

use std::sync::Arc;
use std::time::Duration;

use plant::VehicleParams;
use tcm::Variant;

use super::bus::start_bus;
use crate::can_bench::signal_map::SignalMap;
use crate::can_bench::tcm_process::{spawn, Clocking};
use crate::case::model::Case;
use crate::result::RealTimeStats;
use crate::run::case_run::simulate_full;
use crate::run::tcm_spec::TcmSpec;
use crate::transport::socketcand_client::Url;
use crate::transport::BusAddress;

/// Runs `case` for `seconds` of wall-clock time in real time and returns its jitter.
pub fn run(
    case: &Case,
    vehicle: &VehicleParams,
    map: Arc<SignalMap>,
    seconds: f64,
) -> Result<RealTimeStats, String> {
    let addr = start_bus()?;
    let bus = BusAddress::Socketcand(
        Url::parse(&format!("socketcand://{addr}/bench")).map_err(|e| e.to_string())?,
    );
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
