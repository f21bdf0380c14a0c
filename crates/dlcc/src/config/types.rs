//! The configuration's sections and keys: for each key its doc comment (what
//! the template prints above it), its type, its default and its ranges
//! (checked by `Config::validate`, printed by the template), in one place.
//!
//! Docs say what a key means and why its default is what it is; its value
//! and range are printed from the definition, never restated by hand.

use scout_dyn::SCOUT_END_EFFECTORS;

use super::range::{
    Arms, AtMost, Between, Each, Finite, Fraction, Names, NonNegative, PerJoint, Positive,
    RigidBodyInertia, WholeFraction,
};
use super::schema::section;
use crate::path::TimeSplit;
use crate::scenario::GAIN_PERIOD;
use crate::{fixed_len, named_enum};

section! {
    /// The whole configuration, one field per TOML section.
    pub struct Config {}
    sections {
        /// `[robot]`: the robot model.
        robot: RobotConfig;
        /// `[path]`: the task.
        path: PathConfig;
        /// `[payload]`: the carried load.
        payload: PayloadConfig;
        /// `[controller]`: weights and OSMC settings.
        controller: ControllerConfig;
        /// `[uncertainty]`: how the simulated plant deviates from the nominal model.
        uncertainty: UncertaintyConfig;
        /// `[simulation]`: integration and control timing.
        simulation: SimulationConfig;
        /// `[dlcc]`: the load capacity search of Fig. 8.
        dlcc: DlccConfig;
        /// `[output]`: the recording.
        output: OutputConfig;
    }
}

section! {
    /// `[robot]`: the robot model: the embedded Scout, one URDF (`urdf`,
    /// `end_effectors`, `lock`), or arms from their makers' single-arm URDFs
    /// on a common world link (`arms`).
    pub struct RobotConfig {
        /// A URDF file to use instead of the embedded Scout (a relative path
        /// is taken from the directory of the configuration file; for a
        /// configuration given as text, from the working directory). Unset:
        /// the embedded Scout of Tables I-III with the friction of
        /// `docs/scenario.md`.
        #[serde(skip_serializing_if = "Option::is_none")]
        urdf: Option<String> = None;
        /// End-effector links, one arm each, in the order of `q` (for the
        /// Scout right arm then left arm, eq 53); the default is the Scout's.
        end_effectors: Vec<String> = SCOUT_END_EFFECTORS.iter().map(|s| s.to_string()).collect(),
            range Names { min: 1, what: "link names, one per arm" };
        /// Joints held fixed and merged into their parent link, as `cooparm
        /// info --lock`: `"joint"` holds it at 0 clamped into its limits,
        /// `"joint=position"` at that position (rad or m). Joints on no chain
        /// to an end effector are held fixed anyway (docs/robots.md).
        lock: Vec<String> = Vec::new();
        /// Arms from single-arm URDFs, one `[[robot.arms]]` table each, in
        /// the order of `q`; instead of `urdf`, `end_effectors` and `lock`.
        /// Keys of a table: `urdf` (the arm's URDF file; a relative path is
        /// taken from the directory of the configuration file), `prefix`
        /// (put before each of the arm's link and joint names, unique among
        /// the arms, e.g. "left_"), `end_effector` (a link of the arm's
        /// URDF), `xyz` and `rpy` (where the arm's root link is mounted in
        /// the world frame: m, and roll, pitch, yaw in rad as a URDF origin;
        /// 0 when left out) and `lock` (joints of the arm's URDF held fixed,
        /// as `lock` above; none when left out).
        arms: Vec<ArmConfig> = Vec::new(), range Arms;
    }
}

