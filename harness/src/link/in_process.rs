//! The reference TCM called directly, in the bench's process: no bus, no latency, the
//! outputs of a task the moment its inputs are given.

use plant::VehicleParams;
use tcm::{Calibration, Lever, Tcm, TcmInputs, TcmOutputs, Variant};

use super::tcm_link::{LinkError, TcmLink, TcmRequest};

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
}

impl InProcess {
    /// The reference TCM flashed for `vehicle`, powered up with `lever` in `gear`.
    pub fn new(vehicle: &VehicleParams, variant: Variant, lever: Lever, gear: i8) -> InProcess {
        InProcess {
            tcm: Tcm::new(reference_calibration(vehicle), variant, lever, gear),
        }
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
}
