//! Small dense kernels on column-major slices (square `n x n` matrices).
//!
//! nalgebra's statically sized matrix product is written for tiny matrices and
//! runs about three times slower than these column-axpy loops at n = 12 (it
//! switches to `matrixmultiply` only for dynamic sizes, which allocates its
//! packing buffers on every call). The LU here returns pivot information so
//! callers can refuse numerically singular systems.

use crate::dims::{Mat, StateAlloc, StateDim};
use nalgebra::DefaultAllocator;

/// Transposition flag for [`gemm`].
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum Op {
    /// Use the matrix as is.
    N,
    /// Use its transpose.
    T,
}

/// Dot product with four independent accumulators (lets the compiler
/// vectorise the reduction, which strict floating-point order forbids for
/// a single running sum).
#[inline]
pub(crate) fn dot(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len().min(y.len());
    let (x, y) = (&x[..n], &y[..n]);
    let mut acc = [0.0f64; 4];
    let xc = x.chunks_exact(4);
    let yc = y.chunks_exact(4);
    let (xr, yr) = (xc.remainder(), yc.remainder());
    for (a, b) in xc.zip(yc) {
        acc[0] += a[0] * b[0];
        acc[1] += a[1] * b[1];
        acc[2] += a[2] * b[2];
        acc[3] += a[3] * b[3];
    }
    let mut s = (acc[0] + acc[2]) + (acc[1] + acc[3]);
    for (a, b) in xr.iter().zip(yr) {
        s += a * b;
    }
    s
}

#[allow(clippy::too_many_arguments)]
/// `c = beta c + alpha op(a) op(b)` for square `n x n` column-major slices.
/// `c` must not alias `a` or `b` (the borrow checker enforces it).
pub(crate) fn gemm(
    c: &mut [f64],
    beta: f64,
    alpha: f64,
    a: &[f64],
    ta: Op,
    b: &[f64],
    tb: Op,
    n: usize,
) {
    let nn = n * n;
    let (c, a, b) = (&mut c[..nn], &a[..nn], &b[..nn]);
    // Fixed-size kernels for the sizes of the control loop: the 12-state
    // problem and the per-arm 6-state one.
    if n == 12 {
        gemm_fixed::<12, 144>(c, beta, alpha, a, ta, b, tb);
        return;
    }
    if n == 6 {
        gemm_fixed::<6, 36>(c, beta, alpha, a, ta, b, tb);
        return;
    }
    match ta {
        Op::N => {
            for j in 0..n {
                let cj = &mut c[j * n..(j + 1) * n];
                if beta == 0.0 {
                    cj.iter_mut().for_each(|x| *x = 0.0);
                } else if beta != 1.0 {
                    cj.iter_mut().for_each(|x| *x *= beta);
                }
                for p in 0..n {
                    let bpj = match tb {
                        Op::N => b[j * n + p],
                        Op::T => b[p * n + j],
                    } * alpha;
                    if bpj == 0.0 {
                        continue;
                    }
                    let ap = &a[p * n..(p + 1) * n];
                    for (ci, ai) in cj.iter_mut().zip(ap) {
                        *ci += ai * bpj;
                    }
                }
            }
        }
        Op::T => {
            for j in 0..n {
                for i in 0..n {
                    let ai = &a[i * n..(i + 1) * n];
                    let s = match tb {
                        Op::N => dot(ai, &b[j * n..(j + 1) * n]),
                        Op::T => (0..n).map(|p| ai[p] * b[p * n + j]).sum::<f64>(),
                    };
                    let cij = &mut c[j * n + i];
                    *cij = if beta == 0.0 {
                        alpha * s
                    } else {
                        beta * *cij + alpha * s
                    };
                }
            }
        }
    }
}

