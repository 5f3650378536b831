//! What a set of engaged elements leaves free: the speeds the powertrain can still take (the
//! null space of the engaged elements' slip rows) and, from it, whether two bodies turn at a
//! fixed ratio (a gear) and which.

use nalgebra::{DMatrix, DVector, SymmetricEigen};

use super::kinematics::{Powertrain, PowertrainError};

/// The powertrain with some elements engaged.
#[derive(Debug, Clone)]
pub struct Locked<'a> {
    powertrain: &'a Powertrain,
    /// Columns: a basis of the speeds the engaged elements allow.
    basis: DMatrix<f64>,
}

impl Powertrain {
    /// The powertrain with `engaged` locked (none slipping); two elements of one sleeve are
    /// an error.
    pub fn locked(&self, engaged: &[&str]) -> Result<Locked<'_>, PowertrainError> {
        let n = self.dof();
        let mut rows = Vec::new();
        for (k, name) in engaged.iter().enumerate() {
            let i = self.element_index(name)?;
            if let Some(sleeve) = &self.elements()[i].sleeve {
                for other in &engaged[..k] {
                    let j = self.element_index(other)?;
                    if j != i && self.elements()[j].sleeve.as_ref() == Some(sleeve) {
                        return Err(PowertrainError::SleeveConflict {
                            sleeve: sleeve.clone(),
                            first: other.to_string(),
                            second: name.to_string(),
                        });
                    }
                }
            }
            rows.push(self.slip_row(name)?.to_vec());
        }
        // Null space of the rows: eigenvectors of A^T A with (numerically) zero eigenvalue.
        let mut ata = DMatrix::<f64>::zeros(n, n);
        for r in &rows {
            let v = DVector::from_row_slice(r);
            ata += &v * v.transpose();
        }
        let eig = SymmetricEigen::new(ata);
        let scale = eig.eigenvalues.iter().fold(1.0_f64, |m, &v| m.max(v.abs()));
        let free: Vec<usize> = (0..n)
            .filter(|&k| eig.eigenvalues[k].abs() <= 1e-12 * scale)
            .collect();
        let mut basis = DMatrix::zeros(n, free.len());
        for (c, &k) in free.iter().enumerate() {
            basis.set_column(c, &eig.eigenvectors.column(k));
        }
        Ok(Locked {
            powertrain: self,
            basis,
        })
    }
}

impl Locked<'_> {
    /// How many independent speeds are left (1: the whole powertrain turns as one).
    pub fn free_speeds(&self) -> usize {
        self.basis.ncols()
    }

    fn projected(&self, body: &str) -> Option<DVector<f64>> {
        let row = DVector::from_vec(self.powertrain.body_row(body)?);
        Some(self.basis.transpose() * row)
    }

    /// `w_from / w_to` where the engaged elements fix it (the two bodies in one locked train
    /// and `to` free to turn), `None` where `from` can turn independently of `to` or `to`
    /// is held still (or a name is not a body).
    pub fn ratio(&self, from: &str, to: &str) -> Option<f64> {
        let a = self.projected(from)?;
        let b = self.projected(to)?;
        let bb = b.dot(&b);
        if bb <= 1e-24 {
            return None;
        }
        let lambda = a.dot(&b) / bb;
        let residual = (&a - &b * lambda).norm_squared();
        (residual <= 1e-18 * (a.dot(&a) + bb)).then_some(lambda)
    }

    /// Whether the engaged elements hold `body` still.
    pub fn held(&self, body: &str) -> Option<bool> {
        Some(self.projected(body)?.norm_squared() <= 1e-24)
    }
}
