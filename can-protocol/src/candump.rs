//! candump log lines (can-utils' `candump -l` format, which python-can's LogReader reads):
//! `(1436509052.249713) vcan0 123#DEADBEEF`. Standard identifiers as 3 hex digits, extended as
//! 8; remote frames `123#R` (optionally with a length digit, `123#R4`).

use crate::frame::CanFrame;

/// Seconds with six decimals as candump and socketcand write them (`1436509052.249713`).
pub fn seconds_text(timestamp_s: f64) -> String {
    let secs = timestamp_s.floor();
    let micros = ((timestamp_s - secs) * 1e6).round().min(999_999.0);
    format!("{secs:.0}.{micros:06.0}")
}

/// One log line for `frame` received at `timestamp_s` on `interface`.
pub fn format_line(timestamp_s: f64, interface: &str, frame: &CanFrame) -> String {
    let stamp = seconds_text(timestamp_s);
    let id = if frame.is_extended() {
        format!("{:08X}", frame.id())
    } else {
        format!("{:03X}", frame.id())
    };
    let body = if frame.is_fd() {
        // can-utils' CAN FD form: `##`, the flags nibble (1: bit rate switch), the data.
        let data: String = frame.data().iter().map(|b| format!("{b:02X}")).collect();
        format!("#{:X}{data}", u8::from(frame.bit_rate_switch()))
    } else if frame.is_remote() {
        if frame.dlc() > 0 {
            format!("R{}", frame.dlc())
        } else {
            "R".to_string()
        }
    } else {
        frame.data().iter().map(|b| format!("{b:02X}")).collect()
    };
    format!("({stamp}) {interface} {id}#{body}")
}

/// Parses a log line into (timestamp, interface, frame).
/// A line that is not a candump log line, and what about it is not.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("not a candump log line ({what}): {line:?}")]
pub struct CandumpError {
    pub what: String,
    pub line: String,
}

pub fn parse_line(line: &str) -> Result<(f64, String, CanFrame), CandumpError> {
    let bad = |what: &str| CandumpError {
        what: what.to_string(),
        line: line.to_string(),
    };
    let line = line.trim();
    let rest = line.strip_prefix('(').ok_or_else(|| bad("no timestamp"))?;
    let (stamp, rest) = rest
        .split_once(')')
        .ok_or_else(|| bad("no closing parenthesis"))?;
    let timestamp: f64 = stamp.parse().map_err(|_| bad("timestamp"))?;
    let mut parts = rest.split_whitespace();
    let interface = parts.next().ok_or_else(|| bad("no interface"))?.to_string();
    let frame = parts.next().ok_or_else(|| bad("no frame"))?;
    let (id_hex, body) = frame.split_once('#').ok_or_else(|| bad("no '#'"))?;
    let extended = id_hex.len() > 3;
    let id = u32::from_str_radix(id_hex, 16).map_err(|_| bad("identifier"))?;
    let hex = |digits: &str| -> Result<Vec<u8>, CandumpError> {
        if digits.len() % 2 != 0 {
            return Err(bad("odd number of data digits"));
        }
        (0..digits.len())
            .step_by(2)
            .map(|i| u8::from_str_radix(&digits[i..i + 2], 16))
            .collect::<Result<Vec<u8>, _>>()
            .map_err(|_| bad("data"))
    };
    let frame = if let Some(fd) = body.strip_prefix('#') {
        let mut chars = fd.chars();
        let flags = chars
            .next()
            .and_then(|c| c.to_digit(16))
            .ok_or_else(|| bad("CAN FD flags"))?;
        CanFrame::fd(id, extended, &hex(chars.as_str())?, flags & 1 != 0)
    } else if let Some(len) = body.strip_prefix('R') {
        let len = if len.is_empty() {
            0
        } else {
            len.parse().map_err(|_| bad("remote length"))?
        };
        CanFrame::remote(id, extended, len)
    } else {
        CanFrame::new(id, extended, &hex(body)?)
    };
    Ok((
        timestamp,
        interface,
        frame.ok_or_else(|| bad("identifier or length out of range"))?,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_round_trip_in_candump_format() {
        let f = CanFrame::new(0x123, false, &[0xDE, 0xAD, 0xBE, 0xEF]).unwrap();
        let line = format_line(1436509052.249713, "vcan0", &f);
        assert_eq!(line, "(1436509052.249713) vcan0 123#DEADBEEF");
        assert_eq!(
            parse_line(&line).unwrap(),
            (1436509052.249713, "vcan0".to_string(), f)
        );
        let e = CanFrame::new(0x18DAF110, true, &[]).unwrap();
        assert_eq!(format_line(0.5, "can0", &e), "(0.500000) can0 18DAF110#");
        let r = CanFrame::remote(0x7DF, false, 0).unwrap();
        assert_eq!(format_line(1.0, "bus", &r), "(1.000000) bus 7DF#R");
        assert!(parse_line("123#DEAD").is_err());
        assert!(parse_line("(1.0) vcan0 123#DEA").is_err());
        let fd = CanFrame::fd(0x123, false, &[0x11; 12], true).unwrap();
        let line = format_line(2.0, "vcan0", &fd);
        assert_eq!(line, format!("(2.000000) vcan0 123##1{}", "11".repeat(12)));
        assert_eq!(parse_line(&line).unwrap().2, fd);
        assert!(parse_line("(1.0) vcan0 123##1DEAD").unwrap().2.is_fd());
        assert!(
            parse_line("(1.0) vcan0 123##1DEADBEEFDEADBEEF00").is_err(),
            "9 bytes"
        );
    }
}
