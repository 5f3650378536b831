//! End-to-end protection of safety-relevant messages, as production powertrain CAN carries
//! it: a rolling counter that steps by one per transmission, and a CRC over a data ID and
//! the payload. A message's [`Profile`] says which:
//!
//! | profile | counter | CRC |
//! |---|---|---|
//! | `None` | - | - |
//! | `Counter` | the DBC's counter signal, 4 bits | - |
//! | `Crc8` (the bench's own) | the counter signal, 4 bits | CRC-8 SAE J1850 (poly 0x1D, init and final XOR 0xFF) in the CRC signal, over the data ID byte then every payload byte but the CRC's |
//! | `AutosarP2` | low nibble of byte 1 | CRC-8H2F (poly 0x2F, init and final XOR 0xFF) in byte 0, over bytes 1.. then the data ID the counter picks from a list of 16 |
//! | `AutosarP5` | byte 2, 8 bits | CRC-16 (poly 0x1021, init 0xFFFF) in bytes 0-1 little endian, over bytes 2.. then the 16-bit data ID low byte first |
//!
//! The AUTOSAR profiles are held to cantools' `end_to_end` module (`tests/tests/can_codec.rs`).
//! Without a profile from the signal map, a message with signals named `<message>_Counter`
//! and `<message>_CRC` is `Crc8` with the low byte of its CAN identifier as data ID
//! ([`Protection::of`]); one without them is unprotected.

use crate::database::{MessageDef, SignalDef};

/// A CRC-8 with polynomial `poly`, initial value and final XOR 0xFF, unreflected.
fn crc8(poly: u8, bytes: impl IntoIterator<Item = u8>) -> u8 {
    let mut crc = 0xFFu8;
    for b in bytes {
        crc ^= b;
        for _ in 0..8 {
            crc = if crc & 0x80 != 0 {
                (crc << 1) ^ poly
            } else {
                crc << 1
            };
        }
    }
    crc ^ 0xFF
}

/// CRC-8 SAE J1850 (poly 0x1D) of `bytes`.
pub fn crc8_j1850(bytes: impl IntoIterator<Item = u8>) -> u8 {
    crc8(0x1D, bytes)
}

/// What is wrong with a received protected message.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum E2eError {
    /// The CRC does not match the payload.
    Crc { received: u16, computed: u16 },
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

/// CRC-8H2F (AUTOSAR, poly 0x2F) of `bytes`.
pub fn crc8_h2f(bytes: impl IntoIterator<Item = u8>) -> u8 {
    crc8(0x2F, bytes)
}

/// CRC-16 AUTOSAR (CCITT: poly 0x1021, init 0xFFFF, no final XOR) of `bytes`.
pub fn crc16_autosar(bytes: impl IntoIterator<Item = u8>) -> u16 {
    let mut crc = 0xFFFFu16;
    for b in bytes {
        crc ^= u16::from(b) << 8;
        for _ in 0..8 {
            crc = if crc & 0x8000 != 0 {
                (crc << 1) ^ 0x1021
            } else {
                crc << 1
            };
        }
    }
    crc
}

/// How a message is protected.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Profile {
    None,
    /// A rolling counter in the named signal.
    Counter {
        counter: String,
    },
    /// Counter and CRC-8 SAE J1850 in the named signals, with a one-byte data ID.
    Crc8 {
        counter: String,
        crc: String,
        data_id: u8,
    },
    /// AUTOSAR E2E profile 2.
    AutosarP2 {
        data_ids: [u8; 16],
    },
    /// AUTOSAR E2E profile 5.
    AutosarP5 {
        data_id: u16,
    },
}

impl Profile {
    /// The bench's convention for `msg`: `Crc8` on `<name>_Counter` and `<name>_CRC` with the
    /// low byte of the identifier, when both signals exist; else `None`.
    pub fn convention(msg: &MessageDef) -> Profile {
        let name = |suffix: &str| format!("{}_{suffix}", msg.name);
        let has = |n: &str| msg.signals.iter().any(|s| s.name == n);
        if has(&name("Counter")) && has(&name("CRC")) {
            Profile::Crc8 {
                counter: name("Counter"),
                crc: name("CRC"),
                data_id: (msg.id & 0xFF) as u8,
            }
        } else {
            Profile::None
        }
    }
}

#[derive(Debug, Clone, Copy)]
enum Scheme<'m> {
    Counter(&'m SignalDef),
    Crc8 {
        counter: &'m SignalDef,
        crc: &'m SignalDef,
        data_id: u8,
    },
    P2([u8; 16]),
    P5(u16),
}

/// A message's protection, ready to protect and check payloads.
#[derive(Debug, Clone, Copy)]
pub struct Protection<'m> {
    scheme: Scheme<'m>,
}

impl<'m> Protection<'m> {
    /// The bench's convention ([`Profile::convention`]); `None` when unprotected.
    pub fn of(msg: &'m MessageDef) -> Option<Self> {
        Protection::with(msg, &Profile::convention(msg))
            .ok()
            .flatten()
    }

