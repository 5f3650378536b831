//! From a description to speeds: every body's speed is a multiple of one independent speed
//! (the meshes tie bodies into sets, each set turning as one degree of freedom, its first
//! body's speed the coordinate), every element's slip a row over the coordinates, and the
//! mass matrix.

use std::collections::{HashMap, HashSet};
use std::fmt;

use nalgebra::DMatrix;

use super::description::{ElementDesc, ElementKind, PowertrainDescription};

/// A description that cannot be a powertrain, with what is wrong in it.
#[derive(Debug, Clone, PartialEq)]
pub enum PowertrainError {
    /// No body at all.
    NoBodies,
    /// Two bodies or two elements of one name (`what`: "bodies" or "elements").
    Duplicate { what: &'static str, name: String },
    /// A mesh or an element names a body the description does not have.
    UnknownBody { at: String, name: String },
    /// A number outside what it can be (`expected` says what).
    BadNumber {
        at: String,
        value: f64,
        expected: &'static str,
    },
    /// A loop of meshes asks one body to turn at two speeds.
    InconsistentLoop { at: String, body: String },
    /// An element whose two sides the meshes already turn at one speed (never slips).
    AlwaysLocked { element: String },
    /// A set of bodies turning as one has no inertia (its speed would be undetermined).
    NoInertia { body: String },
    /// An element name the powertrain does not have.
    UnknownElement { name: String },
    /// A brake given a second side: a brake holds one body to the case.
    BrakeWithTwoSides { element: String, b: String },
    /// Two elements of one sleeve asked engaged together.
    SleeveConflict {
        sleeve: String,
        first: String,
        second: String,
    },
}

impl fmt::Display for PowertrainError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PowertrainError::NoBodies => write!(f, "a powertrain needs at least one [[body]]"),
            PowertrainError::Duplicate { what, name } => {
                write!(f, "two {what} are named `{name}`")
            }
            PowertrainError::UnknownBody { at, name } => {
                write!(f, "{at}: no body is named `{name}`")
            }
            PowertrainError::BadNumber {
                at,
                value,
                expected,
            } => write!(f, "{at}: {value} is not {expected}"),
            PowertrainError::InconsistentLoop { at, body } => write!(
                f,
                "{at}: closes a loop of meshes that asks `{body}` to turn at two speeds"
            ),
            PowertrainError::AlwaysLocked { element } => write!(
                f,
                "element `{element}`: the meshes already turn its two sides at one speed"
            ),
            PowertrainError::NoInertia { body } => write!(
                f,
                "the bodies turning with `{body}` have no inertia (give one of them inertia_kgm2 > 0)"
            ),
            PowertrainError::UnknownElement { name } => write!(f, "no element is named `{name}`"),
            PowertrainError::BrakeWithTwoSides { element, b } => write!(
                f,
                "element `{element}`: a brake holds one body (`a`) to the case, and `b = \"{b}\"` \
                 names a second; leave `b` out, or make it a clutch between the two"
            ),
            PowertrainError::SleeveConflict {
                sleeve,
                first,
                second,
            } => write!(
                f,
                "`{first}` and `{second}` are both on sleeve `{sleeve}` and cannot be engaged together"
            ),
        }
    }
}

impl std::error::Error for PowertrainError {}

/// A powertrain built from its description.
#[derive(Debug, Clone)]
pub struct Powertrain {
    body_names: Vec<String>,
    inertias_kgm2: Vec<f64>,
    /// Body `i` turns at `speed[i].1` times coordinate `speed[i].0`.
    speed: Vec<(usize, f64)>,
    /// The body whose speed each coordinate is.
    roots: Vec<usize>,
    elements: Vec<ElementDesc>,
    element_rows: Vec<Vec<f64>>,
}

fn check_number(
    at: impl Fn() -> String,
    value: f64,
    ok: bool,
    expected: &'static str,
) -> Result<(), PowertrainError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(PowertrainError::BadNumber {
            at: at(),
            value,
            expected,
        })
    }
}

