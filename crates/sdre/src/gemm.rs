//! Matrix products of square `n x n` matrices: the general product
//! [`gemm`] in every transposition, and the product of two upper
//! quasi-triangular matrices ([`quasi_triangular_mul`], the squarings of
//! `expm` on a real Schur form).
//!
//! nalgebra's statically sized matrix product is written for tiny matrices and
//! runs about three times slower than these column-axpy loops at n = 12 (it
//! switches to `matrixmultiply` only for dynamic sizes, which allocates its
//! packing buffers on every call). Both products have fixed-size kernels for
//! the control loop's sizes, chosen in `fixed_size.rs`. Every other order
//! from [`BLOCKED_FROM`] on runs faer's product (register-blocked, vectorised
//! for the CPU at run time, single-threaded, no allocation): 3.5 times the
//! column loops' speed at n = 8, 3.8 at 24, 4.8 at 48 and 96 (measured in
//! isolation, all transpositions).

use crate::blas1::dot;
use crate::dims::{Mat, StateAlloc, StateDim};
use crate::fixed_size::{self, SizedKernel};
use nalgebra::DefaultAllocator;

/// Transposition flag of a factor of [`gemm`].
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum Op {
    /// Use the matrix as is.
    N,
    /// Use its transpose.
    T,
}

/// What [`gemm`] does with the destination's contents.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum Accum {
    /// Overwrite it: `dst = alpha op(a) op(b)`.
    Replace,
    /// Add to it: `dst += alpha op(a) op(b)`.
    Add,
}

/// `dst = alpha op(a) op(b)` ([`Accum::Replace`]) or
/// `dst += alpha op(a) op(b)` ([`Accum::Add`]), all `n x n`. `dst` cannot
/// alias `a` or `b` (the borrow checker enforces it).
#[inline]
pub(crate) fn gemm<D: StateDim>(
    dst: &mut Mat<D>,
    accum: Accum,
    a: &Mat<D>,
    ta: Op,
    b: &Mat<D>,
    tb: Op,
    alpha: f64,
) where
    DefaultAllocator: StateAlloc<D>,
{
    product(Product {
        n: a.nrows(),
        c: dst.as_mut_slice(),
        accum,
        alpha,
        a: a.as_slice(),
        ta,
        b: b.as_slice(),
        tb,
    });
}

/// The lower triangle (diagonal included) of [`gemm`]'s result, for a
/// product known to be symmetric: faer's triangular product, about half
/// the work; the strictly upper triangle of `dst` is left as it was (see
/// [`crate::blas1::mirror_lower`]). For the blocked sizes (no fixed-size
/// kernel: the rounding of the control loop's sizes stays [`gemm`]'s).
pub(crate) fn gemm_lower<D: StateDim>(
    dst: &mut Mat<D>,
    accum: Accum,
    a: &Mat<D>,
    ta: Op,
    b: &Mat<D>,
    tb: Op,
    alpha: f64,
) where
    DefaultAllocator: StateAlloc<D>,
{
    use faer::linalg::matmul::triangular::{matmul, BlockStructure};
    let n = a.nrows();
    let (a, b) = (view(a.as_slice(), n, ta), view(b.as_slice(), n, tb));
    let c = faer::MatMut::from_column_major_slice_mut(&mut dst.as_mut_slice()[..n * n], n, n);
    let accum = match accum {
        Accum::Replace => faer::Accum::Replace,
        Accum::Add => faer::Accum::Add,
    };
    matmul(
        c,
        BlockStructure::TriangularLower,
        accum,
        a,
        BlockStructure::Rectangular,
        b,
        BlockStructure::Rectangular,
        alpha,
        faer::Par::Seq,
    );
}

/// True for a dynamic dimension: the products of [`product_into`] run
/// faer's kernel there (nalgebra's dynamic-size product allocates its
/// packing buffers on every call), nalgebra's fixed-size product otherwise.
pub(crate) fn is_dynamic<N: nalgebra::Dim>() -> bool {
    N::try_to_usize().is_none()
}

/// A faer view of a (column-major, contiguous) nalgebra matrix.
pub(crate) fn mat_ref<R: nalgebra::Dim, C: nalgebra::Dim>(
    m: &nalgebra::OMatrix<f64, R, C>,
) -> faer::MatRef<'_, f64>
where
    DefaultAllocator: nalgebra::allocator::Allocator<R, C>,
{
    faer::MatRef::from_column_major_slice(m.as_slice(), m.nrows(), m.ncols())
}

