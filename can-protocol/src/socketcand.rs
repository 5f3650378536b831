//! The socketcand rawmode protocol (linux-can/socketcand doc/protocol.md), as text: every
//! message is `< ... >` in ASCII, no newline needed.
//!
//! - server greeting `< hi >`; client `< open BUS >` -> `< ok >`; client `< rawmode >` ->
//!   `< ok >`; `< echo >` is answered `< echo >`; anything unknown `< error unknown command >`;
//! - server to client `< frame ID SEC.USEC DATA >`: ID `%03X` (standard) or `%08X` (extended),
//!   DATA uppercase hex without spaces (an empty frame leaves two spaces before `>`);
//! - client to server `< send ID DLC B0 B1 ... >`: DLC decimal 0-8, bytes of 1-2 hex digits; a
//!   byte count that disagrees with DLC is refused.
//!
//! [`Splitter`] cuts a byte stream into elements with a bounded length, so a peer that sends
//! garbage or never closes an element cannot grow the buffer without bound.

use crate::frame::CanFrame;

/// One protocol element.
#[derive(Debug, Clone, PartialEq)]
pub enum Element {
    Hi,
    Ok,
    Echo,
    Error(String),
    Open(String),
    RawMode,
    /// A received frame with its timestamp (server to client).
    Frame {
        frame: CanFrame,
        timestamp_s: f64,
    },
    /// A frame to transmit (client to server).
    Send(CanFrame),
    /// An error frame the controller reported (`< error CLASS SECONDS >`, the SocketCAN
    /// error class bits in hex).
    ErrorFrame {
        class: u32,
        timestamp_s: f64,
    },
}

/// The names of the error classes set in a SocketCAN error frame's class bits
/// (`linux/can/error.h`).
pub fn error_class_names(class: u32) -> Vec<&'static str> {
    const NAMES: [&str; 10] = [
        "transmit timeout",
        "lost arbitration",
        "controller problem",
        "protocol violation",
        "transceiver status",
        "no acknowledge on transmission",
        "bus-off",
        "bus error",
        "controller restarted",
        "error counters",
    ];
    let names: Vec<&str> = (0..NAMES.len())
        .filter(|i| class & (1 << i) != 0)
        .map(|i| NAMES[i])
        .collect();
    if names.is_empty() {
        vec!["unclassified"]
    } else {
        names
    }
}

fn id_text(frame: &CanFrame) -> String {
    if frame.is_extended() {
        format!("{:08X}", frame.id())
    } else {
        format!("{:03X}", frame.id())
    }
}

/// The element as the protocol writes it.
pub fn format(element: &Element) -> String {
    match element {
        Element::Hi => "< hi >".into(),
        Element::Ok => "< ok >".into(),
        Element::Echo => "< echo >".into(),
        Element::Error(what) => format!("< error {what} >"),
        Element::Open(bus) => format!("< open {bus} >"),
        Element::RawMode => "< rawmode >".into(),
        Element::Frame { frame, timestamp_s } => {
            let stamp = crate::candump::seconds_text(*timestamp_s);
            let data: String = frame.data().iter().map(|b| format!("{b:02X}")).collect();
            if frame.is_fd() {
                format!(
                    "< fdframe {} {:02X} {stamp} {data} >",
                    id_text(frame),
                    fd_flags(frame)
                )
            } else {
                format!("< frame {} {stamp} {data} >", id_text(frame))
            }
        }
        Element::Send(frame) if frame.is_fd() => {
            let mut s = format!(
                "< fdsend {} {:02X} {}",
                id_text(frame),
                fd_flags(frame),
                frame.dlc()
            );
            for b in frame.data() {
                s.push_str(&format!(" {b:02X}"));
            }
            s.push_str(" >");
            s
        }
        Element::Send(frame) => {
            let mut s = format!("< send {} {}", id_text(frame), frame.dlc());
            for b in frame.data() {
                s.push_str(&format!(" {b:02X}"));
            }
            s.push_str(" >");
            s
        }
        Element::ErrorFrame { class, timestamp_s } => {
            let stamp = crate::candump::seconds_text(*timestamp_s);
            format!("< error {class:03X} {stamp} >")
        }
    }
}

