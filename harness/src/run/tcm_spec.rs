//! Which TCM a run is against, as the user names it (`--tcm`): the in-process reference TCM
//! or one of its faulty variants, or whatever TCM answers on a bus, in lockstep or in real
//! time. Builds the [`TcmLink`] for each case.

use std::sync::Arc;

use contract::io::Lever;
use plant::VehicleParams;
use tcm::tractor::TractorVariant;
use tcm::Variant;

use crate::can_bench::lockstep::LockstepLink;
use crate::can_bench::realtime::RealTimeLink;
use crate::can_bench::signal_map::SignalMap;
use crate::link::{InProcess, LinkError, TcmLink};
use crate::tractor::signal_map::TractorSignalMap;
use crate::transport::BusAddress;

/// The task period the bench assumes for a TCM on a bus (the contract's, 10 ms).
pub use contract::timing::TASK_PERIOD_S;

/// Which TCM to run, with what it needs to be reached.
#[derive(Debug, Clone)]
pub enum TcmSpec {
    /// The reference TCM in process, with a variant (the tractor's cases run the reference
    /// tractor TCU's variant of the same name, or the reference when it has none).
    Reference(Variant),
    /// A variant only the reference tractor TCU has: the tractor's cases run it, a car's
    /// case is an error.
    ReferenceTractor(TractorVariant),
    /// Whatever TCM answers on a bus, in lockstep, through a signal map (a car's TCM) or
    /// a tractor signal map (a tractor's TCU).
    Bus {
        bus: BusAddress,
        map: Arc<SignalMap>,
        tractor_map: Arc<TractorSignalMap>,
    },
    /// A free-running TCM on a bus, the plant paced by the wall clock.
    BusRealTime {
        bus: BusAddress,
        map: Arc<SignalMap>,
        tractor_map: Arc<TractorSignalMap>,
        /// Overruns a case may have and still be a valid bench run.
        max_overruns: usize,
    },
}

