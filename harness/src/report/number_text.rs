//! Numbers as the trace CSV prints them, without the `fmt` machinery: the shortest decimal
//! that parses back to the identical `f64` (digits by `ryu`), laid out exactly as Rust's
//! `Display` (`{}`) and `LowerExp` (`{:e}`) lay them out; integers by `itoa`; time with six
//! decimals. The bytes are the same as `write!` gave (held by the tests, over random bit
//! patterns); only the time it takes differs.

/// Whether `ryu` and `fmt` must agree on `v`: two shortest decimals can be equally near a
/// double only when the double is their midpoint, that is when its exact decimal expansion
/// has at most 18 significant digits. A double `m 2^-k` (m odd) has the digits of `m 5^k`;
/// at 19 or more there is no tie to break differently. Integers below 2^53 print exactly.
fn no_tie_possible(v: f64) -> bool {
    let bits = v.to_bits();
    let exp_bits = ((bits >> 52) & 0x7ff) as i32;
    let frac = bits & ((1u64 << 52) - 1);
    let (mut m, mut e) = if exp_bits == 0 {
        (frac, -1074)
    } else {
        (frac | (1u64 << 52), exp_bits - 1075)
    };
    let zeros = m.trailing_zeros() as i32;
    m >>= zeros;
    e += zeros;
    if e >= 0 {
        return v.abs() < 9_007_199_254_740_992.0;
    }
    // m 5^k >= 10^18, in integers: 5^26 > 10^18 already.
    let k = -e;
    k >= 26 || u128::from(m) * 5u128.pow(k as u32) >= 1_000_000_000_000_000_000
}

/// Appends `v` as `{}` prints it (plain decimal) when `plain`, else as `{:e}` prints it.
/// `v` must be finite and non-zero.
pub fn push_shortest(buf: &mut Vec<u8>, v: f64, plain: bool) {
    if !no_tie_possible(v) {
        use std::io::Write;
        let _ = if plain {
            write!(buf, "{v}")
        } else {
            write!(buf, "{v:e}")
        };
        return;
    }
    let mut ryu_buf = ryu::Buffer::new();
    let text = ryu_buf.format_finite(v).as_bytes();
    // Most values: ryu's layout already is fmt's, but for the `.0` of an integral value.
    let has_exp = text.contains(&b'e');
    if plain && !has_exp {
        buf.extend_from_slice(text.strip_suffix(b".0").unwrap_or(text));
        return;
    }
    if !plain && has_exp {
        buf.extend_from_slice(text);
        return;
    }
    // Split ryu's text into sign, significant digits and the decimal exponent of the first
    // digit (value = 0.d1 d2 ... x 10^point).
    let (negative, body) = match text.split_first() {
        Some((b'-', rest)) => (true, rest),
        _ => (false, text),
    };
    let (mantissa, exp) = match body.iter().position(|&b| b == b'e') {
        Some(i) => (&body[..i], parse_exp(&body[i + 1..])),
        None => (body, 0),
    };
    let mut digits = [0u8; 24];
    let mut n = 0;
    let mut point = None;
    for &b in mantissa {
        if b == b'.' {
            point = Some(n);
        } else {
            digits[n] = b;
            n += 1;
        }
    }
    let int_len = point.unwrap_or(n) as i32;
    // Strip leading zeros (0.00123) and trailing zeros (120.0), moving the point.
    let first = digits[..n].iter().position(|&d| d != b'0').unwrap_or(n);
    let last = digits[..n]
        .iter()
        .rposition(|&d| d != b'0')
        .map_or(first, |i| i + 1);
    let sig = &digits[first..last];
    let point = int_len - first as i32 + exp;
    if negative {
        buf.push(b'-');
    }
    if plain {
        if point <= 0 {
            buf.extend_from_slice(b"0.");
            buf.extend(std::iter::repeat_n(b'0', (-point) as usize));
            buf.extend_from_slice(sig);
        } else if point as usize >= sig.len() {
            buf.extend_from_slice(sig);
            buf.extend(std::iter::repeat_n(b'0', point as usize - sig.len()));
        } else {
            buf.extend_from_slice(&sig[..point as usize]);
            buf.push(b'.');
            buf.extend_from_slice(&sig[point as usize..]);
        }
    } else {
        buf.push(sig[0]);
        if sig.len() > 1 {
            buf.push(b'.');
            buf.extend_from_slice(&sig[1..]);
        }
        buf.push(b'e');
        buf.extend_from_slice(itoa::Buffer::new().format(point - 1).as_bytes());
    }
}

fn parse_exp(text: &[u8]) -> i32 {
    let (neg, digits) = match text.split_first() {
        Some((b'-', rest)) => (true, rest),
        _ => (false, text),
    };
    let e = digits
        .iter()
        .fold(0i32, |acc, &d| acc * 10 + i32::from(d - b'0'));
    if neg {
        -e
    } else {
        e
    }
}