/// The CAN FD flags byte of `canfd_frame` (`CANFD_BRS` 0x01; ESI is never sent).
fn fd_flags(frame: &CanFrame) -> u8 {
    u8::from(frame.bit_rate_switch())
}

/// Hex data as written in a received frame (`0A0B0C`).
fn hex_data(data: &[&str]) -> Result<Vec<u8>, String> {
    let hex = data.first().copied().unwrap_or("");
    if data.len() > 1 || hex.len() % 2 != 0 {
        return Err(format!("bad frame data {data:?}"));
    }
    (0..hex.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&hex[i..i + 2], 16))
        .collect::<Result<Vec<u8>, _>>()
        .map_err(|_| format!("bad frame data {hex:?}"))
}

/// Data bytes as written in a send command (`0A 0B 0C`), `len` of them (`what`: how the
/// command names its length, `DLC` or `length`).
fn send_bytes(what: &str, len: &str, bytes: &[&str], max: usize) -> Result<Vec<u8>, String> {
    let len: usize = len.parse().map_err(|_| format!("bad {what} {len:?}"))?;
    if len > max || bytes.len() != len {
        return Err(format!(
            "{what} {len} does not match {} data bytes",
            bytes.len()
        ));
    }
    bytes
        .iter()
        .map(|b| {
            (b.len() <= 2)
                .then(|| u8::from_str_radix(b, 16).ok())
                .flatten()
        })
        .collect::<Option<Vec<u8>>>()
        .ok_or_else(|| format!("bad data bytes {bytes:?}"))
}

/// Parses one element (the text between and including `<` and `>`).
/// Why a `< ... >` element could not be read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct ElementError(pub String);

impl From<String> for ElementError {
    fn from(s: String) -> Self {
        ElementError(s)
    }
}

impl From<&str> for ElementError {
    fn from(s: &str) -> Self {
        ElementError(s.to_string())
    }
}

pub fn parse(text: &str) -> Result<Element, ElementError> {
    parse_text(text).map_err(ElementError)
}

