//! shiftbench: a hardware-in-the-loop bench for transmission control modules, in software.
//! The harness owns time, threads, sockets and files; the plant, the reference TCM and the
//! break-out box it drives are pure crates of their own.
//!
//! The wings, from the user's edge inwards (ARCHITECTURE.md draws the data path):
//! - [`case`]: the case language (TOML files of maneuvers, faults and checks), validated with
//!   located errors; [`vehicle_file`] and [`toml_source`] the other files a user writes.
//! - [`run`]: which TCM is under test ([`run::tcm_spec`]), one case run and judged
//!   ([`run::case_run`]), many on worker threads ([`run::suite`]).
//! - [`closed_loop`]: the one closed loop every mode runs: plant, bench I/O through the
//!   break-out box, the TCM link once per task, a stimulus (a case's timeline or a
//!   recording) and an observer (the trace recorder or the model's series for replay).
//! - [`link`]: the seam to the TCM ([`link::TcmLink`]) and the in-process reference TCM;
//!   [`can_bench`]: a TCM over CAN (signal map, bench frames, one bus session under the
//!   lockstep and real-time links, and `shiftbench tcm`); [`transport`]: how frames reach a
//!   bus (socketcand, SocketCAN on Linux, the userspace bus server).
//! - [`trace`], [`checks`], [`result`], [`report`]: what a run recorded, how it is judged,
//!   and how it is written for people and CI.
//! - [`measured`], [`replay`], [`estimation`], [`fit`], [`diagnose`]: measured vehicle data,
//!   played back through the same closed loop, parameters estimated, causes named.
//! - [`perf`]: `shiftbench perf`, the performance figures.

pub mod can_bench;
pub mod case;
pub mod checks;
pub mod closed_loop;
pub mod compare;
pub mod diagnose;
pub mod estimation;
pub mod fit;
pub mod html_report;
pub mod link;
pub mod measured;
pub mod perf;
pub mod replay;
pub mod report;
pub mod result;
pub mod run;
pub mod signals;
pub mod store;
pub mod toml_source;
pub mod trace;
pub mod tractor;
pub mod transport;
pub mod vehicle_file;
