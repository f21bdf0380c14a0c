//! In-place Cholesky factorisation of a symmetric matrix: the
//! allocation-free positive-definiteness test of the Hurwitz certificate
//! (`checks.rs`) and of the weights' semidefiniteness check.

use crate::fixed_size::{self, SizedKernel};

/// In-place Cholesky factorisation of the symmetric column-major `n x n`
/// slice `a` (lower triangle read and overwritten): `true` when `a` is
/// positive definite, i.e. every pivot is positive and finite.
pub(crate) fn cholesky_in_place(a: &mut [f64], n: usize) -> bool {
    fixed_size::run(Cholesky { a, n })
}

/// The operand of one [`cholesky_in_place`].
struct Cholesky<'a> {
    a: &'a mut [f64],
    n: usize,
}

impl SizedKernel for Cholesky<'_> {
    type Output = bool;

    fn order(&self) -> Option<usize> {
        Some(self.n)
    }

    #[inline(always)]
    fn fixed<const N: usize, const NN: usize>(self) -> bool {
        cholesky_kernel(&mut self.a[..NN], N)
    }

    #[inline(always)]
    fn general(self) -> bool {
        cholesky_kernel(self.a, self.n)
    }
}

/// Right-looking column Cholesky: every inner loop runs down a contiguous
/// column. A trailing column whose factor `L[k, j]` is zero is left as it
/// is: the matrices tested are often sparse (`S = B R^-1 B'` is zero in
/// its position rows, block diagonal for independent arms), and their
/// factors keep most of those zeros. A NaN or infinite factor is never
/// skipped, so it still reaches its own column's pivot.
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
            if f == 0.0 {
                continue;
            }
            for i in k..n {
                col[i] -= lj[i] * f;
            }
        }
    }
    true
}
