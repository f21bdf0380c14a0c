//! The controller's nominal model at one state: the SDC pair (eqs 48-50),
//! `B_dot`, and the compensation `u_add` of eq (51) with the load
//! feed-forward (eqs 40-46), for any layout.

use nalgebra::{
    DMatrix, DefaultAllocator, Dim, Matrix3, OMatrix, OVector, SMatrix, Vector3, U1, U3, U6,
};
use scout_dyn::{
    equal_shares, grip_centre, Balance, Data, Layout, LoadDistribution, LoadSplit, Payload, Robot,
    Share,
};
use sdre::StateDim;

use crate::controller::{ReferenceOf, ScoutJoints, ScoutStates, StateOf, ARMS, DOF, STATES};
use crate::dims::{check_dim, dim, LawAlloc};
use crate::error::ControlError;
use crate::product::Product;
use crate::spd_inverse::SpdInverse;

/// A matrix on the Scout's state `x = [q; q_dot]` (`STATES x STATES`):
/// `A(x)`, `S`, the weight `Q` and the Riccati gain `K`.
pub type StateMatrix = SMatrix<f64, STATES, STATES>;
/// The Scout's input matrix `B(x)` (`STATES x DOF`).
pub type InputMatrix = SMatrix<f64, STATES, DOF>;
/// A matrix on the Scout's joints (`DOF x DOF`): `M(q)`, `C`, the weight `R`.
pub type JointMatrix = SMatrix<f64, DOF, DOF>;

/// The nominal model terms of one control step, joint dimension `J`, state
/// dimension `X`.
#[allow(non_snake_case)]
#[derive(Debug, Clone)]
pub struct NominalStepOf<J: Dim, X: StateDim>
where
    DefaultAllocator: LawAlloc<J, X>,
{
    /// Mass matrix `M(q)`.
    pub M: OMatrix<f64, J, J>,
    /// `M^-1`.
    pub M_inv: OMatrix<f64, J, J>,
    /// `C(q, q_dot)` (Christoffel-consistent).
    pub C: OMatrix<f64, J, J>,
    /// `C(q, q_dot)` plus the viscous friction `B_v`.
    pub C_v: OMatrix<f64, J, J>,
    /// `M_dot = C + C^T`.
    pub M_dot: OMatrix<f64, J, J>,
    /// `A(x) = [[0, I], [0, -M^-1 (C + B_v)]]` (eqs 48-50).
    pub A: OMatrix<f64, X, X>,
    /// `B(x) = [[0], [M^-1]]`.
    pub B: OMatrix<f64, X, J>,
    /// `S = B R^-1 B^T`.
    pub S: OMatrix<f64, X, X>,
    /// `u_add = G + b_nl(q_dot) - J^T f_e` (eq 51 with `f_e,i` the force the
    /// payload exerts on arm i; the paper writes the sign for the force the
    /// arm exerts on the payload).
    pub u_add: OVector<f64, J>,
    /// Gravity torque.
    pub G: OVector<f64, J>,
    /// Friction torque `b(q_dot)` of eq (41) at the measured speeds.
    pub friction: OVector<f64, J>,
    /// Share of the payload carried by each arm.
    pub shares: Vec<Share>,
    /// End-effector positions (world).
    pub p: Vec<Vector3<f64>>,
    /// Position Jacobians of the arms (3 x n each; zero outside the arm).
    pub J: Vec<OMatrix<f64, U3, J>>,
}

/// The Scout's nominal terms.
pub type NominalStep = NominalStepOf<ScoutJoints, ScoutStates>;

/// Evaluates [`NominalStepOf`] for the nominal robot; owns the workspaces.
#[allow(non_snake_case)]
#[derive(Debug, Clone)]
pub struct NominalModelOf<J: Dim, X: StateDim>
where
    DefaultAllocator: LawAlloc<J, X>,
{
    robot: Robot,
    layout: Layout,
    data: Data,
    load: LoadDistribution,
    split: LoadSplit,
    payload: Payload,
    R_inv: OMatrix<f64, J, J>,
    /// True when `R^-1` is diagonal (Table IV's weights): `M^-1 R^-1` is
    /// then a scaling of `M^-1`'s columns.
    R_inv_diagonal: bool,
    /// `M^-1` by the layout's joint blocks.
    inverse: SpdInverse,
    /// Geometric Jacobians (6 x n) of the end effectors.
    jacobians: Vec<OMatrix<f64, U6, J>>,
    /// Scratch: `n x n` products, joint vectors.
    product: Product,
    w: OMatrix<f64, J, J>,
    w2: OMatrix<f64, J, J>,
    v: OVector<f64, J>,
    v2: OVector<f64, J>,
    u_scratch: Vec<f64>,
    /// The latest terms.
    pub step: NominalStepOf<J, X>,
}

/// The Scout's nominal model.
pub type NominalModel = NominalModelOf<ScoutJoints, ScoutStates>;

