//! ISO-TP (ISO 15765-2:2016) on classic CAN and CAN FD, normal addressing: a message of up
//! to 4095 bytes cut into frames and put together again, with the receiver's flow control.
//!
//! | frame | first byte (PCI) | then |
//! |---|---|---|
//! | single (SF) | `0x0L`, L = 1..7 bytes | the data |
//! | single, CAN FD escape | `0x00`, the next byte the length 8..62 | the data |
//! | first (FF) | `0x1H`, with the next byte a 12-bit length | TX_DL - 2 data bytes |
//! | first, escape | `0x10 0x00`, then a 32-bit length above 4095 (received only) | TX_DL - 6 data bytes |
//! | consecutive (CF) | `0x2N`, N the sequence number 1, 2, .. 15, 0, 1, .. | up to TX_DL - 1 data bytes |
//! | flow control (FC) | `0x3S`, S: 0 continue, 1 wait, 2 overflow | block size, STmin |
//!
//! TX_DL, the longest frame a sender uses, is 8 on classic CAN and one of CAN FD's lengths
//! 12, 16, 20, 24, 32, 48, 64 on CAN FD; a receiver takes RX_DL from the first frame's
//! length: no consecutive frame may be longer. A single frame on a
//! frame longer than 8 bytes must use the escape.
//!
//! After a first frame the sender waits for a flow control; it then sends up to `block size`
//! consecutive frames (0: all the rest), at least STmin apart, and waits again. STmin is
//! 0..=127 ms (`0x00..=0x7F`) or 100..=900 us (`0xF1..=0xF9`); a reserved value means 127 ms.
//! Without padding a frame is as long as its content (a short last CF, a 3-byte FC); with
//! padding every classic frame is 8 bytes filled with the padding byte. On CAN FD (TX_DL
//! above 8) a frame over 8 bytes is filled up to the next CAN FD length, with the padding
//! byte or 0xCC (ISO 15765-2:2016 10.4.2.3), and a frame of up to 8 bytes stays as long as
//! its content, padding or not (can-isotp without a minimum length). A consecutive frame
//! longer than RX_DL is refused; a short one before the last is refused as too short for
//! the data it must carry. All of it is what can-isotp sends (`tests/tests/isotp.rs`
//! holds this layer to its frames).
//!
//! No I/O and no clock: [`Sender`] and [`Receiver`] answer frames with the frames to send
//! and the separation to keep; the caller owns the bus and the timeouts (N_Bs, waiting for
//! a flow control, and N_Cr, waiting for the next consecutive frame: 1000 ms by default).

use std::time::Duration;

use crate::frame::FD_LENGTHS;

/// The longest message a first frame's 12-bit length can carry.
pub const MAX_MESSAGE_LEN: usize = 4095;
/// The most data a single frame carries on classic CAN.
pub const MAX_SINGLE_LEN: usize = 7;
/// TX_DL on classic CAN.
pub const CLASSIC_DL: usize = 8;
/// The fill of a CAN FD frame rounded up to a CAN FD length when no padding is given.
pub const FD_FILL: u8 = 0xCC;

/// Whether `tx_dl` is a TX_DL ISO-TP can use: 8, or a CAN FD length above it
/// ([`FD_LENGTHS`]).
pub fn is_tx_dl(tx_dl: usize) -> bool {
    tx_dl == CLASSIC_DL || FD_LENGTHS.contains(&tx_dl)
}

/// The shortest CAN FD frame length that holds `len` bytes (`len` itself up to 8).
fn fd_len(len: usize) -> usize {
    if len <= CLASSIC_DL {
        return len;
    }
    FD_LENGTHS.into_iter().find(|&l| len <= l).unwrap_or(len)
}

