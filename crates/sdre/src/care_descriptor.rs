//! The CARE with the descriptor matrix `E` and the cross term `S`:
//!
//! ```text
//! A' X E + E' X A - (E' X B + S) R^-1 (B' X E + S') + Q = 0,
//! K = R^-1 (B' X E + S'),    u = -K x,
//! ```
//!
//! SciPy's `solve_continuous_are(a, b, q, r, e, s)` and python-control's
//! `care(A, B, Q, R, S, E)` (python-control's `G` is `K`). The stabilising
//! solution puts every generalised eigenvalue of `(A - B K, E)` in the open
//! left half plane.
//!
//! # Reduction to eq. (6) (exact)
//! * `E`: with `Y = E' X E`, `A~ = E^-1 A`, `B~ = E^-1 B`: `A' X E = A~' Y`,
//!   `E' X B = Y B~`, so `Y` solves the equation of `(A~, B~, Q, R, S)`
//!   without `E`; `X = E^-T Y E^-1`. `E` must be well conditioned
//!   (`descriptor.rs`; SciPy refuses a numerically singular `e` too).
//! * `S`: `(Y B~ + S) R^-1 (B~' Y + S') = Y B~ R^-1 B~' Y + Y B~ R^-1 S' +
//!   S R^-1 B~' Y + S R^-1 S'`, so `Y` solves the CARE of
//!   `A_s = A~ - B~ R^-1 S'`, `Q_s = Q - S R^-1 S'` (eq. 6; `Q_s` may be
//!   indefinite, which [`crate::CareSolver`] handles).
//!
//! The closed loop of the reduced CARE, `A_s - B~ R^-1 B~' Y`, equals
//! `E^-1 (A - B K)`, so the reduced solve's stability certificate is the
//! certificate of the pencil `(A - B K, E)`. The answer is verified on the
//! equation as given: its relative residual
//! `||res||_F / (||Q|| + 2 ||A'XE|| + ||(E'XB + S) K||)` must be at most
//! `Settings::residual_tol`.

#![allow(non_snake_case)]

use crate::blas1::symmetrize;
use crate::care::{CareReport, CareSolver};
use crate::checks::{check_finite, check_shape, check_symmetric};
use crate::descriptor::invert_descriptor;
use crate::dims::{InputAlloc, Mat, StateAlloc, StateDim};
use crate::error::{Result, SdreError};
use crate::problem::RiccatiProblem;
use crate::settings::Settings;
use nalgebra::{Cholesky, DefaultAllocator, Dim, OMatrix};

/// What a [`care_general`] solve did and how its answer was checked.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DescriptorCareReport {
    /// The report of the reduced CARE (eq. 6) in `Y = E' X E`: method,
    /// iterations, its residual, and the stability certificate of
    /// `E^-1 (A - B K)`.
    pub care: CareReport,
    /// Relative residual of the equation as given (module docs).
    pub residual: f64,
    /// Reciprocal 1-norm condition number of `E` (`None`: no `E`).
    pub e_rcond: Option<f64>,
}

/// A verified stabilising solution of the general CARE.
#[derive(Clone, Debug)]
pub struct DescriptorCareSolution<D: StateDim, M: Dim>
where
    DefaultAllocator: StateAlloc<D> + InputAlloc<D, M>,
{
    /// The stabilising solution X (symmetric).
    pub X: Mat<D>,
    /// The gain `K = R^-1 (B' X E + S')` (m x n).
    pub K: OMatrix<f64, M, D>,
    /// How it was obtained and checked.
    pub report: DescriptorCareReport,
}

