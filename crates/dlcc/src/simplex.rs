//! A small dense simplex method for linear programmes whose origin is
//! feasible: maximise `c^T x` subject to `A x <= b`, `x >= 0`, with `b >= 0`.
//!
//! The tableau `[A I b; -c^T 0 0]` starts from the slack basis (the origin)
//! and pivots by Bland's rule (the entering column the first with a negative
//! reduced cost, the leaving row the first of least ratio by basis index),
//! which cannot cycle on degenerate vertices: the method ends at an optimal
//! vertex or at a column along which the objective grows without bound. The
//! workspace is made once ([`Simplex::new`]); solving allocates nothing.

use nalgebra::DMatrix;

/// The result of [`Simplex::maximize`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LpOutcome {
    /// The optimum `c^T x` (the point in [`Simplex::x`]).
    Optimal(f64),
    /// The objective grows without bound on the feasible set.
    Unbounded,
}

/// Workspace of a programme with `rows` constraints over `vars` variables.
#[derive(Debug, Clone)]
pub struct Simplex {
    rows: usize,
    vars: usize,
    /// The tableau, `rows + 1` x `vars + rows + 1`: the constraints with
    /// their slacks and right-hand side, then the reduced costs.
    t: DMatrix<f64>,
    /// The basic variable of each row.
    basis: Vec<usize>,
    /// The solution.
    x: Vec<f64>,
}

/// Pivots beyond this many are a numerical breakdown (Bland's rule visits
/// each vertex at most once; a programme of this crate has a few dozen).
const MAX_PIVOTS: usize = 10_000;

impl Simplex {
    /// A workspace for `rows` constraints over `vars` variables.
    pub fn new(rows: usize, vars: usize) -> Simplex {
        Simplex {
            rows,
            vars,
            t: DMatrix::zeros(rows + 1, vars + rows + 1),
            basis: vec![0; rows],
            x: vec![0.0; vars],
        }
    }

    /// Maximises `c^T x` subject to `A x <= b`, `x >= 0`: `a(i, j)` the
    /// coefficient of variable `j` in constraint `i`, `b(i) >= 0`, `c(j)`.
    /// A negative `b(i)` (the origin infeasible) is taken as zero.
    pub fn maximize(
        &mut self,
        a: impl Fn(usize, usize) -> f64,
        b: impl Fn(usize) -> f64,
        c: impl Fn(usize) -> f64,
    ) -> LpOutcome {
        let (m, n) = (self.rows, self.vars);
        let rhs = n + m;
        self.t.fill(0.0);
        let mut scale = 0.0_f64;
        for i in 0..m {
            for j in 0..n {
                self.t[(i, j)] = a(i, j);
                scale = scale.max(self.t[(i, j)].abs());
            }
            self.t[(i, n + i)] = 1.0;
            self.t[(i, rhs)] = b(i).max(0.0);
            self.basis[i] = n + i;
        }
        for j in 0..n {
            self.t[(m, j)] = -c(j);
        }
        let eps = 1e-12 * scale.max(1.0);
        for _ in 0..MAX_PIVOTS {
            let Some(col) = (0..rhs).find(|&j| self.t[(m, j)] < -eps) else {
                break;
            };
            let mut pivot: Option<(usize, f64)> = None;
            for i in 0..m {
                let p = self.t[(i, col)];
                if p > eps {
                    let ratio = self.t[(i, rhs)] / p;
                    let better = match pivot {
                        None => true,
                        Some((k, best)) => {
                            ratio < best || (ratio == best && self.basis[i] < self.basis[k])
                        }
                    };
                    if better {
                        pivot = Some((i, ratio));
                    }
                }
            }
            let Some((row, _)) = pivot else {
                return LpOutcome::Unbounded;
            };
            self.pivot(row, col);
        }
        self.x.fill(0.0);
        for i in 0..m {
            if self.basis[i] < n {
                self.x[self.basis[i]] = self.t[(i, rhs)];
            }
        }
        LpOutcome::Optimal(self.t[(m, rhs)])
    }

    /// The point of the last [`Simplex::maximize`].
    pub fn x(&self) -> &[f64] {
        &self.x
    }

