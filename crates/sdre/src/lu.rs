//! LU factorisation with partial pivoting, in place, and what is built on
//! it: solves with many right-hand sides, the inverse with its reciprocal
//! condition number, and `ln |det|`. The factorisation returns its pivots'
//! range so callers can refuse numerically singular systems.

use crate::blas1::norm1_slice;
use crate::fixed_size::{self, SizedKernel};
use faer::prelude::IntoConst;

/// Order from which [`lu_factor`] works in panels of [`PANEL`] columns
/// (1.5 times faster at 48, 1.8 at 96, 3.2 at 192). Above the 2n x 2n
/// Hamiltonian of the 12-state problem (24, whose determinant gives the
/// SDA's shift), so that the control loop's sizes keep their rounding.
pub(crate) const BLOCKED_FROM: usize = 32;

/// Order from which [`lu_solve`] of a size without a fixed-size kernel runs
/// faer's blocked triangular solves on all right-hand sides at once.
pub(crate) const SOLVE_BLOCKED_FROM: usize = 8;

/// Columns of one panel of the blocked [`lu_factor`].
const PANEL: usize = 16;

/// LU factorisation with partial pivoting, in place (`L` unit lower, `U` upper).
/// Returns `(min |u_ii|, max |u_ii|)`; a zero minimum means exactly singular.
///
/// From [`BLOCKED_FROM`] states right-looking in panels (LAPACK's `dgetrf`
/// order): each panel of [`PANEL`] columns is factored column by column,
/// then the block row to its right is solved with the panel's unit lower
/// triangle and the trailing matrix updated by one product (faer's), so
/// that most of the work runs in a blocked kernel. The pivots are the same
/// row interchanges in the same format either way.
pub(crate) fn lu_factor(a: &mut [f64], piv: &mut [usize], n: usize) -> (f64, f64) {
    if n < BLOCKED_FROM {
        return lu_columns(a, piv, n, 0, n);
    }
    let (mut umin, mut umax) = (f64::INFINITY, 0.0f64);
    let mut k0 = 0;
    while k0 < n {
        let kb = PANEL.min(n - k0);
        let (lo, hi) = lu_columns(a, piv, n, k0, k0 + kb);
        umin = umin.min(lo);
        umax = umax.max(hi);
        let rest = n - k0 - kb;
        if rest > 0 {
            let m = faer::MatMut::from_column_major_slice_mut(&mut a[..n * n], n, n);
            let (l11, u12, l21, a22) = m.submatrix_mut(k0, k0, n - k0, n - k0).split_at_mut(kb, kb);
            let mut u12 = u12;
            faer::linalg::triangular_solve::solve_unit_lower_triangular_in_place(
                l11.into_const(),
                u12.as_mut(),
                faer::Par::Seq,
            );
            faer::linalg::matmul::matmul(
                a22,
                faer::Accum::Add,
                l21.into_const(),
                u12.into_const(),
                -1.0,
                faer::Par::Seq,
            );
        }
        k0 += kb;
    }
    (umin, umax)
}

/// Unblocked LU of columns `k0..k1` of the `n x n` slice `a` (columns
/// before `k0` already factored, their updates applied): pivots searched in
/// each column, whole rows interchanged, the rank-1 updates applied to
/// columns up to `k1`. Returns `(min |u_kk|, max |u_kk|)` over the columns.
fn lu_columns(a: &mut [f64], piv: &mut [usize], n: usize, k0: usize, k1: usize) -> (f64, f64) {
    let mut umin = f64::INFINITY;
    let mut umax = 0.0f64;
    for k in k0..k1 {
        // pivot search in column k
        let col = &a[k * n..(k + 1) * n];
        let mut p = k;
        let mut best = col[k].abs();
        for (i, v) in col.iter().enumerate().skip(k + 1) {
            if v.abs() > best {
                best = v.abs();
                p = i;
            }
        }
        piv[k] = p;
        if p != k {
            for j in 0..n {
                a.swap(j * n + k, j * n + p);
            }
        }
        let d = a[k * n + k];
        umin = umin.min(d.abs());
        umax = umax.max(d.abs());
        if d == 0.0 {
            continue;
        }
        let inv = 1.0 / d;
        for i in k + 1..n {
            a[k * n + i] *= inv;
        }
        for j in k + 1..k1 {
            let akj = a[j * n + k];
            if akj == 0.0 {
                continue;
            }
            let (left, right) = a.split_at_mut(j * n);
            let colk = &left[k * n..(k + 1) * n];
            let colj = &mut right[..n];
            for i in k + 1..n {
                colj[i] -= colk[i] * akj;
            }
        }
    }
    if n == 0 {
        umin = 1.0;
        umax = 1.0;
    }
    (umin, umax)
}

/// Solve `A X = B` in place in `b` (`n x nrhs`, column-major) with the output of [`lu_factor`].
pub(crate) fn lu_solve(lu: &[f64], piv: &[usize], b: &mut [f64], n: usize, nrhs: usize) {
    fixed_size::run(LuSolve {
        lu,
        piv,
        b,
        n,
        nrhs,
    })
}

/// The operands of one [`lu_solve`].
struct LuSolve<'a> {
    lu: &'a [f64],
    piv: &'a [usize],
    b: &'a mut [f64],
    n: usize,
    nrhs: usize,
}

