//! A TCM reached over a bus, in lockstep: each TCM period the bench sends the input messages
//! and a SYNC frame, and waits until the TCM has answered with every output message before
//! the plant goes on. Deterministic whatever the bus latency. A TCM that does not answer
//! within the timeout fails the case with "TCM not responding on <bus>".
//!
//! Every frame sent and received is logged as a candump line stamped with the simulated time
//! of the task it belongs to (not the wall clock), so the log of a case is as repeatable as
//! its trace.
//!
//! With a `[uds]` table in the map the bench's tester talks to the TCM between tasks: a
//! request, then the response read before the plant goes on (its frames logged at the
//! task's time too).

use std::sync::Arc;
use std::time::Duration;

use can_protocol::frame::CanFrame;
use contract::io::{Lever, TcmInputs, TcmOutputs};

use super::session::BusSession;
use super::signal_map::SignalMap;
use super::uds_client::{Addressing, UdsClient};
use crate::link::{LinkError, TcmLink, UdsPolling};
use crate::transport::{BusAddress, Transport, TransportError};

/// How long the bench waits for the TCM's answer to one SYNC (and, free running, the longest
/// silence it accepts).
pub const RESPONSE_TIMEOUT: Duration = Duration::from_millis(500);

/// The lockstep link.
pub struct LockstepLink {
    rt: tokio::runtime::Runtime,
    bus: Transport,
    session: BusSession,
    step: u64,
    initial: TcmOutputs,
    period_s: f64,
}

impl LockstepLink {
    /// Connects, resets the TCM to `lever` and `gear`, and reads its power-up outputs.
    pub fn connect(
        address: &BusAddress,
        map: Arc<SignalMap>,
        lever: Lever,
        gear: i8,
        period_s: f64,
    ) -> Result<Self, LinkError> {
        if map.sync.is_none() {
            return Err(super::frames::FrameError::NoSync.into());
        }
        let rt = crate::transport::runtime().map_err(|e| {
            LinkError::Bus(TransportError::Open(format!(
                "cannot start the bus runtime: {e}"
            )))
        })?;
        let bus = rt
            .block_on(Transport::open(address, Duration::from_secs(5)))
            .map_err(LinkError::Bus)?;
        let mut link = LockstepLink {
            rt,
            bus,
            session: BusSession::new(address, map),
            step: 0,
            initial: TcmOutputs::default(),
            period_s,
        };
        let reset = link.session.reset_frame(lever, gear)?;
        link.send(&[reset])?;
        link.initial = link.await_outputs()?;
        Ok(link)
    }

    /// Simulated time of the current task, s.
    fn task_time_s(&self) -> f64 {
        self.step.saturating_sub(1) as f64 * self.period_s
    }

    fn send(&mut self, frames: &[CanFrame]) -> Result<(), LinkError> {
        self.session.log(self.task_time_s(), frames);
        self.rt
            .block_on(self.bus.send_all(frames))
            .map_err(LinkError::Bus)
    }

    /// Reads frames until every output message has arrived once, then decodes.
    fn await_outputs(&mut self) -> Result<TcmOutputs, LinkError> {
        let t = self.task_time_s();
        let (bus, session) = (&mut self.bus, &mut self.session);
        let mut pending = session.output_keys().clone();
        self.rt.block_on(async {
            let deadline = tokio::time::Instant::now() + RESPONSE_TIMEOUT;
            while !pending.is_empty() {
                let frame = tokio::time::timeout_at(deadline, bus.frame())
                    .await
                    .map_err(|_| session.not_responding())?
                    .map_err(LinkError::Bus)?;
                if let Some(key) = session.receive(t, frame, true)? {
                    pending.remove(&key);
                }
            }
            Ok::<_, LinkError>(())
        })?;
        self.session.outputs()
    }
}

impl TcmLink for LockstepLink {
    fn period_s(&self) -> f64 {
        self.period_s
    }

    fn initial_outputs(&self) -> TcmOutputs {
        self.initial
    }

    fn step(&mut self, inputs: &TcmInputs) -> Result<TcmOutputs, LinkError> {
        self.step += 1;
        let mut frames = self
            .session
            .input_frames(inputs, self.step - 1, self.period_s)?;
        frames.push(self.session.sync_frame(self.step)?);
        self.send(&frames)?;
        self.await_outputs()
    }

    fn take_bus_log(&mut self) -> Vec<String> {
        self.session.take_log()
    }

    fn reports_diagnostics(&self) -> bool {
        self.session.reports_diagnostics()
    }

    fn speaks_uds(&self) -> bool {
        self.session.uds().is_some()
    }

    fn uds(&mut self, request: &[u8]) -> Result<Option<Vec<u8>>, LinkError> {
        let Some(config) = self.session.uds().cloned() else {
            return Err(crate::link::no_uds());
        };
        let t = self.task_time_s();
        let (bus, session) = (&mut self.bus, &mut self.session);
        let answer = self.rt.block_on(
            UdsClient {
                bus,
                config: &config,
            }
            .exchange(request, Addressing::Physical, &mut |f| {
                session.log(t, &[*f])
            }),
        );
        answer.map_err(|e| self.session.uds_error(e))
    }

    fn uds_polling(&self) -> Option<UdsPolling> {
        self.session.uds_polling()
    }

    fn tft_range_c(&self) -> (f64, f64) {
        self.session.tft_range_c()
    }
}