    /// `profile` on `msg`: `Ok(None)` for no protection, an error when the message cannot
    /// carry it (a signal it names is missing, a payload too short for the profile).
    pub fn with(msg: &'m MessageDef, profile: &Profile) -> Result<Option<Self>, String> {
        let signal = |name: &str| {
            msg.signals
                .iter()
                .find(|s| s.name == name)
                .ok_or_else(|| format!("message {} has no signal `{name}`", msg.name))
        };
        let scheme = match profile {
            Profile::None => return Ok(None),
            Profile::Counter { counter } => Scheme::Counter(signal(counter)?),
            Profile::Crc8 {
                counter,
                crc,
                data_id,
            } => {
                let crc = signal(crc)?;
                if crc.layout.size != 8 || crc.layout.start_bit % 8 != if crc.layout.byte_order == crate::signal_codec::ByteOrder::Intel { 0 } else { 7 } {
                    return Err(format!(
                        "message {}: the CRC signal `{}` must fill one byte",
                        msg.name, crc.name
                    ));
                }
                Scheme::Crc8 {
                    counter: signal(counter)?,
                    crc,
                    data_id: *data_id,
                }
            }
            Profile::AutosarP2 { data_ids } if msg.len >= 2 => Scheme::P2(*data_ids),
            Profile::AutosarP5 { data_id } if msg.len >= 3 => Scheme::P5(*data_id),
            _ => {
                return Err(format!(
                    "message {} ({} bytes) is too short for its AUTOSAR profile (2 needs 2 bytes, 5 needs 3)",
                    msg.name, msg.len
                ))
            }
        };
        Ok(Some(Protection { scheme }))
    }

    /// How many counter values there are before it wraps.
    pub fn counter_modulus(&self) -> u16 {
        match self.scheme {
            Scheme::P5(_) => 256,
            _ => 16,
        }
    }

    fn counter_of(&self, data: &[u8]) -> u8 {
        match self.scheme {
            Scheme::Counter(c) | Scheme::Crc8 { counter: c, .. } => {
                c.layout.extract_bits(data) as u8 & 0x0F
            }
            Scheme::P2(_) => data[1] & 0x0F,
            Scheme::P5(_) => data[2],
        }
    }

    /// The CRC over the data ID and the payload (its CRC bits aside), and where it goes.
    fn crc(&self, data: &[u8]) -> Option<u16> {
        match self.scheme {
            Scheme::Counter(_) => None,
            Scheme::Crc8 { crc, data_id, .. } => {
                let crc_byte = (crc.layout.start_bit / 8) as usize;
                let rest = data
                    .iter()
                    .enumerate()
                    .filter(|(i, _)| *i != crc_byte)
                    .map(|(_, b)| *b);
                Some(u16::from(crc8_j1850(std::iter::once(data_id).chain(rest))))
            }
            Scheme::P2(ids) => {
                let id = ids[usize::from(data[1] & 0x0F)];
                Some(u16::from(crc8_h2f(data[1..].iter().copied().chain([id]))))
            }
            Scheme::P5(id) => Some(crc16_autosar(
                data[2..].iter().copied().chain(id.to_le_bytes()),
            )),
        }
    }

    fn received_crc(&self, data: &[u8]) -> Option<u16> {
        match self.scheme {
            Scheme::Counter(_) => None,
            Scheme::Crc8 { crc, .. } => Some(crc.layout.extract_bits(data) as u16),
            Scheme::P2(_) => Some(u16::from(data[0])),
            Scheme::P5(_) => Some(u16::from_le_bytes([data[0], data[1]])),
        }
    }

    /// Writes `counter` (wrapped) and the CRC into an encoded payload.
    pub fn protect(&self, data: &mut [u8], counter: u8) {
        match self.scheme {
            Scheme::Counter(c) => c.layout.insert_bits(data, u64::from(counter & 0x0F)),
            Scheme::Crc8 {
                counter: c, crc, ..
            } => {
                c.layout.insert_bits(data, u64::from(counter & 0x0F));
                let v = self.crc(data).expect("a CRC profile");
                crc.layout.insert_bits(data, u64::from(v));
            }
            Scheme::P2(_) => {
                data[1] = (data[1] & 0xF0) | (counter & 0x0F);
                data[0] = self.crc(data).expect("a CRC profile") as u8;
            }
            Scheme::P5(_) => {
                data[2] = counter;
                let v = self.crc(data).expect("a CRC profile");
                data[..2].copy_from_slice(&v.to_le_bytes());
            }
        }
    }

    /// Checks a received payload; `previous` is the last accepted counter, if any.
    /// Returns the received counter.
    pub fn check(&self, data: &[u8], previous: Option<u8>) -> Result<u8, E2eError> {
        if let (Some(received), Some(computed)) = (self.received_crc(data), self.crc(data)) {
            if received != computed {
                return Err(E2eError::Crc { received, computed });
            }
        }
        let counter = self.counter_of(data);
        if let Some(prev) = previous {
            let next = ((u16::from(prev) + 1) % self.counter_modulus()) as u8;
            if counter != next {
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
    fn the_autosar_crcs_match_their_check_values() {
        // CRC-8/AUTOSAR and CRC-16/IBM-3740 (CCITT-FALSE) of "123456789".
        assert_eq!(crc8_h2f(*b"123456789"), 0xDF);
        assert_eq!(crc16_autosar(*b"123456789"), 0x29B1);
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
