//! The interface a simulator and a real-time drive loop both call once per
//! control step.

use nalgebra::{SVector, Vector3};

use crate::error::ControlError;

/// Joints of the two-arm system (eq 53).
pub const DOF: usize = 6;
/// States `x = [q; q_dot]` (eq 54).
pub const STATES: usize = 12;
/// Arms (end effectors).
pub const ARMS: usize = 2;

/// Joint-space vector of the two-arm system.
pub type Joints = SVector<f64, DOF>;

/// A measured state `x = [q; q_dot]`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct State {
    /// Joint angles (rad), right arm then left arm.
    pub q: Joints,
    /// Joint speeds (rad/s).
    pub qd: Joints,
}

/// The desired motion at one instant: `x_des`, its derivative, and the
/// object's acceleration for the load feed-forward (eq 40); or, for a payload
/// whose forces the model cannot split (one hanging on ropes), the forces
/// measured at the grippers.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Reference {
    /// Desired joint angles.
    pub q: Joints,
    /// Desired joint speeds.
    pub qd: Joints,
    /// Desired joint accelerations (`x_des_dot = [qd; qdd]`).
    pub qdd: Joints,
    /// Desired acceleration of the payload's centre (world, m/s^2).
    pub object_acceleration: Vector3<f64>,
    /// Desired position of the payload's centre (world, m).
    pub object_position: Vector3<f64>,
    /// Force the payload exerts on each gripper as measured (a wrist force
    /// sensor; N, world, right arm then left arm). When set, the load
    /// feed-forward of eq (51) compensates these forces instead of the
    /// modelled payload split by eqs (40)-(46), whatever the settings'
    /// payload mass and split.
    pub grip_forces: Option<[Vector3<f64>; ARMS]>,
}

/// What one control step returns.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepOutput {
    /// Joint torques to apply, clipped to the motor envelope of eq (52).
    pub torque: Joints,
    /// The torques before clipping.
    pub torque_unclipped: Joints,
    /// Bit k set: joint k was clipped.
    pub clipped: u8,
    /// The sliding variable `s = B^T K x_tilde` (eq 3); for the SDRE
    /// controller the same quantity, reported for comparison.
    pub s: Joints,
    /// Share of the payload carried by each arm, percent (eqs 43-46).
    pub load_share: [f64; ARMS],
    /// Force the payload exerts on each end effector (N).
    pub load_force: [Vector3<f64>; ARMS],
}

/// A controller of the two-arm system, called once per control step.
///
/// Implementations own their workspace: `step` allocates nothing.
pub trait Controller: Send {
    /// Short name ("osmc", "sdre").
    fn name(&self) -> &'static str;

    /// Computes the torques at time `t` (s) for the measured `state` and the
    /// desired `reference`.
    fn step(
        &mut self,
        t: f64,
        state: &State,
        reference: &Reference,
        out: &mut StepOutput,
    ) -> Result<(), ControlError>;

    /// Like [`Controller::step`], but keeps the Riccati gain (and `K_dot`) of
    /// the last `step` instead of recomputing it: the model terms and the law
    /// are evaluated at the new state. A simulator uses it to run the feedback
    /// at the plant rate with the gain held over a control period. Before any
    /// `step` it behaves like `step`.
    fn step_holding_gain(
        &mut self,
        t: f64,
        state: &State,
        reference: &Reference,
        out: &mut StepOutput,
    ) -> Result<(), ControlError>;

    /// Forgets everything carried between steps (warm starts, filters).
    fn reset(&mut self);
}
