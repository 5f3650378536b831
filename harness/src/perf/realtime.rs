//! The real-time figure of `shiftbench perf --realtime`: one maneuver, stretched to the
//! measured duration, run with the plant paced by the wall clock at its 1 ms step against the
//! reference TCM free-running behind the userspace bus; the loop's jitter and overruns.
//!
//! A tractor case the same way ([`run_tractor`]): the reference tractor TCU free-running
//! behind the bus, the tractor plant paced at the case's step.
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
    let spec = TcmSpec::bus(bus, map)
        .real_time(usize::MAX)
        .expect("a bus TCM runs in real time");
    let mut long = case.clone();
    long.duration_s = seconds;
    let run = simulate_full(&long, vehicle, &spec);
    if let Some(e) = run.error {
        return Err(format!("real-time run: {e}"));
    }
    run.real_time
        .ok_or_else(|| "the run was not paced (bench bug)".to_string())
}

/// Runs the tractor case in `path` for `seconds` of wall-clock time in real time against the
/// reference tractor TCU free-running behind the bus; its jitter, and whether its checks
/// passed (`None` when the run was stretched past the case's own length or cut short).
pub fn run_tractor(
    path: &std::path::Path,
    seconds: f64,
) -> Result<(String, RealTimeStats, Option<bool>), String> {
    let (case, pt) = super::tractor::load_case(path)?;
    let pt = &pt;
    let addr = start_bus()?;
    let bus = BusAddress::Socketcand(
        Url::parse(&format!("socketcand://{addr}/bench")).map_err(|e| e.to_string())?,
    );
    crate::tractor::tcu_process::spawn_tractor(
        bus.clone(),
        tcm::tractor::TractorVariant::Reference,
        Clocking::FreeRunning {
            period: Duration::from_millis(10),
        },
    );
    // The TCU joins the bus before the first task.
    std::thread::sleep(Duration::from_millis(400));
    let mut link = crate::tractor::realtime_link::TractorRealTimeLink::connect(
        &bus,
        crate::tractor::signal_map::TractorSignalMap::built_in(),
    )
    .map_err(|e| format!("real-time run: {e}"))?;
    let mut long = case.clone();
    let whole = (seconds - case.duration_s).abs() < 1e-9;
    long.duration_s = seconds;
    let run = crate::tractor::run::run_tractor_case_stoppable(
        &long,
        pt,
        &mut link,
        "reference",
        &crate::run::interrupt::Limits::default(),
        usize::MAX,
    );
    if let Some(e) = run.result.error {
        return Err(format!("real-time run: {e}"));
    }
    let stats = run
        .result
        .real_time
        .ok_or_else(|| "the run was not paced (bench bug)".to_string())?;
    let passed = whole.then(|| run.result.checks.iter().all(|c| c.passed));
    Ok((case.name, stats, passed))
}
