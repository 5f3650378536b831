//! The reference TCM's UDS (ISO 14229-1) server: what a workshop tester reads of it. Pure:
//! a request's bytes in, the response's bytes out (none for a TesterPresent that asks for
//! none), its DTC statuses kept from the TCM's latched codes every task.
//!
//! - Sessions: default (`0x01`) and extended (`0x03`); P2 50 ms, P2* 5000 ms.
//! - DTCs: the codes of [`crate::diagnostics::DTCS`] as three-byte DTC numbers (P0715 is
//!   `0x071500`). A latched code's status is testFailed, testFailedThisOperationCycle,
//!   pending, confirmed and testFailedSinceLastClear (`0x2F`); one never failed since the
//!   last clear has the two testNotCompleted bits (`0x50`). Extended data record `0x01` is
//!   the occurrence counter (times the code latched since the last clear).
//! - Clearing (`14 FFFFFF`, or one DTC's number) resets the statuses and counters and asks
//!   the TCM to clear its monitors ([`Handled::clear`]): a fault still present latches again
//!   once its debounce time has passed.
//! - Data by identifier: `F187` part number, `F189` software version, `F18C` serial number
//!   (ASCII), and live values `1E00` fluid temperature (1 byte, deg C + 40), `1E01` attained
//!   gear (signed byte, -1 reverse, 0 neutral), `1E02` TISS and `1E03` TOSS (rpm, 2 bytes),
//!   `1E04` limp home (1 byte, 1 in limp home).
//! - Anything else: the negative response of ISO 14229-1 (`11` service, `12` sub-function,
//!   `13` length, `31` out of range).

use can_protocol::uds::{self, status, Nrc, ReadDtc, Request};

use crate::diagnostics::DTCS;

/// What the TCM says it is (DIDs F187, F189, F18C).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Identity {
    pub part_number: String,
    pub software_version: String,
    pub serial_number: String,
}

impl Default for Identity {
    fn default() -> Self {
        Identity {
            part_number: "SB-REF-6AT".into(),
            software_version: concat!("shiftbench-tcm ", env!("CARGO_PKG_VERSION")).into(),
            serial_number: "0000000001".into(),
        }
    }
}

/// The live values the data identifiers report, as of the last task.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Live {
    pub tft_c: f64,
    pub gear: i8,
    pub tiss_rpm: f64,
    pub toss_rpm: f64,
    pub limp_home: bool,
}

pub const DID_PART_NUMBER: u16 = 0xF187;
pub const DID_SOFTWARE_VERSION: u16 = 0xF189;
pub const DID_SERIAL_NUMBER: u16 = 0xF18C;
pub const DID_TFT: u16 = 0x1E00;
pub const DID_GEAR: u16 = 0x1E01;
pub const DID_TISS: u16 = 0x1E02;
pub const DID_TOSS: u16 = 0x1E03;
pub const DID_LIMP_HOME: u16 = 0x1E04;

/// The status bits this server reports.
pub const AVAILABILITY_MASK: u8 = status::TEST_FAILED
    | status::TEST_FAILED_THIS_OPERATION_CYCLE
    | status::PENDING
    | status::CONFIRMED
    | status::TEST_NOT_COMPLETED_SINCE_LAST_CLEAR
    | status::TEST_FAILED_SINCE_LAST_CLEAR
    | status::TEST_NOT_COMPLETED_THIS_OPERATION_CYCLE;
const NOT_COMPLETED: u8 =
    status::TEST_NOT_COMPLETED_SINCE_LAST_CLEAR | status::TEST_NOT_COMPLETED_THIS_OPERATION_CYCLE;
const FAILED: u8 = status::TEST_FAILED
    | status::TEST_FAILED_THIS_OPERATION_CYCLE
    | status::PENDING
    | status::CONFIRMED
    | status::TEST_FAILED_SINCE_LAST_CLEAR;
/// The occurrence counter's extended data record number.
pub const RECORD_OCCURRENCES: u8 = 0x01;

/// A request served.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Handled {
    /// The response (none for a TesterPresent with its suppress bit).
    pub response: Option<Vec<u8>>,
    /// The tester cleared DTCs: the TCM clears its monitors.
    pub clear: bool,
}

/// The server's state.
#[derive(Debug, Clone)]
pub struct UdsServer {
    session: u8,
    status: [u8; DTCS.len()],
    occurrences: [u8; DTCS.len()],
    /// The latched codes at the last update (a new one counts an occurrence).
    latched: u32,
    live: Live,
    identity: Identity,
}

impl Default for UdsServer {
    fn default() -> Self {
        UdsServer::new(Identity::default())
    }
}

impl UdsServer {
    pub fn new(identity: Identity) -> UdsServer {
        UdsServer {
            session: 0x01,
            status: [NOT_COMPLETED; DTCS.len()],
            occurrences: [0; DTCS.len()],
            latched: 0,
            live: Live::default(),
            identity,
        }
    }

