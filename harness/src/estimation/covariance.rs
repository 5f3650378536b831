//! What a least-squares fit's Jacobian and residuals say about the estimate: the covariance
//! of the parameters (inflated for residuals correlated in time), their standard errors, and
//! the collinearity index of the columns.

use nalgebra::DMatrix;

use super::parameters::ParamSpec;

/// Lag-1 autocorrelation of the residuals.
fn lag1_autocorrelation(r: &[f64]) -> f64 {
    let n = r.len();
    if n < 3 {
        return 0.0;
    }
    let mean = r.iter().sum::<f64>() / n as f64;
    let var: f64 = r.iter().map(|v| (v - mean).powi(2)).sum();
    if var == 0.0 {
        return 0.0;
    }
    let cov: f64 = r.windows(2).map(|w| (w[0] - mean) * (w[1] - mean)).sum();
    cov / var
}

/// Covariance of the normalised parameters, s^2 (J^T J)^-1, inflated by N / N_eff for
/// residuals that are correlated in time (N_eff = N (1 - rho1) / (1 + rho1)); `None` if
/// singular. A parameter the data does not feel at all (a zero Jacobian column, e.g. a road
/// section's end beyond the recording) gets an infinite variance and no correlation, and the
/// others their covariance without it.
pub fn covariance(j: &DMatrix<f64>, residuals: &[f64]) -> Option<DMatrix<f64>> {
    let (n, k) = (j.nrows(), j.ncols());
    if n <= k {
        return None;
    }
    let norms: Vec<f64> = j.column_iter().map(|c| c.norm()).collect();
    let largest = norms.iter().copied().fold(0.0, f64::max);
    let felt: Vec<usize> = (0..k).filter(|&i| norms[i] > 1e-12 * largest).collect();
    let s2 = residuals.iter().map(|r| r * r).sum::<f64>() / (n - felt.len()) as f64;
    let rho = lag1_autocorrelation(residuals).clamp(0.0, 0.999);
    let inflation = (1.0 + rho) / (1.0 - rho);
    let sub = j.select_columns(&felt);
    let inv = (sub.transpose() * &sub).try_inverse()?;
    let mut cov = DMatrix::zeros(k, k);
    for i in 0..k {
        cov[(i, i)] = f64::INFINITY;
    }
    for (a, &ia) in felt.iter().enumerate() {
        for (b, &ib) in felt.iter().enumerate() {
            cov[(ia, ib)] = inv[(a, b)] * s2 * inflation;
        }
    }
    Some(cov)
}

/// Standard error of each parameter in its own unit from the normalised covariance
/// (infinite when the covariance is singular).
pub fn std_errors(cov: Option<&DMatrix<f64>>, params: &[ParamSpec]) -> Vec<f64> {
    params
        .iter()
        .enumerate()
        .map(|(i, p)| cov.map_or(f64::INFINITY, |c| c[(i, i)].max(0.0).sqrt() * p.scale()))
        .collect()
}

/// 1 / sqrt(lambda_min) of S^T S with S the Jacobian's columns scaled to unit length.
/// Columns the data does not feel at all (zero sensitivity) are left out: their parameters
/// show as unidentified by their infinite intervals instead.
pub fn collinearity_index(j: &DMatrix<f64>) -> f64 {
    let felt: Vec<usize> = (0..j.ncols())
        .filter(|&i| j.column(i).norm() > 0.0)
        .collect();
    let mut s = j.select_columns(&felt);
    for mut c in s.column_iter_mut() {
        let n = c.norm();
        if n > 0.0 {
            c /= n;
        }
    }
    let eig = (s.transpose() * &s).symmetric_eigenvalues();
    let min = eig.iter().copied().fold(f64::INFINITY, f64::min);
    if min > 0.0 {
        1.0 / min.sqrt()
    } else {
        f64::INFINITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_unfelt_parameter_gets_an_infinite_variance_and_the_others_theirs() {
        // Residuals 0.1, -0.1, ... ; column 0 felt, column 1 zero.
        let n = 40;
        let j = DMatrix::from_fn(n, 2, |r, c| if c == 0 { 1.0 + r as f64 } else { 0.0 });
        let res: Vec<f64> = (0..n)
            .map(|r| if r % 2 == 0 { 0.1 } else { -0.1 })
            .collect();
        let cov = covariance(&j, &res).unwrap();
        assert!(cov[(0, 0)].is_finite() && cov[(0, 0)] > 0.0);
        assert_eq!(cov[(1, 1)], f64::INFINITY);
        assert_eq!(cov[(0, 1)], 0.0);
        assert!(collinearity_index(&j).is_finite());
        // Two identical columns: singular, no covariance.
        let twin = DMatrix::from_fn(n, 2, |r, _| 1.0 + r as f64);
        assert!(covariance(&twin, &res).is_none());
        assert_eq!(collinearity_index(&twin), f64::INFINITY);
    }
}
