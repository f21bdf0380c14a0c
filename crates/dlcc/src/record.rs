//! What a simulation records: one [`StepRecord`] per recorded step and one
//! [`TrialRecord`] per trial of the DLCC search (Fig. 8).

use nalgebra::Vector3;
use osmc::{Joints, Reference, State, StepOutput, ARMS, DOF};
use scout_dyn::{Data, Robot};
use serde::Serialize;

use crate::error::Result;

/// One arm at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArmRecord {
    /// End-effector position `R_e` (world, m).
    pub position: Vector3<f64>,
    /// Desired position `R_ed` (world, m).
    pub desired: Vector3<f64>,
    /// `R_e - R_ed` (m).
    pub error: Vector3<f64>,
    /// `E(t) = |R_e - R_ed|`, eq (59) (m).
    pub error_norm: f64,
    /// The arm's share of the payload, percent (eqs 43-46).
    pub load_share: f64,
    /// Force the payload exerts on the end effector (N).
    pub load_force: Vector3<f64>,
}

/// Everything recorded at one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepRecord {
    /// Simulation time (s), >= 0.
    pub t: f64,
    /// Joint angles (rad), right arm then left arm (eq 53).
    pub q: Joints,
    /// Joint speeds (rad/s).
    pub qd: Joints,
    /// Desired joint angles (rad).
    pub q_des: Joints,
    /// Desired joint speeds (rad/s).
    pub qd_des: Joints,
    /// Applied torques, clipped to eq (52) (N m).
    pub torque: Joints,
    /// Commanded torques before clipping (N m).
    pub torque_unclipped: Joints,
    /// Bit k set: joint k was clipped.
    pub clipped: u8,
    /// Lower motor limit of eq (52) at the current speed (N m).
    pub torque_min: Joints,
    /// Upper motor limit of eq (52) at the current speed (N m).
    pub torque_max: Joints,
    /// Sliding variable `s` (eq 3).
    pub s: Joints,
    /// Per arm, right then left.
    pub arms: [ArmRecord; ARMS],
}

/// The internal force of a two-gripper grasp: half the difference of the
/// forces the payload exerts on the grippers along the unit vector `e` from
/// the right to the left gripper, `(f_R - f_L) . e / 2` (N; > 0 when the arms
/// pull the payload apart). Zero for coincident grippers.
pub fn internal_force(arms: &[ArmRecord; ARMS]) -> f64 {
    let d = arms[1].position - arms[0].position;
    let len = d.norm();
    if len == 0.0 {
        return 0.0;
    }
    (arms[0].load_force - arms[1].load_force).dot(&d) / (2.0 * len)
}

/// `(R_e - R_ed, E)` of eq (59).
pub fn tracking_error(actual: &Vector3<f64>, desired: &Vector3<f64>) -> (Vector3<f64>, f64) {
    let e = actual - desired;
    (e, e.norm())
}

impl StepRecord {
    /// Fills a record from one control step: the end-effector positions by
    /// forward kinematics of `state.q` (using `data` as workspace, made by
    /// `robot.data()`), the motor envelope of eq (52) at `state.qd`, the error
    /// of eq (59) against `desired` (the end-effector targets, e.g.
    /// [`crate::path::JointReference::end_effector_targets`]).
    pub fn capture(
        robot: &Robot,
        data: &mut Data,
        t: f64,
        state: &State,
        reference: &Reference,
        out: &StepOutput,
        desired: &[Vector3<f64>; ARMS],
    ) -> Result<StepRecord> {
        robot.update(data, state.q.as_slice(), state.qd.as_slice())?;
        let mut arms = [ArmRecord::default(); ARMS];
        for (i, arm) in arms.iter_mut().enumerate() {
            let p = robot.ee_pose(data, i)?.translation;
            let (error, error_norm) = tracking_error(&p, &desired[i]);
            *arm = ArmRecord {
                position: p,
                desired: desired[i],
                error,
                error_norm,
                load_share: out.load_share[i],
                load_force: out.load_force[i],
            };
        }
        let mut torque_min = Joints::zeros();
        let mut torque_max = Joints::zeros();
        for j in 0..DOF.min(robot.actuators.len()) {
            let (lo, hi) = robot.actuators[j].limits(state.qd[j]);
            torque_min[j] = lo;
            torque_max[j] = hi;
        }
        Ok(StepRecord {
            t,
            q: state.q,
            qd: state.qd,
            q_des: reference.q,
            qd_des: reference.qd,
            torque: out.torque,
            torque_unclipped: out.torque_unclipped,
            clipped: out.clipped,
            torque_min,
            torque_max,
            s: out.s,
            arms,
        })
    }

    /// The largest `E(t)` of the two arms.
    pub fn max_error(&self) -> f64 {
        self.arms.iter().map(|a| a.error_norm).fold(0.0, f64::max)
    }
}

/// Which limit ended a DLCC trial.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BindingLimit {
    /// The end-effector error of eq (59) exceeded the tolerance.
    ErrorTolerance,
    /// The torques left the motor envelope of eq (52) (per the configured
    /// criterion).
    Torque,
    /// The simulation diverged or a solver failed.
    Numerical,
}

/// The outcome of one trial of the DLCC search (one controller, one timing
/// model, one payload).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrialRecord {
    /// Trial number within the search, from 0.
    pub index: usize,
    /// Controller name ("osmc", "sdre").
    pub controller: String,
    /// Timing model ("continuous", "sampled").
    pub timing: String,
    /// Payload mass (kg).
    pub payload: f64,
    /// Whether the path was tracked within the limits.
    pub passed: bool,
    /// The limit that failed it, if it failed.
    pub binding: Option<BindingLimit>,
    /// When it failed (s), if it failed.
    pub time: Option<f64>,
    /// The joint whose torque bound (or the end effector whose error), if any.
    pub joint: Option<String>,
    /// The largest `E(t)` of either arm over the trial (m).
    pub max_error: f64,
    /// Total time any joint was clipped (s).
    pub saturated_time: f64,
    /// A failure's message (numerical failures), empty otherwise.
    pub message: String,
}