/// Appends `v` with exactly six decimals, as `{:.6}` prints it.
pub fn push_micro(buf: &mut Vec<u8>, v: f64) {
    // Values the trace holds (times of a case) are far inside the range where the scaled
    // value is an exact integer count of microseconds after rounding; elsewhere, `fmt`.
    let scaled = v * 1e6;
    if v.is_finite() && scaled.abs() < 1e15 {
        let rounded = scaled.round_ties_even();
        // `{:.6}` rounds the exact binary value half to even; the scaled product may round
        // in the multiplication, so check the result against fmt where it sits near a tie.
        if (scaled - scaled.trunc()).abs() != 0.5 && ((scaled - rounded).abs() - 0.5).abs() > 1e-6 {
            let micros = rounded as i64;
            if micros < 0 || (micros == 0 && v.is_sign_negative()) {
                buf.push(b'-');
            }
            let m = micros.unsigned_abs();
            buf.extend_from_slice(itoa::Buffer::new().format(m / 1_000_000).as_bytes());
            buf.push(b'.');
            let frac = m % 1_000_000;
            let mut digits = itoa::Buffer::new();
            let text = digits.format(frac).as_bytes();
            buf.extend(std::iter::repeat_n(b'0', 6 - text.len()));
            buf.extend_from_slice(text);
            return;
        }
    }
    use std::io::Write;
    let _ = write!(buf, "{v:.6}");
}

/// Appends an integer.
pub fn push_int(buf: &mut Vec<u8>, v: i64) {
    buf.extend_from_slice(itoa::Buffer::new().format(v).as_bytes());
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    /// A deterministic stream of awkward f64 values: random bit patterns (every exponent),
    /// plus values near the layout thresholds.
    fn samples() -> Vec<f64> {
        let mut x = 0x9E37_79B9_7F4A_7C15u64;
        let mut out = Vec::new();
        for _ in 0..300_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let v = f64::from_bits(x);
            if v.is_finite() && v != 0.0 {
                out.push(v);
            }
            // Values of the size a trace holds.
            out.push((x >> 11) as f64 / (1u64 << 53) as f64 * 10f64.powi((x % 24) as i32 - 8));
        }
        // Few fractional bits just under the threshold, where ties are nearest.
        for k in 0..200_000u64 {
            let m = (1u64 << 52) | (k.wrapping_mul(0x9E37_79B9) & ((1 << 52) - 1));
            for shift in 0..8 {
                out.push(m as f64 / (1u64 << (4 + shift)) as f64);
                out.push(m as f64 / (1u64 << (10 + 3 * shift)) as f64);
            }
        }
        for base in [
            1e-4,
            1e16,
            1e-5,
            1e15,
            1.0,
            10.0,
            0.1,
            123456.0,
            f64::from_bits(1e16_f64.to_bits() - 1),
        ] {
            for k in -3i64..=3 {
                out.push(f64::from_bits(base.to_bits().wrapping_add_signed(k)));
                out.push(-f64::from_bits(base.to_bits().wrapping_add_signed(k)));
            }
        }
        out.retain(|v| v.is_finite() && *v != 0.0);
        out
    }

    #[test]
    fn shortest_is_byte_for_byte_what_fmt_prints() {
        for v in samples() {
            for plain in [true, false] {
                let mut ours = Vec::new();
                push_shortest(&mut ours, v, plain);
                let mut fmt = Vec::new();
                if plain {
                    write!(fmt, "{v}").unwrap();
                } else {
                    write!(fmt, "{v:e}").unwrap();
                }
                assert_eq!(
                    String::from_utf8_lossy(&ours),
                    String::from_utf8_lossy(&fmt),
                    "{:#x}",
                    v.to_bits()
                );
            }
        }
    }

    #[test]
    fn micro_is_byte_for_byte_what_fmt_prints() {
        let mut times: Vec<f64> = (0..2_000_000).map(|k| k as f64 * 0.001).collect();
        times.extend((0..200_000).map(|k| k as f64 * 0.0005 + 1e-9));
        times.extend((0..100_000).map(|k| -(k as f64) * 0.0137));
        times.extend(samples().into_iter().filter(|v| v.abs() < 1e12));
        times.extend([0.0, -0.0, 0.0000005, 0.0000015, 2.5e-6, 1e9 + 0.5e-6]);
        for v in times {
            let mut ours = Vec::new();
            push_micro(&mut ours, v);
            let fmt = format!("{v:.6}");
            assert_eq!(
                String::from_utf8_lossy(&ours),
                fmt,
                "{v:e} {:#x}",
                v.to_bits()
            );
        }
    }

    #[test]
    fn integers_print_as_fmt_does() {
        for v in [0i64, -1, 7, 1 << 52, -(1 << 53) + 1] {
            let mut ours = Vec::new();
            push_int(&mut ours, v);
            assert_eq!(String::from_utf8(ours).unwrap(), v.to_string());
        }
    }
}
