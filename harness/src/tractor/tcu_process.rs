//! `shiftbench tcm --tractor`: the reference tractor TCU (or a faulty variant) as its own
//! process behind a bus, seeing only frames of the tractor DBC. It keeps the latest
//! feedback frames. In lockstep it runs one task per driver message, answering with its
//! valve currents and its status (the task's number echoed); task 0 is a power cycle. A
//! task whose inputs cannot be read is skipped (and said on stderr).
//!
//! Free running (`--free-running`, for real-time runs) it runs a task every period on its
//! own clock with the latest inputs, as a module on a tractor does, echoing the number of
//! the task's message it read last; a task's message numbered 0 is a power cycle (the
//! bench sends one per case). A button press is latched the moment its message
//! arrives and read by the next task, so a press is neither lost between two ticks nor
//! read twice. Before the first power cycle, and until every input message has arrived,
//! it sends nothing.
//! With `run::tcm_spec`, `in_process` and `perf::tractor`, one of the harness's places that
//! name the reference tractor TCU's crate.

use std::time::Duration;

use tcm::tractor::{TractorTcu, TractorVariant};

use super::can_frames::{LatestFrames, TractorDbc};
pub use crate::can_bench::tcm_process::Clocking;
use crate::transport::{BusAddress, Transport, TransportError};

/// Why the tractor TCU process stopped serving.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TractorServeError {
    #[error(transparent)]
    Bus(#[from] TransportError),
    #[error("{0}")]
    Frames(String),
    #[error("cannot start the TCU runtime: {0}")]
    Runtime(String),
}

/// Serves until the bus closes, in lockstep or free running.
pub async fn serve_tractor_clocked(
    address: &BusAddress,
    dbc: &TractorDbc,
    variant: TractorVariant,
    clocking: Clocking,
) -> Result<(), TractorServeError> {
    match clocking {
        Clocking::Lockstep => serve_tractor(address, dbc, variant).await,
        Clocking::FreeRunning { period } => serve_free_running(address, dbc, variant, period).await,
    }
}

/// What a free-running TCU has read since its last task.
#[derive(Debug, Default)]
struct Latched {
    upshift: bool,
    downshift: bool,
    /// The number of the driver's message read last (`None` before the first).
    task: Option<u16>,
}

async fn serve_free_running(
    address: &BusAddress,
    dbc: &TractorDbc,
    variant: TractorVariant,
    period: Duration,
) -> Result<(), TractorServeError> {
    let mut bus = Transport::open(address, Duration::from_secs(5)).await?;
    let mut latest = LatestFrames::new();
    let mut tcu: Option<TractorTcu> = None;
    let mut latched = Latched::default();
    // The last reason a tick ran no task, said once until it changes (not every 10 ms).
    let mut skipped: Option<String> = None;
    let mut ticks = tokio::time::interval(period);
    // A late task runs once, not as a burst of catch-up tasks.
    ticks.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
    loop {
        tokio::select! {
            got = bus.frame() => {
                let f = got?;
                match dbc.decode_presses(&f) {
                    Ok((up, down, task)) => {
                        if task == Some(0) {
                            tcu = Some(TractorTcu::new(variant, period.as_secs_f64()));
                            latched = Latched::default();
                        }
                        latched.upshift |= up;
                        latched.downshift |= down;
                        if task.is_some() {
                            latched.task = task;
                        }
                    }
                    Err(e) => {
                        eprintln!("shiftbench tcm --tractor: frame unreadable: {e}");
                        continue;
                    }
                }
                latest.insert(f.id(), f);
            }
            _ = ticks.tick() => {
                let (Some(t), Some(task)) = (tcu.as_mut(), latched.task) else { continue };
                let Some(driver) = latest.get(&dbc.driver_id()) else { continue };
                // Until every feedback message has arrived, and while one cannot be read (a
                // code the map lacks), no task runs.
                let mut inputs = match dbc.decode_inputs(&latest, driver) {
                    Ok((inputs, _)) => inputs,
                    Err(e) => {
                        if skipped.as_ref() != Some(&e) && !e.starts_with("no ") {
                            eprintln!("shiftbench tcm --tractor: tasks skipped: {e}");
                        }
                        skipped = Some(e);
                        continue;
                    }
                };
                skipped = None;
                inputs.upshift = latched.upshift;
                inputs.downshift = latched.downshift;
                latched.upshift = false;
                latched.downshift = false;
                let out = t.step(&inputs);
                let frames = dbc
                    .output_frames(&out, task)
                    .map_err(TractorServeError::Frames)?;
                bus.send_all(&frames).await?;
            }
        }
    }
}

/// Serves in lockstep until the bus closes.
pub async fn serve_tractor(
    address: &BusAddress,
    dbc: &TractorDbc,
    variant: TractorVariant,
) -> Result<(), TractorServeError> {
    let mut bus = Transport::open(address, Duration::from_secs(5)).await?;
    let mut latest = LatestFrames::new();
    let period_s = contract::timing::TASK_PERIOD_S;
    let mut tcu = TractorTcu::new(variant, period_s);
    loop {
        let f = bus.frame().await?;
        if f.id() != dbc.driver_id() {
            latest.insert(f.id(), f);
            continue;
        }
        // A task whose inputs cannot be read (a feedback frame lost or never sent) is
        // skipped, not the end of serving: the bench will say the TCU did not answer.
        let (inputs, task) = match dbc.decode_inputs(&latest, &f) {
            Ok(x) => x,
            Err(e) => {
                eprintln!("shiftbench tcm --tractor: task skipped: {e}");
                continue;
            }
        };
        if task == 0 {
            tcu = TractorTcu::new(variant, period_s);
        }
        let out = tcu.step(&inputs);
        let frames = dbc
            .output_frames(&out, task)
            .map_err(TractorServeError::Frames)?;
        bus.send_all(&frames).await?;
    }
}

/// Serves on a thread of its own over the bench's own tractor map (tests and benchmarks
/// that want a tractor TCU on the bus without a second process). The thread ends with the
/// bus.
pub fn spawn_tractor(
    address: BusAddress,
    variant: TractorVariant,
    clocking: Clocking,
) -> std::thread::JoinHandle<Result<(), TractorServeError>> {
    std::thread::spawn(move || {
        let dbc = TractorDbc::built_in();
        crate::transport::runtime()
            .map_err(|e| TractorServeError::Runtime(e.to_string()))?
            .block_on(serve_tractor_clocked(&address, &dbc, variant, clocking))
    })
}
