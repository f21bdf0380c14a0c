//! Level-1 kernels (in the BLAS sense: one pass over the data) on
//! column-major storage: the dot product, a scaled sum, the Frobenius and
//! 1-norms, and the symmetrisation of a square matrix.

use crate::dims::{Mat, StateAlloc, StateDim};
use nalgebra::DefaultAllocator;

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

/// Copy the lower triangle of `m` onto its upper triangle (`m` becomes the
/// symmetric matrix its lower triangle stands for).
pub(crate) fn mirror_lower<D: StateDim>(m: &mut Mat<D>)
where
    DefaultAllocator: StateAlloc<D>,
{
    let n = m.nrows();
    for j in 0..n {
        for i in 0..j {
            m[(i, j)] = m[(j, i)];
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
