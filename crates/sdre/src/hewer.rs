//! The DARE's residual and gain, and its Newton iteration (G. A. Hewer,
//! "An iterative technique for the computation of the steady state gains
//! for the discrete optimal regulator", IEEE TAC 16(4), 1971), which
//! refines the answers of the SDA and of the symplectic Schur method
//! (`dare.rs`).
//!
//! For the DARE in standard form (no `E`; `dare.rs` removes it)
//!
//! ```text
//! R(X) = A' X A - X - (A' X B + S) (R + B' X B)^-1 (B' X A + S') + Q = 0,
//! K(X) = (R + B' X B)^-1 (B' X A + S'),     A_cl = A - B K(X),
//! ```
//!
//! the derivative of `R` at `X` is the Stein operator
//! `N -> A_cl' N A_cl - N`, so a Newton step solves
//! `A_cl' N A_cl - N + R(X) = 0` and sets `X <- X + N` (the
//! defect-correction form of Hewer's step `X+ = A_cl' X+ A_cl + Q - S K -
//! K' S' + K' R K`: the rounding of the Stein solve scales with the
//! correction). From a stabilising `X` the iterates stay stabilising and
//! converge quadratically. `R` need not be invertible, only `R + B' X B`.

#![allow(non_snake_case)]

use crate::blas1::{fro, symmetrize};
use crate::dims::{InputAlloc, Mat, StateAlloc, StateDim};
use crate::error::{Result, SdreError};
use crate::gemm::{is_dynamic, mat_ref, product_into};
use crate::lu::{lu_factor, lu_solve};
use crate::stein::SteinSolver;
use nalgebra::{DefaultAllocator, Dim, OMatrix};

/// The data of a DARE in standard form (`E` removed): `A`, `B`, `Q`, `R`
/// and the cross term `S` (none: zero).
#[derive(Clone, Copy)]
pub(crate) struct DareData<'a, D: StateDim, M: Dim>
where
    DefaultAllocator: StateAlloc<D> + InputAlloc<D, M>,
{
    pub(crate) A: &'a Mat<D>,
    pub(crate) B: &'a OMatrix<f64, D, M>,
    pub(crate) Q: &'a Mat<D>,
    pub(crate) R: &'a OMatrix<f64, M, M>,
    pub(crate) S: Option<&'a OMatrix<f64, D, M>>,
}

/// The terms of the residual of one `X`: after [`dare_residual_into`],
/// `res = R(X)`, `K = K(X)`, `N = B' X A + S'`, `quad = N' K`.
#[derive(Clone, Debug)]
pub(crate) struct DareTerms<D: StateDim, M: Dim>
where
    DefaultAllocator: StateAlloc<D> + InputAlloc<D, M>,
{
    pub(crate) res: Mat<D>,
    pub(crate) K: OMatrix<f64, M, D>,
    N: OMatrix<f64, M, D>,
    btx: OMatrix<f64, M, D>,
    gm: OMatrix<f64, M, M>,
    piv: Vec<usize>,
    pub(crate) quad: Mat<D>,
    t: Mat<D>,
    /// `||A' X A||_F` of the last residual.
    pub(crate) axa: f64,
}

impl<D: StateDim, M: Dim> DareTerms<D, M>
where
    DefaultAllocator: StateAlloc<D> + InputAlloc<D, M>,
{
    pub(crate) fn new(n: usize, m: usize) -> Self {
        let (d, e) = (D::from_usize(n), M::from_usize(m));
        Self {
            res: Mat::<D>::zeros_generic(d, d),
            K: OMatrix::<f64, M, D>::zeros_generic(e, d),
            N: OMatrix::<f64, M, D>::zeros_generic(e, d),
            btx: OMatrix::<f64, M, D>::zeros_generic(e, d),
            gm: OMatrix::<f64, M, M>::zeros_generic(e, e),
            piv: vec![0; m],
            quad: Mat::<D>::zeros_generic(d, d),
            t: Mat::<D>::zeros_generic(d, d),
            axa: 0.0,
        }
    }
}