/// The general CARE of the module docs (`E = None`: identity, `S = None`:
/// zero), reduced to eq. (6), solved by [`CareSolver`] with `settings`
/// ([`Settings::one_shot`] for a one-off solve) and verified on the
/// equation as given. `R` must be symmetric positive definite. `n = 0`
/// gives the empty solution.
pub fn care_general<D: StateDim, M: Dim>(
    A: &Mat<D>,
    B: &OMatrix<f64, D, M>,
    Q: &Mat<D>,
    R: &OMatrix<f64, M, M>,
    E: Option<&Mat<D>>,
    S: Option<&OMatrix<f64, D, M>>,
    settings: Settings,
) -> Result<DescriptorCareSolution<D, M>>
where
    DefaultAllocator: StateAlloc<D> + InputAlloc<D, M>,
{
    settings.validate()?;
    let n = A.nrows();
    let m = B.ncols();
    check_shape("A", A, n, n)?;
    check_shape("B", B, n, m)?;
    check_shape("Q", Q, n, n)?;
    check_shape("R", R, m, m)?;
    check_finite("A", A)?;
    check_finite("B", B)?;
    check_finite("Q", Q)?;
    check_finite("R", R)?;
    check_symmetric("Q", Q)?;
    check_symmetric("R", R)?;
    if let Some(S) = S {
        check_shape("S", S, n, m)?;
        check_finite("S", S)?;
    }
    let Einv = E.map(|E| invert_descriptor(E, n)).transpose()?;
    let (At, Bt) = match &Einv {
        Some((Ei, _)) => (Ei * A, Ei * B),
        None => (A.clone(), B.clone()),
    };
    let chol = Cholesky::new(symmetrised(R)).ok_or(SdreError::RNotPositiveDefinite)?;
    let (As, Qs) = match S {
        Some(S) => {
            let RiSt = chol.solve(&S.transpose());
            let As = &At - &Bt * &RiSt;
            let mut Qs = Q - S * RiSt;
            symmetrize(&mut Qs);
            (As, Qs)
        }
        None => (At, Q.clone()),
    };
    let p = RiccatiProblem::new(&As, &Bt, &Qs, R)?;
    let sol = CareSolver::<D>::new(n, settings)?.solve_cold(&p)?;
    let Y = sol.K;
    let X = match &Einv {
        Some((Ei, _)) => {
            let mut X = Ei.transpose() * &Y * Ei;
            symmetrize(&mut X);
            X
        }
        None => Y.clone(),
    };
    // K = R^-1 (B~' Y + S') (B' X E = B~' Y).
    let mut N = Bt.tr_mul(&Y);
    if let Some(S) = S {
        N += S.transpose();
    }
    let K = chol.solve(&N);
    let residual = if E.is_none() && S.is_none() {
        sol.report.residual
    } else {
        general_residual(A, B, Q, E, S, &X, &K)
    };
    if residual.is_nan() || residual > settings.residual_tol {
        return Err(SdreError::ResidualTooLarge {
            residual,
            tol: settings.residual_tol,
        });
    }
    Ok(DescriptorCareSolution {
        X,
        K,
        report: DescriptorCareReport {
            care: sol.report,
            residual,
            e_rcond: Einv.map(|(_, r)| r),
        },
    })
}

/// `(R + R') / 2` of a weight of any dimension (the input weight `R`).
pub(crate) fn symmetrised<M: Dim>(R: &OMatrix<f64, M, M>) -> OMatrix<f64, M, M>
where
    DefaultAllocator: nalgebra::allocator::Allocator<M, M>,
{
    let mut Rs = R.clone();
    let m = R.nrows();
    for j in 0..m {
        for i in 0..j {
            let v = 0.5 * (Rs[(i, j)] + Rs[(j, i)]);
            Rs[(i, j)] = v;
            Rs[(j, i)] = v;
        }
    }
    Rs
}

/// Relative residual of `X` with gain `K = R^-1 (B'XE + S')` in the
/// general CARE (module docs).
fn general_residual<D: StateDim, M: Dim>(
    A: &Mat<D>,
    B: &OMatrix<f64, D, M>,
    Q: &Mat<D>,
    E: Option<&Mat<D>>,
    S: Option<&OMatrix<f64, D, M>>,
    X: &Mat<D>,
    K: &OMatrix<f64, M, D>,
) -> f64
where
    DefaultAllocator: StateAlloc<D> + InputAlloc<D, M>,
{
    let xe = match E {
        Some(E) => X * E,
        None => X.clone(),
    };
    let axe = A.tr_mul(&xe);
    // E' X B + S = (B' X E + S')'
    let mut exbs = xe.tr_mul(B);
    if let Some(S) = S {
        exbs += S;
    }
    let quad = exbs * K;
    let res = &axe + axe.transpose() - &quad + Q;
    let scale = (Q.norm() + 2.0 * axe.norm() + quad.norm()).max(1e-300);
    let r = res.norm() / scale;
    if r.is_nan() {
        f64::INFINITY
    } else {
        r
    }
}

/// Relative residual of `X` in the general CARE as given (module docs),
/// with its gain `K = R^-1 (B'XE + S')`: the measure [`care_general`]
/// checks. Checks shapes, finiteness and `R > 0`.
pub fn care_general_residual<D: StateDim, M: Dim>(
    A: &Mat<D>,
    B: &OMatrix<f64, D, M>,
    Q: &Mat<D>,
    R: &OMatrix<f64, M, M>,
    E: Option<&Mat<D>>,
    S: Option<&OMatrix<f64, D, M>>,
    X: &Mat<D>,
) -> Result<f64>
where
    DefaultAllocator: StateAlloc<D> + InputAlloc<D, M>,
{
    let n = A.nrows();
    let m = B.ncols();
    for (name, M_) in [("A", A), ("Q", Q), ("X", X)] {
        check_shape(name, M_, n, n)?;
        check_finite(name, M_)?;
    }
    check_shape("B", B, n, m)?;
    check_finite("B", B)?;
    check_shape("R", R, m, m)?;
    check_finite("R", R)?;
    if let Some(E) = E {
        check_shape("E", E, n, n)?;
        check_finite("E", E)?;
    }
    if let Some(S) = S {
        check_shape("S", S, n, m)?;
        check_finite("S", S)?;
    }
    if n == 0 {
        return Ok(0.0);
    }
    let chol = Cholesky::new(symmetrised(R)).ok_or(SdreError::RNotPositiveDefinite)?;
    let xe = match E {
        Some(E) => X * E,
        None => X.clone(),
    };
    let mut N = B.tr_mul(&xe);
    if let Some(S) = S {
        N += S.transpose();
    }
    let K = chol.solve(&N);
    Ok(general_residual(A, B, Q, E, S, X, &K))
}
