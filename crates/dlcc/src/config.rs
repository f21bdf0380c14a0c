//! The TOML configuration of `cooparm simulate` and `cooparm dlcc`.
//!
//! Every field has a default, and [`Config::default`] is the paper's scenario
//! (sections 4.2 and 6, Table IV) on the embedded Scout: `cooparm dlcc` with
//! no file runs it. A file needs only the keys it changes. Unknown keys are
//! errors (`#[serde(deny_unknown_fields)]` on every section) and
//! [`Config::validate`] names the key of any out-of-range value, e.g.
//! `dlcc.error_tolerance must be > 0 (got -1)`. [`Config::to_toml_string`]
//! writes the whole file with a comment on every key (`cooparm config
//! --print`).
//!
//! Controller settings are kept as plain data here; the simulation maps them
//! onto `osmc::Settings`.

use nalgebra::{Matrix3, Vector3};
use scout_dyn::{Elbow, Payload, Robot, SCOUT_END_EFFECTORS, SCOUT_URDF};
use serde::{Deserialize, Serialize};

use crate::error::{invalid, DlccError, Result};
use crate::fixed_len;
use crate::path::{Path, TimeSplit, ZPath};

/// The whole configuration, one field per TOML section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct Config {
    /// `[robot]`: the robot model.
    pub robot: RobotConfig,
    /// `[path]`: the task.
    pub path: PathConfig,
    /// `[payload]`: the carried load.
    pub payload: PayloadConfig,
    /// `[controller]`: weights and OSMC settings.
    pub controller: ControllerConfig,
    /// `[uncertainty]`: how the simulated plant deviates from the nominal model.
    pub uncertainty: UncertaintyConfig,
    /// `[simulation]`: integration and control timing.
    pub simulation: SimulationConfig,
    /// `[dlcc]`: the load capacity search of Fig. 8.
    pub dlcc: DlccConfig,
    /// `[output]`: the recording.
    pub output: OutputConfig,
}

/// `[robot]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotConfig {
    /// A URDF file to use instead of the embedded Scout (relative paths are
    /// taken from the working directory). Default: none, the embedded Scout
    /// of Tables I-III with the friction of `docs/scenario.md`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub urdf: Option<String>,
    /// End-effector links, right arm then left arm (eq 53). Default
    /// `["r_ee", "l_ee"]`, the Scout's.
    pub end_effectors: Vec<String>,
}

impl Default for RobotConfig {
    fn default() -> Self {
        Self {
            urdf: None,
            end_effectors: SCOUT_END_EFFECTORS.iter().map(|s| s.to_string()).collect(),
        }
    }
}

impl RobotConfig {
    /// The robot model and its URDF text (for the recording).
    pub fn load(&self) -> Result<(Robot, String)> {
        match &self.urdf {
            None if self.end_effectors == SCOUT_END_EFFECTORS => {
                Ok((Robot::scout(), SCOUT_URDF.to_string()))
            }
            None => {
                let ee: Vec<&str> = self.end_effectors.iter().map(String::as_str).collect();
                let mut robot = Robot::from_urdf_str(SCOUT_URDF, &ee)?;
                robot.friction.fill(scout_dyn::SCOUT_FRICTION);
                Ok((robot, SCOUT_URDF.to_string()))
            }
            Some(file) => {
                let text = scout_dyn::read_urdf_file(std::path::Path::new(file))?;
                let ee: Vec<&str> = self.end_effectors.iter().map(String::as_str).collect();
                Ok((Robot::from_urdf_str(&text, &ee)?, text))
            }
        }
    }
}

/// Which path the payload follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum PathKind {
    /// The Z path of section 4.2 (`[path.z]`).
    #[default]
    Z,
    /// One straight stroke (`[path.line]`).
    Line,
    /// The user's rest points (`[path.waypoints]`).
    Waypoints,
}

/// The inverse-kinematics elbow branch (see `scout_dyn::Elbow`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ElbowBranch {
    /// `theta3 <= 0`: the branch that is inside the joint limits at the
    /// paper's start point.
    #[default]
    Down,
    /// `theta3 >= 0`.
    Up,
}

impl From<ElbowBranch> for Elbow {
    fn from(e: ElbowBranch) -> Elbow {
        match e {
            ElbowBranch::Down => Elbow::Down,
            ElbowBranch::Up => Elbow::Up,
        }
    }
}

/// In which frame `[path.z] start` is given.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum StartFrame {
    /// The right end effector, in the right arm's base frame (the frame in
    /// which the paper's IK works, section 4.1): the paper's
    /// [0.05, -0.05, 0.3] m.
    #[default]
    RightArm,
    /// The right end effector, in the world (robot base) frame.
    RightWorld,
    /// The payload centre, in the world frame.
    Object,
}

/// `[path]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PathConfig {
    /// "z", "line" or "waypoints". Default "z" (section 4.2).
    pub kind: PathKind,
    /// IK branch of both arms. Default "down", the one inside the joint
    /// limits at the paper's start point (`docs/scenario.md`).
    pub elbow: ElbowBranch,
    /// Where each end effector holds the payload relative to its centre
    /// (world axes, m), right then left. Default `[0, -0.15, 0]`,
    /// `[0, 0.15, 0]`: the left gripper is the mirror image of the right one
    /// across the robot's y = 0 plane, 0.3 m apart (`docs/scenario.md`, "The Z
    /// path").
    #[serde(deserialize_with = "fixed_len::rows")]
    pub grip_offsets: [[f64; 3]; 2],
    /// `[path.z]`.
    pub z: ZConfig,
    /// `[path.line]`.
    pub line: LineConfig,
    /// `[path.waypoints]`.
    pub waypoints: WaypointsConfig,
}

impl Default for PathConfig {
    fn default() -> Self {
        Self {
            kind: PathKind::Z,
            elbow: ElbowBranch::Down,
            grip_offsets: [[0.0, -0.15, 0.0], [0.0, 0.15, 0.0]],
            z: ZConfig::default(),
            line: LineConfig::default(),
            waypoints: WaypointsConfig::default(),
        }
    }
}

