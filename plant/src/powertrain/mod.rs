//! A powertrain as data: the rotating bodies (shafts, free gears, drums) with their
//! inertias, the fixed gear meshes between them and the shift elements (clutches, brakes,
//! synchronizers, dog clutches) that lock two bodies together or a body to the case. From
//! such a description ([`PowertrainDescription`], deserialized from a vehicle file's
//! `[powertrain]`) [`Powertrain::build`] derives what the element solver works with: the
//! independent speeds (one per set of bodies the meshes tie together), every body's speed and
//! every element's slip as a row over them, and the mass matrix.
//!
//! Both powertrains run on it: the DCT tractor of the third seed
//! (`cases/vehicles/dct-tractor-powertrain.toml`, shafts and gears by their meshes) and the
//! 6-speed of the Delphi seeds ([`crate::a6_powertrain`], its gear set by the apply chart and
//! ratios, [`GearSetDesc`]). Meshes form trees and loops of two-body relations; a planetary
//! set by its tooth counts (a three-body Willis relation) is not described yet.
//!
//! Pure: no I/O; the same description gives bit-identical rows.

mod description;
mod gear_set;
mod kinematics;
mod locking;

pub use description::{
    BodyDesc, ChartGearDesc, ElementDesc, ElementKind, GearSetDesc, MeshDesc, PowertrainDescription,
};
pub use kinematics::{Powertrain, PowertrainError};
pub use locking::Locked;

#[cfg(test)]
mod tests;