fn parse_text(text: &str) -> Result<Element, String> {
    let inner = text
        .trim()
        .strip_prefix('<')
        .and_then(|t| t.strip_suffix('>'))
        .ok_or_else(|| format!("not a `< ... >` element: {text:?}"))?;
    let words: Vec<&str> = inner.split_whitespace().collect();
    let id = |s: &str| -> Result<(u32, bool), String> {
        let id = u32::from_str_radix(s, 16).map_err(|_| format!("bad identifier {s:?}"))?;
        Ok((id, s.len() > 3))
    };
    match words.as_slice() {
        ["hi"] => Ok(Element::Hi),
        ["ok"] => Ok(Element::Ok),
        ["echo"] => Ok(Element::Echo),
        ["rawmode"] => Ok(Element::RawMode),
        ["open", bus] => Ok(Element::Open(bus.to_string())),
        ["error", class, stamp]
            if stamp.contains('.') && u32::from_str_radix(class, 16).is_ok() =>
        {
            match (u32::from_str_radix(class, 16), stamp.parse::<f64>()) {
                (Ok(class), Ok(timestamp_s)) => Ok(Element::ErrorFrame { class, timestamp_s }),
                _ => Ok(Element::Error(words[1..].join(" "))),
            }
        }
        ["error", rest @ ..] => Ok(Element::Error(rest.join(" "))),
        ["frame", ident, stamp, data @ ..] => {
            let (id, extended) = id(ident)?;
            let timestamp_s: f64 = stamp
                .parse()
                .map_err(|_| format!("bad timestamp {stamp:?}"))?;
            let bytes = hex_data(data)?;
            let frame = CanFrame::new(id, extended, &bytes).ok_or("frame out of range")?;
            Ok(Element::Frame { frame, timestamp_s })
        }
        ["fdframe", ident, flags, stamp, data @ ..] => {
            let (id, extended) = id(ident)?;
            let flags =
                u8::from_str_radix(flags, 16).map_err(|_| format!("bad FD flags {flags:?}"))?;
            let timestamp_s: f64 = stamp
                .parse()
                .map_err(|_| format!("bad timestamp {stamp:?}"))?;
            let bytes = hex_data(data)?;
            let frame = CanFrame::fd(id, extended, &bytes, flags & 0x01 != 0)
                .ok_or("frame out of range (an FD length is 0-8, 12, 16, 20, 24, 32, 48 or 64)")?;
            Ok(Element::Frame { frame, timestamp_s })
        }
        ["send", ident, dlc, bytes @ ..] => {
            let (id, extended) = id(ident)?;
            let data = send_bytes("DLC", dlc, bytes, 8)?;
            CanFrame::new(id, extended, &data)
                .map(Element::Send)
                .ok_or_else(|| "frame out of range".into())
        }
        ["fdsend", ident, flags, len, bytes @ ..] => {
            let (id, extended) = id(ident)?;
            let flags =
                u8::from_str_radix(flags, 16).map_err(|_| format!("bad FD flags {flags:?}"))?;
            let data = send_bytes("length", len, bytes, crate::frame::MAX_FD_LEN)?;
            CanFrame::fd(id, extended, &data, flags & 0x01 != 0)
                .map(Element::Send)
                .ok_or_else(|| {
                    "frame out of range (an FD length is 0-8, 12, 16, 20, 24, 32, 48 or 64)".into()
                })
        }
        _ => Err("unknown command".into()),
    }
}

/// What the splitter found in the stream.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Piece {
    /// A complete `< ... >` element.
    Element(String),
    /// An element longer than the limit (discarded up to its `>`), or a run of bytes outside
    /// any element that are not whitespace (one piece per run).
    Garbage,
}

/// Cuts a byte stream into `< ... >` elements of bounded length.
#[derive(Debug, Clone)]
pub struct Splitter {
    buf: Vec<u8>,
    max_len: usize,
    in_element: bool,
    overlong: bool,
    /// Inside a run of bytes outside any element (reported once per run).
    in_garbage: bool,
}

impl Splitter {
    /// A splitter refusing elements longer than `max_len` bytes.
    pub fn new(max_len: usize) -> Self {
        Splitter {
            buf: Vec::new(),
            max_len,
            in_element: false,
            overlong: false,
            in_garbage: false,
        }
    }

