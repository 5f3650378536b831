//! A TCM's UDS endpoint on the bus, as `shiftbench tcm` serves it: requests put together
//! from ISO-TP frames on the physical request identifier (single and multi-frame, the
//! endpoint's flow control after a first frame) and on the functional one (single frames),
//! each served by the caller, the response cut into frames on the response identifier (a
//! long one waits for the tester's flow control, then goes out at its STmin). Pure: frames
//! in, frames out with the separation to keep; the caller owns the bus and the clock.

use std::time::Duration;

use can_protocol::frame::CanFrame;
use can_protocol::isotp::{Received, Receiver, Sender};

use super::uds_map::UdsConfig;

/// Frames to send, in order, at least `separation` apart.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Outgoing {
    pub frames: Vec<CanFrame>,
    pub separation: Duration,
}

/// The endpoint's state: a request being received, a response being sent.
pub struct UdsEndpoint {
    config: UdsConfig,
    physical: Receiver,
    functional: Receiver,
    sending: Option<Sender>,
}

impl UdsEndpoint {
    pub fn new(config: UdsConfig) -> UdsEndpoint {
        UdsEndpoint {
            physical: Receiver::new(config.receiver()),
            functional: Receiver::new(config.receiver()),
            config,
            sending: None,
        }
    }

    fn frames(&self, data: Vec<Vec<u8>>) -> Vec<CanFrame> {
        data.iter()
            .map(|d| self.config.frame(self.config.response_id, d))
            .collect()
    }

    /// Whether `frame` is addressed to this endpoint.
    pub fn is_for_me(&self, frame: &CanFrame) -> bool {
        frame.is_extended() == self.config.extended
            && (frame.id() == self.config.request_id || frame.id() == self.config.functional_id)
    }

    /// Takes one frame; a whole request is served by `serve` (its response, or none). A
    /// frame that breaks ISO-TP is dropped, as a server does: the tester's timeout reports it.
    pub fn frame(
        &mut self,
        frame: &CanFrame,
        serve: &mut dyn FnMut(&[u8]) -> Option<Vec<u8>>,
    ) -> Outgoing {
        if !self.is_for_me(frame) {
            return Outgoing::default();
        }
        let data = frame.data();
        let functional = frame.id() == self.config.functional_id;
        if !functional && data.first().is_some_and(|p| p >> 4 == 3) {
            // The tester's flow control for the response under way.
            let Some(sender) = self.sending.as_mut() else {
                return Outgoing::default();
            };
            let Ok(step) = sender.flow_control(data) else {
                self.sending = None;
                return Outgoing::default();
            };
            if sender.is_done() {
                self.sending = None;
            }
            return Outgoing {
                frames: self.frames(step.frames),
                separation: step.separation,
            };
        }
        let receiver = if functional {
            if data.first().is_some_and(|p| p >> 4 != 0) {
                return Outgoing::default();
            }
            &mut self.functional
        } else {
            &mut self.physical
        };
        match receiver.frame(data) {
            Ok(Received::Message(request)) => {
                let Some(response) = serve(&request) else {
                    return Outgoing::default();
                };
                match Sender::start_on(&response, self.config.padding, self.config.tx_dl) {
                    Ok((sender, step)) => {
                        self.sending = (!sender.is_done()).then_some(sender);
                        Outgoing {
                            frames: self.frames(step.frames),
                            separation: step.separation,
                        }
                    }
                    Err(_) => Outgoing::default(),
                }
            }
            Ok(Received::FlowControl(fc)) => Outgoing {
                frames: self.frames(vec![fc]),
                separation: Duration::ZERO,
            },
            Ok(Received::Nothing) | Err(_) => Outgoing::default(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn f(id: u32, data: &[u8]) -> CanFrame {
        CanFrame::new(id, false, data).unwrap()
    }

    #[test]
    fn a_long_response_waits_for_the_testers_flow_control() {
        let mut e = UdsEndpoint::new(UdsConfig::obd_tcm());
        let mut serve = |req: &[u8]| {
            assert_eq!(req, [0x22, 0xF1, 0x89]);
            Some([&[0x62, 0xF1, 0x89][..], &[b'v'; 20]].concat())
        };
        let out = e.frame(&f(0x7E1, &[0x03, 0x22, 0xF1, 0x89]), &mut serve);
        assert_eq!(out.frames.len(), 1);
        assert_eq!(out.frames[0].id(), 0x7E9);
        assert_eq!(&out.frames[0].data()[..2], [0x10, 23]);
        let out = e.frame(&f(0x7E1, &[0x30, 0x00, 0x05]), &mut serve);
        assert_eq!(
            out.frames.len(),
            3,
            "23 bytes: 6 in the FF, 7 + 7 + 3 in CFs"
        );
        assert_eq!(out.separation, Duration::from_millis(5));
        assert_eq!(out.frames[2].data()[0], 0x23);
        assert!(
            e.frame(&f(0x7E1, &[0x30, 0, 0]), &mut serve)
                .frames
                .is_empty(),
            "a flow control after the response is ignored"
        );
    }

    #[test]
    fn functional_requests_are_single_frames_and_other_ids_are_not_served() {
        let mut e = UdsEndpoint::new(UdsConfig::obd_tcm());
        let mut served = 0;
        let mut serve = |_: &[u8]| {
            served += 1;
            Some(vec![0x7E, 0x00])
        };
        let out = e.frame(&f(0x7DF, &[0x02, 0x3E, 0x00]), &mut serve);
        assert_eq!(out.frames[0].data(), [0x02, 0x7E, 0x00]);
        assert!(e
            .frame(&f(0x7DF, &[0x10, 0x08, 1, 2, 3, 4, 5, 6]), &mut serve)
            .frames
            .is_empty());
        assert!(e
            .frame(&f(0x7E0, &[0x02, 0x3E, 0x00]), &mut serve)
            .frames
            .is_empty());
        assert_eq!(served, 1);
    }
}