/// What a protocol error is about.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum IsoTpError {
    #[error("an empty message cannot be sent")]
    Empty,
    #[error("a message of {0} bytes is longer than ISO-TP's {MAX_MESSAGE_LEN}")]
    TooLong(usize),
    #[error("an empty frame has no protocol byte")]
    EmptyFrame,
    #[error("frame type {0:#x} is not one of ISO-TP's (0 single, 1 first, 2 consecutive, 3 flow control)")]
    UnknownFrameType(u8),
    #[error("a {kind} frame of {len} bytes is too short")]
    Short { kind: &'static str, len: usize },
    #[error("a single frame says {0} bytes (1..=7 on classic CAN)")]
    BadSingleLength(usize),
    #[error(
        "a single frame of {0} bytes without the CAN FD escape (its length in the second byte)"
    )]
    MissingEscape(usize),
    #[error("a single frame's escaped length {said} does not fit its {len}-byte frame (8..={max})", max = len.saturating_sub(2))]
    BadEscapedLength { said: usize, len: usize },
    #[error("a first frame says {0} bytes (more than a single frame of its length holds)")]
    BadFirstLength(usize),
    #[error("TX_DL {0} is not 8 or a CAN FD length (12, 16, 20, 24, 32, 48, 64)")]
    BadTxDl(usize),
    #[error("a consecutive frame of {len} bytes is longer than the first frame's {rx_dl} (RX_DL)")]
    LongConsecutive { len: usize, rx_dl: usize },
    #[error("a consecutive frame arrived with no message under way")]
    UnexpectedConsecutive,
    #[error("consecutive frame number {got} arrived where {expected} was due")]
    WrongSequence { expected: u8, got: u8 },
    #[error("a flow control arrived with no message waiting for one")]
    UnexpectedFlowControl,
    #[error("the receiver refused the message: overflow (it cannot take {0} bytes)")]
    Overflow(usize),
    #[error("flow status {0} is reserved (0 continue, 1 wait, 2 overflow)")]
    ReservedFlowStatus(u8),
    #[error("a frame that is not a flow control arrived while waiting for one")]
    FlowControlExpected,
}

/// STmin, the least separation between consecutive frames, as its byte carries it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StMin(pub u8);

impl StMin {
    /// The separation it asks for (a reserved byte as the longest, 127 ms, as the standard
    /// tells a sender to read it).
    pub fn duration(self) -> Duration {
        match self.0 {
            0x00..=0x7F => Duration::from_millis(u64::from(self.0)),
            0xF1..=0xF9 => Duration::from_micros(100 * u64::from(self.0 - 0xF0)),
            _ => Duration::from_millis(0x7F),
        }
    }
}

/// How frames are filled on classic CAN: `None`, as long as their content; `Some(byte)`, 8
/// bytes. On CAN FD the byte (or [`FD_FILL`]) rounds a frame over 8 bytes up to a CAN FD
/// length.
pub type Padding = Option<u8>;

fn finish(mut data: Vec<u8>, padding: Padding, tx_dl: usize) -> Vec<u8> {
    if tx_dl > CLASSIC_DL {
        let len = fd_len(data.len());
        data.resize(len, padding.unwrap_or(FD_FILL));
    } else if let Some(p) = padding {
        data.resize(CLASSIC_DL, p);
    }
    data
}

/// A flow control's status.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FlowStatus {
    ContinueToSend,
    Wait,
    Overflow,
}

/// A flow control frame's data on classic CAN.
pub fn flow_control(
    status: FlowStatus,
    block_size: u8,
    st_min: StMin,
    padding: Padding,
) -> Vec<u8> {
    flow_control_on(status, block_size, st_min, padding, CLASSIC_DL)
}

/// A flow control frame's data for a receiver whose own TX_DL is `tx_dl`.
pub fn flow_control_on(
    status: FlowStatus,
    block_size: u8,
    st_min: StMin,
    padding: Padding,
    tx_dl: usize,
) -> Vec<u8> {
    let s = match status {
        FlowStatus::ContinueToSend => 0,
        FlowStatus::Wait => 1,
        FlowStatus::Overflow => 2,
    };
    finish(vec![0x30 | s, block_size, st_min.0], padding, tx_dl)
}

/// What the sender does next.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SendStep {
    /// Frames to put on the bus, in order.
    pub frames: Vec<Vec<u8>>,
    /// The least time between two of them (the receiver's STmin).
    pub separation: Duration,
    /// Whether a flow control is awaited after them (else the message is sent).
    pub await_flow_control: bool,
}

