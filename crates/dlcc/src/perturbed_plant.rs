//! The simulated plant: the "actual system" of Fig. 5.
//!
//! The plant is the robot model with documented, bounded deviations from the
//! controllers' nominal model (every link's mass and rotational inertia, the
//! friction of eq 41, the payload), carrying the payload with both end
//! effectors. The payload's wrench on the arms is eq (40) for the object
//! following its desired path (the grippers hold it; a centimetre of tracking
//! error changes its inertial force by far less than its weight), split
//! between the arms by the optimal distribution of eqs (43)-(46) evaluated
//! with the plant's own parameters at its actual state (the paper's model of
//! how the two grippers share the basket, [`LoadSplit::Optimal`]: a rigid
//! grasp that transmits the internal force the distribution commands), or
//! halved between them ([`LoadSplit::Equal`]: no internal force). The forces
//! are applied at every payload mass, zero included, so that the plant is
//! continuous in the mass (the optimal split adds an internal force even to
//! a zero wrench).
//!
//! Or the payload closes the chain between the grippers
//! ([`PerturbedPlant::with_closed_chain`], the model of
//! [`crate::closed_chain`]): the grippers cannot move apart, and the forces
//! on them are the constraint's.
//!
//! Or the payload hangs on two ropes ([`PerturbedPlant::with_ropes`], the
//! model of [`crate::rope`]): it has its own states, integrated with the
//! arms', and the arms feel only the rope forces at the grippers.

use nalgebra::{DMatrix, Matrix3, Vector3};
use osmc::{Joints, Reference, State, ARMS, DOF};
use scout_dyn::{
    centre_on_grip_line, equal_shares, Balance, Data, LoadDistribution, LoadSplit, Payload, Robot,
    Share,
};

use crate::closed_chain::ClosedChain;
use crate::error::{DlccError, Result};
use crate::rope::{PayloadState, Ropes};

/// The plant's friction replaces `sgn(q_dot)` by `tanh(q_dot / v)` with this
/// `v` (rad/s; see [`scout_dyn::Friction::sign_smoothing`]): a fifth of the
/// Stribeck velocity, so friction differs from eq (41) only within about
/// 0.01 rad/s of rest, and the result of a fixed-step simulation no longer
/// depends on where a step lands on the jump of `sgn`.
pub const PLANT_SIGN_SMOOTHING: f64 = 0.01;

/// Relative deviations of the plant from the nominal model (each applied to
/// every link: `m_plant = (1 + mass) m_nominal`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Deviations {
    /// Link masses (the centre of mass stays where it is).
    pub mass: f64,
    /// Link rotational inertias about their centres of mass.
    pub inertia: f64,
    /// All friction coefficients of eq (41).
    pub friction: f64,
    /// The payload mass.
    pub payload: f64,
}

impl Deviations {
    /// No deviation: the plant is the nominal model.
    pub const NONE: Deviations = Deviations {
        mass: 0.0,
        inertia: 0.0,
        friction: 0.0,
        payload: 0.0,
    };
}

/// The simulator's plant: the nominal robot perturbed by [`Deviations`], carrying
/// the payload, with its workspace.
#[derive(Debug, Clone)]
pub struct PerturbedPlant {
    robot: Robot,
    data: Data,
    payload: Payload,
    load: LoadDistribution,
    split: LoadSplit,
    ropes: Option<Ropes>,
    closed: Option<ClosedChain>,
    shares: [Share; ARMS],
    u_scratch: [f64; DOF],
    jac: [nalgebra::SMatrix<f64, 6, DOF>; ARMS],
}

fn check(name: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > -1.0 {
        Ok(())
    } else {
        Err(DlccError::InvalidParameter {
            name: name.to_string(),
            requirement: "finite and > -1".into(),
            value: v.to_string(),
        })
    }
}

