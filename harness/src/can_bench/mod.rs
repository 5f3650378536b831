//! The bench's side of a TCM on CAN: which bench signal travels in which DBC signal (the
//! signal map), the bench I/O as frames both ways, one bus session under the two links
//! (lockstep and real time), and the reference TCM as a process behind a bus (`shiftbench
//! tcm`). Built on the protocol crate (`can_protocol`: frames, DBC, E2E, candump) and on
//! [`crate::transport`] (how frames reach a bus).
//!
//! - [`signal_map`]: the TOML map from bench signals to DBC signals, checked against the DBC;
//!   [`defaults`]: the bench's own DBC and map, built into the binary.
//! - [`frames`]: the bench I/O over frames, both ways, with counters and CRCs.
//! - [`session`]: one conversation with a TCM: frames out, E2E-checked frames in, the latest
//!   outputs, the candump log.
//! - [`lockstep`]: the [`TcmLink`](crate::link::TcmLink) that waits for every task's answer
//!   (deterministic); [`realtime`]: the one to a free-running TCM.
//! - [`tcm_process`]: `shiftbench tcm`, the reference TCM seeing only frames.

pub mod defaults;
pub mod e2e_map;
pub mod frames;
pub mod identity_message;
pub mod lockstep;
pub mod realtime;
pub mod session;
pub mod signal_map;
pub mod tcm_process;
pub mod tester_thread;
pub mod uds_client;
pub mod uds_endpoint;
pub mod uds_map;
