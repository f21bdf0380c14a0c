//! Matrix exponential by scaling and squaring with Padé approximants:
//! A. H. Al-Mohy and N. J. Higham, "A new scaling and squaring algorithm
//! for the matrix exponential", SIAM J. Matrix Anal. Appl. 31(3), 2009,
//! Algorithm 5.1 (the degrees, coefficients and `theta_m` of N. J. Higham,
//! SIAM J. Matrix Anal. Appl. 26(4), 2005).
//!
//! * **Degree and scaling** from `d_k = ||A^k||_1^(1/k)` rather than
//!   `||A||_1`: the [m/m] approximant's backward error is bounded in terms of
//!   `max(d_j, d_k)` for consecutive even powers, which for a non-normal
//!   matrix is far below `||A||_1` (Moler's example: 2e10 against about
//!   1e4), so far fewer squarings are needed; each squaring of a non-normal
//!   matrix amplifies rounding error. The norms are exact: the powers
//!   `A^2, A^4, A^6` are the Padé polynomial's own terms, and `A^8`, `A^10`
//!   are one product (`2 n^3` flops) each, formed only when they can change
//!   the choice; a block 1-norm estimate (Higham and Tisseur 2000, two
//!   columns, four to five iterations) of `A^8` applies it to about 16
//!   vector pairs, some `300 n^2` flops, so exact norms are cheaper below
//!   n of about 150 (SciPy switches to the estimate at n = 400).
//! * **Overscaling correction** `ell(A, m)`: when `|c_{2m+1}| || |A|^{2m+1} ||_1 / ||A||_1`
//!   exceeds the unit roundoff (the leading term of the backward error with
//!   `|A|` in place of `A`), `ell` more squarings are taken.
//! * **Balancing** of a full matrix that needs squarings (`||A||_1 >
//!   theta_13`): `A = D A_b D^-1` with `D` diagonal powers of 2
//!   (`balance.rs`, exact), kept when it lowers the Frobenius norm (what
//!   it is built to lower) and at most doubles the 1-norm (at most one
//!   more squaring by the norm alone), and `exp(A) = D exp(A_b) D^-1`.
//!   With squarings to follow, the approximant is formed as
//!   `I + 2 (V - U)^-1 U` (see `compute_impl`). A closed loop with fast
//!   poles has rows of very different sizes; unbalanced, the LU solve of
//!   the Padé quotient leaves an error that the squarings amplify (the
//!   coupled closed loops of `py/bench/bench_dense.py`: a relative error 5
//!   to 8 times SciPy's at every size; balanced, 2 to 3 times; with the
//!   `I + 2 (V - U)^-1 U` form as well, SciPy's).
//! * **Triangular input** (upper or lower, detected; the quasi-triangular
//!   real Schur factor of [`Expm::compute_schur`]): structured products, and
//!   after the approximant and every squaring the diagonal, the 2x2
//!   diagonal blocks and the superdiagonal between 1x1 blocks are replaced
//!   by their closed forms (Code Fragment 2.1, `expm_triangular.rs`), so
//!   the diagonal of `exp(T)` is `exp(t_ii)` to the last bit. A diagonal
//!   matrix is exponentiated entrywise.
//!
//! Used for `Y = expm(A_cl (t_f - t))` in the finite-horizon gain (eq. 10).

#![allow(non_snake_case)]

use crate::balance::balance;
use crate::blas1::{add_scaled, dot, fro, norm1_slice};
use crate::checks::{check_finite, check_shape};
use crate::decoupling::Blocks;
use crate::dims::{Mat, StateAlloc, StateDim, Vect};
use crate::error::{Result, SdreError};
use crate::expm_triangular::exact_entries;
use crate::gemm::{gemm, quasi_triangular_mul, Accum, Op};
use crate::lu::{lu_factor, lu_solve};
use nalgebra::{DMatrix, DefaultAllocator, Dyn, OVector};

/// Padé degrees, in the order of [`LOG2_THETA`] and [`LOG2_COEFF`].
const DEGREES: [usize; 5] = [3, 5, 7, 9, 13];