/// Fixed-size kernel of [`gemm`] (`N x N`, `NN = N * N`): each output column
/// is accumulated in a stack array the compiler keeps in registers, and a
/// transposed left factor is transposed once into a stack buffer, so every
/// case runs the same column-axpy loop with constant trip counts (no bounds
/// checks, fully unrolled).
#[inline]
fn gemm_fixed<const N: usize, const NN: usize>(
    c: &mut [f64],
    beta: f64,
    alpha: f64,
    a: &[f64],
    ta: Op,
    b: &[f64],
    tb: Op,
) {
    let c: &mut [f64; NN] = match c.try_into() {
        Ok(c) => c,
        Err(_) => return,
    };
    let a: &[f64; NN] = match a.try_into() {
        Ok(a) => a,
        Err(_) => return,
    };
    let b: &[f64; NN] = match b.try_into() {
        Ok(b) => b,
        Err(_) => return,
    };
    match ta {
        Op::N => gemm_fixed_n::<N, NN>(c, beta, alpha, a, b, tb),
        Op::T => {
            let mut at = [0.0f64; NN];
            for j in 0..N {
                for i in 0..N {
                    at[i * N + j] = a[j * N + i];
                }
            }
            gemm_fixed_n::<N, NN>(c, beta, alpha, &at, b, tb)
        }
    }
}

/// [`gemm_fixed`] with `a` untransposed: straight-line column axpys (no
/// test for zero factors: a branch per term costs more than the
/// multiply it saves at these sizes).
#[inline(always)]
fn gemm_fixed_n<const N: usize, const NN: usize>(
    c: &mut [f64; NN],
    beta: f64,
    alpha: f64,
    a: &[f64; NN],
    b: &[f64; NN],
    tb: Op,
) {
    let bt = |p: usize, j: usize| match tb {
        Op::N => b[j * N + p],
        Op::T => b[p * N + j],
    };
    // Two output columns at a time: each column of `a` is loaded once per pair.
    let mut j = 0;
    while j + 1 < N {
        let mut acc0 = [0.0f64; N];
        let mut acc1 = [0.0f64; N];
        if beta != 0.0 {
            for i in 0..N {
                acc0[i] = beta * c[j * N + i];
                acc1[i] = beta * c[(j + 1) * N + i];
            }
        }
        for p in 0..N {
            let (b0, b1) = (bt(p, j) * alpha, bt(p, j + 1) * alpha);
            let ap = &a[p * N..p * N + N];
            for i in 0..N {
                acc0[i] += ap[i] * b0;
                acc1[i] += ap[i] * b1;
            }
        }
        c[j * N..j * N + N].copy_from_slice(&acc0);
        c[(j + 1) * N..(j + 1) * N + N].copy_from_slice(&acc1);
        j += 2;
    }
    if j < N {
        let mut acc = [0.0f64; N];
        if beta != 0.0 {
            for i in 0..N {
                acc[i] = beta * c[j * N + i];
            }
        }
        for p in 0..N {
            let bpj = bt(p, j) * alpha;
            let ap = &a[p * N..p * N + N];
            for i in 0..N {
                acc[i] += ap[i] * bpj;
            }
        }
        c[j * N..j * N + N].copy_from_slice(&acc);
    }
}

/// `c = a b` for upper quasi-triangular `a`, `b` with the same 2x2-block
/// structure (the squarings of `expm` on a Schur form), at n = 6 and 12:
/// column `j` of the product only needs columns `p <= j + 1` of `a` (the
/// rows below the subdiagonal come out exactly zero: every term has a
/// structural zero factor). Other sizes: `false`, nothing written.
pub(crate) fn qt_mul(c: &mut [f64], a: &[f64], b: &[f64], n: usize) -> bool {
    match n {
        12 => qt_mul_fixed::<12, 144>(c, a, b),
        6 => qt_mul_fixed::<6, 36>(c, a, b),
        _ => return false,
    }
    true
}

