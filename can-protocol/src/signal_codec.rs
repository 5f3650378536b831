//! DBC signal packing: where a signal's bits sit in a frame and how its raw integer maps to a
//! physical value.
//!
//! Bit positions follow the DBC convention: position `p` is bit `p % 8` (LSB = 0) of byte
//! `p / 8`. An Intel (little-endian, `@1`) signal starts at its least significant bit and
//! climbs through positions `start, start + 1, ...`. A Motorola (big-endian, `@0`) signal
//! starts at its most significant bit and descends within a byte, continuing at bit 7 of the
//! next byte (`p - 1`, or `p + 15` after bit 0): the "sawtooth" numbering. Raw values are
//! two's complement when signed; physical = raw * factor + offset. A signal the DBC declares
//! IEEE float (`SIG_VALTYPE_ ... : 1` for 32 bits, `: 2` for 64) carries the bits of an
//! `f32` / `f64` in the same positions, and physical = value * factor + offset.

/// Byte order of a signal.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ByteOrder {
    /// Little endian (`@1`): the start bit is the LSB.
    Intel,
    /// Big endian (`@0`): the start bit is the MSB.
    Motorola,
}

/// What a signal's bits hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ValueKind {
    /// An integer (two's complement when `signed`).
    #[default]
    Integer,
    /// An IEEE 754 single (32 bits).
    Float32,
    /// An IEEE 754 double (64 bits).
    Float64,
}

/// Where and how a signal is stored.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SignalLayout {
    pub start_bit: u32,
    /// Length in bits, 1..=64.
    pub size: u32,
    pub byte_order: ByteOrder,
    pub signed: bool,
    pub factor: f64,
    pub offset: f64,
    pub value: ValueKind,
}

/// Why a layout or a value does not fit.
#[derive(Debug, Clone, PartialEq)]
pub enum CodecError {
    /// The signal's bits run outside a frame of this many bytes.
    DoesNotFit { frame_len: usize },
    /// The physical value's raw integer is outside what the signal's bits hold.
    OutOfRange { physical: f64, min: f64, max: f64 },
    /// Size 0 or over 64 bits, a zero factor, or a non-finite value.
    Invalid(String),
}

impl std::fmt::Display for CodecError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CodecError::DoesNotFit { frame_len } => {
                write!(f, "signal does not fit in a {frame_len}-byte frame")
            }
            CodecError::OutOfRange { physical, min, max } => {
                write!(
                    f,
                    "value {physical} is outside the signal's range [{min}, {max}]"
                )
            }
            CodecError::Invalid(why) => f.write_str(why),
        }
    }
}

impl std::error::Error for CodecError {}

