//! A payload that closes the kinematic chain between the grippers.
//!
//! The rigid grasp of [`crate::perturbed_plant`] imposes the forces the load
//! distribution (eqs 43-46) commands on free arms: nothing keeps the grippers
//! at their distance. Here the payload holds them: a rigid body gripped at
//! one point per gripper through a ball joint (MuJoCo's `connect` equality),
//! its mass `m` at the point `c = sum_i w_i p_i` fixed by the grip points
//! (`sum_i w_i = 1`, `sum_i w_i o_i = 0` for the grip offsets `o_i` from the
//! payload's centre), its rotational inertia neglected (a point mass).
//!
//! A rigid body through the grip points keeps their distances: one constraint
//! `phi = |p_0 - p_1|^2 - d^2 = 0` for two grippers, three for three. With the
//! arms' equation of motion (39) `M q_ddot + h = tau + sum_i J_i' f_i` and the
//! payload's `m (c_ddot - g) = -sum_i f_i`, eliminating the payload's motion
//! `c_ddot = J_c q_ddot + J_c_dot q_dot` (`J_c = sum_i w_i J_i`) gives
//!
//! `(M + m J_c' J_c) q_ddot = tau - h + m J_c' (g - J_c_dot q_dot) + Phi' lambda`,
//! `Phi q_ddot = -Phi_dot q_dot - 2 zeta omega Phi q_dot - omega^2 phi`,
//!
//! with `Phi = d phi / d q` and Baumgarte's stabilisation of the constraint
//! (its drift under a fixed-step integrator decays at `omega`, critically
//! damped). The force of the payload on gripper `i` is
//! `f_i = w_i m (g - c_ddot) + sum_k lambda_k d phi_k / d p_i`: the
//! internal force is the constraint's, whatever the controllers command.

use nalgebra::{Cholesky, DMatrix, DVector, Vector3, Vector6};
use scout_dyn::{Data, Robot};

use crate::error::{DlccError, Result};

/// Baumgarte's constraint stabilisation rate (rad/s): the drift of the grip
/// distances under the plant's integrator decays critically damped at this
/// rate, 100 times slower than the 0.25 ms plant step and 30 times faster
/// than the arms' closed loop.
pub const CONSTRAINT_RATE: f64 = 200.0;

/// The largest number of grippers a point-mass payload closes a chain with:
/// three grip points fix a rigid body's shape with their three distances; a
/// fourth would add redundant distance constraints.
pub const MAX_GRIPPERS: usize = 3;

/// A point-mass payload held rigidly between the grippers (see the module
/// docs), with its workspace.
#[derive(Debug, Clone)]
pub struct ClosedChain {
    mass: f64,
    weights: Vec<f64>,
    /// `(i, j, d_ij^2)` for every pair of grippers.
    pairs: Vec<(usize, usize, f64)>,
    jac: Vec<DMatrix<f64>>,
    jdqd: Vec<Vector6<f64>>,
    p: Vec<Vector3<f64>>,
    v: Vec<Vector3<f64>>,
    mass_matrix: DMatrix<f64>,
    system: DMatrix<f64>,
    jc: DMatrix<f64>,
    phi: DMatrix<f64>,
    x: DMatrix<f64>,
    schur: DMatrix<f64>,
    free: DVector<f64>,
    rhs: DVector<f64>,
    lambda: DVector<f64>,
}

fn invalid(requirement: impl Into<String>, value: impl std::fmt::Display) -> DlccError {
    crate::error::invalid("path.grip_offsets", requirement, value)
}

