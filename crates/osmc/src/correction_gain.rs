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

use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, U1};
use sdre::StateDim;

use crate::controller::ScoutJoints;
use crate::dims::LawAlloc;
use crate::nominal::NominalStepOf;
use crate::settings::UncertaintyBoundsOf;

/// `K_corr` and the bound on `|w|` for one step, joint dimension `J`.
#[derive(Debug, Clone, PartialEq)]
pub struct CorrectionGainOf<J: Dim>
where
    DefaultAllocator: nalgebra::allocator::Allocator<J>,
{
    /// Diagonal of `K_corr` (eq 31).
    pub k_corr: OVector<f64, J>,
    /// Bound on `|w|` (eq 24).
    pub w_bound: OVector<f64, J>,
    /// Bound `F` on the velocity rows of `f - f_hat` (eq 18).
    pub f_bound: OVector<f64, J>,
}

/// The Scout's correction gain.
pub type CorrectionGain = CorrectionGainOf<ScoutJoints>;
impl Copy for CorrectionGain {}

impl Default for CorrectionGain {
    fn default() -> Self {
        Self::zeros(crate::controller::DOF)
    }
}

impl<J: Dim> CorrectionGainOf<J>
where
    DefaultAllocator: nalgebra::allocator::Allocator<J>,
{
    /// Zero bounds for `n` joints.
    pub fn zeros(n: usize) -> Self {
        let z = OVector::<f64, J>::zeros_generic(J::from_usize(n), U1);
        CorrectionGainOf {
            k_corr: z.clone(),
            w_bound: z.clone(),
            f_bound: z,
        }
    }
}

/// Scratch of [`correction_gain`]: `n`-vectors and an `n x n` product.
#[derive(Debug, Clone)]
pub struct CorrectionWork<J: Dim>
where
    DefaultAllocator: nalgebra::allocator::Allocator<J> + nalgebra::allocator::Allocator<J, J>,
{
    load: OVector<f64, J>,
    nu: OVector<f64, J>,
    mk: OMatrix<f64, J, J>,
    product: crate::product::Product,
}

impl<J: Dim> CorrectionWork<J>
where
    DefaultAllocator: nalgebra::allocator::Allocator<J> + nalgebra::allocator::Allocator<J, J>,
{
    /// The scratch for `n` joints in the layout's joint `blocks`
    /// (`Layout::joint_blocks`).
    pub fn new(n: usize, blocks: &[Vec<usize>]) -> Self {
        let j = J::from_usize(n);
        CorrectionWork {
            load: OVector::zeros_generic(j, U1),
            nu: OVector::zeros_generic(j, U1),
            mk: OMatrix::zeros_generic(j, j),
            product: crate::product::Product::new(n, blocks),
        }
    }
}

/// Computes [`CorrectionGainOf`] into `out` from the nominal terms, `K_22`
/// (the velocity block of K), the per-body inverse-dynamics magnitudes at
/// the nominal acceleration, the friction magnitudes `|b(q_dot)|` and the
/// reaching rates (eqs 18-24, 31).
#[allow(non_snake_case, clippy::too_many_arguments)]
pub fn correction_gain<J: Dim, X: StateDim>(
    n: &NominalStepOf<J, X>,
    K22: &OMatrix<f64, J, J>,
    body_magnitudes: &OVector<f64, J>,
    friction_abs: &OVector<f64, J>,
    bounds: &UncertaintyBoundsOf<J>,
    eta: &OVector<f64, J>,
    work: &mut CorrectionWork<J>,
    out: &mut CorrectionGainOf<J>,
) where
    DefaultAllocator: LawAlloc<J, X>,
{
    let eps = bounds.inertia;
    let dof = eta.len();
    work.load.fill(0.0);
    for e in 0..n.shares.len() {
        work.load.gemv_tr(1.0, &n.J[e], &n.shares[e].force, 1.0);
    }
    for j in 0..dof {
        work.nu[j] = eps * body_magnitudes[j]
            + bounds.friction * friction_abs[j]
            + bounds.payload * work.load[j].abs()
            + bounds.disturbance[j];
    }
    work.product.mul_into(&n.M_inv, K22, &mut work.mk);
    for i in 0..dof {
        let mut f = 0.0;
        for j in 0..dof {
            f += n.M_inv[(i, j)].abs() * work.nu[j];
        }
        out.f_bound[i] = f / (1.0 - eps);
    }
    for i in 0..dof {
        let mut w = 0.0;
        for j in 0..dof {
            w += work.mk[(i, j)].abs() * out.f_bound[j];
        }
        out.w_bound[i] = w;
        out.k_corr[i] = (eta[i] + w) * (1.0 + eps);
    }
}