/// `theta_m`: the [m/m] approximant's backward error is at most the unit
/// roundoff for `max(d_j, d_k) <= theta_m` (Higham 2005, Table 2.3;
/// Al-Mohy and Higham 2009 take `theta_13 = 4.25` in Algorithm 5.1).
#[cfg(test)]
const THETA: [f64; 5] = [
    1.495_585_217_958_292e-2,
    2.539_398_330_063_23e-1,
    9.504_178_996_162_932e-1,
    2.097_847_961_257_068,
    4.25,
];

/// `log2(theta_m)`: the tests run on `log2 d_k = log2 ||A^k||_1 / k`.
const LOG2_THETA: [f64; 5] = [
    -6.063_146_072_682_144,
    -1.977_441_380_983_778,
    -0.073_366_087_616_019_1,
    1.068_910_124_298_094,
    2.087_462_841_250_34,
];

/// `log2(u / |c_{2m+1}|)` with `u = 2^-53` and `c_{2m+1} = (m!)^2 / ((2m)! (2m+1)!)`,
/// the leading coefficient of the backward error's series; `1 / |c_{2m+1}|`
/// is 100800, 10059033600, 4487938430976000, 5914384781877411840000 and
/// 113250775606021113483283660800000000 (checked against the factorials in
/// a unit test).
const LOG2_COEFF: [f64; 5] = [
    -36.378_863_886_725_355,
    -19.772_227_343_145_836,
    -1.005_025_692_617_835,
    19.324_718_098_934_95,
    63.447_004_251_763_005,
];

/// Norm above which `A` is first scaled down, so that the powers up to
/// `A^10` cannot overflow.
const MAX_UNSCALED_NORM: f64 = 1e30;

/// Range kept by the row vector of the overscaling test.
const RESCALE_BELOW: f64 = 6.223_015_277_861_142e-61; // 2^-200
const RESCALE_ABOVE: f64 = 1.606_938_044_258_990_3e60; // 2^200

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

