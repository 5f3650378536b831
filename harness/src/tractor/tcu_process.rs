//! `shiftbench tcm --tractor`: the reference tractor TCU (or a faulty variant) as its own
//! process behind a bus, seeing only frames of the tractor DBC. It keeps the latest
//! feedback frames and runs one task per driver message, answering with its valve currents
//! and its status (the task's number echoed); task 0 is a power cycle. A task whose inputs
//! cannot be read is skipped (and said on stderr).
//! With `run::tcm_spec`, `in_process` and `perf::tractor`, one of the harness's places that
//! name the reference tractor TCU's crate.

use std::time::Duration;

use tcm::tractor::{TractorTcu, TractorVariant};

use super::can_frames::{LatestFrames, TractorDbc};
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

/// Serves in lockstep until the bus closes.
pub async fn serve_tractor(
    address: &BusAddress,
    variant: TractorVariant,
) -> Result<(), TractorServeError> {
    let mut bus = Transport::open(address, Duration::from_secs(5)).await?;
    let dbc = TractorDbc::built_in();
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

/// Serves on a thread of its own (tests that want a tractor TCU on the bus without a
/// second process). The thread ends with the bus.
pub fn spawn_tractor(
    address: BusAddress,
    variant: TractorVariant,
) -> std::thread::JoinHandle<Result<(), TractorServeError>> {
    std::thread::spawn(move || {
        crate::transport::runtime()
            .map_err(|e| TractorServeError::Runtime(e.to_string()))?
            .block_on(serve_tractor(&address, variant))
    })
}
