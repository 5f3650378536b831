//! CAN: the pieces the bench needs to talk to a TCM over frames (issue 3, in progress).
//!
//! - [`frame`]: a classic CAN frame.
//! - [`signal_codec`]: DBC signal packing (Intel/Motorola, signed, factor/offset).
//! - [`database`]: a DBC file as messages and signals, encoded and decoded at run time.
//! - [`e2e`]: rolling counter and CRC-8 of safety-relevant messages.
//! - [`candump`]: candump log lines, as python-can's LogReader reads them.
//! - [`socketcand`]: the socketcand rawmode protocol as text, and a bounded stream splitter.
//! - [`bus_server`]: the userspace bus (`shiftbench bus`).
//! - [`socketcan_link`]: kernel CAN through SocketCAN, with frame conversion.
//! - [`signal_map`]: which bench signal travels in which DBC signal (a TOML file).
//! - [`bench_frames`]: the bench I/O over frames, both ways, with counters and CRCs.
//! - [`socketcand_client`], [`transport`]: reaching a bus over socketcand or SocketCAN.
//! - [`bus_link`]: the lockstep TCM link over a bus; [`realtime_link`]: the real-time one.
//!
//! The TCM process (`crate::tcm_process`) builds on these too.

pub mod bench_frames;
pub mod bus_link;
pub mod bus_server;
pub mod candump;
pub mod database;
pub mod e2e;
pub mod frame;
pub mod realtime_link;
pub mod signal_codec;
pub mod signal_map;
pub mod socketcan_link;
pub mod socketcand;
pub mod socketcand_client;
pub mod transport;
