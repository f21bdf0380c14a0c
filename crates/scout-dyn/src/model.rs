//! The robot model: a kinematic tree of moving joints on one fixed base, with
//! one chain (the path from the base) per end effector.

use nalgebra::{Matrix3, Vector3};

use crate::actuator::Actuator;
use crate::friction::Friction;
use crate::spatial::Transform;

/// How a moving joint moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis (URDF `revolute` or `continuous`).
    Revolute,
    /// Translation along the axis (URDF `prismatic`).
    Prismatic,
}

/// One moving joint and the rigid body it moves (its child link together with
/// every link fixed to it).
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Joint name from the URDF.
    pub joint: String,
    /// The child link of the joint; the body's frame is this link's frame.
    pub link: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Index of the parent body in the model's joint order, `None` for the base.
    pub parent: Option<usize>,
    /// From the parent body's frame (or the base frame) to the joint frame at
    /// zero joint position; fixed joints on the way are folded in.
    pub origin: Transform,
    /// Unit joint axis in the joint frame.
    pub axis: Vector3<f64>,
    /// Mass of the body (kg), fixed links merged.
    pub mass: f64,
    /// Centre of mass in the body frame (m).
    pub com: Vector3<f64>,
    /// Rotational inertia about the centre of mass, body-frame axes (kg m^2):
    /// each inertial's origin rotation applied, `I_link = R I R^T`, then the
    /// parallel-axis theorem for merged links.
    pub inertia: Matrix3<f64>,
    /// Lower position limit (rad or m; `-inf` for continuous joints).
    pub lower: f64,
    /// Upper position limit (rad or m; `+inf` for continuous joints).
    pub upper: f64,
}

/// The path of moving joints from the base to one end effector.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    /// Name of the end-effector link.
    pub end_effector: String,
    /// The joints the end effector depends on (its support), base to tip, as
    /// ascending indices in the model's joint order. Joints shared with
    /// another chain (a torso) appear in both; the Jacobian of this end
    /// effector is zero in every other column.
    pub joints: Vec<usize>,
    /// From the last body's frame to the end-effector frame.
    pub tip: Transform,
}

impl Chain {
    /// Number of moving joints between the base and the end effector.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The body the end effector is fixed to: the last joint of the chain.
    pub fn body(&self) -> usize {
        self.joints[self.joints.len() - 1]
    }
}

/// Why a joint of the URDF is not a degree of freedom of the model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LockReason {
    /// It lies on no path from the base to a chosen end effector (a gripper
    /// finger, a head, a wheel).
    OffChains,
    /// The user named it (in the configuration, the Python `locked` dict or
    /// on the command line).
    Named,
    /// A URDF `<mimic>` joint: held at its leader's locked value mapped
    /// through `multiplier * leader + offset`.
    Mimic,
}

impl LockReason {
    /// A short phrase for listings (`cooparm info`).
    pub fn describe(self) -> &'static str {
        match self {
            LockReason::OffChains => "on no chain to an end effector",
            LockReason::Named => "named by the user",
            LockReason::Mimic => "mimics a locked joint",
        }
    }
}

/// A joint of the URDF held at a fixed position and merged into its parent
/// link (as Pinocchio's `buildReducedModel`).
#[derive(Debug, Clone, PartialEq)]
pub struct LockedJoint {
    /// Joint name from the URDF.
    pub joint: String,
    /// URDF joint type (`revolute`, `prismatic`, `continuous`, `floating`, ...).
    pub kind: String,
    /// The position it is held at (rad or m; 0 for floating and planar
    /// joints, which are held at their origin).
    pub value: f64,
    /// Why it is locked.
    pub reason: LockReason,
}

/// A link inertia accepted although it is slightly outside the physical set
/// (CAD rounding), within [`crate::INERTIA_TOLERANCE`]; used as written.
#[derive(Debug, Clone, PartialEq)]
pub struct InertiaNote {
    /// The link.
    pub link: String,
    /// Its principal moments of inertia, ascending (kg m^2).
    pub moments: [f64; 3],
}

/// A robot: a kinematic tree of moving joints (Featherstone's parent array,
/// every body after its parent) on one fixed base, with one chain per end
/// effector.
///
/// The generalised coordinates are the moving joints in the order met when
/// walking from the base to each end effector in turn, in the order the end
/// effectors were named (a joint shared by two chains counted once, where it
/// is first met); for the Scout `q = [right arm; left arm]` as eq (53).
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    /// Robot name from the URDF.
    pub name: String,
    /// Moving bodies in joint order.
    pub bodies: Vec<Body>,
    /// Chains in end-effector order.
    pub chains: Vec<Chain>,
    /// Joints of the URDF held fixed, in URDF order.
    pub locked: Vec<LockedJoint>,
    /// Inertias accepted within the rounding tolerance.
    pub inertia_notes: Vec<InertiaNote>,
    /// Gravitational acceleration in the base frame (m/s^2).
    pub gravity: Vector3<f64>,
    /// Friction of each joint, eq (41).
    pub friction: Vec<Friction>,
    /// Torque-speed envelope of each joint's actuator, eq (52).
    pub actuators: Vec<Actuator>,
}

/// Standard gravity used by default: 9.81 m/s^2 along -z of the base.
pub const GRAVITY: f64 = 9.81;

impl Robot {
    /// Number of degrees of freedom (length of `q`).
    pub fn dof(&self) -> usize {
        self.bodies.len()
    }

    /// Joint names in the order of `q`.
    pub fn joint_names(&self) -> Vec<&str> {
        self.bodies.iter().map(|b| b.joint.as_str()).collect()
    }

    /// Total mass of the moving bodies (kg).
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.mass).sum()
    }

    /// Whether no two chains share a joint (independent arms, M
    /// block-diagonal over the chains as eq 56).
    pub fn chains_independent(&self) -> bool {
        let mut owner = vec![false; self.dof()];
        for c in &self.chains {
            for &j in &c.joints {
                if owner[j] {
                    return false;
                }
                owner[j] = true;
            }
        }
        true
    }
}

impl Robot {
    /// One chain (arm) of the robot as a robot of its own, with its base where
    /// the chain is mounted: the single-arm model of eq (39) for arm `chain`.
    pub fn single_chain(&self, chain: usize) -> Result<Robot, crate::ModelError> {
        let c = self
            .chains
            .get(chain)
            .ok_or(crate::ModelError::NoSuchEndEffector {
                index: chain,
                count: self.chains.len(),
            })?;
        // The chain is a path: each body's parent is the one before it.
        let bodies = c
            .joints
            .iter()
            .enumerate()
            .map(|(k, &j)| Body {
                parent: k.checked_sub(1),
                ..self.bodies[j].clone()
            })
            .collect();
        Ok(Robot {
            name: format!("{}/{}", self.name, c.end_effector),
            bodies,
            chains: vec![Chain {
                joints: (0..c.dof()).collect(),
                ..c.clone()
            }],
            locked: self.locked.clone(),
            inertia_notes: self.inertia_notes.clone(),
            gravity: self.gravity,
            friction: c.joints.iter().map(|&j| self.friction[j]).collect(),
            actuators: c.joints.iter().map(|&j| self.actuators[j]).collect(),
        })
    }
}