/// Smallest pivot ratio of the LU of `R + B' X B` accepted for the gain.
const GAIN_RCOND_MIN: f64 = 1e3 * f64::EPSILON;

/// The residual `R(X)` and gain `K(X)` into `w` (see [`DareTerms`]);
/// returns the relative residual `||R(X)||_F / scale` and
/// `scale = ||Q|| + ||A'XA|| + ||X|| + ||N' K||` (Frobenius; or 1e-300).
/// `SingularGainMatrix` when `R + B' X B` is numerically singular.
pub(crate) fn dare_residual_into<D: StateDim, M: Dim>(
    d: &DareData<'_, D, M>,
    X: &Mat<D>,
    w: &mut DareTerms<D, M>,
) -> Result<(f64, f64)>
where
    DefaultAllocator: StateAlloc<D> + InputAlloc<D, M>,
{
    let m = d.B.ncols();
    let n = d.A.nrows();
    // btx = B' X, gm = R + B' X B, N = B' X A + S'
    let dynamic = is_dynamic::<D>();
    if dynamic {
        product_into(&mut w.btx, mat_ref(d.B).transpose(), mat_ref(X));
        product_into(&mut w.gm, mat_ref(&w.btx), mat_ref(d.B));
        product_into(&mut w.N, mat_ref(&w.btx), mat_ref(d.A));
    } else {
        d.B.tr_mul_to(X, &mut w.btx);
        w.btx.mul_to(d.B, &mut w.gm);
        w.btx.mul_to(d.A, &mut w.N);
    }
    w.gm += d.R;
    if let Some(S) = d.S {
        for j in 0..n {
            for i in 0..m {
                w.N[(i, j)] += S[(j, i)];
            }
        }
    }
    // K = gm^-1 N
    w.K.copy_from(&w.N);
    if m > 0 {
        let (umin, umax) = lu_factor(w.gm.as_mut_slice(), &mut w.piv, m);
        let rcond = if umax > 0.0 { umin / umax } else { 0.0 };
        if rcond.is_nan() || rcond < GAIN_RCOND_MIN {
            return Err(SdreError::SingularGainMatrix {
                rcond: if rcond.is_nan() { 0.0 } else { rcond },
            });
        }
        lu_solve(w.gm.as_slice(), &w.piv, w.K.as_mut_slice(), m, n);
    }
    // quad = N' K, t = X A, res = A' t - X - quad + Q
    if dynamic {
        product_into(&mut w.quad, mat_ref(&w.N).transpose(), mat_ref(&w.K));
        product_into(&mut w.t, mat_ref(X), mat_ref(d.A));
        product_into(&mut w.res, mat_ref(d.A).transpose(), mat_ref(&w.t));
    } else {
        w.N.tr_mul_to(&w.K, &mut w.quad);
        X.mul_to(d.A, &mut w.t);
        d.A.tr_mul_to(&w.t, &mut w.res);
    }
    w.axa = fro(w.res.as_slice());
    for ((r, (x, q)), k) in w
        .res
        .as_mut_slice()
        .iter_mut()
        .zip(X.as_slice().iter().zip(d.Q.as_slice()))
        .zip(w.quad.as_slice())
    {
        *r += q - x - k;
    }
    let scale =
        (fro(d.Q.as_slice()) + w.axa + fro(X.as_slice()) + fro(w.quad.as_slice())).max(1e-300);
    let r = fro(w.res.as_slice()) / scale;
    Ok((if r.is_nan() { f64::INFINITY } else { r }, scale))
}

/// `dst = B K` (`n x m` by `m x n`): faer's product on dynamic sizes
/// (see [`is_dynamic`]), nalgebra's on fixed ones.
pub(crate) fn mul_bk<D: StateDim, M: Dim>(
    B: &OMatrix<f64, D, M>,
    K: &OMatrix<f64, M, D>,
    dst: &mut Mat<D>,
) where
    DefaultAllocator: StateAlloc<D> + InputAlloc<D, M>,
{
    if is_dynamic::<D>() {
        product_into(dst, mat_ref(B), mat_ref(K));
    } else {
        B.mul_to(K, dst);
    }
}

