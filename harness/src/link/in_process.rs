//! The reference TCM called directly, in the bench's process: no bus, no latency, the
//! outputs of a task the moment its inputs are given. Its UDS server answers the bench's
//! tester directly; [`InProcess::dtcs_over_uds`] makes the bench read its DTCs only that way,
//! as it reads a TCM that has no bench diagnostics message.

use plant::VehicleParams;
use tcm::{Calibration, Lever, Tcm, TcmInputs, TcmOutputs, Variant};

use super::tcm_link::{LinkError, TcmLink, TcmRequest, UdsPolling};

/// The reference TCM's calibration flashed with the vehicle's driveline data (ratios, final
/// drive, tire radius), as a production TCM carries its vehicle's calibration.
pub fn reference_calibration(vehicle: &VehicleParams) -> Calibration {
    Calibration::default().for_vehicle(
        vehicle.gearbox.ratios,
        vehicle.gearbox.reverse_ratio,
        vehicle.gearbox.final_drive,
        vehicle.tire.rolling_radius_m,
    )
}

/// The reference TCM (or a faulty variant) in process.
pub struct InProcess {
    tcm: Tcm,
    polling: Option<UdsPolling>,
}

impl InProcess {
    /// The reference TCM flashed for `vehicle`, powered up with `lever` in `gear`.
    pub fn new(vehicle: &VehicleParams, variant: Variant, lever: Lever, gear: i8) -> InProcess {
        InProcess {
            tcm: Tcm::new(reference_calibration(vehicle), variant, lever, gear),
            polling: None,
        }
    }

    /// The same TCM with its DTCs and limp home read by the bench's tester over UDS.
    pub fn dtcs_over_uds(mut self, polling: UdsPolling) -> InProcess {
        self.polling = Some(polling);
        self
    }
}

impl TcmLink for InProcess {
    fn period_s(&self) -> f64 {
        self.tcm.calibration().period_s
    }

    fn initial_outputs(&self) -> TcmOutputs {
        *self.tcm.outputs_now()
    }

    fn step(&mut self, inputs: &TcmInputs) -> Result<TcmOutputs, LinkError> {
        Ok(self.tcm.step(inputs))
    }

    fn request(&mut self, request: &TcmRequest) -> Result<(), LinkError> {
        self.tcm.request_gear(request.gear);
        self.tcm.request_tcc(request.tcc_applied);
        Ok(())
    }

    fn speaks_uds(&self) -> bool {
        true
    }

    fn uds(&mut self, request: &[u8]) -> Result<Option<Vec<u8>>, LinkError> {
        Ok(self.tcm.uds(request))
    }

    fn uds_polling(&self) -> Option<UdsPolling> {
        self.polling
    }
}