#[inline(always)]
fn qt_mul_fixed<const N: usize, const NN: usize>(c: &mut [f64], a: &[f64], b: &[f64]) {
    let (Ok(c), Ok(a), Ok(b)) = (
        <&mut [f64; NN]>::try_from(&mut c[..NN]),
        <&[f64; NN]>::try_from(&a[..NN]),
        <&[f64; NN]>::try_from(&b[..NN]),
    ) else {
        return;
    };
    let mut j = 0;
    while j + 1 < N {
        let mut acc0 = [0.0f64; N];
        let mut acc1 = [0.0f64; N];
        // Column j + 1 of b is zero below row j + 2.
        for p in 0..(j + 3).min(N) {
            let (b0, b1) = (b[j * N + p], b[(j + 1) * N + p]);
            let ap = &a[p * N..p * N + N];
            for i in 0..N {
                acc0[i] += ap[i] * b0;
                acc1[i] += ap[i] * b1;
            }
        }
        c[j * N..j * N + N].copy_from_slice(&acc0);
        c[(j + 1) * N..(j + 1) * N + N].copy_from_slice(&acc1);
        j += 2;
    }
    if j < N {
        let mut acc = [0.0f64; N];
        for p in 0..N {
            let bpj = b[j * N + p];
            let ap = &a[p * N..p * N + N];
            for i in 0..N {
                acc[i] += ap[i] * bpj;
            }
        }
        c[j * N..j * N + N].copy_from_slice(&acc);
    }
}

/// In-place Cholesky factorisation of the symmetric column-major `n x n`
/// slice `a` (lower triangle read and overwritten): `true` when `a` is
/// positive definite, i.e. every pivot is positive and finite. The
/// allocation-free positive-definiteness test of the Hurwitz certificate.
pub(crate) fn cholesky_in_place(a: &mut [f64], n: usize) -> bool {
    match n {
        12 => cholesky_kernel(&mut a[..144], 12),
        6 => cholesky_kernel(&mut a[..36], 6),
        _ => cholesky_kernel(a, n),
    }
}

/// Right-looking column Cholesky: every inner loop runs down a contiguous
/// column.
#[inline(always)]
fn cholesky_kernel(a: &mut [f64], n: usize) -> bool {
    for j in 0..n {
        let d = a[j * n + j];
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        let l = d.sqrt();
        let inv = 1.0 / l;
        a[j * n + j] = l;
        for i in j + 1..n {
            a[j * n + i] *= inv;
        }
        let (done, rest) = a.split_at_mut((j + 1) * n);
        let lj = &done[j * n..(j + 1) * n];
        for (k, col) in rest.chunks_exact_mut(n).enumerate() {
            let k = j + 1 + k;
            let f = lj[k];
            for i in k..n {
                col[i] -= lj[i] * f;
            }
        }
    }
    true
}

/// `out = op(a) op(b)` on nalgebra matrices.
pub(crate) fn mul<D: StateDim>(out: &mut Mat<D>, a: &Mat<D>, ta: Op, b: &Mat<D>, tb: Op)
where
    DefaultAllocator: StateAlloc<D>,
{
    let n = a.nrows();
    gemm(
        out.as_mut_slice(),
        0.0,
        1.0,
        a.as_slice(),
        ta,
        b.as_slice(),
        tb,
        n,
    );
}

/// `x += alpha y`.
pub(crate) fn add_scaled<D: StateDim>(x: &mut Mat<D>, alpha: f64, y: &Mat<D>)
where
    DefaultAllocator: StateAlloc<D>,
{
    for (a, b) in x.as_mut_slice().iter_mut().zip(y.as_slice()) {
        *a += alpha * b;
    }
}

/// Replace `m` by `(m + m') / 2`.
pub(crate) fn symmetrize<D: StateDim>(m: &mut Mat<D>)
where
    DefaultAllocator: StateAlloc<D>,
{
    let n = m.nrows();
    for j in 0..n {
        for i in 0..j {
            let v = 0.5 * (m[(i, j)] + m[(j, i)]);
            m[(i, j)] = v;
            m[(j, i)] = v;
        }
    }
}

