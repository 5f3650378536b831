//! How the bench reads a TCM's diagnostic state over UDS, apart from how the bytes travel:
//! the requests (ReadDTCInformation `19 02` with a status mask, ReadDataByIdentifier of the
//! limp-home identifier) and what their responses mean in the bench's terms (the DTC bits of
//! `contract::dtc`, limp home). The closed loop's tester (between lockstep tasks) and the
//! real-time link's tester thread (on its own clock) both read through it.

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
}