    /// Feeds received bytes; returns the pieces completed by them.
    pub fn push(&mut self, bytes: &[u8]) -> Vec<Piece> {
        let mut out = Vec::new();
        for &b in bytes {
            if !self.in_element {
                if b == b'<' {
                    self.in_element = true;
                    self.in_garbage = false;
                    self.overlong = false;
                    self.buf.clear();
                    self.buf.push(b);
                } else if !b.is_ascii_whitespace() && !self.in_garbage {
                    self.in_garbage = true;
                    out.push(Piece::Garbage);
                }
                continue;
            }
            if b == b'>' {
                self.in_element = false;
                if self.overlong {
                    out.push(Piece::Garbage);
                } else {
                    self.buf.push(b);
                    match String::from_utf8(std::mem::take(&mut self.buf)) {
                        Ok(s) => out.push(Piece::Element(s)),
                        Err(_) => out.push(Piece::Garbage),
                    }
                }
                continue;
            }
            if self.buf.len() >= self.max_len {
                self.overlong = true;
                self.buf.clear();
            } else if !self.overlong {
                self.buf.push(b);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn can_fd_frames_go_as_fdframe_and_fdsend() {
        let f = CanFrame::fd(0x123, false, &[0xAB; 12], true).unwrap();
        let rx = Element::Frame {
            frame: f,
            timestamp_s: 3.25,
        };
        let text = format(&rx);
        assert_eq!(
            text,
            format!("< fdframe 123 01 3.250000 {} >", "AB".repeat(12))
        );
        assert_eq!(parse(&text).unwrap(), rx);
        let tx = format(&Element::Send(f));
        assert!(tx.starts_with("< fdsend 123 01 12 AB AB"), "{tx}");
        assert_eq!(parse(&tx).unwrap(), Element::Send(f));
        assert!(parse("< fdsend 123 00 13 00 00 00 00 00 00 00 00 00 00 00 00 00 >").is_err());
    }

    #[test]
    fn an_error_frame_is_told_from_an_error_message() {
        let e = parse("< error 040 1718000000.000125 >").unwrap();
        assert_eq!(
            e,
            Element::ErrorFrame {
                class: 0x40,
                timestamp_s: 1718000000.000125
            }
        );
        assert_eq!(format(&e), "< error 040 1718000000.000125 >");
        assert_eq!(error_class_names(0x40), ["bus-off"]);
        assert_eq!(
            error_class_names(0x24),
            ["controller problem", "no acknowledge on transmission"]
        );
        assert_eq!(
            parse("< error unknown command >").unwrap(),
            Element::Error("unknown command".into())
        );
    }

    #[test]
    fn frames_and_sends_format_as_the_protocol_writes_them() {
        let f = CanFrame::new(0x123, false, &[0x01, 0xAB]).unwrap();
        assert_eq!(
            format(&Element::Frame {
                frame: f,
                timestamp_s: 12.5
            }),
            "< frame 123 12.500000 01AB >"
        );
        let empty = CanFrame::new(0x1ABCDE, true, &[]).unwrap();
        assert_eq!(
            format(&Element::Frame {
                frame: empty,
                timestamp_s: 1.0
            }),
            "< frame 001ABCDE 1.000000  >"
        );
        assert_eq!(format(&Element::Send(f)), "< send 123 2 01 AB >");
    }

    #[test]
    fn parses_what_python_can_and_servers_send() {
        let f = CanFrame::new(0x123, false, &[0x01, 0x0A, 0xFF]).unwrap();
        assert_eq!(parse("< send 123 3 1 a ff >"), Ok(Element::Send(f)));
        assert_eq!(
            parse("< frame 123 12.500000 010AFF >"),
            Ok(Element::Frame {
                frame: f,
                timestamp_s: 12.5
            })
        );
        let empty = CanFrame::new(0x7FF, false, &[]).unwrap();
        assert_eq!(
            parse("< frame 7FF 1.000000  >"),
            Ok(Element::Frame {
                frame: empty,
                timestamp_s: 1.0
            })
        );
        assert_eq!(parse("< open vcan0 >"), Ok(Element::Open("vcan0".into())));
        assert_eq!(
            parse("< error could not open bus >"),
            Ok(Element::Error("could not open bus".into()))
        );
        assert!(parse("< send 123 3 1 a >")
            .unwrap_err()
            .0
            .contains("does not match"));
        assert!(parse("< send 123 1 100 >").is_err());
        assert_eq!(parse("< launch >"), Err("unknown command".into()));
        assert_eq!(
            parse("< launch >").unwrap_err().to_string(),
            "unknown command"
        );
    }

    #[test]
    fn the_splitter_bounds_elements_and_flags_garbage() {
        let mut s = Splitter::new(32);
        let mut got = s.push(b"< hi >< open ");
        got.extend(s.push(b"vcan0 >junk<"));
        got.extend(s.push(&[b'x'; 100]));
        got.extend(s.push(b">< ok >"));
        assert_eq!(
            got,
            vec![
                Piece::Element("< hi >".into()),
                Piece::Element("< open vcan0 >".into()),
                Piece::Garbage,
                Piece::Garbage,
                Piece::Element("< ok >".into()),
            ]
        );
    }
}
