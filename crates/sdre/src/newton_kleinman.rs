//! Newton-Kleinman iteration for the CARE (eq. 6), the warm-start method of
//! the control loop (D. L. Kleinman, IEEE TAC 13(1), 1968).
//!
//! From a stabilising `K_j` (`A - S K_j` Hurwitz), each step solves the
//! Lyapunov equation
//!
//! ```text
//! (A - S K_j)' K_{j+1} + K_{j+1} (A - S K_j) = -(Q + K_j S K_j)
//! ```
//!
//! in its equivalent defect-correction form `A_cl' N + N A_cl = -R(K_j)`,
//! `K_{j+1} = K_j + t N` with `R` the CARE residual, so the rounding of the
//! Lyapunov solve scales with the correction, not with K (on the stiff Scout
//! problem the classical form stalls near a relative residual of 1e-10, this
//! form reaches 3e-13). Each solve is Bartels-Stewart (`lyapunov.rs`); the
//! step length `t` is the exact line search of Benner & Byers (1998), which
//! cuts the iteration count when the starting residual is large. The iterates
//! stay stabilising and converge quadratically, so when A changed by 1 %
//! since the previous control step (whose gain is `K_0`) two or three steps
//! reach rounding level. The
//! Hurwitz test of `A - S K_j` comes free from the Schur form the Lyapunov
//! solve computes anyway.

#![allow(non_snake_case)]

use crate::blas1::{add_scaled, fro, symmetrize};
use crate::checks::care_residual_into;
use crate::dims::{Mat, StateAlloc, StateDim};
use crate::error::{Result, SdreError};
use crate::gemm::{gemm, Accum, Op};
use crate::lyapunov::LyapunovSolver;
use nalgebra::DefaultAllocator;

/// Scratch of the Newton-Kleinman iteration.
#[derive(Clone, Debug)]
pub(crate) struct NkWork<D: StateDim>
where
    DefaultAllocator: StateAlloc<D>,
{
    pub(crate) lyap: LyapunovSolver<D>,
    pub(crate) acl: Mat<D>,
    pub(crate) c: Mat<D>,
    pub(crate) kn: Mat<D>,
    pub(crate) res: Mat<D>,
    pub(crate) t1: Mat<D>,
    pub(crate) t2: Mat<D>,
}

impl<D: StateDim> NkWork<D>
where
    DefaultAllocator: StateAlloc<D>,
{
    pub(crate) fn new(n: usize) -> Result<Self> {
        let d = D::from_usize(n);
        let z = Mat::<D>::zeros_generic(d, d);
        Ok(Self {
            lyap: LyapunovSolver::placeholder(n)?,
            acl: z.clone(),
            c: z.clone(),
            kn: z.clone(),
            res: z.clone(),
            t1: z.clone(),
            t2: z,
        })
    }
}

/// Outcome of [`newton_kleinman`].
/// Below this relative residual the full Newton step is taken without the
/// line search: the optimal step length is then `1 + O(||N S N|| / ||R||)`,
/// and `N S N` is second order in the (small) correction, so the search
/// would only cost two products and the quartic's minimisation.
const LINE_SEARCH_BELOW: f64 = 1e-6;

#[derive(Clone, Copy, Debug)]
pub(crate) struct NkOutcome {
    pub(crate) iterations: usize,
    pub(crate) residual: f64,
    /// `Some(scale)` when the work's `res` and `t1` hold the residual matrix
    /// and `K S K` of the returned K (with the residual's scale), so the
    /// caller's verification need not compute them again.
    pub(crate) current: Option<f64>,
}

/// Exact line search of Benner & Byers (IEEE TAC 43(1), 1998): with the
/// Newton direction `N`, `R(K + t N) = (1 - t) R(K) - t^2 N S N`, so
/// `f(t) = ||R(K + tN)||_F^2 = a (1-t)^2 - 2 b t^2 (1-t) + c t^4` with
/// `a = ||R||^2`, `b = <R, NSN>`, `c = ||NSN||^2`; minimised over [0, 2].
fn line_search(a: f64, b: f64, c: f64) -> f64 {
    let f = |t: f64| a * (1.0 - t) * (1.0 - t) - 2.0 * b * t * t * (1.0 - t) + c * t.powi(4);
    let df =
        |t: f64| -2.0 * a * (1.0 - t) - 2.0 * b * (2.0 * t - 3.0 * t * t) + 4.0 * c * t.powi(3);
    let d2f = |t: f64| 2.0 * a - 2.0 * b * (2.0 - 6.0 * t) + 12.0 * c * t * t;
    let mut best = 1.0;
    let mut fbest = f(1.0);
    for i in 0..=40 {
        let t = i as f64 * 0.05;
        let ft = f(t);
        if ft < fbest {
            best = t;
            fbest = ft;
        }
    }
    // Newton polish of the stationary point near the best grid point.
    let mut t = best;
    for _ in 0..8 {
        let h = d2f(t);
        if h.is_nan() || h <= 0.0 {
            break;
        }
        let tn = (t - df(t) / h).clamp(0.0, 2.0);
        if (tn - t).abs() < 1e-15 {
            break;
        }
        t = tn;
    }
    if f(t) <= fbest && t > 0.0 {
        t
    } else if best > 0.0 {
        best
    } else {
        1.0
    }
}

