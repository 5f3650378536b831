//! `shiftbench tcm --bus URL`: the reference TCM (or a faulty variant) as its own process
//! behind a bus, seeing only frames. It restarts on the bench's reset message, answers every
//! SYNC with one task's outputs (lockstep), and ignores frames it has no use for.

use std::time::Duration;

use tcm::{Calibration, Tcm, Variant};

use crate::can::bench_frames::{decode_inputs, decode_reset, decode_sync, Encoder, Latest};
use crate::can::signal_map::SignalMap;
use crate::can::transport::{BusAddress, Transport};

/// Serves until the bus closes.
pub async fn serve(
    address: &BusAddress,
    map: &SignalMap,
    variant: Variant,
    cal: Calibration,
) -> Result<(), String> {
    let mut bus = Transport::open(address, Duration::from_secs(5)).await?;
    let mut enc = Encoder::default();
    let mut latest = Latest::new();
    let mut tcm: Option<Tcm> = None;
    loop {
        let frame = bus.frame().await?;
        if let Some((lever, gear)) = decode_reset(map, &frame) {
            // A reset is a power cycle: the task and the rolling counters start over.
            let t = Tcm::new(cal.clone(), variant, lever, gear);
            enc = Encoder::default();
            bus.send_all(&enc.outputs(map, t.outputs_now())?).await?;
            tcm = Some(t);
            latest.clear();
            continue;
        }
        if decode_sync(map, &frame).is_some() {
            if let Some(t) = tcm.as_mut() {
                let inputs = decode_inputs(map, &latest)?;
                let out = t.step(&inputs);
                bus.send_all(&enc.outputs(map, &out)?).await?;
            }
            continue;
        }
        latest.insert((frame.id(), frame.is_extended()), frame);
    }
}

/// Serves on a thread of its own with its own single-threaded runtime (benchmarks and tests
/// that want a TCM on the bus without a second process). The thread ends with the bus.
pub fn spawn(
    address: BusAddress,
    map: std::sync::Arc<SignalMap>,
    variant: Variant,
) -> std::thread::JoinHandle<Result<(), String>> {
    std::thread::spawn(move || {
        tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .map_err(|e| format!("cannot start the TCM runtime: {e}"))?
            .block_on(serve(&address, &map, variant, Calibration::default()))
    })
}