/// `dst = a b` for faer views of any compatible shapes (single-threaded,
/// no allocation): the rectangular products of the DARE (`n x m` by
/// `m x n` and back) on dynamic sizes.
pub(crate) fn product_into<R: nalgebra::Dim, C: nalgebra::Dim>(
    dst: &mut nalgebra::OMatrix<f64, R, C>,
    a: faer::MatRef<'_, f64>,
    b: faer::MatRef<'_, f64>,
) where
    DefaultAllocator: nalgebra::allocator::Allocator<R, C>,
{
    let (r, c) = (dst.nrows(), dst.ncols());
    let dst = faer::MatMut::from_column_major_slice_mut(dst.as_mut_slice(), r, c);
    faer::linalg::matmul::matmul(dst, faer::Accum::Replace, a, b, 1.0, faer::Par::Seq);
}

/// `dst = a b` for upper quasi-triangular `a`, `b` with the same 2x2-block
/// structure (no two consecutive non-zero subdiagonal entries), so the
/// product has it too: only `a[i, k] b[k, j]` with `i - 1 <= k <= j + 1`
/// contribute, and the entries below the subdiagonal come out exactly zero.
#[inline]
pub(crate) fn quasi_triangular_mul<D: StateDim>(dst: &mut Mat<D>, a: &Mat<D>, b: &Mat<D>)
where
    DefaultAllocator: StateAlloc<D>,
{
    quasi_triangular_product(QuasiTriangular {
        n: a.nrows(),
        c: dst.as_mut_slice(),
        a: a.as_slice(),
        b: b.as_slice(),
    });
}

/// The operands of one [`gemm`], column-major `n x n` slices.
struct Product<'a> {
    n: usize,
    c: &'a mut [f64],
    accum: Accum,
    alpha: f64,
    a: &'a [f64],
    ta: Op,
    b: &'a [f64],
    tb: Op,
}

/// One copy of the size dispatch for every caller of [`gemm`]. At a
/// 7-joint arm's 14 states faer's product beats the fixed-size column
/// loops (the two Pandas' finite-horizon step: 6.66 against 3.70 million
/// instructions in its products per 20 steps), so the product keeps its
/// general form there.
fn product(p: Product<'_>) {
    if p.n == fixed_size::SEVEN_JOINT_ARM_STATES {
        p.general()
    } else {
        fixed_size::run(p)
    }
}

impl SizedKernel for Product<'_> {
    type Output = ();

    fn order(&self) -> Option<usize> {
        Some(self.n)
    }

    /// Each output column is accumulated in a stack array the compiler
    /// keeps in registers, and a transposed left factor is transposed once
    /// into a stack buffer, so every case runs the same column-axpy loop
    /// with constant trip counts (no bounds checks, fully unrolled).
    #[inline]
    fn fixed<const N: usize, const NN: usize>(self) {
        let Product {
            c,
            accum,
            alpha,
            a,
            ta,
            b,
            tb,
            ..
        } = self;
        let (Ok(c), Ok(a), Ok(b)) = (
            <&mut [f64; NN]>::try_from(&mut c[..NN]),
            <&[f64; NN]>::try_from(&a[..NN]),
            <&[f64; NN]>::try_from(&b[..NN]),
        ) else {
            return;
        };
        match ta {
            Op::N => gemm_fixed_n::<N, NN>(c, accum, alpha, a, b, tb),
            Op::T => {
                let mut at = [0.0f64; NN];
                for j in 0..N {
                    for i in 0..N {
                        at[i * N + j] = a[j * N + i];
                    }
                }
                gemm_fixed_n::<N, NN>(c, accum, alpha, &at, b, tb)
            }
        }
    }

    /// From [`BLOCKED_FROM`] states faer's cache-blocked, vectorised
    /// kernel; below, column axpys for an untransposed `a` (skipping zero
    /// factors) and dot products of contiguous columns for a transposed one.
    fn general(self) {
        if self.n >= BLOCKED_FROM {
            blocked(self)
        } else {
            column_loops(self)
        }
    }
}

