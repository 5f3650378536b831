//! The [`TcmLink`] trait (the public contract every TCM implementation meets) and its error.

use contract::io::{TcmInputs, TcmOutputs};

/// Why a link could not deliver a task's outputs.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LinkError {
    /// No answer within the response timeout.
    #[error("TCM not responding on {bus}")]
    NotResponding { bus: String },
    /// The bus failed: closed, a write failed, a connection refused.
    #[error(transparent)]
    Bus(#[from] crate::transport::TransportError),
    /// What the TCM sent broke the protocol (E2E counter or CRC, a signal out of range); a
    /// bus link's frame errors convert into it.
    #[error("{0}")]
    Protocol(String),
    /// The link cannot do what was asked of it.
    #[error("{0}")]
    Unsupported(String),
    /// A UDS exchange failed (a timeout, broken ISO-TP).
    #[error("UDS on {bus}: {error}")]
    Uds { bus: String, error: String },
}

/// The error of a link that has no UDS.
pub fn no_uds() -> LinkError {
    LinkError::Unsupported(
        "this TCM link has no UDS (a bus link needs a [uds] table in its signal map)".into(),
    )
}

/// How the bench reads a TCM's DTCs over UDS (a TCM with no bench diagnostics message).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UdsPolling {
    /// How often the bench reads them, s.
    pub period_s: f64,
    /// The status bits that count a DTC as set.
    pub status_mask: u8,
    /// A data identifier that reads 1 in limp home, if the TCM has one.
    pub limp_home_did: Option<u16>,
}

impl UdsPolling {
    /// What each poll reads.
    pub fn reading(&self) -> super::uds_reading::Reading {
        super::uds_reading::Reading {
            status_mask: self.status_mask,
            limp_home_did: self.limp_home_did,
        }
    }
}

/// What play-back asks of the TCM beyond its inputs: a recorded commanded gear that
/// overrides the shift schedule, a recorded converter-clutch state that overrides the
/// lock-up schedule. `None` leaves the TCM's own schedule.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct TcmRequest {
    pub gear: Option<i8>,
    /// `Some(true)`: converter clutch applied; `Some(false)`: open.
    pub tcc_applied: Option<bool>,
}

impl TcmRequest {
    /// Whether it asks for anything.
    pub fn is_empty(&self) -> bool {
        self.gear.is_none() && self.tcc_applied.is_none()
    }
}

/// A TCM under test.
pub trait TcmLink: Send {
    /// Its task period, s.
    fn period_s(&self) -> f64;
    /// Outputs before the first task (power-up state).
    fn initial_outputs(&self) -> TcmOutputs;
    /// One task: inputs sampled now, outputs to hold until the next task.
    fn step(&mut self, inputs: &TcmInputs) -> Result<TcmOutputs, LinkError>;
    /// Overrides of the TCM's schedules from this task on (play-back of a recorded gear and
    /// converter-clutch state). Only a TCM the bench can reach inside takes them.
    fn request(&mut self, request: &TcmRequest) -> Result<(), LinkError> {
        if request.is_empty() {
            Ok(())
        } else {
            Err(LinkError::Unsupported(format!(
                "this TCM link cannot be asked for {request:?} (only the in-process reference \
                 TCM takes play-back requests)"
            )))
        }
    }
    /// The frames exchanged so far as candump log lines (empty for links without a bus),
    /// taken out of the link.
    fn take_bus_log(&mut self) -> Vec<String> {
        Vec::new()
    }
    /// The fluid temperatures the link can carry (lowest, highest); a thermistor fault's
    /// rails outside them would arrive clamped into range.
    fn tft_range_c(&self) -> (f64, f64) {
        (f64::NEG_INFINITY, f64::INFINITY)
    }
    /// Whether the TCM's DTCs and limp home reach the bench (a bus map may leave them out);
    /// without them a case's diagnostics checks cannot be judged.
    fn reports_diagnostics(&self) -> bool {
        true
    }
    /// Whether the bench can talk UDS to this TCM.
    fn speaks_uds(&self) -> bool {
        false
    }
    /// One request of the bench's tester and the TCM's response (`None`: a request that
    /// suppressed its positive response, answered by silence).
    fn uds(&mut self, _request: &[u8]) -> Result<Option<Vec<u8>>, LinkError> {
        Err(no_uds())
    }
    /// `Some` when the TCM's DTCs (and limp home) reach the bench only over UDS: the
    /// bench's tester then reads them during the case and puts them into the outputs.
    fn uds_polling(&self) -> Option<UdsPolling> {
        None
    }
    /// Whether the plant must keep wall-clock time with this TCM (a free-running TCM).
    fn paced(&self) -> bool {
        false
    }
    /// Between tasks, outputs that have arrived since the last call (a free-running TCM
    /// answers on its own clock; the plant takes its currents the step they arrive, as a
    /// bench's current sinks do). `None`: nothing new.
    fn poll(&mut self) -> Result<Option<TcmOutputs>, LinkError> {
        Ok(None)
    }
}
