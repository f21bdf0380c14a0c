//! # scout-dyn: the rigid-body model of the Scout robot's cooperating arms
//!
//! A robot is read from URDF into a kinematic tree of moving joints on one
//! fixed base, one chain per end effector, the joints it does not move locked
//! ([`Robot::from_urdf_with`]); the paper's Scout (two 3-DOF arms, Tables I-III)
//! is embedded ([`Robot::scout`]); a robot of several arms, each from its
//! maker's single-arm URDF on a mount pose, is composed by [`Robot::compose`].
//! For the state `x = [q; q_dot]` (eq 54, `q` ordered chain by chain, for the
//! Scout right arm then left arm as eq 53) it computes every quantity of eq (39)
//!
//! `M(q) q_ddot + C(q, q_dot) q_dot + G(q) + b(q_dot) = u + J^T(q) f_e`
//!
//! and what the controllers need from it:
//!
//! | quantity | where | method |
//! |---|---|---|
//! | end-effector pose, geometric Jacobian, `J_dot q_dot` | [`Robot::ee_pose`], [`Robot::jacobian_into`], [`Robot::jacobian_dot_qd_into`] | world-frame joint motion axes |
//! | mass matrix `M` (eq 56) | [`Robot::mass_matrix_into`] | composite-rigid-body algorithm |
//! | Coriolis matrix `C` with `M_dot - 2C` skew | [`Robot::coriolis_matrix_into`] | Christoffel-consistent, Echeandia & Wensing (2021) |
//! | gravity `G` | [`Robot::gravity_into`] | composite inertias |
//! | inverse dynamics | [`Robot::rnea_into`] | recursive Newton-Euler |
//! | forward dynamics | [`Robot::forward_dynamics`] | Cholesky of `M` |
//! | friction `b` (eq 41, with `abs(q_dot)` in the exponent) | [`Friction`] | |
//! | actuator envelope (eq 52, Table II) | [`Actuator`], [`Robot::clip_torques`] | |
//! | SDC matrices `A(x)`, `B(x)` (eqs 48-50, 55) | [`Robot::sdc_into`] | |
//! | inverse kinematics | [`Robot::inverse_kinematics`], [`Robot::inverse_kinematics_all`] | closed form / damped least squares; all end effectors at once, toward a rest posture |
//! | payload wrench (eq 40), optimal load distribution (eqs 43-46) | [`Payload`], [`LoadDistribution`] | Lagrange multipliers |
//!
//! All algorithms run in world coordinates with Featherstone's spatial vectors
//! ([`spatial`]); a [`Data`] workspace made once per robot keeps them
//! allocation-free, and [`Robot::terms`] returns `M`, `C`, `G` and the
//! end-effector Jacobians in fixed-size matrices for the control loop.
//! Units are SI; angles are radians.
//!
//! Written by hand because no maintained Rust crate offers a Christoffel-
//! consistent Coriolis matrix and allocation-free CRBA/RNEA on URDF trees;
//! URDF parsing is `urdf-rs`, linear algebra `nalgebra`.
#![allow(non_snake_case)]

pub mod actuator;
pub mod compose;
mod coriolis;
mod crba;
mod data;
pub mod error;
mod eval;
mod forward_dynamics;
pub mod friction;
pub mod ik;
pub mod ik_numeric;
mod jacobian;
pub mod layout;
pub mod load_distribution;
pub mod model;
mod rnea;
pub mod scout;
mod sdc;
pub mod spatial;
mod spd3;
mod terms;
mod urdf;
pub mod xml_limits;

pub use actuator::Actuator;
pub use compose::{ArmSpec, ComposedRobot, BASE_LINK};
pub use data::Data;
pub use error::ModelError;
pub use friction::Friction;
pub use ik::{Elbow, IkMethod, IkSolution};
pub use ik_numeric::{smallest_singular_value, IkSettings};
pub use layout::{ArmLayout, Layout};
pub use load_distribution::{
    centre_on_grip_line, equal_shares, grip_centre, Balance, LoadDistribution, LoadSplit, Payload,
    Share,
};
pub use model::{Body, Chain, InertiaNote, JointKind, LockReason, LockedJoint, Robot, GRAVITY};
pub use scout::{SCOUT_END_EFFECTORS, SCOUT_FRICTION, SCOUT_URDF};
pub use spatial::Transform;
pub use spd3::spd3_inverse;
pub use terms::Terms;
pub use urdf::{read_urdf_file, root_link};
pub use urdf::{JointLock, UrdfOptions, DEFAULT_STRIBECK_VELOCITY, INERTIA_TOLERANCE};
