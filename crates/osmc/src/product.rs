//! `C = A B` for the joint matrices of a step (`M^-1 (C + B_v)`,
//! `M^-1 R^-1 M^-1`, `M^-1 K_22`), column-axpy loops: nalgebra's product
//! of dynamic-size matrices packs its operands into buffers it allocates
//! on each call, which a control step must not do.
//!
//! The joint matrices of independent arms are block diagonal over the
//! layout's joint blocks (`M^-1`, `C + B_v`, a diagonal `R^-1`, `K_22` of a
//! split Riccati problem), so at dynamic sizes a product of two such
//! matrices runs one dense product per block: for two 7-joint arms a
//! quarter of the dense work. Other factors (a coupled gain, a torso)
//! take the general sparse loop, which runs over the rows where `B`'s
//! column is non-zero, skips zero factors, and runs each column axpy over
//! the rows where `A`'s column is non-zero. The fixed sizes (the Scout's
//! 6 joints) keep the dense loop.

use nalgebra::{DefaultAllocator, Dim, OMatrix};

/// The workspace of [`Product::mul_into`]: the layout's joint blocks and
/// the non-zero row range of each column of the left factor.
#[derive(Debug, Clone)]
pub(crate) struct Product {
    /// The joint blocks as index ranges `lo..hi`, when there are several
    /// and each is a run of consecutive joints (else empty).
    blocks: Vec<(usize, usize)>,
    ranges: Vec<(usize, usize)>,
}

impl Product {
    /// The workspace for `n x n` products of matrices that are usually
    /// block diagonal over `blocks` (a partition of `0..n`, as
    /// `Layout::joint_blocks`).
    pub(crate) fn new(n: usize, blocks: &[Vec<usize>]) -> Self {
        let runs: Option<Vec<(usize, usize)>> = blocks
            .iter()
            .map(|b| {
                let (&lo, &last) = (b.first()?, b.last()?);
                (last + 1 - lo == b.len()).then_some((lo, last + 1))
            })
            .collect();
        let covered: usize = blocks.iter().map(Vec::len).sum();
        let blocks = match runs {
            Some(r) if r.len() > 1 && covered == n => r,
            _ => Vec::new(),
        };
        Product {
            blocks,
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
        if !self.blocks.is_empty()
            && block_diagonal(a, n, &self.blocks)
            && block_diagonal(b, n, &self.blocks)
        {
            return block_mul(a, b, n, &self.blocks, out);
        }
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

/// True when the column-major `n x n` `m` is zero outside the diagonal
/// blocks `lo..hi x lo..hi` of `blocks`.
fn block_diagonal(m: &[f64], n: usize, blocks: &[(usize, usize)]) -> bool {
    blocks.iter().all(|&(lo, hi)| {
        (lo..hi).all(|j| {
            let col = &m[j * n..(j + 1) * n];
            col[..lo].iter().chain(&col[hi..]).all(|x| *x == 0.0)
        })
    })
}

/// `out = a b` for `a`, `b` block diagonal over `blocks`: each block's
/// columns `out_j = sum_k a_k b_kj` over the block's rows, in increasing
/// `k`; zero outside the blocks.
fn block_mul(a: &[f64], b: &[f64], n: usize, blocks: &[(usize, usize)], out: &mut [f64]) {
    for &(lo, hi) in blocks {
        for j in lo..hi {
            let col = &mut out[j * n..(j + 1) * n];
            col.fill(0.0);
            let col = &mut col[lo..hi];
            for k in lo..hi {
                let bk = b[j * n + k];
                for (o, x) in col.iter_mut().zip(&a[k * n + lo..k * n + hi]) {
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
        // The blocks of the layout (0..3, 3..7), and none.
        let blocks = [vec![0, 1, 2], vec![3, 4, 5, 6]];
        let all = [(0..n).collect::<Vec<_>>()];
        for mut w in [
            super::Product::new(n, &blocks),
            super::Product::new(n, &all),
        ] {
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
}
