//! CAN as text and bytes, with no I/O and no knowledge of the bench: what any node on a bus
//! needs to build, read and log frames.
//!
//! - [`frame`]: a classic CAN frame (11- or 29-bit id, up to 8 bytes, remote frames).
//! - [`signal_codec`]: one DBC signal packed into and out of a frame's bytes (Intel and
//!   Motorola bit order, signed, factor and offset).
//! - [`database`]: a DBC file (parsed by `can-dbc`) as messages and signals, encoded and
//!   decoded at run time, multiplexed signals included.
//! - [`e2e`]: rolling counter and CRC-8 (SAE J1850) of protected messages.
//! - [`candump`]: candump log lines (`candump -l`), as python-can's `LogReader` reads them.
//! - [`socketcand`]: the socketcand rawmode protocol as text, and a bounded stream splitter.
//! - [`isotp`]: ISO-TP (ISO 15765-2) messages cut into frames and put together again, with
//!   flow control (the transport UDS diagnostics run on).
//! - [`uds`]: UDS (ISO 14229-1) diagnostic requests and responses as bytes: sessions,
//!   TesterPresent, DTCs read and cleared (OBD codes as three-byte DTCs), data by identifier,
//!   negative response codes.
//!
//! Held to an independent implementation: `tests/tests/can_codec.rs` compares the codec's
//! bytes with vectors cantools wrote; `tests/tests/isotp.rs` the ISO-TP frames with
//! exchanges can-isotp made.

pub mod candump;
pub mod database;
pub mod e2e;
pub mod frame;
pub mod isotp;
pub mod signal_codec;
pub mod socketcand;
pub mod uds;
