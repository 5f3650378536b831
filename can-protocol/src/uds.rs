//! UDS (ISO 14229-1) messages as bytes, the part a TCM and a tester exchange over ISO-TP for
//! diagnostics: requests parsed (with the negative response code a server answers a bad one
//! with), responses built and read back. No I/O, no server state.
//!
//! | service | request | positive response |
//! |---|---|---|
//! | DiagnosticSessionControl `0x10` | `10 SS` (`SS + 0x80`: no positive response wanted) | `50 SS P2(ms, 2 bytes) P2*(10 ms, 2 bytes)` |
//! | TesterPresent `0x3E` | `3E 00` (`3E 80`: no response wanted) | `7E 00` |
//! | ReadDTCInformation `0x19` | `19 01 MASK`, `19 02 MASK`, `19 06 DTC(3) RECORD` | `59 01 AVAIL FORMAT COUNT(2)`, `59 02 AVAIL (DTC(3) STATUS)*`, `59 06 DTC(3) STATUS (RECORD DATA)*` |
//! | ClearDiagnosticInformation `0x14` | `14 GROUP(3)` | `54` |
//! | ReadDataByIdentifier `0x22` | `22 (DID(2))+` | `62 (DID(2) DATA)+` |
//!
//! A negative response is `7F SID NRC`. DTC numbers are three bytes: the two-byte OBD-II code
//! (P0715: `P` = 00, `0`, `715`) and a failure-type byte, 0 here: P0715 is `0x071500`
//! ([`dtc_number`], [`dtc_code`]), as udsoncan prints it (`P0715-00`).

/// Service identifiers.
pub mod sid {
    pub const DIAGNOSTIC_SESSION_CONTROL: u8 = 0x10;
    pub const CLEAR_DIAGNOSTIC_INFORMATION: u8 = 0x14;
    pub const READ_DTC_INFORMATION: u8 = 0x19;
    pub const READ_DATA_BY_IDENTIFIER: u8 = 0x22;
    pub const TESTER_PRESENT: u8 = 0x3E;
    /// The first byte of a negative response.
    pub const NEGATIVE_RESPONSE: u8 = 0x7F;
}

/// Negative response codes a server answers with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Nrc {
    ServiceNotSupported = 0x11,
    SubFunctionNotSupported = 0x12,
    IncorrectMessageLengthOrInvalidFormat = 0x13,
    ConditionsNotCorrect = 0x22,
    RequestOutOfRange = 0x31,
    /// ResponsePending: the answer comes later, within P2* instead of P2.
    ResponsePending = 0x78,
    ServiceNotSupportedInActiveSession = 0x7F,
}

impl Nrc {
    pub fn from_byte(b: u8) -> Option<Nrc> {
        Some(match b {
            0x11 => Nrc::ServiceNotSupported,
            0x12 => Nrc::SubFunctionNotSupported,
            0x13 => Nrc::IncorrectMessageLengthOrInvalidFormat,
            0x22 => Nrc::ConditionsNotCorrect,
            0x31 => Nrc::RequestOutOfRange,
            0x78 => Nrc::ResponsePending,
            0x7F => Nrc::ServiceNotSupportedInActiveSession,
            _ => return None,
        })
    }
}

/// The bits of a DTC's status byte (ISO 14229-1 D.2).
pub mod status {
    pub const TEST_FAILED: u8 = 0x01;
    pub const TEST_FAILED_THIS_OPERATION_CYCLE: u8 = 0x02;
    pub const PENDING: u8 = 0x04;
    pub const CONFIRMED: u8 = 0x08;
    pub const TEST_NOT_COMPLETED_SINCE_LAST_CLEAR: u8 = 0x10;
    pub const TEST_FAILED_SINCE_LAST_CLEAR: u8 = 0x20;
    pub const TEST_NOT_COMPLETED_THIS_OPERATION_CYCLE: u8 = 0x40;
    pub const WARNING_INDICATOR_REQUESTED: u8 = 0x80;

    /// The ISO 14229-1 names of the bits set in `byte`, lowest bit first.
    pub fn names(byte: u8) -> Vec<&'static str> {
        const NAMES: [&str; 8] = [
            "testFailed",
            "testFailedThisOperationCycle",
            "pendingDTC",
            "confirmedDTC",
            "testNotCompletedSinceLastClear",
            "testFailedSinceLastClear",
            "testNotCompletedThisOperationCycle",
            "warningIndicatorRequested",
        ];
        (0..8)
            .filter(|i| byte & (1 << i) != 0)
            .map(|i| NAMES[i])
            .collect()
    }
}