/// `[path.z]`: the Latin Z of section 4.2 (see [`ZPath`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ZConfig {
    /// The start point (m), in `start_frame`. Default [0.05, -0.05, 0.3], the
    /// paper's initial point.
    #[serde(deserialize_with = "fixed_len::vector")]
    pub start: [f64; 3],
    /// "right_arm", "right_world" or "object". Default "right_arm".
    pub start_frame: StartFrame,
    /// Direction of the top and bottom strokes (world). Default [1, 0, 0]:
    /// forward, so the Z lies in the vertical x-z plane and the two arms
    /// move as mirror images.
    #[serde(deserialize_with = "fixed_len::vector")]
    pub across: [f64; 3],
    /// Direction from the top to the bottom stroke (world). Default [0, 0, -1].
    #[serde(deserialize_with = "fixed_len::vector")]
    pub down: [f64; 3],
    /// Length of the top and bottom strokes (m). Default 0.1.
    pub width: f64,
    /// Drop from the top to the bottom stroke (m). Default 0.1.
    pub height: f64,
    /// Total time (s). Default 6, the paper's run time.
    pub duration: f64,
    /// "equal_speed" (stroke times in proportion to their lengths) or
    /// "equal_time". Default "equal_speed".
    pub time_split: TimeSplit,
}

impl Default for ZConfig {
    fn default() -> Self {
        Self {
            start: [0.05, -0.05, 0.3],
            start_frame: StartFrame::RightArm,
            across: [1.0, 0.0, 0.0],
            down: [0.0, 0.0, -1.0],
            width: 0.1,
            height: 0.1,
            duration: 6.0,
            time_split: TimeSplit::EqualSpeed,
        }
    }
}

/// `[path.line]`: one stroke of the payload centre (world, m).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LineConfig {
    /// Start (world, m). Default [0.05, 0, 0.3], the Z path's first corner.
    #[serde(deserialize_with = "fixed_len::vector")]
    pub start: [f64; 3],
    /// End (world, m). Default [0.15, 0, 0.2], the Z path's last corner.
    #[serde(deserialize_with = "fixed_len::vector")]
    pub end: [f64; 3],
    /// Duration (s). Default 3.
    pub duration: f64,
}

impl Default for LineConfig {
    fn default() -> Self {
        Self {
            start: [0.05, 0.0, 0.3],
            end: [0.15, 0.0, 0.2],
            duration: 3.0,
        }
    }
}

/// `[path.waypoints]`: rest points of the payload centre and stroke times.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WaypointsConfig {
    /// Points (world, m), at least two. Default: the Z path's four corners.
    #[serde(deserialize_with = "fixed_len::points")]
    pub points: Vec<[f64; 3]>,
    /// One duration per stroke (s), `points.len() - 1` of them. Default 2 s each.
    pub durations: Vec<f64>,
}

impl Default for WaypointsConfig {
    fn default() -> Self {
        Self {
            points: vec![
                [0.05, 0.0, 0.3],
                [0.15, 0.0, 0.3],
                [0.05, 0.0, 0.2],
                [0.15, 0.0, 0.2],
            ],
            durations: vec![2.0, 2.0, 2.0],
        }
    }
}

impl PathConfig {
    /// The path of the payload centre and the grip offsets, for `robot`
    /// (needed to place the right arm's base frame for
    /// [`StartFrame::RightArm`]).
    pub fn build(&self, robot: &Robot) -> Result<(Path, [Vector3<f64>; 2])> {
        let grips = [
            Vector3::from(self.grip_offsets[0]),
            Vector3::from(self.grip_offsets[1]),
        ];
        let path = match self.kind {
            PathKind::Z => {
                let z = &self.z;
                let start = Vector3::from(z.start);
                let object = match z.start_frame {
                    StartFrame::Object => start,
                    StartFrame::RightWorld => start - grips[0],
                    StartFrame::RightArm => {
                        let chain = robot.chains.first().ok_or(DlccError::RobotShape {
                            expected: "at least one arm".into(),
                            found: "none".into(),
                        })?;
                        let base = &robot.bodies[chain.first].origin;
                        base.rotation * start + base.translation - grips[0]
                    }
                };
                Path::z_path(&ZPath {
                    start: object,
                    across: Vector3::from(z.across),
                    down: Vector3::from(z.down),
                    width: z.width,
                    height: z.height,
                    duration: z.duration,
                    time_split: z.time_split,
                })?
            }
            PathKind::Line => Path::line(
                Vector3::from(self.line.start),
                Vector3::from(self.line.end),
                self.line.duration,
            )?,
            PathKind::Waypoints => {
                let pts: Vec<Vector3<f64>> = self
                    .waypoints
                    .points
                    .iter()
                    .map(|p| Vector3::from(*p))
                    .collect();
                Path::waypoints(&pts, &self.waypoints.durations)?
            }
        };
        Ok((path, grips))
    }
}

/// `[payload]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PayloadConfig {
    /// Payload mass for `cooparm simulate` (kg). Default 0.1, one of the
    /// paper's 100 g blocks.
    pub mass: f64,
    /// Rotational inertia about the payload's centre, world axes (kg m^2),
    /// row by row. Default zero: the paper's point load ("spot load",
    /// section 4.2).
    #[serde(deserialize_with = "fixed_len::rows")]
    pub inertia: [[f64; 3]; 3],
}

impl Default for PayloadConfig {
    fn default() -> Self {
        Self {
            mass: 0.1,
            inertia: [[0.0; 3]; 3],
        }
    }
}

impl PayloadConfig {
    /// The payload of eq (40) with mass `mass` (the DLCC search varies it)
    /// and this section's inertia.
    pub fn payload(&self, mass: f64) -> Result<Payload> {
        let i = Matrix3::from_fn(|r, c| self.inertia[r][c]);
        Ok(Payload::new(mass, i)?)
    }
}

/// Which controllers to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ControllerChoice {
    /// OSMC only.
    Osmc,
    /// The SDRE baseline only.
    Sdre,
    /// Both (the paper's comparison, Fig. 10).
    #[default]
    Both,
}

/// Where the Riccati gain comes from (plain data for `osmc::GainSource`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum GainChoice {
    /// Solve the SDRE every step.
    #[default]
    Exact,
    /// Power series approximation, eqs (32)-(38), `psa_order` terms.
    Psa,
    /// The first step's gain, held.
    Frozen,
}

/// OSMC sliding-surface gain (plain data for `osmc::Horizon`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum HorizonChoice {
    /// Finite-horizon SDDRE gain, eqs (8)-(12).
    #[default]
    Finite,
    /// Steady-state gain, eq (6).
    Steady,
}

