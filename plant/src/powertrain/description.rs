//! The description of a powertrain as a vehicle file states it: bodies, meshes and elements
//! by name, SI units, every number as the file gives it (checked in
//! [`super::Powertrain::build`]).

use serde::{Deserialize, Serialize};

/// `[powertrain]`: the bodies, the meshes between them and the shift elements.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PowertrainDescription {
    /// Rotating bodies, in the order their speeds are numbered.
    #[serde(rename = "body")]
    pub bodies: Vec<BodyDesc>,
    /// Fixed gear meshes (and any fixed speed relation of two bodies).
    #[serde(rename = "mesh", default, skip_serializing_if = "Vec::is_empty")]
    pub meshes: Vec<MeshDesc>,
    /// Shift elements.
    #[serde(rename = "element", default, skip_serializing_if = "Vec::is_empty")]
    pub elements: Vec<ElementDesc>,
    /// Gear sets known by their apply chart and ratios rather than their tooth counts.
    #[serde(rename = "gear_set", default, skip_serializing_if = "Vec::is_empty")]
    pub gear_sets: Vec<GearSetDesc>,
}

/// One rigid rotating body: a shaft with what is fixed to it, a gear free on a shaft, a drum.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BodyDesc {
    pub name: String,
    /// Moment of inertia about its axis, kg m^2 (zero for a body whose inertia is lumped into
    /// a neighbour's).
    pub inertia_kgm2: f64,
}

/// A fixed mesh: `driven` turns at `driver`'s speed divided by `ratio` (a reduction above 1;
/// negative where the pair turns the direction round, as through an idler).
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MeshDesc {
    pub driver: String,
    pub driven: String,
    pub ratio: f64,
}

/// What an element is; all of them lock their two sides when engaged, and differ in what
/// engages them and how they slip (the element models' business, not the kinematics').
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ElementKind {
    /// Wet multi-disk clutch between two bodies.
    Clutch,
    /// Wet multi-disk brake: a body to the case.
    Brake,
    /// One side of a synchronizer: a cone that synchronizes, then dog teeth that lock.
    Synchronizer,
    /// Dog clutch without synchronizing cone.
    Dog,
    /// One-way clutch.
    OneWay,
}

/// A gear set whose tooth counts are not known but whose apply chart and ratios are (the
/// 6-speed of the Delphi seeds: the papers give its ratios and which two elements make each
/// gear). It adds one independent speed, its internal speed `u`, to the powertrain; every
/// element of its chart is a brake, whose body then turns at the element's slip, or a clutch
/// from the set's `input` (as `a`), whose other body turns at the input's speed minus the
/// slip. The slip of `reference` is `-u`; every other element's is
/// `w_input - R w_output + c u`, with `R` the ratio of the gear it makes with `reference` and
/// `c` following from the gears without `reference`, `gauge`'s being 1 (the scale of `u`).
/// Slips are in these normalized units: coefficient 1 on the input.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GearSetDesc {
    pub name: String,
    /// The body that drives the set (the turbine shaft of an automatic).
    pub input: String,
    /// The body the set drives.
    pub output: String,
    /// The element every other element makes a gear with (the A6's UD).
    pub reference: String,
    /// The element whose coefficient on the internal speed is 1.
    pub gauge: String,
    /// The apply chart.
    #[serde(rename = "gear")]
    pub gears: Vec<ChartGearDesc>,
}

/// One gear of a chart: the two elements that make it and its ratio, input speed over output
/// speed (negative for a reverse).
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ChartGearDesc {
    pub name: String,
    pub engaged: [String; 2],
    pub ratio: f64,
}

/// A shift element between bodies `a` and `b`, or `a` and the case when `b` is absent; its
/// slip is `w_a - w_b`.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ElementDesc {
    pub name: String,
    pub kind: ElementKind,
    pub a: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub b: Option<String>,
    /// The synchronizer sleeve (or shift fork) the element belongs to: elements of one sleeve
    /// cannot be engaged together.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sleeve: Option<String>,
}