impl SizedKernel for LuSolve<'_> {
    type Output = ();

    fn order(&self) -> Option<usize> {
        Some(self.n)
    }

    /// Each right-hand side is held in a stack array (registers) and the
    /// triangular sweeps have constant bounds.
    fn fixed<const N: usize, const NN: usize>(self) {
        let LuSolve {
            lu, piv, b, nrhs, ..
        } = self;
        let lu: &[f64; NN] = match lu[..NN].try_into() {
            Ok(l) => l,
            Err(_) => return,
        };
        let piv = &piv[..N];
        for xs in b.chunks_exact_mut(N).take(nrhs) {
            let mut x = [0.0f64; N];
            x.copy_from_slice(xs);
            for (k, &p) in piv.iter().enumerate() {
                if p != k {
                    x.swap(k, p);
                }
            }
            for k in 0..N {
                let xk = x[k];
                let col = &lu[k * N..k * N + N];
                for i in k + 1..N {
                    x[i] -= col[i] * xk;
                }
            }
            for k in (0..N).rev() {
                let xk = x[k] / lu[k * N + k];
                x[k] = xk;
                let col = &lu[k * N..k * N + N];
                for i in 0..k {
                    x[i] -= col[i] * xk;
                }
            }
            xs.copy_from_slice(&x);
        }
    }

    /// From [`SOLVE_BLOCKED_FROM`] states the row interchanges, then faer's
    /// blocked triangular solves on all right-hand sides at once; below, one
    /// right-hand side at a time.
    fn general(self) {
        let LuSolve {
            lu,
            piv,
            b,
            n,
            nrhs,
        } = self;
        if n >= SOLVE_BLOCKED_FROM {
            for x in b.chunks_exact_mut(n).take(nrhs) {
                for (k, &p) in piv.iter().enumerate().take(n) {
                    if p != k {
                        x.swap(k, p);
                    }
                }
            }
            let lu = faer::MatRef::from_column_major_slice(&lu[..n * n], n, n);
            let mut x = faer::MatMut::from_column_major_slice_mut(&mut b[..n * nrhs], n, nrhs);
            faer::linalg::triangular_solve::solve_unit_lower_triangular_in_place(
                lu,
                x.as_mut(),
                faer::Par::Seq,
            );
            faer::linalg::triangular_solve::solve_upper_triangular_in_place(lu, x, faer::Par::Seq);
            return;
        }
        for x in b.chunks_exact_mut(n).take(nrhs) {
            for (k, &p) in piv.iter().enumerate().take(n) {
                if p != k {
                    x.swap(k, p);
                }
            }
            // forward: L y = x
            for k in 0..n {
                let xk = x[k];
                if xk != 0.0 {
                    let (head, tail) = x.split_at_mut(k + 1);
                    let _ = head;
                    for (xi, l) in tail.iter_mut().zip(&lu[k * n + k + 1..(k + 1) * n]) {
                        *xi -= l * xk;
                    }
                }
            }
            // backward: U z = y
            for k in (0..n).rev() {
                let xk = x[k] / lu[k * n + k];
                x[k] = xk;
                if xk != 0.0 {
                    for (xi, u) in x[..k].iter_mut().zip(&lu[k * n..k * n + k]) {
                        *xi -= u * xk;
                    }
                }
            }
        }
    }
}

/// `inv(a)` into `out` from the output of [`lu_factor`].
pub(crate) fn lu_inverse(lu: &[f64], piv: &[usize], out: &mut [f64], n: usize) {
    out[..n * n].iter_mut().for_each(|x| *x = 0.0);
    for i in 0..n {
        out[i * n + i] = 1.0;
    }
    lu_solve(lu, piv, out, n, n);
}

/// Factor `a` (overwritten), write `inv(a)` to `out`; return the reciprocal
/// 1-norm condition number `1 / (|a|_1 |inv(a)|_1)` (0 when singular).
pub(crate) fn invert(a: &mut [f64], piv: &mut [usize], out: &mut [f64], n: usize) -> f64 {
    let anorm = norm1_slice(a, n);
    let (umin, _) = lu_factor(a, piv, n);
    if umin == 0.0 || !umin.is_finite() {
        return 0.0;
    }
    lu_inverse(a, piv, out, n);
    let inorm = norm1_slice(out, n);
    if !inorm.is_finite() || anorm == 0.0 {
        return 0.0;
    }
    1.0 / (anorm * inorm)
}

/// `ln |det a|` of a column-major `n x n` slice (overwritten); `-inf` when singular.
pub(crate) fn ln_abs_det(a: &mut [f64], piv: &mut [usize], n: usize) -> f64 {
    let _ = lu_factor(a, piv, n);
    (0..n).map(|k| a[k * n + k].abs().ln()).sum()
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn lu_solves() {
        // 5: unblocked; 6 and 12: the fixed-size solves; 8 and 24: unblocked
        // factor, faer's solves; from 32: blocked (33, 50: a partial last
        // panel).
        for n in [5usize, 6, SOLVE_BLOCKED_FROM, 12, 24, BLOCKED_FROM, 33, 50] {
            lu_case(n);
        }
    }

    fn lu_case(n: usize) {
        let a: Vec<f64> = (0..n * n)
            .map(|i| (((i * 37) % 17) as f64 - 8.0) + if i % (n + 1) == 0 { 3.0 } else { 0.0 })
            .collect();
        let x: Vec<f64> = (0..n * 2).map(|i| i as f64 - 3.0).collect();
        let mut b = vec![0.0; n * 2];
        for c in 0..2 {
            for i in 0..n {
                b[c * n + i] = (0..n).map(|p| a[p * n + i] * x[c * n + p]).sum();
            }
        }
        let mut lu = a.clone();
        let mut piv = vec![0; n];
        let (umin, _) = lu_factor(&mut lu, &mut piv, n);
        assert!(umin > 0.0);
        lu_solve(&lu, &piv, &mut b, n, 2);
        for i in 0..2 * n {
            assert!((b[i] - x[i]).abs() < 1e-10, "{} {}", b[i], x[i]);
        }
    }
}
