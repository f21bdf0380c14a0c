//! The controller's nominal model at one state: the SDC pair (eqs 48-50),
//! `B_dot`, and the compensation `u_add` of eq (51) with the load
//! feed-forward (eqs 40-46).

use nalgebra::{Matrix3, SMatrix, Vector3};
use scout_dyn::{
    centre_on_grip_line, equal_shares, Balance, Data, LoadDistribution, LoadSplit, Payload, Robot,
    Share, Terms,
};

use crate::controller::{Joints, Reference, State, ARMS, DOF, STATES};
use crate::error::ControlError;

/// A matrix on the state `x = [q; q_dot]` (`STATES x STATES`): `A(x)`,
/// `S`, the weight `Q` and the Riccati gain `K`.
pub type StateMatrix = SMatrix<f64, STATES, STATES>;
/// The input matrix `B(x)` (`STATES x DOF`): joint torques to the state rate.
pub type InputMatrix = SMatrix<f64, STATES, DOF>;
/// A matrix on the joints (`DOF x DOF`): `M(q)`, `C`, the weight `R`.
pub type JointMatrix = SMatrix<f64, DOF, DOF>;

/// The nominal model terms of one control step.
#[allow(non_snake_case)]
#[derive(Debug, Clone)]
pub struct NominalStep {
    /// Mass matrix `M(q)` and its inverse.
    pub M: JointMatrix,
    /// `M^-1`.
    pub M_inv: JointMatrix,
    /// `C(q, q_dot)` (Christoffel-consistent) plus the viscous friction `B_v`.
    pub C_v: JointMatrix,
    /// `M_dot = C + C^T`.
    pub M_dot: JointMatrix,
    /// `A(x) = [[0, I], [0, -M^-1 (C + B_v)]]` (eqs 48-50).
    pub A: StateMatrix,
    /// `B(x) = [[0], [M^-1]]`.
    pub B: InputMatrix,
    /// `S = B R^-1 B^T`.
    pub S: StateMatrix,
    /// `u_add = G + b_nl(q_dot) - J^T f_e` (eq 51 with `f_e,i` the force the
    /// payload exerts on arm i; the paper writes the sign for the force the
    /// arm exerts on the payload).
    pub u_add: Joints,
    /// Gravity torque.
    pub G: Joints,
    /// Friction torque `b(q_dot)` of eq (41) at the measured speeds.
    pub friction: Joints,
    /// Share of the payload carried by each arm.
    pub shares: [Share; ARMS],
    /// End-effector positions (world).
    pub p: [Vector3<f64>; ARMS],
    /// Position Jacobians of both arms (3 x 6 each; zero outside the arm).
    pub J: [SMatrix<f64, 3, DOF>; ARMS],
}

/// Evaluates [`NominalStep`] for the nominal robot; owns the workspaces.
#[derive(Debug, Clone)]
pub struct NominalModel {
    robot: Robot,
    data: Data,
    terms: Terms<DOF, ARMS>,
    load: LoadDistribution,
    split: LoadSplit,
    payload: Payload,
    R_inv: JointMatrix,
    u_scratch: [f64; DOF],
    /// The latest terms.
    pub step: NominalStep,
}