/// One `[[robot.arms]]` table (see `RobotConfig::arms`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmConfig {
    /// The arm's URDF file.
    pub urdf: String,
    /// Put before each of the arm's link, joint and material names.
    pub prefix: String,
    /// The arm's end-effector link, as its URDF names it.
    pub end_effector: String,
    /// Mount position of the arm's root link in the world frame (m).
    #[serde(default, deserialize_with = "fixed_len::vector")]
    pub xyz: [f64; 3],
    /// Mount orientation: roll, pitch, yaw (rad), as a URDF origin.
    #[serde(default, deserialize_with = "fixed_len::vector")]
    pub rpy: [f64; 3],
    /// Joints of the arm's URDF held fixed, as `[robot] lock`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub lock: Vec<String>,
}

impl super::schema::KeyType for Vec<ArmConfig> {}

named_enum! {
    /// Which path the payload follows.
    #[derive(Default)]
    pub enum PathKind: "path kind" {
        /// The Z path of section 4.2 (`[path.z]`).
        #[default]
        Z = "z",
        /// One straight stroke (`[path.line]`).
        Line = "line",
        /// The user's rest points (`[path.waypoints]`).
        Waypoints = "waypoints",
    }
}

named_enum! {
    /// The inverse-kinematics elbow branch (see `scout_dyn::Elbow`).
    #[derive(Default)]
    pub enum ElbowBranch: "elbow branch" {
        /// `theta3 <= 0`: the branch that is inside the joint limits at the
        /// paper's start point.
        #[default]
        Down = "down",
        /// `theta3 >= 0`.
        Up = "up",
    }
}

named_enum! {
    /// In which frame `[path.z] start` is given.
    #[derive(Default)]
    pub enum StartFrame: "start frame" {
        /// The right end effector, in the right arm's base frame (the frame in
        /// which the paper's IK works, section 4.1).
        #[default]
        RightArm = "right_arm",
        /// The right end effector, in the world (robot base) frame.
        RightWorld = "right_world",
        /// The payload centre, in the world frame.
        Object = "object",
    }
}

section! {
    /// `[path]`: the task.
    pub struct PathConfig {
        /// The path of the payload centre; the default is section 4.2's Z.
        kind: PathKind = PathKind::Z;
        /// IK branch of both arms; the default is the one inside the joint
        /// limits at the paper's start point (`docs/scenario.md`).
        elbow: ElbowBranch = ElbowBranch::Down;
        /// Where each end effector holds the payload relative to its centre
        /// (world axes, m), one offset per end effector in the order of
        /// `robot.end_effectors`. By default the Scout's: the left gripper is
        /// the mirror image of the right one across the robot's y = 0 plane
        /// (`docs/scenario.md`, "The Z path"). An empty list takes them from
        /// `start`: each end effector where it is in that posture, the
        /// payload centre at their mean.
        #[serde(deserialize_with = "fixed_len::points")]
        grip_offsets: Vec<[f64; 3]> = vec![[0.0, -0.15, 0.0], [0.0, 0.15, 0.0]], range Finite;
        /// The robot's posture at t = 0 (rad or m, one value per joint in the
        /// order `cooparm info` lists them). Set, the payload starts at the
        /// grip centre of this posture (the mean of its end-effector
        /// positions) and the path keeps its shape, moved to start there:
        /// `[path.line] start = [0, 0, 0]`, `end = [0.1, 0, 0]` carries the
        /// payload 10 cm along x from where the grippers hold it. Unset, the
        /// path is where its section puts it (the Scout's absolute Z path).
        #[serde(skip_serializing_if = "Option::is_none")]
        start: Option<Vec<f64>> = None, range Finite;
        /// The posture the spare joints of a redundant robot are drawn toward
        /// along the path, and the one the inverse kinematics of t = 0
        /// searches nearest when `start` is unset (rad or m, one value per
        /// joint). Unset: `start`, or without it the middle of each joint's
        /// range. The Scout's closed-form inverse kinematics does not use it.
        #[serde(skip_serializing_if = "Option::is_none")]
        rest: Option<Vec<f64>> = None, range Finite;
    }
    sections {
        /// `[path.z]`.
        z: ZConfig;
        /// `[path.line]`.
        line: LineConfig;
        /// `[path.waypoints]`.
        waypoints: WaypointsConfig;
    }
}