/// Newton-Kleinman with exact line search from `K` (updated in place).
/// Stops when the relative residual is at most `tol`; or, once below
/// `accept`, when it is under the step's rounding floor (the Bartels-Stewart
/// backward-error bound `4 n eps ||A_cl|| ||K||`, relative to the residual
/// scale), under the residual's own rounding (`sqrt(n) eps`) or stops
/// falling quadratically. Errors:
/// `ClosedLoopNotHurwitz` when an iterate's closed loop is not stable (the
/// starting gain is not stabilising), `NoConvergence`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn newton_kleinman<D: StateDim>(
    A: &Mat<D>,
    S: &Mat<D>,
    Q: &Mat<D>,
    K: &mut Mat<D>,
    max_iter: usize,
    tol: f64,
    accept: f64,
    w: &mut NkWork<D>,
) -> Result<NkOutcome>
where
    DefaultAllocator: StateAlloc<D>,
{
    let n = A.nrows();
    let (mut prev, _) = care_residual_into(A, S, Q, K, &mut w.res, &mut w.t1, &mut w.t2);
    for it in 1..=max_iter {
        // acl = A - S K
        w.acl.copy_from(A);
        gemm(&mut w.acl, Accum::Add, S, Op::N, K, Op::N, -1.0);
        w.lyap.refactor(&w.acl)?;
        let mre = w.lyap.max_real_part();
        if mre.is_nan() || mre >= 0.0 {
            return Err(SdreError::ClosedLoopNotHurwitz { max_real_part: mre });
        }
        // Defect-correction form of the Newton step: A_cl' N + N A_cl = -R(K),
        // K_new = K + N. Equivalent to Kleinman's A_cl' K_new + K_new A_cl =
        // -(Q + K S K), but the Lyapunov solve's rounding (eps ||A_cl|| ||N||)
        // scales with the small correction N, not with K: on the stiff Scout
        // problem the Newton floor is ~1e-13 (~1e-10 in Kleinman's form).
        for (c, r) in w.c.as_mut_slice().iter_mut().zip(w.res.as_slice()) {
            *c = -r;
        }
        symmetrize(&mut w.c);
        w.lyap.solve_into(&w.c, &mut w.kn)?;
        // Newton direction N (into c).
        w.c.copy_from(&w.kn);
        let t = if prev < LINE_SEARCH_BELOW {
            1.0
        } else {
            // V = N S N (into t2) and the exact line search.
            gemm(&mut w.t1, Accum::Replace, S, Op::N, &w.c, Op::N, 1.0);
            gemm(&mut w.t2, Accum::Replace, &w.c, Op::N, &w.t1, Op::N, 1.0);
            let a = w.res.norm_squared();
            let b = w.res.dot(&w.t2);
            let c = w.t2.norm_squared();
            if a.is_finite() && b.is_finite() && c.is_finite() && a > 0.0 {
                line_search(a, b, c)
            } else {
                1.0
            }
        };
        // kn = K + t N
        w.kn.copy_from(&*K);
        add_scaled(&mut w.kn, t, &w.c);
        let (r, scale) = care_residual_into(A, S, Q, &w.kn, &mut w.res, &mut w.t1, &mut w.t2);
        // Rounding floor of this step: Bartels-Stewart's backward error
        // bound, n eps ||A_cl|| ||N|| (Higham, Accuracy and Stability, ch. 16),
        // in units of the residual scale.
        let floor =
            4.0 * n as f64 * f64::EPSILON * fro(w.acl.as_slice()) * fro(w.c.as_slice()) / scale;
        // The residual's own rounding (n-term inner products, errors of
        // either sign: about sqrt(n) eps of the scale): below it a further
        // step's gain cannot be seen, and the refinement to the rounding
        // floor (`Settings::one_shot`, whose `tol` is below it) would spend
        // one more Schur form only to find that the residual stopped falling.
        let evaluation_floor = (n as f64).sqrt() * f64::EPSILON;
        if !r.is_finite() {
            return Err(SdreError::NoConvergence {
                method: "Newton-Kleinman",
                iterations: it,
                residual: r,
            });
        }
        if r > prev && prev <= accept {
            // Rounding floor reached in the previous step: keep it.
            return Ok(NkOutcome {
                iterations: it - 1,
                residual: prev,
                current: None,
            });
        }
        K.copy_from(&w.kn);
        if r <= tol || (r <= accept && (r <= floor || r <= evaluation_floor || r > 0.25 * prev)) {
            return Ok(NkOutcome {
                iterations: it,
                residual: r,
                current: Some(scale),
            });
        }
        prev = r;
    }
    Err(SdreError::NoConvergence {
        method: "Newton-Kleinman",
        iterations: max_iter,
        residual: prev,
    })
}
