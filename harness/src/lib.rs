//! shiftbench harness: the case language, the closed-loop runner, the checks and the
//! reporters. The harness owns time, threads and files; the plant and the TCM it drives are
//! pure.

pub mod bench;
pub mod bench_bus;
pub mod bench_io;
pub mod bench_realtime;
pub mod bench_replay;
pub mod can;
pub mod case;
pub mod checks;
pub mod diagnose;
pub mod driver;
pub mod fit;
pub mod measured;
pub mod pacing;
pub mod recorder;
pub mod replay;
pub mod report;
pub mod result;
pub mod runner;
pub mod signals;
pub mod suite;
pub mod tcm_link;
pub mod tcm_process;
pub mod trace;
pub mod vehicle_file;
