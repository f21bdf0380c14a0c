//! The Christoffel-consistent Coriolis matrix.

use nalgebra::{Dim, Matrix, StorageMut, Vector6};

use crate::data::{check_len, Data};
use crate::error::ModelError;
use crate::model::Robot;
use crate::spatial::{cross_force, cross_motion};

/// `B(I, v) s = 1/2 (v x* (I s) - I (v x s) + s x* (I v))`, the body term of
/// Echeandia and Wensing applied to one motion vector `s` (`iv = I v`).
#[inline]
fn b_times(
    inertia: &nalgebra::Matrix6<f64>,
    v: &Vector6<f64>,
    iv: &Vector6<f64>,
    s: &Vector6<f64>,
) -> Vector6<f64> {
    (cross_force(v, &(inertia * s)) - inertia * cross_motion(v, s) + cross_force(s, iv)) * 0.5
}

impl Robot {
    /// Coriolis and centrifugal matrix `C(q, q_dot)` with `C q_dot` the
    /// velocity-product torques of eq (39) and `M_dot - 2 C` skew-symmetric,
    /// written into `out` (n x n), at the state of the last [`Robot::update`].
    ///
    /// It is the factorisation built from the Christoffel symbols of the first
    /// kind, computed as in Echeandia and Wensing (2021): with body Jacobians
    /// `J_b`, world spatial inertias `I_b` and velocities `v_b`,
    ///
    /// `C = sum_b J_b^T (I_b J_b_dot + B_b J_b)`,
    /// `B_b = 1/2 (v_b x* I_b - I_b v_b x + (I_b v_b) xbar*)`,
    ///
    /// where `(h xbar*) s = s x* h`. Column `j` of `J_b` is the joint axis
    /// `S_j` for every ancestor `j` of `b` (and `b` itself) in the tree, so
    /// `C_ij = S_i^T sum_{b in subtree(m)} (I_b S_j_dot + B_b S_j)` with `m`
    /// the descendant of `i` and `j` when one is an ancestor of the other,
    /// and `C_ij = 0` otherwise. Since `B_b + B_b^T = I_b_dot`,
    /// `C + C^T = M_dot`. O(n d) for depth `d`, allocation-free.
    pub fn coriolis_matrix_into<R: Dim, C: Dim, S: StorageMut<f64, R, C>>(
        &self,
        data: &mut Data,
        out: &mut Matrix<f64, R, C, S>,
    ) -> Result<(), ModelError> {
        let n = self.dof();
        check_len("Coriolis matrix rows", out.nrows(), n)?;
        check_len("Coriolis matrix columns", out.ncols(), n)?;
        check_len("data", data.bodies.len(), n)?;
        out.fill(0.0);
        // w[b n + j] = B_b S_j for j an ancestor of b (or b), then summed over
        // the subtree: w[k n + j] = sum_{b in subtree(k)} B_b S_j.
        let w = &mut data.scratch_w;
        for b in 0..n {
            let st = &data.bodies[b];
            let iv = st.inertia * st.v;
            let mut j = Some(b);
            while let Some(a) = j {
                w[b * n + a] = b_times(&st.inertia, &st.v, &iv, &data.bodies[a].s);
                j = self.bodies[a].parent;
            }
        }
        for b in (0..n).rev() {
            let mut j = self.bodies[b].parent;
            let p = j.unwrap_or(0);
            while let Some(a) = j {
                let below = w[b * n + a];
                w[p * n + a] += below;
                j = self.bodies[a].parent;
            }
        }
        for k in 0..n {
            let st = &data.bodies[k];
            let mut i = Some(k);
            while let Some(a) = i {
                let sa = &data.bodies[a];
                // C[a, k] and C[k, a], both with m = k.
                out[(a, k)] = sa.s.dot(&(st.composite * st.sdot + w[k * n + k]));
                if a != k {
                    out[(k, a)] = st.s.dot(&(st.composite * sa.sdot + w[k * n + a]));
                }
                i = self.bodies[a].parent;
            }
        }
        Ok(())
    }
}