/// `c = a b`; with `qt` both factors are upper quasi-triangular with the
/// same 2x2-block structure, and so is the product (see
/// [`quasi_triangular_mul`], which skips the structurally zero entries).
fn prod<D: StateDim>(qt: bool, c: &mut Mat<D>, a: &Mat<D>, b: &Mat<D>)
where
    DefaultAllocator: StateAlloc<D>,
{
    if qt {
        quasi_triangular_mul(c, a, b);
    } else {
        gemm(c, Accum::Replace, a, Op::N, b, Op::N, 1.0);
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
    /// Diagonal of the balancing `D` (powers of 2).
    d: OVector<f64, D>,
    /// `1' |A|^p / 2^abs_log2` (largest entry 1) for the overscaling test.
    w: Vect<D>,
    wt: Vect<D>,
    abs_p: usize,
    abs_log2: f64,
    abs_started: bool,
    /// Number of squarings of the last call (for inspection).
    pub last_squarings: u32,
    /// Padé degree of the last call (0: a diagonal matrix, exponentiated
    /// entrywise).
    pub last_degree: usize,
    /// Workspaces of the independent blocks of a block-diagonal (after a
    /// permutation) argument: `exp` of such a matrix is the block diagonal
    /// of the blocks' exponentials, each scaled for its own norm.
    split: Option<Blocks<Subsystem>>,
}

/// The exponential workspace of one independent block, with its argument
/// and result buffers.
#[derive(Clone, Debug)]
struct Subsystem {
    expm: Expm<Dyn>,
    a: DMatrix<f64>,
    out: DMatrix<f64>,
}

impl Subsystem {
    /// The workspace of a `k x k` block (which does not split again).
    fn new(k: usize) -> Self {
        let mut expm = Expm::<Dyn>::new(k);
        expm.split = None;
        Subsystem {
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
            d: OVector::<f64, D>::from_element_generic(D::from_usize(n), nalgebra::U1, 1.0),
            w: Vect::<D>::zeros_generic(D::from_usize(n), nalgebra::U1),
            wt: Vect::<D>::zeros_generic(D::from_usize(n), nalgebra::U1),
            abs_p: 0,
            abs_log2: 0.0,
            abs_started: false,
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
                |sub: &Subsystem| sub.a.nrows(),
                |k| Ok::<_, SdreError>(Subsystem::new(k)),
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
    /// at n = 6 and 12 the fixed-size dense kernel, which is faster there)
    /// and the closed-form diagonal blocks and superdiagonal of `exp(T)`,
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
        gemm(&mut self.t, Accum::Replace, U, Op::N, out, Op::N, 1.0);
        gemm(out, Accum::Replace, &self.t, Op::N, U, Op::T, 1.0);
        for (j, col) in out.as_mut_slice().chunks_exact_mut(n).enumerate() {
            for (i, x) in col.iter_mut().enumerate() {
                *x *= d[i] * dinv[j];
            }
        }
        finite_result(out)
    }

    /// `out = exp(scale A)` for one block: Al-Mohy and Higham (2009),
    /// Algorithm 5.1, with Code Fragment 2.1 on (quasi-)triangular input.
    /// `quasi`: `A` is known to be upper quasi-triangular (a real Schur
    /// factor); otherwise the structure is detected.
    fn compute_impl(
        &mut self,
        A: &Mat<D>,
        scale: f64,
        out: &mut Mat<D>,
        quasi: bool,
    ) -> Result<()> {
        let n = A.nrows();
        check_shape("A", A, n, n)?;
        check_shape("out", out, n, n)?;
        check_shape("workspace", &self.a, n, n)?;
        check_finite("A", A)?;
        if !scale.is_finite() {
            return Err(SdreError::NonFinite { name: "scale" });
        }
        for (x, a) in self.a.as_mut_slice().iter_mut().zip(A.as_slice()) {
            *x = a * scale;
        }
        let shape = if quasi {
            Structure::Upper
        } else {
            structure(self.a.as_slice(), n)
        };
        if shape == Structure::Diagonal {
            out.fill(0.0);
            for i in 0..n {
                out[(i, i)] = self.a[(i, i)].exp();
            }
            self.last_degree = 0;
            self.last_squarings = 0;
            return finite_result(out);
        }
        if shape == Structure::Lower {
            transpose_in_place(self.a.as_mut_slice(), n);
        }
        // Structured products for (quasi-)triangular input.
        let qt = shape != Structure::General;

        // Powers up to A^10 must not overflow: a matrix of norm above 1e30
        // is first scaled to that norm (those squarings would be needed
        // anyway unless A is extremely non-normal).
        let mut norm = norm1_slice(self.a.as_slice(), n);
        if !norm.is_finite() {
            return Err(SdreError::NonFinite {
                name: "scale * A (overflow)",
            });
        }
        let mut s0 = 0u32;
        if norm > MAX_UNSCALED_NORM {
            s0 = (norm / MAX_UNSCALED_NORM).log2().ceil() as u32;
            self.a *= 0.5f64.powi(s0 as i32);
            norm = norm1_slice(self.a.as_slice(), n);
        }
        // Balancing, for a full matrix that needs squarings by its norm.
        let mut balanced = false;
        if shape == Structure::General && norm.log2() > LOG2_THETA[4] {
            self.t.copy_from(&self.a);
            balance(&mut self.t, &mut self.d);
            let norm_b = norm1_slice(self.t.as_slice(), n);
            if fro(self.t.as_slice()) < fro(self.a.as_slice()) && norm_b <= 2.0 * norm {
                std::mem::swap(&mut self.a, &mut self.t);
                norm = norm_b;
                balanced = true;
            }
        }
        let log2_norm = norm.log2();
        prod(qt, &mut self.a2, &self.a, &self.a);
        let mut pn = PowerNorms {
            l1: log2_norm,
            ..PowerNorms::default()
        };
        self.abs_started = false;

        // Degree and scaling (Algorithm 5.1): the smallest m whose theta_m
        // bounds eta = max(d_j, d_k), d_k = ||A^k||_1^(1/k), and whose
        // overscaling correction ell(A, m) is zero. A d_k is exact once its
        // power's norm is taken (each power is needed by the next degree
        // anyway) and an upper bound from lower powers before that. When
        // ||A||_1 <= theta_m itself, both tests pass without any norm
        // (d_k <= ||A||_1, and theta_m is below ell's threshold).
        let mut s = 0u32;
        let m = 'pick: {
            if log2_norm <= LOG2_THETA[0] {
                break 'pick 3;
            }
            self.norm2(&mut pn, n);
            if pn.d4().max(pn.d6()) <= LOG2_THETA[0] && self.ell(0, log2_norm, 0.0, n) == 0 {
                break 'pick 3;
            }
            self.form4(&mut pn, qt);
            if log2_norm <= LOG2_THETA[1] {
                break 'pick 5;
            }
            self.norm4(&mut pn, n);
            if pn.d4() <= LOG2_THETA[1] && pn.d6() > LOG2_THETA[1] {
                self.form6(&mut pn, qt);
                self.norm6(&mut pn, n);
            }
            if pn.d4().max(pn.d6()) <= LOG2_THETA[1] && self.ell(1, log2_norm, 0.0, n) == 0 {
                break 'pick 5;
            }
            self.form6(&mut pn, qt);
            if log2_norm <= LOG2_THETA[2] {
                break 'pick 7;
            }
            self.norm6(&mut pn, n);
            if pn.d6() <= LOG2_THETA[3] && pn.d8() > LOG2_THETA[2] {
                self.form8(&mut pn, qt, n);
            }
            if pn.d6().max(pn.d8()) <= LOG2_THETA[2] && self.ell(2, log2_norm, 0.0, n) == 0 {
                break 'pick 7;
            }
            if log2_norm <= LOG2_THETA[3]
                || (pn.d6().max(pn.d8()) <= LOG2_THETA[3] && self.ell(3, log2_norm, 0.0, n) == 0)
            {
                self.form8(&mut pn, qt, n);
                break 'pick 9;
            }
            // m = 13: s from eta_5 = min(max(d6, d8), max(d8, d10)).
            if log2_norm <= LOG2_THETA[4] {
                break 'pick 13;
            }
            let squarings = |log2_eta: f64| (log2_eta - LOG2_THETA[4]).ceil().max(0.0);
            // A^8 (a product for its norm only) when d8's bound decides s
            // and a d8 continuing the trend d4 -> d6 would lower it; with
            // the bound the choice is conservative (never too few
            // squarings), at worst one more than with the exact d8.
            let trend = pn.d6() + (pn.d6() - pn.d4()).min(0.0);
            if pn.d8() > pn.d6() && squarings(pn.d8()) > squarings(trend) {
                self.form8(&mut pn, qt, n);
            }
            let eta3 = pn.d6().max(pn.d8());
            // d10 can only lower s when d6 > d8.
            if squarings(pn.d8()) < squarings(eta3) {
                self.form10(&mut pn, qt, n);
            }
            let s13 = squarings(eta3.min(pn.d8().max(pn.d10())));
            s = s13 as u32 + self.ell(4, log2_norm, s13, n);
            break 'pick 13;
        };
        let total = s0 + s;
        self.last_squarings = total;
        self.last_degree = m;

        if s > 0 {
            // A / 2^s and its powers (exact scalings by powers of 2).
            scale_by(&mut self.a, 0.5f64.powi(s as i32));
            if 6 * s <= 1000 {
                scale_by(&mut self.a2, 0.25f64.powi(s as i32));
                scale_by(&mut self.a4, 0.0625f64.powi(s as i32));
                scale_by(&mut self.a6, 0.015625f64.powi(s as i32));
            } else {
                prod(qt, &mut self.a2, &self.a, &self.a);
                prod(qt, &mut self.a4, &self.a2, &self.a2);
                prod(qt, &mut self.a6, &self.a4, &self.a2);
            }
        }
        self.pade(m, qt, n);
        // r_m = (V - U)^-1 (V + U), before squarings of a full or triangular
        // matrix as I + 2 (V - U)^-1 U (the identity added exactly after
        // the solve: on the coupled closed loops of the module notes half
        // the error of the quotient, once squared). The real Schur path
        // keeps the quotient (the finite-horizon gain's answers).
        let two_u = s > 0 && !quasi;
        for ((t, o), (v, u)) in self
            .t
            .as_mut_slice()
            .iter_mut()
            .zip(out.as_mut_slice())
            .zip(self.v.as_slice().iter().zip(self.u.as_slice()))
        {
            *t = v - u;
            *o = if two_u { *u } else { v + u };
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
        if two_u {
            out.as_mut_slice().iter_mut().for_each(|x| *x *= 2.0);
            for i in 0..n {
                out[(i, i)] += 1.0;
            }
        }
        // exp(2^-i A) for i = total .. 0, each with its closed-form entries
        // (Code Fragment 2.1) on triangular input; squarings alternate
        // between `out` and `t` (one copy at most).
        // Every level for a triangular argument; for the real Schur factor
        // (the finite-horizon gain, where the gain's accuracy does not need
        // it) only the final exp(T), since the replacement at each of its
        // 15-20 squarings would cost about an eighth of the gain's time.
        let every_level = qt && !quasi;
        if every_level {
            exact_entries(out.as_mut_slice(), self.a.as_slice(), n, 1.0);
        }
        let mut level_scale = 1.0f64;
        for k in 0..total {
            level_scale *= 2.0;
            let x = if k % 2 == 0 {
                prod(qt, &mut self.t, out, out);
                self.t.as_mut_slice()
            } else {
                prod(qt, out, &self.t, &self.t);
                out.as_mut_slice()
            };
            if every_level && level_scale.is_finite() {
                exact_entries(x, self.a.as_slice(), n, level_scale);
            }
        }
        if quasi && level_scale.is_finite() {
            let x = if total % 2 == 1 {
                self.t.as_mut_slice()
            } else {
                out.as_mut_slice()
            };
            exact_entries(x, self.a.as_slice(), n, level_scale);
        }
        if total % 2 == 1 {
            out.copy_from(&self.t);
        }
        if balanced {
            // exp(A) = D exp(A_b) D^-1 (exact: powers of 2).
            for (col, &dj) in out.as_mut_slice().chunks_exact_mut(n).zip(self.d.iter()) {
                let dj_inv = 1.0 / dj;
                for (x, &di) in col.iter_mut().zip(self.d.iter()) {
                    *x *= di * dj_inv;
                }
            }
        }
        if shape == Structure::Lower {
            transpose_in_place(out.as_mut_slice(), n);
        }
        finite_result(out)
    }

    /// `log2 ||A^2||_1` unless known.
    fn norm2(&mut self, pn: &mut PowerNorms, n: usize) {
        if pn.l2.is_none() {
            pn.l2 = Some(norm1_slice(self.a2.as_slice(), n).log2());
        }
    }

    /// `A^4` into `a4` unless formed.
    fn form4(&mut self, pn: &mut PowerNorms, qt: bool) {
        if !pn.have4 {
            prod(qt, &mut self.a4, &self.a2, &self.a2);
            pn.have4 = true;
        }
    }

    /// `log2 ||A^4||_1` (`A^4` formed).
    fn norm4(&mut self, pn: &mut PowerNorms, n: usize) {
        self.norm2(pn, n);
        if pn.l4.is_none() {
            pn.l4 = Some(norm1_slice(self.a4.as_slice(), n).log2());
        }
    }

    /// `A^6` into `a6` unless formed.
    fn form6(&mut self, pn: &mut PowerNorms, qt: bool) {
        self.form4(pn, qt);
        if !pn.have6 {
            prod(qt, &mut self.a6, &self.a4, &self.a2);
            pn.have6 = true;
        }
    }

    /// `log2 ||A^6||_1` (`A^6` formed).
    fn norm6(&mut self, pn: &mut PowerNorms, n: usize) {
        self.norm4(pn, n);
        if pn.l6.is_none() {
            pn.l6 = Some(norm1_slice(self.a6.as_slice(), n).log2());
        }
    }

    /// `A^8` into `u` (the Padé-9 term; for m = 13 only its norm) and its
    /// norm unless formed.
    fn form8(&mut self, pn: &mut PowerNorms, qt: bool, n: usize) {
        self.form4(pn, qt);
        if pn.l8.is_none() {
            prod(qt, &mut self.u, &self.a4, &self.a4);
            pn.l8 = Some(norm1_slice(self.u.as_slice(), n).log2());
        }
    }

    /// `A^10` into `v` (only its norm is used) unless formed.
    fn form10(&mut self, pn: &mut PowerNorms, qt: bool, n: usize) {
        self.form6(pn, qt);
        self.norm6(pn, n);
        if pn.l10.is_none() {
            prod(qt, &mut self.v, &self.a4, &self.a6);
            pn.l10 = Some(norm1_slice(self.v.as_slice(), n).log2());
        }
    }

    /// Starts the row vector `w' = 1' |A|^p` at `p = 0`, with `|A|` in `t`
    /// (free until the Padé sums).
    fn abs_power_start(&mut self, n: usize) {
        for (t, a) in self.t.as_mut_slice().iter_mut().zip(self.a.as_slice()) {
            *t = a.abs();
        }
        self.w.as_mut_slice()[..n].fill(1.0);
        self.abs_p = 0;
        self.abs_log2 = 0.0;
        self.abs_started = true;
    }

    /// `log2 || |A|^p ||_1` (exact: for a non-negative matrix the 1-norm is
    /// the largest entry of `1' |A|^p`), advancing `w` by products with
    /// `|A|` (held in `t`) from the last `p` asked for. `w` is rescaled by
    /// a power of 2 when it leaves `[2^-200, 2^200]`, so nothing overflows;
    /// `-inf` when the power is zero (nilpotent `|A|`).
    fn abs_power_log2(&mut self, p: usize, n: usize) -> f64 {
        if !self.abs_started {
            self.abs_power_start(n);
        }
        let abs_a = self.t.as_slice();
        let (w, wt) = (self.w.as_mut_slice(), self.wt.as_mut_slice());
        while self.abs_p < p {
            let mut big = 0.0f64;
            for (j, x) in wt[..n].iter_mut().enumerate() {
                *x = dot(&w[..n], &abs_a[j * n..(j + 1) * n]);
                big = big.max(*x);
            }
            w[..n].copy_from_slice(&wt[..n]);
            self.abs_p += 1;
            if big == 0.0 {
                return f64::NEG_INFINITY;
            }
            if !(RESCALE_BELOW..=RESCALE_ABOVE).contains(&big) {
                let e = big.log2().floor();
                let f = 0.5f64.powi(e as i32);
                w[..n].iter_mut().for_each(|x| *x *= f);
                self.abs_log2 += e;
            }
        }
        let big = w[..n].iter().fold(0.0f64, |m, x| m.max(*x));
        if big == 0.0 {
            f64::NEG_INFINITY
        } else {
            self.abs_log2 + big.log2()
        }
    }

    /// `ell(A, m)` for `m = DEGREES[k]`: the extra squarings that bring
    /// `alpha = |c_{2m+1}| || |A|^{2m+1} ||_1 / ||A||_1` below the unit
    /// roundoff (the overscaling correction of Algorithm 5.1), for
    /// `2^-shift A` (`alpha` scales as `2^(-2m shift)`). Zero without any
    /// product when its bound `|c_{2m+1}| ||A||_1^{2m}` is below `u`.
    fn ell(&mut self, k: usize, log2_norm: f64, shift: f64, n: usize) -> u32 {
        let m = DEGREES[k];
        if 2.0 * m as f64 * (log2_norm - shift) <= LOG2_COEFF[k] {
            return 0;
        }
        let ell = |lp: f64| {
            ((lp - log2_norm - LOG2_COEFF[k]) / (2 * m) as f64 - shift)
                .ceil()
                .max(0.0)
        };
        // Step by step, stopping as soon as the bound
        // || |A|^{2m+1} || <= || |A|^p || ||A||^{2m+1-p} gives ell = 0.
        loop {
            let p = if self.abs_started {
                self.abs_p.max(1)
            } else {
                1
            };
            let lp = self.abs_power_log2(p, n);
            if lp == f64::NEG_INFINITY {
                return 0;
            }
            if p > 2 * m {
                return ell(lp) as u32;
            }
            if ell(lp + (2 * m + 1 - p) as f64 * log2_norm) == 0.0 {
                return 0;
            }
            self.abs_power_log2(p + 1, n);
        }
    }

    /// The Padé numerator and denominator pieces: `u` (odd part, `U`) and
    /// `v` (even part, `V`) of `r_m(A) = (V - U)^-1 (V + U)` from the powers
    /// formed by the degree selection (`A^8` in `u` for m = 9).
    fn pade(&mut self, m: usize, qt: bool, n: usize) {
        let ident = |x: &mut Mat<D>, c: f64| {
            for i in 0..n {
                x[(i, i)] += c;
            }
        };
        if m == 13 {
            let b = &B13;
            // t = b13 A6 + b11 A4 + b9 A2 ; u = A6 t + b7 A6 + b5 A4 + b3 A2 + b1 I ; U = A u
            combine3(
                &mut self.t,
                [b[13], b[11], b[9]],
                [&self.a6, &self.a4, &self.a2],
            );
            prod(qt, &mut self.v, &self.a6, &self.t);
            add3(
                &mut self.v,
                [b[7], b[5], b[3]],
                [&self.a6, &self.a4, &self.a2],
            );
            ident(&mut self.v, b[1]);
            prod(qt, &mut self.u, &self.a, &self.v);
            // V = A6 (b12 A6 + b10 A4 + b8 A2) + b6 A6 + b4 A4 + b2 A2 + b0 I
            combine3(
                &mut self.t,
                [b[12], b[10], b[8]],
                [&self.a6, &self.a4, &self.a2],
            );
            prod(qt, &mut self.v, &self.a6, &self.t);
            add3(
                &mut self.v,
                [b[6], b[4], b[2]],
                [&self.a6, &self.a4, &self.a2],
            );
            ident(&mut self.v, b[0]);
            return;
        }
        let b: &[f64] = match m {
            3 => &B3,
            5 => &B5,
            7 => &B7,
            _ => &B9,
        };
        // Odd part t, even part v.
        self.t.fill(0.0);
        ident(&mut self.t, b[1]);
        self.v.fill(0.0);
        ident(&mut self.v, b[0]);
        add_scaled(&mut self.t, b[3], &self.a2);
        add_scaled(&mut self.v, b[2], &self.a2);
        if m >= 5 {
            add_scaled(&mut self.t, b[5], &self.a4);
            add_scaled(&mut self.v, b[4], &self.a4);
        }
        if m >= 7 {
            add_scaled(&mut self.t, b[7], &self.a6);
            add_scaled(&mut self.v, b[6], &self.a6);
        }
        if m >= 9 {
            add_scaled(&mut self.t, b[9], &self.u);
            add_scaled(&mut self.v, b[8], &self.u);
        }
        prod(qt, &mut self.u, &self.a, &self.t);
    }
}

/// `log2` of the 1-norms of the even powers of `A` formed so far (`None`:
/// not formed) and the `log2 d_k = log2 ||A^k||_1 / k` they give: exact for
/// a formed power, otherwise the bound from submultiplicativity (never
/// below the true value, so the backward-error bound still holds).
#[derive(Default)]
struct PowerNorms {
    l1: f64,
    l2: Option<f64>,
    l4: Option<f64>,
    l6: Option<f64>,
    l8: Option<f64>,
    l10: Option<f64>,
    have4: bool,
    have6: bool,
}

impl PowerNorms {
    fn d2(&self) -> f64 {
        self.l2.map_or(self.l1, |x| x / 2.0)
    }

    fn d4(&self) -> f64 {
        self.l4.map_or(self.d2(), |x| x / 4.0)
    }

    fn d6(&self) -> f64 {
        match (self.l6, self.l4, self.l2) {
            (Some(x), _, _) => x / 6.0,
            (None, Some(l4), Some(l2)) => (l4 + l2) / 6.0,
            _ => self.d2(),
        }
    }

    fn d8(&self) -> f64 {
        if let Some(x) = self.l8 {
            return x / 8.0;
        }
        match (self.l6, self.l2) {
            (Some(l6), Some(l2)) => self.d4().min((l6 + l2) / 8.0),
            _ => self.d4(),
        }
    }

    fn d10(&self) -> f64 {
        if let Some(x) = self.l10 {
            return x / 10.0;
        }
        // ||A^10|| <= ||A^4|| ||A^6||
        let mut d = self.d4().max(self.d6());
        if let (Some(l4), Some(l6)) = (self.l4, self.l6) {
            d = d.min((l4 + l6) / 10.0);
        }
        if let (Some(l8), Some(l2)) = (self.l8, self.l2) {
            d = d.min((l8 + l2) / 10.0);
        }
        d
    }
}

/// Zero pattern of a square matrix, for the closed-form paths.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Structure {
    General,
    Upper,
    Lower,
    Diagonal,
}

/// Whether the strictly lower and/or strictly upper part of `a` is zero.
fn structure(a: &[f64], n: usize) -> Structure {
    let (mut lower_zero, mut upper_zero) = (true, true);
    for j in 0..n {
        let col = &a[j * n..(j + 1) * n];
        upper_zero &= col[..j].iter().all(|x| *x == 0.0);
        lower_zero &= col[j + 1..].iter().all(|x| *x == 0.0);
        if !(upper_zero || lower_zero) {
            return Structure::General;
        }
    }
    match (lower_zero, upper_zero) {
        (true, true) => Structure::Diagonal,
        (true, false) => Structure::Upper,
        (false, true) => Structure::Lower,
        (false, false) => Structure::General,
    }
}

fn scale_by<D: StateDim>(x: &mut Mat<D>, f: f64)
where
    DefaultAllocator: StateAlloc<D>,
{
    x.as_mut_slice().iter_mut().for_each(|v| *v *= f);
}

fn transpose_in_place(a: &mut [f64], n: usize) {
    for j in 0..n {
        for i in j + 1..n {
            a.swap(j * n + i, i * n + j);
        }
    }
}

fn finite_result<D: StateDim>(out: &Mat<D>) -> Result<()>
where
    DefaultAllocator: StateAlloc<D>,
{
    if out.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(SdreError::NonFinite {
            name: "expm(A) (overflow: ||A|| too large for a growing exponential)",
        })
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

    /// `LOG2_COEFF` from its definition, the factorials summed in logs.
    #[test]
    fn backward_error_coefficients() {
        let lf = |k: usize| (1..=k).map(|i| (i as f64).log2()).sum::<f64>();
        for (k, m) in DEGREES.iter().enumerate() {
            let inv_c = lf(2 * m) + lf(2 * m + 1) - 2.0 * lf(*m);
            assert!((LOG2_COEFF[k] - (inv_c - 53.0)).abs() < 1e-12, "m = {m}");
            assert!((LOG2_THETA[k] - THETA[k].log2()).abs() < 1e-15, "m = {m}");
        }
        assert_eq!(RESCALE_BELOW, 2f64.powi(-200));
        assert_eq!(RESCALE_ABOVE, 2f64.powi(200));
    }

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
        // The full path on the stiff case (not triangular, 18 squarings)
        // is accurate to about 3e-11 against a 60-digit reference (mpmath).
        let tols = [1e-11, 1e-10, 1e-11];
        for (a, tol) in cases.into_iter().zip(tols) {
            let mut lyap = LyapunovSolver::new(&a).unwrap();
            let (u, t, d, di) = lyap.balanced_schur();
            let mut w = Expm::<nalgebra::Dyn>::new(n);
            for scale in [1e-4, 1e-2, 1.0, 6.0] {
                let mut full = a.clone();
                w.compute(&a, scale, &mut full).unwrap();
                let mut via = a.clone();
                w.compute_schur(u, t, d, di, scale, &mut via).unwrap();
                let err = (&via - &full).norm() / full.norm().max(1e-300);
                assert!(err < tol, "scale {scale}: relative difference {err:e}");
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