impl PartialEq for TcmSpec {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (TcmSpec::Reference(a), TcmSpec::Reference(b)) => a == b,
            (TcmSpec::ReferenceTractor(a), TcmSpec::ReferenceTractor(b)) => a == b,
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
    /// `reference:<variant>` of a variant only the reference tractor TCU has.
    ReferenceTractor(TractorVariant),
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
                .or_else(|| TractorVariant::parse(rest).map(TcmChoice::ReferenceTractor))
                .ok_or_else(|| {
                    TcmNameError(format!(
                        "unknown reference TCM variant `{rest}`; expected one of: {} (the \
                         tractor TCU's: {})",
                        Variant::NAMES.join(", "),
                        TractorVariant::NAMES.join(", ")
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
            TcmChoice::ReferenceTractor(v) => TcmSpec::ReferenceTractor(v),
            TcmChoice::Bus(bus) => TcmSpec::bus(bus, map()),
        }
    }

    /// A TCM on `bus` in lockstep through `map`, a tractor's TCU through the bench's own
    /// tractor signal map.
    pub fn bus(bus: BusAddress, map: Arc<SignalMap>) -> TcmSpec {
        TcmSpec::Bus {
            bus,
            map,
            tractor_map: TractorSignalMap::built_in(),
        }
    }

    /// The same spec with a tractor's TCU on the bus reached through `tractor_map` (an
    /// in-process TCM has no map: unchanged).
    pub fn with_tractor_map(mut self, tractor: Arc<TractorSignalMap>) -> TcmSpec {
        if let TcmSpec::Bus { tractor_map, .. } | TcmSpec::BusRealTime { tractor_map, .. } =
            &mut self
        {
            *tractor_map = tractor;
        }
        self
    }

    /// Parses `reference`, `reference:late-release`, `reference:early-release`, ... (an
    /// in-process TCM; a bus TCM needs its signal map, see [`TcmSpec::new`]).
    pub fn parse(name: &str) -> Result<TcmSpec, TcmNameError> {
        match TcmChoice::parse(name)? {
            TcmChoice::Reference(v) => Ok(TcmSpec::Reference(v)),
            TcmChoice::ReferenceTractor(v) => Ok(TcmSpec::ReferenceTractor(v)),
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
            TcmSpec::ReferenceTractor(v) => {
                return Err(LinkError::Unsupported(format!(
                    "`reference:{}` is a variant of the tractor's TCU; a car's case runs \
                     against the reference TCM or one of its variants ({})",
                    v.name(),
                    Variant::NAMES.join(", ")
                )))
            }
            TcmSpec::Bus { bus, map, .. } => Box::new(LockstepLink::connect(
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
            TcmSpec::Bus {
                bus,
                map,
                tractor_map,
            }
            | TcmSpec::BusRealTime {
                bus,
                map,
                tractor_map,
                ..
            } => Some(TcmSpec::BusRealTime {
                bus,
                map,
                tractor_map,
                max_overruns,
            }),
            TcmSpec::Reference(_) | TcmSpec::ReferenceTractor(_) => None,
        }
    }

    /// Overruns a real-time case may have and still be valid (0 when not real time).
    pub fn max_overruns(&self) -> usize {
        match self {
            TcmSpec::BusRealTime { max_overruns, .. } => *max_overruns,
            _ => 0,
        }
    }

    /// The reference tractor TCU's variant a tractor case runs against in process: the one
    /// `--tcm` named, or the reference tractor TCU's variant of a car variant's name; an
    /// error for a name the tractor TCU lacks and for a TCM on a bus.
    pub fn tractor_variant(&self) -> Result<TractorVariant, String> {
        match self {
            TcmSpec::ReferenceTractor(v) => Ok(*v),
            TcmSpec::Reference(v) => TractorVariant::parse(v.name()).ok_or_else(|| {
                format!(
                    "the reference tractor TCU has no variant `{}`; its variants: {}",
                    v.name(),
                    TractorVariant::NAMES.join(", ")
                )
            }),
            TcmSpec::Bus { .. } | TcmSpec::BusRealTime { .. } => {
                Err("a TCU on a bus has no variant: it is what it is".into())
            }
        }
    }

    /// The link a tractor case runs against: the reference tractor TCU's variant in process
    /// ([`TcmSpec::tractor_variant`]), or a tractor TCU on the bus, in lockstep or in real
    /// time; an error that says why for a name the tractor TCU lacks or a bus not reached.
    pub fn tractor_link(&self) -> Result<Box<dyn crate::tractor::TractorLink>, String> {
        match self {
            TcmSpec::Bus {
                bus, tractor_map, ..
            } => crate::tractor::bus_link::TractorBusLink::connect(bus, tractor_map.clone())
                .map(|l| Box::new(l) as Box<dyn crate::tractor::TractorLink>)
                .map_err(|e| e.to_string()),
            TcmSpec::BusRealTime {
                bus, tractor_map, ..
            } => crate::tractor::realtime_link::TractorRealTimeLink::connect(
                bus,
                tractor_map.clone(),
            )
            .map(|l| Box::new(l) as Box<dyn crate::tractor::TractorLink>)
            .map_err(|e| e.to_string()),
            _ => self
                .tractor_variant()
                .map(|v| Box::new(crate::tractor::InProcessTractor::new(v)) as _),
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
        let tractor_only = TcmSpec::parse("reference:no-preselect").unwrap();
        assert_eq!(
            tractor_only,
            TcmSpec::ReferenceTractor(TractorVariant::NoPreselect)
        );
        assert_eq!(
            TcmSpec::parse("reference:late-release")
                .unwrap()
                .tractor_variant(),
            Ok(TractorVariant::LateRelease)
        );
        assert!(TcmSpec::parse("reference:early-release")
            .unwrap()
            .tractor_variant()
            .unwrap_err()
            .contains("no-preselect"));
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