/// The sending side of one message.
#[derive(Debug, Clone)]
pub struct Sender {
    data: Vec<u8>,
    /// Bytes sent so far.
    sent: usize,
    /// Sequence number of the next consecutive frame.
    next_sn: u8,
    padding: Padding,
    tx_dl: usize,
}

impl Sender {
    /// Starts sending `data` on classic CAN: a single frame (done), or a first frame awaiting
    /// a flow control.
    pub fn start(data: &[u8], padding: Padding) -> Result<(Sender, SendStep), IsoTpError> {
        Sender::start_on(data, padding, CLASSIC_DL)
    }

    /// [`Sender::start`] with frames up to `tx_dl` bytes (above 8: CAN FD).
    pub fn start_on(
        data: &[u8],
        padding: Padding,
        tx_dl: usize,
    ) -> Result<(Sender, SendStep), IsoTpError> {
        if !is_tx_dl(tx_dl) {
            return Err(IsoTpError::BadTxDl(tx_dl));
        }
        if data.is_empty() {
            return Err(IsoTpError::Empty);
        }
        if data.len() > MAX_MESSAGE_LEN {
            return Err(IsoTpError::TooLong(data.len()));
        }
        let mut sender = Sender {
            data: data.to_vec(),
            sent: 0,
            next_sn: 1,
            padding,
            tx_dl,
        };
        let len = data.len();
        // A length up to 7 goes in the first byte; a longer single frame (CAN FD) escapes.
        let header = if len <= MAX_SINGLE_LEN { 1 } else { 2 };
        let step = if len + header <= tx_dl {
            let mut f = if header == 1 {
                vec![len as u8]
            } else {
                vec![0x00, len as u8]
            };
            f.extend_from_slice(data);
            sender.sent = len;
            SendStep {
                frames: vec![finish(f, padding, tx_dl)],
                separation: Duration::ZERO,
                await_flow_control: false,
            }
        } else {
            let mut f = vec![0x10 | (len >> 8) as u8, (len & 0xFF) as u8];
            f.extend_from_slice(&data[..tx_dl - 2]);
            sender.sent = tx_dl - 2;
            SendStep {
                frames: vec![f],
                separation: Duration::ZERO,
                await_flow_control: true,
            }
        };
        Ok((sender, step))
    }

    /// Whether every byte has been put in a frame.
    pub fn is_done(&self) -> bool {
        self.sent >= self.data.len()
    }

    /// The receiver's flow control `frame` answered: the next block, a wait, or the refusal.
    pub fn flow_control(&mut self, frame: &[u8]) -> Result<SendStep, IsoTpError> {
        let Some(&pci) = frame.first() else {
            return Err(IsoTpError::EmptyFrame);
        };
        if pci >> 4 != 3 {
            return Err(IsoTpError::FlowControlExpected);
        }
        if self.is_done() {
            return Err(IsoTpError::UnexpectedFlowControl);
        }
        if frame.len() < 3 {
            return Err(IsoTpError::Short {
                kind: "flow control",
                len: frame.len(),
            });
        }
        match pci & 0x0F {
            0 => {}
            1 => {
                return Ok(SendStep {
                    frames: Vec::new(),
                    separation: Duration::ZERO,
                    await_flow_control: true,
                })
            }
            2 => return Err(IsoTpError::Overflow(self.data.len())),
            s => return Err(IsoTpError::ReservedFlowStatus(s)),
        }
        let (block_size, st_min) = (frame[1], StMin(frame[2]));
        let mut frames = Vec::new();
        while !self.is_done() && (block_size == 0 || frames.len() < usize::from(block_size)) {
            let end = (self.sent + self.tx_dl - 1).min(self.data.len());
            let mut f = vec![0x20 | self.next_sn];
            f.extend_from_slice(&self.data[self.sent..end]);
            frames.push(finish(f, self.padding, self.tx_dl));
            self.sent = end;
            self.next_sn = (self.next_sn + 1) & 0x0F;
        }
        Ok(SendStep {
            frames,
            separation: st_min.duration(),
            await_flow_control: !self.is_done(),
        })
    }
}

