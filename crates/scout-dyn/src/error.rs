//! The crate's error type.

use thiserror::Error;

/// Everything that can go wrong when building or evaluating a robot model.
///
/// Every variant names what was wrong (the link, the joint, the argument) and,
/// where it is not obvious, what would fix it.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ModelError {
    /// The URDF text is not valid XML or not valid URDF.
    #[error("cannot parse the URDF: {0}")]
    UrdfParse(String),
    /// URDF text longer than the loader accepts.
    #[error(
        "the URDF is {bytes} bytes, more than the {limit} bytes a URDF may have \
         (scout_dyn::xml_limits::MAX_URDF_BYTES); meshes belong in separate files"
    )]
    UrdfTooLarge {
        /// The text's length.
        bytes: usize,
        /// The most accepted.
        limit: usize,
    },
    /// URDF text whose elements nest deeper than the loader accepts.
    #[error(
        "the URDF nests elements more than {limit} levels deep \
         (scout_dyn::xml_limits::MAX_URDF_DEPTH); a URDF needs fewer than ten"
    )]
    UrdfTooDeep {
        /// The deepest nesting accepted.
        limit: usize,
    },
    /// A URDF file could not be read from disk.
    #[error("cannot read the URDF file '{path}': {reason}")]
    UrdfRead {
        /// The path that was given.
        path: String,
        /// The operating system's reason.
        reason: String,
    },
    /// Two links or two joints share one name.
    #[error("the URDF names two {what}s '{name}'; names must be unique")]
    DuplicateName {
        /// "link" or "joint".
        what: &'static str,
        /// The repeated name.
        name: String,
    },
    /// A joint with several degrees of freedom, which the model cannot move.
    #[error(
        "joint '{joint}' is of type {kind}, which cooparm cannot move (the base is fixed and \
         joints have one degree of freedom); lock it to hold it at its origin \
         (a mobile base standing still), or make it fixed"
    )]
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// Its URDF type.
        kind: String,
    },
    /// A joint names a parent link that the URDF does not define.
    #[error("joint '{joint}' names parent link '{link}', which the URDF does not define")]
    MissingParentLink {
        /// The joint.
        joint: String,
        /// The missing link.
        link: String,
    },
    /// A joint names a child link that the URDF does not define.
    #[error("joint '{joint}' names child link '{link}', which the URDF does not define")]
    MissingChildLink {
        /// The joint.
        joint: String,
        /// The missing link.
        link: String,
    },
    /// A link is the child of two joints, or links form a cycle.
    #[error(
        "link '{link}' closes a kinematic loop ({detail}); only kinematic trees are supported"
    )]
    KinematicLoop {
        /// A link on the loop.
        link: String,
        /// How the loop was found.
        detail: String,
    },
    /// The URDF has no root link, or several.
    #[error("the URDF must have exactly one root link, found {count}: {names}")]
    RootCount {
        /// How many links have no parent joint.
        count: usize,
        /// Their names.
        names: String,
    },
    /// A link (or a moving body made of links) has zero or negative mass.
    #[error("link '{link}' has mass {mass} kg; a mass must not be negative")]
    NonPositiveMass {
        /// The link.
        link: String,
        /// Its mass.
        mass: f64,
    },
    /// A rotational inertia with a clearly negative principal moment.
    #[error(
        "link '{link}' has an inertia tensor with a negative principal moment \
         (smallest eigenvalue {min_eigenvalue:e} kg m^2, beyond the rounding tolerance of \
         scout_dyn::INERTIA_TOLERANCE times the largest moment)"
    )]
    InertiaNotPositiveDefinite {
        /// The link.
        link: String,
        /// Smallest eigenvalue of the tensor.
        min_eigenvalue: f64,
    },
    /// Principal moments of inertia that no rigid body has: each must be at
    /// most the sum of the other two.
    #[error(
        "{link} has principal moments of inertia {moments:?} kg m^2, which violate the \
         triangle inequality (each at most the sum of the other two, as for every rigid body)"
    )]
    InertiaTriangleInequality {
        /// The link (or "payload").
        link: String,
        /// The principal moments, ascending.
        moments: [f64; 3],
    },
    /// A joint axis of (numerically) zero length.
    #[error("joint '{joint}' has an axis of zero length; give a non-zero <axis xyz=...>")]
    ZeroAxis {
        /// The joint.
        joint: String,
    },
    /// A joint whose limits are inconsistent or missing.
    #[error("joint '{joint}': {reason}")]
    BadLimit {
        /// The joint.
        joint: String,
        /// What is wrong.
        reason: String,
    },
    /// A number in the URDF or in an argument is NaN or infinite.
    #[error("{name} is not finite (NaN or infinite)")]
    NonFinite {
        /// What was not finite.
        name: String,
    },
    /// An end-effector link that the URDF does not define.
    #[error("end-effector link '{link}' is not in the URDF")]
    UnknownLink {
        /// The link.
        link: String,
    },
    /// No end effector was given and the URDF has no leaf link.
    #[error("no end-effector link given and none could be found")]
    NoEndEffector,
    /// An end-effector link with no moving joint between it and the root.
    #[error("the chain from the root to '{link}' has no moving joint")]
    NoMovingJoint {
        /// The end-effector link.
        link: String,
    },
    /// Two chains share a moving joint where the computation needs
    /// independent arms.
    #[error(
        "joint '{joint}' lies on the chains to both '{first}' and '{second}'; \
         {what} needs independent arms"
    )]
    ChainsShareJoint {
        /// The computation.
        what: &'static str,
        /// The shared joint.
        joint: String,
        /// One end effector.
        first: String,
        /// The other end effector.
        second: String,
    },
    /// A link with zero mass but a non-zero inertia tensor.
    #[error(
        "link '{link}' has mass 0 but a non-zero inertia; give it its mass, or zero the \
         inertia to make it a massless frame"
    )]
    MasslessInertia {
        /// The link.
        link: String,
    },
    /// A moving joint below which nothing has mass (M would be singular).
    #[error(
        "moving joint '{joint}' moves no mass (link '{link}' and everything below it are \
         massless frames); lock the joint or give its link an inertial"
    )]
    MasslessBody {
        /// The joint.
        joint: String,
        /// Its child link.
        link: String,
    },
    /// A joint named to be locked that the URDF does not define.
    #[error("joint '{joint}' is named to be locked but is not in the URDF")]
    UnknownJoint {
        /// The name given.
        joint: String,
    },
    /// A lock that cannot be applied.
    #[error("joint '{joint}' cannot be locked as asked: {reason}")]
    BadLock {
        /// The joint.
        joint: String,
        /// What is wrong.
        reason: String,
    },
    /// A mimic joint whose leader is a degree of freedom.
    #[error(
        "joint '{joint}' mimics joint '{leader}', which moves; cooparm does not model \
         coupled joints: lock '{leader}' too (the mimic then follows its locked value)"
    )]
    MimicOfMovingJoint {
        /// The mimic joint.
        joint: String,
        /// The joint it mimics.
        leader: String,
    },
    /// An argument of the wrong size.
    #[error("{name} has length {found}, expected {expected}")]
    DimensionMismatch {
        /// The argument.
        name: &'static str,
        /// The length the model needs.
        expected: usize,
        /// The length given.
        found: usize,
    },
    /// An index past the model's end effectors.
    #[error("end effector {index} requested, the model has {count}")]
    NoSuchEndEffector {
        /// The index asked for.
        index: usize,
        /// How many there are.
        count: usize,
    },
    /// A target position the arm cannot reach.
    #[error(
        "target is unreachable: distance {distance:.6} m from the shoulder, \
         the arm reaches from {reach_min:.6} to {reach_max:.6} m"
    )]
    Unreachable {
        /// Distance from the shoulder joint.
        distance: f64,
        /// Smallest reachable distance.
        reach_min: f64,
        /// Largest reachable distance.
        reach_max: f64,
    },
    /// The inverse-kinematics solution violates a joint limit.
    #[error("IK solution puts joint '{joint}' at {value:.6}, outside [{lower:.6}, {upper:.6}]")]
    OutsideJointLimits {
        /// The joint.
        joint: String,
        /// The solution's value.
        value: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// The damped least-squares IK did not converge.
    #[error(
        "inverse kinematics did not converge in {iterations} iterations (residual {residual:e} m)"
    )]
    IkNoConvergence {
        /// Iterations spent.
        iterations: usize,
        /// Final position error.
        residual: f64,
    },
    /// The numerical inverse kinematics found no posture that puts every end
    /// effector at its target, with or without the joint limits.
    #[error(
        "end effector '{end_effector}' cannot reach its target: the closest posture found \
         leaves it {residual:.6} m away ({iterations} iterations); move the target closer \
         to the arm's base or start from another posture"
    )]
    IkTargetUnreachable {
        /// The end effector farthest from its target.
        end_effector: String,
        /// Its distance from the target at the closest posture found (m).
        residual: f64,
        /// Iterations spent.
        iterations: usize,
    },
    /// The numerical inverse kinematics reached the targets only at a
    /// (nearly) singular posture, where the end effector cannot move in
    /// some direction.
    #[error(
        "end effector '{end_effector}' reaches its target only at a (nearly) singular \
         posture: smallest singular value of its position Jacobian {sigma_min:.3e} m/rad \
         < {threshold:.3e} m/rad; move the target away from the arm's reach limit and from \
         its joint axes"
    )]
    IkSingular {
        /// The end effector (names joined with `+` when only their stacked
        /// Jacobian is singular).
        end_effector: String,
        /// Smallest singular value found (m/rad).
        sigma_min: f64,
        /// The threshold in force (m/rad).
        threshold: f64,
    },
    /// One gripper asked to balance a moment about a point other than its
    /// own: a single point contact transmits a force only.
    #[error(
        "a single gripper ('{end_effector}') holds the payload at one point and cannot balance \
         a moment: {moment} N m stays unbalanced about the object point, {distance} m from the \
         gripper; use Balance::Force, or take the moment about the gripper \
         (scout_dyn::grip_centre) with a point-mass payload"
    )]
    SingleGripperMoment {
        /// The gripper's end-effector link.
        end_effector: String,
        /// Distance from the gripper to the object point (m).
        distance: f64,
        /// Size of the moment left unbalanced (N m).
        moment: f64,
    },
    /// A robot composed of no arm ([`crate::Robot::compose`]).
    #[error("a composed robot needs at least one arm")]
    NoArms,
    /// Two arms of a composed robot with one name prefix.
    #[error(
        "arms {first} and {second} both have the prefix '{prefix}'; give each arm its own \
         prefix, so that their link and joint names stay apart"
    )]
    DuplicatePrefix {
        /// The prefix.
        prefix: String,
        /// The first arm with it (index in the list of arms).
        first: usize,
        /// The second.
        second: usize,
    },
    /// An arm of a composed robot that cannot be built: its URDF, its end
    /// effector, its locks or its mount.
    #[error("arm {index} (prefix '{prefix}'): {error}")]
    Arm {
        /// The arm's index in the list of arms.
        index: usize,
        /// Its prefix.
        prefix: String,
        /// What is wrong with it, in the names of its own URDF.
        error: Box<ModelError>,
    },
    /// A composed tree that cannot be written as URDF text.
    #[error("cannot write the composed URDF: {0}")]
    UrdfWrite(String),
    /// A matrix that must be invertible is not (numerically).
    #[error("{what} is singular or not positive definite")]
    Singular {
        /// Which matrix.
        what: &'static str,
    },
}
