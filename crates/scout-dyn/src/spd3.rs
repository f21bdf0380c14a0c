//! Closed-form inverse of a symmetric positive definite 3 x 3 matrix.
//!
//! The adjugate over the determinant, with positive definiteness decided by
//! Sylvester's criterion (the three leading principal minors positive). For
//! the well-conditioned matrices of a control step (an arm's mass matrix, a
//! Jacobian's `J Qbar J^T`) it is several times faster than a Cholesky
//! factorisation followed by three triangular solves, with a relative error
//! of a few `cond * eps`.

use nalgebra::Matrix3;

/// `h^-1` of the symmetric part of `h`, or `None` when that is not
/// positive definite (or not finite).
pub fn spd3_inverse(h: &Matrix3<f64>) -> Option<Matrix3<f64>> {
    let a = h[(0, 0)];
    let b = 0.5 * (h[(0, 1)] + h[(1, 0)]);
    let c = 0.5 * (h[(0, 2)] + h[(2, 0)]);
    let d = h[(1, 1)];
    let e = 0.5 * (h[(1, 2)] + h[(2, 1)]);
    let f = h[(2, 2)];
    let c00 = d * f - e * e;
    let c01 = c * e - b * f;
    let c02 = b * e - c * d;
    let c11 = a * f - c * c;
    let c12 = b * c - a * e;
    let c22 = a * d - b * b;
    let det = a * c00 + b * c01 + c * c02;
    // Sylvester: a > 0, a d - b^2 > 0, det > 0 (false for NaN too).
    if !(a > 0.0 && c22 > 0.0 && det > 0.0 && det.is_finite()) {
        return None;
    }
    let r = 1.0 / det;
    Some(Matrix3::new(
        c00 * r,
        c01 * r,
        c02 * r,
        c01 * r,
        c11 * r,
        c12 * r,
        c02 * r,
        c12 * r,
        c22 * r,
    ))
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn inverse_matches_cholesky_and_refuses_indefinite() {
        // Seeded SPD matrices L L^T + 0.1 I.
        let mut x = 0.3f64;
        let mut next = || {
            x = (x * 3.7 + 0.61).fract();
            x - 0.5
        };
        for _ in 0..200 {
            let l = Matrix3::from_fn(|_, _| next());
            let h = l * l.transpose() + Matrix3::identity() * 0.1;
            let inv = spd3_inverse(&h).unwrap();
            let reference = h.cholesky().unwrap().inverse();
            assert!((inv - reference).norm() <= 1e-12 * reference.norm());
            assert!((inv * h - Matrix3::identity()).norm() < 1e-12);
        }
        let indefinite = Matrix3::new(1.0, 2.0, 0.0, 2.0, 1.0, 0.0, 0.0, 0.0, 1.0);
        assert!(spd3_inverse(&indefinite).is_none());
        assert!(spd3_inverse(&(-Matrix3::identity())).is_none());
        assert!(spd3_inverse(&Matrix3::zeros()).is_none());
        let mut nan = Matrix3::identity();
        nan[(1, 1)] = f64::NAN;
        assert!(spd3_inverse(&nan).is_none());
        // Positive leading minors of order 1 and 2 but a negative determinant.
        let last = Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0);
        assert!(spd3_inverse(&last).is_none());
    }
}