    /// The TCM's task: its latched DTC bits and its live values.
    pub fn update(&mut self, latched: u32, live: Live) {
        for i in 0..DTCS.len() {
            if latched & (1 << i) != 0 {
                self.status[i] = (self.status[i] & !NOT_COMPLETED) | FAILED;
                if self.latched & (1 << i) == 0 {
                    self.occurrences[i] = self.occurrences[i].saturating_add(1);
                }
            }
        }
        self.latched = latched;
        self.live = live;
    }

    /// The DTCs and statuses that match `mask`.
    fn matching(&self, mask: u8) -> Vec<(u32, u8)> {
        DTCS.iter()
            .zip(&self.status)
            .filter(|(_, s)| *s & mask & AVAILABILITY_MASK != 0)
            .map(|(d, s)| (contract::dtc::uds_number(d), *s))
            .collect()
    }

    fn index_of(number: u32) -> Option<usize> {
        DTCS.iter()
            .position(|d| contract::dtc::uds_number(d) == number)
    }

    /// Serves one request.
    pub fn handle(&mut self, request: &[u8]) -> Handled {
        let answer = |r: Vec<u8>| Handled {
            response: Some(r),
            clear: false,
        };
        let req = match Request::parse(request) {
            Ok(r) => r,
            Err(refusal) => return answer(refusal.bytes()),
        };
        let sid = request[0];
        let out_of_range = || answer(uds::negative(sid, Nrc::RequestOutOfRange));
        match req {
            Request::SessionControl {
                session: s @ (0x01 | 0x03),
                suppress_response,
            } => {
                self.session = s;
                Handled {
                    response: (!suppress_response).then(|| uds::session_response(s, 50, 5000)),
                    clear: false,
                }
            }
            // A negative response is sent whatever the suppress bit says.
            Request::SessionControl { .. } => {
                answer(uds::negative(sid, Nrc::SubFunctionNotSupported))
            }
            Request::TesterPresent { suppress_response } => Handled {
                response: (!suppress_response).then(uds::tester_present_response),
                clear: false,
            },
            Request::ReadDtc(ReadDtc::NumberByStatusMask(mask)) => {
                let n = self.matching(mask).len() as u16;
                answer(uds::dtc_count_response(AVAILABILITY_MASK, n))
            }
            Request::ReadDtc(ReadDtc::ByStatusMask(mask)) => answer(uds::dtc_list_response(
                AVAILABILITY_MASK,
                &self.matching(mask),
            )),
            Request::ReadDtc(ReadDtc::ExtendedData { dtc, record }) => {
                let Some(i) = Self::index_of(dtc) else {
                    return out_of_range();
                };
                if record != RECORD_OCCURRENCES && record != 0xFF {
                    return out_of_range();
                }
                let records = [(RECORD_OCCURRENCES, vec![self.occurrences[i]])];
                answer(uds::dtc_extended_data_response(
                    dtc,
                    self.status[i],
                    &records,
                ))
            }
            Request::ClearDtc(group) => {
                let which: Vec<usize> = if group == uds::ALL_DTCS {
                    (0..DTCS.len()).collect()
                } else if let Some(i) = Self::index_of(group) {
                    vec![i]
                } else {
                    return out_of_range();
                };
                for i in which {
                    self.status[i] = NOT_COMPLETED;
                    self.occurrences[i] = 0;
                    self.latched &= !(1 << i);
                }
                Handled {
                    response: Some(uds::clear_response()),
                    clear: true,
                }
            }
            Request::ReadDataById(dids) => {
                let mut values = Vec::new();
                for did in dids {
                    let Some(data) = self.data(did) else {
                        return out_of_range();
                    };
                    values.push((did, data));
                }
                answer(uds::data_response(&values))
            }
        }
    }

    /// One data identifier's bytes.
    fn data(&self, did: u16) -> Option<Vec<u8>> {
        let rpm = |v: f64| {
            (v.round().clamp(0.0, 65535.0) as u16)
                .to_be_bytes()
                .to_vec()
        };
        Some(match did {
            DID_PART_NUMBER => self.identity.part_number.as_bytes().to_vec(),
            DID_SOFTWARE_VERSION => self.identity.software_version.as_bytes().to_vec(),
            DID_SERIAL_NUMBER => self.identity.serial_number.as_bytes().to_vec(),
            DID_TFT => vec![(self.live.tft_c.round() + 40.0).clamp(0.0, 255.0) as u8],
            DID_GEAR => vec![self.live.gear as u8],
            DID_TISS => rpm(self.live.tiss_rpm),
            DID_TOSS => rpm(self.live.toss_rpm),
            DID_LIMP_HOME => vec![u8::from(self.live.limp_home)],
            _ => return None,
        })
    }

