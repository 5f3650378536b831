//! A small box-constrained linear complementarity solver: the stick/slip decision of every
//! friction element at once.
//!
//! Find `lambda` with `lo <= lambda <= hi` and `w = q + W lambda` such that for every `i`:
//! `lambda_i` strictly inside its box means `w_i = 0` (the element sticks), `lambda_i = lo_i`
//! means `w_i >= 0` and `lambda_i = hi_i` means `w_i <= 0` (it slips against its capacity).
//! `W` is symmetric positive semi-definite (the constraint-space inverse inertia); redundant
//! constraints (three or more elements locking a 3-DOF gear train) make it singular, which a
//! tiny diagonal regularization absorbs. The method is a principal pivoting / active-set
//! search warm-started from the previous step's states, with projected Gauss-Seidel as a
//! fallback should it cycle.

// Dense index arithmetic over small matrices reads clearer with explicit indices.
#![allow(clippy::needless_range_loop)]

/// Largest problem size.
pub const MAX_N: usize = 8;

/// Where a variable sits relative to its box.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BoxState {
    /// Strictly inside: the constraint holds (`w = 0`).
    #[default]
    Inside,
    /// At the lower bound.
    AtLo,
    /// At the upper bound.
    AtHi,
}

/// One problem instance of size `n <= MAX_N`.
#[derive(Debug, Clone)]
pub struct BoxLcp {
    pub n: usize,
    pub w: [[f64; MAX_N]; MAX_N],
    pub q: [f64; MAX_N],
    pub lo: [f64; MAX_N],
    pub hi: [f64; MAX_N],
}

/// Outcome of [`BoxLcp::solve`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Solved {
    /// The active-set search found an exact solution.
    Exact,
    /// The fallback iteration was used (solution approximate).
    Approximate,
}

impl BoxLcp {
    /// `w_i = q_i + sum_j W_ij lambda_j`.
    #[inline]
    fn residual(&self, lambda: &[f64; MAX_N], i: usize) -> f64 {
        let mut s = self.q[i];
        for (j, l) in lambda.iter().enumerate().take(self.n) {
            s += self.w[i][j] * l;
        }
        s
    }

    /// Solves in place; `state` and `lambda` carry the warm start in and the solution out.
    pub fn solve(&self, state: &mut [BoxState; MAX_N], lambda: &mut [f64; MAX_N]) -> Solved {
        let n = self.n;
        let max_diag = (0..n).map(|i| self.w[i][i]).fold(0.0_f64, f64::max);
        let eps = 1e-12 * max_diag.max(1e-300);
        let tol = 1e-12 * (1.0 + (0..n).map(|i| self.q[i].abs()).fold(0.0, f64::max));
        for _ in 0..(6 * n + 12) {
            self.solve_inside(state, lambda, eps);
            // Find the worst violation, measured in `w` units.
            let mut worst = (tol, usize::MAX, BoxState::Inside);
            for i in 0..n {
                let (viol, to) = match state[i] {
                    BoxState::Inside => {
                        if lambda[i] < self.lo[i] {
                            ((self.lo[i] - lambda[i]) * self.w[i][i], BoxState::AtLo)
                        } else if lambda[i] > self.hi[i] {
                            ((lambda[i] - self.hi[i]) * self.w[i][i], BoxState::AtHi)
                        } else {
                            continue;
                        }
                    }
                    BoxState::AtLo => (-self.residual(lambda, i), BoxState::Inside),
                    BoxState::AtHi => (self.residual(lambda, i), BoxState::Inside),
                };
                if viol > worst.0 {
                    worst = (viol, i, to);
                }
            }
            if worst.1 == usize::MAX {
                return Solved::Exact;
            }
            state[worst.1] = worst.2;
        }
        self.gauss_seidel(state, lambda);
        Solved::Approximate
    }

    /// Fixes bounded variables at their bounds and solves the inside ones for `w = 0`.
    fn solve_inside(&self, state: &[BoxState; MAX_N], lambda: &mut [f64; MAX_N], eps: f64) {
        let n = self.n;
        let mut idx = [0usize; MAX_N];
        let mut m = 0;
        for i in 0..n {
            match state[i] {
                BoxState::AtLo => lambda[i] = self.lo[i],
                BoxState::AtHi => lambda[i] = self.hi[i],
                BoxState::Inside => {
                    idx[m] = i;
                    m += 1;
                }
            }
        }
        if m == 0 {
            return;
        }
        let mut a = [[0.0; MAX_N]; MAX_N];
        let mut b = [0.0; MAX_N];
        for r in 0..m {
            let i = idx[r];
            let mut rhs = -self.q[i];
            for j in 0..n {
                if state[j] != BoxState::Inside {
                    rhs -= self.w[i][j] * lambda[j];
                }
            }
            b[r] = rhs;
            for c in 0..m {
                a[r][c] = self.w[i][idx[c]];
            }
            a[r][r] += eps;
        }
        cholesky_solve(m, &mut a, &mut b);
        for r in 0..m {
            lambda[idx[r]] = b[r];
        }
    }

