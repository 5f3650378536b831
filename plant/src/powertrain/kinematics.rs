//! From a description to speeds: the meshes tie bodies into sets, each set turning as one
//! degree of freedom (its first body's speed the coordinate), and each gear set by its chart
//! adds one, its internal speed ([`super::gear_set`]); the bodies a gear set's elements hold
//! or drive turn at what its chart gives them. Every body's speed and every element's slip
//! is a row over the coordinates; the mass matrix sums every body's kinetic energy.

use std::collections::{HashMap, HashSet};
use std::fmt;

use nalgebra::DMatrix;

use super::description::{ElementDesc, ElementKind, GearSetDesc, PowertrainDescription};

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
    /// A gear set whose chart does not make a gear set (`message` says why).
    GearSet { set: String, message: String },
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
            PowertrainError::GearSet { set, message } => {
                write!(f, "gear set `{set}`: {message}")
            }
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
    /// Body `i`'s speed as a row over the coordinates.
    speed: Vec<Vec<f64>>,
    /// What each coordinate is the speed of: a body, or a gear set's internal speed.
    coordinates: Vec<String>,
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
        // The bodies the gear sets' elements hold or drive: their speeds are the charts'.
        let sets: Vec<SetMembers> = desc
            .gear_sets
            .iter()
            .map(|set| SetMembers::of(set, desc, &index))
            .collect::<Result<_, _>>()?;
        let mut member_of: HashMap<usize, (usize, usize)> = HashMap::new();
        let mut element_of: HashMap<&str, usize> = HashMap::new();
        for (s, m) in sets.iter().enumerate() {
            let set = &desc.gear_sets[s].name;
            for (k, &b) in m.bodies.iter().enumerate() {
                let element = m.elements[k].as_str();
                if let Some(first) = element_of.insert(element, s) {
                    return Err(PowertrainError::GearSet {
                        set: set.clone(),
                        message: format!(
                            "`{element}` is in the chart of gear set `{}` too; an element \
                             belongs to one set",
                            desc.gear_sets[first].name
                        ),
                    });
                }
                if let Some((first, _)) = member_of.insert(b, (s, k)) {
                    return Err(PowertrainError::GearSet {
                        set: set.clone(),
                        message: format!(
                            "`{}` is turned by gear set `{}`'s chart too; a body is a member of \
                             one set",
                            desc.bodies[b].name, desc.gear_sets[first].name
                        ),
                    });
                }
            }
        }
        // Mesh sets: each body's set and its factor on the set's first body's speed.
        let mut comp: Vec<Option<(usize, f64)>> = vec![None; desc.bodies.len()];
        let mut comp_first = Vec::new();
        for start in 0..desc.bodies.len() {
            if comp[start].is_some() {
                continue;
            }
            let c_id = comp_first.len();
            comp_first.push(start);
            comp[start] = Some((c_id, 1.0));
            let mut stack = vec![start];
            while let Some(i) = stack.pop() {
                let (_, c) = comp[i].expect("visited");
                for &(j, factor, m) in &next[i] {
                    let cj = c * factor;
                    if !cj.is_normal() {
                        let mesh = &desc.meshes[m];
                        return Err(PowertrainError::BadNumber {
                            at: format!("mesh {} ({} -> {})", m + 1, mesh.driver, mesh.driven),
                            value: cj,
                            expected: "a speed factor f64 can hold (the ratios of a chain of \
                                       meshes multiply to it)",
                        });
                    }
                    match comp[j] {
                        None => {
                            comp[j] = Some((c_id, cj));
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
        let comp: Vec<(usize, f64)> = comp.into_iter().map(|c| c.expect("all visited")).collect();
        // A mesh set with a gear set's member in it turns at that member's speed; the others
        // are coordinates, in the order of their first bodies, then the sets' internal speeds.
        let mut comp_member: Vec<Option<usize>> = vec![None; comp_first.len()];
        let mut members: Vec<usize> = member_of.keys().copied().collect();
        members.sort_unstable();
        for b in members {
            let c = comp[b].0;
            if let Some(other) = comp_member[c] {
                let (x, y) = (other.min(b), other.max(b));
                return Err(PowertrainError::GearSet {
                    set: desc.gear_sets[member_of[&b].0].name.clone(),
                    message: format!(
                        "`{}` and `{}` are meshed together, so a chart cannot turn each at its own speed",
                        desc.bodies[x].name, desc.bodies[y].name
                    ),
                });
            }
            comp_member[c] = Some(b);
        }
        let mut coordinates = Vec::new();
        let mut comp_dof = vec![None; comp_first.len()];
        for (c, &first) in comp_first.iter().enumerate() {
            if comp_member[c].is_none() {
                comp_dof[c] = Some(coordinates.len());
                coordinates.push(desc.bodies[first].name.clone());
            }
        }
        let set_dof: Vec<usize> = desc
            .gear_sets
            .iter()
            .map(|set| {
                coordinates.push(format!("{}.internal", set.name));
                coordinates.len() - 1
            })
            .collect();
        let dof = coordinates.len();
        let mut speed: Vec<Vec<f64>> = vec![Vec::new(); desc.bodies.len()];
        for (i, &(c, factor)) in comp.iter().enumerate() {
            if let Some(d) = comp_dof[c] {
                speed[i] = vec![0.0; dof];
                speed[i][d] = factor;
            }
        }
        let mut chart_rows: HashMap<String, Vec<f64>> = HashMap::new();
        for ((set, members), &internal) in desc.gear_sets.iter().zip(&sets).zip(&set_dof) {
            for (side, what, name) in [
                (members.input, "input", &set.input),
                (members.output, "output", &set.output),
            ] {
                if comp_dof[comp[side].0].is_none() {
                    return Err(PowertrainError::GearSet {
                        set: set.name.clone(),
                        message: format!(
                            "its {what} `{name}` is meshed to a body its chart sets the speed of"
                        ),
                    });
                }
            }
            if comp[members.input].0 == comp[members.output].0 {
                return Err(PowertrainError::GearSet {
                    set: set.name.clone(),
                    message: format!(
                        "its input `{}` and output `{}` are meshed together",
                        set.input, set.output
                    ),
                });
            }
            let rows = super::gear_set::chart_rows(
                set,
                &members.elements,
                &speed[members.input],
                &speed[members.output],
                internal,
            )?;
            for (k, row) in rows.into_iter().enumerate() {
                let b = members.bodies[k];
                speed[b] = if members.brakes[k] {
                    row.clone()
                } else {
                    let input = &speed[members.input];
                    input.iter().zip(&row).map(|(w, s)| w - s).collect()
                };
                chart_rows.insert(members.elements[k].clone(), row);
            }
        }
        // The rest of a member's mesh set turns with it.
        for i in 0..desc.bodies.len() {
            let (c, factor) = comp[i];
            if let Some(m) = comp_member[c] {
                if m != i {
                    let scale = factor / comp[m].1;
                    speed[i] = speed[m].iter().map(|v| v * scale).collect();
                }
            }
        }
        let mut pt = Powertrain {
            body_names: desc.bodies.iter().map(|b| b.name.clone()).collect(),
            inertias_kgm2: desc.bodies.iter().map(|b| b.inertia_kgm2).collect(),
            speed,
            coordinates,
            elements: Vec::new(),
            element_rows: Vec::new(),
        };
        let m = pt.mass_matrix();
        for d in 0..dof {
            if m[(d, d)] <= 0.0 {
                return Err(PowertrainError::NoInertia {
                    body: pt.coordinates[d].clone(),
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
            let row = match chart_rows.remove(&e.name) {
                Some(row) => row,
                None => {
                    let row_a = &pt.speed[a];
                    let row: Vec<f64> = match b {
                        Some(b) => row_a.iter().zip(&pt.speed[b]).map(|(x, y)| x - y).collect(),
                        None => row_a.iter().map(|&x| 0.0 + x).collect(),
                    };
                    let scale = row_a.iter().fold(0.0_f64, |s, v| s.max(v.abs()));
                    if row.iter().all(|&v| v.abs() <= 1e-12 * scale) {
                        return Err(PowertrainError::AlwaysLocked {
                            element: e.name.clone(),
                        });
                    }
                    row
                }
            };
            pt.elements.push(e.clone());
            pt.element_rows.push(row);
        }
        Ok(pt)
    }

    /// Number of independent speeds.
    pub fn dof(&self) -> usize {
        self.coordinates.len()
    }

    /// What each independent speed is, in order: a body's name, or `SET.internal` for a gear
    /// set's internal speed.
    pub fn coordinates(&self) -> Vec<&str> {
        self.coordinates.iter().map(String::as_str).collect()
    }

    fn body_index(&self, name: &str) -> Option<usize> {
        self.body_names.iter().position(|n| n == name)
    }

    /// A body's speed as a row over the coordinates.
    pub fn body_row(&self, name: &str) -> Option<Vec<f64>> {
        Some(self.speed[self.body_index(name)?].clone())
    }

    /// The bodies in the description's order: name, inertia (kg m^2) and speed row.
    pub fn bodies(&self) -> impl Iterator<Item = (&str, f64, &[f64])> {
        self.body_names
            .iter()
            .zip(&self.inertias_kgm2)
            .zip(&self.speed)
            .map(|((n, &j), row)| (n.as_str(), j, row.as_slice()))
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

    /// The mass matrix over the coordinates: the kinetic energy of every body, `J r r^T`
    /// for its speed row `r`, summed in the description's order (diagonal where each body
    /// turns with one coordinate, as through meshes alone). Each term is `(r_i r_j) J`, the
    /// 6-speed's closed form's order; the tractor's were `J c c` before gear sets came, and
    /// four of its bodies' terms differ from that in the last bit, but every coordinate's
    /// sum rounds the same (its traces are byte-identical).
    pub fn mass_matrix(&self) -> DMatrix<f64> {
        let n = self.dof();
        let mut m = DMatrix::zeros(n, n);
        for (row, &j) in self.speed.iter().zip(&self.inertias_kgm2) {
            for r in 0..n {
                for c in 0..n {
                    m[(r, c)] += row[r] * row[c] * j;
                }
            }
        }
        m
    }
}

/// A gear set's elements (in the order its gears first name them) with the body each holds
/// or drives, whether it is a brake, and the set's input and output bodies.
struct SetMembers {
    elements: Vec<String>,
    bodies: Vec<usize>,
    brakes: Vec<bool>,
    input: usize,
    output: usize,
}

impl SetMembers {
    fn of(
        set: &GearSetDesc,
        desc: &PowertrainDescription,
        index: &HashMap<&str, usize>,
    ) -> Result<Self, PowertrainError> {
        let body = |name: &str| {
            index
                .get(name)
                .copied()
                .ok_or_else(|| PowertrainError::UnknownBody {
                    at: format!("gear set `{}`", set.name),
                    name: name.to_string(),
                })
        };
        let input = body(&set.input)?;
        let output = body(&set.output)?;
        let err = |message: String| PowertrainError::GearSet {
            set: set.name.clone(),
            message,
        };
        if set.gears.is_empty() {
            return Err(err("its chart has no [[gear]]".into()));
        }
        let mut members = SetMembers {
            elements: Vec::new(),
            bodies: Vec::new(),
            brakes: Vec::new(),
            input,
            output,
        };
        for gear in &set.gears {
            for name in &gear.engaged {
                if members.elements.contains(name) {
                    continue;
                }
                let e = desc
                    .elements
                    .iter()
                    .find(|e| &e.name == name)
                    .ok_or_else(|| {
                        err(format!(
                            "gear `{}`: no element is named `{name}`",
                            gear.name
                        ))
                    })?;
                let member = match (e.kind, e.b.as_deref()) {
                    (ElementKind::Brake, _) => e.a.as_str(),
                    (ElementKind::Clutch, Some(b)) if e.a == set.input => b,
                    _ => {
                        return Err(err(format!(
                            "`{name}` is neither a brake nor a clutch from its input `{}` \
                             (its a = \"{}\")",
                            set.input, e.a
                        )))
                    }
                };
                let b = body(member)?;
                if b == input || b == output || members.bodies.contains(&b) {
                    return Err(err(format!(
                        "`{name}` holds or drives `{member}`, which the chart already turns"
                    )));
                }
                members.elements.push(name.clone());
                members.bodies.push(b);
                members.brakes.push(e.kind == ElementKind::Brake);
            }
        }
        Ok(members)
    }
}