    /// The active diagnostic session.
    pub fn session(&self) -> u8 {
        self.session
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnostics::bit_of;

    fn response(s: &mut UdsServer, req: &[u8]) -> Vec<u8> {
        s.handle(req).response.expect("a response")
    }

    #[test]
    fn a_latched_code_is_reported_with_its_status_and_occurrences_and_clearing_resets_it() {
        let mut s = UdsServer::default();
        assert_eq!(
            response(&mut s, &[0x19, 0x01, 0x08]),
            [0x59, 0x01, 0x7F, 0x01, 0, 0]
        );
        let p0715 = 1 << bit_of("P0715").unwrap();
        s.update(p0715, Live::default());
        s.update(p0715, Live::default());
        assert_eq!(
            response(&mut s, &[0x19, 0x02, 0x08]),
            [0x59, 0x02, 0x7F, 0x07, 0x15, 0x00, 0x2F]
        );
        assert_eq!(
            response(&mut s, &[0x19, 0x06, 0x07, 0x15, 0x00, 0x01]),
            [0x59, 0x06, 0x07, 0x15, 0x00, 0x2F, 0x01, 1]
        );
        // Every code not failed since the last clear says so.
        let all = response(&mut s, &[0x19, 0x02, 0x10]);
        assert_eq!((all.len() - 3) / 4, DTCS.len() - 1);
        let h = s.handle(&[0x14, 0xFF, 0xFF, 0xFF]);
        assert_eq!((h.response, h.clear), (Some(vec![0x54]), true));
        assert_eq!(
            response(&mut s, &[0x19, 0x01, 0x08]),
            [0x59, 0x01, 0x7F, 0x01, 0, 0]
        );
        // The fault returns: a second occurrence counted from the clear.
        s.update(p0715, Live::default());
        assert_eq!(
            response(&mut s, &[0x19, 0x06, 0x07, 0x15, 0x00, 0xFF]),
            [0x59, 0x06, 0x07, 0x15, 0x00, 0x2F, 0x01, 1]
        );
    }

    #[test]
    fn identity_and_live_values_are_read_by_identifier() {
        let mut s = UdsServer::default();
        s.update(
            0,
            Live {
                tft_c: 85.4,
                gear: 3,
                tiss_rpm: 2100.4,
                toss_rpm: 1166.6,
                limp_home: true,
            },
        );
        let r = response(&mut s, &[0x22, 0xF1, 0x87]);
        assert_eq!(&r[..3], [0x62, 0xF1, 0x87]);
        assert_eq!(&r[3..], b"SB-REF-6AT");
        assert_eq!(
            response(&mut s, &[0x22, 0x1E, 0x00, 0x1E, 0x01, 0x1E, 0x02]),
            [0x62, 0x1E, 0x00, 125, 0x1E, 0x01, 3, 0x1E, 0x02, 0x08, 0x34]
        );
        assert_eq!(response(&mut s, &[0x22, 0x1E, 0x04]), [0x62, 0x1E, 0x04, 1]);
        assert_eq!(response(&mut s, &[0x22, 0x12, 0x34]), [0x7F, 0x22, 0x31]);
    }

    #[test]
    fn sessions_tester_present_and_refusals() {
        let mut s = UdsServer::default();
        assert_eq!(
            response(&mut s, &[0x10, 0x03]),
            [0x50, 0x03, 0, 50, 0x01, 0xF4]
        );
        assert_eq!(s.session(), 3);
        assert_eq!(response(&mut s, &[0x10, 0x02]), [0x7F, 0x10, 0x12]);
        assert_eq!(response(&mut s, &[0x10, 0x82]), [0x7F, 0x10, 0x12]);
        assert_eq!(s.handle(&[0x10, 0x81]).response, None);
        assert_eq!(s.session(), 1);
        assert_eq!(s.handle(&[0x3E, 0x80]).response, None);
        assert_eq!(response(&mut s, &[0x3E, 0x00]), [0x7E, 0x00]);
        assert_eq!(response(&mut s, &[0x27, 0x01]), [0x7F, 0x27, 0x11]);
        assert_eq!(
            response(&mut s, &[0x19, 0x06, 0x01, 0x02, 0x03, 0x01]),
            [0x7F, 0x19, 0x31]
        );
        assert_eq!(
            response(&mut s, &[0x19, 0x06, 0x07, 0x15, 0x00, 0x05]),
            [0x7F, 0x19, 0x31]
        );
        assert_eq!(
            response(&mut s, &[0x14, 0x01, 0x02, 0x03]),
            [0x7F, 0x14, 0x31]
        );
        assert_eq!(response(&mut s, &[0x22]), [0x7F, 0x22, 0x13]);
    }
}