section! {
    /// `[path.z]`: the Latin Z of section 4.2 (`dlcc::ZPath`).
    pub struct ZConfig {
        /// The start point (m), in `start_frame`; the default is the paper's
        /// initial point.
        #[serde(deserialize_with = "fixed_len::vector")]
        start: [f64; 3] = [0.05, -0.05, 0.3], range Finite;
        /// The frame of `start`.
        start_frame: StartFrame = StartFrame::RightArm;
        /// Direction of the top and bottom strokes (world). The default,
        /// forward, puts the Z in the vertical x-z plane, where the two arms
        /// move as mirror images.
        #[serde(deserialize_with = "fixed_len::vector")]
        across: [f64; 3] = [1.0, 0.0, 0.0], range Finite;
        /// Direction from the top to the bottom stroke (world), not parallel
        /// to `across`.
        #[serde(deserialize_with = "fixed_len::vector")]
        down: [f64; 3] = [0.0, 0.0, -1.0], range Finite;
        /// Length of the top and bottom strokes (m).
        width: f64 = 0.1, range Positive;
        /// Drop from the top to the bottom stroke (m).
        height: f64 = 0.1, range Positive;
        /// Total time (s); the default is the paper's run time.
        duration: f64 = 6.0, range Positive;
        /// How the time is split between the three strokes.
        time_split: TimeSplit = TimeSplit::EqualSpeed;
    }
}

section! {
    /// `[path.line]`: one stroke of the payload centre (world, m).
    pub struct LineConfig {
        /// Start (world, m); the default is the Z path's first corner.
        #[serde(deserialize_with = "fixed_len::vector")]
        start: [f64; 3] = [0.05, 0.0, 0.3], range Finite;
        /// End (world, m); the default is the Z path's last corner.
        #[serde(deserialize_with = "fixed_len::vector")]
        end: [f64; 3] = [0.15, 0.0, 0.2], range Finite;
        /// Duration (s).
        duration: f64 = 3.0, range Positive;
    }
}

section! {
    /// `[path.waypoints]`: rest points of the payload centre and stroke times.
    pub struct WaypointsConfig {
        /// The points the payload centre rests at, in order (world, m); the
        /// default is the Z path's four corners.
        #[serde(deserialize_with = "fixed_len::points")]
        points: Vec<[f64; 3]> = vec![
            [0.05, 0.0, 0.3],
            [0.15, 0.0, 0.3],
            [0.05, 0.0, 0.2],
            [0.15, 0.0, 0.2],
        ];
        /// The duration of each stroke from one point to the next (s).
        durations: Vec<f64> = vec![2.0, 2.0, 2.0];
    }
}

named_enum! {
    /// How the grippers hold the payload: the plant's model of the grasp.
    #[derive(Default)]
    pub enum Attachment: "attachment" {
        /// A rigid grasp that transmits any force: the payload's wrench is
        /// split as `distribution` commands, internal force included.
        #[default]
        Rigid = "rigid",
        /// Each gripper carries half the payload's weight and inertial force,
        /// whatever the controllers command: no internal force (the textbook
        /// baseline).
        Halved = "halved",
        /// A rigid body gripped at one point per gripper through a ball
        /// joint, closing the chain: the grippers cannot move apart, and the
        /// internal force is the constraint's, not what the controllers
        /// command (`dlcc::closed_chain`; MuJoCo's `connect` equality). The
        /// payload is a point mass at its centre, which must lie between the
        /// grip points.
        ClosedChain = "closed_chain",
        /// Each gripper holds a rope (`rope_length`, tied to the payload at
        /// `rope_attachments`) from which the payload hangs and swings: its
        /// own states, tension only, along the rope (the paper's experiment,
        /// section 6). The controllers feed forward the rope forces measured
        /// at the grippers instead of a model of the load.
        Ropes = "ropes",
    }
}