impl Powertrain {
    /// Builds the speeds, rows and inertias of `desc`, or says what is wrong with it.
    pub fn build(desc: &PowertrainDescription) -> Result<Self, PowertrainError> {
        if desc.bodies.is_empty() {
            return Err(PowertrainError::NoBodies);
        }
        let mut index: HashMap<&str, usize> = HashMap::new();
        for (i, b) in desc.bodies.iter().enumerate() {
            if index.insert(b.name.as_str(), i).is_some() {
                return Err(PowertrainError::Duplicate {
                    what: "bodies",
                    name: b.name.clone(),
                });
            }
            check_number(
                || format!("body `{}` inertia_kgm2", b.name),
                b.inertia_kgm2,
                b.inertia_kgm2 >= 0.0,
                "an inertia of 0 kg m^2 or more",
            )?;
        }
        let body = |at: &dyn Fn() -> String, name: &str| {
            index
                .get(name)
                .copied()
                .ok_or_else(|| PowertrainError::UnknownBody {
                    at: at(),
                    name: name.to_string(),
                })
        };
        // Each body's neighbours through the meshes, with the factor on its speed.
        let mut next: Vec<Vec<(usize, f64, usize)>> = vec![Vec::new(); desc.bodies.len()];
        for (m, mesh) in desc.meshes.iter().enumerate() {
            let at = || format!("mesh {} ({} -> {})", m + 1, mesh.driver, mesh.driven);
            let a = body(&at, &mesh.driver)?;
            let b = body(&at, &mesh.driven)?;
            check_number(
                at,
                mesh.ratio,
                mesh.ratio != 0.0 && a != b,
                "a ratio other than 0 between two bodies",
            )?;
            next[a].push((b, 1.0 / mesh.ratio, m));
            next[b].push((a, mesh.ratio, m));
        }
        let mut speed: Vec<Option<(usize, f64)>> = vec![None; desc.bodies.len()];
        let mut roots = Vec::new();
        for start in 0..desc.bodies.len() {
            if speed[start].is_some() {
                continue;
            }
            let dof = roots.len();
            roots.push(start);
            speed[start] = Some((dof, 1.0));
            let mut stack = vec![start];
            while let Some(i) = stack.pop() {
                let (_, c) = speed[i].expect("visited");
                for &(j, factor, m) in &next[i] {
                    let cj = c * factor;
                    match speed[j] {
                        None => {
                            speed[j] = Some((dof, cj));
                            stack.push(j);
                        }
                        Some((_, known)) => {
                            if (known - cj).abs() > 1e-9 * known.abs().max(cj.abs()) {
                                let mesh = &desc.meshes[m];
                                return Err(PowertrainError::InconsistentLoop {
                                    at: format!(
                                        "mesh {} ({} -> {})",
                                        m + 1,
                                        mesh.driver,
                                        mesh.driven
                                    ),
                                    body: desc.bodies[j].name.clone(),
                                });
                            }
                        }
                    }
                }
            }
        }
        let speed: Vec<(usize, f64)> = speed.into_iter().map(|s| s.expect("all visited")).collect();
        let mut pt = Powertrain {
            body_names: desc.bodies.iter().map(|b| b.name.clone()).collect(),
            inertias_kgm2: desc.bodies.iter().map(|b| b.inertia_kgm2).collect(),
            speed,
            roots,
            elements: Vec::new(),
            element_rows: Vec::new(),
        };
        for (d, &root) in pt.roots.iter().enumerate() {
            let inertia: f64 = (0..pt.body_names.len())
                .filter(|&i| pt.speed[i].0 == d)
                .map(|i| pt.inertias_kgm2[i])
                .sum();
            if inertia <= 0.0 {
                return Err(PowertrainError::NoInertia {
                    body: pt.body_names[root].clone(),
                });
            }
        }
        let mut names: HashSet<&str> = HashSet::new();
        for e in &desc.elements {
            if !names.insert(e.name.as_str()) {
                return Err(PowertrainError::Duplicate {
                    what: "elements",
                    name: e.name.clone(),
                });
            }
            let at = || format!("element `{}`", e.name);
            if let (ElementKind::Brake, Some(b)) = (&e.kind, &e.b) {
                return Err(PowertrainError::BrakeWithTwoSides {
                    element: e.name.clone(),
                    b: b.clone(),
                });
            }
            let a = body(&at, &e.a)?;
            let b = e.b.as_deref().map(|n| body(&at, n)).transpose()?;
            let mut row = vec![0.0; pt.roots.len()];
            let (da, ca) = pt.speed[a];
            row[da] += ca;
            if let Some(b) = b {
                let (db, cb) = pt.speed[b];
                row[db] -= cb;
            }
            if row.iter().all(|&v| v.abs() <= 1e-12 * ca.abs()) {
                return Err(PowertrainError::AlwaysLocked {
                    element: e.name.clone(),
                });
            }
            pt.elements.push(e.clone());
            pt.element_rows.push(row);
        }
        Ok(pt)
    }

    /// Number of independent speeds.
    pub fn dof(&self) -> usize {
        self.roots.len()
    }

    /// The body each independent speed is the speed of, in order.
    pub fn coordinates(&self) -> Vec<&str> {
        self.roots
            .iter()
            .map(|&i| self.body_names[i].as_str())
            .collect()
    }

    fn body_index(&self, name: &str) -> Option<usize> {
        self.body_names.iter().position(|n| n == name)
    }

    /// A body's speed as a row over the coordinates.
    pub fn body_row(&self, name: &str) -> Option<Vec<f64>> {
        let (d, c) = self.speed[self.body_index(name)?];
        let mut row = vec![0.0; self.dof()];
        row[d] = c;
        Some(row)
    }

    /// The elements in the description's order.
    pub fn elements(&self) -> &[ElementDesc] {
        &self.elements
    }

    /// An element's position in [`Powertrain::elements`].
    pub fn element_index(&self, name: &str) -> Result<usize, PowertrainError> {
        self.elements
            .iter()
            .position(|e| e.name == name)
            .ok_or_else(|| PowertrainError::UnknownElement {
                name: name.to_string(),
            })
    }

    /// An element's slip (`w_a - w_b`) as a row over the coordinates.
    pub fn slip_row(&self, name: &str) -> Result<&[f64], PowertrainError> {
        Ok(&self.element_rows[self.element_index(name)?])
    }

    /// The slip row of the element at `index` (see [`Powertrain::element_index`]).
    pub fn slip_row_at(&self, index: usize) -> &[f64] {
        &self.element_rows[index]
    }

    /// The mass matrix over the coordinates: the kinetic energy of every body, `J c^2` on
    /// the coordinate it turns with (diagonal: each body turns with one coordinate).
    pub fn mass_matrix(&self) -> DMatrix<f64> {
        let mut m = DMatrix::zeros(self.dof(), self.dof());
        for (i, &(d, c)) in self.speed.iter().enumerate() {
            m[(d, d)] += self.inertias_kgm2[i] * c * c;
        }
        m
    }
}
