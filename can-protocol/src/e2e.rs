//! End-to-end protection of safety-relevant messages, as production powertrain CAN carries
//! it (AUTOSAR E2E profile 1 style): a 4-bit rolling counter that steps by one per
//! transmission, and a CRC-8 (SAE J1850: polynomial 0x1D, initial value and final XOR 0xFF)
//! over a data ID (the low byte of the CAN identifier) followed by every payload byte except
//! the CRC's own. In the DBC the two are ordinary signals named `<message>_Counter` and
//! `<message>_CRC`; messages without them are unprotected.

use crate::database::MessageDef;

/// CRC-8 SAE J1850 of `bytes`.
pub fn crc8_j1850(bytes: impl IntoIterator<Item = u8>) -> u8 {
    let mut crc = 0xFFu8;
    for b in bytes {
        crc ^= b;
        for _ in 0..8 {
            crc = if crc & 0x80 != 0 {
                (crc << 1) ^ 0x1D
            } else {
                crc << 1
            };
        }
    }
    crc ^ 0xFF
}

/// What is wrong with a received protected message.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum E2eError {
    /// The CRC does not match the payload.
    Crc { received: u8, computed: u8 },
    /// The counter did not advance by one (a lost, repeated or stale frame).
    Counter { previous: u8, received: u8 },
}

impl std::fmt::Display for E2eError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            E2eError::Crc { received, computed } => {
                write!(
                    f,
                    "CRC 0x{received:02X} does not match the payload (0x{computed:02X})"
                )
            }
            E2eError::Counter { previous, received } if previous == received => write!(
                f,
                "rolling counter {received} came twice: the message was sent twice in one \
                 cycle (a second TCM answering on this bus, or a node repeating frames)"
            ),
            E2eError::Counter { previous, received } => {
                write!(f, "rolling counter went from {previous} to {received}")
            }
        }
    }
}

/// The counter and CRC signals of a message, if it is protected.
pub struct Protection<'m> {
    msg: &'m MessageDef,
    counter: &'m crate::database::SignalDef,
    crc: &'m crate::database::SignalDef,
}

impl<'m> Protection<'m> {
    /// `None` when the message has no `<name>_Counter` and `<name>_CRC` signals.
    pub fn of(msg: &'m MessageDef) -> Option<Self> {
        let find = |suffix: &str| {
            let name = format!("{}_{suffix}", msg.name);
            msg.signals.iter().find(|s| s.name == name)
        };
        let (counter, crc) = (find("Counter")?, find("CRC")?);
        Some(Protection { msg, counter, crc })
    }

    /// The CRC over the data ID and the payload without the CRC signal's bits.
    fn compute(&self, data: &[u8]) -> u8 {
        let mut masked = data.to_vec();
        self.crc.layout.insert_bits(&mut masked, 0);
        let crc_byte = (self.crc.layout.start_bit / 8) as usize;
        let id = (self.msg.id & 0xFF) as u8;
        crc8_j1850(
            std::iter::once(id).chain(
                masked
                    .iter()
                    .enumerate()
                    .filter(|(i, _)| *i != crc_byte)
                    .map(|(_, b)| *b),
            ),
        )
    }

    /// Writes `counter` (mod 16) and the CRC into an encoded payload.
    pub fn protect(&self, data: &mut [u8], counter: u8) {
        self.counter
            .layout
            .insert_bits(data, u64::from(counter & 0x0F));
        let crc = self.compute(data);
        self.crc.layout.insert_bits(data, u64::from(crc));
    }

    /// Checks a received payload; `previous` is the last accepted counter, if any.
    /// Returns the received counter.
    pub fn check(&self, data: &[u8], previous: Option<u8>) -> Result<u8, E2eError> {
        let received = self.crc.layout.extract_bits(data) as u8;
        let computed = self.compute(data);
        if received != computed {
            return Err(E2eError::Crc { received, computed });
        }
        let counter = self.counter.layout.extract_bits(data) as u8;
        if let Some(prev) = previous {
            if counter != (prev + 1) & 0x0F {
                return Err(E2eError::Counter {
                    previous: prev,
                    received: counter,
                });
            }
        }
        Ok(counter)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::database::Database;

    #[test]
    fn crc8_j1850_matches_its_check_value() {
        // The catalogued check value of CRC-8/SAE-J1850 for "123456789".
        assert_eq!(crc8_j1850(*b"123456789"), 0x4B);
        assert_eq!(crc8_j1850([]), 0x00);
    }

    #[test]
    fn protected_messages_round_trip_and_corruption_is_caught() {
        let db = Database::parse(include_str!("../../harness/data/can/bench.dbc")).unwrap();
        let msg = db.message("TCM_SolenoidsA").unwrap();
        let p = Protection::of(msg).expect("protected");
        let values = [
            ("UD_Current", 97.0),
            ("OD_Current", 850.0),
            ("B26_Current", 120.25),
            ("TCM_SolenoidsA_Counter", 0.0),
            ("TCM_SolenoidsA_CRC", 0.0),
        ];
        let mut last = None;
        for counter in 0..20u8 {
            let mut data = msg.encode(&values).unwrap();
            p.protect(&mut data, counter);
            last = Some(p.check(&data, last).expect("a good frame passes"));
            assert_eq!(last, Some(counter & 0x0F));
        }
        let mut data = msg.encode(&values).unwrap();
        p.protect(&mut data, 4);
        let mut flipped = data.clone();
        flipped[1] ^= 0x10;
        assert!(matches!(p.check(&flipped, None), Err(E2eError::Crc { .. })));
        assert_eq!(
            p.check(&data, Some(4)),
            Err(E2eError::Counter {
                previous: 4,
                received: 4
            })
        );
        assert!(Protection::of(db.message("Bench_Sync").unwrap()).is_none());
    }

    #[test]
    fn a_repeated_counter_says_a_second_sender_is_likely() {
        let twice = E2eError::Counter {
            previous: 0,
            received: 0,
        };
        assert!(twice
            .to_string()
            .contains("a second TCM answering on this bus"));
        let jump = E2eError::Counter {
            previous: 3,
            received: 5,
        };
        assert_eq!(jump.to_string(), "rolling counter went from 3 to 5");
    }
}
