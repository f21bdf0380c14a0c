//! The correction gain `K_corr` of eqs (18)-(24) and (31) from the configured
//! parameter deviations.
//!
//! The plant is the nominal model with every link's mass and inertia scaled
//! by `1 + eps_b` (`|eps_b| <= eps_I`), friction by `1 + eps_f`
//! (`|eps_f| <= eps_f,max`), the payload by `1 + eps_p`, plus a matched torque
//! disturbance `|d_j| <= d_max,j`. Only the velocity rows of `x_dot` are
//! uncertain. For the input `u_add + u_n` (known before the correction) the
//! actual and the nominal accelerations differ by
//!
//! `q_ddot - q_ddot_n = -M^-1 [sum_b eps_b tau^(b)(q, q_dot, q_ddot_n) + eps_f b + eps_p J^T f_e - d]`
//!
//! because inverse dynamics is linear in each body's inertial parameters
//! (`tau^(b)` is body b's share of RNEA). This is the `f - f_hat` and
//! `Delta B_hat u_n` of eqs (18)-(24) together; its bound (eq 18) is
//!
//! `F = |M^-1| nu / (1 - eps_I)`, `nu = eps_I sum_b |tau^(b)| + eps_f |b| + eps_p |J^T f_e| + d_max`,
//!
//! where the factor `1 / (1 - eps_I)` covers the unknown `M^-1` (the scaled
//! mass matrix lies between `(1 - eps_I) M` and `(1 + eps_I) M`). Then
//! `w = B^T K (x_dot - x_dot_n)` (eq 24) is bounded by `|w| <= |M^-1 K_22| F`.
//! The input matrix `B = (I + Delta) B_hat` has, for a uniform scaling,
//! `Delta = delta I` with `delta >= -eps_I / (1 + eps_I)`, so
//! `beta >= 1 / (1 + eps_I)` (eqs 19-22), and eq (31) becomes
//!
//! `K_corr = (1 + eps_I) (eta + |w|)`.
//!
//! With it, `s_i s_dot_i <= -eta_i |s_i|` (eq 25) holds whenever the plant is
//! inside the bounds (checked by the tests with the sign switching).

use nalgebra::Matrix3x1;

use crate::controller::{Joints, DOF};
use crate::nominal::{JointMatrix, NominalStep};
use crate::settings::UncertaintyBounds;

/// `K_corr` and the bound on `|w|` for one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CorrectionGain {
    /// Diagonal of `K_corr` (eq 31).
    pub k_corr: Joints,
    /// Bound on `|w|` (eq 24).
    pub w_bound: Joints,
    /// Bound `F` on the velocity rows of `f - f_hat` (eq 18).
    pub f_bound: Joints,
}

/// Computes [`CorrectionGain`] from the nominal terms, `K_22` (the velocity
/// block of K), the per-body inverse-dynamics magnitudes at the nominal
/// acceleration, the friction magnitudes `|b(q_dot)|` and the reaching rates.
#[allow(non_snake_case)]
pub fn correction_gain(
    n: &NominalStep,
    K22: &JointMatrix,
    body_magnitudes: &Joints,
    friction_abs: &Joints,
    bounds: &UncertaintyBounds,
    eta: &Joints,
) -> CorrectionGain {
    let eps = bounds.inertia;
    let mut load = Joints::zeros();
    for e in 0..n.shares.len() {
        let f: Matrix3x1<f64> = n.shares[e].force;
        load += n.J[e].transpose() * f;
    }
    let mut nu = Joints::zeros();
    for j in 0..DOF {
        nu[j] = eps * body_magnitudes[j]
            + bounds.friction * friction_abs[j]
            + bounds.payload * load[j].abs()
            + bounds.disturbance[j];
    }
    let f_bound = n.M_inv.abs() * nu / (1.0 - eps);
    let w_bound = (n.M_inv * K22).abs() * f_bound;
    let k_corr = (eta + w_bound) * (1.0 + eps);
    CorrectionGain {
        k_corr,
        w_bound,
        f_bound,
    }
}
