//! Descriptor (generalised) forms of the equations, reduced to the standard
//! ones by `E^-1`.
//!
//! ```text
//! lyap_descriptor:   A X E' + E X A' + Q = 0   ->  A~ X + X A~' + Q~ = 0
//! dlyap_descriptor:  A X A' - E X E' + Q = 0   ->  A~ X A~' - X + Q~ = 0
//!                    A~ = E^-1 A,  Q~ = E^-1 Q E^-T
//! ```
//!
//! and, in `care_descriptor.rs` and `dare.rs`, the Riccati equations with
//! `E` in the unknown `Y = E' X E`. The reduction needs `E` invertible and
//! well conditioned: its reciprocal 1-norm condition number must be at
//! least [`DESCRIPTOR_RCOND_MIN`], else [`SdreError::SingularDescriptor`].
//! (SciPy's `solve_continuous_are` and `solve_discrete_are` refuse a
//! numerically singular `e` too; the generalised Schur (QZ) method, which
//! also handles a singular `E`, is not implemented.) Every descriptor
//! solve is verified on its own equation, so the digits lost to the
//! conditioning of `E` show in the residual.

#![allow(non_snake_case)]

use crate::checks::{check_finite, check_shape};
use crate::dims::{Mat, StateAlloc, StateDim};
use crate::error::{Result, SdreError};
use crate::lu::invert;
use nalgebra::DefaultAllocator;

/// Smallest reciprocal 1-norm condition number `1 / (||E||_1 ||E^-1||_1)`
/// of a descriptor matrix `E`: 1e-10, so the reduction by `E^-1` loses at
/// most about ten of the sixteen digits (the verified residual shows how
/// many were lost).
pub const DESCRIPTOR_RCOND_MIN: f64 = 1e-10;

/// `(E^-1, rcond(E))` for a descriptor matrix, or `SingularDescriptor`
/// when `rcond(E) < DESCRIPTOR_RCOND_MIN`. Checks shape and finiteness.
pub(crate) fn invert_descriptor<D: StateDim>(E: &Mat<D>, n: usize) -> Result<(Mat<D>, f64)>
where
    DefaultAllocator: StateAlloc<D>,
{
    check_shape("E", E, n, n)?;
    check_finite("E", E)?;
    let mut lu = E.clone();
    let mut inv = E.clone();
    if n == 0 {
        return Ok((inv, 1.0));
    }
    let mut piv = vec![0usize; n];
    let rcond = invert(lu.as_mut_slice(), &mut piv, inv.as_mut_slice(), n);
    if rcond.is_nan() || rcond < DESCRIPTOR_RCOND_MIN || !inv.iter().all(|x| x.is_finite()) {
        return Err(SdreError::SingularDescriptor {
            rcond: if rcond.is_nan() { 0.0 } else { rcond },
            min_rcond: DESCRIPTOR_RCOND_MIN,
        });
    }
    Ok((inv, rcond))
}

/// `E^-1 Q E^-T` (symmetrised when `Q` is symmetric).
fn congruence<D: StateDim>(Ei: &Mat<D>, Q: &Mat<D>) -> Mat<D>
where
    DefaultAllocator: StateAlloc<D>,
{
    let sym = crate::checks::is_exactly_symmetric(Q);
    let mut out = Ei * Q * Ei.transpose();
    if sym {
        crate::blas1::symmetrize(&mut out);
    }
    out
}

/// The generalised continuous Lyapunov equation `A X E' + E X A' + Q = 0`
/// (python-control's `lyap(A, Q, None, E)`), by reduction to
/// `A~ X + X A~' + Q~ = 0` with `A~ = E^-1 A`, `Q~ = E^-1 Q E^-T`
/// (Bartels-Stewart). `E` must be well conditioned (module docs).
pub fn lyap_descriptor<D: StateDim>(A: &Mat<D>, Q: &Mat<D>, E: &Mat<D>) -> Result<Mat<D>>
where
    DefaultAllocator: StateAlloc<D>,
{
    let n = A.nrows();
    check_shape("A", A, n, n)?;
    check_shape("Q", Q, n, n)?;
    check_finite("A", A)?;
    check_finite("Q", Q)?;
    let (Ei, _) = invert_descriptor(E, n)?;
    if n == 0 {
        return Ok(Q.clone());
    }
    let At = &Ei * A;
    let Qt = congruence(&Ei, Q);
    // crate::lyapunov solves A1' X + X A1 = C: A1 = A~', C = -Q~.
    crate::lyapunov::lyapunov(&At.transpose(), &(-Qt))
}

/// The generalised discrete Lyapunov equation `A X A' - E X E' + Q = 0`
/// (python-control's `dlyap(A, Q, None, E)`), by reduction to
/// `A~ X A~' - X + Q~ = 0` with `A~ = E^-1 A`, `Q~ = E^-1 Q E^-T`
/// ([`crate::dlyap`]). `E` must be well conditioned (module docs).
pub fn dlyap_descriptor<D: StateDim>(A: &Mat<D>, Q: &Mat<D>, E: &Mat<D>) -> Result<Mat<D>>
where
    DefaultAllocator: StateAlloc<D>,
{
    let n = A.nrows();
    check_shape("A", A, n, n)?;
    check_shape("Q", Q, n, n)?;
    check_finite("A", A)?;
    check_finite("Q", Q)?;
    let (Ei, _) = invert_descriptor(E, n)?;
    if n == 0 {
        return Ok(Q.clone());
    }
    let At = &Ei * A;
    let Qt = congruence(&Ei, Q);
    crate::stein::dlyap(&At, &Qt)
}
