//! The bench as a UDS tester on a bus: one request out over ISO-TP (a single frame, or a
//! first frame, the TCM's flow control and consecutive frames at its STmin), its response in
//! (the bench's flow control after a first frame), with the tester's timeouts: P2 for the
//! first frame of a response, P2* after a "response pending" (NRC 0x78), N_Bs for a flow
//! control and N_Cr for the next consecutive frame. Every frame sent or received is handed
//! to the caller's log; frames of other identifiers are logged and otherwise left alone.

use std::time::Duration;

use can_protocol::frame::CanFrame;
use can_protocol::isotp::{IsoTpError, Received, Receiver, Sender, CLASSIC_DL, MAX_SINGLE_LEN};
use can_protocol::uds::{sid, Nrc};
use tokio::time::Instant;

use super::uds_map::{UdsConfig, N_TIMEOUT};
use crate::transport::{Transport, TransportError};

/// Which address a request goes to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Addressing {
    /// The TCM's own request identifier.
    Physical,
    /// The functional identifier every ECU listens to (single frames only).
    Functional,
}

/// Why an exchange failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum UdsError {
    #[error("no response within P2 = {} ms", .0.as_millis())]
    P2(Duration),
    #[error("no response within P2* = {} ms after the TCM said response pending", .0.as_millis())]
    P2Star(Duration),
    #[error("no flow control within N_Bs = {} ms after the first frame", N_TIMEOUT.as_millis())]
    FlowControl,
    #[error("the next consecutive frame did not come within N_Cr = {} ms", N_TIMEOUT.as_millis())]
    Consecutive,
    #[error("ISO-TP: {0}")]
    IsoTp(#[from] IsoTpError),
    #[error(
        "a functional request goes in one single frame, at most {max} bytes; this one has {len}"
    )]
    FunctionalTooLong { len: usize, max: usize },
    #[error(transparent)]
    Bus(#[from] TransportError),
}

/// Whether a request asks for no positive response (its sub-function's bit 7, for the
/// services that have a sub-function).
pub fn suppresses_response(request: &[u8]) -> bool {
    const WITH_SUB_FUNCTION: [u8; 9] = [0x10, 0x11, 0x19, 0x27, 0x28, 0x31, 0x3E, 0x85, 0x87];
    match request {
        [s, sub, ..] => WITH_SUB_FUNCTION.contains(s) && sub & 0x80 != 0,
        _ => false,
    }
}

/// Whether `response` is "response pending" (`7F SID 78`).
fn is_pending(response: &[u8]) -> bool {
    matches!(response, [sid::NEGATIVE_RESPONSE, _, n] if *n == Nrc::ResponsePending as u8)
}

/// The longest request one single frame carries at `tx_dl` (7 on classic CAN; on CAN FD the
/// frame less the escape's two bytes).
fn functional_max(tx_dl: usize) -> usize {
    if tx_dl > CLASSIC_DL {
        tx_dl - 2
    } else {
        MAX_SINGLE_LEN
    }
}

/// One tester on one bus.
pub struct UdsClient<'a> {
    pub bus: &'a mut Transport,
    pub config: &'a UdsConfig,
}