impl ClosedChain {
    /// The payload of `mass` kg gripped at `grips` (offsets of each gripper's
    /// point from the payload's centre, world axes at rest, one per end
    /// effector of `robot`). The centre must lie in the grip points' affine
    /// hull (between two grippers, in the plane of three), where the point
    /// mass sits.
    pub fn new(robot: &Robot, grips: &[Vector3<f64>], mass: f64) -> Result<ClosedChain> {
        let n = robot.dof();
        let arms = robot.chains.len();
        if grips.len() != arms {
            return Err(invalid(
                format!("one grip offset per end effector ({arms})"),
                grips.len(),
            ));
        }
        if !(2..=MAX_GRIPPERS).contains(&arms) {
            return Err(invalid(
                format!("2 to {MAX_GRIPPERS} grippers for a payload closing the chain"),
                arms,
            ));
        }
        if !(mass.is_finite() && mass >= 0.0) {
            return Err(crate::error::invalid(
                "payload mass",
                "finite and >= 0",
                mass,
            ));
        }
        let weights = affine_weights(grips)?;
        let mut pairs = Vec::new();
        for i in 0..arms {
            for j in i + 1..arms {
                let d = grips[i] - grips[j];
                if d.norm() < 1e-6 {
                    return Err(invalid(
                        "distinct grip points",
                        format!("{i} and {j} coincide"),
                    ));
                }
                pairs.push((i, j, d.norm_squared()));
            }
        }
        let k = pairs.len();
        Ok(ClosedChain {
            mass,
            weights,
            pairs,
            jac: vec![DMatrix::zeros(6, n); arms],
            jdqd: vec![Vector6::zeros(); arms],
            p: vec![Vector3::zeros(); arms],
            v: vec![Vector3::zeros(); arms],
            mass_matrix: DMatrix::zeros(n, n),
            system: DMatrix::zeros(n, n),
            jc: DMatrix::zeros(3, n),
            phi: DMatrix::zeros(k, n),
            x: DMatrix::zeros(n, k),
            schur: DMatrix::zeros(k, k),
            free: DVector::zeros(n),
            rhs: DVector::zeros(k),
            lambda: DVector::zeros(k),
        })
    }

    /// The payload's mass (kg).
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// The grip points' weights `w_i` of the payload's position.
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// The constraints `phi_k = |p_i - p_j|^2 - d_ij^2` at the grippers'
    /// positions `p` (m^2): zero when the payload holds them.
    pub fn violation(&self, p: &[Vector3<f64>]) -> Vec<f64> {
        self.pairs
            .iter()
            .map(|&(i, j, d2)| (p[i] - p[j]).norm_squared() - d2)
            .collect()
    }