/// Switching function of eq (15) (plain data for `osmc::Switching`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum SwitchingChoice {
    /// `sat(s / phi)` with a fixed `phi`.
    Saturation,
    /// `sat(s / phi)` with `phi = K_corr / lambda` (a boundary layer of
    /// bandwidth `lambda`, Slotine's balance condition).
    #[default]
    BoundaryLayer,
    /// `sgn(s)` as printed.
    Sign,
}

/// `[controller]`. Defaults are `osmc::Settings::default()`'s: Table IV.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerConfig {
    /// "osmc", "sdre" or "both". Default "both".
    pub which: ControllerChoice,
    /// Diagonal of R, 6 values (Table IV: 0.01 I6).
    pub r: Vec<f64>,
    /// Diagonal of Q, 12 values (Table IV: 100 I12).
    pub q: Vec<f64>,
    /// Diagonal of the right arm's load-distribution weight Qbar_r, 3 values
    /// (Table IV: identity).
    pub qbar_right: Vec<f64>,
    /// Diagonal of Qbar_l, 3 values (Table IV: identity).
    pub qbar_left: Vec<f64>,
    /// "exact", "psa" or "frozen". Default "exact".
    pub gain: GainChoice,
    /// Terms of the power series when `gain = "psa"`, 1..=32. Default 8.
    pub psa_order: usize,
    /// OSMC: "finite" or "steady". Default "finite".
    pub horizon: HorizonChoice,
    /// OSMC finite horizon t_f (s). Default: none, the path's duration (the
    /// task's end, the paper's 6 s). After t_f (in `simulation.extra_time`,
    /// or when set shorter than the path) OSMC holds the steady-state gain
    /// of eq (6).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub final_time: Option<f64>,
    /// OSMC final weight F = final_weight I12 (eq 4). Default 100 (F = Q).
    pub final_weight: f64,
    /// OSMC: "saturation" or "sign". Default "saturation".
    pub switching: SwitchingChoice,
    /// Boundary-layer half-width phi of sat(s / phi) for `switching =
    /// "saturation"`. Default 0.05.
    pub phi: f64,
    /// Boundary-layer bandwidth lambda (rad/s) for `switching =
    /// "boundary_layer"`. Default 500: `lambda T = 0.5` at the 1 kHz control
    /// rate, a well-damped sampled loop (the sliding variable loses half its
    /// error per period) with room for the plant's 10 % mass error.
    pub lambda: f64,
    /// Reaching rates eta of eq (23), 6 values > 0. Default 0.1 each.
    pub eta: Vec<f64>,
    /// `[controller.bounds]`: the uncertainty OSMC's correction covers.
    pub bounds: BoundsConfig,
}

impl Default for ControllerConfig {
    fn default() -> Self {
        Self {
            which: ControllerChoice::Both,
            r: vec![0.01; 6],
            q: vec![100.0; 12],
            qbar_right: vec![1.0; 3],
            qbar_left: vec![1.0; 3],
            gain: GainChoice::Exact,
            psa_order: 8,
            horizon: HorizonChoice::Finite,
            final_time: None,
            final_weight: 100.0,
            switching: SwitchingChoice::BoundaryLayer,
            phi: 0.05,
            lambda: 500.0,
            eta: vec![0.1; 6],
            bounds: BoundsConfig::default(),
        }
    }
}

/// `[controller.bounds]`: the deviation bounds behind F and D of eqs
/// (18)-(21), as the controller assumes them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BoundsConfig {
    /// Relative bound on link masses and inertias, [0, 1). Default 0.1.
    pub inertia: f64,
    /// Relative bound on friction coefficients, [0, 1). Default 0.2.
    pub friction: f64,
    /// Relative bound on the payload mass, [0, 1). Default 0.1.
    pub payload: f64,
    /// Unmodelled torque per joint (N m), 6 values >= 0. Default 0.01 (about
    /// 1 % of stall torque).
    pub disturbance: Vec<f64>,
}

impl Default for BoundsConfig {
    fn default() -> Self {
        Self {
            inertia: 0.1,
            friction: 0.2,
            payload: 0.1,
            disturbance: vec![0.01; 6],
        }
    }
}

/// `[uncertainty]`: the simulated plant ("actual system", Fig. 5) relative
/// to the controllers' nominal model. Each value is a relative deviation
/// applied to every link (`mass_plant = (1 + mass) mass_nominal`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct UncertaintyConfig {
    /// Link masses. Default +0.1: the real arm carries screws, cables and
    /// servo horns that Table I's three-digit masses leave out; at the edge of
    /// the controller's 10 % bound, in the direction that costs torque.
    pub mass: f64,
    /// Link rotational inertias. Default +0.1, with the masses.
    pub inertia: f64,
    /// Friction coefficients of eq (41). Default +0.2: friction values are
    /// our assumption (`docs/scenario.md`), so the widest deviation the
    /// controller's bound covers.
    pub friction: f64,
    /// The payload as the plant sees it. Default 0: the blocks are weighed.
    pub payload: f64,
}

impl Default for UncertaintyConfig {
    fn default() -> Self {
        Self {
            mass: 0.1,
            inertia: 0.1,
            friction: 0.2,
            payload: 0.0,
        }
    }
}

/// The timing of the control loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ControlTiming {
    /// The controller at every plant step (the idealised continuous loop of
    /// an ODE simulation).
    Continuous,
    /// Zero-order hold at `control_rate`.
    Sampled,
    /// Both, one after the other (the DLCC table covers both).
    #[default]
    Both,
}

/// `[simulation]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimulationConfig {
    /// Plant step of the sampled loop (s), classical RK4 between the
    /// zero-order-hold samples. Default 2.5e-4: four steps per 1 kHz period;
    /// halving it changes the result by less than 1 % (tests/simulation.rs).
    pub plant_step: f64,
    /// Plant step of the continuous loop (s), the L-stable Rosenbrock method
    /// ROS2 with the controller at every stage; a whole fraction of the 1 ms
    /// gain period. Default 2.5e-4: ROS2 needs no step below the SDRE's 1e5
    /// rad/s poles, and halving it changes the result by less than 1 %.
    pub continuous_step: f64,
    /// "continuous", "sampled" or "both". Default "both".
    pub control: ControlTiming,
    /// Rate of the sampled controller (Hz), a whole number of plant steps per
    /// control period. Default 1000, what the real robot's loop can run.
    pub control_rate: f64,
    /// Time simulated after the path's end, holding its last point (s).
    /// Default 0.
    pub extra_time: f64,
}