impl NominalModel {
    /// Checks that `robot` is the Scout's shape and prepares the workspaces.
    #[allow(non_snake_case)]
    pub fn new(
        robot: Robot,
        R: &JointMatrix,
        load_weights: &[Matrix3<f64>; ARMS],
        payload_mass: f64,
    ) -> Result<NominalModel, ControlError> {
        let weights = load_weights
            .iter()
            .map(|w| DMatrix::from_column_slice(3, 3, w.as_slice()))
            .collect();
        NominalModelOf::for_robot(robot, R, weights, payload_mass)
    }
}

impl<J: Dim, X: StateDim> NominalModelOf<J, X>
where
    DefaultAllocator: LawAlloc<J, X>,
{
    /// Prepares the workspaces for `robot`, whose joints must fill `J`
    /// (and `2 n` states `X`), with input weight `R` and one load weight
    /// per arm.
    #[allow(non_snake_case)]
    pub fn for_robot(
        robot: Robot,
        R: &OMatrix<f64, J, J>,
        load_weights: Vec<DMatrix<f64>>,
        payload_mass: f64,
    ) -> Result<Self, ControlError> {
        let layout = robot.layout();
        let n = layout.inputs();
        if check_dim::<J>("joints", n).is_err() || check_dim::<X>("states", 2 * n).is_err() {
            return Err(ControlError::UnsupportedModel(format!(
                "the fixed-size controllers need {} joints ({} states), the robot has {n}: \
                 use the dynamic-size controllers for this layout",
                J::try_to_usize().unwrap_or(n),
                X::try_to_usize().unwrap_or(2 * n),
            )));
        }
        if layout.arm_count() == 0 {
            return Err(ControlError::UnsupportedModel(
                "the robot has no end effector".into(),
            ));
        }
        if R.nrows() != n {
            return Err(ControlError::Dimension {
                name: "R rows",
                expected: n,
                found: R.nrows(),
            });
        }
        let R_inv = R
            .clone()
            .try_inverse()
            .ok_or(ControlError::InvalidSetting {
                name: "R",
                reason: "must be invertible".into(),
            })?;
        let load = LoadDistribution::new(&robot, load_weights)?;
        let payload = Payload::point(payload_mass)?;
        let data = robot.data();
        let (j, x) = (dim::<J>(n), dim::<X>(2 * n));
        let arms = layout.arm_count();
        let jj = || OMatrix::<f64, J, J>::zeros_generic(j, j);
        let jv = || OVector::<f64, J>::zeros_generic(j, U1);
        let xx = || OMatrix::<f64, X, X>::zeros_generic(x, x);
        let mut A = xx();
        for i in 0..n {
            A[(i, n + i)] = 1.0;
        }
        let blocks = layout.joint_blocks();
        Ok(NominalModelOf {
            product: Product::new(n, &blocks),
            inverse: SpdInverse::new(blocks),
            layout,
            robot,
            data,
            load,
            split: LoadSplit::Optimal,
            payload,
            R_inv_diagonal: (0..n).all(|c| (0..n).all(|r| r == c || R_inv[(r, c)] == 0.0)),
            R_inv: (&R_inv + R_inv.transpose()) * 0.5,
            jacobians: vec![OMatrix::<f64, U6, J>::zeros_generic(U6, j); arms],
            w: jj(),
            w2: jj(),
            v: jv(),
            v2: jv(),
            u_scratch: vec![0.0; n],
            step: NominalStepOf {
                M: OMatrix::identity_generic(j, j),
                M_inv: OMatrix::identity_generic(j, j),
                C: jj(),
                C_v: jj(),
                M_dot: jj(),
                A,
                B: OMatrix::<f64, X, J>::zeros_generic(x, j),
                S: xx(),
                u_add: jv(),
                G: jv(),
                friction: jv(),
                shares: vec![
                    Share {
                        force: Vector3::zeros(),
                        percent: 0.0,
                    };
                    arms
                ],
                p: vec![Vector3::zeros(); arms],
                J: vec![OMatrix::<f64, U3, J>::zeros_generic(U3, j); arms],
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

    /// The robot's layout.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// `R^-1`.
    #[allow(non_snake_case)]
    pub fn R_inv(&self) -> &OMatrix<f64, J, J> {
        &self.R_inv
    }

    /// The workspace of the robot model (for further model queries at the
    /// state of the last [`NominalModelOf::evaluate`]).
    pub fn data_mut(&mut self) -> &mut Data {
        &mut self.data
    }

    /// Evaluates every nominal term at `state`, with the load feed-forward for
    /// the reference's object acceleration and joint accelerations.
    pub fn evaluate(
        &mut self,
        state: &StateOf<J>,
        reference: &ReferenceOf<J>,
    ) -> Result<(), ControlError> {
        let robot = &self.robot;
        let n = self.layout.inputs();
        let st = &mut self.step;
        robot.update(&mut self.data, state.q.as_slice(), state.qd.as_slice())?;
        robot.mass_matrix_into(&self.data, &mut st.M)?;
        robot.coriolis_matrix_into(&mut self.data, &mut st.C)?;
        robot.gravity_into(&self.data, &mut st.G)?;
        for (e, jac) in self.jacobians.iter_mut().enumerate() {
            robot.jacobian_into(&self.data, e, jac)?;
            st.p[e] = robot.ee_pose(&self.data, e)?.translation;
            st.J[e].copy_from(&jac.fixed_rows::<3>(0));
        }
        if !self
            .inverse
            .invert(st.M.as_slice(), n, st.M_inv.as_mut_slice())
        {
            return Err(scout_dyn::ModelError::Singular {
                what: "mass matrix",
            }
            .into());
        }
        st.C_v.copy_from(&st.C);
        for k in 0..n {
            st.C_v[(k, k)] += robot.friction[k].viscous;
        }
        st.M_dot.copy_from(&st.C);
        for c in 0..n {
            for r in 0..n {
                st.M_dot[(r, c)] += st.C[(c, r)];
            }
        }
        // A_22 = -M^-1 (C + B_v), B_2 = M^-1, S_22 = M^-1 R^-1 M^-1
        // (symmetrised); the other blocks are fixed from construction.
        self.product.mul_into(&st.M_inv, &st.C_v, &mut self.w);
        if self.R_inv_diagonal {
            for c in 0..n {
                let r_c = self.R_inv[(c, c)];
                for r in 0..n {
                    self.w2[(r, c)] = st.M_inv[(r, c)] * r_c;
                }
            }
        } else {
            self.product.mul_into(&st.M_inv, &self.R_inv, &mut self.w2);
        }
        for c in 0..n {
            for r in 0..n {
                st.A[(n + r, n + c)] = -self.w[(r, c)];
                st.B[(n + r, c)] = st.M_inv[(r, c)];
            }
        }
        self.product.mul_into(&self.w2, &st.M_inv, &mut self.w);
        for c in 0..n {
            for r in 0..n {
                st.S[(n + r, n + c)] = (self.w[(r, c)] + self.w[(c, r)]) * 0.5;
            }
        }
        if let Some(forces) = &reference.grip_forces {
            if st.shares.len() != forces.len() {
                return Err(ControlError::Dimension {
                    name: "measured grip forces (one per end effector)",
                    expected: st.shares.len(),
                    found: forces.len(),
                });
            }
            measured_shares(forces, &mut st.shares);
        } else {
            self.model_shares(state, reference)?;
        }
        let (robot, st) = (&self.robot, &mut self.step);
        for k in 0..n {
            let nonlinear = robot.friction[k].nonlinear(state.qd[k]);
            st.friction[k] = robot.friction[k].viscous * state.qd[k] + nonlinear;
            st.u_add[k] = st.G[k] + nonlinear;
        }
        for e in 0..st.J.len() {
            st.u_add.gemv_tr(-1.0, &st.J[e], &st.shares[e].force, 1.0);
        }
        Ok(())
    }

    /// The modelled load feed-forward into `step.shares`: eq (40) for the
    /// desired object motion, split by eqs (43)-(46) at the current state
    /// with the desired accelerations (or halved).
    fn model_shares(
        &mut self,
        state: &StateOf<J>,
        reference: &ReferenceOf<J>,
    ) -> Result<(), ControlError> {
        let robot = &self.robot;
        let st = &mut self.step;
        let wrench = self.payload.wrench_on_arms(
            &robot.gravity,
            &reference.object_acceleration,
            &Vector3::zeros(),
            &Vector3::zeros(),
        );
        // Evaluated at every mass, zero included, so that the feed-forward is
        // continuous in the payload: the optimal split adds an internal force
        // even to a zero wrench. A point mass held at two points hangs on
        // the line through them, so its moment is balanced too (eq 43 with
        // moments).
        match self.split {
            LoadSplit::Optimal => {
                // Rigid-body inverse dynamics at the desired accelerations
                // from the terms already at hand (no second RNEA pass).
                self.v.gemv(1.0, &st.M, &reference.qdd, 0.0);
                self.v2.gemv(1.0, &st.C, &state.qd, 0.0);
                self.v += &self.v2;
                self.v += &st.G;
                let centre = grip_centre(&st.p, &reference.object_position);
                self.load.distribute_torques(
                    robot,
                    &mut self.data,
                    self.v.as_slice(),
                    &wrench,
                    &centre,
                    Balance::ForceAndMoment,
                    &mut st.shares,
                    &mut self.u_scratch,
                )?;
            }
            LoadSplit::Equal => equal_shares(&wrench, &mut st.shares),
        }
        Ok(())
    }

    /// `sum_b |(J_b^T f_b)_j|` at the state of the last evaluation and joint
    /// accelerations `qdd` (see [`Robot::rnea_body_magnitudes_into`]).
    pub fn body_magnitudes(
        &mut self,
        qdd: &OVector<f64, J>,
        out: &mut OVector<f64, J>,
    ) -> Result<(), ControlError> {
        self.robot.rnea_body_magnitudes_into(
            &mut self.data,
            qdd.as_slice(),
            true,
            out.as_mut_slice(),
        )?;
        Ok(())
    }
}

/// The shares of measured grip forces: each arm's force as given, its
/// percent the projection on the total, as for the model split (eq 46).
fn measured_shares(forces: &[Vector3<f64>], shares: &mut [Share]) {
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
