//! The bench's diagnostic tester in the loop: after a TCM task it sends the UDS request a
//! timeline asked for (`uds = "clear_dtcs"`, `"read_dtcs"`), and for a TCM whose DTCs reach
//! the bench only over UDS ([`TcmLink::uds_polling`]) it reads them every poll period
//! (ReadDTCInformation `19 02` with the map's status mask, and the limp-home identifier if
//! there is one) and puts what it read into the outputs the trace records, so the DTC checks
//! judge what a tester saw, when it saw it. A refused or garbled response fails the case.

use can_protocol::uds::{self, sid};
use contract::io::TcmOutputs;

use crate::case::model::UdsAction;
use crate::link::{uds_reading, LinkError, TcmLink, UdsPolling};

/// The tester's state over one run.
#[derive(Debug, Clone)]
pub struct Tester {
    polling: Option<UdsPolling>,
    next_poll_s: f64,
    /// The DTC bits and limp home it read last.
    read: Option<(u32, bool)>,
}

/// ClearDiagnosticInformation of every DTC.
const CLEAR_ALL: [u8; 4] = [sid::CLEAR_DIAGNOSTIC_INFORMATION, 0xFF, 0xFF, 0xFF];

impl Tester {
    pub fn new(link: &dyn TcmLink) -> Tester {
        Tester {
            polling: link.uds_polling(),
            next_poll_s: 0.0,
            read: None,
        }
    }

    /// After the task at `time_s`: the timeline's request, a poll when one is due, and the
    /// latest reading into `outputs`.
    pub fn after_task(
        &mut self,
        time_s: f64,
        link: &mut dyn TcmLink,
        action: Option<UdsAction>,
        outputs: &mut TcmOutputs,
    ) -> Result<(), LinkError> {
        let mut read_now = false;
        match action {
            Some(UdsAction::ClearDtcs) => {
                positive(link, &CLEAR_ALL, "ClearDiagnosticInformation")?;
                read_now = true;
            }
            Some(UdsAction::ReadDtcs) => read_now = true,
            None => {}
        }
        let Some(p) = self.polling else {
            if read_now {
                let confirmed = uds_reading::Reading {
                    status_mask: uds::status::CONFIRMED,
                    limp_home_did: None,
                };
                read(link, confirmed)?;
            }
            return Ok(());
        };
        if read_now || time_s + 1e-9 >= self.next_poll_s {
            self.read = Some(read(link, p.reading())?);
            while self.next_poll_s <= time_s + 1e-9 {
                self.next_poll_s += p.period_s;
            }
        }
        self.overlay(outputs);
        Ok(())
    }

    /// Puts the latest reading into `outputs` (a TCM polled over UDS; else nothing).
    pub fn overlay(&self, outputs: &mut TcmOutputs) {
        let (Some(p), Some((bits, limp))) = (self.polling, self.read) else {
            return;
        };
        outputs.dtc_bits = bits;
        if p.limp_home_did.is_some() {
            outputs.limp_home = limp;
        }
    }
}

/// What the TCM says it is, read by identifier before a case (ReadDataByIdentifier F187
/// part number, F189 software version, F18C serial number): `part SB-REF-6AT, software
/// shiftbench-tcm 0.1.0, serial 0000000001`, with what it does not answer left out; `None`
/// for a link without UDS or a TCM that answers none of them.
pub fn read_identity(link: &mut dyn TcmLink) -> Option<String> {
    if !link.speaks_uds() {
        return None;
    }
    let parts: Vec<String> = [
        (0xF187u16, "part"),
        (0xF189, "software"),
        (0xF18C, "serial"),
    ]
    .iter()
    .filter_map(|&(did, what)| {
        let [hi, lo] = did.to_be_bytes();
        let r = positive(link, &[sid::READ_DATA_BY_IDENTIFIER, hi, lo], "").ok()?;
        let value = r
            .get(3..)
            .filter(|v| r[1..3] == [hi, lo] && !v.is_empty())?;
        let text: String = String::from_utf8_lossy(value)
            .chars()
            .map(|c| if c.is_control() { '?' } else { c })
            .collect();
        Some(format!("{what} {}", text.trim()))
    })
    .collect();
    (!parts.is_empty()).then(|| parts.join(", "))
}

/// The positive response to `request`, or the error that says why there is none.
fn positive(link: &mut dyn TcmLink, request: &[u8], service: &str) -> Result<Vec<u8>, LinkError> {
    let got = link.uds(request)?;
    uds_reading::positive(request, got.as_deref())
        .map(<[u8]>::to_vec)
        .map_err(|why| protocol(service, why))
}

fn protocol(service: &str, why: String) -> LinkError {
    LinkError::Protocol(format!("UDS {service}: {why}"))
}

/// `reading`'s DTC bits and limp home, its requests sent over `link` one after another.
fn read(link: &mut dyn TcmLink, reading: uds_reading::Reading) -> Result<(u32, bool), LinkError> {
    let mut answers = Vec::new();
    for (service, request) in reading.requests() {
        answers.push(positive(link, &request, service)?);
    }
    reading.decode(&answers).map_err(LinkError::Protocol)
}
