//! The `[uds]` table of a signal map: where the TCM's diagnostics live on the bus (ISO-TP
//! request and response identifiers, functional address, padding and the flow control the
//! bench asks for), the tester's timeouts (P2, P2*), and whether the bench reads the TCM's
//! DTCs over UDS (a TCM with no bench diagnostics message) and how often.
//!
//! ```toml
//! [uds]
//! request_id = 0x7E1      # physical request, tester to TCM (OBD-II convention for a TCM)
//! response_id = 0x7E9     # TCM to tester
//! functional_id = 0x7DF   # functional request (single frames only)
//! padding = 0xCC          # classic frames filled to 8 with it (CAN FD: the fill up to a CAN FD length)
//! tx_dl = 8               # ISO-TP's TX_DL: 8, or 12..64 for ISO-TP on CAN FD frames
//! block_size = 0          # consecutive frames per flow control the bench asks for (0: all)
//! st_min_ms = 0           # separation the bench asks for between consecutive frames
//! p2_ms = 150             # the tester's wait for the first frame of a response
//! p2_star_ms = 5000       # after a response pending (NRC 0x78)
//! dtcs = "uds"            # "uds": DTCs read over UDS; "message": from outputs.dtc_bits
//! dtc_poll_ms = 100       # how often the bench reads them during a case
//! dtc_status_mask = 0x08  # the status bits that make a DTC "set" (confirmed)
//! limp_home_did = 0x1E04  # a data identifier that reads 1 in limp home (optional)
//! ```

use std::time::Duration;

use serde::Deserialize;

use can_protocol::frame::CanFrame;
use can_protocol::isotp::{self, Padding, ReceiverConfig, StMin, MAX_MESSAGE_LEN};

use crate::toml_source::{Located, SourceText};

/// Where the bench reads the TCM's DTCs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DtcSource {
    /// The map's `outputs.dtc_bits` message.
    Message,
    /// ReadDTCInformation over UDS, polled.
    Uds,
}

/// The validated `[uds]` table.
#[derive(Debug, Clone, PartialEq)]
pub struct UdsConfig {
    pub request_id: u32,
    pub response_id: u32,
    pub functional_id: u32,
    pub extended: bool,
    pub padding: Padding,
    /// ISO-TP's TX_DL: 8 on classic CAN; above 8, every ISO-TP frame goes as CAN FD with
    /// bit rate switch, up to this long.
    pub tx_dl: usize,
    pub block_size: u8,
    pub st_min: StMin,
    pub p2: Duration,
    pub p2_star: Duration,
    /// Whether the bench reads the DTCs over UDS.
    pub dtcs_over_uds: bool,
    pub dtc_poll: Duration,
    /// The status bits that count a DTC as set (ReadDTCInformation's mask).
    pub dtc_status_mask: u8,
    pub limp_home_did: Option<u16>,
}

/// ISO-TP's N_Bs and N_Cr: the longest wait for a flow control and for the next
/// consecutive frame.
pub const N_TIMEOUT: Duration = Duration::from_millis(1000);

impl UdsConfig {
    /// The OBD-II convention for a TCM (0x7E1 / 0x7E9, functional 0x7DF), no padding, P2
    /// 150 ms, P2* 5 s, DTCs over UDS every 100 ms.
    pub fn obd_tcm() -> UdsConfig {
        UdsConfig {
            request_id: 0x7E1,
            response_id: 0x7E9,
            functional_id: 0x7DF,
            extended: false,
            padding: None,
            tx_dl: isotp::CLASSIC_DL,
            block_size: 0,
            st_min: StMin(0),
            p2: Duration::from_millis(150),
            p2_star: Duration::from_millis(5000),
            dtcs_over_uds: true,
            dtc_poll: Duration::from_millis(100),
            dtc_status_mask: can_protocol::uds::status::CONFIRMED,
            limp_home_did: None,
        }
    }

    /// The flow control a receiver at this end sends.
    pub fn receiver(&self) -> ReceiverConfig {
        ReceiverConfig {
            block_size: self.block_size,
            st_min: self.st_min,
            padding: self.padding,
            max_len: MAX_MESSAGE_LEN,
            tx_dl: self.tx_dl,
        }
    }