/// Scratch of the Newton iteration.
#[derive(Clone, Debug)]
pub(crate) struct HewerWork<D: StateDim>
where
    DefaultAllocator: StateAlloc<D>,
{
    stein: SteinSolver<D>,
    acl: Mat<D>,
    c: Mat<D>,
    step: Mat<D>,
    next: Mat<D>,
}

impl<D: StateDim> HewerWork<D>
where
    DefaultAllocator: StateAlloc<D>,
{
    pub(crate) fn new(n: usize) -> Result<Self> {
        let d = D::from_usize(n);
        let z = Mat::<D>::zeros_generic(d, d);
        Ok(Self {
            stein: SteinSolver::placeholder(n)?,
            acl: z.clone(),
            c: z.clone(),
            step: z.clone(),
            next: z,
        })
    }
}

/// Outcome of [`hewer`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct HewerOutcome {
    /// Accepted Newton steps.
    pub(crate) iterations: usize,
    /// Relative residual of the returned `X`.
    pub(crate) residual: f64,
    /// Its scale (see [`dare_residual_into`]).
    pub(crate) scale: f64,
}

/// Newton steps from `X` (updated in place, a step kept only when it
/// lowers the residual), at most `max_iter`, until the relative residual
/// is at most `tol` or stops falling quadratically. `terms` must hold the
/// residual and gain of `X` (relative residual `residual`, scale `scale`)
/// and hold those of the returned `X` on success; after an error `X` is
/// unchanged but `terms` may not match it. Errors:
/// `ClosedLoopNotSchurStable` when an iterate's closed loop has spectral
/// radius >= 1 (the start is not stabilising), the residual's and the
/// Stein solve's errors.
#[allow(clippy::too_many_arguments)]
pub(crate) fn hewer<D: StateDim, M: Dim>(
    d: &DareData<'_, D, M>,
    X: &mut Mat<D>,
    residual: f64,
    scale: f64,
    terms: &mut DareTerms<D, M>,
    max_iter: usize,
    tol: f64,
    w: &mut HewerWork<D>,
) -> Result<HewerOutcome>
where
    DefaultAllocator: StateAlloc<D> + InputAlloc<D, M>,
{
    let (mut prev, mut scale) = (residual, scale);
    let mut done = 0;
    for _ in 0..max_iter {
        if prev <= tol {
            break;
        }
        // acl = A - B K
        mul_bk(d.B, &terms.K, &mut w.acl);
        for (a, x) in w.acl.as_mut_slice().iter_mut().zip(d.A.as_slice()) {
            *a = x - *a;
        }
        w.stein.refactor(&w.acl)?;
        let rho = w.stein.spectral_radius();
        if rho.is_nan() || rho >= 1.0 {
            return Err(SdreError::ClosedLoopNotSchurStable {
                spectral_radius: rho,
            });
        }
        // acl' N acl - N = -R(X)
        for (c, r) in w.c.as_mut_slice().iter_mut().zip(terms.res.as_slice()) {
            *c = -r;
        }
        symmetrize(&mut w.c);
        w.stein.solve_into(&w.c, &mut w.step)?;
        w.next.copy_from(X);
        w.next += &w.step;
        symmetrize(&mut w.next);
        let (r, s) = dare_residual_into(d, &w.next, terms)?;
        if r.is_nan() || r >= prev {
            // No progress: X stays, and so must its terms.
            dare_residual_into(d, X, terms)?;
            break;
        }
        X.copy_from(&w.next);
        done += 1;
        let quadratic = r <= 0.25 * prev;
        prev = r;
        scale = s;
        if !quadratic {
            break;
        }
    }
    Ok(HewerOutcome {
        iterations: done,
        residual: prev,
        scale,
    })
}