    /// `q_ddot` of the arms holding the payload under the applied torques
    /// `tau` (friction, gravity and the plant's model in `robot`), and the
    /// payload's force on each gripper into `forces`. `data` must be
    /// updated at the state (`Robot::update` with `q` and these `qd`);
    /// `forward_dynamics` is evaluated there.
    pub fn accelerations(
        &mut self,
        robot: &Robot,
        data: &mut Data,
        qd: &[f64],
        tau: &[f64],
        qdd: &mut [f64],
        forces: &mut [Vector3<f64>],
    ) -> Result<()> {
        let n = robot.dof();
        let arms = self.weights.len();
        if qd.len() != n || tau.len() != n || qdd.len() != n || forces.len() != arms {
            return Err(crate::error::invalid(
                "closed chain",
                format!("{n} torques and accelerations, {arms} forces"),
                format!("{}, {}, {}", tau.len(), qdd.len(), forces.len()),
            ));
        }
        // The arms' free accelerations: M q_ddot_0 = tau - h.
        robot.forward_dynamics(data, tau, qdd)?;
        robot.mass_matrix_into(data, &mut self.mass_matrix)?;
        for e in 0..arms {
            robot.jacobian_into(data, e, &mut self.jac[e])?;
            robot.jacobian_dot_qd_into(data, e, &mut self.jdqd[e])?;
            self.p[e] = robot.ee_pose(data, e)?.translation;
            let mut v = Vector3::zeros();
            for c in 0..n {
                for r in 0..3 {
                    v[r] += self.jac[e][(r, c)] * qd[c];
                }
            }
            self.v[e] = v;
        }
        // J_c and J_c_dot q_dot of the payload's point.
        self.jc.fill(0.0);
        let mut jcdot_qd = Vector3::zeros();
        for e in 0..arms {
            let w = self.weights[e];
            for c in 0..n {
                for r in 0..3 {
                    self.jc[(r, c)] += w * self.jac[e][(r, c)];
                }
            }
            jcdot_qd += w * self.jdqd[e].fixed_rows::<3>(0);
        }
        // b = M q_ddot_0 + m J_c' (g - J_c_dot q_dot); A = M + m J_c' J_c.
        let pull = self.mass * (robot.gravity - jcdot_qd);
        for r in 0..n {
            let mut s = 0.0;
            for c in 0..n {
                s += self.mass_matrix[(r, c)] * qdd[c];
            }
            self.free[r] =
                s + self.jc[(0, r)] * pull.x + self.jc[(1, r)] * pull.y + self.jc[(2, r)] * pull.z;
        }
        self.system.copy_from(&self.mass_matrix);
        for r in 0..n {
            for c in 0..n {
                let mut s = 0.0;
                for k in 0..3 {
                    s += self.jc[(k, r)] * self.jc[(k, c)];
                }
                self.system[(r, c)] += self.mass * s;
            }
        }
        // Phi, and the constraint's right-hand side.
        let omega = CONSTRAINT_RATE;
        for (k, &(i, j, d2)) in self.pairs.iter().enumerate() {
            let dp = self.p[i] - self.p[j];
            let dv = self.v[i] - self.v[j];
            let da = self.jdqd[i].fixed_rows::<3>(0) - self.jdqd[j].fixed_rows::<3>(0);
            for c in 0..n {
                let mut s = 0.0;
                for r in 0..3 {
                    s += dp[r] * (self.jac[i][(r, c)] - self.jac[j][(r, c)]);
                }
                self.phi[(k, c)] = 2.0 * s;
            }
            let phi = dp.norm_squared() - d2;
            let phi_dot = 2.0 * dp.dot(&dv);
            self.rhs[k] = -2.0 * (dv.norm_squared() + dp.dot(&da))
                - 2.0 * omega * phi_dot
                - omega * omega * phi;
        }
        // q_ddot = A^-1 (b + Phi' lambda) with Phi q_ddot = rhs:
        // (Phi A^-1 Phi') lambda = rhs - Phi A^-1 b.
        let system = std::mem::replace(&mut self.system, DMatrix::zeros(0, 0));
        let chol = Cholesky::new(system).ok_or(DlccError::ClosedChainSingular {
            what: "the arms' mass matrix with the payload",
        })?;
        chol.solve_mut(&mut self.free);
        self.x.tr_copy_from(&self.phi);
        chol.solve_mut(&mut self.x);
        self.system = chol.unpack_dirty();
        self.schur.gemm(1.0, &self.phi, &self.x, 0.0);
        for k in 0..self.pairs.len() {
            let mut s = 0.0;
            for c in 0..n {
                s += self.phi[(k, c)] * self.free[c];
            }
            self.lambda[k] = self.rhs[k] - s;
        }
        let schur = std::mem::replace(&mut self.schur, DMatrix::zeros(0, 0));
        let chol = Cholesky::new(schur).ok_or(DlccError::ClosedChainSingular {
            what: "the grip constraints (the grippers at a configuration where they cannot \
                   move apart)",
        })?;
        chol.solve_mut(&mut self.lambda);
        self.schur = chol.unpack_dirty();
        for c in 0..n {
            let mut s = self.free[c];
            for k in 0..self.pairs.len() {
                s += self.x[(c, k)] * self.lambda[k];
            }
            qdd[c] = s;
        }
        // The payload's force on each gripper.
        let mut c_ddot = jcdot_qd;
        for c in 0..n {
            for r in 0..3 {
                c_ddot[r] += self.jc[(r, c)] * qdd[c];
            }
        }
        let weight = self.mass * (robot.gravity - c_ddot);
        for (e, f) in forces.iter_mut().enumerate() {
            *f = self.weights[e] * weight;
        }
        for (k, &(i, j, _)) in self.pairs.iter().enumerate() {
            let dp = self.p[i] - self.p[j];
            forces[i] += 2.0 * self.lambda[k] * dp;
            forces[j] -= 2.0 * self.lambda[k] * dp;
        }
        if qdd.iter().any(|x| !x.is_finite()) {
            return Err(DlccError::ClosedChainSingular {
                what: "the constrained accelerations (not finite)",
            });
        }
        Ok(())
    }
}

/// The weights `w` with `sum_i w_i = 1` and `sum_i w_i o_i = 0` of the
/// smallest norm: where the payload's centre sits among the grip points.
fn affine_weights(grips: &[Vector3<f64>]) -> Result<Vec<f64>> {
    let n = grips.len();
    // Rows: the 1-sum and the three coordinates.
    let a = DMatrix::from_fn(4, n, |r, c| if r == 0 { 1.0 } else { grips[c][r - 1] });
    let b = DVector::from_vec(vec![1.0, 0.0, 0.0, 0.0]);
    let svd = a.clone().svd(true, true);
    let w = svd
        .solve(&b, 1e-9)
        .map_err(|e| invalid("grip points around the payload's centre", e))?;
    let residual = (&a * &w - &b).norm();
    if residual > 1e-9 {
        return Err(invalid(
            "the payload's centre between the grip points (on their line, or in their plane)",
            format!("{residual:.3e} m off it"),
        ));
    }
    Ok(w.iter().copied().collect())
}