/// The general [`gemm`] below [`BLOCKED_FROM`].
fn column_loops(p: Product<'_>) {
    {
        let Product {
            n,
            c,
            accum,
            alpha,
            a,
            ta,
            b,
            tb,
        } = p;
        let nn = n * n;
        let (c, a, b) = (&mut c[..nn], &a[..nn], &b[..nn]);
        match ta {
            Op::N => {
                for j in 0..n {
                    let cj = &mut c[j * n..(j + 1) * n];
                    if accum == Accum::Replace {
                        cj.iter_mut().for_each(|x| *x = 0.0);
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
                        *cij = match accum {
                            Accum::Replace => alpha * s,
                            Accum::Add => *cij + alpha * s,
                        };
                    }
                }
            }
        }
    }
}

/// Order from which [`gemm`] of a size without a fixed-size kernel runs
/// faer's product instead of the column loops (faster from here on; the
/// subsystems of a split problem, mostly smaller, keep the loops).
pub(crate) const BLOCKED_FROM: usize = 8;

/// [`gemm`] by faer's matrix product (single-threaded), on views of the
/// column-major slices: a transposed factor is a transposed view, not a copy.
fn blocked(p: Product<'_>) {
    let Product {
        n,
        c,
        accum,
        alpha,
        a,
        ta,
        b,
        tb,
    } = p;
    let nn = n * n;
    let (a, b) = (view(a, n, ta), view(b, n, tb));
    let c = faer::MatMut::from_column_major_slice_mut(&mut c[..nn], n, n);
    let accum = match accum {
        Accum::Replace => faer::Accum::Replace,
        Accum::Add => faer::Accum::Add,
    };
    faer::linalg::matmul::matmul(c, accum, a, b, alpha, faer::Par::Seq);
}

/// `op(m)` of the column-major `n x n` slice `m` as a faer view.
fn view(m: &[f64], n: usize, t: Op) -> faer::MatRef<'_, f64> {
    let v = faer::MatRef::from_column_major_slice(&m[..n * n], n, n);
    match t {
        Op::N => v,
        Op::T => v.transpose(),
    }
}

/// The fixed-size [`gemm`] with `a` untransposed: one loop for each
/// transposition of `b` (a compile-time flag, so that no loop tests it).
#[inline(always)]
fn gemm_fixed_n<const N: usize, const NN: usize>(
    c: &mut [f64; NN],
    accum: Accum,
    alpha: f64,
    a: &[f64; NN],
    b: &[f64; NN],
    tb: Op,
) {
    match tb {
        Op::N => gemm_fixed_columns::<N, NN, false>(c, accum, alpha, a, b),
        Op::T => gemm_fixed_columns::<N, NN, true>(c, accum, alpha, a, b),
    }
}

/// [`gemm_fixed_n`] for `op(b) = b'` when `B_T` (no test for zero factors:
/// a branch per term costs more than the multiply it saves at these sizes).
#[inline(always)]
fn gemm_fixed_columns<const N: usize, const NN: usize, const B_T: bool>(
    c: &mut [f64; NN],
    accum: Accum,
    alpha: f64,
    a: &[f64; NN],
    b: &[f64; NN],
) {
    let b_at = |p: usize, j: usize| alpha * if B_T { b[p * N + j] } else { b[j * N + p] };
    column_axpys::<N, NN>(c, accum, a, b_at, |_| N);
}

/// The fixed-size column kernel of both products: column `j` of `c` becomes
/// (or, with [`Accum::Add`], gains) `sum_{p < p_end(j)} a[:, p] b_at(p, j)`,
/// straight-line column axpys two output columns at a time, so that each
/// column of `a` is loaded once per pair. `p_end(j)` must cover column
/// `j + 1` too (it is asked for the pair's first column).
#[inline(always)]
fn column_axpys<const N: usize, const NN: usize>(
    c: &mut [f64; NN],
    accum: Accum,
    a: &[f64; NN],
    b_at: impl Fn(usize, usize) -> f64,
    p_end: impl Fn(usize) -> usize,
) {
    let mut j = 0;
    while j + 1 < N {
        let mut acc0 = [0.0f64; N];
        let mut acc1 = [0.0f64; N];
        if accum == Accum::Add {
            acc0.copy_from_slice(&c[j * N..j * N + N]);
            acc1.copy_from_slice(&c[(j + 1) * N..(j + 1) * N + N]);
        }
        for p in 0..p_end(j) {
            let (b0, b1) = (b_at(p, j), b_at(p, j + 1));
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
        if accum == Accum::Add {
            acc.copy_from_slice(&c[j * N..j * N + N]);
        }
        for p in 0..p_end(j) {
            let bpj = b_at(p, j);
            let ap = &a[p * N..p * N + N];
            for i in 0..N {
                acc[i] += ap[i] * bpj;
            }
        }
        c[j * N..j * N + N].copy_from_slice(&acc);
    }
}

/// The operands of one [`quasi_triangular_mul`], column-major `n x n` slices.
struct QuasiTriangular<'a> {
    n: usize,
    c: &'a mut [f64],
    a: &'a [f64],
    b: &'a [f64],
}

