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

use nalgebra::allocator::Allocator;
use nalgebra::{DMatrix, DefaultAllocator, Dim, OVector, Vector3};
use osmc::{ReferenceOf, StateOf, ARMS};
use scout_dyn::{
    equal_shares, grip_centre, Balance, Data, LoadDistribution, LoadSplit, Payload, Robot, Share,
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

/// The arms' state as slices.
struct Motion<'a> {
    q: &'a [f64],
    qd: &'a [f64],
}

impl<'a> Motion<'a> {
    fn of<J: Dim>(state: &'a StateOf<J>) -> Self
    where
        DefaultAllocator: Allocator<J>,
    {
        Motion {
            q: state.q.as_slice(),
            qd: state.qd.as_slice(),
        }
    }
}

/// What the plant takes from the reference: the payload's desired motion
/// and the desired joint accelerations.
struct Desired<'a> {
    qdd: &'a [f64],
    object_acceleration: Vector3<f64>,
    object_position: Vector3<f64>,
}

impl<'a> Desired<'a> {
    fn of<J: Dim>(reference: &'a ReferenceOf<J>) -> Self
    where
        DefaultAllocator: Allocator<J>,
    {
        Desired {
            qdd: reference.qdd.as_slice(),
            object_acceleration: reference.object_acceleration,
            object_position: reference.object_position,
        }
    }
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
    closed_forces: Vec<Vector3<f64>>,
    shares: Vec<Share>,
    u_scratch: Vec<f64>,
    jac: Vec<DMatrix<f64>>,
    grip: Vec<Vector3<f64>>,
    total: Vec<f64>,
    zero_speed: Vec<f64>,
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
    /// nominal mass `payload_mass` (kg), load-distribution weights (one
    /// per end effector, sized by its joints) and the split of the payload's
    /// wrench between the grippers.
    pub fn new(
        robot: &Robot,
        deviations: &Deviations,
        payload_mass: f64,
        load_weights: &[DMatrix<f64>],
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
        let load = LoadDistribution::new(&robot, load_weights.to_vec())?;
        let data = robot.data();
        let (n, arms) = (robot.dof(), robot.chains.len());
        Ok(PerturbedPlant {
            robot,
            data,
            payload,
            load,
            split,
            ropes: None,
            closed: None,
            closed_forces: vec![Vector3::zeros(); arms],
            shares: vec![
                Share {
                    force: Vector3::zeros(),
                    percent: 0.0,
                };
                arms
            ],
            u_scratch: vec![0.0; n],
            jac: vec![DMatrix::zeros(6, n); arms],
            grip: vec![Vector3::zeros(); arms],
            total: vec![0.0; n],
            zero_speed: vec![0.0; n],
        })
    }

    /// The same plant with the payload hanging on `ropes` instead of held
    /// (the split is then unused); the ropes hang from two grippers, so a
    /// robot of another number of end effectors is refused.
    pub fn with_ropes(mut self, ropes: Ropes) -> Result<PerturbedPlant> {
        let arms = self.robot.chains.len();
        if arms != ARMS {
            return Err(crate::error::invalid(
                "payload.attachment",
                format!("\"rigid\" or \"halved\" for a robot of {arms} end effectors (ropes hang from two grippers)"),
                "ropes",
            ));
        }
        self.ropes = Some(ropes);
        Ok(self)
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
    pub fn shares(&self) -> &[Share] {
        &self.shares
    }

    /// The payload as the plant sees it.
    pub fn payload(&self) -> &Payload {
        &self.payload
    }

    /// The payload's state at rest below the grippers at posture `q` (on the
    /// ropes; the zero state when it is held: it has no states then).
    pub fn payload_at_rest(&mut self, q: &[f64]) -> Result<PayloadState> {
        let Some(ropes) = self.ropes else {
            return Ok(PayloadState::default());
        };
        let p = self.end_effectors(q)?;
        let grip = [p[0], p[1]];
        Ok(PayloadState {
            p: ropes.hanging(&grip, &self.robot.gravity)?,
            v: nalgebra::Vector3::zeros(),
        })
    }

    /// Positions and velocities of the grippers at `state` (the model updated
    /// there, the Jacobians in `self.jac`); the two grippers of a payload on
    /// ropes.
    fn grippers(&mut self, state: &Motion<'_>) -> Result<[[Vector3<f64>; ARMS]; 2]> {
        self.robot.update(&mut self.data, state.q, state.qd)?;
        let mut p = [Vector3::zeros(); ARMS];
        let mut v = [Vector3::zeros(); ARMS];
        for e in 0..ARMS {
            p[e] = self.robot.ee_pose(&self.data, e)?.translation;
            self.robot.jacobian_into(&self.data, e, &mut self.jac[e])?;
            let jac = &self.jac[e];
            for (k, qd) in state.qd.iter().enumerate() {
                v[e] += Vector3::new(jac[(0, k)], jac[(1, k)], jac[(2, k)]) * *qd;
            }
        }
        Ok([p, v])
    }

    /// The forces the payload on its ropes exerts on the grippers at the arms'
    /// `state` and the payload's (what wrist force sensors measure); `None`
    /// when the payload is held.
    pub fn grip_forces<J: Dim>(
        &mut self,
        state: &StateOf<J>,
        payload: &PayloadState,
    ) -> Result<Option<[Vector3<f64>; ARMS]>>
    where
        DefaultAllocator: Allocator<J>,
    {
        let Some(ropes) = self.ropes else {
            return Ok(None);
        };
        let [p, v] = self.grippers(&Motion::of(state))?;
        Ok(Some(
            ropes.forces(&p, &v, payload).on_grippers(self.payload.mass),
        ))
    }

    /// `q_ddot` of eq (39) under the applied torques `tau` and the payload's
    /// acceleration: with ropes, the rope forces at the arms' `state` and the
    /// `payload`'s; held, as [`PerturbedPlant::acceleration`] (the payload's
    /// acceleration is then zero: it has no states).
    pub fn rates<J: Dim>(
        &mut self,
        state: &StateOf<J>,
        payload: &PayloadState,
        tau: &OVector<f64, J>,
        reference: &ReferenceOf<J>,
        qdd: &mut OVector<f64, J>,
        payload_acceleration: &mut Vector3<f64>,
    ) -> Result<()>
    where
        DefaultAllocator: Allocator<J>,
    {
        self.rates_of(
            &Motion::of(state),
            payload,
            tau.as_slice(),
            &Desired::of(reference),
            qdd.as_mut_slice(),
            payload_acceleration,
        )
    }

    fn rates_of(
        &mut self,
        state: &Motion<'_>,
        payload: &PayloadState,
        tau: &[f64],
        reference: &Desired<'_>,
        qdd: &mut [f64],
        payload_acceleration: &mut Vector3<f64>,
    ) -> Result<()> {
        let Some(ropes) = self.ropes else {
            *payload_acceleration = Vector3::zeros();
            return self.acceleration_of(state, tau, reference, qdd);
        };
        let [p, v] = self.grippers(state)?;
        let rope = ropes.forces(&p, &v, payload);
        *payload_acceleration = rope.payload_acceleration(&self.robot.gravity);
        let forces = rope.on_grippers(self.payload.mass);
        set_shares(&forces, &mut self.shares);
        self.apply_shares(tau, qdd)
    }

    /// `q_ddot` of eq (39) under the applied torques `tau`, the payload's
    /// forces included (`reference` gives the object's desired motion and the
    /// desired joint accelerations the split uses). A payload on ropes has
    /// states of its own: [`PerturbedPlant::rates`].
    pub fn acceleration<J: Dim>(
        &mut self,
        state: &StateOf<J>,
        tau: &OVector<f64, J>,
        reference: &ReferenceOf<J>,
        qdd: &mut OVector<f64, J>,
    ) -> Result<()>
    where
        DefaultAllocator: Allocator<J>,
    {
        self.acceleration_of(
            &Motion::of(state),
            tau.as_slice(),
            &Desired::of(reference),
            qdd.as_mut_slice(),
        )
    }

    fn acceleration_of(
        &mut self,
        state: &Motion<'_>,
        tau: &[f64],
        reference: &Desired<'_>,
        qdd: &mut [f64],
    ) -> Result<()> {
        if self.ropes.is_some() {
            return Err(crate::error::invalid(
                "payload.attachment",
                "held (the payload on ropes has states of its own: PerturbedPlant::rates)",
                "ropes",
            ));
        }
        self.robot.update(&mut self.data, state.q, state.qd)?;
        if let Some(closed) = self.closed.as_mut() {
            closed.accelerations(
                &self.robot,
                &mut self.data,
                state.qd,
                tau,
                qdd,
                &mut self.closed_forces,
            )?;
            set_shares(&self.closed_forces, &mut self.shares);
            return Ok(());
        }
        let wrench = self.payload.wrench_on_arms(
            &self.robot.gravity,
            &reference.object_acceleration,
            &Vector3::zeros(),
            &Vector3::zeros(),
        );
        match self.split {
            // A point mass held at the grippers (two: on the line through
            // them): force and moment balanced.
            LoadSplit::Optimal => {
                for (e, g) in self.grip.iter_mut().enumerate() {
                    *g = self.robot.ee_pose(&self.data, e)?.translation;
                }
                let centre = grip_centre(&self.grip, &reference.object_position);
                self.load.distribute(
                    &self.robot,
                    &mut self.data,
                    reference.qdd,
                    &wrench,
                    &centre,
                    Balance::ForceAndMoment,
                    &mut self.shares,
                    &mut self.u_scratch,
                )?
            }
            LoadSplit::Equal => equal_shares(&wrench, &mut self.shares),
        }
        for (e, jac) in self.jac.iter_mut().enumerate() {
            self.robot.jacobian_into(&self.data, e, jac)?;
        }
        self.apply_shares(tau, qdd)
    }

    /// Forward dynamics under `tau` and the forces of `self.shares` at the
    /// grippers (the model and `self.jac` at the current state).
    fn apply_shares(&mut self, tau: &[f64], qdd: &mut [f64]) -> Result<()> {
        if tau.len() != self.total.len() {
            return Err(crate::error::invalid(
                "torque",
                format!("{} joint torques", self.total.len()),
                tau.len(),
            ));
        }
        let total = &mut self.total;
        total.copy_from_slice(tau);
        for e in 0..self.shares.len() {
            let chain = &self.robot.chains[e];
            let f = self.shares[e].force;
            let jac = &self.jac[e];
            // tau += J^T f: column k of the position Jacobian is the
            // velocity of the end-effector point for joint k.
            for &k in &chain.joints {
                total[k] += jac[(0, k)] * f.x + jac[(1, k)] * f.y + jac[(2, k)] * f.z;
            }
        }
        self.robot.forward_dynamics(&mut self.data, total, qdd)?;
        Ok(())
    }

    /// World positions of the end effectors at `q`.
    pub fn end_effectors(&mut self, q: &[f64]) -> Result<Vec<Vector3<f64>>> {
        self.robot.update(&mut self.data, q, &self.zero_speed)?;
        (0..self.robot.chains.len())
            .map(|e| Ok(self.robot.ee_pose(&self.data, e)?.translation))
            .collect()
    }
}

/// `shares` from the forces on the grippers: each one's share is its force's
/// component along the total, in percent of it.
fn set_shares(forces: &[Vector3<f64>], shares: &mut [Share]) {
    let total_force: Vector3<f64> = forces.iter().sum();
    let total_sq = total_force.norm_squared();
    for (share, f) in shares.iter_mut().zip(forces) {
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
