//! The seam to the tractor's TCU: one task's inputs in, its outputs out, whether the TCU is
//! the reference in process ([`super::in_process`]) or a module on a bus
//! ([`super::bus_link`]). The bench judges either by the contract's
//! [`contract::tractor`] signals only.

use contract::tractor::{TcuInputs, TcuOutputs};

use crate::link::LinkError;

/// A tractor TCU the bench runs a case against.
pub trait TractorLink {
    /// One task: the TCU reads `inputs` and answers with its commands.
    fn task(&mut self, inputs: &TcuInputs) -> Result<TcuOutputs, LinkError>;
}