    /// Projected Gauss-Seidel from the current iterate.
    fn gauss_seidel(&self, state: &mut [BoxState; MAX_N], lambda: &mut [f64; MAX_N]) {
        let n = self.n;
        for i in 0..n {
            lambda[i] = lambda[i].clamp(self.lo[i], self.hi[i]);
        }
        for _ in 0..2000 {
            for i in 0..n {
                let d = self.w[i][i];
                if d <= 0.0 {
                    continue;
                }
                let r = self.residual(lambda, i);
                lambda[i] = (lambda[i] - r / d).clamp(self.lo[i], self.hi[i]);
            }
        }
        for i in 0..n {
            state[i] = if lambda[i] <= self.lo[i] {
                BoxState::AtLo
            } else if lambda[i] >= self.hi[i] {
                BoxState::AtHi
            } else {
                BoxState::Inside
            };
        }
    }
}

/// Solves `a x = b` for symmetric positive definite `a` (m x m), result in `b`.
fn cholesky_solve(m: usize, a: &mut [[f64; MAX_N]; MAX_N], b: &mut [f64; MAX_N]) {
    for j in 0..m {
        let mut d = a[j][j];
        for k in 0..j {
            d -= a[j][k] * a[j][k];
        }
        let d = d.max(1e-300).sqrt();
        a[j][j] = d;
        for i in (j + 1)..m {
            let mut s = a[i][j];
            for k in 0..j {
                s -= a[i][k] * a[j][k];
            }
            a[i][j] = s / d;
        }
    }
    for i in 0..m {
        let mut s = b[i];
        for k in 0..i {
            s -= a[i][k] * b[k];
        }
        b[i] = s / a[i][i];
    }
    for i in (0..m).rev() {
        let mut s = b[i];
        for k in (i + 1)..m {
            s -= a[k][i] * b[k];
        }
        b[i] = s / a[i][i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn problem(w: &[&[f64]], q: &[f64], lo: &[f64], hi: &[f64]) -> BoxLcp {
        let n = q.len();
        let mut p = BoxLcp {
            n,
            w: [[0.0; MAX_N]; MAX_N],
            q: [0.0; MAX_N],
            lo: [0.0; MAX_N],
            hi: [0.0; MAX_N],
        };
        for i in 0..n {
            p.q[i] = q[i];
            p.lo[i] = lo[i];
            p.hi[i] = hi[i];
            for j in 0..n {
                p.w[i][j] = w[i][j];
            }
        }
        p
    }

    fn assert_complementary(p: &BoxLcp, lambda: &[f64; MAX_N]) {
        for i in 0..p.n {
            let w = p.residual(lambda, i);
            assert!(lambda[i] >= p.lo[i] - 1e-9 && lambda[i] <= p.hi[i] + 1e-9);
            if lambda[i] > p.lo[i] + 1e-9 && lambda[i] < p.hi[i] - 1e-9 {
                assert!(w.abs() < 1e-8, "inside but w = {w}");
            } else if lambda[i] <= p.lo[i] + 1e-9 {
                assert!(w >= -1e-8);
            } else {
                assert!(w <= 1e-8);
            }
        }
    }

    #[test]
    fn sticks_when_capacity_suffices_and_slips_when_not() {
        let p = problem(&[&[2.0]], &[-1.0], &[-10.0], &[10.0]);
        let (mut s, mut l) = ([BoxState::Inside; MAX_N], [0.0; MAX_N]);
        assert_eq!(p.solve(&mut s, &mut l), Solved::Exact);
        assert!((l[0] - 0.5).abs() < 1e-9);
        let p = problem(&[&[2.0]], &[-1.0], &[-0.2], &[0.2]);
        p.solve(&mut s, &mut l);
        assert_eq!((s[0], l[0]), (BoxState::AtHi, 0.2));
        assert_complementary(&p, &l);
    }

    #[test]
    fn redundant_constraints_are_solved() {
        // Two identical rows (LR and F1 in parallel) plus a coupled third.
        let p = problem(
            &[&[1.0, 1.0, 0.5], &[1.0, 1.0, 0.5], &[0.5, 0.5, 2.0]],
            &[-3.0, -3.0, 1.0],
            &[-1.0, -1e15, -5.0],
            &[1.0, 0.0, 5.0],
        );
        let (mut s, mut l) = ([BoxState::Inside; MAX_N], [0.0; MAX_N]);
        p.solve(&mut s, &mut l);
        assert_complementary(&p, &l);
    }
}
