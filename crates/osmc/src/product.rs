//! `C = A B` for the joint matrices of a step (`M^-1 (C + B_v)`,
//! `M^-1 R^-1 M^-1`, `M^-1 K_22`), column-axpy loops: nalgebra's product
//! of dynamic-size matrices packs its operands into buffers it allocates
//! on each call, which a control step must not do.
//!
//! The joint matrices of independent arms are block diagonal (`M^-1`,
//! `C + B_v`, a diagonal `R^-1`, `K_22` of a split Riccati problem), so at
//! dynamic sizes the product runs over the rows where `B`'s column is
//! non-zero, skips zero factors, and runs each column axpy over the rows
//! where `A`'s column is non-zero: for two 7-joint arms a quarter of the
//! dense work. The fixed sizes (the Scout's
//! 6 joints) keep the dense loop.

use nalgebra::{DefaultAllocator, Dim, OMatrix};

/// The workspace of [`Product::mul_into`]: the non-zero row range of each
/// column of the left factor.
#[derive(Debug, Clone)]
pub(crate) struct Product {
    ranges: Vec<(usize, usize)>,
}

impl Product {
    /// The workspace for `n x n` products.
    pub(crate) fn new(n: usize) -> Self {
        Product {
            ranges: vec![(0, 0); n],
        }
    }

    /// `out = a b` (`n x n` each, `n` the size of [`Product::new`]).
    pub(crate) fn mul_into<J: Dim>(
        &mut self,
        a: &OMatrix<f64, J, J>,
        b: &OMatrix<f64, J, J>,
        out: &mut OMatrix<f64, J, J>,
    ) where
        DefaultAllocator: nalgebra::allocator::Allocator<J, J>,
    {
        let n = a.nrows();
        if J::try_to_usize().is_some() || self.ranges.len() != n {
            return mul_into(a, b, out);
        }
        let (a, b, out) = (a.as_slice(), b.as_slice(), out.as_mut_slice());
        for (k, range) in self.ranges.iter_mut().enumerate() {
            *range = nonzero_range(&a[k * n..(k + 1) * n]);
        }
        for j in 0..n {
            let col = &mut out[j * n..(j + 1) * n];
            col.fill(0.0);
            let b_col = &b[j * n..(j + 1) * n];
            let (b_lo, b_hi) = nonzero_range(b_col);
            for k in b_lo..b_hi {
                let bk = b_col[k];
                let (lo, hi) = self.ranges[k];
                if bk == 0.0 {
                    continue;
                }
                for (o, x) in col[lo..hi].iter_mut().zip(&a[k * n + lo..k * n + hi]) {
                    *o += x * bk;
                }
            }
        }
    }
}

/// The rows `lo..hi` outside which `col` is zero (`lo == hi` for a zero
/// column).
fn nonzero_range(col: &[f64]) -> (usize, usize) {
    let lo = col.iter().position(|x| *x != 0.0).unwrap_or(col.len());
    let hi = col.iter().rposition(|x| *x != 0.0).map_or(lo, |i| i + 1);
    (lo, hi)
}

/// `out = a b` (`n x n` each), column by column:
/// `out_j = sum_k a_k b_kj` in increasing `k`.
pub(crate) fn mul_into<J: Dim>(
    a: &OMatrix<f64, J, J>,
    b: &OMatrix<f64, J, J>,
    out: &mut OMatrix<f64, J, J>,
) where
    DefaultAllocator: nalgebra::allocator::Allocator<J, J>,
{
    let n = a.nrows();
    let (a, b, out) = (a.as_slice(), b.as_slice(), out.as_mut_slice());
    for j in 0..n {
        let col = &mut out[j * n..(j + 1) * n];
        let b0 = b[j * n];
        for (o, x) in col.iter_mut().zip(&a[..n]) {
            *o = x * b0;
        }
        for k in 1..n {
            let bk = b[j * n + k];
            for (o, x) in col.iter_mut().zip(&a[k * n..(k + 1) * n]) {
                *o += x * bk;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::DMatrix;

    fn naive(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
        let n = a.nrows();
        DMatrix::from_fn(n, n, |i, j| (0..n).map(|k| a[(i, k)] * b[(k, j)]).sum())
    }

    #[test]
    fn matches_the_definition() {
        let a = DMatrix::from_fn(5, 5, |i, j| (i as f64 - 2.0) * 0.3 + j as f64);
        let b = DMatrix::from_fn(5, 5, |i, j| ((i * j) % 3) as f64 - 1.0);
        let mut c = DMatrix::zeros(5, 5);
        super::mul_into(&a, &b, &mut c);
        assert!((&c - naive(&a, &b)).abs().max() < 1e-13);
    }

    #[test]
    fn the_sparse_product_matches_the_definition() {
        // Dense, block diagonal (two blocks), and with zero columns and rows.
        let n = 7;
        let dense = DMatrix::from_fn(n, n, |i, j| ((i * 5 + j * 3) % 7) as f64 - 2.5);
        let block = DMatrix::from_fn(n, n, |i, j| {
            if (i < 3) == (j < 3) {
                dense[(i, j)]
            } else {
                0.0
            }
        });
        let holes = DMatrix::from_fn(n, n, |i, j| {
            if i == 0 || j == 4 || (i + j) % 3 == 0 {
                0.0
            } else {
                dense[(i, j)]
            }
        });
        let mut w = super::Product::new(n);
        for a in [&dense, &block, &holes] {
            for b in [&dense, &block, &holes] {
                let mut c = DMatrix::from_element(n, n, f64::NAN);
                w.mul_into(a, b, &mut c);
                let err = (&c - naive(a, b)).abs().max();
                assert!(err < 1e-13, "|A B - naive| = {err:e}");
            }
        }
    }
}