/// The DTC format identifier of a `59 01` response: ISO 14229-1 DTC format.
pub const DTC_FORMAT_ISO14229_1: u8 = 0x01;
/// The group of all DTCs in ClearDiagnosticInformation.
pub const ALL_DTCS: u32 = 0xFF_FFFF;

/// The three-byte DTC number of an OBD-II code such as `P0715` (failure type 0).
pub fn dtc_number(code: &str) -> Result<u32, String> {
    let b = code.as_bytes();
    let system = match b.first() {
        Some(b'P') => 0u32,
        Some(b'C') => 1,
        Some(b'B') => 2,
        Some(b'U') => 3,
        _ => return Err(format!("`{code}`: a DTC starts with P, C, B or U")),
    };
    if b.len() != 5 || !b[1].is_ascii_digit() || b[1] > b'3' {
        return Err(format!(
            "`{code}`: expected a letter, a digit 0-3 and three hex digits (P0715)"
        ));
    }
    let rest = u32::from_str_radix(&code[2..], 16)
        .map_err(|_| format!("`{code}`: the last three characters must be hex digits"))?;
    let two = (system << 14) | (u32::from(b[1] - b'0') << 12) | rest;
    Ok(two << 8)
}

/// The OBD-II code of a three-byte DTC number (its failure-type byte not shown).
pub fn dtc_code(number: u32) -> String {
    let two = (number >> 8) & 0xFFFF;
    let letter = ['P', 'C', 'B', 'U'][(two >> 14) as usize];
    format!("{letter}{}{:03X}", (two >> 12) & 0x3, two & 0x0FFF)
}

/// A ReadDTCInformation request.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ReadDtc {
    /// `19 01`: how many DTCs match the status mask.
    NumberByStatusMask(u8),
    /// `19 02`: the DTCs that match the status mask, each with its status.
    ByStatusMask(u8),
    /// `19 06`: one DTC's extended data record (`0xFF`: all of them).
    ExtendedData { dtc: u32, record: u8 },
}

/// A request a server of these services understands.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Request {
    /// DiagnosticSessionControl; `suppress_response` when the tester set the sub-function's
    /// suppressPosRspMsgIndicationBit (`0x80`: the session changes, no positive response).
    SessionControl {
        session: u8,
        suppress_response: bool,
    },
    /// TesterPresent; `true` when the tester asked for no response (sub-function `0x80`).
    TesterPresent {
        suppress_response: bool,
    },
    ReadDtc(ReadDtc),
    ClearDtc(u32),
    ReadDataById(Vec<u16>),
}

/// A request that cannot be served: the negative response to send (`7F SID NRC`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Refusal {
    pub sid: u8,
    pub nrc: Nrc,
}

impl Refusal {
    pub fn bytes(&self) -> Vec<u8> {
        negative(self.sid, self.nrc)
    }
}

impl Request {
    /// Parses a request; a service, a sub-function or a length it does not know is the
    /// refusal a server sends.
    pub fn parse(bytes: &[u8]) -> Result<Request, Refusal> {
        let Some((&sid, rest)) = bytes.split_first() else {
            return Err(Refusal {
                sid: 0,
                nrc: Nrc::IncorrectMessageLengthOrInvalidFormat,
            });
        };
        let refuse = |nrc| Refusal { sid, nrc };
        let length = refuse(Nrc::IncorrectMessageLengthOrInvalidFormat);
        match sid {
            sid::DIAGNOSTIC_SESSION_CONTROL => match rest {
                [s] => Ok(Request::SessionControl {
                    session: *s & 0x7F,
                    suppress_response: *s & 0x80 != 0,
                }),
                _ => Err(length),
            },
            sid::TESTER_PRESENT => match rest {
                [s] if *s & 0x7F == 0 => Ok(Request::TesterPresent {
                    suppress_response: *s & 0x80 != 0,
                }),
                [_] => Err(refuse(Nrc::SubFunctionNotSupported)),
                _ => Err(length),
            },
            sid::READ_DTC_INFORMATION => match rest {
                [0x01, mask] => Ok(Request::ReadDtc(ReadDtc::NumberByStatusMask(*mask))),
                [0x02, mask] => Ok(Request::ReadDtc(ReadDtc::ByStatusMask(*mask))),
                [0x06, a, b, c, record] => Ok(Request::ReadDtc(ReadDtc::ExtendedData {
                    dtc: u32::from_be_bytes([0, *a, *b, *c]),
                    record: *record,
                })),
                [0x01 | 0x02, ..] | [0x06, ..] | [] => Err(length),
                _ => Err(refuse(Nrc::SubFunctionNotSupported)),
            },
            sid::CLEAR_DIAGNOSTIC_INFORMATION => match rest {
                [a, b, c] => Ok(Request::ClearDtc(u32::from_be_bytes([0, *a, *b, *c]))),
                _ => Err(length),
            },
            sid::READ_DATA_BY_IDENTIFIER => {
                if rest.is_empty() || rest.len() % 2 != 0 {
                    return Err(length);
                }
                Ok(Request::ReadDataById(
                    rest.chunks(2)
                        .map(|d| u16::from_be_bytes([d[0], d[1]]))
                        .collect(),
                ))
            }
            _ => Err(refuse(Nrc::ServiceNotSupported)),
        }
    }
}

