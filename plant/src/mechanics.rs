//! Constant matrices of the transmission block for one step size: the inverse inertia `M^-1`
//! over `[engine, turbine, output, internal]`, the constraint-space inverse inertia
//! `W = h A M^-1 A^T` of all elements and the velocity response `B = h M^-1 A^T`. Built once
//! with nalgebra; a second set with the engine speed prescribed (speed-source mode, infinite
//! engine inertia).

use nalgebra::{Matrix4, Vector4};

use crate::element::{Element, ELEMENT_COUNT};
use crate::gear_train::{Kinematics, DOF, ENGINE, OUTPUT, TURBINE};

/// Inertias of the transmission block.
#[derive(Debug, Clone, Copy)]
pub struct BlockInertias {
    pub engine_kgm2: f64,
    pub turbine_kgm2: f64,
    pub output_kgm2: f64,
    pub internal_kgm2: f64,
    pub b26_drum_kgm2: f64,
    pub lr_drum_kgm2: f64,
}

/// Precomputed matrices for one mode.
#[derive(Debug, Clone)]
pub struct Mechanics {
    pub minv: [[f64; DOF]; DOF],
    pub w: [[f64; ELEMENT_COUNT]; ELEMENT_COUNT],
    /// `b[k][i]`: change of speed `k` per N m of element `i`'s constraint torque.
    pub b: [[f64; ELEMENT_COUNT]; DOF],
}

/// The mass matrix: kinetic energy of engine, turbine, output, the UD-driven member
/// (speed `w_in + u`) and the two brake drums (speed = their slip).
pub fn mass_matrix(kin: &Kinematics, j: &BlockInertias) -> Matrix4<f64> {
    let mut m = Matrix4::zeros();
    m[(ENGINE, ENGINE)] = j.engine_kgm2;
    m[(TURBINE, TURBINE)] += j.turbine_kgm2;
    m[(OUTPUT, OUTPUT)] += j.output_kgm2;
    let q = Vector4::new(0.0, 1.0, 0.0, 1.0);
    m += q * q.transpose() * j.internal_kgm2;
    for (e, jd) in [
        (Element::B26, j.b26_drum_kgm2),
        (Element::Lr, j.lr_drum_kgm2),
    ] {
        let a = Vector4::from_row_slice(kin.row(e));
        m += a * a.transpose() * jd;
    }
    m
}

impl Mechanics {
    /// Builds the matrices; `prescribed_engine` zeroes the engine's inverse inertia.
    pub fn new(kin: &Kinematics, j: &BlockInertias, dt_s: f64, prescribed_engine: bool) -> Self {
        let m = mass_matrix(kin, j);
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