impl Default for SimulationConfig {
    fn default() -> Self {
        Self {
            plant_step: 2.5e-4,
            continuous_step: 2.5e-4,
            control: ControlTiming::Both,
            control_rate: 1000.0,
            extra_time: 0.0,
        }
    }
}

/// When a trial counts as having exceeded the motors.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum TorqueCriterion {
    /// Torques are clipped to eq (52) as on the robot and only the tracking
    /// error decides; a failure while clipped reports the torque limit as
    /// binding.
    #[default]
    Clip,
    /// A trial fails as soon as a commanded (unclipped) torque leaves the
    /// envelope of eq (52).
    Envelope,
    /// A trial fails when the commands have been clipped for longer than
    /// `max_saturation_time` in total.
    SaturationTime,
}

/// `[dlcc]`: the search of Fig. 8.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DlccConfig {
    /// Payload increment of the coarse search (kg). Default 0.1, the paper's
    /// 100 g blocks.
    pub step: f64,
    /// Resolution of the bisection between the last passing and the first
    /// failing step (kg). Default 0.001.
    pub refinement: f64,
    /// Tolerance on the end-effector error E(t) of eq (59) (m). Default 0.01,
    /// the paper's 1 cm.
    pub error_tolerance: f64,
    /// "clip", "envelope" or "saturation_time". Default "clip".
    pub torque_criterion: TorqueCriterion,
    /// Total clipped time allowed with `torque_criterion = "saturation_time"`
    /// (s). Default 0.05.
    pub max_saturation_time: f64,
    /// First payload tried (kg). Default 0.
    pub start_payload: f64,
    /// Largest payload tried (kg); reaching it ends the search. Default 3.
    pub max_payload: f64,
}

impl Default for DlccConfig {
    fn default() -> Self {
        Self {
            step: 0.1,
            refinement: 0.001,
            error_tolerance: 0.01,
            torque_criterion: TorqueCriterion::Clip,
            max_saturation_time: 0.05,
            start_payload: 0.0,
            max_payload: 3.0,
        }
    }
}

/// Which trials of a DLCC search get their full time series recorded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum TrialRecording {
    /// None: only the per-trial summaries.
    None,
    /// The last passing and the first failing trial of each controller.
    #[default]
    Final,
    /// Every trial.
    All,
}

/// `[output]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputConfig {
    /// The MCAP file; empty for none. Default "cooparm.mcap".
    pub mcap: String,
    /// Rate of the recorded time series (Hz). Default 1000.
    pub record_rate: f64,
    /// DLCC trials recorded in full: "none", "final" or "all". Default "final".
    pub trials: TrialRecording,
}

impl Default for OutputConfig {
    fn default() -> Self {
        Self {
            mcap: "cooparm.mcap".into(),
            record_rate: 1000.0,
            trials: TrialRecording::Final,
        }
    }
}

/// Reads a UTF-8 text file of at most `limit` bytes; the error says why not.
/// Reads no more than `limit + 1` bytes, so a huge file or an endless stream
/// (a FIFO, `/dev/zero`) is refused without being read whole.
pub fn read_bounded(path: &std::path::Path, limit: u64) -> std::result::Result<String, String> {
    use std::io::Read;
    let file = std::fs::File::open(path).map_err(|e| e.to_string())?;
    let mut bytes = Vec::new();
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| e.to_string())?;
    if bytes.len() as u64 > limit {
        return Err(format!(
            "larger than {limit} bytes, the most this reads (is it the right file?)"
        ));
    }
    String::from_utf8(bytes).map_err(|e| format!("not UTF-8 text: {e}"))
}

fn positive(name: &str, x: f64) -> Result<()> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(invalid(name, "> 0", x))
    }
}

fn non_negative(name: &str, x: f64) -> Result<()> {
    if x.is_finite() && x >= 0.0 {
        Ok(())
    } else {
        Err(invalid(name, ">= 0", x))
    }
}

fn finite3(name: &str, v: &[f64; 3]) -> Result<()> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(invalid(name, "finite", format!("{v:?}")))
    }
}

fn fraction(name: &str, x: f64, lo: f64) -> Result<()> {
    if x.is_finite() && x >= lo && x < 1.0 {
        Ok(())
    } else {
        Err(invalid(name, format!("in [{lo}, 1)"), x))
    }
}

fn vector(
    name: &str,
    v: &[f64],
    len: usize,
    require: &str,
    ok: impl Fn(f64) -> bool,
) -> Result<()> {
    if v.len() != len {
        return Err(invalid(
            name,
            format!("a list of {len} numbers"),
            format!("{} numbers", v.len()),
        ));
    }
    match v.iter().find(|x| !(x.is_finite() && ok(**x))) {
        Some(x) => Err(invalid(
            name,
            format!("a list of numbers {require}"),
            format!("{v:?}, with {x}"),
        )),
        None => Ok(()),
    }
}

impl Config {
    /// Parses and validates a configuration from TOML text.
    pub fn from_toml_str(text: &str) -> Result<Config> {
        Self::parse(text, "")
    }

    /// Reads, parses and validates a configuration file; every error names
    /// the file.
    pub fn load(path: impl AsRef<std::path::Path>) -> Result<Config> {
        let p = path.as_ref().display().to_string();
        let text =
            read_bounded(path.as_ref(), crate::limits::MAX_CONFIG_BYTES).map_err(|reason| {
                DlccError::ConfigRead {
                    path: p.clone(),
                    reason,
                }
            })?;
        Self::parse(&text, &p)
    }

    fn parse(text: &str, path: &str) -> Result<Config> {
        let c: Config = toml::from_str(text).map_err(|e| DlccError::ConfigParse {
            path: path.to_string(),
            message: e.to_string().trim_end().to_string(),
        })?;
        c.validate().map_err(|e| DlccError::ConfigValue {
            path: path.to_string(),
            problem: Box::new(e),
        })?;
        Ok(c)
    }

