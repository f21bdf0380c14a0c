//! The symmetric inverse of a symmetric positive definite joint matrix
//! (`M(q)`, or the velocity block `K_22` of the Riccati gain in eqs 14-15),
//! by the layout's joint blocks: independent arms give a block-diagonal
//! matrix, each block inverted apart (a closed-form 3 x 3 inverse for a
//! 3-joint arm, a Cholesky factorisation otherwise); a matrix with an entry
//! across the blocks (a shared torso, a coupled gain) is inverted whole.
//! Allocation-free after [`SpdInverse::new`].

use nalgebra::Matrix3;

/// Workspace of the blockwise inverse.
#[derive(Debug, Clone)]
pub(crate) struct SpdInverse {
    /// Joint blocks (ascending indices), covering every joint once.
    blocks: Vec<Vec<usize>>,
    /// Block of each joint.
    block_of: Vec<usize>,
    /// Scratch: a block (or the whole matrix), its Cholesky factor, inverse.
    a: Vec<f64>,
    inv: Vec<f64>,
    all: Vec<usize>,
}

impl SpdInverse {
    /// The workspace for `blocks` (a partition of `0..n`).
    pub(crate) fn new(blocks: Vec<Vec<usize>>) -> Self {
        let n: usize = blocks.iter().map(Vec::len).sum();
        let mut block_of = vec![0; n];
        for (b, js) in blocks.iter().enumerate() {
            for &j in js {
                block_of[j] = b;
            }
        }
        SpdInverse {
            blocks,
            block_of,
            a: vec![0.0; n * n],
            inv: vec![0.0; n * n],
            all: (0..n).collect(),
        }
    }

    /// `out = m^-1` (both column-major `n x n`), symmetric; `false` when
    /// `m` is not positive definite (`out` then undefined).
    pub(crate) fn invert(&mut self, m: &[f64], n: usize, out: &mut [f64]) -> bool {
        if n != self.block_of.len() {
            return false;
        }
        let uncoupled = (0..n)
            .all(|j| (0..n).all(|i| self.block_of[i] == self.block_of[j] || m[j * n + i] == 0.0));
        if !uncoupled {
            return invert_block(m, n, &self.all, &mut self.a, &mut self.inv, out);
        }
        out.fill(0.0);
        for b in &self.blocks {
            if !invert_block(m, n, b, &mut self.a, &mut self.inv, out) {
                return false;
            }
        }
        true
    }
}

/// The inverse of the block `idx x idx` of `m` written into the same block
/// of `out`.
fn invert_block(
    m: &[f64],
    n: usize,
    idx: &[usize],
    a: &mut [f64],
    inv: &mut [f64],
    out: &mut [f64],
) -> bool {
    let k = idx.len();
    if k == 0 {
        return true;
    }
    if k == 3 {
        let block = Matrix3::from_fn(|r, c| m[idx[c] * n + idx[r]]);
        let Some(b) = scout_dyn::spd3_inverse(&block) else {
            return false;
        };
        for c in 0..3 {
            for r in 0..3 {
                out[idx[c] * n + idx[r]] = b[(r, c)];
            }
        }
        return true;
    }
    // A block of consecutive joints (each arm of a tree, ascending) is
    // copied by column slices.
    let first = idx[0];
    let consecutive = idx[k - 1] - first == k - 1;
    for (c, &jc) in idx.iter().enumerate() {
        let dst = &mut a[c * k..(c + 1) * k];
        if consecutive {
            dst.copy_from_slice(&m[jc * n + first..jc * n + first + k]);
        } else {
            for (x, &jr) in dst.iter_mut().zip(idx) {
                *x = m[jc * n + jr];
            }
        }
    }
    if !cholesky_inverse(&mut a[..k * k], k, &mut inv[..k * k]) {
        return false;
    }
    for (c, &jc) in idx.iter().enumerate() {
        for (r, &jr) in idx.iter().enumerate() {
            out[jc * n + jr] = 0.5 * (inv[c * k + r] + inv[r * k + c]);
        }
    }
    true
}

