//! LU factorisation with partial pivoting in a preallocated workspace, for
//! the Rosenbrock matrix of the closed loop ([`crate::simulate`]): a
//! refactorisation and a solve allocate nothing. The arithmetic is
//! nalgebra's `LU` step for step (pivot by largest magnitude, first on
//! ties; the multipliers scaled by the pivot's reciprocal; unit lower
//! triangle), so the results agree with it to the last bit.

use nalgebra::{DMatrix, DVector};

/// `P A = L U` of a square matrix, stored in place.
#[derive(Debug, Clone)]
pub struct LuInPlace {
    lu: DMatrix<f64>,
    /// Row swaps `(i, piv)` in the order made.
    swaps: Vec<(usize, usize)>,
    swap_count: usize,
    invertible: bool,
}

impl LuInPlace {
    /// A workspace for `n x n` matrices.
    pub fn new(n: usize) -> LuInPlace {
        LuInPlace {
            lu: DMatrix::zeros(n, n),
            swaps: vec![(0, 0); n],
            swap_count: 0,
            invertible: false,
        }
    }

    /// The matrix to factor: fill it, then call [`LuInPlace::factor`].
    pub fn matrix_mut(&mut self) -> &mut DMatrix<f64> {
        &mut self.lu
    }

    /// Factors the matrix in place; false when a pivot is zero (singular).
    pub fn factor(&mut self) -> bool {
        let n = self.lu.nrows();
        let m = &mut self.lu;
        self.swap_count = 0;
        let mut invertible = true;
        for i in 0..n {
            let mut piv = i;
            let mut best = m[(i, i)].abs();
            for r in i + 1..n {
                let v = m[(r, i)].abs();
                if v > best {
                    best = v;
                    piv = r;
                }
            }
            let diag = m[(piv, i)];
            if diag == 0.0 {
                invertible = false;
                continue;
            }
            if piv != i {
                self.swaps[self.swap_count] = (i, piv);
                self.swap_count += 1;
                m.swap_rows(i, piv);
            }
            let inv_diag = 1.0 / diag;
            for r in i + 1..n {
                m[(r, i)] *= inv_diag;
            }
            for k in i + 1..n {
                let u = m[(i, k)];
                for r in i + 1..n {
                    m[(r, k)] += -u * m[(r, i)];
                }
            }
        }
        self.invertible = invertible;
        invertible
    }

    /// Solves `A x = b` in place (`b` becomes `x`); false when the matrix is
    /// singular.
    pub fn solve_mut(&self, b: &mut DVector<f64>) -> bool {
        if !self.invertible {
            return false;
        }
        let n = self.lu.nrows();
        for &(i, piv) in &self.swaps[..self.swap_count] {
            b.swap_rows(i, piv);
        }
        for i in 0..n.saturating_sub(1) {
            let c = b[i];
            for r in i + 1..n {
                b[r] += -c * self.lu[(r, i)];
            }
        }
        for i in (0..n).rev() {
            let c = b[i] / self.lu[(i, i)];
            b[i] = c;
            for r in 0..i {
                b[r] += -c * self.lu[(r, i)];
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A well-conditioned matrix that needs pivoting (small diagonal).
    fn matrix(n: usize) -> DMatrix<f64> {
        DMatrix::from_fn(n, n, |i, j| {
            let x = ((i * 7 + j * 13) % 17) as f64 / 17.0 - 0.5;
            if i == j {
                1e-3 * x
            } else {
                x + 0.1 * (i as f64 - j as f64)
            }
        })
    }

    #[test]
    fn agrees_with_nalgebra_to_the_last_bit() {
        for n in [1, 2, 5, 18, 34] {
            let a = matrix(n);
            let b = DVector::from_fn(n, |i, _| (i as f64 * 0.37).sin());
            let mut lu = LuInPlace::new(n);
            lu.matrix_mut().copy_from(&a);
            assert!(lu.factor());
            let mut x = b.clone();
            assert!(lu.solve_mut(&mut x));
            let reference = a.clone().lu().solve(&b).expect("nalgebra solve");
            assert_eq!(x, reference, "n = {n}");
            // And it solves the system (an independent check).
            let r = (&a * &x - &b).abs().max();
            assert!(r < 1e-9, "n = {n}: residual {r:e}");
        }
    }

    #[test]
    fn a_singular_matrix_is_refused() {
        let mut lu = LuInPlace::new(3);
        lu.matrix_mut().fill(1.0);
        assert!(!lu.factor());
        let mut b = DVector::zeros(3);
        assert!(!lu.solve_mut(&mut b));
    }
}