/// `7F SID NRC`.
pub fn negative(sid: u8, nrc: Nrc) -> Vec<u8> {
    vec![sid::NEGATIVE_RESPONSE, sid, nrc as u8]
}

/// `50 SS P2 P2*`: the session entered, with the server's P2 (ms) and P2* (ms, sent in
/// units of 10 ms).
pub fn session_response(session: u8, p2_ms: u16, p2_star_ms: u32) -> Vec<u8> {
    let star = u16::try_from(p2_star_ms / 10).unwrap_or(u16::MAX);
    let mut v = vec![0x50, session];
    v.extend_from_slice(&p2_ms.to_be_bytes());
    v.extend_from_slice(&star.to_be_bytes());
    v
}

/// `7E 00`.
pub fn tester_present_response() -> Vec<u8> {
    vec![0x7E, 0x00]
}

/// `59 01 AVAIL FORMAT COUNT`.
pub fn dtc_count_response(availability_mask: u8, count: u16) -> Vec<u8> {
    let mut v = vec![0x59, 0x01, availability_mask, DTC_FORMAT_ISO14229_1];
    v.extend_from_slice(&count.to_be_bytes());
    v
}

/// `59 02 AVAIL (DTC STATUS)*`.
pub fn dtc_list_response(availability_mask: u8, dtcs: &[(u32, u8)]) -> Vec<u8> {
    let mut v = vec![0x59, 0x02, availability_mask];
    for &(dtc, st) in dtcs {
        v.extend_from_slice(&dtc.to_be_bytes()[1..]);
        v.push(st);
    }
    v
}

/// `59 06 DTC STATUS (RECORD DATA)*`.
pub fn dtc_extended_data_response(dtc: u32, status: u8, records: &[(u8, Vec<u8>)]) -> Vec<u8> {
    let mut v = vec![0x59, 0x06];
    v.extend_from_slice(&dtc.to_be_bytes()[1..]);
    v.push(status);
    for (number, data) in records {
        v.push(*number);
        v.extend_from_slice(data);
    }
    v
}

/// `54`.
pub fn clear_response() -> Vec<u8> {
    vec![0x54]
}

/// `62 (DID DATA)+`.
pub fn data_response(values: &[(u16, Vec<u8>)]) -> Vec<u8> {
    let mut v = vec![0x62];
    for (did, data) in values {
        v.extend_from_slice(&did.to_be_bytes());
        v.extend_from_slice(data);
    }
    v
}

/// A response as the tester reads it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Response {
    /// A positive response: its service (the request's) and what follows.
    Positive {
        sid: u8,
        data: Vec<u8>,
    },
    Negative {
        sid: u8,
        nrc: u8,
    },
}

impl Response {
    pub fn parse(bytes: &[u8]) -> Result<Response, String> {
        match bytes {
            [sid::NEGATIVE_RESPONSE, sid, nrc] => Ok(Response::Negative {
                sid: *sid,
                nrc: *nrc,
            }),
            [sid::NEGATIVE_RESPONSE, ..] => Err(format!(
                "a negative response of {} bytes (3 expected)",
                bytes.len()
            )),
            [r, data @ ..] if *r >= 0x40 => Ok(Response::Positive {
                sid: r - 0x40,
                data: data.to_vec(),
            }),
            [r, ..] => Err(format!("{r:#04x} is not a response")),
            [] => Err("an empty response".into()),
        }
    }
}

