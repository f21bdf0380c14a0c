//! What a simulation records: one [`StepRecord`] per recorded step and one
//! [`TrialRecord`] per trial of the DLCC search (Fig. 8).

use nalgebra::{DVector, Vector3};
use osmc::{DynStepOutput, Reference, State, StepOutput, ARMS, DOF};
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

/// Everything recorded at one step, sized by the robot: joint vectors in
/// the robot's joint order (the Scout: right arm then left arm, eq 53), one
/// [`ArmRecord`] per end effector in its chain order.
#[derive(Debug, Clone, PartialEq)]
pub struct StepRecord {
    /// Simulation time (s), >= 0.
    pub t: f64,
    /// Joint angles (rad).
    pub q: DVector<f64>,
    /// Joint speeds (rad/s).
    pub qd: DVector<f64>,
    /// Desired joint angles (rad).
    pub q_des: DVector<f64>,
    /// Desired joint speeds (rad/s).
    pub qd_des: DVector<f64>,
    /// Applied torques, clipped to eq (52) (N m).
    pub torque: DVector<f64>,
    /// Commanded torques before clipping (N m).
    pub torque_unclipped: DVector<f64>,
    /// Bit k set: joint k was clipped (joints 0..64).
    pub clipped: u64,
    /// Lower motor limit of eq (52) at the current speed (N m).
    pub torque_min: DVector<f64>,
    /// Upper motor limit of eq (52) at the current speed (N m).
    pub torque_max: DVector<f64>,
    /// Sliding variable `s` (eq 3).
    pub s: DVector<f64>,
    /// Per end effector, in the robot's chain order.
    pub arms: Vec<ArmRecord>,
}

impl Default for StepRecord {
    /// The zero record of the Scout's sizes.
    fn default() -> Self {
        StepRecord::zeros(DOF, ARMS)
    }
}

/// The internal force of a two-gripper grasp: half the difference of the
/// forces the payload exerts on the grippers along the unit vector `e` from
/// the first to the second gripper (the Scout: right to left),
/// `(f_R - f_L) . e / 2` (N; > 0 when the arms pull the payload apart).
/// Zero for coincident grippers; `None` unless there are two grippers.
pub fn internal_force_of(arms: &[ArmRecord]) -> Option<f64> {
    match arms {
        [a, b] => Some(internal_force(&[*a, *b])),
        _ => None,
    }
}

/// [`internal_force_of`] of the Scout's two grippers.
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

/// What one control step gives a record: the measured state, the reference
/// and the controller's output, any layout.
#[derive(Debug, Clone, Copy)]
pub struct StepInputs<'a> {
    /// Joint angles (rad).
    pub q: &'a [f64],
    /// Joint speeds (rad/s).
    pub qd: &'a [f64],
    /// Desired joint angles (rad).
    pub q_des: &'a [f64],
    /// Desired joint speeds (rad/s).
    pub qd_des: &'a [f64],
    /// The controller's output.
    pub out: &'a DynStepOutput,
}

impl StepRecord {
    /// The zero record of `joints` joints and `arms` end effectors.
    pub fn zeros(joints: usize, arms: usize) -> StepRecord {
        let z = DVector::zeros(joints);
        StepRecord {
            t: 0.0,
            q: z.clone(),
            qd: z.clone(),
            q_des: z.clone(),
            qd_des: z.clone(),
            torque: z.clone(),
            torque_unclipped: z.clone(),
            clipped: 0,
            torque_min: z.clone(),
            torque_max: z.clone(),
            s: z,
            arms: vec![ArmRecord::default(); arms],
        }
    }

    /// Fills a record from one control step of the Scout: the end-effector
    /// positions by forward kinematics of `state.q` (using `data` as
    /// workspace, made by `robot.data()`), the motor envelope of eq (52) at
    /// `state.qd`, the error of eq (59) against `desired` (the end-effector
    /// targets, e.g. [`crate::path::JointReference::end_effector_targets`]).
    pub fn capture(
        robot: &Robot,
        data: &mut Data,
        t: f64,
        state: &State,
        reference: &Reference,
        out: &StepOutput,
        desired: &[Vector3<f64>; ARMS],
    ) -> Result<StepRecord> {
        let v = |x: &osmc::Joints| DVector::from_column_slice(x.as_slice());
        let dyn_out = DynStepOutput {
            torque: v(&out.torque),
            torque_unclipped: v(&out.torque_unclipped),
            clipped: u64::from(out.clipped),
            s: v(&out.s),
            load_share: out.load_share.to_vec(),
            load_force: out.load_force.to_vec(),
        };
        let mut r = StepRecord::zeros(DOF, ARMS);
        r.capture_into(
            robot,
            data,
            t,
            &StepInputs {
                q: state.q.as_slice(),
                qd: state.qd.as_slice(),
                q_des: reference.q.as_slice(),
                qd_des: reference.qd.as_slice(),
                out: &dyn_out,
            },
            desired,
        )?;
        Ok(r)
    }

    /// Fills this record (sized by [`StepRecord::zeros`] for the robot) from
    /// one control step of any layout, as [`StepRecord::capture`];
    /// allocates nothing.
    pub fn capture_into(
        &mut self,
        robot: &Robot,
        data: &mut Data,
        t: f64,
        x: &StepInputs<'_>,
        desired: &[Vector3<f64>],
    ) -> Result<()> {
        let n = self.q.len();
        let arms = self.arms.len();
        let sizes = [
            x.q.len(),
            x.qd.len(),
            x.q_des.len(),
            x.qd_des.len(),
            x.out.torque.len(),
            x.out.s.len(),
        ];
        if sizes.iter().any(|&k| k != n)
            || desired.len() != arms
            || x.out.load_share.len() != arms
            || robot.dof() != n
            || robot.chains.len() != arms
        {
            return Err(crate::error::invalid(
                "step record",
                format!("{n} joints and {arms} end effectors as the robot's"),
                format!("{sizes:?} joints, {} targets", desired.len()),
            ));
        }
        robot.update(data, x.q, x.qd)?;
        for (i, arm) in self.arms.iter_mut().enumerate() {
            let p = robot.ee_pose(data, i)?.translation;
            let (error, error_norm) = tracking_error(&p, &desired[i]);
            *arm = ArmRecord {
                position: p,
                desired: desired[i],
                error,
                error_norm,
                load_share: x.out.load_share[i],
                load_force: x.out.load_force[i],
            };
        }
        self.torque_min.fill(0.0);
        self.torque_max.fill(0.0);
        for j in 0..n.min(robot.actuators.len()) {
            let (lo, hi) = robot.actuators[j].limits(x.qd[j]);
            self.torque_min[j] = lo;
            self.torque_max[j] = hi;
        }
        self.t = t;
        self.q.as_mut_slice().copy_from_slice(x.q);
        self.qd.as_mut_slice().copy_from_slice(x.qd);
        self.q_des.as_mut_slice().copy_from_slice(x.q_des);
        self.qd_des.as_mut_slice().copy_from_slice(x.qd_des);
        self.torque.copy_from(&x.out.torque);
        self.torque_unclipped.copy_from(&x.out.torque_unclipped);
        self.clipped = x.out.clipped;
        self.s.copy_from(&x.out.s);
        Ok(())
    }

    /// The largest `E(t)` of the arms.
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