impl SignalLayout {
    /// Frame bit positions of the signal, from its LSB to its MSB.
    fn positions(&self) -> impl Iterator<Item = u32> + '_ {
        let mut msb_first = Vec::new();
        if self.byte_order == ByteOrder::Motorola {
            let mut p = self.start_bit;
            for _ in 0..self.size {
                msb_first.push(p);
                p = if p % 8 == 0 { p + 15 } else { p - 1 };
            }
        }
        let start = self.start_bit;
        let intel = self.byte_order == ByteOrder::Intel;
        (0..self.size).map(move |i| {
            if intel {
                start + i
            } else {
                msb_first[(self.size - 1 - i) as usize]
            }
        })
    }

    /// Checks the layout against a frame length.
    pub fn check(&self, frame_len: usize) -> Result<(), CodecError> {
        if self.size == 0 || self.size > 64 {
            return Err(CodecError::Invalid(format!(
                "signal size {} is not 1..=64 bits",
                self.size
            )));
        }
        let float_size = match self.value {
            ValueKind::Integer => None,
            ValueKind::Float32 => Some(32),
            ValueKind::Float64 => Some(64),
        };
        if float_size.is_some_and(|n| n != self.size) {
            return Err(CodecError::Invalid(format!(
                "an IEEE float signal of {} bits (a float is 32 or 64 bits, as SIG_VALTYPE_ says)",
                self.size
            )));
        }
        if !(self.factor.is_finite() && self.factor != 0.0 && self.offset.is_finite()) {
            return Err(CodecError::Invalid(
                "factor must be finite and non-zero, offset finite".into(),
            ));
        }
        let bits = (frame_len * 8) as u32;
        // A Motorola walk past bit 0 of the last byte lands beyond the frame, which the
        // position check below catches (positions only grow by +15 at byte ends).
        if self.positions().any(|p| p >= bits) {
            return Err(CodecError::DoesNotFit { frame_len });
        }
        Ok(())
    }

    /// Smallest and largest raw integer.
    pub fn raw_range(&self) -> (i128, i128) {
        if self.signed {
            (-(1i128 << (self.size - 1)), (1i128 << (self.size - 1)) - 1)
        } else {
            (0, (1i128 << self.size) - 1)
        }
    }

    /// The raw bits of the signal in `data` (unsigned, LSB-aligned).
    pub fn extract_bits(&self, data: &[u8]) -> u64 {
        let mut raw = 0u64;
        for (i, p) in self.positions().enumerate() {
            let bit = (data[(p / 8) as usize] >> (p % 8)) & 1;
            raw |= u64::from(bit) << i;
        }
        raw
    }

    /// Writes the low `size` bits of `raw` into the signal's positions in `data`.
    pub fn insert_bits(&self, data: &mut [u8], raw: u64) {
        for (i, p) in self.positions().enumerate() {
            let byte = &mut data[(p / 8) as usize];
            let mask = 1u8 << (p % 8);
            if (raw >> i) & 1 == 1 {
                *byte |= mask;
            } else {
                *byte &= !mask;
            }
        }
    }

    /// The raw integer (sign-extended when signed).
    pub fn decode_raw(&self, data: &[u8]) -> i128 {
        let bits = self.extract_bits(data);
        if self.signed && self.size < 64 && (bits >> (self.size - 1)) & 1 == 1 {
            i128::from(bits) - (1i128 << self.size)
        } else if self.signed && self.size == 64 {
            i128::from(bits as i64)
        } else {
            i128::from(bits)
        }
    }

    /// The physical value.
    pub fn decode(&self, data: &[u8]) -> f64 {
        let value = match self.value {
            ValueKind::Integer => self.decode_raw(data) as f64,
            ValueKind::Float32 => f64::from(f32::from_bits(self.extract_bits(data) as u32)),
            ValueKind::Float64 => f64::from_bits(self.extract_bits(data)),
        };
        value * self.factor + self.offset
    }

    /// Raw integer for a physical value (rounded to the nearest step), range-checked.
    pub fn raw_for(&self, physical: f64) -> Result<i128, CodecError> {
        if !physical.is_finite() {
            return Err(CodecError::Invalid(format!(
                "value {physical} is not finite"
            )));
        }
        let raw = ((physical - self.offset) / self.factor).round();
        let (lo, hi) = self.raw_range();
        if raw < lo as f64 || raw > hi as f64 {
            let a = lo as f64 * self.factor + self.offset;
            let b = hi as f64 * self.factor + self.offset;
            return Err(CodecError::OutOfRange {
                physical,
                min: a.min(b),
                max: a.max(b),
            });
        }
        Ok(raw as i128)
    }

    /// Writes a physical value into `data`.
    pub fn encode(&self, data: &mut [u8], physical: f64) -> Result<(), CodecError> {
        self.check(data.len())?;
        let bits = match self.value {
            ValueKind::Integer => self.raw_for(physical)? as u64,
            ValueKind::Float32 | ValueKind::Float64 => {
                let v = (physical - self.offset) / self.factor;
                let fits = match self.value {
                    ValueKind::Float32 => v.abs() <= f64::from(f32::MAX),
                    _ => true,
                };
                if !v.is_finite() || !fits {
                    return Err(CodecError::Invalid(format!(
                        "value {physical} does not fit the signal's IEEE float"
                    )));
                }
                match self.value {
                    ValueKind::Float32 => u64::from((v as f32).to_bits()),
                    _ => v.to_bits(),
                }
            }
        };
        self.insert_bits(data, bits);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layout(start_bit: u32, size: u32, byte_order: ByteOrder, signed: bool) -> SignalLayout {
        SignalLayout {
            start_bit,
            size,
            byte_order,
            signed,
            factor: 1.0,
            offset: 0.0,
            value: ValueKind::Integer,
        }
    }

    #[test]
    fn ieee_floats_carry_their_bits_in_either_byte_order() {
        let f = SignalLayout {
            value: ValueKind::Float32,
            factor: 2.0,
            ..layout(0, 32, ByteOrder::Intel, false)
        };
        let mut d = [0u8; 8];
        f.encode(&mut d, 3.0).unwrap();
        assert_eq!(d[..4], 1.5f32.to_le_bytes());
        assert_eq!(f.decode(&d), 3.0);
        let m = SignalLayout {
            value: ValueKind::Float64,
            ..layout(7, 64, ByteOrder::Motorola, false)
        };
        m.encode(&mut d, -1234.5678).unwrap();
        assert_eq!(d, (-1234.5678f64).to_be_bytes());
        assert_eq!(m.decode(&d), -1234.5678);
        assert!(f.encode(&mut d, 1e300).is_err());
        let short = SignalLayout {
            value: ValueKind::Float32,
            ..layout(0, 16, ByteOrder::Intel, false)
        };
        assert!(short.check(8).is_err());
    }

    #[test]
    fn intel_and_motorola_place_the_same_value_differently() {
        let mut d = [0u8; 8];
        layout(8, 16, ByteOrder::Intel, false)
            .encode(&mut d, 0x1234 as f64)
            .unwrap();
        assert_eq!(d[1..3], [0x34, 0x12]);
        let mut d = [0u8; 8];
        layout(15, 16, ByteOrder::Motorola, false)
            .encode(&mut d, 0x1234 as f64)
            .unwrap();
        assert_eq!(d[1..3], [0x12, 0x34]);
    }

    #[test]
    fn signed_values_sign_extend_and_ranges_are_enforced() {
        let l = SignalLayout {
            factor: 0.5,
            offset: 0.0,
            ..layout(4, 8, ByteOrder::Intel, true)
        };
        let mut d = [0u8; 8];
        l.encode(&mut d, -3.0).unwrap();
        assert_eq!(l.decode_raw(&d), -6);
        assert_eq!(l.decode(&d), -3.0);
        assert!(matches!(
            l.encode(&mut d, 64.0),
            Err(CodecError::OutOfRange { .. })
        ));
        assert!(matches!(
            l.encode(&mut d, f64::NAN),
            Err(CodecError::Invalid(_))
        ));
    }

    #[test]
    fn a_signal_past_the_frame_end_does_not_fit() {
        assert_eq!(
            layout(60, 8, ByteOrder::Intel, false).check(8),
            Err(CodecError::DoesNotFit { frame_len: 8 })
        );
        assert_eq!(
            layout(59, 8, ByteOrder::Motorola, false).check(8),
            Err(CodecError::DoesNotFit { frame_len: 8 })
        );
        assert!(layout(56, 8, ByteOrder::Intel, false).check(8).is_ok());
        assert!(layout(63, 8, ByteOrder::Motorola, false).check(8).is_ok());
    }

    #[test]
    fn encoding_leaves_other_bits_alone() {
        let mut d = [0xFFu8; 8];
        layout(12, 4, ByteOrder::Intel, false)
            .encode(&mut d, 0.0)
            .unwrap();
        assert_eq!(d, [0xFF, 0x0F, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF]);
    }
}