impl NominalModel {
    /// Checks that `robot` is two 3-DOF arms and prepares the workspaces.
    #[allow(non_snake_case)]
    pub fn new(
        robot: Robot,
        R: &JointMatrix,
        load_weights: &[Matrix3<f64>; ARMS],
        payload_mass: f64,
    ) -> Result<NominalModel, ControlError> {
        if robot.dof() != DOF
            || robot.chains.len() != ARMS
            || robot.chains.iter().any(|c| c.dof() != 3)
        {
            return Err(ControlError::UnsupportedModel(format!(
                "need two chains of 3 joints, got {} chains with {:?} joints",
                robot.chains.len(),
                robot.chains.iter().map(|c| c.dof()).collect::<Vec<_>>()
            )));
        }
        let R_inv = R.try_inverse().ok_or(ControlError::InvalidSetting {
            name: "R",
            reason: "must be invertible".into(),
        })?;
        let weights = load_weights
            .iter()
            .map(|w| nalgebra::DMatrix::from_fn(3, 3, |i, j| w[(i, j)]))
            .collect();
        let load = LoadDistribution::new(&robot, weights)?;
        let payload = Payload::point(payload_mass)?;
        let data = robot.data();
        Ok(NominalModel {
            robot,
            data,
            terms: Terms::default(),
            load,
            split: LoadSplit::Optimal,
            payload,
            R_inv: (R_inv + R_inv.transpose()) * 0.5,
            u_scratch: [0.0; DOF],
            step: NominalStep {
                M: JointMatrix::identity(),
                M_inv: JointMatrix::identity(),
                C_v: JointMatrix::zeros(),
                M_dot: JointMatrix::zeros(),
                A: StateMatrix::zeros(),
                B: InputMatrix::zeros(),
                S: StateMatrix::zeros(),
                u_add: Joints::zeros(),
                G: Joints::zeros(),
                friction: Joints::zeros(),
                shares: [Share {
                    force: Vector3::zeros(),
                    percent: 0.0,
                }; ARMS],
                p: [Vector3::zeros(); ARMS],
                J: [SMatrix::zeros(); ARMS],
            },
        })
    }

    /// How the load feed-forward splits the payload between the arms
    /// (default: the optimal distribution of eqs 43-46).
    pub fn set_load_split(&mut self, split: LoadSplit) {
        self.split = split;
    }

    /// The nominal robot.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// `R^-1`.
    #[allow(non_snake_case)]
    pub fn R_inv(&self) -> &JointMatrix {
        &self.R_inv
    }

    /// The workspace of the robot model (for further model queries at the
    /// state of the last [`NominalModel::evaluate`]).
    pub fn data_mut(&mut self) -> &mut Data {
        &mut self.data
    }

    /// Evaluates every nominal term at `state`, with the load feed-forward for
    /// the reference's object acceleration and joint accelerations.
    pub fn evaluate(&mut self, state: &State, reference: &Reference) -> Result<(), ControlError> {
        let robot = &self.robot;
        robot.terms(
            &mut self.data,
            state.q.as_slice(),
            state.qd.as_slice(),
            &mut self.terms,
        )?;
        let t = &self.terms;
        let st = &mut self.step;
        st.M = t.M;
        st.M_inv = invert_spd_by_arm(&t.M).ok_or(scout_dyn::ModelError::Singular {
            what: "mass matrix",
        })?;
        st.C_v = t.C;
        for k in 0..DOF {
            st.C_v[(k, k)] += robot.friction[k].viscous;
        }
        st.M_dot = t.C + t.C.transpose();
        st.A = StateMatrix::zeros();
        st.B = InputMatrix::zeros();
        for i in 0..DOF {
            st.A[(i, DOF + i)] = 1.0;
        }
        let w = -(st.M_inv * st.C_v);
        st.A.fixed_view_mut::<DOF, DOF>(DOF, DOF).copy_from(&w);
        st.B.fixed_view_mut::<DOF, DOF>(DOF, 0).copy_from(&st.M_inv);
        st.S = StateMatrix::zeros();
        let s22 = st.M_inv * self.R_inv * st.M_inv;
        st.S.fixed_view_mut::<DOF, DOF>(DOF, DOF)
            .copy_from(&((s22 + s22.transpose()) * 0.5));
        st.G = t.G;
        for e in 0..ARMS {
            st.p[e] = t.p[e];
            st.J[e] = t.J[e].fixed_rows::<3>(0).into_owned();
        }
        if let Some(forces) = reference.grip_forces {
            measured_shares(&forces, &mut st.shares);
        } else {
            self.model_shares(state, reference)?;
        }
        let (robot, t, st) = (&self.robot, &self.terms, &mut self.step);
        for k in 0..DOF {
            let nonlinear = robot.friction[k].nonlinear(state.qd[k]);
            st.friction[k] = robot.friction[k].viscous * state.qd[k] + nonlinear;
            st.u_add[k] = t.G[k] + nonlinear;
        }
        for e in 0..ARMS {
            st.u_add -= st.J[e].transpose() * st.shares[e].force;
        }
        Ok(())
    }

