//! Diagonal balancing by powers of 2 (B. N. Parlett and C. Reinsch,
//! "Balancing a matrix for calculation of eigenvalues and eigenvectors",
//! Numer. Math. 13, 1969): a similarity `D^-1 A D` that is exact in
//! floating point, used before the real Schur form (`lyapunov.rs`) and
//! before scaling and squaring (`expm.rs`).

#![allow(non_snake_case)]

use crate::dims::{Mat, StateAlloc, StateDim};
use nalgebra::{DefaultAllocator, OVector};

/// Parlett-Reinsch diagonal balancing by powers of 2: `A <- D^-1 A D` so
/// that row and column norms (off the diagonal) are comparable; `d` gets
/// the diagonal of D. Exact in floating point (powers of 2).
pub(crate) fn balance<D: StateDim>(A: &mut Mat<D>, d: &mut OVector<f64, D>)
where
    DefaultAllocator: StateAlloc<D>,
{
    let n = A.nrows();
    d.fill(1.0);
    for _sweep in 0..40 {
        let mut done = true;
        for i in 0..n {
            let mut c = 0.0;
            let mut r = 0.0;
            for j in 0..n {
                if j != i {
                    c += A[(j, i)].abs();
                    r += A[(i, j)].abs();
                }
            }
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let s = c + r;
            let mut f = 1.0;
            let (mut cc, mut rr) = (c, r);
            while cc < rr / 2.0 {
                cc *= 2.0;
                rr /= 2.0;
                f *= 2.0;
            }
            while cc >= rr * 2.0 {
                cc /= 2.0;
                rr *= 2.0;
                f /= 2.0;
            }
            if (cc + rr) < 0.95 * s {
                done = false;
                d[i] *= f;
                for j in 0..n {
                    A[(i, j)] /= f;
                    A[(j, i)] *= f;
                }
            }
        }
        if done {
            break;
        }
    }
}