    /// Checks every value; the error names the first bad key.
    pub fn validate(&self) -> Result<()> {
        let r = &self.robot;
        if r.end_effectors.len() != 2 {
            return Err(invalid(
                "robot.end_effectors",
                "2 link names (right, left)",
                format!("{:?}", r.end_effectors),
            ));
        }
        let p = &self.path;
        for (k, g) in p.grip_offsets.iter().enumerate() {
            finite3(&format!("path.grip_offsets[{k}]"), g)?;
        }
        finite3("path.z.start", &p.z.start)?;
        finite3("path.z.across", &p.z.across)?;
        finite3("path.z.down", &p.z.down)?;
        positive("path.z.width", p.z.width)?;
        positive("path.z.height", p.z.height)?;
        positive("path.z.duration", p.z.duration)?;
        finite3("path.line.start", &p.line.start)?;
        finite3("path.line.end", &p.line.end)?;
        positive("path.line.duration", p.line.duration)?;
        // The geometry of the chosen path (directions, counts) is checked by
        // building it.
        let pts: Vec<Vector3<f64>> = p
            .waypoints
            .points
            .iter()
            .map(|x| Vector3::from(*x))
            .collect();
        match p.kind {
            PathKind::Waypoints => {
                Path::waypoints(&pts, &p.waypoints.durations)?;
            }
            PathKind::Z => {
                Path::z_path(&ZPath {
                    start: Vector3::from(p.z.start),
                    across: Vector3::from(p.z.across),
                    down: Vector3::from(p.z.down),
                    width: p.z.width,
                    height: p.z.height,
                    duration: p.z.duration,
                    time_split: p.z.time_split,
                })?;
            }
            PathKind::Line => {}
        }
        non_negative("payload.mass", self.payload.mass)?;
        let i = Matrix3::from_fn(|r, c| self.payload.inertia[r][c]);
        if let Err(e) = Payload::new(0.0, i) {
            return Err(invalid(
                "payload.inertia",
                format!(
                    "a rigid body's inertia: finite, symmetric, positive semi-definite, \
                     each principal moment at most the sum of the other two ({e})"
                ),
                format!("{:?}", self.payload.inertia),
            ));
        }
        let c = &self.controller;
        vector("controller.r", &c.r, 6, "> 0", |x| x > 0.0)?;
        vector("controller.q", &c.q, 12, ">= 0", |x| x >= 0.0)?;
        vector("controller.qbar_right", &c.qbar_right, 3, "> 0", |x| {
            x > 0.0
        })?;
        vector("controller.qbar_left", &c.qbar_left, 3, "> 0", |x| x > 0.0)?;
        if !(1..=32).contains(&c.psa_order) {
            return Err(invalid("controller.psa_order", "in 1..=32", c.psa_order));
        }
        if let Some(tf) = c.final_time {
            positive("controller.final_time", tf)?;
        }
        non_negative("controller.final_weight", c.final_weight)?;
        positive("controller.phi", c.phi)?;
        positive("controller.lambda", c.lambda)?;
        vector("controller.eta", &c.eta, 6, "> 0", |x| x > 0.0)?;
        fraction("controller.bounds.inertia", c.bounds.inertia, 0.0)?;
        fraction("controller.bounds.friction", c.bounds.friction, 0.0)?;
        fraction("controller.bounds.payload", c.bounds.payload, 0.0)?;
        vector(
            "controller.bounds.disturbance",
            &c.bounds.disturbance,
            6,
            ">= 0",
            |x| x >= 0.0,
        )?;
        let u = &self.uncertainty;
        fraction("uncertainty.mass", u.mass, -0.9)?;
        fraction("uncertainty.inertia", u.inertia, -0.9)?;
        fraction("uncertainty.friction", u.friction, -1.0)?;
        fraction("uncertainty.payload", u.payload, -0.9)?;
        let s = &self.simulation;
        positive("simulation.plant_step", s.plant_step)?;
        positive("simulation.continuous_step", s.continuous_step)?;
        let per_ms = 1e-3 / s.continuous_step;
        if (per_ms - per_ms.round()).abs() > 1e-6 || per_ms.round() < 1.0 {
            return Err(invalid(
                "simulation.continuous_step",
                "a whole fraction of the 1 ms gain period",
                s.continuous_step,
            ));
        }
        if s.plant_step > 0.01 {
            return Err(invalid("simulation.plant_step", "<= 0.01 s", s.plant_step));
        }
        positive("simulation.control_rate", s.control_rate)?;
        let per = 1.0 / (s.control_rate * s.plant_step);
        if s.control != ControlTiming::Continuous
            && (per.round() < 1.0 || (per - per.round()).abs() > 1e-6 * per)
        {
            return Err(invalid(
                "simulation.control_rate",
                format!(
                    "a whole fraction of 1 / simulation.plant_step = {} Hz",
                    1.0 / s.plant_step
                ),
                s.control_rate,
            ));
        }
        non_negative("simulation.extra_time", s.extra_time)?;
        let d = &self.dlcc;
        positive("dlcc.step", d.step)?;
        positive("dlcc.refinement", d.refinement)?;
        if d.refinement > d.step {
            return Err(invalid(
                "dlcc.refinement",
                format!("<= dlcc.step = {}", d.step),
                d.refinement,
            ));
        }
        positive("dlcc.error_tolerance", d.error_tolerance)?;
        non_negative("dlcc.max_saturation_time", d.max_saturation_time)?;
        non_negative("dlcc.start_payload", d.start_payload)?;
        positive("dlcc.max_payload", d.max_payload)?;
        if d.max_payload <= d.start_payload {
            return Err(invalid(
                "dlcc.max_payload",
                format!("> dlcc.start_payload = {}", d.start_payload),
                d.max_payload,
            ));
        }
        positive("output.record_rate", self.output.record_rate)?;
        self.check_work()
    }

    /// The path's duration as configured (s), before the path is built, and
    /// the key that sets it.
    fn path_duration(&self) -> (f64, &'static str) {
        let p = &self.path;
        match p.kind {
            PathKind::Z => (p.z.duration, "path.z.duration"),
            PathKind::Line => (p.line.duration, "path.line.duration"),
            PathKind::Waypoints => (
                p.waypoints.durations.iter().sum(),
                "path.waypoints.durations",
            ),
        }
    }