/// The receiving side's settings: the flow control it sends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ReceiverConfig {
    /// Consecutive frames per block before the next flow control (0: all of them).
    pub block_size: u8,
    pub st_min: StMin,
    pub padding: Padding,
    /// The longest message it takes; a longer first frame is answered with an overflow.
    pub max_len: usize,
    /// Its own TX_DL, which frames its flow controls (8: classic CAN).
    pub tx_dl: usize,
}

impl Default for ReceiverConfig {
    fn default() -> Self {
        ReceiverConfig {
            block_size: 0,
            st_min: StMin(0),
            padding: None,
            max_len: MAX_MESSAGE_LEN,
            tx_dl: CLASSIC_DL,
        }
    }
}

impl ReceiverConfig {
    fn flow_control(&self, status: FlowStatus) -> Vec<u8> {
        let (bs, st) = match status {
            FlowStatus::Overflow => (0, StMin(0)),
            _ => (self.block_size, self.st_min),
        };
        flow_control_on(status, bs, st, self.padding, self.tx_dl)
    }
}

/// What a received frame gives.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Received {
    /// Part of a message; nothing to send.
    Nothing,
    /// A flow control to send back (after a first frame, or a block's last frame).
    FlowControl(Vec<u8>),
    /// A whole message.
    Message(Vec<u8>),
}

#[derive(Debug, Clone)]
struct InProgress {
    len: usize,
    data: Vec<u8>,
    next_sn: u8,
    /// Consecutive frames left in this block (0 with a block size of 0: unbounded).
    left_in_block: u8,
    /// RX_DL: the first frame's length, which every consecutive frame but the last has.
    rx_dl: usize,
}

/// The receiving side: frames in, messages and flow controls out.
#[derive(Debug, Clone, Default)]
pub struct Receiver {
    config: ReceiverConfig,
    in_progress: Option<InProgress>,
}

impl Receiver {
    pub fn new(config: ReceiverConfig) -> Receiver {
        Receiver {
            config,
            in_progress: None,
        }
    }

    /// Whether a message is under way (its next consecutive frame awaited).
    pub fn is_receiving(&self) -> bool {
        self.in_progress.is_some()
    }

    /// Forgets a message under way (its N_Cr timeout ran out).
    pub fn abort(&mut self) {
        self.in_progress = None;
    }

    /// Takes one frame's data. A single or first frame starts a new message (one under way
    /// is dropped, as the standard says); an error leaves the receiver idle.
    pub fn frame(&mut self, frame: &[u8]) -> Result<Received, IsoTpError> {
        let Some(&pci) = frame.first() else {
            return Err(IsoTpError::EmptyFrame);
        };
        match pci >> 4 {
            0 => {
                self.in_progress = None;
                Self::single(pci, frame).map(Received::Message)
            }
            1 => {
                self.in_progress = None;
                let rx_dl = frame.len();
                if rx_dl < CLASSIC_DL || (rx_dl > CLASSIC_DL && !is_tx_dl(rx_dl)) {
                    return Err(IsoTpError::Short {
                        kind: "first",
                        len: frame.len(),
                    });
                }
                let short = (usize::from(pci & 0x0F) << 8) | usize::from(frame[1]);
                let (len, start) = if short == 0 {
                    let b = &frame[2..6];
                    (u32::from_be_bytes([b[0], b[1], b[2], b[3]]) as usize, 6)
                } else {
                    (short, 2)
                };
                // A first frame carries what no single frame of its length could.
                let single_max = if rx_dl > CLASSIC_DL {
                    rx_dl - 2
                } else {
                    MAX_SINGLE_LEN
                };
                if len <= single_max || (short == 0 && len <= MAX_MESSAGE_LEN) {
                    return Err(IsoTpError::BadFirstLength(len));
                }
                let c = self.config;
                if len > c.max_len {
                    return Ok(Received::FlowControl(c.flow_control(FlowStatus::Overflow)));
                }
                let mut data = Vec::with_capacity(len);
                data.extend_from_slice(&frame[start..]);
                self.in_progress = Some(InProgress {
                    len,
                    data,
                    next_sn: 1,
                    left_in_block: c.block_size,
                    rx_dl,
                });
                Ok(Received::FlowControl(
                    c.flow_control(FlowStatus::ContinueToSend),
                ))
            }
            2 => self.consecutive(pci & 0x0F, &frame[1..]),
            3 => Err(IsoTpError::UnexpectedFlowControl),
            t => Err(IsoTpError::UnknownFrameType(t)),
        }
    }

