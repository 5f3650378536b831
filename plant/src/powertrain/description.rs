//! The description of a powertrain as a vehicle file states it: bodies, meshes and elements
//! by name, SI units, every number as the file gives it (checked in
//! [`super::Powertrain::build`]).

use serde::Deserialize;

/// `[powertrain]`: the bodies, the meshes between them and the shift elements.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PowertrainDescription {
    /// Rotating bodies, in the order their speeds are numbered.
    #[serde(rename = "body")]
    pub bodies: Vec<BodyDesc>,
    /// Fixed gear meshes (and any fixed speed relation of two bodies).
    #[serde(rename = "mesh", default)]
    pub meshes: Vec<MeshDesc>,
    /// Shift elements.
    #[serde(rename = "element", default)]
    pub elements: Vec<ElementDesc>,
}

/// One rigid rotating body: a shaft with what is fixed to it, a gear free on a shaft, a drum.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BodyDesc {
    pub name: String,
    /// Moment of inertia about its axis, kg m^2 (zero for a body whose inertia is lumped into
    /// a neighbour's).
    pub inertia_kgm2: f64,
}

/// A fixed mesh: `driven` turns at `driver`'s speed divided by `ratio` (a reduction above 1;
/// negative where the pair turns the direction round, as through an idler).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MeshDesc {
    pub driver: String,
    pub driven: String,
    pub ratio: f64,
}

/// What an element is; all of them lock their two sides when engaged, and differ in what
/// engages them and how they slip (the element models' business, not the kinematics').
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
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

/// A shift element between bodies `a` and `b`, or `a` and the case when `b` is absent; its
/// slip is `w_a - w_b`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ElementDesc {
    pub name: String,
    pub kind: ElementKind,
    pub a: String,
    #[serde(default)]
    pub b: Option<String>,
    /// The synchronizer sleeve (or shift fork) the element belongs to: elements of one sleeve
    /// cannot be engaged together.
    #[serde(default)]
    pub sleeve: Option<String>,
}
