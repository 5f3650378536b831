//! One conversation of the bench with a TCM over a bus, whatever keeps the time: the frames
//! the bench sends (inputs, SYNC, reset, each protected message with its rolling counter and
//! CRC), what it accepts back (every output message E2E-checked against the last counter it
//! saw, then kept as the latest of its kind), the outputs decoded from those, and the candump
//! log of both directions. The lockstep link ([`super::lockstep`]) and the real-time link
//! ([`super::realtime`]) differ only in when they send, how long they wait, and which clock
//! stamps the log.

use std::collections::{HashMap, HashSet};
use std::sync::Arc;

use can_protocol::candump::format_line;
use can_protocol::frame::CanFrame;
use contract::io::{Lever, TcmInputs, TcmOutputs};

use super::frames::{
    check_from_tcm, decode_outputs, decode_reset, due_at_task, output_messages, Encoder, Latest,
};
use super::signal_map::SignalMap;
use super::uds_map::UdsConfig;
use crate::link::{LinkError, UdsPolling};
use crate::transport::BusAddress;

/// A message on the bus: (identifier, extended).
pub type MessageKey = (u32, bool);

/// The bench's side of one bus conversation.
pub struct BusSession {
    map: Arc<SignalMap>,
    address: BusAddress,
    enc: Encoder,
    outputs: HashSet<MessageKey>,
    latest: Latest,
    counters: HashMap<MessageKey, u8>,
    log: Vec<String>,
}

impl BusSession {
    pub fn new(address: &BusAddress, map: Arc<SignalMap>) -> BusSession {
        BusSession {
            outputs: output_messages(&map),
            map,
            address: address.clone(),
            enc: Encoder::default(),
            latest: Latest::new(),
            counters: HashMap::new(),
            log: Vec::new(),
        }
    }

    pub fn address(&self) -> &BusAddress {
        &self.address
    }

    /// The messages that carry the TCM's outputs.
    pub fn output_keys(&self) -> &HashSet<MessageKey> {
        &self.outputs
    }

    /// "TCM not responding on <bus>".
    pub fn not_responding(&self) -> LinkError {
        LinkError::NotResponding {
            bus: self.address.to_string(),
        }
    }

    /// Whether the map has the bench's reset message.
    pub fn has_reset(&self) -> bool {
        self.map.reset.is_some()
    }

    /// The reset frame that restarts the TCM in `lever` and `gear`.
    pub fn reset_frame(&mut self, lever: Lever, gear: i8) -> Result<CanFrame, LinkError> {
        self.enc
            .reset(&self.map, lever, gear)
            .map_err(LinkError::from)
    }

    /// The input messages due at task `task` (0 the first: all of them), each at its DBC
    /// cycle time for a TCM running every `period_s`.
    pub fn input_frames(
        &mut self,
        inputs: &TcmInputs,
        task: u64,
        period_s: f64,
    ) -> Result<Vec<CanFrame>, LinkError> {
        let due = |m: &can_protocol::database::MessageDef| due_at_task(m, task, period_s);
        self.enc
            .inputs_due(&self.map, inputs, &due)
            .map_err(LinkError::from)
    }

    /// The lockstep SYNC frame of task `step`.
    pub fn sync_frame(&mut self, step: u64) -> Result<CanFrame, LinkError> {
        self.enc.sync(&self.map, step).map_err(LinkError::from)
    }

    /// Whether `frame` is the bench's reset message.
    pub fn is_reset(&self, frame: &CanFrame) -> bool {
        decode_reset(&self.map, frame).is_some()
    }

    /// Logs frames the bench sent (or received) at `time_s`.
    pub fn log(&mut self, time_s: f64, frames: &[CanFrame]) {
        let iface = self.address.interface();
        self.log
            .extend(frames.iter().map(|f| format_line(time_s, iface, f)));
    }

    /// A frame from the bus at `time_s`: logged; an output message is E2E-checked (its
    /// counter against the last one seen when `check_counter`) and kept. Returns the
    /// message's key when it was an output message and passed.
    pub fn receive(
        &mut self,
        time_s: f64,
        frame: CanFrame,
        check_counter: bool,
    ) -> Result<Option<MessageKey>, LinkError> {
        self.log(time_s, &[frame]);
        let key = (frame.id(), frame.is_extended());
        if !self.outputs.contains(&key) {
            return Ok(None);
        }
        let prev = self.counters.get(&key).copied().filter(|_| check_counter);
        if let Some(c) = check_from_tcm(&self.map, &frame, prev).map_err(LinkError::from)? {
            self.counters.insert(key, c);
        }
        self.latest.insert(key, frame);
        Ok(Some(key))
    }

    /// Forgets what the TCM sent before a reset (its counters start over).
    pub fn forget(&mut self) {
        self.latest.clear();
        self.counters.clear();
    }

    /// The TCM's outputs from the latest output frames.
    pub fn outputs(&self) -> Result<TcmOutputs, LinkError> {
        decode_outputs(&self.map, &self.latest).map_err(LinkError::from)
    }

    /// The log so far, taken out of the session.
    pub fn take_log(&mut self) -> Vec<String> {
        std::mem::take(&mut self.log)
    }

    /// Whether the TCM's DTCs and limp home reach the bench: in the map's output messages,
    /// or over UDS (DTCs by ReadDTCInformation, limp home by its data identifier).
    pub fn reports_diagnostics(&self) -> bool {
        let o = &self.map.outputs;
        let polled = self.uds_polling();
        let dtcs = o.dtc_bits.is_some() || polled.is_some();
        let limp = o.limp_home.is_some() || polled.is_some_and(|p| p.limp_home_did.is_some());
        dtcs && limp
    }

    /// The map's UDS table, if it has one.
    pub fn uds(&self) -> Option<&UdsConfig> {
        self.map.uds.as_ref()
    }

    /// How the bench reads the DTCs over UDS, when the map says it does.
    pub fn uds_polling(&self) -> Option<UdsPolling> {
        let u = self.map.uds.as_ref().filter(|u| u.dtcs_over_uds)?;
        Some(UdsPolling {
            period_s: u.dtc_poll.as_secs_f64(),
            status_mask: u.dtc_status_mask,
            limp_home_did: u.limp_home_did,
        })
    }

    /// The error of a failed UDS exchange on this bus.
    pub fn uds_error(&self, error: impl std::fmt::Display) -> LinkError {
        LinkError::Uds {
            bus: self.address.to_string(),
            error: error.to_string(),
        }
    }

    /// The fluid temperatures the map's TFT sensor curve can carry.
    pub fn tft_range_c(&self) -> (f64, f64) {
        self.map.inputs.tft_sensor.range_c()
    }
}
