//! Gear-train kinematics of the 6-speed: every element's slip as a linear function of the
//! driveline's four independent speeds (engine/impeller, turbine = transmission input,
//! transmission output, and one internal speed `u`), taken from the powertrain built from the
//! A6's description ([`crate::a6_powertrain`]; its gear set by the apply chart and ratios,
//! [`crate::powertrain`]).
//!
//! With `q` the member UD drives and `u = w_q - w_in`, UD's slip is `-u`, and every other
//! shift element's slip is `(w_in - R_c w_out) + c_c u`, where `R_c` is the ratio of the gear
//! it makes with UD (LR 1st, 2-6 2nd, 3-5-R 3rd, OD 4th) and `c_c` follows from gears 5, 6
//! and R with the gauge `c_OD = 1`. The plant never asks which gear is engaged: locked
//! elements are constraints, and the speeds follow.
//!
//! Element slips and torques are expressed in these normalized coordinates (coefficient 1 on
//! the input speed); capacities in the vehicle file are in the same units.

use serde::Deserialize;

use crate::element::{Element, ELEMENT_COUNT};
use crate::powertrain::Powertrain;

/// Number of speed degrees of freedom of the transmission block.
pub const DOF: usize = 4;
/// Index of the engine/impeller speed.
pub const ENGINE: usize = 0;
/// Index of the turbine / transmission input speed.
pub const TURBINE: usize = 1;
/// Index of the transmission output shaft speed.
pub const OUTPUT: usize = 2;
/// Index of the internal speed `u = w_q - w_in`.
pub const INTERNAL: usize = 3;

/// Gearbox parameters (vehicle file `[gearbox]`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GearboxParams {
    /// Forward ratios 1st..6th (turbine / output).
    pub ratios: [f64; 6],
    /// Reverse ratio magnitude (the output turns backwards).
    pub reverse_ratio: f64,
    /// Final drive ratio (output shaft / wheel).
    pub final_drive: f64,
    /// Output shaft, transfer gear and differential inertia at the output shaft.
    pub output_inertia_kgm2: f64,
    /// Inertia of the member UD drives.
    pub internal_inertia_kgm2: f64,
    /// Inertia of the member the 2-6 brake holds.
    pub b26_drum_inertia_kgm2: f64,
    /// Inertia of the member LR holds.
    pub lr_drum_inertia_kgm2: f64,
    /// Viscous drag of an open wet element, N m per rad/s of slip (spin loss).
    pub spin_loss_nms_per_rad: f64,
    /// The park pawl can only engage below this vehicle speed (it ratchets above).
    pub park_engage_below_kph: f64,
    /// Mesh and bearing efficiency of the gear train, 0.5..=1 (optional, default 1: no
    /// loss): the output loses `1 - mesh_efficiency` of the torque it transmits, against its
    /// rotation, whichever way the power flows.
    #[serde(default = "no_mesh_loss")]
    pub mesh_efficiency: f64,
}

fn no_mesh_loss() -> f64 {
    1.0
}

/// The slip row of every element over `[engine, turbine, output, internal]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Kinematics {
    rows: [[f64; DOF]; ELEMENT_COUNT],
}

/// The ratios a 6-speed's chart can make: positive, the forward ones falling from 1st to
/// 6th.
pub fn check_ratios(ratios: &[f64; 6], reverse_ratio: f64) -> Result<(), String> {
    if ratios.iter().any(|r| !(r.is_finite() && *r > 0.0))
        || !(reverse_ratio.is_finite() && reverse_ratio > 0.0)
    {
        return Err("gear ratios must be positive".into());
    }
    if ratios.windows(2).any(|w| w[1] >= w[0]) {
        return Err("forward ratios must decrease from 1st to 6th".into());
    }
    Ok(())
}

impl Kinematics {
    /// The slip rows of a powertrain with the 6-speed's elements (by their names) over the
    /// coordinates engine, turbine, output and one internal speed.
    pub fn from_powertrain(pt: &Powertrain) -> Result<Self, String> {
        let coordinates = pt.coordinates();
        if coordinates.len() != DOF || coordinates[..3] != ["engine", "turbine", "output"] {
            return Err(format!(
                "the 6-speed's plant takes the speeds engine, turbine, output and one internal \
                 speed; this powertrain has {}",
                coordinates.join(", ")
            ));
        }
        let mut rows = [[0.0; DOF]; ELEMENT_COUNT];
        for e in Element::ALL {
            let row = pt.slip_row(e.name()).map_err(|m| m.to_string())?;
            rows[e.index()].copy_from_slice(row);
        }
        Ok(Kinematics { rows })
    }

