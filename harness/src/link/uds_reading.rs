//! How the bench reads a TCM's diagnostic state over UDS, apart from how the bytes travel:
//! the requests (ReadDTCInformation `19 02` with a status mask, ReadDataByIdentifier of the
//! limp-home identifier) and what their responses mean in the bench's terms (the DTC bits of
//! `contract::dtc`, limp home). The closed loop's tester (between lockstep tasks) and the
//! real-time link's tester thread (on its own clock) both read through [`Reading`]: its
//! requests in order, each answered before the next, and what their answers say.

use can_protocol::uds::{self, sid, Response};

/// ReadDTCInformation, report DTCs by status mask.
pub fn dtc_request(mask: u8) -> [u8; 3] {
    [sid::READ_DTC_INFORMATION, 0x02, mask]
}

/// ReadDataByIdentifier of `did`.
pub fn did_request(did: u16) -> [u8; 3] {
    let [hi, lo] = did.to_be_bytes();
    [sid::READ_DATA_BY_IDENTIFIER, hi, lo]
}

/// `response` (`None`: silence) as the positive response to `request`, or why it is not one.
pub fn positive<'r>(request: &[u8], response: Option<&'r [u8]>) -> Result<&'r [u8], String> {
    let bytes = response.ok_or("no response")?;
    match Response::parse(bytes)? {
        Response::Positive { sid, .. } if sid == request[0] => Ok(bytes),
        Response::Positive { sid, .. } => Err(format!(
            "the response is to service {sid:#04x}, not {:#04x}",
            request[0]
        )),
        Response::Negative { nrc, .. } => Err(format!(
            "the TCM refused it with NRC {nrc:#04x}{}",
            uds::Nrc::from_byte(nrc).map_or(String::new(), |n| format!(" ({n:?})"))
        )),
    }
}

/// The DTC bits of a `19 02` response: each DTC whose status matches `mask` sets its bit
/// of the bench's vocabulary, and one the vocabulary lacks sets
/// [`contract::dtc::UNLISTED_BIT`].
pub fn dtc_bits(response: &[u8], mask: u8) -> Result<u32, String> {
    let (_, dtcs) = uds::read_dtc_list(response)?;
    Ok(dtcs
        .iter()
        .filter(|(_, status)| status & mask != 0)
        .map(|(number, _)| {
            contract::dtc::from_uds_number(*number)
                .and_then(|d| contract::dtc::bit_of(d.code))
                .unwrap_or(contract::dtc::UNLISTED_BIT)
        })
        .fold(0u32, |b, i| b | (1 << i)))
}

/// One reading of a TCM's diagnostic state: its DTCs by `status_mask` and, where the TCM
/// has the identifier, limp home.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Reading {
    pub status_mask: u8,
    pub limp_home_did: Option<u16>,
}

impl Reading {
    /// The requests of the reading in the order they go out, each with the service it
    /// names in errors.
    pub fn requests(&self) -> Vec<(&'static str, [u8; 3])> {
        let mut r = vec![("ReadDTCInformation", dtc_request(self.status_mask))];
        if let Some(did) = self.limp_home_did {
            r.push(("ReadDataByIdentifier", did_request(did)));
        }
        r
    }

    /// What the positive responses to [`Reading::requests`] (in their order) say: the DTC
    /// bits and limp home (false without its identifier); an error names the service.
    pub fn decode<R: AsRef<[u8]>>(&self, responses: &[R]) -> Result<(u32, bool), String> {
        let answer = |i: usize, service: &str| {
            responses
                .get(i)
                .map(AsRef::as_ref)
                .ok_or_else(|| format!("UDS {service}: no response"))
        };
        let service = "ReadDTCInformation";
        let bits = dtc_bits(answer(0, service)?, self.status_mask)
            .map_err(|e| format!("UDS {service}: {e}"))?;
        let limp = match self.limp_home_did {
            None => false,
            Some(did) => {
                let service = "ReadDataByIdentifier";
                limp_home(answer(1, service)?, did).map_err(|e| format!("UDS {service}: {e}"))?
            }
        };
        Ok((bits, limp))
    }
}

/// Limp home from the response to [`did_request`] of `did`: its first data byte not 0.
pub fn limp_home(response: &[u8], did: u16) -> Result<bool, String> {
    let [hi, lo] = did.to_be_bytes();
    match response {
        [_, h, l, v, ..] if [*h, *l] == [hi, lo] => Ok(*v != 0),
        _ => Err(format!("the response does not carry {did:#06x}")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dtcs_of_the_vocabulary_set_their_bits_and_others_the_unlisted_bit() {
        // P0715 confirmed, P0979 pending only, P0700 (not the bench's) confirmed.
        let response = [
            0x59, 0x02, 0xFF, 0x07, 0x15, 0x00, 0x2F, 0x09, 0x79, 0x00, 0x04, 0x07, 0x00, 0x00,
            0x08,
        ];
        let bits = dtc_bits(&response, 0x08).unwrap();
        let p0715 = contract::dtc::bit_of("P0715").unwrap();
        assert_eq!(bits, (1 << p0715) | (1 << contract::dtc::UNLISTED_BIT));
        assert_eq!(
            contract::dtc::codes(bits),
            ["P0715", contract::dtc::UNLISTED]
        );
        assert!(dtc_bits(&response[..9], 0x08).is_err());
    }

    #[test]
    fn a_refusal_a_wrong_service_and_silence_are_not_positive() {
        let req = dtc_request(0x08);
        assert!(positive(&req, Some(&[0x59, 0x02, 0xFF])).is_ok());
        let refused = positive(&req, Some(&[0x7F, 0x19, 0x31])).unwrap_err();
        assert!(refused.contains("NRC 0x31"), "{refused}");
        assert!(positive(&req, Some(&[0x62, 0xF1, 0x89]))
            .unwrap_err()
            .contains("service 0x22"));
        assert_eq!(positive(&req, None).unwrap_err(), "no response");
        assert_eq!(limp_home(&[0x62, 0x1E, 0x04, 0x01], 0x1E04), Ok(true));
        assert!(limp_home(&[0x62, 0x1E, 0x05, 0x01], 0x1E04).is_err());
    }

    #[test]
    fn a_reading_asks_for_the_dtcs_then_limp_home_and_names_the_service_that_failed() {
        let with = Reading {
            status_mask: 0x08,
            limp_home_did: Some(0x1E04),
        };
        let services: Vec<&str> = with.requests().iter().map(|r| r.0).collect();
        assert_eq!(services, ["ReadDTCInformation", "ReadDataByIdentifier"]);
        assert_eq!(with.requests()[1].1, did_request(0x1E04));
        // P0715 confirmed, limp home.
        let dtcs = vec![0x59, 0x02, 0xFF, 0x07, 0x15, 0x00, 0x08];
        let limp = vec![0x62, 0x1E, 0x04, 0x01];
        let p0715 = contract::dtc::bit_of("P0715").unwrap();
        assert_eq!(with.decode(&[&dtcs, &limp]), Ok((1 << p0715, true)));
        // Without the identifier: one request, limp home false.
        let without = Reading {
            limp_home_did: None,
            ..with
        };
        assert_eq!(without.requests().len(), 1);
        assert_eq!(without.decode(&[&dtcs]), Ok((1 << p0715, false)));
        // A missing or wrong answer names its service.
        let e = with.decode(&[&dtcs]).unwrap_err();
        assert!(e.starts_with("UDS ReadDataByIdentifier"), "{e}");
        let e = with.decode(&[&limp, &limp]).unwrap_err();
        assert!(e.starts_with("UDS ReadDTCInformation"), "{e}");
    }
}