named_enum! {
    /// How the payload's wrench is split between the arms: the controllers'
    /// load feed-forward (eq 51) and, with a rigid grasp, the plant's.
    #[derive(Default)]
    pub enum Distribution: "load distribution" {
        /// The optimal distribution of eqs (43)-(46) with the weights
        /// `controller.qbar_right`, `qbar_left` (eq 44), force and moment
        /// balanced.
        #[default]
        Optimal = "optimal",
        /// Half to each arm, no internal force.
        Halved = "halved",
    }
}

section! {
    /// `[payload]`: the carried load.
    pub struct PayloadConfig {
        /// Payload mass for `cooparm simulate` (kg); the default is one of the
        /// paper's 100 g blocks.
        mass: f64 = 0.1, range NonNegative;
        /// Rotational inertia about the payload's centre, world axes (kg m^2),
        /// row by row; the default is the paper's point load ("spot load",
        /// section 4.2).
        #[serde(deserialize_with = "fixed_len::rows")]
        inertia: [[f64; 3]; 3] = [[0.0; 3]; 3], range RigidBodyInertia;
        /// How the grippers hold it in the simulated plant; the default is
        /// the paper's model (eqs 40-46 with a rigid grasp,
        /// `docs/scenario.md`).
        attachment: Attachment = Attachment::Rigid;
        /// How its wrench is split between the arms.
        distribution: Distribution = Distribution::Optimal;
        /// Unstretched length of each rope with `attachment = "ropes"` (m).
        rope_length: f64 = 0.2, range Positive;
        /// Where each rope is tied to the payload with `attachment = "ropes"`,
        /// right then left: the offset (world axes, m) from the point of the
        /// payload its gripper would hold (`path.grip_offsets`). The default
        /// hangs both ropes vertically; `[[0, 0.15, 0], [0, -0.15, 0]]` ties
        /// both at the centre of the default path's payload (a V of ropes).
        #[serde(deserialize_with = "fixed_len::rows")]
        rope_attachments: [[f64; 3]; 2] = [[0.0; 3]; 2], range Finite;
    }
}

named_enum! {
    /// Which controllers to run.
    #[derive(Default)]
    pub enum ControllerChoice: "controller choice" {
        /// OSMC only.
        Osmc = "osmc",
        /// The SDRE baseline only.
        Sdre = "sdre",
        /// Both (the paper's comparison, Fig. 10).
        #[default]
        Both = "both",
    }
}

named_enum! {
    /// Where the Riccati gain comes from (plain data for `osmc::GainSource`).
    #[derive(Default)]
    pub enum GainChoice: "gain source" {
        /// Solve the SDRE every step.
        #[default]
        Exact = "exact",
        /// Power series approximation, eqs (32)-(38), `psa_order` terms.
        Psa = "psa",
        /// The first step's gain, held.
        Frozen = "frozen",
    }
}

named_enum! {
    /// OSMC sliding-surface gain (plain data for `osmc::Horizon`).
    #[derive(Default)]
    pub enum HorizonChoice: "horizon" {
        /// Finite-horizon SDDRE gain, eqs (8)-(12).
        #[default]
        Finite = "finite",
        /// Steady-state gain, eq (6).
        Steady = "steady",
    }
}

named_enum! {
    /// How the Riccati gain is designed (plain data for `osmc::Design`).
    #[derive(Default)]
    pub enum DesignChoice: "gain design" {
        /// The paper's continuous-time design: the CARE (eq 6) or the
        /// finite-horizon SDDRE (eqs 8-12) of the SDC pair.
        #[default]
        Continuous = "continuous",
        /// Discrete-time design for the zero-order hold at
        /// `simulation.control_rate`: the SDC pair discretised exactly over
        /// the period, the DARE gain (docs/reproduction.md).
        Discrete = "discrete",
    }
}

named_enum! {
    /// Switching function of eq (15) (plain data for `osmc::Switching`).
    #[derive(Default)]
    pub enum SwitchingChoice: "switching" {
        /// `sat(s / phi)` with a fixed `phi`.
        Saturation = "saturation",
        /// `sat(s / phi)` with `phi = K_corr / lambda` (a boundary layer of
        /// bandwidth `lambda`, Slotine's balance condition).
        #[default]
        BoundaryLayer = "boundary_layer",
        /// `sgn(s)` as printed.
        Sign = "sign",
    }
}