impl UdsClient<'_> {
    async fn send(
        &mut self,
        frames: &[CanFrame],
        separation: Duration,
        log: &mut dyn FnMut(&CanFrame),
    ) -> Result<(), UdsError> {
        for (k, f) in frames.iter().enumerate() {
            if k > 0 && !separation.is_zero() {
                tokio::time::sleep(separation).await;
            }
            log(f);
            self.bus.send_all(std::slice::from_ref(f)).await?;
        }
        Ok(())
    }

    /// The next frame from the TCM's response identifier before `deadline` (`None` when it
    /// passes); other frames are logged and skipped.
    async fn next_from_tcm(
        &mut self,
        deadline: Instant,
        log: &mut dyn FnMut(&CanFrame),
    ) -> Result<Option<CanFrame>, UdsError> {
        loop {
            let Ok(got) = tokio::time::timeout_at(deadline, self.bus.frame()).await else {
                return Ok(None);
            };
            let f = got?;
            log(&f);
            if f.id() == self.config.response_id && f.is_extended() == self.config.extended {
                return Ok(Some(f));
            }
        }
    }

    /// Sends `request` and returns the TCM's response (`None`: a request that suppressed
    /// its positive response and got none within P2).
    pub async fn exchange(
        &mut self,
        request: &[u8],
        addressing: Addressing,
        log: &mut dyn FnMut(&CanFrame),
    ) -> Result<Option<Vec<u8>>, UdsError> {
        let cfg = self.config.clone();
        let id = match addressing {
            Addressing::Physical => cfg.request_id,
            Addressing::Functional if request.len() > functional_max(cfg.tx_dl) => {
                return Err(UdsError::FunctionalTooLong {
                    len: request.len(),
                    max: functional_max(cfg.tx_dl),
                })
            }
            Addressing::Functional => cfg.functional_id,
        };
        let (mut sender, mut step) = Sender::start_on(request, cfg.padding, cfg.tx_dl)?;
        loop {
            let frames: Vec<CanFrame> = step.frames.iter().map(|d| cfg.frame(id, d)).collect();
            self.send(&frames, step.separation, log).await?;
            if !step.await_flow_control {
                break;
            }
            let deadline = Instant::now() + N_TIMEOUT;
            let fc = self
                .next_from_tcm(deadline, log)
                .await?
                .ok_or(UdsError::FlowControl)?;
            step = sender.flow_control(fc.data())?;
        }
        self.response(&cfg, suppresses_response(request), log).await
    }

    async fn response(
        &mut self,
        cfg: &UdsConfig,
        suppressed: bool,
        log: &mut dyn FnMut(&CanFrame),
    ) -> Result<Option<Vec<u8>>, UdsError> {
        let mut receiver = Receiver::new(cfg.receiver());
        let mut deadline = Instant::now() + cfg.p2;
        let mut pending = false;
        loop {
            let Some(f) = self.next_from_tcm(deadline, log).await? else {
                return match () {
                    _ if receiver.is_receiving() => Err(UdsError::Consecutive),
                    _ if pending => Err(UdsError::P2Star(cfg.p2_star)),
                    _ if suppressed => Ok(None),
                    _ => Err(UdsError::P2(cfg.p2)),
                };
            };
            match receiver.frame(f.data())? {
                Received::Nothing => deadline = Instant::now() + N_TIMEOUT,
                Received::FlowControl(fc) => {
                    let frame = cfg.frame(cfg.request_id, &fc);
                    self.send(&[frame], Duration::ZERO, log).await?;
                    deadline = Instant::now() + N_TIMEOUT;
                }
                Received::Message(m) if is_pending(&m) => {
                    pending = true;
                    deadline = Instant::now() + cfg.p2_star;
                }
                Received::Message(m) => return Ok(Some(m)),
            }
        }
    }
}

/// Opens `address`, sends one request and returns its response (for a person at the bench:
/// `shiftbench uds`).
pub async fn request_once(
    address: &crate::transport::BusAddress,
    config: &UdsConfig,
    request: &[u8],
    addressing: Addressing,
    log: &mut dyn FnMut(&CanFrame),
) -> Result<Option<Vec<u8>>, UdsError> {
    let mut bus = Transport::open(address, Duration::from_secs(5)).await?;
    UdsClient {
        bus: &mut bus,
        config,
    }
    .exchange(request, addressing, log)
    .await
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_suppress_bit_is_read_only_where_a_sub_function_carries_it() {
        assert!(suppresses_response(&[0x3E, 0x80]));
        assert!(suppresses_response(&[0x10, 0x83]));
        assert!(!suppresses_response(&[0x3E, 0x00]));
        assert!(!suppresses_response(&[0x22, 0xF1, 0x89]), "0x22 has none");
        assert!(!suppresses_response(&[0x14, 0xFF, 0xFF, 0xFF]));
        assert!(is_pending(&[0x7F, 0x19, 0x78]));
        assert!(!is_pending(&[0x7F, 0x19, 0x31]));
    }
}