    /// Makes column `col` basic in row `row`.
    fn pivot(&mut self, row: usize, col: usize) {
        let width = self.t.ncols();
        let p = self.t[(row, col)];
        for j in 0..width {
            self.t[(row, j)] /= p;
        }
        for i in 0..=self.rows {
            if i == row {
                continue;
            }
            let f = self.t[(i, col)];
            if f == 0.0 {
                continue;
            }
            for j in 0..width {
                self.t[(i, j)] -= f * self.t[(row, j)];
            }
        }
        self.basis[row] = col;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every vertex of `A x <= b, x >= 0` in two variables: the best `c^T x`.
    fn by_vertices(a: &[[f64; 2]], b: &[f64], c: [f64; 2]) -> f64 {
        let mut lines: Vec<([f64; 2], f64)> = a.iter().copied().zip(b.iter().copied()).collect();
        lines.push(([-1.0, 0.0], 0.0));
        lines.push(([0.0, -1.0], 0.0));
        let mut best = f64::NEG_INFINITY;
        for i in 0..lines.len() {
            for k in i + 1..lines.len() {
                let ((p, d1), (q, d2)) = (lines[i], lines[k]);
                let det = p[0] * q[1] - p[1] * q[0];
                if det.abs() < 1e-12 {
                    continue;
                }
                let x = [(d1 * q[1] - d2 * p[1]) / det, (p[0] * d2 - q[0] * d1) / det];
                if lines
                    .iter()
                    .all(|(r, d)| r[0] * x[0] + r[1] * x[1] <= d + 1e-9)
                {
                    best = best.max(c[0] * x[0] + c[1] * x[1]);
                }
            }
        }
        best
    }

    #[test]
    fn a_textbook_programme_has_its_known_optimum() {
        // max 3 x + 5 y, x <= 4, 2 y <= 12, 3 x + 2 y <= 18: (2, 6), 36.
        let a = [[1.0, 0.0], [0.0, 2.0], [3.0, 2.0]];
        let b = [4.0, 12.0, 18.0];
        let mut lp = Simplex::new(3, 2);
        let out = lp.maximize(|i, j| a[i][j], |i| b[i], |j| [3.0, 5.0][j]);
        assert_eq!(out, LpOutcome::Optimal(36.0));
        assert!((lp.x()[0] - 2.0).abs() < 1e-12 && (lp.x()[1] - 6.0).abs() < 1e-12);
    }

    #[test]
    fn random_programmes_agree_with_their_vertices() {
        // A fixed linear congruential sequence: reproducible, no dependency.
        let mut seed = 12345_u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let mut lp = Simplex::new(6, 2);
        for _ in 0..500 {
            let a: Vec<[f64; 2]> = (0..6).map(|_| [next(), next()]).collect();
            let b: Vec<f64> = (0..6).map(|_| next().abs()).collect();
            let c = [next(), next()];
            let expected = by_vertices(&a, &b, c);
            match lp.maximize(|i, j| a[i][j], |i| b[i], |j| c[j]) {
                LpOutcome::Optimal(v) => {
                    assert!(
                        (v - expected).abs() <= 1e-9 * (1.0 + v.abs()),
                        "{v} {expected}"
                    );
                    let x = lp.x();
                    for (r, d) in a.iter().zip(&b) {
                        assert!(r[0] * x[0] + r[1] * x[1] <= d + 1e-9);
                    }
                    assert!(x.iter().all(|v| *v >= -1e-12));
                }
                // Unbounded: the optimum over a box grows with the box.
                LpOutcome::Unbounded => {
                    let boxed = |side: f64| {
                        by_vertices(
                            &[a.clone(), vec![[1.0, 0.0], [0.0, 1.0]]].concat(),
                            &[b.clone(), vec![side, side]].concat(),
                            c,
                        )
                    };
                    let (small, large) = (boxed(1e4), boxed(1e6));
                    assert!(large > 50.0 * small.max(1e-3), "{small} {large}");
                }
            }
        }
    }

    #[test]
    fn a_degenerate_programme_ends() {
        // Three constraints through the optimum (1, 1) and `x - y <= 0`
        // through the origin, where the method starts: degenerate vertices
        // at both ends, and Bland's rule does not cycle.
        let a = [[1.0, 1.0], [1.0, 0.0], [0.0, 1.0], [1.0, -1.0]];
        let b = [2.0, 1.0, 1.0, 0.0];
        let mut lp = Simplex::new(4, 2);
        assert_eq!(
            lp.maximize(|i, j| a[i][j], |i| b[i], |j| [1.0, 1.0][j]),
            LpOutcome::Optimal(2.0)
        );
    }
}
