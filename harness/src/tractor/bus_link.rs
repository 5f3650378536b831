//! A tractor TCU on a bus, in lockstep: each task the bench sends its feedback frames and
//! then the driver's message with the task's number, and waits for the TCU's status
//! answering that number (its valve currents come before it). The first task of a case is
//! number 0, which the TCU takes as a power cycle; numbers then run 1..=65535 and wrap to 1.
//! No answer within the timeout is "TCU not responding".

use std::sync::Arc;
use std::time::Duration;

use contract::tractor::{TcuInputs, TcuOutputs};

use super::can_frames::{LatestFrames, TaskNumbers, TractorDbc};
use super::link::TractorLink;
use super::signal_map::TractorSignalMap;
use crate::link::LinkError;
use crate::transport::{BusAddress, Transport};

/// How long a task's answer may take.
const RESPONSE_TIMEOUT: Duration = Duration::from_secs(2);

/// The bench's side of a lockstep conversation with a tractor TCU.
pub struct TractorBusLink {
    runtime: tokio::runtime::Runtime,
    bus: Transport,
    address: String,
    dbc: TractorDbc,
    task: TaskNumbers,
    latest: LatestFrames,
}

impl TractorBusLink {
    /// Opens the bus; the TCU's frames are laid out as `map` says.
    pub fn connect(
        address: &BusAddress,
        map: Arc<TractorSignalMap>,
    ) -> Result<TractorBusLink, LinkError> {
        let runtime = crate::transport::runtime()
            .map_err(|e| LinkError::Unsupported(format!("cannot start the runtime: {e}")))?;
        let bus = runtime.block_on(Transport::open(address, Duration::from_secs(5)))?;
        Ok(TractorBusLink {
            runtime,
            bus,
            address: address.to_string(),
            dbc: TractorDbc::new(map),
            task: TaskNumbers::default(),
            latest: LatestFrames::new(),
        })
    }
}

impl TractorLink for TractorBusLink {
    fn task(&mut self, inputs: &TcuInputs) -> Result<TcuOutputs, LinkError> {
        let task = self.task.next_task();
        let frames = self
            .dbc
            .input_frames(inputs, task)
            .map_err(LinkError::Protocol)?;
        let (bus, latest, dbc) = (&mut self.bus, &mut self.latest, &self.dbc);
        let exchange = async {
            bus.send_all(&frames).await?;
            loop {
                let f = bus.frame().await?;
                if f.id() != dbc.status_id() {
                    latest.insert(f.id(), f);
                    continue;
                }
                let (out, echo) = dbc
                    .decode_outputs(latest, &f)
                    .map_err(LinkError::Protocol)?;
                // This task's currents are used once: a lost frame next time is an error,
                // not the last task's currents again.
                latest.clear();
                if echo == task {
                    return Ok::<_, LinkError>(out);
                }
            }
        };
        self.runtime
            .block_on(async { tokio::time::timeout(RESPONSE_TIMEOUT, exchange).await })
            .unwrap_or_else(|_| {
                Err(LinkError::NotResponding {
                    bus: self.address.clone(),
                })
            })
    }
}
