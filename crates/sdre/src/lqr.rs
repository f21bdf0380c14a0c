//! Linear-quadratic regulators with python-control's return `(K, S, E)`:
//! the gain, the Riccati solution and the closed-loop eigenvalues.
//!
//! ```text
//! lqr:   min int (x'Q x + u'R u + 2 x'N u) dt,   x_dot = A x + B u,
//!        A'X + XA - (XB + N) R^-1 (B'X + N') + Q = 0,   K = R^-1 (B'X + N')
//! dlqr:  min sum (x'Q x + u'R u + 2 x'N u),      x+ = A x + B u,
//!        A'XA - X - (A'XB + N)(R + B'XB)^-1 (B'XA + N') + Q = 0,
//!        K = (R + B'XB)^-1 (B'XA + N')
//! ```
//!
//! `u = -K x`; the eigenvalues are those of `A - B K`. python-control's
//! `lqr(A, B, Q, R[, N])` and `dlqr(A, B, Q, R[, N])` (the forms with a
//! state-space object are Python conveniences). The Riccati solves are
//! [`crate::care_general`] and [`crate::dare_general`] (one-shot
//! settings), so each result carries its verification report.

#![allow(non_snake_case)]

use crate::care_descriptor::{care_general, DescriptorCareReport};
use crate::checks::{eigenvalues_schur, schur};
use crate::dare::{dare_general, DareReport};
use crate::dims::{InputAlloc, Mat, StateAlloc, StateDim};
use crate::error::Result;
use crate::settings::Settings;
use nalgebra::{Complex, DefaultAllocator, Dim, OMatrix};

/// A regulator: gain, Riccati solution, closed-loop eigenvalues and the
/// Riccati solve's report (`Rep`: [`DescriptorCareReport`] for [`lqr`],
/// [`DareReport`] for [`dlqr`]).
#[derive(Clone, Debug)]
pub struct Lqr<D: StateDim, M: Dim, Rep>
where
    DefaultAllocator: StateAlloc<D> + InputAlloc<D, M>,
{
    /// The state-feedback gain (m x n), `u = -K x`.
    pub K: OMatrix<f64, M, D>,
    /// The stabilising Riccati solution (python-control's `S`).
    pub X: Mat<D>,
    /// Eigenvalues of `A - B K` (python-control's `E`), in the order of
    /// the real Schur form (a complex pair adjacent, positive imaginary
    /// part first).
    pub poles: Vec<Complex<f64>>,
    /// How the Riccati solution was obtained and checked.
    pub report: Rep,
}

/// Eigenvalues of `A - B K`.
fn poles<D: StateDim, M: Dim>(
    A: &Mat<D>,
    B: &OMatrix<f64, D, M>,
    K: &OMatrix<f64, M, D>,
) -> Result<Vec<Complex<f64>>>
where
    DefaultAllocator: StateAlloc<D> + InputAlloc<D, M>,
{
    if A.nrows() == 0 {
        return Ok(Vec::new());
    }
    let (_, T) = schur(A - B * K, "A - B K")?;
    Ok(eigenvalues_schur(&T))
}

/// Continuous-time LQR (module docs): python-control's
/// `K, S, E = lqr(A, B, Q, R[, N])`.
pub fn lqr<D: StateDim, M: Dim>(
    A: &Mat<D>,
    B: &OMatrix<f64, D, M>,
    Q: &Mat<D>,
    R: &OMatrix<f64, M, M>,
    N: Option<&OMatrix<f64, D, M>>,
) -> Result<Lqr<D, M, DescriptorCareReport>>
where
    DefaultAllocator: StateAlloc<D> + InputAlloc<D, M>,
{
    let sol = care_general(A, B, Q, R, None, N, Settings::one_shot())?;
    Ok(Lqr {
        poles: poles(A, B, &sol.K)?,
        K: sol.K,
        X: sol.X,
        report: sol.report,
    })
}

/// Discrete-time LQR (module docs): python-control's
/// `K, S, E = dlqr(A, B, Q, R[, N])`.
pub fn dlqr<D: StateDim, M: Dim>(
    A: &Mat<D>,
    B: &OMatrix<f64, D, M>,
    Q: &Mat<D>,
    R: &OMatrix<f64, M, M>,
    N: Option<&OMatrix<f64, D, M>>,
) -> Result<Lqr<D, M, DareReport>>
where
    DefaultAllocator: StateAlloc<D> + InputAlloc<D, M>,
{
    let sol = dare_general(A, B, Q, R, None, N)?;
    Ok(Lqr {
        poles: poles(A, B, &sol.K)?,
        K: sol.K,
        X: sol.X,
        report: sol.report,
    })
}