    /// The slip row of an element.
    #[inline]
    pub fn row(&self, e: Element) -> &[f64; DOF] {
        &self.rows[e.index()]
    }

    /// Slip speed of an element for the speed vector `x`.
    #[inline]
    pub fn slip(&self, e: Element, x: &[f64; DOF]) -> f64 {
        let r = &self.rows[e.index()];
        r[0] * x[0] + r[1] * x[1] + r[2] * x[2] + r[3] * x[3]
    }
}

/// The apply chart: which two shift elements make a gear (1..=6, -1 reverse). Used only to
/// set initial conditions and by tests; the plant's dynamics never consult it.
pub fn chart(gear: i8) -> Option<[Element; 2]> {
    Some(match gear {
        1 => [Element::Ud, Element::Lr],
        2 => [Element::Ud, Element::B26],
        3 => [Element::Ud, Element::C35r],
        4 => [Element::Ud, Element::Od],
        5 => [Element::Od, Element::C35r],
        6 => [Element::Od, Element::B26],
        -1 => [Element::C35r, Element::Lr],
        _ => return None,
    })
}

/// Turbine speed and internal speed that lock the two elements of `gear` at `output_rad_s`.
pub fn gear_speeds(kin: &Kinematics, gear: i8, output_rad_s: f64) -> Option<(f64, f64)> {
    let [a, b] = chart(gear)?;
    let (ra, rb) = (kin.row(a), kin.row(b));
    // Solve ra[T] wt + ra[U] u = -ra[O] wo and the same for rb (2x2, Cramer).
    let det = ra[TURBINE] * rb[INTERNAL] - ra[INTERNAL] * rb[TURBINE];
    let ya = -ra[OUTPUT] * output_rad_s;
    let yb = -rb[OUTPUT] * output_rad_s;
    let wt = (ya * rb[INTERNAL] - ra[INTERNAL] * yb) / det;
    let u = (ra[TURBINE] * yb - ya * rb[TURBINE]) / det;
    Some((wt, u))
}

#[cfg(test)]
mod tests {
    use super::*;

    const A6: [f64; 6] = [4.212, 2.637, 1.800, 1.386, 1.000, 0.772];

    /// The A6's rows through its description.
    fn a6(ratios: &[f64; 6], reverse_ratio: f64) -> Kinematics {
        crate::a6_powertrain::tests::kinematics(ratios, reverse_ratio)
    }

    #[test]
    fn coefficients_match_the_worked_check() {
        let k = a6(&A6, 3.385);
        let c = |e: Element| k.row(e)[INTERNAL];
        assert!((c(Element::C35r) / c(Element::Od) - 2.0725).abs() < 1e-4);
        assert!((c(Element::B26) / c(Element::Od) - 3.0375).abs() < 1e-4);
        assert!((c(Element::Lr) / c(Element::C35r) - 1.4652).abs() < 1e-4);
    }

    #[test]
    fn every_gear_locks_its_pair_and_only_its_pair() {
        let k = a6(&A6, 3.385);
        for gear in [1i8, 2, 3, 4, 5, 6, -1] {
            let (wt, u) = gear_speeds(&k, gear, 100.0).unwrap();
            let ratio = if gear > 0 {
                A6[gear as usize - 1]
            } else {
                -3.385
            };
            assert!((wt / 100.0 - ratio).abs() < 1e-12, "gear {gear}");
            let x = [wt, wt, 100.0, u];
            let applied = chart(gear).unwrap();
            for e in [
                Element::Ud,
                Element::Od,
                Element::B26,
                Element::C35r,
                Element::Lr,
            ] {
                let s = k.slip(e, &x);
                if applied.contains(&e) {
                    assert!(s.abs() < 1e-9, "gear {gear} {e:?} slips {s}");
                } else {
                    assert!(s.abs() > 1.0, "gear {gear} {e:?} locked by accident");
                }
            }
        }
        // LR slips backwards in 2nd: the direction in which F1 overruns.
        let (wt, u) = gear_speeds(&k, 2, 100.0).unwrap();
        assert!(k.slip(Element::F1, &[wt, wt, 100.0, u]) < 0.0);
    }
}
