//! Components of the DCT tractor of the third seed that the 6-speed does not have, each pure
//! and stepped by the caller: the proportional control valves of its HCU (clutch PCVs of the
//! Hydac PDR10830 class, synchronizer PCVs of the Hydraforce EHPR-G38A class), the
//! synchronizer actuator whose stepped piston turns two valve pressures into a sleeve force
//! (the seed's equations 1-2) and moves the sleeve, and the synchronizer itself (cone, blocker
//! ring, dog teeth). The tractor's plant that joins them to [`crate::powertrain`] is issue
//! 11's next part; these are tested alone against the seed's figures and closed forms.

mod pcv;
mod sleeve;
mod synchronizer;

pub use pcv::{Pcv, PcvParams};
pub use sleeve::{Sleeve, SleeveParams};
pub use synchronizer::{SyncParams, SyncState, Synchronizer};

#[cfg(test)]
mod tests;
