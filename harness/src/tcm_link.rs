//! The seam between bench and TCM: a TCM is anything that takes the bench's sampled inputs
//! once per task period and answers with solenoid currents and shift state. The in-process
//! reference TCM is one implementation; a CAN transport to a real module is another.

use std::sync::Arc;

use plant::VehicleParams;

use crate::can::bus_link::BusLink;
use crate::can::realtime_link::RealTimeLink;
use crate::can::signal_map::SignalMap;
use crate::can::transport::BusAddress;
use tcm::{Calibration, Lever, Tcm, TcmInputs, TcmOutputs, Variant};

/// A TCM under test.
pub trait TcmLink: Send {
    /// Its task period, s.
    fn period_s(&self) -> f64;
    /// Outputs before the first task (power-up state).
    fn initial_outputs(&self) -> TcmOutputs;
    /// One task: inputs sampled now, outputs to hold until the next task.
    fn step(&mut self, inputs: &TcmInputs) -> Result<TcmOutputs, String>;
    /// The frames exchanged so far as candump log lines (empty for links without a bus),
    /// taken out of the link.
    fn take_bus_log(&mut self) -> Vec<String> {
        Vec::new()
    }
    /// Whether the plant must keep wall-clock time with this TCM (a free-running TCM).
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

    fn paced(&self) -> bool {
        false
    }
    /// Between tasks, outputs that have arrived since the last call (a free-running TCM
    /// answers on its own clock; the plant takes its currents the step they arrive, as a
    /// bench's current sinks do). `None`: nothing new.
    fn poll(&mut self) -> Result<Option<TcmOutputs>, String> {
        Ok(None)
    }
}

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

/// Which TCM to run, parsed from `--tcm`.
#[derive(Debug, Clone)]
pub enum TcmSpec {
    /// The reference TCM in process, with a variant.
    Reference(Variant),
    /// Whatever TCM answers on a bus, in lockstep, through a signal map.
    Bus {
        bus: BusAddress,
        map: Arc<SignalMap>,
    },
    /// A free-running TCM on a bus, the plant paced by the wall clock.
    BusRealTime {
        bus: BusAddress,
        map: Arc<SignalMap>,
        /// Overruns a case may have and still be a valid bench run.
        max_overruns: usize,
    },
}

impl PartialEq for TcmSpec {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (TcmSpec::Reference(a), TcmSpec::Reference(b)) => a == b,
            (TcmSpec::Bus { bus: a, .. }, TcmSpec::Bus { bus: b, .. }) => a == b,
            (TcmSpec::BusRealTime { bus: a, .. }, TcmSpec::BusRealTime { bus: b, .. }) => a == b,
            _ => false,
        }
    }
}

impl TcmSpec {
    /// Parses `reference`, `reference:<variant>`, or `bus:socketcand://HOST:PORT/BUS` (then
    /// `signal_map` is loaded to reach the TCM).
    pub fn parse_with_map(name: &str, signal_map: &std::path::Path) -> Result<TcmSpec, String> {
        match name.strip_prefix("bus:") {
            Some(address) => {
                let bus = BusAddress::parse(address)?;
                let map = SignalMap::load(signal_map).map_err(|e| e.join("\n"))?;
                Ok(TcmSpec::Bus {
                    bus,
                    map: Arc::new(map),
                })
            }
            None => Self::parse(name),
        }
    }

    /// Parses `reference`, `reference:late-release`, `reference:early-release`, ...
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
                "unknown TCM `{name}`; expected `reference`, `reference:<variant>` ({}) or \
                 `bus:socketcand://HOST:PORT/BUS` or `bus:socketcan:IFACE`",
                Variant::NAMES.join(", ")
            )),
        }
    }

    /// Builds the TCM for a case starting with `lever` and `gear`. The reference TCM is
    /// flashed with the vehicle's driveline data (ratios, final drive, tire radius), as a
    /// production TCM carries its vehicle's calibration.
    pub fn build(
        &self,
        lever: Lever,
        gear: i8,
        vehicle: &VehicleParams,
    ) -> Result<Box<dyn TcmLink>, String> {
        Ok(match self {
            TcmSpec::Reference(v) => Box::new(InProcess {
                tcm: Tcm::new(reference_calibration(vehicle), *v, lever, gear),
            }),
            TcmSpec::Bus { bus, map } => {
                Box::new(BusLink::connect(bus, map.clone(), lever, gear, 0.010)?)
            }
            TcmSpec::BusRealTime { bus, map, .. } => {
                Box::new(RealTimeLink::connect(bus, map.clone(), lever, gear, 0.010)?)
            }
        })
    }

    /// The same bus TCM run in real time, a case valid with up to `max_overruns` overruns;
    /// `None` for an in-process TCM (real time needs a TCM with a clock of its own).
    pub fn real_time(self, max_overruns: usize) -> Option<TcmSpec> {
        match self {
            TcmSpec::Bus { bus, map } | TcmSpec::BusRealTime { bus, map, .. } => {
                Some(TcmSpec::BusRealTime {
                    bus,
                    map,
                    max_overruns,
                })
            }
            TcmSpec::Reference(_) => None,
        }
    }

    /// Overruns a real-time case may have and still be valid (0 when not real time).
    pub fn max_overruns(&self) -> usize {
        match self {
            TcmSpec::BusRealTime { max_overruns, .. } => *max_overruns,
            _ => 0,
        }
    }

    /// Whether cases must run one at a time (one TCM behind one bus).
    pub fn is_shared(&self) -> bool {
        matches!(self, TcmSpec::Bus { .. } | TcmSpec::BusRealTime { .. })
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