/// The DTCs and their statuses of a `59 02` response's bytes.
pub fn read_dtc_list(bytes: &[u8]) -> Result<(u8, Vec<(u32, u8)>), String> {
    match bytes {
        [0x59, 0x02, avail, rest @ ..] if rest.len() % 4 == 0 => Ok((
            *avail,
            rest.chunks(4)
                .map(|c| (u32::from_be_bytes([0, c[0], c[1], c[2]]), c[3]))
                .collect(),
        )),
        [0x59, 0x02, _, rest @ ..] => Err(format!(
            "a DTC list of {} bytes after its mask (4 per DTC expected)",
            rest.len()
        )),
        _ => Err("not a ReadDTCInformation 0x02 response".into()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn obd_codes_are_three_byte_dtcs() {
        assert_eq!(dtc_number("P0715"), Ok(0x07_1500));
        assert_eq!(dtc_number("P0973"), Ok(0x09_7300));
        assert_eq!(dtc_number("U0100"), Ok(0xC1_0000));
        assert_eq!(dtc_number("C1A2F"), Ok(0x5A_2F00));
        for code in ["P0715", "P0973", "U0100", "C1A2F", "B3FFF", "P2700"] {
            assert_eq!(dtc_code(dtc_number(code).unwrap()), code);
        }
        assert!(dtc_number("X0715").is_err());
        assert!(dtc_number("P4715").is_err());
        assert!(dtc_number("P07G5").is_err());
        assert!(dtc_number("P071").is_err());
    }

    #[test]
    fn requests_parse_and_bad_ones_get_their_negative_response_code() {
        assert_eq!(
            Request::parse(&[0x10, 0x03]),
            Ok(Request::SessionControl {
                session: 3,
                suppress_response: false
            })
        );
        assert_eq!(
            Request::parse(&[0x10, 0x83]),
            Ok(Request::SessionControl {
                session: 3,
                suppress_response: true
            })
        );
        assert_eq!(
            Request::parse(&[0x3E, 0x80]),
            Ok(Request::TesterPresent {
                suppress_response: true
            })
        );
        assert_eq!(
            Request::parse(&[0x19, 0x02, 0x09]),
            Ok(Request::ReadDtc(ReadDtc::ByStatusMask(0x09)))
        );
        assert_eq!(
            Request::parse(&[0x19, 0x06, 0x07, 0x15, 0x00, 0xFF]),
            Ok(Request::ReadDtc(ReadDtc::ExtendedData {
                dtc: 0x07_1500,
                record: 0xFF
            }))
        );
        assert_eq!(
            Request::parse(&[0x14, 0xFF, 0xFF, 0xFF]),
            Ok(Request::ClearDtc(ALL_DTCS))
        );
        assert_eq!(
            Request::parse(&[0x22, 0xF1, 0x89, 0xF1, 0x87]),
            Ok(Request::ReadDataById(vec![0xF189, 0xF187]))
        );
        let nrc = |b: &[u8]| Request::parse(b).unwrap_err().bytes();
        assert_eq!(nrc(&[0x31, 0x01]), [0x7F, 0x31, 0x11]);
        assert_eq!(nrc(&[0x19, 0x0A]), [0x7F, 0x19, 0x12]);
        assert_eq!(nrc(&[0x19, 0x02]), [0x7F, 0x19, 0x13]);
        assert_eq!(nrc(&[0x22, 0xF1]), [0x7F, 0x22, 0x13]);
        assert_eq!(nrc(&[0x3E, 0x01]), [0x7F, 0x3E, 0x12]);
        assert_eq!(nrc(&[0x14, 0xFF]), [0x7F, 0x14, 0x13]);
    }

    #[test]
    fn responses_are_built_and_read_back() {
        let list = dtc_list_response(0xFF, &[(0x07_1500, 0x09), (0x09_7300, 0x2F)]);
        assert_eq!(
            list,
            [0x59, 0x02, 0xFF, 0x07, 0x15, 0x00, 0x09, 0x09, 0x73, 0x00, 0x2F]
        );
        assert_eq!(
            read_dtc_list(&list),
            Ok((0xFF, vec![(0x07_1500, 0x09), (0x09_7300, 0x2F)]))
        );
        assert!(read_dtc_list(&list[..10]).is_err());
        assert_eq!(session_response(3, 50, 5000), [0x50, 3, 0, 50, 0x01, 0xF4]);
        assert_eq!(dtc_count_response(0xFF, 2), [0x59, 0x01, 0xFF, 0x01, 0, 2]);
        assert_eq!(
            Response::parse(&[0x7F, 0x22, 0x31]),
            Ok(Response::Negative {
                sid: 0x22,
                nrc: 0x31
            })
        );
        assert_eq!(
            Response::parse(&data_response(&[(0xF189, b"1.2".to_vec())])),
            Ok(Response::Positive {
                sid: 0x22,
                data: vec![0xF1, 0x89, b'1', b'.', b'2']
            })
        );
        assert!(Response::parse(&[0x22]).is_err());
        assert!(Response::parse(&[]).is_err());
    }
}