    /// A single frame's message: the length in the first byte on a frame of up to 8 bytes,
    /// escaped into the second byte on a longer (CAN FD) frame.
    fn single(pci: u8, frame: &[u8]) -> Result<Vec<u8>, IsoTpError> {
        let nibble = usize::from(pci & 0x0F);
        if frame.len() > CLASSIC_DL {
            if nibble != 0 {
                return Err(IsoTpError::MissingEscape(frame.len()));
            }
            let said = usize::from(frame[1]);
            if !is_tx_dl(frame.len()) || said <= MAX_SINGLE_LEN || said + 2 > frame.len() {
                return Err(IsoTpError::BadEscapedLength {
                    said,
                    len: frame.len(),
                });
            }
            return Ok(frame[2..2 + said].to_vec());
        }
        if !(1..=MAX_SINGLE_LEN).contains(&nibble) {
            return Err(IsoTpError::BadSingleLength(nibble));
        }
        if frame.len() < 1 + nibble {
            return Err(IsoTpError::Short {
                kind: "single",
                len: frame.len(),
            });
        }
        Ok(frame[1..=nibble].to_vec())
    }

    fn consecutive(&mut self, sn: u8, payload: &[u8]) -> Result<Received, IsoTpError> {
        let Some(p) = self.in_progress.as_mut() else {
            return Err(IsoTpError::UnexpectedConsecutive);
        };
        if sn != p.next_sn {
            let expected = p.next_sn;
            self.in_progress = None;
            return Err(IsoTpError::WrongSequence { expected, got: sn });
        }
        let take = (p.len - p.data.len()).min(p.rx_dl - 1);
        if payload.len() + 1 > p.rx_dl {
            let rx_dl = p.rx_dl;
            self.in_progress = None;
            return Err(IsoTpError::LongConsecutive {
                len: payload.len() + 1,
                rx_dl,
            });
        }
        if payload.len() < take {
            self.in_progress = None;
            return Err(IsoTpError::Short {
                kind: "consecutive",
                len: payload.len() + 1,
            });
        }
        p.data.extend_from_slice(&payload[..take]);
        p.next_sn = (p.next_sn + 1) & 0x0F;
        if p.data.len() == p.len {
            let done = self.in_progress.take().expect("under way");
            return Ok(Received::Message(done.data));
        }
        if self.config.block_size > 0 {
            p.left_in_block -= 1;
            if p.left_in_block == 0 {
                p.left_in_block = self.config.block_size;
                return Ok(Received::FlowControl(
                    self.config.flow_control(FlowStatus::ContinueToSend),
                ));
            }
        }
        Ok(Received::Nothing)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs `data` from a sender to a receiver with `config`, returning every frame on the
    /// bus in order (sender's and receiver's) and the message received.
    fn exchange(data: &[u8], config: ReceiverConfig, padding: Padding) -> (Vec<Vec<u8>>, Vec<u8>) {
        let mut rx = Receiver::new(config);
        let (mut tx, mut step) = Sender::start(data, padding).unwrap();
        let mut bus = Vec::new();
        loop {
            let mut reply = None;
            for f in &step.frames {
                bus.push(f.clone());
                match rx.frame(f).unwrap() {
                    Received::Message(m) => return (bus, m),
                    Received::FlowControl(fc) => reply = Some(fc),
                    Received::Nothing => {}
                }
            }
            let fc = reply.expect("a flow control when the sender waits for one");
            bus.push(fc.clone());
            step = tx.flow_control(&fc).unwrap();
        }
    }

    #[test]
    fn short_messages_go_in_one_frame_and_long_ones_in_blocks() {
        let (bus, m) = exchange(b"\x22\xF1\x89", ReceiverConfig::default(), None);
        assert_eq!(bus, [vec![0x03, 0x22, 0xF1, 0x89]]);
        assert_eq!(m, b"\x22\xF1\x89");
        let data: Vec<u8> = (0..40).collect();
        let config = ReceiverConfig {
            block_size: 2,
            padding: Some(0xCC),
            ..Default::default()
        };
        let (bus, m) = exchange(&data, config, Some(0xCC));
        assert_eq!(m, data);
        // FF, FC, CF1, CF2, FC, CF3, CF4, FC, CF5 (40 = 6 + 5 x 7 - 1).
        let kinds: Vec<u8> = bus.iter().map(|f| f[0]).collect();
        assert_eq!(
            kinds,
            [0x10, 0x30, 0x21, 0x22, 0x30, 0x23, 0x24, 0x30, 0x25]
        );
        assert!(bus.iter().all(|f| f.len() == 8));
        assert_eq!(bus[8][..], [0x25, 34, 35, 36, 37, 38, 39, 0xCC]);
    }

    #[test]
    fn the_sequence_number_wraps_after_15() {
        let data: Vec<u8> = (0..=255u8).cycle().take(200).collect();
        let (bus, m) = exchange(&data, ReceiverConfig::default(), None);
        assert_eq!(m, data);
        let sns: Vec<u8> = bus[2..].iter().map(|f| f[0] & 0x0F).collect();
        assert_eq!(&sns[14..18], [15, 0, 1, 2]);
    }

    #[test]
    fn st_min_reads_milliseconds_microseconds_and_reserved_as_127_ms() {
        assert_eq!(StMin(5).duration(), Duration::from_millis(5));
        assert_eq!(StMin(0xF3).duration(), Duration::from_micros(300));
        assert_eq!(StMin(0x80).duration(), Duration::from_millis(127));
        assert_eq!(StMin(0xFA).duration(), Duration::from_millis(127));
    }

    #[test]
    fn a_lost_frame_a_refusal_and_bad_frames_are_errors() {
        let data: Vec<u8> = (0..20).collect();
        let (mut tx, ff) = Sender::start(&data, None).unwrap();
        let mut rx = Receiver::new(ReceiverConfig::default());
        let Received::FlowControl(fc) = rx.frame(&ff.frames[0]).unwrap() else {
            panic!("a flow control")
        };
        let cfs = tx.flow_control(&fc).unwrap().frames;
        assert_eq!(
            rx.frame(&cfs[1]),
            Err(IsoTpError::WrongSequence {
                expected: 1,
                got: 2
            })
        );
        assert!(!rx.is_receiving());
        assert_eq!(rx.frame(&cfs[0]), Err(IsoTpError::UnexpectedConsecutive));
        let (mut tx, _) = Sender::start(&data, None).unwrap();
        assert_eq!(
            tx.flow_control(&[0x32, 0, 0]),
            Err(IsoTpError::Overflow(20))
        );
        assert_eq!(
            tx.flow_control(&[0x21, 0]),
            Err(IsoTpError::FlowControlExpected)
        );
        assert_eq!(
            tx.flow_control(&[0x34, 0, 0]),
            Err(IsoTpError::ReservedFlowStatus(4))
        );
        let wait = tx.flow_control(&[0x31, 0, 0]).unwrap();
        assert!(wait.frames.is_empty() && wait.await_flow_control);
        let small = ReceiverConfig {
            max_len: 10,
            ..Default::default()
        };
        let (_, ff) = Sender::start(&data, None).unwrap();
        assert_eq!(
            Receiver::new(small).frame(&ff.frames[0]),
            Ok(Received::FlowControl(vec![0x32, 0, 0]))
        );
        assert_eq!(Sender::start(&[], None).unwrap_err(), IsoTpError::Empty);
        assert_eq!(
            Sender::start(&[0; 4096], None).unwrap_err(),
            IsoTpError::TooLong(4096)
        );
        let mut rx = Receiver::new(ReceiverConfig::default());
        assert_eq!(rx.frame(&[0x08, 1, 2]), Err(IsoTpError::BadSingleLength(8)));
        assert_eq!(
            rx.frame(&[0x05, 1, 2]),
            Err(IsoTpError::Short {
                kind: "single",
                len: 3
            })
        );
        assert_eq!(
            rx.frame(&[0x10, 5, 0, 0, 0, 0, 0, 0]),
            Err(IsoTpError::BadFirstLength(5))
        );
        assert_eq!(rx.frame(&[0x40]), Err(IsoTpError::UnknownFrameType(4)));
        assert_eq!(rx.frame(&[]), Err(IsoTpError::EmptyFrame));
    }

    #[test]
    fn on_can_fd_a_long_single_frame_escapes_and_bad_escapes_are_errors() {
        // 20 bytes at TX_DL 64: one escaped single frame, rounded up to 24 bytes.
        let data: Vec<u8> = (1..=20).collect();
        let (_, sf) = Sender::start_on(&data, None, 64).unwrap();
        assert_eq!(sf.frames[0].len(), 24);
        assert_eq!(sf.frames[0][..2], [0x00, 20]);
        assert_eq!(sf.frames[0][22..], [FD_FILL, FD_FILL]);
        let mut rx = Receiver::new(ReceiverConfig::default());
        assert_eq!(rx.frame(&sf.frames[0]), Ok(Received::Message(data.clone())));
        // 100 bytes at TX_DL 12: a first frame with 10 bytes, 8 consecutive frames of 11, a
        // last one of 2.
        let long: Vec<u8> = (0..100).collect();
        let (frames, got) = {
            let mut rx = Receiver::new(ReceiverConfig::default());
            let (mut tx, mut step) = Sender::start_on(&long, None, 12).unwrap();
            let mut frames = step.frames.clone();
            let Received::FlowControl(fc) = rx.frame(&step.frames[0]).unwrap() else {
                panic!("a flow control")
            };
            step = tx.flow_control(&fc).unwrap();
            let mut got = None;
            for f in &step.frames {
                frames.push(f.clone());
                if let Received::Message(m) = rx.frame(f).unwrap() {
                    got = Some(m);
                }
            }
            (frames, got)
        };
        assert_eq!(got.as_deref(), Some(&long[..]));
        assert_eq!(frames.len(), 10);
        assert!(frames[..9].iter().all(|f| f.len() == 12));
        assert_eq!(frames[9], [0x29, 98, 99]);
        // A frame over 8 bytes whose length is in the first byte, and an escape that
        // claims more than its frame holds.
        let mut bad = vec![0x05];
        bad.resize(12, 0);
        assert_eq!(rx.frame(&bad), Err(IsoTpError::MissingEscape(12)));
        let mut over = vec![0x00, 11];
        over.resize(12, 0);
        assert_eq!(
            rx.frame(&over),
            Err(IsoTpError::BadEscapedLength { said: 11, len: 12 })
        );
        assert_eq!(
            Sender::start_on(&data, None, 10).unwrap_err(),
            IsoTpError::BadTxDl(10)
        );
        // An escape for a length the first byte could carry, and a frame of no CAN FD length.
        let mut short = vec![0x00, 5];
        short.resize(12, 0);
        assert_eq!(
            rx.frame(&short),
            Err(IsoTpError::BadEscapedLength { said: 5, len: 12 })
        );
        let mut odd = vec![0x00, 8];
        odd.resize(10, 0);
        assert!(rx.frame(&odd).is_err());
        // A consecutive frame longer than the first frame's RX_DL.
        let (_, ff) = Sender::start_on(&long, None, 12).unwrap();
        assert!(matches!(
            rx.frame(&ff.frames[0]),
            Ok(Received::FlowControl(_))
        ));
        let mut cf = vec![0x21];
        cf.resize(16, 7);
        assert_eq!(
            rx.frame(&cf),
            Err(IsoTpError::LongConsecutive { len: 16, rx_dl: 12 })
        );
    }
}
