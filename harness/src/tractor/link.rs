//! The seam to the tractor's TCU: one task's inputs in, its outputs out, whether the TCU is
//! the reference in process ([`super::in_process`]), a module on a bus in lockstep
//! ([`super::bus_link`]) or one running on its own clock ([`super::realtime_link`]). The
//! bench judges either by the contract's [`contract::tractor`] signals only.

use contract::tractor::{TcuInputs, TcuOutputs};

use crate::link::LinkError;

/// A tractor TCU the bench runs a case against.
pub trait TractorLink {
    /// One task: the TCU reads `inputs` and answers with its commands (a free-running TCU:
    /// the latest commands it has sent).
    fn task(&mut self, inputs: &TcuInputs) -> Result<TcuOutputs, LinkError>;

    /// Whether the plant must keep wall-clock time with this TCU (one on its own clock).
    fn paced(&self) -> bool {
        false
    }

    /// Between tasks, commands that have arrived since the last call (a free-running TCU
    /// answers when its clock says, not when the bench asks).
    fn poll(&mut self) -> Result<Option<TcuOutputs>, LinkError> {
        Ok(None)
    }
}