/// 1-norm (largest column sum of absolute values) of a column-major `n x n` slice.
pub(crate) fn norm1_slice(a: &[f64], n: usize) -> f64 {
    let mut best = 0.0f64;
    for col in a[..n * n].chunks_exact(n.max(1)) {
        // Four partial sums, as in `dot` (lets the compiler vectorise).
        let mut acc = [0.0f64; 4];
        let quads = col.chunks_exact(4);
        let rest = quads.remainder();
        for x in quads {
            for (s, x) in acc.iter_mut().zip(x) {
                *s += x.abs();
            }
        }
        let mut s = (acc[0] + acc[2]) + (acc[1] + acc[3]);
        for x in rest {
            s += x.abs();
        }
        // NaN sums are skipped, as `f64::max` would.
        if s > best {
            best = s;
        }
    }
    best
}

/// Frobenius norm of a slice (plain sum of squares; rescaled only when that
/// overflows or underflows).
pub(crate) fn fro(a: &[f64]) -> f64 {
    let s = dot(a, a);
    if s.is_finite() && s > 1e-280 {
        return s.sqrt();
    }
    let m = a.iter().fold(0.0f64, |s, x| s.max(x.abs()));
    if m == 0.0 || !m.is_finite() {
        return m;
    }
    m * a.iter().map(|x| (x / m) * (x / m)).sum::<f64>().sqrt()
}

/// LU factorisation with partial pivoting, in place (`L` unit lower, `U` upper).
/// Returns `(min |u_ii|, max |u_ii|)`; a zero minimum means exactly singular.
pub(crate) fn lu_factor(a: &mut [f64], piv: &mut [usize], n: usize) -> (f64, f64) {
    let mut umin = f64::INFINITY;
    let mut umax = 0.0f64;
    for k in 0..n {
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
        for j in k + 1..n {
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
    if n == 12 {
        lu_solve_fixed::<12, 144>(lu, piv, b, nrhs);
        return;
    }
    if n == 6 {
        lu_solve_fixed::<6, 36>(lu, piv, b, nrhs);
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

/// Fixed-size kernel of [`lu_solve`]: each right-hand side is held in a stack
/// array (registers) and the triangular sweeps have constant bounds.
fn lu_solve_fixed<const N: usize, const NN: usize>(
    lu: &[f64],
    piv: &[usize],
    b: &mut [f64],
    nrhs: usize,
) {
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
    fn gemm_all_transposes_match_naive() {
        // 5: generic loops; 6 and 12: the fixed-size kernels.
        for n in [5usize, 6, 12] {
            gemm_case(n);
        }
    }

    fn gemm_case(n: usize) {
        let a: Vec<f64> = (0..n * n).map(|i| ((i * 7) % 11) as f64 - 5.0).collect();
        let b: Vec<f64> = (0..n * n).map(|i| ((i * 5) % 13) as f64 - 6.0).collect();
        let at = |i: usize, j: usize| a[j * n + i];
        let bt = |i: usize, j: usize| b[j * n + i];
        for (ta, tb) in [
            (Op::N, Op::N),
            (Op::N, Op::T),
            (Op::T, Op::N),
            (Op::T, Op::T),
        ] {
            let mut c = vec![1.0; n * n];
            gemm(&mut c, 0.5, 2.0, &a, ta, &b, tb, n);
            for i in 0..n {
                for j in 0..n {
                    let s: f64 = (0..n)
                        .map(|p| {
                            let x = if ta == Op::N { at(i, p) } else { at(p, i) };
                            let y = if tb == Op::N { bt(p, j) } else { bt(j, p) };
                            x * y
                        })
                        .sum();
                    assert!((c[j * n + i] - (0.5 + 2.0 * s)).abs() < 1e-12);
                }
            }
        }
    }

    #[test]
    fn lu_solves() {
        for n in [5usize, 6, 12] {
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