    /// The work a run and a search would take, against [`crate::limits`].
    fn check_work(&self) -> Result<()> {
        use crate::limits::{MAX_PLANT_STEPS, MAX_RECORDED_SAMPLES, MAX_TRIALS};
        let (path, path_key) = self.path_duration();
        let s = &self.simulation;
        let run = path + s.extra_time;
        for (key, step) in [
            ("simulation.plant_step", s.plant_step),
            ("simulation.continuous_step", s.continuous_step),
        ] {
            let steps = run / step;
            if crate::limits::exceeds(steps, MAX_PLANT_STEPS) {
                return Err(invalid(
                    format!("{path_key} + simulation.extra_time"),
                    format!(
                        "at most {MAX_PLANT_STEPS:e} plant steps of {key} = {step} s per run \
                         ({steps:.3e} here): shorten the run or take a larger step"
                    ),
                    format!("{path} s + {} s", s.extra_time),
                ));
            }
        }
        let samples = run * self.output.record_rate;
        if crate::limits::exceeds(samples, MAX_RECORDED_SAMPLES) {
            return Err(invalid(
                "output.record_rate",
                format!(
                    "at most {MAX_RECORDED_SAMPLES:e} recorded samples per run: {run} s at \
                     this rate make {samples:.3e}; lower the rate"
                ),
                self.output.record_rate,
            ));
        }
        let d = &self.dlcc;
        let coarse = ((d.max_payload - d.start_payload) / d.step).ceil() + 1.0;
        let bisection = (d.step / d.refinement).log2().ceil().max(0.0);
        if crate::limits::exceeds(coarse + bisection, MAX_TRIALS) {
            return Err(invalid(
                "dlcc.step",
                format!(
                    "at most {MAX_TRIALS} trials per search: {coarse} coarse steps from \
                     dlcc.start_payload to dlcc.max_payload plus {bisection} bisections down \
                     to dlcc.refinement = {}; take a larger step or refinement",
                    d.refinement
                ),
                d.step,
            ));
        }
        Ok(())
    }

