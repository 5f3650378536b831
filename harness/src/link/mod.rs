//! The seam between the bench and the TCM under test. A TCM is anything that takes the
//! bench's sampled inputs once per task period and answers with solenoid currents and its
//! shift and diagnostic state ([`TcmLink`]). The in-process reference TCM is one
//! implementation ([`in_process`]); a TCM over CAN is another (`crate::can_bench`); a
//! recording's currents played back are a third (`crate::replay::playback`).

pub mod in_process;
pub mod tcm_link;
pub mod uds_reading;

pub use in_process::{reference_calibration, InProcess};
pub use tcm_link::{no_uds, LinkError, TcmLink, TcmRequest, UdsPolling};