    /// An ISO-TP frame on `id`: classic with a TX_DL of 8, else CAN FD with bit rate switch.
    pub fn frame(&self, id: u32, data: &[u8]) -> CanFrame {
        let frame = if self.tx_dl > isotp::CLASSIC_DL {
            CanFrame::fd(id, self.extended, data, true)
        } else {
            CanFrame::new(id, self.extended, data)
        };
        frame.expect("identifiers and TX_DL are checked when the map loads")
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawUds {
    request_id: u32,
    response_id: u32,
    #[serde(default)]
    functional_id: Option<u32>,
    #[serde(default)]
    extended: bool,
    #[serde(default)]
    padding: Option<u8>,
    #[serde(default)]
    tx_dl: Option<usize>,
    #[serde(default)]
    block_size: u8,
    #[serde(default)]
    st_min_ms: u8,
    #[serde(default)]
    p2_ms: Option<u64>,
    #[serde(default)]
    p2_star_ms: Option<u64>,
    #[serde(default)]
    dtcs: Option<String>,
    #[serde(default)]
    dtc_poll_ms: Option<u64>,
    #[serde(default)]
    dtc_status_mask: Option<u8>,
    #[serde(default)]
    limp_home_did: Option<u16>,
}

impl RawUds {
    /// Checks the table; `has_dtc_message`: whether the map's outputs carry DTC bits (the
    /// default source then).
    pub(super) fn validate(
        &self,
        src: &SourceText,
        has_dtc_message: bool,
        errors: &mut Vec<Located>,
    ) -> Option<UdsConfig> {
        let before = errors.len();
        let mut err = |key: &str, message: String| {
            let at = src.key_path_offset(&["uds", key]).unwrap_or(0);
            errors.push(src.at(at, format!("uds.{key}: {message}")));
        };
        let limit = if self.extended { 0x1FFF_FFFF } else { 0x7FF };
        let default = UdsConfig::obd_tcm();
        let functional_id = self.functional_id.unwrap_or(default.functional_id);
        for (key, id) in [
            ("request_id", self.request_id),
            ("response_id", self.response_id),
            ("functional_id", functional_id),
        ] {
            if id > limit {
                err(
                    key,
                    format!(
                        "{id:#x} does not fit a{} identifier (at most {limit:#x})",
                        if self.extended {
                            "n extended"
                        } else {
                            " standard"
                        }
                    ),
                );
            }
        }
        if self.request_id == self.response_id {
            err(
                "response_id",
                "the response needs an identifier of its own, not the request's".into(),
            );
        }
        let tx_dl = self.tx_dl.unwrap_or(isotp::CLASSIC_DL);
        if !isotp::is_tx_dl(tx_dl) {
            err(
                "tx_dl",
                format!("{tx_dl}; expected 8 (classic CAN) or a CAN FD length: 12, 16, 20, 24, 32, 48, 64"),
            );
        }
        if self.st_min_ms > 0x7F {
            err(
                "st_min_ms",
                format!("{} ms; ISO-TP carries 0..=127 ms", self.st_min_ms),
            );
        }
        let p2_ms = self.p2_ms.unwrap_or(default.p2.as_millis() as u64);
        let p2_star_ms = self
            .p2_star_ms
            .unwrap_or(default.p2_star.as_millis() as u64);
        if !(1..=60_000).contains(&p2_ms) {
            err("p2_ms", format!("{p2_ms} ms; expected 1..=60000"));
        }
        if !(p2_ms..=600_000).contains(&p2_star_ms) {
            err(
                "p2_star_ms",
                format!("{p2_star_ms} ms; expected at least p2_ms ({p2_ms}) and at most 600000"),
            );
        }
        let dtcs_over_uds = match self.dtcs.as_deref() {
            None => !has_dtc_message,
            Some("uds") => true,
            Some("message") if has_dtc_message => false,
            Some("message") => {
                err(
                    "dtcs",
                    "\"message\" needs outputs.dtc_bits, which this map leaves out".into(),
                );
                false
            }
            Some(other) => {
                err(
                    "dtcs",
                    format!("unknown source \"{other}\"; expected \"uds\" or \"message\""),
                );
                false
            }
        };
        let poll_ms = self
            .dtc_poll_ms
            .unwrap_or(default.dtc_poll.as_millis() as u64);
        if !(10..=60_000).contains(&poll_ms) {
            err("dtc_poll_ms", format!("{poll_ms} ms; expected 10..=60000"));
        }
        let dtc_status_mask = self.dtc_status_mask.unwrap_or(default.dtc_status_mask);
        if dtc_status_mask == 0 {
            err(
                "dtc_status_mask",
                "0 matches no DTC; the usual mask is 0x08 (confirmed)".into(),
            );
        }
        if errors.len() > before {
            return None;
        }
        Some(UdsConfig {
            request_id: self.request_id,
            response_id: self.response_id,
            functional_id,
            extended: self.extended,
            padding: self.padding,
            tx_dl,
            block_size: self.block_size,
            st_min: StMin(self.st_min_ms),
            p2: Duration::from_millis(p2_ms),
            p2_star: Duration::from_millis(p2_star_ms),
            dtcs_over_uds,
            dtc_poll: Duration::from_millis(poll_ms),
            dtc_status_mask,
            limp_home_did: self.limp_home_did,
        })
    }
}
