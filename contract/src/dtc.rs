//! The DTC vocabulary every TCM on the bench is judged by: each code (SAE J2012), what it
//! means, whether it puts the transmission into limp home, and the break-out-box pins whose
//! faults show as it (by their case-file names, `tiss`, `sol_ud`, ...); its bit in
//! [`crate::io::TcmOutputs::dtc_bits`] is its place in [`DTCS`]. Over UDS each is its
//! three-byte number (P0715 is `0x071500`: the two J2012 bytes and failure type 0).
//!
//! A real TCM reports DTCs the vocabulary lacks: read over UDS, any of them sets
//! [`UNLISTED_BIT`], named [`UNLISTED`] in a case's `dtc` check.

/// One diagnostic trouble code.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DtcDef {
    /// SAE J2012 code.
    pub code: &'static str,
    pub meaning: &'static str,
    /// Whether setting it puts the transmission into limp home.
    pub limp: bool,
    /// The break-out-box pins a fault on which shows as this code.
    pub pins: &'static [&'static str],
}

const fn dtc(
    code: &'static str,
    meaning: &'static str,
    limp: bool,
    pins: &'static [&'static str],
) -> DtcDef {
    DtcDef {
        code,
        meaning,
        limp,
        pins,
    }
}

/// Every DTC, by bit number.
pub const DTCS: [DtcDef; 18] = [
    dtc(
        "P0715",
        "input/turbine speed sensor circuit",
        true,
        &["tiss"],
    ),
    dtc("P0720", "output speed sensor circuit", true, &["toss"]),
    dtc("P0730", "incorrect gear ratio", true, &["tiss", "toss"]),
    dtc(
        "P0712",
        "fluid temperature sensor circuit low",
        false,
        &["tft"],
    ),
    dtc(
        "P0713",
        "fluid temperature sensor circuit high",
        false,
        &["tft"],
    ),
    dtc(
        "P0973",
        "UD solenoid control circuit low",
        true,
        &["sol_ud"],
    ),
    dtc(
        "P0976",
        "OD solenoid control circuit low",
        true,
        &["sol_od"],
    ),
    dtc(
        "P0979",
        "2-6 solenoid control circuit low",
        true,
        &["sol_b26"],
    ),
    dtc(
        "P0982",
        "3-5-R solenoid control circuit low",
        true,
        &["sol_c35r"],
    ),
    dtc(
        "P0985",
        "LR solenoid control circuit low",
        true,
        &["sol_lr"],
    ),
    dtc(
        "P2764",
        "converter clutch solenoid control circuit low",
        false,
        &["sol_tcc"],
    ),
    dtc(
        "P0974",
        "UD solenoid control circuit high",
        true,
        &["sol_ud"],
    ),
    dtc(
        "P0977",
        "OD solenoid control circuit high",
        true,
        &["sol_od"],
    ),
    dtc(
        "P0980",
        "2-6 solenoid control circuit high",
        true,
        &["sol_b26"],
    ),
    dtc(
        "P0983",
        "3-5-R solenoid control circuit high",
        true,
        &["sol_c35r"],
    ),
    dtc(
        "P0986",
        "LR solenoid control circuit high",
        true,
        &["sol_lr"],
    ),
    dtc(
        "P2763",
        "converter clutch solenoid control circuit high",
        false,
        &["sol_tcc"],
    ),
    dtc(
        "P0571",
        "brake switch circuit (closed with the pedal pressed)",
        false,
        &["brake_switch"],
    ),
];

/// The name of "a DTC outside the vocabulary" in a `dtc` check.
pub const UNLISTED: &str = "unlisted";

/// The bit of `dtc_bits` that a DTC outside the vocabulary sets (the last; the vocabulary
/// has fewer DTCs).
pub const UNLISTED_BIT: u32 = 31;

/// The bit of a DTC code, if it is one of [`DTCS`] or [`UNLISTED`].
pub fn bit_of(code: &str) -> Option<u32> {
    if code == UNLISTED {
        return Some(UNLISTED_BIT);
    }
    DTCS.iter().position(|d| d.code == code).map(|i| i as u32)
}

/// Codes of the bits set in `bits` ([`UNLISTED`] last, for its bit).
pub fn codes(bits: u32) -> Vec<&'static str> {
    (0..DTCS.len())
        .filter(|i| bits & (1 << i) != 0)
        .map(|i| DTCS[i].code)
        .chain((bits & (1 << UNLISTED_BIT) != 0).then_some(UNLISTED))
        .collect()
}

/// The definition of `code`, if it is one of [`DTCS`].
pub fn find(code: &str) -> Option<&'static DtcDef> {
    DTCS.iter().find(|d| d.code == code)
}

/// The three-byte UDS number of a code of the vocabulary.
pub fn uds_number(d: &DtcDef) -> u32 {
    can_protocol::uds::dtc_number(d.code).expect("the vocabulary's codes are OBD codes")
}

/// The code of a UDS DTC number, if it is one of [`DTCS`] (its failure-type byte aside).
pub fn from_uds_number(number: u32) -> Option<&'static DtcDef> {
    find(&can_protocol::uds::dtc_code(number))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_bits_and_uds_numbers_agree() {
        for (i, d) in DTCS.iter().enumerate() {
            assert_eq!(bit_of(d.code), Some(i as u32));
            assert_eq!(codes(1 << i), [d.code]);
            assert_eq!(from_uds_number(uds_number(d)), Some(d));
            assert!(!d.pins.is_empty(), "{} shows on a pin", d.code);
        }
        assert_eq!(uds_number(find("P0715").unwrap()), 0x07_1500);
        assert!(
            DTCS.len() < UNLISTED_BIT as usize,
            "one bit each below the unlisted bit"
        );
        assert_eq!(bit_of(UNLISTED), Some(UNLISTED_BIT));
        assert_eq!(codes(1 << UNLISTED_BIT | 1), ["P0715", UNLISTED]);
    }
}
