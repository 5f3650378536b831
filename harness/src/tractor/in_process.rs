//! The reference tractor TCU (or a faulty variant) in process: with `run::tcm_spec`,
//! `tcu_process` and `perf::tractor`, one of the harness's places that name the reference
//! tractor TCU's crate.

use contract::tractor::{TcuInputs, TcuOutputs};
use tcm::tractor::{TractorTcu, TractorVariant};

use super::link::TractorLink;
use crate::link::LinkError;

/// The reference tractor TCU stepped at the contract's task period.
pub struct InProcessTractor(TractorTcu);

impl InProcessTractor {
    pub fn new(variant: TractorVariant) -> InProcessTractor {
        InProcessTractor(TractorTcu::new(variant, contract::timing::TASK_PERIOD_S))
    }
}

impl TractorLink for InProcessTractor {
    fn task(&mut self, inputs: &TcuInputs) -> Result<TcuOutputs, LinkError> {
        Ok(self.0.step(inputs))
    }
}

/// Runs `case` against the reference tractor TCU's `variant` in process.
pub fn run_against_reference(
    case: &super::TractorCase,
    pt: &plant::powertrain::Powertrain,
    variant: TractorVariant,
    tcm_name: &str,
) -> super::TractorRun {
    super::run_tractor_case(case, pt, &mut InProcessTractor::new(variant), tcm_name)
}
