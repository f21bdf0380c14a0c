//! The interface a simulator and a real-time drive loop both call once per
//! control step, for the Scout's fixed sizes and for any layout.

use nalgebra::allocator::Allocator;
use nalgebra::{Const, DVector, DefaultAllocator, Dim, Dyn, OVector, SVector, Vector3};
use scout_dyn::{Layout, Share};

use crate::error::ControlError;

/// Joints of the Scout's two-arm system (eq 53): the fixed-size fast path.
pub const DOF: usize = 6;
/// States `x = [q; q_dot]` of the Scout (eq 54).
pub const STATES: usize = 2 * DOF;
/// Arms (end effectors) of the Scout.
pub const ARMS: usize = 2;

/// The Scout's joint dimension.
pub type ScoutJoints = Const<DOF>;
/// The Scout's state dimension.
pub type ScoutStates = Const<STATES>;

/// Joint-space vector of the Scout.
pub type Joints = SVector<f64, DOF>;

/// A measured state `x = [q; q_dot]` with joint dimension `J`.
#[derive(Debug, Clone, PartialEq)]
pub struct StateOf<J: Dim>
where
    DefaultAllocator: Allocator<J>,
{
    /// Joint angles (rad), in the robot's joint order (the Scout: right arm
    /// then left arm).
    pub q: OVector<f64, J>,
    /// Joint speeds (rad/s).
    pub qd: OVector<f64, J>,
}

/// The Scout's state.
pub type State = StateOf<ScoutJoints>;
/// A state of any layout.
pub type DynState = StateOf<Dyn>;

impl Copy for State {}

impl Default for State {
    fn default() -> Self {
        State {
            q: Joints::zeros(),
            qd: Joints::zeros(),
        }
    }
}

impl DynState {
    /// The zero state of `n` joints.
    pub fn zeros(n: usize) -> Self {
        DynState {
            q: DVector::zeros(n),
            qd: DVector::zeros(n),
        }
    }
}

/// The desired motion at one instant: `x_des`, its derivative, and the
/// object's acceleration for the load feed-forward (eq 40); or, for a payload
/// whose forces the model cannot split (one hanging on ropes), the forces
/// measured at the grippers.
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceOf<J: Dim>
where
    DefaultAllocator: Allocator<J>,
{
    /// Desired joint angles.
    pub q: OVector<f64, J>,
    /// Desired joint speeds.
    pub qd: OVector<f64, J>,
    /// Desired joint accelerations (`x_des_dot = [qd; qdd]`).
    pub qdd: OVector<f64, J>,
    /// Desired acceleration of the payload's centre (world, m/s^2).
    pub object_acceleration: Vector3<f64>,
    /// Desired position of the payload's centre (world, m).
    pub object_position: Vector3<f64>,
    /// Force the payload exerts on each gripper as measured (a wrist force
    /// sensor; N, world, one per end effector in the robot's chain order).
    /// When set, the load feed-forward of eq (51) compensates these forces
    /// instead of the modelled payload split by eqs (40)-(46), whatever the
    /// settings' payload mass and split. Two grippers (the rope plant's
    /// pair); a controller of another layout refuses it.
    pub grip_forces: Option<[Vector3<f64>; ARMS]>,
}

/// The Scout's reference.
pub type Reference = ReferenceOf<ScoutJoints>;
/// A reference of any layout.
pub type DynReference = ReferenceOf<Dyn>;

impl Copy for Reference {}

impl Default for Reference {
    fn default() -> Self {
        Reference {
            q: Joints::zeros(),
            qd: Joints::zeros(),
            qdd: Joints::zeros(),
            object_acceleration: Vector3::zeros(),
            object_position: Vector3::zeros(),
            grip_forces: None,
        }
    }
}

impl DynReference {
    /// Rest at the zero posture, for `n` joints.
    pub fn zeros(n: usize) -> Self {
        DynReference {
            q: DVector::zeros(n),
            qd: DVector::zeros(n),
            qdd: DVector::zeros(n),
            object_acceleration: Vector3::zeros(),
            object_position: Vector3::zeros(),
            grip_forces: None,
        }
    }
}

/// What one control step of the Scout returns.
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

/// What one control step of any layout returns (sized by
/// [`DynStepOutput::new`]; a step writes into it without allocating).
#[derive(Debug, Clone, PartialEq)]
pub struct DynStepOutput {
    /// Joint torques to apply, clipped to the motor envelope of eq (52).
    pub torque: DVector<f64>,
    /// The torques before clipping.
    pub torque_unclipped: DVector<f64>,
    /// Bit k set: joint k was clipped (joints 0..64).
    pub clipped: u64,
    /// The sliding variable `s = B^T K x_tilde` (eq 3).
    pub s: DVector<f64>,
    /// Share of the payload carried by each arm, percent (eqs 43-46).
    pub load_share: Vec<f64>,
    /// Force the payload exerts on each end effector (N).
    pub load_force: Vec<Vector3<f64>>,
}