named_enum! {
    /// The SDRE baseline's law (plain data for `osmc::SdreBaseline`).
    #[derive(Default)]
    pub enum SdreBaselineChoice: "SDRE baseline" {
        /// Tracking with the model feed-forward `M q_ddot_des + (C + B_v)
        /// q_dot_des` and `u_add` of eq (51).
        #[default]
        Full = "full",
        /// The regulator on the tracking error, `u = u_add - R^-1 B^T K
        /// x_tilde`: only eq (51)'s compensation, no model feed-forward.
        Regulator = "regulator",
    }
}

/// The lengths of a per-joint list of `[controller]`
/// (`config/weights.rs` sizes it for the loaded robot).
const JOINT_LISTS: &str = "one number for every joint or one per joint of the robot";
/// The lengths of `controller.q`.
const STATE_LISTS: &str = "one number for every state, one per joint (its position and speed \
                           alike) or one per state of the robot";
/// The lengths of a load-distribution weight.
const ARM_LISTS: &str = "one number for every joint of the arm or one per joint of the arm";

section! {
    /// `[controller]`: weights and OSMC settings; the defaults are the
    /// paper's (Table IV) where it gives them.
    pub struct ControllerConfig {
        /// Which controllers `cooparm dlcc` compares.
        which: ControllerChoice = ControllerChoice::Both;
        /// The SDRE baseline's law (`docs/reproduction.md` compares both).
        sdre: SdreBaselineChoice = SdreBaselineChoice::Full;
        /// Diagonal of R (Table IV), one input weight per joint in the
        /// order of the robot's joints; one value applies to every joint.
        r: Vec<f64> = vec![0.01], range PerJoint { lengths: JOINT_LISTS, each: Each::Positive };
        /// Diagonal of Q (Table IV) over the states `[q, q_dot]`: one value
        /// for every state, one per joint (the same weight on a joint's
        /// position and speed), or one per state (positions, then speeds).
        q: Vec<f64> = vec![100.0], range PerJoint { lengths: STATE_LISTS, each: Each::NonNegative };
        /// Diagonal of the load-distribution weight Qbar of the first end
        /// effector (the Scout's right arm, Qbar_r of Table IV), one value
        /// per joint of its arm or one for all of them.
        qbar_right: Vec<f64> = vec![1.0], range PerJoint { lengths: ARM_LISTS, each: Each::Positive };
        /// Diagonal of Qbar of the second end effector (the Scout's left
        /// arm, Qbar_l).
        qbar_left: Vec<f64> = vec![1.0], range PerJoint { lengths: ARM_LISTS, each: Each::Positive };
        /// The load-distribution weights of every end effector, in the order
        /// of the robot's end effectors, each a diagonal as `qbar_right`
        /// (e.g. `[[1.0], [1.0], [2.0]]` for three grippers). Unset: the
        /// first end effector takes `qbar_right` and the second `qbar_left`;
        /// a robot with more than two end effectors needs this key. When set,
        /// `qbar_right` and `qbar_left` must keep their defaults.
        #[serde(skip_serializing_if = "Option::is_none")]
        qbar: Option<Vec<Vec<f64>>> = None, range PerJoint { lengths: ARM_LISTS, each: Each::Positive };
        /// Where the Riccati gain comes from.
        gain: GainChoice = GainChoice::Exact;
        /// Terms of the power series when `gain = "psa"`.
        psa_order: usize = 8, range Between(1, 32);
        /// OSMC's sliding-surface gain in the continuous design (the
        /// discrete design's is the steady-state DARE solution).
        horizon: HorizonChoice = HorizonChoice::Finite;
        /// Gain design of both controllers: the paper's continuous-time one,
        /// or the discrete-time one for the sampled loop's period
        /// `1 / simulation.control_rate` (in both timing models).
        design: DesignChoice = DesignChoice::Continuous;
        /// OSMC finite horizon t_f (s). Unset: the path's duration (the task's
        /// end, the paper's 6 s). After t_f (in `simulation.extra_time`, or
        /// when set shorter than the path) OSMC holds the steady-state gain of
        /// eq (6).
        #[serde(skip_serializing_if = "Option::is_none")]
        final_time: Option<f64> = None, range Positive;
        /// OSMC final weight F = final_weight I12 (eq 4); the default makes
        /// F = Q.
        final_weight: f64 = 100.0, range NonNegative;
        /// OSMC's switching function.
        switching: SwitchingChoice = SwitchingChoice::BoundaryLayer;
        /// Boundary-layer half-width phi of sat(s / phi) for `switching =
        /// "saturation"`.
        phi: f64 = 0.05, range Positive;
        /// Boundary-layer bandwidth lambda (rad/s) for `switching =
        /// "boundary_layer"`. The default gives `lambda T = 0.5` at the 1 kHz
        /// control rate, a well-damped sampled loop (the sliding variable
        /// loses half its error per period) with room for the plant's 10 %
        /// mass error.
        lambda: f64 = 500.0, range Positive;
        /// Reaching rates eta of eq (23), one per joint or one for all.
        eta: Vec<f64> = vec![0.1], range PerJoint { lengths: JOINT_LISTS, each: Each::Positive };
    }
    sections {
        /// `[controller.bounds]`.
        bounds: BoundsConfig;
    }
}

