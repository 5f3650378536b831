//! `shiftbench tcm --bus URL`: the reference TCM (or a faulty variant) as its own process
//! behind a bus, seeing only frames. It restarts on the bench's reset message and ignores
//! frames it has no use for. In lockstep it answers every SYNC with one task's outputs; free
//! running (`--free-running`, for real-time runs) it runs a task every period on its own
//! clock with the latest inputs, like a module in a car, and holds its power-up outputs until
//! every input message has arrived once. It sends its cyclic identity message when the DBC has
//! one (`TCM_Identity`, [`super::identity_message`]). When the map has a `[uds]` table it serves UDS over
//! ISO-TP on the map's identifiers whenever a request comes, between tasks (before its first
//! reset, as the module powered up in P: a tester can read its identity at once).

use std::time::Duration;

use contract::io::Lever;
use tcm::{Calibration, Tcm, Variant};

use super::frames::{decode_inputs, decode_reset, decode_sync, Encoder, FrameError, Latest};
use super::identity_message::{identity_frame, identity_message};
use super::signal_map::SignalMap;
use super::uds_endpoint::{Outgoing, UdsEndpoint};
use crate::transport::{BusAddress, Transport, TransportError};

/// Why the TCM process stopped serving.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ServeError {
    #[error(transparent)]
    Bus(#[from] TransportError),
    #[error(transparent)]
    Frames(#[from] FrameError),
    #[error("cannot start the TCM runtime: {0}")]
    Runtime(String),
}

/// How the TCM process keeps time.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Clocking {
    /// One task per SYNC frame.
    Lockstep,
    /// One task every `period` of its own clock.
    FreeRunning { period: Duration },
}

/// Serves in lockstep until the bus closes.
pub async fn serve(
    address: &BusAddress,
    map: &SignalMap,
    variant: Variant,
    cal: Calibration,
) -> Result<(), ServeError> {
    serve_clocked(address, map, variant, cal, Clocking::Lockstep).await
}

/// Serves until the bus closes.
pub async fn serve_clocked(
    address: &BusAddress,
    map: &SignalMap,
    variant: Variant,
    cal: Calibration,
    clocking: Clocking,
) -> Result<(), ServeError> {
    if clocking == Clocking::Lockstep && map.sync.is_none() {
        return Err(FrameError::NoSync.into());
    }
    let mut bus = Transport::open(address, Duration::from_secs(5)).await?;
    let mut enc = Encoder::default();
    let mut latest = Latest::new();
    // The module as it powers up, answering a tester until the bench's first reset; with
    // no reset message in the map it runs from power-up, as a module in a car does.
    let mut powered_up = Tcm::new(cal.clone(), variant, Lever::Park, 0);
    let mut tcm: Option<Tcm> = map.reset.is_none().then(|| powered_up.clone());
    let mut endpoint = map.uds.clone().map(UdsEndpoint::new);
    let identity = identity_message(map);
    // Tasks since the last reset (when the cyclic identity message is due).
    let mut task = 0u64;
    let mut ticks = match clocking {
        Clocking::FreeRunning { period } => {
            let mut i = tokio::time::interval(period);
            // A late task runs once, not as a burst of catch-up tasks.
            i.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
            Some(i)
        }
        Clocking::Lockstep => None,
    };
    loop {
        let frame = match ticks.as_mut() {
            Some(ticks) => tokio::select! {
                got = bus.frame() => got?,
                _ = ticks.tick() => {
                    if let Some(t) = tcm.as_mut() {
                        // Until every input message has arrived, the power-up outputs stand
                        // (and go out every period, as a module's defaults do).
                        if let Ok(inputs) = decode_inputs(map, &latest) {
                            let frames = task_frames(map, &mut enc, t, &inputs, identity, task)?;
                            task += 1;
                            bus.send_all(&frames).await?;
                        } else {
                            bus.send_all(&enc.outputs(map, t.outputs_now())?).await?;
                        }
                    }
                    continue;
                }
            },
            None => bus.frame().await?,
        };
        if let Some(ep) = endpoint.as_mut().filter(|e| e.is_for_me(&frame)) {
            let t = tcm.as_mut().unwrap_or(&mut powered_up);
            let out = ep.frame(&frame, &mut |request| t.uds(request));
            send_spaced(&mut bus, &out).await?;
            continue;
        }
        if let Some((lever, gear)) = decode_reset(map, &frame) {
            // A reset is a power cycle: the task and the rolling counters start over.
            let t = Tcm::new(cal.clone(), variant, lever, gear);
            enc = Encoder::default();
            bus.send_all(&enc.outputs(map, t.outputs_now())?).await?;
            tcm = Some(t);
            latest.clear();
            task = 0;
            continue;
        }
        if clocking == Clocking::Lockstep && decode_sync(map, &frame).is_some() {
            if let Some(t) = tcm.as_mut() {
                let inputs = decode_inputs(map, &latest)?;
                let frames = task_frames(map, &mut enc, t, &inputs, identity, task)?;
                task += 1;
                bus.send_all(&frames).await?;
            }
            continue;
        }
        latest.insert((frame.id(), frame.is_extended()), frame);
    }
}

/// One task: the identity message when it is due, then the output messages.
fn task_frames(
    map: &SignalMap,
    enc: &mut Encoder,
    tcm: &mut Tcm,
    inputs: &tcm::TcmInputs,
    identity: Option<&can_protocol::database::MessageDef>,
    task: u64,
) -> Result<Vec<can_protocol::frame::CanFrame>, FrameError> {
    let out = tcm.step(inputs);
    let mut frames = Vec::new();
    if let Some(f) = identity.and_then(|m| identity_frame(m, tcm, task)) {
        frames.push(f?);
    }
    frames.extend(enc.outputs(map, &out)?);
    Ok(frames)
}

/// Sends `out`'s frames at their separation.
async fn send_spaced(bus: &mut Transport, out: &Outgoing) -> Result<(), TransportError> {
    if out.separation.is_zero() {
        return bus.send_all(&out.frames).await;
    }
    for (k, f) in out.frames.iter().enumerate() {
        if k > 0 {
            tokio::time::sleep(out.separation).await;
        }
        bus.send_all(std::slice::from_ref(f)).await?;
    }
    Ok(())
}

/// Serves on a thread of its own with its own single-threaded runtime (benchmarks and tests
/// that want a TCM on the bus without a second process). The thread ends with the bus.
pub fn spawn(
    address: BusAddress,
    map: std::sync::Arc<SignalMap>,
    variant: Variant,
    clocking: Clocking,
) -> std::thread::JoinHandle<Result<(), ServeError>> {
    std::thread::spawn(move || {
        crate::transport::runtime()
            .map_err(|e| ServeError::Runtime(e.to_string()))?
            .block_on(serve_clocked(
                &address,
                &map,
                variant,
                Calibration::default(),
                clocking,
            ))
    })
}