    /// The whole configuration as a commented TOML file, which
    /// [`Config::from_toml_str`] reads back to `self`.
    pub fn to_toml_string(&self) -> String {
        let mut o = String::new();
        let w = &mut o;
        line(
            w,
            "# cooparm configuration. Every key is optional; the values below are the defaults",
        );
        line(
            w,
            "# (the paper's scenario on the embedded Scout). Assumptions: docs/scenario.md.",
        );
        line(w, "");
        line(w, "[robot]");
        match &self.robot.urdf {
            Some(u) => kv(w, "urdf", &s(u), "URDF file instead of the embedded Scout"),
            None => line(
                w,
                "# urdf = \"my_robot.urdf\"   # URDF file instead of the embedded Scout",
            ),
        }
        kv(
            w,
            "end_effectors",
            &strings(&self.robot.end_effectors),
            "end-effector links: right arm, left arm (eq 53)",
        );
        let p = &self.path;
        line(w, "");
        line(w, "[path]");
        kv(
            w,
            "kind",
            &e(&p.kind),
            "\"z\" (section 4.2), \"line\" or \"waypoints\"",
        );
        kv(
            w,
            "elbow",
            &e(&p.elbow),
            "IK branch: \"down\" (inside the joint limits at the start) or \"up\"",
        );
        kv(
            w,
            "grip_offsets",
            &format!("[{}, {}]", arr(&p.grip_offsets[0]), arr(&p.grip_offsets[1])),
            "end effectors relative to the payload centre (world, m): right, left",
        );
        line(w, "");
        line(w, "[path.z]");
        kv(
            w,
            "start",
            &arr(&p.z.start),
            "start point (m), in start_frame; the paper's initial point",
        );
        kv(w, "start_frame", &e(&p.z.start_frame), "\"right_arm\" (right end effector, right arm base frame), \"right_world\" or \"object\"");
        kv(
            w,
            "across",
            &arr(&p.z.across),
            "direction of the top and bottom strokes (world)",
        );
        kv(
            w,
            "down",
            &arr(&p.z.down),
            "direction from the top to the bottom stroke (world)",
        );
        kv(
            w,
            "width",
            &f(p.z.width),
            "length of the top and bottom strokes (m)",
        );
        kv(
            w,
            "height",
            &f(p.z.height),
            "drop from the top to the bottom stroke (m)",
        );
        kv(
            w,
            "duration",
            &f(p.z.duration),
            "total time (s), the paper's 6 s",
        );
        kv(
            w,
            "time_split",
            &e(&p.z.time_split),
            "\"equal_speed\" (time in proportion to length) or \"equal_time\"",
        );
        line(w, "");
        line(w, "[path.line]   # payload centre, world frame");
        kv(w, "start", &arr(&p.line.start), "m");
        kv(w, "end", &arr(&p.line.end), "m");
        kv(w, "duration", &f(p.line.duration), "s");
        line(w, "");
        line(
            w,
            "[path.waypoints]   # payload centre, world frame; rest at every point",
        );
        kv(
            w,
            "points",
            &format!(
                "[{}]",
                p.waypoints
                    .points
                    .iter()
                    .map(arr)
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            "m, at least 2",
        );
        kv(
            w,
            "durations",
            &list(&p.waypoints.durations),
            "s, one per stroke",
        );
        line(w, "");
        line(w, "[payload]");
        kv(
            w,
            "mass",
            &f(self.payload.mass),
            "kg, for `cooparm simulate` (one 100 g block)",
        );
        kv(
            w,
            "inertia",
            &format!(
                "[{}, {}, {}]",
                arr(&self.payload.inertia[0]),
                arr(&self.payload.inertia[1]),
                arr(&self.payload.inertia[2])
            ),
            "kg m^2 about the centre, world axes; zero = point load (section 4.2)",
        );
        let c = &self.controller;
        line(w, "");
        line(w, "[controller]");
        kv(w, "which", &e(&c.which), "\"osmc\", \"sdre\" or \"both\"");
        kv(w, "r", &list(&c.r), "diagonal of R (Table IV: 0.01 I6)");
        kv(w, "q", &list(&c.q), "diagonal of Q (Table IV: 100 I12)");
        kv(
            w,
            "qbar_right",
            &list(&c.qbar_right),
            "diagonal of the load-distribution weight Qbar_r (Table IV: I)",
        );
        kv(
            w,
            "qbar_left",
            &list(&c.qbar_left),
            "diagonal of Qbar_l (Table IV: I)",
        );
        kv(
            w,
            "gain",
            &e(&c.gain),
            "Riccati gain: \"exact\", \"psa\" (eqs 32-38) or \"frozen\"",
        );
        kv(
            w,
            "psa_order",
            &c.psa_order.to_string(),
            "terms of the power series, 1..=32",
        );
        kv(
            w,
            "horizon",
            &e(&c.horizon),
            "OSMC surface gain: \"finite\" (eqs 8-12) or \"steady\" (eq 6)",
        );
        match c.final_time {
            Some(tf) => kv(
                w,
                "final_time",
                &f(tf),
                "OSMC finite horizon t_f (s); steady-state gain after it",
            ),
            None => line(
                w,
                "# final_time = 6.0   # OSMC finite horizon t_f (s); default: the path's duration",
            ),
        }
        kv(
            w,
            "final_weight",
            &f(c.final_weight),
            "OSMC final weight F = final_weight I12 (eq 4)",
        );
        kv(
            w,
            "switching",
            &e(&c.switching),
            "OSMC switching (eq 15): \"boundary_layer\" (phi = K_corr / lambda), \"saturation\" (fixed phi) or \"sign\"",
        );
        kv(
            w,
            "phi",
            &f(c.phi),
            "boundary layer of sat(s / phi) for \"saturation\"",
        );
        kv(
            w,
            "lambda",
            &f(c.lambda),
            "boundary-layer bandwidth (rad/s) for \"boundary_layer\"",
        );
        kv(w, "eta", &list(&c.eta), "reaching rates of eq (23), > 0");
        line(w, "");
        line(
            w,
            "[controller.bounds]   # the uncertainty OSMC's correction covers (eqs 18-21)",
        );
        kv(
            w,
            "inertia",
            &f(c.bounds.inertia),
            "relative, link masses and inertias",
        );
        kv(
            w,
            "friction",
            &f(c.bounds.friction),
            "relative, friction of eq (41)",
        );
        kv(w, "payload", &f(c.bounds.payload), "relative, payload mass");
        kv(
            w,
            "disturbance",
            &list(&c.bounds.disturbance),
            "unmodelled torque per joint (N m)",
        );
        let u = &self.uncertainty;
        line(w, "");
        line(w, "[uncertainty]   # the simulated plant relative to the nominal model: plant = (1 + x) nominal");
        kv(w, "mass", &f(u.mass), "link masses");
        kv(w, "inertia", &f(u.inertia), "link inertias");
        kv(w, "friction", &f(u.friction), "friction coefficients");
        kv(
            w,
            "payload",
            &f(u.payload),
            "payload mass as the plant sees it",
        );
        let sm = &self.simulation;
        line(w, "");
        line(w, "[simulation]");
        kv(
            w,
            "plant_step",
            &f(sm.plant_step),
            "plant step of the sampled loop (s), RK4",
        );
        kv(
            w,
            "continuous_step",
            &f(sm.continuous_step),
            "plant step of the continuous loop (s), ROS2; a whole fraction of 1 ms",
        );
        kv(w, "control", &e(&sm.control), "\"continuous\" (controller every plant step), \"sampled\" (zero-order hold) or \"both\"");
        kv(
            w,
            "control_rate",
            &f(sm.control_rate),
            "Hz, sampled controller",
        );
        kv(
            w,
            "extra_time",
            &f(sm.extra_time),
            "s simulated after the path's end",
        );
        let d = &self.dlcc;
        line(w, "");
        line(w, "[dlcc]   # the search of Fig. 8");
        kv(
            w,
            "step",
            &f(d.step),
            "kg, coarse payload increment (the paper's 100 g blocks)",
        );
        kv(
            w,
            "refinement",
            &f(d.refinement),
            "kg, bisection resolution",
        );
        kv(
            w,
            "error_tolerance",
            &f(d.error_tolerance),
            "m, on E(t) of eq (59)",
        );
        kv(
            w,
            "torque_criterion",
            &e(&d.torque_criterion),
            "\"clip\", \"envelope\" or \"saturation_time\" (eq 52)",
        );
        kv(
            w,
            "max_saturation_time",
            &f(d.max_saturation_time),
            "s, for \"saturation_time\"",
        );
        kv(w, "start_payload", &f(d.start_payload), "kg");
        kv(
            w,
            "max_payload",
            &f(d.max_payload),
            "kg, the search stops here",
        );
        let out = &self.output;
        line(w, "");
        line(w, "[output]");
        kv(w, "mcap", &s(&out.mcap), "MCAP file, empty for none");
        kv(
            w,
            "record_rate",
            &f(out.record_rate),
            "Hz of the recorded time series",
        );
        kv(
            w,
            "trials",
            &e(&out.trials),
            "DLCC trials recorded in full: \"none\", \"final\" or \"all\"",
        );
        o
    }
}

fn line(w: &mut String, text: &str) {
    w.push_str(text);
    w.push('\n');
}

fn kv(w: &mut String, key: &str, value: &str, comment: &str) {
    w.push_str(&format!("{key} = {value}   # {comment}\n"));
}

/// A float as TOML: `{:?}` always has a '.' or an exponent.
fn f(x: f64) -> String {
    format!("{x:?}")
}

fn arr(v: &[f64; 3]) -> String {
    list(v)
}

fn list(v: &[f64]) -> String {
    format!(
        "[{}]",
        v.iter().map(|x| f(*x)).collect::<Vec<_>>().join(", ")
    )
}

/// A string as TOML (a JSON string is a valid TOML basic string).
fn s(text: &str) -> String {
    serde_json::to_string(text).unwrap_or_else(|_| "\"\"".into())
}

fn strings(v: &[String]) -> String {
    format!(
        "[{}]",
        v.iter().map(|x| s(x)).collect::<Vec<_>>().join(", ")
    )
}

/// A unit enum variant as its TOML string.
fn e<T: Serialize>(v: &T) -> String {
    serde_json::to_string(v).unwrap_or_else(|_| "\"\"".into())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_file_parses_back_to_the_default() {
        let text = Config::default().to_toml_string();
        let back = Config::from_toml_str(&text).expect("default file parses");
        assert_eq!(back, Config::default());
        // And independently of our writer: serde's own TOML of the default.
        let serde_text = toml::to_string(&Config::default()).expect("serialise");
        assert_eq!(
            Config::from_toml_str(&serde_text).expect("serde TOML"),
            Config::default()
        );
        // Every key of serde's output appears in the commented file.
        for l in serde_text.lines() {
            if let Some((k, _)) = l.split_once(" = ") {
                assert!(
                    text.contains(&format!("\n{k} = ")),
                    "key {k} missing from the template"
                );
            }
        }
    }

    #[test]
    fn a_changed_config_round_trips() {
        let mut c = Config::default();
        c.robot.urdf = Some("robots/a \"quoted\" name.urdf".into());
        c.path.kind = PathKind::Waypoints;
        c.path.z.time_split = TimeSplit::EqualTime;
        c.controller.which = ControllerChoice::Osmc;
        c.controller.r = vec![0.02, 0.01, 0.01, 0.02, 0.01, 0.01];
        c.simulation.plant_step = 5e-5;
        c.dlcc.torque_criterion = TorqueCriterion::Envelope;
        c.dlcc.error_tolerance = 1.5e-3;
        c.output.mcap = String::new();
        let back = Config::from_toml_str(&c.to_toml_string()).expect("parses");
        assert_eq!(back, c);
    }

    #[test]
    fn empty_file_is_the_default_and_partial_files_override() {
        assert_eq!(Config::from_toml_str("").expect("empty"), Config::default());
        let c = Config::from_toml_str("[dlcc]\nstep = 0.05\n[path.z]\nwidth = 0.08\n")
            .expect("partial");
        assert_eq!(c.dlcc.step, 0.05);
        assert_eq!(c.path.z.width, 0.08);
        assert_eq!(c.dlcc.refinement, 0.001);
    }

    #[test]
    fn unknown_keys_are_errors_naming_the_key() {
        for (text, key) in [
            ("[dlcc]\nerror_tolerence = 0.01\n", "error_tolerence"),
            ("[path.z]\nwidht = 0.1\n", "widht"),
            ("[simulaton]\nplant_step = 1e-4\n", "simulaton"),
            ("[controller.bounds]\nmass = 0.1\n", "mass"),
        ] {
            let msg = Config::from_toml_str(text).expect_err(key).to_string();
            assert!(msg.contains(key), "{msg}");
            assert!(msg.contains("unknown field"), "{msg}");
        }
        let msg = Config::from_toml_str("[path]\nkind = \"s\"\n")
            .expect_err("bad enum")
            .to_string();
        assert!(
            msg.contains("kind") || msg.contains("unknown variant"),
            "{msg}"
        );
    }

    #[test]
    fn out_of_range_values_name_the_key() {
        for (text, expected) in [
            (
                "[dlcc]\nerror_tolerance = -1.0\n",
                "dlcc.error_tolerance must be > 0 (got -1)",
            ),
            ("[dlcc]\nstep = 0.0\n", "dlcc.step must be > 0 (got 0)"),
            (
                "[dlcc]\nrefinement = 0.5\n",
                "dlcc.refinement must be <= dlcc.step = 0.1 (got 0.5)",
            ),
            (
                "[simulation]\nplant_step = -1e-4\n",
                "simulation.plant_step must be > 0 (got -0.0001)",
            ),
            (
                "[simulation]\ncontrol_rate = 3000.0\n",
                "simulation.control_rate must be a whole fraction",
            ),
            (
                "[controller]\nr = [0.01, 0.01]\n",
                "controller.r must be a list of 6 numbers (got 2 numbers)",
            ),
            (
                "[controller]\neta = [0.1, 0.1, 0.1, 0.1, 0.1, 0.0]\n",
                "controller.eta must be a list of numbers > 0",
            ),
            (
                "[controller.bounds]\ninertia = 1.5\n",
                "controller.bounds.inertia must be in [0, 1) (got 1.5)",
            ),
            (
                "[payload]\nmass = -0.2\n",
                "payload.mass must be >= 0 (got -0.2)",
            ),
            (
                "[path.z]\nduration = 0.0\n",
                "path.z.duration must be > 0 (got 0)",
            ),
            (
                "[path.z]\ndown = [1.0, 0.0, 0.0]\n",
                "path.z.down must be not parallel to path.z.across",
            ),
            (
                "[path]\nkind = \"waypoints\"\n[path.waypoints]\ndurations = [1.0]\n",
                "path.waypoints.durations must be one duration per stroke",
            ),
            (
                "[robot]\nend_effectors = [\"r_ee\"]\n",
                "robot.end_effectors must be 2 link names",
            ),
            (
                "[payload]\ninertia = [[1.0, 2.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]\n",
                "payload.inertia must be",
            ),
        ] {
            let msg = Config::from_toml_str(text).expect_err(expected).to_string();
            assert!(msg.contains(expected), "expected '{expected}' in '{msg}'");
        }
    }

    #[test]
    fn load_names_the_file() {
        let dir = std::env::temp_dir().join(format!("dlcc-config-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let missing = dir.join("missing.toml");
        let msg = Config::load(&missing).expect_err("missing").to_string();
        assert!(msg.contains("missing.toml"), "{msg}");
        let bad = dir.join("bad.toml");
        std::fs::write(&bad, "[dlcc]\nerror_tolerance = -1.0\n").expect("write");
        let msg = Config::load(&bad).expect_err("bad").to_string();
        assert!(
            msg.contains("bad.toml") && msg.contains("dlcc.error_tolerance"),
            "{msg}"
        );
        let typo = dir.join("typo.toml");
        std::fs::write(&typo, "[output]\nmcapp = \"x.mcap\"\n").expect("write");
        let msg = Config::load(&typo).expect_err("typo").to_string();
        assert!(msg.contains("typo.toml") && msg.contains("mcapp"), "{msg}");
        let good = dir.join("good.toml");
        std::fs::write(&good, Config::default().to_toml_string()).expect("write");
        assert_eq!(Config::load(&good).expect("good"), Config::default());
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn default_path_builds_the_papers_z() {
        let c = Config::default();
        let (robot, urdf) = c.robot.load().expect("robot");
        assert!(urdf.contains("<robot name=\"scout\""));
        let (path, grips) = c.path.build(&robot).expect("path");
        // Right end effector at the paper's point in its arm frame (y = -0.1 m).
        let right = path.sample(0.0).p + grips[0];
        assert!(
            (right - Vector3::new(0.05, -0.15, 0.3)).norm() < 1e-12,
            "{right}"
        );
        assert!((path.duration() - 6.0).abs() < 1e-12);
        let r = crate::path::JointReference::from_path(&robot, &path, grips, c.path.elbow.into())
            .expect("reachable");
        assert!(r.survey().min_limit_margin > 0.2);
        assert!(c.payload.payload(0.3).is_ok());
    }
}