section! {
    /// `[controller.bounds]`: the deviation bounds behind F and D of eqs
    /// (18)-(21), as the controller assumes them.
    pub struct BoundsConfig {
        /// Relative bound on link masses and inertias.
        inertia: f64 = 0.1, range Fraction { from: 0.0 };
        /// Relative bound on friction coefficients.
        friction: f64 = 0.2, range Fraction { from: 0.0 };
        /// Relative bound on the payload mass.
        payload: f64 = 0.1, range Fraction { from: 0.0 };
        /// Unmodelled torque per joint (N m), one per joint or one for all;
        /// the default is about 1 % of the Scout's stall torque.
        disturbance: Vec<f64> = vec![0.01], range PerJoint { lengths: JOINT_LISTS, each: Each::NonNegative };
    }
}

section! {
    /// `[uncertainty]`: the simulated plant ("actual system", Fig. 5) relative
    /// to the controllers' nominal model. Each value is a relative deviation
    /// applied to every link (`mass_plant = (1 + mass) mass_nominal`).
    pub struct UncertaintyConfig {
        /// Link masses. The real arm carries screws, cables and servo horns
        /// that Table I's three-digit masses leave out: the default is at the
        /// edge of the controller's `controller.bounds.inertia`, in the
        /// direction that costs torque.
        mass: f64 = 0.1, range Fraction { from: -0.9 };
        /// Link rotational inertias; by default as the masses.
        inertia: f64 = 0.1, range Fraction { from: -0.9 };
        /// Friction coefficients of eq (41). Friction values are our
        /// assumption (`docs/scenario.md`), so the default is the widest
        /// deviation the controller's `controller.bounds.friction` covers.
        friction: f64 = 0.2, range Fraction { from: -1.0 };
        /// The payload as the plant sees it; by default exact: the blocks are
        /// weighed.
        payload: f64 = 0.0, range Fraction { from: -0.9 };
    }
}

named_enum! {
    /// The timing of the control loop.
    #[derive(Default)]
    pub enum ControlTiming: "control timing" {
        /// The controller at every plant step (the idealised continuous loop of
        /// an ODE simulation).
        Continuous = "continuous",
        /// Zero-order hold at `control_rate`.
        Sampled = "sampled",
        /// Both, one after the other (the DLCC table covers both).
        #[default]
        Both = "both",
    }
}

