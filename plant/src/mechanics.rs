//! Constant matrices of the transmission block for one step size: the inverse inertia `M^-1`
//! over `[engine, turbine, output, internal]` (of the powertrain's mass matrix), the
//! constraint-space inverse inertia `W = h A M^-1 A^T` of all elements and the velocity
//! response `B = h M^-1 A^T`. Built once with nalgebra; a second set with the engine speed
//! prescribed (speed-source mode, infinite engine inertia).

use nalgebra::{Matrix4, Vector4};

use crate::element::{Element, ELEMENT_COUNT};
use crate::gear_train::{Kinematics, DOF, ENGINE};

/// Precomputed matrices for one mode.
#[derive(Debug, Clone)]
pub struct Mechanics {
    pub minv: [[f64; DOF]; DOF],
    pub w: [[f64; ELEMENT_COUNT]; ELEMENT_COUNT],
    /// `b[k][i]`: change of speed `k` per N m of element `i`'s constraint torque.
    pub b: [[f64; ELEMENT_COUNT]; DOF],
}

impl Mechanics {
    /// Builds the matrices from the slip rows and the mass matrix `m` over the same four
    /// speeds; `prescribed_engine` zeroes the engine's inverse inertia.
    pub fn new(kin: &Kinematics, m: &Matrix4<f64>, dt_s: f64, prescribed_engine: bool) -> Self {
        let mut minv = m
            .try_inverse()
            .expect("mass matrix is positive definite for positive inertias");
        if prescribed_engine {
            for k in 0..DOF {
                minv[(ENGINE, k)] = 0.0;
                minv[(k, ENGINE)] = 0.0;
            }
        }
        let mut out = Mechanics {
            minv: [[0.0; DOF]; DOF],
            w: [[0.0; ELEMENT_COUNT]; ELEMENT_COUNT],
            b: [[0.0; ELEMENT_COUNT]; DOF],
        };
        for r in 0..DOF {
            for c in 0..DOF {
                out.minv[r][c] = minv[(r, c)];
            }
        }
        let rows: Vec<Vector4<f64>> = Element::ALL
            .iter()
            .map(|&e| Vector4::from_row_slice(kin.row(e)))
            .collect();
        for (i, ai) in rows.iter().enumerate() {
            let bi = minv * ai * dt_s;
            for k in 0..DOF {
                out.b[k][i] = bi[k];
            }
            for (jx, aj) in rows.iter().enumerate() {
                out.w[jx][i] = aj.dot(&bi);
            }
        }
        out
    }
}
