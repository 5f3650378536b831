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

/// The factor of the last inside set's matrix, kept across solves of problems with the same
/// `W` (a plant's between two changes of its set of torque-carrying elements): a solve whose
/// inside set is the one factored last substitutes into it instead of factoring again. The
/// factor is the same arithmetic either way, so a kept one gives the same bits.
#[derive(Debug, Clone, Default)]
pub struct FactorCache {
    /// The states the factor is of, `None` when there is none (or `W` changed).
    key: Option<[BoxState; MAX_N]>,
    a: [[f64; MAX_N]; MAX_N],
}

impl FactorCache {
    /// Forgets the factor: `W` has changed.
    pub fn clear(&mut self) {
        self.key = None;
    }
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
        self.solve_with(state, lambda, &mut FactorCache::default())
    }

    /// [`BoxLcp::solve`] with a factor kept from the last solve of the same `W` (the caller
    /// clears `cache` when `W` changes).
    pub fn solve_with(
        &self,
        state: &mut [BoxState; MAX_N],
        lambda: &mut [f64; MAX_N],
        cache: &mut FactorCache,
    ) -> Solved {
        let n = self.n;
        let max_diag = (0..n).map(|i| self.w[i][i]).fold(0.0_f64, f64::max);
        let eps = 1e-12 * max_diag.max(1e-300);
        let tol = 1e-12 * (1.0 + (0..n).map(|i| self.q[i].abs()).fold(0.0, f64::max));
        for _ in 0..(6 * n + 12) {
            self.solve_inside(state, lambda, eps, cache);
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
    fn solve_inside(
        &self,
        state: &[BoxState; MAX_N],
        lambda: &mut [f64; MAX_N],
        eps: f64,
        cache: &mut FactorCache,
    ) {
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
        }
        let mut key = [BoxState::AtLo; MAX_N];
        key[..n].copy_from_slice(&state[..n]);
        if cache.key != Some(key) {
            let a = &mut cache.a;
            for r in 0..m {
                for c in 0..m {
                    a[r][c] = self.w[idx[r]][idx[c]];
                }
                a[r][r] += eps;
            }
            cholesky_factor(m, a);
            cache.key = Some(key);
        }
        cholesky_substitute(m, &cache.a, &mut b);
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

/// Factors symmetric positive definite `a` (m x m) in place: its lower triangle becomes `L`
/// with `a = L L^T`.
fn cholesky_factor(m: usize, a: &mut [[f64; MAX_N]; MAX_N]) {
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
}

/// Solves `L L^T x = b` with the factor of [`cholesky_factor`], result in `b`.
fn cholesky_substitute(m: usize, a: &[[f64; MAX_N]; MAX_N], b: &mut [f64; MAX_N]) {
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

    #[test]
    fn a_kept_factor_gives_the_same_bits_and_a_cleared_one_follows_a_new_w() {
        // A sequence of right-hand sides on one W, as a plant's steps between two changes of
        // its set of elements: solved with a kept factor and without, bit for bit the same.
        let mut p = problem(
            &[&[2.0, 0.3, 0.1], &[0.3, 1.5, 0.2], &[0.1, 0.2, 1.0]],
            &[-1.0, 0.5, 0.2],
            &[-0.8, -2.0, -0.3],
            &[0.8, 2.0, 0.3],
        );
        let mut cache = FactorCache::default();
        let (mut s1, mut l1) = ([BoxState::Inside; MAX_N], [0.0; MAX_N]);
        let (mut s2, mut l2) = ([BoxState::Inside; MAX_N], [0.0; MAX_N]);
        for k in 0..40 {
            let t = k as f64 * 0.1;
            p.q[..3].copy_from_slice(&[-1.0 + t.sin(), 0.5 * t.cos(), 0.2 - 0.05 * t]);
            p.solve(&mut s1, &mut l1);
            p.solve_with(&mut s2, &mut l2, &mut cache);
            assert_eq!(s1, s2);
            assert_eq!(l1.map(f64::to_bits), l2.map(f64::to_bits), "step {k}");
            assert_complementary(&p, &l2);
        }
        // A new W: with the factor cleared, the kept-factor solve is right again.
        p.w[0][0] = 5.0;
        cache.clear();
        p.solve(&mut s1, &mut l1);
        p.solve_with(&mut s2, &mut l2, &mut cache);
        assert_eq!(l1.map(f64::to_bits), l2.map(f64::to_bits));
    }
}
