//! The seam between bench and TCM: a TCM is anything that takes the bench's sampled inputs
//! once per task period and answers with solenoid currents and shift state. The in-process
//! reference TCM is one implementation; a CAN transport to a real module is another.

use plant::VehicleParams;
use tcm::{Calibration, Lever, Tcm, TcmInputs, TcmOutputs, Variant};

/// A TCM under test.
pub trait TcmLink: Send {
    /// Its task period, s.
    fn period_s(&self) -> f64;
    /// Outputs before the first task (power-up state).
    fn initial_outputs(&self) -> TcmOutputs;
    /// One task: inputs sampled now, outputs to hold until the next task.
    fn step(&mut self, inputs: &TcmInputs) -> Result<TcmOutputs, String>;
}

/// Which TCM to run, parsed from `--tcm`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum TcmSpec {
    /// The reference TCM in process, with a variant.
    Reference(Variant),
}

impl TcmSpec {
    /// Parses `reference`, `reference:late-release`, `reference:early-release`.
    pub fn parse(name: &str) -> Result<TcmSpec, String> {
        let (kind, rest) = name.split_once(':').unwrap_or((name, ""));
        match kind {
            "reference" => Variant::parse(rest).map(TcmSpec::Reference).ok_or_else(|| {
                format!(
                    "unknown reference TCM variant `{rest}`; expected one of: {}",
                    Variant::NAMES.join(", ")
                )
            }),
            _ => Err(format!(
                "unknown TCM `{name}`; expected `reference` or `reference:<variant>` ({})",
                Variant::NAMES.join(", ")
            )),
        }
    }

    /// Builds the TCM for a case starting with `lever` and `gear`. The reference TCM is
    /// flashed with the vehicle's driveline data (ratios, final drive, tire radius), as a
    /// production TCM carries its vehicle's calibration.
    pub fn build(&self, lever: Lever, gear: i8, vehicle: &VehicleParams) -> Box<dyn TcmLink> {
        match self {
            TcmSpec::Reference(v) => {
                let cal = Calibration::default().for_vehicle(
                    vehicle.gearbox.ratios,
                    vehicle.gearbox.reverse_ratio,
                    vehicle.gearbox.final_drive,
                    vehicle.tire.rolling_radius_m,
                );
                Box::new(InProcess {
                    tcm: Tcm::new(cal, *v, lever, gear),
                })
            }
        }
    }
}

/// The reference TCM called directly.
pub struct InProcess {
    tcm: Tcm,
}

impl TcmLink for InProcess {
    fn period_s(&self) -> f64 {
        self.tcm.calibration().period_s
    }

    fn initial_outputs(&self) -> TcmOutputs {
        *self.tcm.outputs_now()
    }

    fn step(&mut self, inputs: &TcmInputs) -> Result<TcmOutputs, String> {
        Ok(self.tcm.step(inputs))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_tcm_names() {
        assert_eq!(
            TcmSpec::parse("reference"),
            Ok(TcmSpec::Reference(Variant::Reference))
        );
        assert_eq!(
            TcmSpec::parse("reference:late-release"),
            Ok(TcmSpec::Reference(Variant::LateRelease))
        );
        assert!(TcmSpec::parse("reference:bogus")
            .unwrap_err()
            .contains("late-release"));
        assert!(TcmSpec::parse("can0").is_err());
    }
}