section! {
    /// `[simulation]`: integration and control timing.
    pub struct SimulationConfig {
        /// Plant step of the sampled loop (s), classical RK4 between the
        /// zero-order-hold samples. The default is four steps per 1 kHz
        /// period; halving it changes the result by less than 1 %
        /// (tests/simulation.rs).
        plant_step: f64 = 2.5e-4, range Positive, AtMost(0.01, "s");
        /// Plant step of the continuous loop (s), the L-stable Rosenbrock
        /// method ROS2 with the controller at every stage. ROS2 needs no step
        /// below the SDRE's 1e5 rad/s poles; halving the default changes the
        /// result by less than 1 %.
        continuous_step: f64 = 2.5e-4,
            range Positive, WholeFraction { of: GAIN_PERIOD, what: "gain period" };
        /// Which timing models run.
        control: ControlTiming = ControlTiming::Both;
        /// Rate of the sampled controller (Hz); the default is what the real
        /// robot's loop can run.
        control_rate: f64 = 1000.0, range Positive;
        /// Time simulated after the path's end, holding its last point (s).
        extra_time: f64 = 0.0, range NonNegative;
    }
}

named_enum! {
    /// When a trial counts as having exceeded the motors.
    #[derive(Default)]
    pub enum TorqueCriterion: "torque criterion" {
        /// Torques are clipped to eq (52) as on the robot and only the tracking
        /// error decides; a failure while clipped reports the torque limit as
        /// binding.
        #[default]
        Clip = "clip",
        /// A trial fails as soon as a commanded (unclipped) torque leaves the
        /// envelope of eq (52).
        Envelope = "envelope",
        /// A trial fails when the commands have been clipped for longer than
        /// `max_saturation_time` in total.
        SaturationTime = "saturation_time",
    }
}

named_enum! {
    /// Which physical limits the DLCC table shows.
    #[derive(Default)]
    pub enum LimitReport: "limit report" {
        /// The plant's own (its attachment and distribution).
        #[default]
        Plant = "plant",
        /// Also the limit with the equal split and, for a rigid grasp, with
        /// the internal force chosen at each instant to fit the motors (the
        /// upper bound over every split).
        All = "all",
    }
}

section! {
    /// `[dlcc]`: the search of Fig. 8.
    pub struct DlccConfig {
        /// Payload increment of the coarse search (kg); the default is the
        /// paper's 100 g blocks.
        step: f64 = 0.1, range Positive;
        /// Resolution of the bisection between the last passing and the first
        /// failing step (kg).
        refinement: f64 = 0.001, range Positive;
        /// Tolerance on the end-effector error E(t) of eq (59) (m); the
        /// default is the paper's 1 cm.
        error_tolerance: f64 = 0.01, range Positive;
        /// When a trial counts as having exceeded the motors.
        torque_criterion: TorqueCriterion = TorqueCriterion::Clip;
        /// Total clipped time allowed with `torque_criterion =
        /// "saturation_time"` (s).
        max_saturation_time: f64 = 0.05, range NonNegative;
        /// First payload tried (kg).
        start_payload: f64 = 0.0, range NonNegative;
        /// Largest payload tried (kg); reaching it ends the search.
        max_payload: f64 = 3.0, range Positive;
        /// Which physical limits `cooparm dlcc` prints.
        limits: LimitReport = LimitReport::Plant;
    }
}

named_enum! {
    /// Which trials of a DLCC search get their full time series recorded.
    #[derive(Default)]
    pub enum TrialRecording: "trial recording" {
        /// None: only the per-trial summaries.
        None = "none",
        /// The last passing and the first failing trial of each controller.
        #[default]
        Final = "final",
        /// Every trial.
        All = "all",
    }
}

section! {
    /// `[output]`: the recording.
    pub struct OutputConfig {
        /// The MCAP file; empty for none.
        mcap: String = "cooparm.mcap".into();
        /// Rate of the recorded time series (Hz).
        record_rate: f64 = 1000.0, range Positive;
        /// Which DLCC trials are recorded in full.
        trials: TrialRecording = TrialRecording::Final;
    }
}