impl PerturbedPlant {
    /// The plant for the nominal `robot`, its `deviations`, a payload of
    /// nominal mass `payload_mass` (kg), load-distribution weights and the
    /// split of the payload's wrench between the grippers.
    pub fn new(
        robot: &Robot,
        deviations: &Deviations,
        payload_mass: f64,
        load_weights: &[Matrix3<f64>; ARMS],
        split: LoadSplit,
    ) -> Result<PerturbedPlant> {
        check("uncertainty.mass", deviations.mass)?;
        check("uncertainty.inertia", deviations.inertia)?;
        check("uncertainty.friction", deviations.friction)?;
        check("uncertainty.payload", deviations.payload)?;
        let mut robot = robot.clone();
        for b in robot.bodies.iter_mut() {
            b.mass *= 1.0 + deviations.mass;
            b.inertia *= 1.0 + deviations.inertia;
        }
        for f in robot.friction.iter_mut() {
            f.viscous *= 1.0 + deviations.friction;
            f.dynamic *= 1.0 + deviations.friction;
            f.static_ *= 1.0 + deviations.friction;
            f.sign_smoothing = PLANT_SIGN_SMOOTHING;
        }
        let payload = Payload::point(payload_mass * (1.0 + deviations.payload))?;
        let weights = load_weights
            .iter()
            .map(|w| DMatrix::from_fn(3, 3, |i, j| w[(i, j)]))
            .collect();
        let load = LoadDistribution::new(&robot, weights)?;
        let data = robot.data();
        Ok(PerturbedPlant {
            robot,
            data,
            payload,
            load,
            split,
            ropes: None,
            closed: None,
            shares: [Share {
                force: Vector3::zeros(),
                percent: 0.0,
            }; ARMS],
            u_scratch: [0.0; DOF],
            jac: [nalgebra::SMatrix::zeros(); ARMS],
        })
    }

    /// The same plant with the payload hanging on `ropes` instead of held
    /// (the split is then unused).
    pub fn with_ropes(mut self, ropes: Ropes) -> PerturbedPlant {
        self.ropes = Some(ropes);
        self
    }

    /// The same plant with the payload closing the chain between the
    /// grippers, gripped at `grips` (offsets from its centre, one per end
    /// effector; the split is then unused).
    pub fn with_closed_chain(mut self, grips: &[Vector3<f64>]) -> Result<PerturbedPlant> {
        self.closed = Some(ClosedChain::new(&self.robot, grips, self.payload.mass)?);
        Ok(self)
    }

    /// The ropes the payload hangs on, if it does.
    pub fn ropes(&self) -> Option<&Ropes> {
        self.ropes.as_ref()
    }

    /// The plant's robot model.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The forces the payload exerts on the grippers at the last
    /// [`PerturbedPlant::acceleration`].
    pub fn shares(&self) -> &[Share; ARMS] {
        &self.shares
    }

    /// The payload as the plant sees it.
    pub fn payload(&self) -> &Payload {
        &self.payload
    }

    /// The payload's state at rest below the grippers at posture `q` (on the
    /// ropes; the zero state when it is held: it has no states then).
    pub fn payload_at_rest(&mut self, q: &Joints) -> Result<PayloadState> {
        let Some(ropes) = self.ropes else {
            return Ok(PayloadState::default());
        };
        let grip = self.end_effectors(q)?;
        Ok(PayloadState {
            p: ropes.hanging(&grip, &self.robot.gravity)?,
            v: nalgebra::Vector3::zeros(),
        })
    }

    /// Positions and velocities of the grippers at `state` (the model updated
    /// there, the Jacobians in `self.jac`).
    fn grippers(&mut self, state: &State) -> Result<[[Vector3<f64>; ARMS]; 2]> {
        self.robot
            .update(&mut self.data, state.q.as_slice(), state.qd.as_slice())?;
        let mut p = [Vector3::zeros(); ARMS];
        let mut v = [Vector3::zeros(); ARMS];
        for e in 0..ARMS {
            p[e] = self.robot.ee_pose(&self.data, e)?.translation;
            self.robot.jacobian_into(&self.data, e, &mut self.jac[e])?;
            v[e] = self.jac[e].fixed_rows::<3>(0) * state.qd;
        }
        Ok([p, v])
    }

    /// The forces the payload on its ropes exerts on the grippers at the arms'
    /// `state` and the payload's (what wrist force sensors measure); `None`
    /// when the payload is held.
    pub fn grip_forces(
        &mut self,
        state: &State,
        payload: &PayloadState,
    ) -> Result<Option<[Vector3<f64>; ARMS]>> {
        let Some(ropes) = self.ropes else {
            return Ok(None);
        };
        let [p, v] = self.grippers(state)?;
        Ok(Some(
            ropes.forces(&p, &v, payload).on_grippers(self.payload.mass),
        ))
    }

    /// `q_ddot` of eq (39) under the applied torques `tau` and the payload's
    /// acceleration: with ropes, the rope forces at the arms' `state` and the
    /// `payload`'s; held, as [`PerturbedPlant::acceleration`] (the payload's
    /// acceleration is then zero: it has no states).
    pub fn rates(
        &mut self,
        state: &State,
        payload: &PayloadState,
        tau: &Joints,
        reference: &Reference,
        qdd: &mut Joints,
        payload_acceleration: &mut Vector3<f64>,
    ) -> Result<()> {
        let Some(ropes) = self.ropes else {
            *payload_acceleration = Vector3::zeros();
            return self.acceleration(state, tau, reference, qdd);
        };
        let [p, v] = self.grippers(state)?;
        let rope = ropes.forces(&p, &v, payload);
        *payload_acceleration = rope.payload_acceleration(&self.robot.gravity);
        let forces = rope.on_grippers(self.payload.mass);
        self.set_shares(&forces);
        self.apply_shares(tau, qdd)
    }

