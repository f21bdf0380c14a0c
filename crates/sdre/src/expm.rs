//! Matrix exponential by scaling and squaring with Padé approximants
//! (N. J. Higham, "The scaling and squaring method for the matrix exponential
//! revisited", SIAM J. Matrix Anal. Appl. 26(4), 2005, Algorithm 2.3).
//!
//! The degree m in {3, 5, 7, 9, 13} is the smallest whose `theta_m` bounds
//! `||A||_1`; otherwise `A` is scaled by `2^-s` so that `||A/2^s||_1 <= theta_13`,
//! the [13/13] approximant is evaluated and squared `s` times. The
//! `theta_m` and coefficients are those of Higham's Table 2.3 and eq. (2.4)
//! (backward error at most the unit roundoff in exact arithmetic).
//! Used for `Y = expm(A_cl (t_f - t))` in the finite-horizon gain (eq. 10).

#![allow(non_snake_case)]

use crate::checks::{check_finite, check_shape};
use crate::decoupling::Blocks;
use crate::dense::{add_scaled, gemm, lu_factor, lu_solve, norm1_slice, Op};
use crate::dims::{Mat, StateAlloc, StateDim};
use crate::error::{Result, SdreError};
use nalgebra::{DMatrix, DefaultAllocator, Dyn, OVector};

const THETA: [(usize, f64); 5] = [
    (3, 1.495_585_217_958_292e-2),
    (5, 2.539_398_330_063_23e-1),
    (7, 9.504_178_996_162_932e-1),
    (9, 2.097_847_961_257_068),
    (13, 5.371_920_351_148_152),
];

const B3: [f64; 4] = [120.0, 60.0, 12.0, 1.0];
const B5: [f64; 6] = [30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0];
const B7: [f64; 8] = [
    17297280.0, 8648640.0, 1995840.0, 277200.0, 25200.0, 1512.0, 56.0, 1.0,
];
const B9: [f64; 10] = [
    17643225600.0,
    8821612800.0,
    2075673600.0,
    302702400.0,
    30270240.0,
    2162160.0,
    110880.0,
    3960.0,
    90.0,
    1.0,
];
const B13: [f64; 14] = [
    64764752532480000.0,
    32382376266240000.0,
    7771770303897600.0,
    1187353796428800.0,
    129060195264000.0,
    10559470521600.0,
    670442572800.0,
    33522128640.0,
    1323241920.0,
    40840800.0,
    960960.0,
    16380.0,
    182.0,
    1.0,
];

/// `c = a b` for square column-major slices; with `qt` both factors are upper
/// quasi-triangular with the same 2x2-block structure (no two consecutive
/// non-zero subdiagonal entries), so the product is too and only
/// `a[i, k] b[k, j]` with `i - 1 <= k <= j + 1` contribute.
fn prod(qt: bool, c: &mut [f64], a: &[f64], b: &[f64], n: usize) {
    if !qt {
        gemm(c, 0.0, 1.0, a, Op::N, b, Op::N, n);
        return;
    }
    // The Scout's sizes: a fixed-size kernel that skips the structurally
    // zero columns (about three times faster than the general loop at 6).
    if !crate::dense::qt_mul(c, a, b, n) {
        qt_prod(c, a, b, n);
    }
}