/// One copy of the size dispatch for every caller of [`quasi_triangular_mul`].
fn quasi_triangular_product(p: QuasiTriangular<'_>) {
    fixed_size::run(p)
}

impl SizedKernel for QuasiTriangular<'_> {
    type Output = ();

    fn order(&self) -> Option<usize> {
        Some(self.n)
    }

    /// Dense column axpys over the rows of each column of `a` that can be
    /// non-zero, two output columns at a time; column `j` of the product
    /// only needs columns `p <= j + 1` of `a` (about three times faster than
    /// the general form at n = 6).
    #[inline(always)]
    fn fixed<const N: usize, const NN: usize>(self) {
        let QuasiTriangular { c, a, b, .. } = self;
        let (Ok(c), Ok(a), Ok(b)) = (
            <&mut [f64; NN]>::try_from(&mut c[..NN]),
            <&[f64; NN]>::try_from(&a[..NN]),
            <&[f64; NN]>::try_from(&b[..NN]),
        ) else {
            return;
        };
        // Column j + 1 of b is zero below row j + 2.
        column_axpys::<N, NN>(
            c,
            Accum::Replace,
            a,
            |p, j| b[j * N + p],
            |j| (j + 3).min(N),
        );
    }

    /// Column axpys over the structurally non-zero rows only, skipping zero
    /// factors.
    #[inline(always)]
    fn general(self) {
        let QuasiTriangular { n, c, a, b } = self;
        let nn = n * n;
        let (c, a, b) = (&mut c[..nn], &a[..nn], &b[..nn]);
        for j in 0..n {
            let cj = &mut c[j * n..(j + 1) * n];
            cj.iter_mut().for_each(|x| *x = 0.0);
            let kmax = (j + 1).min(n - 1);
            for k in 0..=kmax {
                let bkj = b[j * n + k];
                if bkj == 0.0 {
                    continue;
                }
                // a[:, k] is non-zero in rows 0..=k+1
                let rows = (k + 2).min(n);
                for (ci, ai) in cj[..rows].iter_mut().zip(&a[k * n..k * n + rows]) {
                    *ci += ai * bkj;
                }
            }
            // Rows j+2.. of column j are structurally zero; a 2x2 block's
            // fill-in at (j+2, j) cannot occur (consecutive subdiagonals).
            for x in cj.iter_mut().skip(j + 2) {
                *x = 0.0;
            }
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    #[test]
    fn gemm_all_transposes_match_naive() {
        // 5: generic loops; 6 and 12: the fixed-size kernels; 16 and 33:
        // the blocked product.
        for n in [5usize, 6, 12, BLOCKED_FROM, 33] {
            gemm_case(n);
        }
    }

    fn gemm_case(n: usize) {
        let a = DMatrix::from_fn(n, n, |i, j| (((j * n + i) * 7) % 11) as f64 - 5.0);
        let b = DMatrix::from_fn(n, n, |i, j| (((j * n + i) * 5) % 13) as f64 - 6.0);
        for (ta, tb) in [
            (Op::N, Op::N),
            (Op::N, Op::T),
            (Op::T, Op::N),
            (Op::T, Op::T),
        ] {
            // The destination starts at 0.5: replaced, or kept and added to.
            for (accum, kept) in [(Accum::Replace, 0.0), (Accum::Add, 0.5)] {
                let mut c = DMatrix::from_element(n, n, 0.5);
                gemm(&mut c, accum, &a, ta, &b, tb, 2.0);
                for i in 0..n {
                    for j in 0..n {
                        let s: f64 = (0..n)
                            .map(|p| {
                                let x = if ta == Op::N { a[(i, p)] } else { a[(p, i)] };
                                let y = if tb == Op::N { b[(p, j)] } else { b[(j, p)] };
                                x * y
                            })
                            .sum();
                        assert!((c[(i, j)] - (kept + 2.0 * s)).abs() < 1e-12);
                    }
                }
            }
        }
    }
}
