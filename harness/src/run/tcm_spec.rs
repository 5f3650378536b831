//! Which TCM a run is against, as the user names it (`--tcm`): the in-process reference TCM
//! or one of its faulty variants, or whatever TCM answers on a bus, in lockstep or in real
//! time. Builds the [`TcmLink`] for each case.

use std::sync::Arc;

use contract::io::Lever;
use plant::VehicleParams;
use tcm::Variant;

use crate::can_bench::lockstep::LockstepLink;
use crate::can_bench::realtime::RealTimeLink;
use crate::can_bench::signal_map::SignalMap;
use crate::link::{InProcess, LinkError, TcmLink};
use crate::transport::BusAddress;

/// The task period the bench assumes for a TCM on a bus (the contract's, 10 ms).
pub use contract::timing::TASK_PERIOD_S;

/// Which TCM to run, with what it needs to be reached.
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

/// A `--tcm` name that names no TCM, with what was expected.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct TcmNameError(String);

/// The TCM as named on the command line (`--tcm`), before any file is read.
#[derive(Debug, Clone, PartialEq)]
pub enum TcmChoice {
    /// `reference` or `reference:<variant>`.
    Reference(Variant),
    /// `bus:socketcand://HOST:PORT/BUS` or `bus:socketcan:IFACE`.
    Bus(BusAddress),
}

impl TcmChoice {
    /// Parses `reference`, `reference:<variant>` or `bus:<address>`.
    pub fn parse(name: &str) -> Result<TcmChoice, TcmNameError> {
        if let Some(address) = name.strip_prefix("bus:") {
            return BusAddress::parse(address)
                .map(TcmChoice::Bus)
                .map_err(|e| TcmNameError(e.to_string()));
        }
        let (kind, rest) = name.split_once(':').unwrap_or((name, ""));
        match kind {
            "reference" => Variant::parse(rest)
                .map(TcmChoice::Reference)
                .ok_or_else(|| {
                    TcmNameError(format!(
                        "unknown reference TCM variant `{rest}`; expected one of: {}",
                        Variant::NAMES.join(", ")
                    ))
                }),
            _ => Err(TcmNameError(format!(
                "unknown TCM `{name}`; expected `reference`, `reference:<variant>` ({}) or \
                 `bus:socketcand://HOST:PORT/BUS` or `bus:socketcan:IFACE`",
                Variant::NAMES.join(", ")
            ))),
        }
    }
}

impl std::str::FromStr for TcmChoice {
    type Err = TcmNameError;
    fn from_str(s: &str) -> Result<Self, TcmNameError> {
        TcmChoice::parse(s)
    }
}

impl TcmSpec {
    /// The TCM `choice` names; a bus TCM is reached through `map`.
    pub fn new(choice: TcmChoice, map: impl FnOnce() -> Arc<SignalMap>) -> TcmSpec {
        match choice {
            TcmChoice::Reference(v) => TcmSpec::Reference(v),
            TcmChoice::Bus(bus) => TcmSpec::Bus { bus, map: map() },
        }
    }

    /// Parses `reference`, `reference:late-release`, `reference:early-release`, ... (an
    /// in-process TCM; a bus TCM needs its signal map, see [`TcmSpec::new`]).
    pub fn parse(name: &str) -> Result<TcmSpec, TcmNameError> {
        match TcmChoice::parse(name)? {
            TcmChoice::Reference(v) => Ok(TcmSpec::Reference(v)),
            TcmChoice::Bus(_) => Err(TcmNameError(format!(
                "`{name}` needs a signal map (TcmSpec::new)"
            ))),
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
    ) -> Result<Box<dyn TcmLink>, LinkError> {
        Ok(match self {
            TcmSpec::Reference(v) => Box::new(InProcess::new(vehicle, *v, lever, gear)),
            TcmSpec::Bus { bus, map } => Box::new(LockstepLink::connect(
                bus,
                map.clone(),
                lever,
                gear,
                TASK_PERIOD_S,
            )?),
            TcmSpec::BusRealTime { bus, map, .. } => Box::new(RealTimeLink::connect(
                bus,
                map.clone(),
                lever,
                gear,
                TASK_PERIOD_S,
            )?),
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
            .to_string()
            .contains("late-release"));
        assert!(TcmSpec::parse("can0").is_err());
        assert_eq!(
            TcmChoice::parse("bus:socketcan:can0"),
            Ok(TcmChoice::Bus(BusAddress::parse("socketcan:can0").unwrap()))
        );
        assert!(TcmChoice::parse("bus:tcp://h:1")
            .unwrap_err()
            .to_string()
            .contains("socketcand://HOST:PORT/BUS"));
    }
}