impl DynStepOutput {
    /// An output for `layout`'s joints and arms.
    pub fn new(layout: &Layout) -> Self {
        let n = layout.inputs();
        DynStepOutput {
            torque: DVector::zeros(n),
            torque_unclipped: DVector::zeros(n),
            clipped: 0,
            s: DVector::zeros(n),
            load_share: vec![0.0; layout.arm_count()],
            load_force: vec![Vector3::zeros(); layout.arm_count()],
        }
    }
}

/// Where a control step writes its result: [`StepOutput`] for the Scout,
/// [`DynStepOutput`] for any layout.
pub trait Output<J: Dim>
where
    DefaultAllocator: Allocator<J>,
{
    /// Stores the torques (clipped and not), the clip mask, the sliding
    /// variable and the arms' load shares.
    fn write(
        &mut self,
        torque: &OVector<f64, J>,
        unclipped: &OVector<f64, J>,
        clipped: u64,
        s: &OVector<f64, J>,
        shares: &[Share],
    ) -> Result<(), ControlError>;
}

/// `Ok` when `found == expected`, else [`ControlError::Dimension`] naming `name`.
pub(crate) fn check_len(
    name: &'static str,
    expected: usize,
    found: usize,
) -> Result<(), ControlError> {
    if expected == found {
        Ok(())
    } else {
        Err(ControlError::Dimension {
            name,
            expected,
            found,
        })
    }
}

impl Output<ScoutJoints> for StepOutput {
    fn write(
        &mut self,
        torque: &Joints,
        unclipped: &Joints,
        clipped: u64,
        s: &Joints,
        shares: &[Share],
    ) -> Result<(), ControlError> {
        check_len("output arms", ARMS, shares.len())?;
        self.torque = *torque;
        self.torque_unclipped = *unclipped;
        self.clipped = (clipped & ((1 << DOF) - 1)) as u8;
        self.s = *s;
        for (e, share) in shares.iter().enumerate() {
            self.load_share[e] = share.percent;
            self.load_force[e] = share.force;
        }
        Ok(())
    }
}

impl<J: Dim> Output<J> for DynStepOutput
where
    DefaultAllocator: Allocator<J>,
{
    fn write(
        &mut self,
        torque: &OVector<f64, J>,
        unclipped: &OVector<f64, J>,
        clipped: u64,
        s: &OVector<f64, J>,
        shares: &[Share],
    ) -> Result<(), ControlError> {
        check_len("output torque", torque.len(), self.torque.len())?;
        check_len("output arms", shares.len(), self.load_share.len())?;
        self.torque
            .as_mut_slice()
            .copy_from_slice(torque.as_slice());
        self.torque_unclipped
            .as_mut_slice()
            .copy_from_slice(unclipped.as_slice());
        self.clipped = clipped;
        self.s.as_mut_slice().copy_from_slice(s.as_slice());
        for (e, share) in shares.iter().enumerate() {
            self.load_share[e] = share.percent;
            self.load_force[e] = share.force;
        }
        Ok(())
    }
}

/// A controller called once per control step: for the Scout
/// (`Controller`, the default parameters) or for any layout
/// (`Controller<Dyn, DynStepOutput>`).
///
/// Implementations own their workspace: `step` allocates nothing.
pub trait Controller<J: Dim = ScoutJoints, O = StepOutput>: Send
where
    DefaultAllocator: Allocator<J>,
{
    /// Short name ("osmc", "sdre").
    fn name(&self) -> &'static str;

    /// Computes the torques at time `t` (s) for the measured `state` and the
    /// desired `reference`.
    fn step(
        &mut self,
        t: f64,
        state: &StateOf<J>,
        reference: &ReferenceOf<J>,
        out: &mut O,
    ) -> Result<(), ControlError>;

    /// Like [`Controller::step`], but keeps the Riccati gain (and `K_dot`) of
    /// the last `step` instead of recomputing it: the model terms and the law
    /// are evaluated at the new state. A simulator uses it to run the feedback
    /// at the plant rate with the gain held over a control period. Before any
    /// `step` it behaves like `step`.
    fn step_holding_gain(
        &mut self,
        t: f64,
        state: &StateOf<J>,
        reference: &ReferenceOf<J>,
        out: &mut O,
    ) -> Result<(), ControlError>;

    /// Forgets everything carried between steps (warm starts, filters).
    fn reset(&mut self);
}