    /// `self.shares` from the forces on the grippers: each one's share is its
    /// force's component along the total, in percent of it.
    fn set_shares(&mut self, forces: &[Vector3<f64>; ARMS]) {
        let total_force: Vector3<f64> = forces.iter().sum();
        let total_sq = total_force.norm_squared();
        for (share, f) in self.shares.iter_mut().zip(forces) {
            *share = Share {
                force: *f,
                percent: if total_sq > 0.0 {
                    100.0 * f.dot(&total_force) / total_sq
                } else {
                    0.0
                },
            };
        }
    }

    /// `q_ddot` of eq (39) under the applied torques `tau`, the payload's
    /// forces included (`reference` gives the object's desired motion and the
    /// desired joint accelerations the split uses). A payload on ropes has
    /// states of its own: [`PerturbedPlant::rates`].
    pub fn acceleration(
        &mut self,
        state: &State,
        tau: &Joints,
        reference: &Reference,
        qdd: &mut Joints,
    ) -> Result<()> {
        if self.ropes.is_some() {
            return Err(crate::error::invalid(
                "payload.attachment",
                "held (the payload on ropes has states of its own: PerturbedPlant::rates)",
                "ropes",
            ));
        }
        self.robot
            .update(&mut self.data, state.q.as_slice(), state.qd.as_slice())?;
        if let Some(closed) = self.closed.as_mut() {
            let mut forces = [Vector3::zeros(); ARMS];
            closed.accelerations(
                &self.robot,
                &mut self.data,
                state.qd.as_slice(),
                tau.as_slice(),
                qdd.as_mut_slice(),
                &mut forces,
            )?;
            self.set_shares(&forces);
            return Ok(());
        }
        let wrench = self.payload.wrench_on_arms(
            &self.robot.gravity,
            &reference.object_acceleration,
            &Vector3::zeros(),
            &Vector3::zeros(),
        );
        match self.split {
            // A point mass held at two points, on the line through them:
            // force and moment balanced.
            LoadSplit::Optimal => {
                let p0 = self.robot.ee_pose(&self.data, 0)?.translation;
                let p1 = self.robot.ee_pose(&self.data, 1)?.translation;
                let centre = centre_on_grip_line(&p0, &p1, &reference.object_position);
                self.load.distribute(
                    &self.robot,
                    &mut self.data,
                    reference.qdd.as_slice(),
                    &wrench,
                    &centre,
                    Balance::ForceAndMoment,
                    &mut self.shares,
                    &mut self.u_scratch,
                )?
            }
            LoadSplit::Equal => equal_shares(&wrench, &mut self.shares),
        }
        for e in 0..ARMS {
            self.robot.jacobian_into(&self.data, e, &mut self.jac[e])?;
        }
        self.apply_shares(tau, qdd)
    }

    /// Forward dynamics under `tau` and the forces of `self.shares` at the
    /// grippers (the model and `self.jac` at the current state).
    fn apply_shares(&mut self, tau: &Joints, qdd: &mut Joints) -> Result<()> {
        let mut total = *tau;
        for e in 0..ARMS {
            let chain = &self.robot.chains[e];
            let f = self.shares[e].force;
            let jac = &self.jac[e];
            // tau += J^T f: column k of the position Jacobian is the
            // velocity of the end-effector point for joint k.
            for &k in &chain.joints {
                total[k] += jac[(0, k)] * f.x + jac[(1, k)] * f.y + jac[(2, k)] * f.z;
            }
        }
        self.robot
            .forward_dynamics(&mut self.data, total.as_slice(), qdd.as_mut_slice())?;
        Ok(())
    }

    /// World positions of the end effectors at `q`.
    pub fn end_effectors(&mut self, q: &Joints) -> Result<[Vector3<f64>; ARMS]> {
        self.robot
            .update(&mut self.data, q.as_slice(), &[0.0; DOF])?;
        let mut p = [Vector3::zeros(); ARMS];
        for (e, pe) in p.iter_mut().enumerate() {
            *pe = self.robot.ee_pose(&self.data, e)?.translation;
        }
        Ok(p)
    }
}