/// `inv = a^-1` for the SPD column-major `k x k` `a` (overwritten by its
/// lower Cholesky factor `L`): `L L^T x = e_c` column by column, every
/// inner loop over a contiguous column of `L`.
fn cholesky_inverse(a: &mut [f64], k: usize, inv: &mut [f64]) -> bool {
    // Right-looking factorisation: column j scaled, then the trailing
    // columns updated by it.
    for j in 0..k {
        let d = a[j * k + j];
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        let d = d.sqrt();
        let (done, rest) = a.split_at_mut((j + 1) * k);
        let col = &mut done[j * k..];
        col[j] = d;
        for x in &mut col[j + 1..] {
            *x /= d;
        }
        for (c, trailing) in rest.chunks_exact_mut(k).enumerate() {
            let c = j + 1 + c;
            let l = col[c];
            if l != 0.0 {
                for (t, x) in trailing[c..].iter_mut().zip(&col[c..]) {
                    *t -= l * x;
                }
            }
        }
    }
    for c in 0..k {
        let x = &mut inv[c * k..(c + 1) * k];
        x.fill(0.0);
        x[c] = 1.0;
        // L y = e_c (y is zero above row c).
        for i in c..k {
            let col = &a[i * k..(i + 1) * k];
            let yi = x[i] / col[i];
            x[i] = yi;
            if yi != 0.0 {
                for (t, l) in x[i + 1..].iter_mut().zip(&col[i + 1..]) {
                    *t -= yi * l;
                }
            }
        }
        // L^T x = y
        for i in (0..k).rev() {
            let col = &a[i * k..(i + 1) * k];
            let mut v = x[i];
            for (l, xp) in col[i + 1..].iter().zip(&x[i + 1..]) {
                v -= l * xp;
            }
            x[i] = v / col[i];
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    fn spd(n: usize, coupled: bool) -> DMatrix<f64> {
        let b = DMatrix::from_fn(n, n, |i, j| ((i * 7 + j * 3) % 5) as f64 * 0.1 + 0.05);
        let mut m = &b * b.transpose() + DMatrix::identity(n, n);
        if !coupled {
            for i in 0..n {
                for j in 0..n {
                    if (i < 2) != (j < 2) {
                        m[(i, j)] = 0.0;
                    }
                }
            }
        }
        m
    }

    #[test]
    fn inverts_by_blocks_and_whole() {
        for coupled in [false, true] {
            let m = spd(5, coupled);
            let mut w = SpdInverse::new(vec![vec![0, 1], vec![2, 3, 4]]);
            let mut out = vec![0.0; 25];
            assert!(w.invert(m.as_slice(), 5, &mut out));
            let inv = DMatrix::from_column_slice(5, 5, &out);
            let err = (&m * &inv - DMatrix::identity(5, 5)).abs().max();
            assert!(err < 1e-12, "coupled {coupled}: |M M^-1 - I| = {err:e}");
        }
    }

    #[test]
    fn inverts_blocks_of_interleaved_joints() {
        // Joints {0, 2, 5} and {1, 3, 4, 6}: no block is consecutive.
        let n = 7;
        let first = [true, false, true, false, false, true, false];
        let m = DMatrix::from_fn(n, n, |i, j| {
            if first[i] != first[j] {
                0.0
            } else if i == j {
                3.0 + i as f64
            } else {
                0.4 / (1.0 + (i + j) as f64)
            }
        });
        let mut w = SpdInverse::new(vec![vec![0, 2, 5], vec![1, 3, 4, 6]]);
        let mut out = vec![f64::NAN; n * n];
        assert!(w.invert(m.as_slice(), n, &mut out));
        let inv = DMatrix::from_column_slice(n, n, &out);
        let err = (&m * &inv - DMatrix::identity(n, n)).abs().max();
        assert!(err < 1e-12, "|M M^-1 - I| = {err:e}");
    }

    #[test]
    fn indefinite_is_refused() {
        let mut m = DMatrix::identity(4, 4);
        m[(2, 2)] = -1.0;
        let mut w = SpdInverse::new(vec![(0..4).collect()]);
        let mut out = vec![0.0; 16];
        assert!(!w.invert(m.as_slice(), 4, &mut out));
    }
}