    /// The modelled load feed-forward: eq (40) for the desired object motion,
    /// split by eqs (43)-(46) at the current state with the desired
    /// accelerations (or halved), into `step.shares`.
    fn model_shares(&mut self, state: &State, reference: &Reference) -> Result<(), ControlError> {
        let robot = &self.robot;
        let t = &self.terms;
        let st = &mut self.step;
        let wrench = self.payload.wrench_on_arms(
            &robot.gravity,
            &reference.object_acceleration,
            &Vector3::zeros(),
            &Vector3::zeros(),
        );
        // Evaluated at every mass, zero included, so that the feed-forward is
        // continuous in the payload: the optimal split adds an internal force
        // even to a zero wrench. The payload is a point mass held at two
        // points, on the line through them, so its moment is balanced too
        // (eq 43 with moments).
        match self.split {
            LoadSplit::Optimal => {
                // Rigid-body inverse dynamics at the desired accelerations
                // from the terms already at hand (no second RNEA pass).
                let tau_rb = t.M * reference.qdd + t.C * state.qd + t.G;
                self.load.distribute_torques(
                    robot,
                    &mut self.data,
                    tau_rb.as_slice(),
                    &wrench,
                    &centre_on_grip_line(&st.p[0], &st.p[1], &reference.object_position),
                    Balance::ForceAndMoment,
                    &mut st.shares,
                    &mut self.u_scratch,
                )?;
            }
            LoadSplit::Equal => equal_shares(&wrench, &mut st.shares),
        }
        Ok(())
    }
}

/// The shares of measured grip forces: each arm's force as given, its
/// percent the projection on the total, as for the model split (eq 46).
fn measured_shares(forces: &[Vector3<f64>; ARMS], shares: &mut [Share; ARMS]) {
    let total: Vector3<f64> = forces.iter().sum();
    let total_sq = total.norm_squared();
    for (share, f) in shares.iter_mut().zip(forces) {
        *share = Share {
            force: *f,
            percent: if total_sq > 0.0 {
                100.0 * f.dot(&total) / total_sq
            } else {
                0.0
            },
        };
    }
}

/// The inverse of a symmetric positive definite 6 x 6 matrix such as `M` or
/// `K_22`, symmetric; per arm (two closed-form 3 x 3 inverses) when it has no
/// cross-arm entries (the mass matrix of two arms on a fixed base, the gain
/// of split Riccati problems), else by a 6 x 6 Cholesky factorisation.
/// `None` when it is not positive definite.
#[allow(non_snake_case)]
pub(crate) fn invert_spd_by_arm(M: &JointMatrix) -> Option<JointMatrix> {
    let uncoupled = (0..3).all(|i| (3..6).all(|j| M[(i, j)] == 0.0 && M[(j, i)] == 0.0));
    if uncoupled {
        // spd3_inverse returns symmetric blocks.
        let mut inv = JointMatrix::zeros();
        for a in 0..ARMS {
            let block: Matrix3<f64> = M.fixed_view::<3, 3>(3 * a, 3 * a).into_owned();
            let block_inv = scout_dyn::spd3_inverse(&block)?;
            inv.fixed_view_mut::<3, 3>(3 * a, 3 * a)
                .copy_from(&block_inv);
        }
        Some(inv)
    } else {
        let inv = M.cholesky()?.inverse();
        Some((inv + inv.transpose()) * 0.5)
    }
}

impl NominalModel {
    /// `sum_b |(J_b^T f_b)_j|` at the state of the last evaluation and joint
    /// accelerations `qdd` (see [`Robot::rnea_body_magnitudes_into`]).
    pub fn body_magnitudes(&mut self, qdd: &Joints, out: &mut Joints) -> Result<(), ControlError> {
        self.robot.rnea_body_magnitudes_into(
            &mut self.data,
            qdd.as_slice(),
            true,
            out.as_mut_slice(),
        )?;
        Ok(())
    }
}