#[inline(always)]
fn qt_prod(c: &mut [f64], a: &[f64], b: &[f64], n: usize) {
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

/// `x = c0 y0 + c1 y1 + c2 y2` in one pass.
fn combine3<D: StateDim>(x: &mut Mat<D>, c: [f64; 3], y: [&Mat<D>; 3])
where
    DefaultAllocator: StateAlloc<D>,
{
    let [y0, y1, y2] = y.map(|m| m.as_slice());
    for (i, v) in x.as_mut_slice().iter_mut().enumerate() {
        *v = c[0] * y0[i] + c[1] * y1[i] + c[2] * y2[i];
    }
}

/// `x += c0 y0 + c1 y1 + c2 y2` in one pass.
fn add3<D: StateDim>(x: &mut Mat<D>, c: [f64; 3], y: [&Mat<D>; 3])
where
    DefaultAllocator: StateAlloc<D>,
{
    let [y0, y1, y2] = y.map(|m| m.as_slice());
    for (i, v) in x.as_mut_slice().iter_mut().enumerate() {
        *v += c[0] * y0[i] + c[1] * y1[i] + c[2] * y2[i];
    }
}

/// Scratch for [`expm`]; keep one per control loop to avoid re-creating it.
#[derive(Clone, Debug)]
pub struct Expm<D: StateDim>
where
    DefaultAllocator: StateAlloc<D>,
{
    a: Mat<D>,
    a2: Mat<D>,
    a4: Mat<D>,
    a6: Mat<D>,
    u: Mat<D>,
    v: Mat<D>,
    t: Mat<D>,
    piv: OVector<usize, D>,
    /// Number of squarings of the last call (for inspection).
    pub last_squarings: u32,
    /// Padé degree of the last call.
    pub last_degree: usize,
    /// Workspaces of the independent blocks of a block-diagonal (after a
    /// permutation) argument: `exp` of such a matrix is the block diagonal
    /// of the blocks' exponentials, each scaled for its own norm.
    split: Option<Blocks<Sub>>,
}

#[derive(Clone, Debug)]
struct Sub {
    expm: Expm<Dyn>,
    a: DMatrix<f64>,
    out: DMatrix<f64>,
}

impl Sub {
    /// The workspace of a `k x k` block (which does not split again).
    fn new(k: usize) -> Self {
        let mut expm = Expm::<Dyn>::new(k);
        expm.split = None;
        Sub {
            expm,
            a: DMatrix::zeros(k, k),
            out: DMatrix::zeros(k, k),
        }
    }
}

impl<D: StateDim> Expm<D>
where
    DefaultAllocator: StateAlloc<D>,
{
    /// Workspace for `n x n` matrices (`n` is ignored for fixed `D`).
    pub fn new(n: usize) -> Self {
        let n = D::try_to_usize().unwrap_or(n);
        let z = Mat::<D>::zeros_generic(D::from_usize(n), D::from_usize(n));
        Self {
            a: z.clone(),
            a2: z.clone(),
            a4: z.clone(),
            a6: z.clone(),
            u: z.clone(),
            v: z.clone(),
            t: z,
            piv: OVector::<usize, D>::from_element_generic(D::from_usize(n), nalgebra::U1, 0),
            last_squarings: 0,
            last_degree: 0,
            split: (n > 1).then(|| Blocks::new(n)),
        }
    }

    /// `out = exp(scale * A)`. A block-diagonal `A` (after a permutation:
    /// independent subsystems, `decoupling.rs`) is exponentiated block by
    /// block; `last_squarings` and `last_degree` are then the largest.
    pub fn compute(&mut self, A: &Mat<D>, scale: f64, out: &mut Mat<D>) -> Result<()> {
        let n = A.nrows();
        check_shape("A", A, n, n)?;
        check_shape("out", out, n, n)?;
        check_shape("workspace", &self.a, n, n)?;
        if let Some(split) = self.split.as_mut() {
            let several = split.split(
                &[A.as_slice()],
                |sub: &Sub| sub.a.nrows(),
                |k| Ok::<_, SdreError>(Sub::new(k)),
            )?;
            if several {
                check_finite("A", A)?;
                if !scale.is_finite() {
                    return Err(SdreError::NonFinite { name: "scale" });
                }
                for x in out.iter_mut() {
                    *x = 0.0;
                }
                let (mut sq, mut deg) = (0, 0);
                for c in 0..split.count() {
                    let (part, sub) = split.block_mut(c);
                    part.gather(c, A.as_slice(), sub.a.as_mut_slice());
                    sub.expm.compute_impl(&sub.a, scale, &mut sub.out, false)?;
                    part.scatter(c, sub.out.as_slice(), out.as_mut_slice());
                    sq = sq.max(sub.expm.last_squarings);
                    deg = deg.max(sub.expm.last_degree);
                }
                self.last_squarings = sq;
                self.last_degree = deg;
                return Ok(());
            }
        }
        self.compute_impl(A, scale, out, false)
    }

    /// `out = exp(scale * A)` from a balanced real Schur factorisation
    /// `A = (D U) T (D U)^-1` (as [`crate::LyapunovSolver`] holds it): the
    /// same scaling and squaring, run on the quasi-triangular `T` with
    /// structured products (about a sixth of the flops of a full product;
    /// at n = 6 and 12 the fixed-size dense kernel, which is faster there),
    /// then
    /// `out = D U exp(scale T) U' D^-1`.
    pub(crate) fn compute_schur(
        &mut self,
        U: &Mat<D>,
        T: &Mat<D>,
        d: &OVector<f64, D>,
        dinv: &OVector<f64, D>,
        scale: f64,
        out: &mut Mat<D>,
    ) -> Result<()> {
        let n = T.nrows();
        self.compute_impl(T, scale, out, true)?;
        gemm(
            self.t.as_mut_slice(),
            0.0,
            1.0,
            U.as_slice(),
            Op::N,
            out.as_slice(),
            Op::N,
            n,
        );
        gemm(
            out.as_mut_slice(),
            0.0,
            1.0,
            self.t.as_slice(),
            Op::N,
            U.as_slice(),
            Op::T,
            n,
        );
        for (j, col) in out.as_mut_slice().chunks_exact_mut(n).enumerate() {
            for (i, x) in col.iter_mut().enumerate() {
                *x *= d[i] * dinv[j];
            }
        }
        if !out.iter().all(|x| x.is_finite()) {
            return Err(SdreError::NonFinite {
                name: "expm(A) (overflow: ||A|| too large for a growing exponential)",
            });
        }
        Ok(())
    }

    fn compute_impl(&mut self, A: &Mat<D>, scale: f64, out: &mut Mat<D>, qt: bool) -> Result<()> {
        let n = A.nrows();
        check_shape("A", A, n, n)?;
        check_shape("out", out, n, n)?;
        check_shape("workspace", &self.a, n, n)?;
        check_finite("A", A)?;
        if !scale.is_finite() {
            return Err(SdreError::NonFinite { name: "scale" });
        }
        self.a.copy_from(A);
        self.a *= scale;
        let norm = norm1_slice(self.a.as_slice(), n);
        let mut s = 0u32;
        let mut m = 13;
        for &(deg, theta) in THETA.iter() {
            if norm <= theta {
                m = deg;
                break;
            }
        }
        if m == 13 && norm > THETA[4].1 {
            let r = (norm / THETA[4].1).log2().ceil();
            s = r.max(0.0) as u32;
            self.a *= 0.5f64.powi(s as i32);
        }
        self.last_squarings = s;
        self.last_degree = m;
        // powers
        prod(
            qt,
            self.a2.as_mut_slice(),
            self.a.as_slice(),
            self.a.as_slice(),
            n,
        );
        let ident = |x: &mut Mat<D>, c: f64| {
            for i in 0..n {
                x[(i, i)] += c;
            }
        };
        match m {
            13 => {
                prod(
                    qt,
                    self.a4.as_mut_slice(),
                    self.a2.as_slice(),
                    self.a2.as_slice(),
                    n,
                );
                prod(
                    qt,
                    self.a6.as_mut_slice(),
                    self.a4.as_slice(),
                    self.a2.as_slice(),
                    n,
                );
                let b = &B13;
                // t = b13 A6 + b11 A4 + b9 A2 ; u = A6 t + b7 A6 + b5 A4 + b3 A2 + b1 I ; U = A u
                combine3(
                    &mut self.t,
                    [b[13], b[11], b[9]],
                    [&self.a6, &self.a4, &self.a2],
                );
                prod(
                    qt,
                    self.v.as_mut_slice(),
                    self.a6.as_slice(),
                    self.t.as_slice(),
                    n,
                );
                add3(
                    &mut self.v,
                    [b[7], b[5], b[3]],
                    [&self.a6, &self.a4, &self.a2],
                );
                ident(&mut self.v, b[1]);
                prod(
                    qt,
                    self.u.as_mut_slice(),
                    self.a.as_slice(),
                    self.v.as_slice(),
                    n,
                );
                // V = A6 (b12 A6 + b10 A4 + b8 A2) + b6 A6 + b4 A4 + b2 A2 + b0 I
                combine3(
                    &mut self.t,
                    [b[12], b[10], b[8]],
                    [&self.a6, &self.a4, &self.a2],
                );
                prod(
                    qt,
                    self.v.as_mut_slice(),
                    self.a6.as_slice(),
                    self.t.as_slice(),
                    n,
                );
                add3(
                    &mut self.v,
                    [b[6], b[4], b[2]],
                    [&self.a6, &self.a4, &self.a2],
                );
                ident(&mut self.v, b[0]);
            }
            _ => {
                let b: &[f64] = match m {
                    3 => &B3,
                    5 => &B5,
                    7 => &B7,
                    _ => &B9,
                };
                // Powers A2, A4, A6, A8 as needed; odd part t, even part v.
                self.t.fill(0.0);
                ident(&mut self.t, b[1]);
                self.v.fill(0.0);
                ident(&mut self.v, b[0]);
                add_scaled(&mut self.t, b[3], &self.a2);
                add_scaled(&mut self.v, b[2], &self.a2);
                if m >= 5 {
                    prod(
                        qt,
                        self.a4.as_mut_slice(),
                        self.a2.as_slice(),
                        self.a2.as_slice(),
                        n,
                    );
                    add_scaled(&mut self.t, b[5], &self.a4);
                    add_scaled(&mut self.v, b[4], &self.a4);
                }
                if m >= 7 {
                    prod(
                        qt,
                        self.a6.as_mut_slice(),
                        self.a4.as_slice(),
                        self.a2.as_slice(),
                        n,
                    );
                    add_scaled(&mut self.t, b[7], &self.a6);
                    add_scaled(&mut self.v, b[6], &self.a6);
                }
                if m >= 9 {
                    // A8 into u (temporarily)
                    prod(
                        qt,
                        self.u.as_mut_slice(),
                        self.a4.as_slice(),
                        self.a4.as_slice(),
                        n,
                    );
                    add_scaled(&mut self.t, b[9], &self.u);
                    add_scaled(&mut self.v, b[8], &self.u);
                }
                prod(
                    qt,
                    self.u.as_mut_slice(),
                    self.a.as_slice(),
                    self.t.as_slice(),
                    n,
                );
            }
        }
        // Solve (V - U) R = (V + U)
        for ((t, o), (v, u)) in self
            .t
            .as_mut_slice()
            .iter_mut()
            .zip(out.as_mut_slice())
            .zip(self.v.as_slice().iter().zip(self.u.as_slice()))
        {
            *t = v - u;
            *o = v + u;
        }
        let (umin, umax) = lu_factor(self.t.as_mut_slice(), self.piv.as_mut_slice(), n);
        if umin == 0.0 || umin < f64::EPSILON * umax * 1e-3 {
            return Err(SdreError::IllConditioned {
                what: "Padé denominator V - U",
                rcond: umin / umax.max(f64::MIN_POSITIVE),
            });
        }
        lu_solve(
            self.t.as_slice(),
            self.piv.as_slice(),
            out.as_mut_slice(),
            n,
            n,
        );
        // Squarings, alternating between `out` and `t` (one copy at most).
        for k in 0..s {
            if k % 2 == 0 {
                prod(qt, self.t.as_mut_slice(), out.as_slice(), out.as_slice(), n);
            } else {
                prod(
                    qt,
                    out.as_mut_slice(),
                    self.t.as_slice(),
                    self.t.as_slice(),
                    n,
                );
            }
        }
        if s % 2 == 1 {
            out.copy_from(&self.t);
        }
        if !out.iter().all(|x| x.is_finite()) {
            return Err(SdreError::NonFinite {
                name: "expm(A) (overflow: ||A|| too large for a growing exponential)",
            });
        }
        Ok(())
    }
}

/// `exp(A)` (allocating convenience form of [`Expm::compute`]).
pub fn expm<D: StateDim>(A: &Mat<D>) -> Result<Mat<D>>
where
    DefaultAllocator: StateAlloc<D>,
{
    let n = A.nrows();
    check_shape("A", A, n, n)?;
    let mut w = Expm::<D>::new(n);
    let mut out = A.clone();
    w.compute(A, 1.0, &mut out)?;
    Ok(out)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::lyapunov::LyapunovSolver;
    use nalgebra::{DMatrix, SMatrix};

    /// The Schur path (quasi-triangular scaling and squaring, then the
    /// similarity back) against the full-matrix path, on matrices with
    /// complex pairs, a stiff spread, and a derogatory (repeated) spectrum.
    #[test]
    fn schur_path_matches_full_path() {
        let n = 8;
        let mut cases: Vec<DMatrix<f64>> = Vec::new();
        cases.push(DMatrix::from_fn(n, n, |i, j| {
            ((((i * 7 + j * 13) % 11) as f64) - 5.0) / 4.0 - if i == j { 3.0 } else { 0.0 }
        }));
        // stiff: poles from -1 to -1e5, coupled
        cases.push(DMatrix::from_fn(n, n, |i, j| {
            if i == j {
                -(10f64.powf(5.0 * i as f64 / (n - 1) as f64))
            } else if j > i {
                (((i + 2 * j) % 5) as f64 - 2.0) * 10.0
            } else {
                0.01 * (((i * j) % 3) as f64)
            }
        }));
        // derogatory: two identical 4x4 blocks rotated by an orthogonal matrix
        let b = DMatrix::from_fn(4, 4, |i, j| (((i * 3 + j * 5) % 7) as f64 - 3.0) / 2.0);
        let mut m = DMatrix::zeros(n, n);
        m.view_mut((0, 0), (4, 4)).copy_from(&b);
        m.view_mut((4, 4), (4, 4)).copy_from(&b);
        let q = DMatrix::from_fn(n, n, |i, j| (((i * 5 + j * 11) % 13) as f64 - 6.0) / 6.0)
            .qr()
            .q();
        cases.push(q.transpose() * m * &q);
        for a in cases {
            let mut lyap = LyapunovSolver::new(&a).unwrap();
            let (u, t, d, di) = lyap.balanced_schur();
            let mut w = Expm::<nalgebra::Dyn>::new(n);
            for scale in [1e-4, 1e-2, 1.0, 6.0] {
                let mut full = a.clone();
                w.compute(&a, scale, &mut full).unwrap();
                let mut via = a.clone();
                w.compute_schur(u, t, d, di, scale, &mut via).unwrap();
                let err = (&via - &full).norm() / full.norm().max(1e-300);
                assert!(err < 1e-11, "scale {scale}: relative difference {err:e}");
            }
        }
        // Fixed size, stack storage.
        let a = SMatrix::<f64, 3, 3>::new(-1.0, 2.0, 0.0, -2.0, -1.0, 0.5, 0.0, 0.0, -3.0);
        let mut lyap = LyapunovSolver::new(&a).unwrap();
        let (u, t, d, di) = lyap.balanced_schur();
        let mut w = Expm::<nalgebra::U3>::new(3);
        let mut full = a;
        let mut via = a;
        w.compute(&a, 0.7, &mut full).unwrap();
        w.compute_schur(u, t, d, di, 0.7, &mut via).unwrap();
        assert!((via - full).norm() < 1e-14 * full.norm());
    }
}
