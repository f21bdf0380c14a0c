//! The crate's error type.

use scout_dyn::ModelError;
use thiserror::Error;

/// Everything that can go wrong in dlcc: a path the arms cannot follow, a
/// configuration that is invalid, a recording that cannot be written.
///
/// Each variant says what was wrong and where (the time on the path, the arm,
/// the configuration key, the file).
#[derive(Debug, Error)]
pub enum DlccError {
    /// A parameter outside its admissible range. `name` is the configuration
    /// key (`dlcc.error_tolerance`) or the argument.
    #[error("{name} must be {requirement} (got {value})")]
    InvalidParameter {
        /// The key or argument.
        name: String,
        /// What it must satisfy, e.g. "> 0".
        requirement: String,
        /// The value given, as text.
        value: String,
    },
    /// A point of the path that an arm cannot reach.
    #[error(
        "the {arm} end effector cannot reach the path point ({:.4}, {:.4}, {:.4}) m at t = {t:.4} s: {reason}",
        point[0], point[1], point[2]
    )]
    Unreachable {
        /// Time on the path (s).
        t: f64,
        /// End-effector (arm) name.
        arm: String,
        /// The end-effector target (world, m).
        point: [f64; 3],
        /// What the inverse kinematics said (in the message; not named `source`, so it is not chained and a report prints it once).
        reason: Box<ModelError>,
    },
    /// The inverse kinematics put a joint outside its limits.
    #[error(
        "at t = {t:.4} s the path puts joint '{joint}' of the {arm} arm at {value:.4} rad, \
         outside its limits [{lower:.4}, {upper:.4}]; shorten or move the path"
    )]
    JointLimit {
        /// Time on the path (s).
        t: f64,
        /// End-effector (arm) name.
        arm: String,
        /// The joint.
        joint: String,
        /// The joint value the path needs.
        value: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// The arm's 3x3 position Jacobian is (nearly) singular on the path, so
    /// `q_dot = J^-1 p_dot` does not exist or is unbounded.
    #[error(
        "at t = {t:.4} s the {arm} arm is (nearly) singular: smallest singular value of its \
         position Jacobian {sigma_min:.3e} m/rad < {threshold:.3e} m/rad; keep the path away \
         from the joint-1 axis and from a stretched or folded elbow"
    )]
    SingularJacobian {
        /// Time on the path (s).
        t: f64,
        /// End-effector (arm) name.
        arm: String,
        /// Smallest singular value found.
        sigma_min: f64,
        /// The threshold in force.
        threshold: f64,
    },
    /// The closed-form IK changed branch between two samples of the path (a
    /// joint angle jumped), so the joint reference would be discontinuous.
    #[error(
        "between t = {t0:.4} s and t = {t1:.4} s joint '{joint}' of the {arm} arm jumps by \
         {jump:.3} rad (an inverse-kinematics branch change); the path crosses a singularity"
    )]
    BranchJump {
        /// Start of the interval (s).
        t0: f64,
        /// End of the interval (s).
        t1: f64,
        /// End-effector (arm) name.
        arm: String,
        /// The joint.
        joint: String,
        /// The jump (rad).
        jump: f64,
    },
    /// The robot model does not have the shape the controllers need.
    #[error("the robot model must have {expected}; it has {found}")]
    RobotShape {
        /// What is needed.
        expected: String,
        /// What the model has.
        found: String,
    },
    /// A way of holding the payload that the physical limit does not model
    /// for the robot's number of grippers.
    #[error(
        "{model} is not supported for {grippers} grippers (it needs {supported}); \
         choose another payload.attachment"
    )]
    UnsupportedGrippers {
        /// The way of holding the payload.
        model: &'static str,
        /// The robot's grippers (end effectors).
        grippers: usize,
        /// The grippers it supports.
        supported: &'static str,
    },
    /// Something that runs only on the Scout's layout (two independent arms
    /// of three joints: the closed-form reference, the Due's drive loop)
    /// asked of another robot.
    #[error("{what} runs only the Scout's 2 arms of 3 joints; this robot has {layout}")]
    ScoutOnly {
        /// What was asked, e.g. "`cooparm drive` (the Due's firmware)".
        what: String,
        /// The robot's layout in words, e.g. "2 arms of 7 joints".
        layout: String,
    },
    /// An error of the robot model.
    #[error(transparent)]
    Model(Box<ModelError>),
    /// A configuration file that cannot be read.
    #[error("cannot read the configuration file '{path}': {reason}")]
    ConfigRead {
        /// The file.
        path: String,
        /// The operating system's reason.
        reason: String,
    },
    /// A configuration that is not valid TOML or has unknown or mistyped keys.
    #[error("invalid configuration{}: {message}", if path.is_empty() { String::new() } else { format!(" in '{path}'") })]
    ConfigParse {
        /// The file, empty for a string.
        path: String,
        /// The parser's message (it names the key and the line).
        message: String,
    },
    /// A configuration value that is valid TOML but out of range; `key` is
    /// its dotted name.
    #[error("invalid configuration{}: {problem}", if path.is_empty() { String::new() } else { format!(" in '{path}'") })]
    ConfigValue {
        /// The file, empty for a string.
        path: String,
        /// The underlying [`DlccError::InvalidParameter`] (in the message).
        problem: Box<DlccError>,
    },
    /// A controller step failed in a simulation.
    #[error(transparent)]
    Control(Box<ControlFailure>),
    /// A simulation left the finite numbers (the closed loop diverged).
    #[error("the simulation diverged at t = {t:.4} s ({what} is no longer finite)")]
    Diverged {
        /// Simulation time (s).
        t: f64,
        /// What became non-finite.
        what: &'static str,
    },
    /// The run was cancelled (Ctrl-C).
    #[error("cancelled at t = {t:.3} s")]
    Cancelled {
        /// Simulation time when it stopped (s).
        t: f64,
    },
    /// The output path names something the recording must not replace
    /// (rules in [`crate::output_file`]).
    #[error("output '{path}' {refusal}")]
    OutputRefused {
        /// The requested output file.
        path: String,
        /// What is there.
        refusal: crate::output_file::OutputRefusal,
    },
    /// The constrained dynamics of a payload closing the chain between the
    /// grippers has no unique solution at this state.
    #[error("the payload closing the chain cannot be solved: {what} is singular")]
    ClosedChainSingular {
        /// Which system.
        what: &'static str,
    },
    /// The recording file cannot be created, written or finished.
    #[error("MCAP recording '{path}': {reason}")]
    Recording {
        /// The requested output file.
        path: String,
        /// What failed.
        reason: String,
    },
}

/// A controller step that failed during a simulation.
#[derive(Debug, Error)]
#[error("controller {controller} failed at t = {t:.4} s: {error}")]
pub struct ControlFailure {
    /// The controller's name.
    pub controller: &'static str,
    /// Simulation time (s).
    pub t: f64,
    /// What the controller said (in the message; not named `source`, so it is not chained and a report prints it once).
    pub error: osmc::ControlError,
}

impl From<ModelError> for DlccError {
    fn from(e: ModelError) -> Self {
        DlccError::Model(Box::new(e))
    }
}

/// Shorthand for results of this crate.
pub type Result<T, E = DlccError> = std::result::Result<T, E>;

/// An [`DlccError::InvalidParameter`].
pub(crate) fn invalid(
    name: impl Into<String>,
    requirement: impl Into<String>,
    value: impl std::fmt::Display,
) -> DlccError {
    DlccError::InvalidParameter {
        name: name.into(),
        requirement: requirement.into(),
        value: value.to_string(),
    }
}
