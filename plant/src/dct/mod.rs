//! Components of the DCT tractor of the third seed that the 6-speed does not have, each pure
//! and stepped by the caller: the proportional control valves of its HCU (clutch PCVs of the
//! Hydac PDR10830 class, synchronizer PCVs of the Hydraforce EHPR-G38A class), the
//! synchronizer actuator whose stepped piston turns two valve pressures into a sleeve force
//! (the seed's equations 1-2) and moves the sleeve, and the synchronizer itself (cone, blocker
//! ring, dog teeth), the wet clutches of the seed's table 6, the engine with its RPM control,
//! and [`TractorPlant`], which joins them on a [`crate::powertrain`] description and steps
//! the whole tractor under a TCU's currents (the reference TCU, the cases and the bench's
//! wiring of it are issue 11's next parts).

mod clutch;
mod engine;
mod pcv;
mod sleeve;
mod synchronizer;
mod tractor;

pub use clutch::WetClutchParams;
pub use engine::{TractorEngine, TractorEngineParams};
pub use pcv::{Pcv, PcvParams};
pub use sleeve::{Sleeve, SleeveParams};
pub use synchronizer::{SyncParams, SyncState, Synchronizer};
pub use tractor::{
    TractorBody, TractorError, TractorInputs, TractorParams, TractorPlant, TractorSignals,
    CLUTCHES, RANGES, SLEEVES,
};

#[cfg(test)]
mod tests;
