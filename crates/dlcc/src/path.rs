//! Task-space paths of the payload centre and the joint references that
//! follow them (paper section 4.2).
//!
//! A [`Path`] is a chain of straight strokes between rest points, each with
//! the quintic (minimum-jerk) time law `s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5`,
//! so position, velocity and acceleration are continuous over the whole path
//! and velocity and acceleration are zero at every corner. Three kinds:
//!
//! - [`Path::z_path`]: the Latin Z of section 4.2 (top stroke, diagonal,
//!   bottom stroke; the arm stops at the two corners),
//! - [`Path::line`]: one straight stroke,
//! - [`Path::waypoints`]: the user's rest points and stroke durations.
//!
//! The payload is held rigidly by both end effectors at constant offsets
//! ("grips") from its centre, so each end effector follows the path shifted
//! by its grip offset. [`JointReference`] turns the path into the controllers'
//! [`osmc::Reference`] at any time: `q` by the closed-form inverse kinematics of
//! each arm, `q_dot = J^-1 p_dot` and `q_ddot = J^-1 (p_ddot - J_dot q_dot)` with
//! each arm's 3x3 position Jacobian `J`. Its constructor surveys the whole
//! path first (reachability, joint limits, singularities, IK branch changes),
//! so a path that cannot be followed is an error before any simulation runs.
//! For a robot of any other shape (arms of any number of joints, a shared
//! torso) [`crate::DynJointReference`] follows the same [`Path`] by
//! resolved-rate motion from a numerical inverse-kinematics start.

use nalgebra::{Matrix3, SMatrix, Vector3, Vector6};
use osmc::{DynReference, Joints, Reference, ARMS, DOF};
use scout_dyn::{Data, Elbow, ModelError, Robot};

use crate::error::{invalid, DlccError, Result};

/// Position, velocity and acceleration of a point (world, SI units).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TaskPoint {
    /// Position (m).
    pub p: Vector3<f64>,
    /// Velocity (m/s).
    pub v: Vector3<f64>,
    /// Acceleration (m/s^2).
    pub a: Vector3<f64>,
}

/// One straight stroke from rest to rest.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stroke {
    /// Start point (m).
    pub start: Vector3<f64>,
    /// End point (m).
    pub end: Vector3<f64>,
    /// Start time on the path (s).
    pub t0: f64,
    /// Duration (s), > 0.
    pub duration: f64,
}

impl Stroke {
    /// The quintic rest-to-rest time law on this stroke at path time `t`
    /// (clamped to the stroke).
    fn sample(&self, t: f64) -> TaskPoint {
        let tau = ((t - self.t0) / self.duration).clamp(0.0, 1.0);
        let (s, ds, dds) = quintic(tau);
        let d = self.end - self.start;
        TaskPoint {
            p: self.start + d * s,
            v: d * (ds / self.duration),
            a: d * (dds / (self.duration * self.duration)),
        }
    }

    /// Length of the stroke (m).
    pub fn length(&self) -> f64 {
        (self.end - self.start).norm()
    }
}

/// The minimum-jerk time law and its first two derivatives with respect to
/// `tau in [0, 1]`: zero velocity and acceleration at both ends.
fn quintic(tau: f64) -> (f64, f64, f64) {
    let t2 = tau * tau;
    let t3 = t2 * tau;
    (
        t3 * (10.0 - 15.0 * tau + 6.0 * t2),
        30.0 * t2 * (1.0 - 2.0 * tau + t2),
        60.0 * tau * (1.0 - 3.0 * tau + 2.0 * t2),
    )
}

crate::named_enum! {
    /// How the Z path's total time is split between its three strokes.
    #[derive(Default)]
    pub enum TimeSplit: "time split" {
        /// Each stroke's time in proportion to its length: the same peak speed
        /// (`1.875 L / T`) on every stroke.
        #[default]
        EqualSpeed = "equal_speed",
        /// A third of the time for each stroke.
        EqualTime = "equal_time",
    }
}

/// The Latin Z of section 4.2, for the payload centre (world frame).
///
/// Corners, with `u = across / |across|` and `w = down / |down|`:
/// `P0 = start`, `P1 = P0 + width u` (top stroke), `P2 = P0 + height w`
/// (diagonal back), `P3 = P2 + width u` (bottom stroke). The payload is at
/// rest at `P0`, `P1`, `P2` and `P3`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZPath {
    /// Payload centre at `t = 0` (world, m).
    pub start: Vector3<f64>,
    /// Direction of the top and bottom strokes.
    pub across: Vector3<f64>,
    /// Direction from the top stroke to the bottom stroke.
    pub down: Vector3<f64>,
    /// Length of the top and bottom strokes (m).
    pub width: f64,
    /// Distance between the top and bottom strokes (m).
    pub height: f64,
    /// Total time (s); the paper's run time is 6 s.
    pub duration: f64,
    /// How the time is split between the strokes.
    pub time_split: TimeSplit,
}

/// A chain of rest-to-rest strokes for the payload centre.
#[derive(Debug, Clone, PartialEq)]
pub struct Path {
    strokes: Vec<Stroke>,
}

fn check_point(name: &str, p: &Vector3<f64>) -> Result<()> {
    if p.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(invalid(
            name,
            "finite",
            format!("[{}, {}, {}]", p.x, p.y, p.z),
        ))
    }
}

fn check_positive(name: &str, x: f64) -> Result<()> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(invalid(name, "> 0 and finite", x))
    }
}

impl Path {
    /// The Z path of section 4.2 (see [`ZPath`]).
    ///
    /// Errors: a non-finite point, a non-positive width, height or duration,
    /// a zero or non-finite direction, or `across` parallel to `down`.
    pub fn z_path(z: &ZPath) -> Result<Path> {
        check_point("path.z.start", &z.start)?;
        check_positive("path.z.width", z.width)?;
        check_positive("path.z.height", z.height)?;
        check_positive("path.z.duration", z.duration)?;
        let u = unit("path.z.across", &z.across)?;
        let w = unit("path.z.down", &z.down)?;
        if u.cross(&w).norm() < 1e-6 {
            return Err(invalid(
                "path.z.down",
                "not parallel to path.z.across",
                format!("[{}, {}, {}]", z.down.x, z.down.y, z.down.z),
            ));
        }
        let p0 = z.start;
        let p1 = p0 + u * z.width;
        let p2 = p0 + w * z.height;
        let p3 = p2 + u * z.width;
        let corners = [p0, p1, p2, p3];
        let lengths = [z.width, (p2 - p1).norm(), z.width];
        let total: f64 = lengths.iter().sum();
        let durations: Vec<f64> = match z.time_split {
            TimeSplit::EqualSpeed => lengths.iter().map(|l| z.duration * l / total).collect(),
            TimeSplit::EqualTime => vec![z.duration / 3.0; 3],
        };
        Self::waypoints(&corners, &durations)
    }

    /// One straight stroke from `start` to `end` in `duration` seconds.
    pub fn line(start: Vector3<f64>, end: Vector3<f64>, duration: f64) -> Result<Path> {
        check_point("path.line.start", &start)?;
        check_point("path.line.end", &end)?;
        check_positive("path.line.duration", duration)?;
        Self::waypoints(&[start, end], &[duration])
    }

    /// Rest-to-rest strokes through `points` (at least two), stroke `k` from
    /// `points[k]` to `points[k + 1]` taking `durations[k]` seconds. Two equal
    /// consecutive points make a pause.
    pub fn waypoints(points: &[Vector3<f64>], durations: &[f64]) -> Result<Path> {
        if points.len() < 2 {
            return Err(invalid(
                "path.waypoints.points",
                "at least 2 points",
                points.len(),
            ));
        }
        if durations.len() + 1 != points.len() {
            return Err(invalid(
                "path.waypoints.durations",
                format!(
                    "one duration per stroke ({} for {} points)",
                    points.len() - 1,
                    points.len()
                ),
                format!("{} durations", durations.len()),
            ));
        }
        for (k, p) in points.iter().enumerate() {
            check_point(&format!("path.waypoints.points[{k}]"), p)?;
        }
        let mut strokes = Vec::with_capacity(durations.len());
        let mut t0 = 0.0;
        for (k, &d) in durations.iter().enumerate() {
            check_positive(&format!("path.waypoints.durations[{k}]"), d)?;
            strokes.push(Stroke {
                start: points[k],
                end: points[k + 1],
                t0,
                duration: d,
            });
            t0 += d;
        }
        Ok(Path { strokes })
    }

    /// The same path moved by `offset` (m): every point shifted, the times
    /// kept.
    pub fn translated(&self, offset: &Vector3<f64>) -> Path {
        Path {
            strokes: self
                .strokes
                .iter()
                .map(|s| Stroke {
                    start: s.start + offset,
                    end: s.end + offset,
                    ..*s
                })
                .collect(),
        }
    }

    /// Total duration (s).
    pub fn duration(&self) -> f64 {
        self.strokes.last().map_or(0.0, |s| s.t0 + s.duration)
    }

    /// The strokes, in order.
    pub fn strokes(&self) -> &[Stroke] {
        &self.strokes
    }

    /// The rest points and the times the payload is at them: the start, every
    /// corner, the end.
    pub fn rest_points(&self) -> Vec<(f64, Vector3<f64>)> {
        let mut out: Vec<(f64, Vector3<f64>)> =
            self.strokes.iter().map(|s| (s.t0, s.start)).collect();
        if let Some(s) = self.strokes.last() {
            out.push((s.t0 + s.duration, s.end));
        }
        out
    }

    /// Position, velocity and acceleration of the payload centre at time `t`
    /// (s). Before the start and after the end the payload rests at the first
    /// or last point; a NaN time gives the start.
    pub fn sample(&self, t: f64) -> TaskPoint {
        let Some(first) = self.strokes.first() else {
            return TaskPoint::default();
        };
        if t.is_nan() || t <= 0.0 {
            return first.sample(0.0);
        }
        // The last stroke whose start is <= t.
        let k = self
            .strokes
            .partition_point(|s| s.t0 <= t)
            .saturating_sub(1);
        self.strokes[k].sample(t)
    }
}

fn unit(name: &str, v: &Vector3<f64>) -> Result<Vector3<f64>> {
    check_point(name, v)?;
    let n = v.norm();
    if n < 1e-12 {
        return Err(invalid(name, "a non-zero direction", "[0, 0, 0]"));
    }
    Ok(v / n)
}

/// Limits of the path survey done by [`JointReference::new`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceSettings {
    /// Smallest admissible singular value of an arm's 3x3 position Jacobian
    /// (m/rad). Default 0.01 m/rad: about a tenth of the Scout's 0.1 m upper
    /// arm, where `q_dot = J^-1 p_dot` is 100 times the end-effector speed; the
    /// default Z path stays above 0.043 m/rad.
    pub min_singular_value: f64,
    /// Time between survey samples (s). Default 2 ms: 3000 samples on the
    /// 6 s Z path, fine enough to catch a branch change.
    pub survey_step: f64,
    /// Largest joint change between two survey samples (rad) before it is a
    /// branch jump. Default 0.1 rad: at the joints' 3 rad/s no-load speed a
    /// joint moves 0.006 rad in 2 ms.
    pub max_joint_step: f64,
}

impl Default for ReferenceSettings {
    fn default() -> Self {
        Self {
            min_singular_value: 0.01,
            survey_step: 2e-3,
            max_joint_step: 0.1,
        }
    }
}

/// What the survey of a path found: the joint ranges used and how close the
/// path comes to the joint limits and to singularities.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathSurvey {
    /// Smallest value of each joint on the path (rad).
    pub q_min: Joints,
    /// Largest value of each joint on the path (rad).
    pub q_max: Joints,
    /// Largest `|q_dot|` of each joint (rad/s).
    pub qd_max: Joints,
    /// Largest `|q_ddot|` of each joint (rad/s^2).
    pub qdd_max: Joints,
    /// Smallest distance of any joint to its nearest limit (rad).
    pub min_limit_margin: f64,
    /// The joint (index into `q`) where that happens.
    pub min_limit_margin_joint: usize,
    /// Smallest singular value of either arm's position Jacobian (m/rad).
    pub min_singular_value: f64,
    /// The arm where that happens.
    pub min_singular_value_arm: usize,
    /// Number of samples.
    pub samples: usize,
}

/// Joint references `x_des = [q; q_dot]`, `x_des_dot` for both arms carrying a
/// payload along a [`Path`].
///
/// End effector `i` follows `path(t) + grips[i]` (world). Immutable after
/// construction, so one reference can serve many trials on many threads.
#[derive(Debug, Clone)]
pub struct JointReference {
    robot: Robot,
    path: Path,
    grips: [Vector3<f64>; ARMS],
    elbow: Elbow,
    settings: ReferenceSettings,
    survey: PathSurvey,
}

impl JointReference {
    /// A reference with the default [`ReferenceSettings`].
    pub fn from_path(
        robot: &Robot,
        path: &Path,
        grips: [Vector3<f64>; ARMS],
        elbow: Elbow,
    ) -> Result<Self> {
        Self::new(robot, path, grips, elbow, ReferenceSettings::default())
    }

    /// Builds the reference and surveys the path: every sample from `t = 0`
    /// to the end (and every rest point) must be reachable by both arms with
    /// the chosen elbow branch, inside the joint limits, away from
    /// singularities and without an IK branch change.
    pub fn new(
        robot: &Robot,
        path: &Path,
        grips: [Vector3<f64>; ARMS],
        elbow: Elbow,
        settings: ReferenceSettings,
    ) -> Result<Self> {
        // Two chains of 3 on 6 joints share none, and each chain's joints
        // are contiguous from its first (the loader orders them chain by chain).
        if robot.chains.len() != ARMS
            || robot.dof() != DOF
            || robot.chains.iter().any(|c| c.dof() != 3)
        {
            return Err(DlccError::RobotShape {
                expected: format!("{ARMS} arms of 3 joints each"),
                found: format!(
                    "{} chains with {:?} joints",
                    robot.chains.len(),
                    robot.chains.iter().map(|c| c.dof()).collect::<Vec<_>>()
                ),
            });
        }
        for (k, g) in grips.iter().enumerate() {
            check_point(&format!("path.grip_offsets[{k}]"), g)?;
        }
        check_positive("min_singular_value", settings.min_singular_value)?;
        check_positive("survey_step", settings.survey_step)?;
        check_positive("max_joint_step", settings.max_joint_step)?;
        let mut me = Self {
            robot: robot.clone(),
            path: path.clone(),
            grips,
            elbow,
            settings,
            survey: PathSurvey {
                q_min: Joints::repeat(f64::INFINITY),
                q_max: Joints::repeat(f64::NEG_INFINITY),
                qd_max: Joints::zeros(),
                qdd_max: Joints::zeros(),
                min_limit_margin: f64::INFINITY,
                min_limit_margin_joint: 0,
                min_singular_value: f64::INFINITY,
                min_singular_value_arm: 0,
                samples: 0,
            },
        };
        me.survey = me.run_survey()?;
        Ok(me)
    }

    fn run_survey(&self) -> Result<PathSurvey> {
        let mut s = self.survey;
        let mut data = self.robot.data();
        let total = self.path.duration();
        let n = (total / self.settings.survey_step).ceil().max(1.0);
        if crate::limits::exceeds(n, crate::limits::MAX_SURVEY_SAMPLES) {
            return Err(crate::error::invalid(
                "path duration",
                format!(
                    "at most {:e} survey samples of {} s: a shorter path",
                    crate::limits::MAX_SURVEY_SAMPLES,
                    self.settings.survey_step
                ),
                total,
            ));
        }
        let n = n as usize;
        let mut times: Vec<f64> = (0..=n).map(|k| total * k as f64 / n as f64).collect();
        times.extend(self.path.rest_points().iter().map(|(t, _)| *t));
        times.sort_by(f64::total_cmp);
        let mut previous: Option<(f64, Joints)> = None;
        for &t in &times {
            let (r, sigma) = self.evaluate(t, &mut data)?;
            for (arm, &sv) in sigma.iter().enumerate() {
                if sv < s.min_singular_value {
                    s.min_singular_value = sv;
                    s.min_singular_value_arm = arm;
                }
            }
            for j in 0..DOF {
                s.q_min[j] = s.q_min[j].min(r.q[j]);
                s.q_max[j] = s.q_max[j].max(r.q[j]);
                s.qd_max[j] = s.qd_max[j].max(r.qd[j].abs());
                s.qdd_max[j] = s.qdd_max[j].max(r.qdd[j].abs());
                let b = &self.robot.bodies[j];
                let margin = (r.q[j] - b.lower).min(b.upper - r.q[j]);
                if margin < s.min_limit_margin {
                    s.min_limit_margin = margin;
                    s.min_limit_margin_joint = j;
                }
            }
            if let Some((t0, q0)) = previous {
                for j in 0..DOF {
                    let jump = (r.q[j] - q0[j]).abs();
                    if jump > self.settings.max_joint_step {
                        return Err(DlccError::BranchJump {
                            t0,
                            t1: t,
                            arm: self.arm_name(j / 3),
                            joint: self.robot.bodies[j].joint.clone(),
                            jump,
                        });
                    }
                }
            }
            previous = Some((t, r.q));
            s.samples += 1;
        }
        Ok(s)
    }

    fn arm_name(&self, arm: usize) -> String {
        self.robot
            .chains
            .get(arm)
            .map_or_else(|| format!("#{arm}"), |c| c.end_effector.clone())
    }

    /// The path of the payload centre.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The grip offsets: end effector `i` is at `path(t) + grips[i]`.
    pub fn grips(&self) -> &[Vector3<f64>; ARMS] {
        &self.grips
    }

    /// The robot model the reference was made for.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// What the survey found.
    pub fn survey(&self) -> &PathSurvey {
        &self.survey
    }

    /// Desired end-effector motion of each arm at time `t`: `R_ed` of eq (59).
    pub fn end_effector_targets(&self, t: f64) -> [TaskPoint; ARMS] {
        let c = self.path.sample(t);
        std::array::from_fn(|i| TaskPoint {
            p: c.p + self.grips[i],
            ..c
        })
    }

    /// The reference at time `t` (allocates a model workspace; see
    /// [`JointReference::at_with`] for a loop).
    pub fn at(&self, t: f64) -> Result<Reference> {
        let mut data = self.robot.data();
        self.at_with(t, &mut data)
    }

    /// The reference at time `t`, using `data` (made by `robot().data()`) as
    /// the model workspace.
    pub fn at_with(&self, t: f64, data: &mut Data) -> Result<Reference> {
        self.evaluate(t, data).map(|(r, _)| r)
    }

    /// The reference at time `t` in the dynamic-size form of any robot
    /// ([`crate::DynJointReference::at_into`]), into `out` (made by
    /// `DynReference::zeros(6)`): the values of [`JointReference::at_with`].
    pub fn at_into(&self, t: f64, data: &mut Data, out: &mut DynReference) -> Result<()> {
        if out.q.len() != DOF || out.qd.len() != DOF || out.qdd.len() != DOF {
            return Err(invalid(
                "reference buffer",
                format!("vectors of length {DOF} (DynReference::zeros({DOF}))"),
                format!("{}, {}, {}", out.q.len(), out.qd.len(), out.qdd.len()),
            ));
        }
        let r = self.at_with(t, data)?;
        out.q.copy_from(&r.q);
        out.qd.copy_from(&r.qd);
        out.qdd.copy_from(&r.qdd);
        out.object_position = r.object_position;
        out.object_acceleration = r.object_acceleration;
        out.grip_forces = r.grip_forces;
        Ok(())
    }

    /// The reference and the smallest singular value of each arm's position
    /// Jacobian.
    fn evaluate(&self, t: f64, data: &mut Data) -> Result<(Reference, [f64; ARMS])> {
        let c = self.path.sample(t);
        let targets = self.end_effector_targets(t);
        let mut q = Joints::zeros();
        for (arm, target) in targets.iter().enumerate() {
            let sol = self
                .robot
                .inverse_kinematics(arm, &target.p, self.elbow, None)
                .map_err(|e| self.ik_error(t, arm, &target.p, e))?;
            let first = self.robot.chains[arm].joints[0];
            for (k, v) in sol.q.iter().enumerate() {
                q[first + k] = *v;
            }
        }
        let zeros = [0.0; DOF];
        self.robot.update(data, q.as_slice(), &zeros)?;
        let mut jac = SMatrix::<f64, 6, DOF>::zeros();
        let mut jp = [Matrix3::zeros(); ARMS];
        let mut sigma = [0.0; ARMS];
        let mut qd = Joints::zeros();
        for arm in 0..ARMS {
            self.robot.jacobian_into(data, arm, &mut jac)?;
            let first = self.robot.chains[arm].joints[0];
            jp[arm] = jac.fixed_view::<3, 3>(0, first).into_owned();
            sigma[arm] = jp[arm].singular_values().min();
            if sigma[arm] < self.settings.min_singular_value || !sigma[arm].is_finite() {
                return Err(DlccError::SingularJacobian {
                    t,
                    arm: self.arm_name(arm),
                    sigma_min: sigma[arm],
                    threshold: self.settings.min_singular_value,
                });
            }
            let qd_arm = solve3(&jp[arm], &targets[arm].v)
                .ok_or_else(|| self.singular(t, arm, sigma[arm]))?;
            qd.fixed_rows_mut::<3>(first).copy_from(&qd_arm);
        }
        // J_dot q_dot needs the velocities.
        self.robot.update(data, q.as_slice(), qd.as_slice())?;
        let mut qdd = Joints::zeros();
        let mut jdqd = Vector6::zeros();
        for arm in 0..ARMS {
            let first = self.robot.chains[arm].joints[0];
            self.robot.jacobian_dot_qd_into(data, arm, &mut jdqd)?;
            let rhs = targets[arm].a - jdqd.fixed_rows::<3>(0);
            let qdd_arm =
                solve3(&jp[arm], &rhs).ok_or_else(|| self.singular(t, arm, sigma[arm]))?;
            qdd.fixed_rows_mut::<3>(first).copy_from(&qdd_arm);
        }
        Ok((
            Reference {
                q,
                qd,
                qdd,
                object_acceleration: c.a,
                object_position: c.p,
                grip_forces: None,
            },
            sigma,
        ))
    }

    fn singular(&self, t: f64, arm: usize, sigma_min: f64) -> DlccError {
        DlccError::SingularJacobian {
            t,
            arm: self.arm_name(arm),
            sigma_min,
            threshold: self.settings.min_singular_value,
        }
    }

    fn ik_error(&self, t: f64, arm: usize, p: &Vector3<f64>, e: ModelError) -> DlccError {
        match e {
            ModelError::OutsideJointLimits {
                joint,
                value,
                lower,
                upper,
            } => DlccError::JointLimit {
                t,
                arm: self.arm_name(arm),
                joint,
                value,
                lower,
                upper,
            },
            other => DlccError::Unreachable {
                t,
                arm: self.arm_name(arm),
                point: [p.x, p.y, p.z],
                reason: Box::new(other),
            },
        }
    }
}

impl JointReference {
    /// The references at `t_k = k step` for `k = 0 ..= ceil(duration / step)`,
    /// computed once, for a loop that evaluates its controller on that grid
    /// (many trials can share one table). After the path's end the payload
    /// rests at its last point.
    pub fn tabulate(&self, step: f64, duration: f64) -> Result<ReferenceTable> {
        check_positive("reference table step", step)?;
        if !(duration.is_finite() && duration >= 0.0) {
            return Err(invalid(
                "reference table duration",
                ">= 0 and finite",
                duration,
            ));
        }
        let n = (duration / step - 1e-9).ceil().max(0.0);
        if n > 2e7 {
            return Err(invalid(
                "reference table size",
                "at most 2e7 samples (a larger step)",
                n,
            ));
        }
        let n = n as usize;
        let mut data = self.robot.data();
        let mut refs = Vec::with_capacity(n + 1);
        let mut targets = Vec::with_capacity(n + 1);
        for k in 0..=n {
            let t = k as f64 * step;
            refs.push(self.at_with(t, &mut data)?);
            targets.push(self.end_effector_targets(t).map(|p| p.p));
        }
        Ok(ReferenceTable {
            step,
            refs,
            targets,
        })
    }
}

/// References on a uniform time grid, from [`JointReference::tabulate`].
#[derive(Debug, Clone)]
pub struct ReferenceTable {
    step: f64,
    refs: Vec<Reference>,
    targets: Vec<[Vector3<f64>; ARMS]>,
}

impl ReferenceTable {
    /// The grid step (s).
    pub fn step(&self) -> f64 {
        self.step
    }

    /// Number of samples (at least 1).
    pub fn len(&self) -> usize {
        self.refs.len()
    }

    /// Never true: a table has at least the sample at `t = 0`.
    pub fn is_empty(&self) -> bool {
        self.refs.is_empty()
    }

    fn index(&self, t: f64) -> usize {
        let k = if t.is_nan() || t <= 0.0 {
            0.0
        } else {
            (t / self.step).round()
        };
        (k as usize).min(self.refs.len().saturating_sub(1))
    }

    /// The reference at the grid point nearest to `t` (the last one after the
    /// end).
    pub fn at(&self, t: f64) -> &Reference {
        &self.refs[self.index(t)]
    }

    /// The reference of sample `k`, clamped to the table: the last sample
    /// for any `k` past the end.
    pub fn get_clamped(&self, k: usize) -> &Reference {
        &self.refs[k.min(self.refs.len().saturating_sub(1))]
    }

    /// The end-effector targets `R_ed` of eq (59) at the grid point nearest
    /// to `t`.
    pub fn end_effector_targets(&self, t: f64) -> &[Vector3<f64>; ARMS] {
        &self.targets[self.index(t)]
    }
}

fn solve3(a: &Matrix3<f64>, b: &Vector3<f64>) -> Option<Vector3<f64>> {
    let x = a.lu().solve(b)?;
    x.iter().all(|v| v.is_finite()).then_some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The default Z path: start = the right end effector at the paper's
    /// point (0.05, -0.05, 0.3) m in the right arm's base frame, which is at
    /// y = -0.1 m; grips mirrored across y = 0.
    fn scout_z() -> (Robot, Path, [Vector3<f64>; ARMS]) {
        let robot = Robot::scout();
        let grips = [Vector3::new(0.0, -0.15, 0.0), Vector3::new(0.0, 0.15, 0.0)];
        let path = Path::z_path(&ZPath {
            start: Vector3::new(0.05, 0.0, 0.3),
            across: Vector3::x(),
            down: -Vector3::z(),
            width: 0.1,
            height: 0.1,
            duration: 6.0,
            time_split: TimeSplit::EqualSpeed,
        })
        .expect("Z path");
        (robot, path, grips)
    }

    #[test]
    fn quintic_rests_at_both_ends() {
        let (s0, v0, a0) = quintic(0.0);
        let (s1, v1, a1) = quintic(1.0);
        assert_eq!((s0, v0, a0), (0.0, 0.0, 0.0));
        assert!((s1 - 1.0).abs() < 1e-15 && v1.abs() < 1e-12 && a1.abs() < 1e-12);
        // Derivatives against central differences.
        let h = 1e-6;
        for tau in [0.1, 0.37, 0.5, 0.81] {
            let (_, ds, dds) = quintic(tau);
            let fd = (quintic(tau + h).0 - quintic(tau - h).0) / (2.0 * h);
            let fdd = (quintic(tau + h).1 - quintic(tau - h).1) / (2.0 * h);
            assert!((ds - fd).abs() < 1e-8, "{ds} vs {fd}");
            assert!((dds - fdd).abs() < 1e-7, "{dds} vs {fdd}");
        }
    }

    #[test]
    fn z_path_corners_and_time_split() {
        let (_, path, _) = scout_z();
        assert!((path.duration() - 6.0).abs() < 1e-12);
        let rest = path.rest_points();
        let expected = [
            [0.05, 0.0, 0.3],
            [0.15, 0.0, 0.3],
            [0.05, 0.0, 0.2],
            [0.15, 0.0, 0.2],
        ];
        assert_eq!(rest.len(), 4);
        for ((t, p), e) in rest.iter().zip(expected) {
            assert!((p - Vector3::from(e)).norm() < 1e-12, "corner {p} != {e:?}");
            let s = path.sample(*t);
            assert!((s.p - p).norm() < 1e-12);
            assert!(s.v.norm() < 1e-12, "velocity at rest point t={t}: {}", s.v);
            assert!(
                s.a.norm() < 1e-12,
                "acceleration at rest point t={t}: {}",
                s.a
            );
        }
        // Equal peak speed: times in proportion to 0.1, 0.1 sqrt 2, 0.1.
        let total = 0.2 + 0.1 * 2f64.sqrt();
        let d: Vec<f64> = path.strokes().iter().map(|s| s.duration).collect();
        assert!((d[0] - 6.0 * 0.1 / total).abs() < 1e-12);
        assert!((d[1] - 6.0 * 0.1 * 2f64.sqrt() / total).abs() < 1e-12);
        let peaks: Vec<f64> = path
            .strokes()
            .iter()
            .map(|s| s.sample(s.t0 + 0.5 * s.duration).v.norm())
            .collect();
        assert!((peaks[0] - peaks[1]).abs() < 1e-12 && (peaks[1] - peaks[2]).abs() < 1e-12);
        assert!((peaks[0] - 1.875 * 0.1 / d[0]).abs() < 1e-12);
        // Outside [0, T] the payload rests.
        assert_eq!(path.sample(-1.0), path.sample(0.0));
        assert_eq!(path.sample(f64::NAN), path.sample(0.0));
        assert!((path.sample(7.0).p - Vector3::new(0.15, 0.0, 0.2)).norm() < 1e-12);
    }

    #[test]
    fn path_velocity_and_acceleration_match_finite_differences() {
        let (_, path, _) = scout_z();
        let h = 1e-5;
        for k in 1..120 {
            let t = k as f64 * 0.05;
            let s = path.sample(t);
            let fd_v = (path.sample(t + h).p - path.sample(t - h).p) / (2.0 * h);
            let fd_a = (path.sample(t + h).v - path.sample(t - h).v) / (2.0 * h);
            assert!((s.v - fd_v).norm() < 1e-7, "v at {t}");
            assert!((s.a - fd_a).norm() < 1e-6, "a at {t}");
        }
    }

    #[test]
    fn start_point_is_the_papers_point_in_the_right_arm_frame() {
        let (robot, path, grips) = scout_z();
        let r = JointReference::from_path(&robot, &path, grips, Elbow::Down).expect("reference");
        let q0 = r.at(0.0).expect("t = 0");
        // Independent check: forward kinematics of the reference joints.
        let right = robot
            .forward_kinematics(q0.q.as_slice(), 0)
            .expect("FK")
            .translation;
        let left = robot
            .forward_kinematics(q0.q.as_slice(), 1)
            .expect("FK")
            .translation;
        let base = robot.bodies[robot.chains[0].joints[0]].origin.translation;
        assert!(
            (right - base - Vector3::new(0.05, -0.05, 0.3)).norm() < 1e-12,
            "{right}"
        );
        assert!(
            (left - Vector3::new(0.05, 0.15, 0.3)).norm() < 1e-12,
            "{left}"
        );
        // docs/scenario.md: Down branch, theta2 = -0.32 rad, theta3 = -1.37 rad.
        assert!(
            (q0.q[1] + 0.32).abs() < 0.005 && (q0.q[2] + 1.37).abs() < 0.005,
            "{}",
            q0.q
        );
        // Mirrored grips: the left arm is the mirror image (theta1 negated).
        assert!((q0.q[3] + q0.q[0]).abs() < 1e-12 && (q0.q[4] - q0.q[1]).abs() < 1e-12);
        assert_eq!(q0.qd, Joints::zeros());
        assert_eq!(q0.object_position, Vector3::new(0.05, 0.0, 0.3));
    }

    #[test]
    fn forward_kinematics_of_the_reference_is_the_path() {
        let (robot, path, grips) = scout_z();
        let r = JointReference::from_path(&robot, &path, grips, Elbow::Down).expect("reference");
        for k in 0..=60 {
            let t = k as f64 * 0.1;
            let q = r.at(t).expect("reference").q;
            for arm in 0..ARMS {
                let p = robot
                    .forward_kinematics(q.as_slice(), arm)
                    .expect("FK")
                    .translation;
                let want = path.sample(t).p + grips[arm];
                assert!((p - want).norm() < 1e-10, "arm {arm} t {t}: {p} vs {want}");
            }
        }
    }

    #[test]
    fn joint_velocity_and_acceleration_match_finite_differences() {
        let (robot, path, grips) = scout_z();
        let r = JointReference::from_path(&robot, &path, grips, Elbow::Down).expect("reference");
        let h = 1e-5;
        for k in 1..60 {
            let t = k as f64 * 0.1 + 0.013;
            let x = r.at(t).expect("t");
            let xp = r.at(t + h).expect("t+h");
            let xm = r.at(t - h).expect("t-h");
            let fd_qd = (xp.q - xm.q) / (2.0 * h);
            let fd_qdd = (xp.qd - xm.qd) / (2.0 * h);
            assert!(
                (x.qd - fd_qd).amax() < 1e-6,
                "q_dot at {t}: {} vs {}",
                x.qd,
                fd_qd
            );
            assert!(
                (x.qdd - fd_qdd).amax() < 1e-5,
                "q_ddot at {t}: {} vs {}",
                x.qdd,
                fd_qdd
            );
        }
    }

    #[test]
    fn joint_reference_is_continuous_across_stroke_boundaries() {
        let (robot, path, grips) = scout_z();
        let r = JointReference::from_path(&robot, &path, grips, Elbow::Down).expect("reference");
        let eps = 1e-7;
        for s in &path.strokes()[1..] {
            let before = r.at(s.t0 - eps).expect("before");
            let after = r.at(s.t0 + eps).expect("after");
            let at = r.at(s.t0).expect("at");
            assert!((after.q - before.q).amax() < 1e-9);
            assert!((after.qd - before.qd).amax() < 1e-6);
            assert!(
                (after.qdd - before.qdd).amax() < 1e-4,
                "{} vs {}",
                before.qdd,
                after.qdd
            );
            // At rest at the corner.
            assert!(
                at.qd.amax() < 1e-12 && at.qdd.amax() < 1e-10,
                "{} {}",
                at.qd,
                at.qdd
            );
        }
    }

    #[test]
    fn table_matches_direct_evaluation() {
        let (robot, path, grips) = scout_z();
        let r = JointReference::from_path(&robot, &path, grips, Elbow::Down).expect("reference");
        let table = r.tabulate(0.01, 6.5).expect("table");
        assert_eq!(table.len(), 651);
        for k in [0, 1, 175, 424, 600] {
            let t = k as f64 * 0.01;
            assert_eq!(table.get_clamped(k), &r.at(t).expect("direct"));
            assert_eq!(table.at(t + 0.004), table.get_clamped(k));
            assert_eq!(
                table.end_effector_targets(t)[1],
                r.end_effector_targets(t)[1].p
            );
        }
        // After the end: at rest at the last point.
        assert_eq!(table.at(100.0).qd, Joints::zeros());
        assert!((table.at(100.0).q - r.at(6.0).expect("end").q).amax() < 1e-12);
        assert!(r.tabulate(0.0, 1.0).is_err());
        assert!(r.tabulate(1e-9, 100.0).is_err());
    }

    #[test]
    fn mirrored_z_path_shares_the_load_equally() {
        use scout_dyn::{Balance, LoadDistribution, Payload, Share};
        let (robot, path, grips) = scout_z();
        let r = JointReference::from_path(&robot, &path, grips, Elbow::Down).expect("reference");
        let mut dist = LoadDistribution::identity(&robot);
        let payload = Payload::point(0.5).expect("payload");
        let mut data = robot.data();
        let mut shares = [Share {
            force: Vector3::zeros(),
            percent: 0.0,
        }; ARMS];
        let mut u = [0.0; DOF];
        for k in 0..=30 {
            let t = k as f64 * 0.2;
            let x = r.at(t).expect("reference");
            robot
                .update(&mut data, x.q.as_slice(), x.qd.as_slice())
                .expect("update");
            let w = payload.wrench_on_arms(
                &robot.gravity,
                &x.object_acceleration,
                &Vector3::zeros(),
                &Vector3::zeros(),
            );
            dist.distribute(
                &robot,
                &mut data,
                x.qdd.as_slice(),
                &w,
                &x.object_position,
                Balance::Force,
                &mut shares,
                &mut u,
            )
            .expect("distribute");
            assert!(
                (shares[0].percent - 50.0).abs() < 1e-6,
                "t {t}: {:?}",
                shares
            );
        }
    }

    #[test]
    fn survey_reports_margins() {
        let (robot, path, grips) = scout_z();
        let r = JointReference::from_path(&robot, &path, grips, Elbow::Down).expect("reference");
        let s = r.survey();
        assert!(s.samples > 3000);
        assert!(s.min_limit_margin > 0.2, "{s:?}");
        assert!(s.min_singular_value > 0.04, "{s:?}");
        // Joint speeds well under the no-load speeds of Table II.
        for j in 0..DOF {
            assert!(
                s.qd_max[j] < 0.5 * robot.actuators[j].no_load_speed,
                "{s:?}"
            );
        }
    }

    #[test]
    fn bad_paths_are_rejected() {
        let base = ZPath {
            start: Vector3::new(0.05, 0.0, 0.3),
            across: Vector3::x(),
            down: -Vector3::z(),
            width: 0.1,
            height: 0.1,
            duration: 6.0,
            time_split: TimeSplit::EqualTime,
        };
        let bad = |z: ZPath, key: &str| match Path::z_path(&z) {
            Err(DlccError::InvalidParameter { name, .. }) => assert_eq!(name, key),
            other => panic!("{key}: {other:?}"),
        };
        bad(
            ZPath {
                duration: -1.0,
                ..base
            },
            "path.z.duration",
        );
        bad(
            ZPath {
                duration: f64::NAN,
                ..base
            },
            "path.z.duration",
        );
        bad(ZPath { width: 0.0, ..base }, "path.z.width");
        bad(
            ZPath {
                height: -0.1,
                ..base
            },
            "path.z.height",
        );
        bad(
            ZPath {
                start: Vector3::new(f64::INFINITY, 0.0, 0.0),
                ..base
            },
            "path.z.start",
        );
        bad(
            ZPath {
                across: Vector3::zeros(),
                ..base
            },
            "path.z.across",
        );
        bad(
            ZPath {
                down: Vector3::x() * 2.0,
                ..base
            },
            "path.z.down",
        );
        let msg = Path::z_path(&ZPath {
            duration: -1.0,
            ..base
        })
        .expect_err("negative")
        .to_string();
        assert_eq!(msg, "path.z.duration must be > 0 and finite (got -1)");
        assert!(Path::waypoints(&[Vector3::zeros()], &[]).is_err());
        assert!(Path::waypoints(&[Vector3::zeros(), Vector3::x()], &[1.0, 2.0]).is_err());
        assert!(Path::waypoints(&[Vector3::zeros(), Vector3::x()], &[0.0]).is_err());
        assert!(Path::line(Vector3::zeros(), Vector3::x(), f64::INFINITY).is_err());
    }

    #[test]
    fn unreachable_limit_and_singular_paths_are_errors() {
        let robot = Robot::scout();
        let grips = [Vector3::new(0.0, -0.15, 0.0), Vector3::new(0.0, 0.15, 0.0)];
        // Far out of reach (0.31 m from the shoulder at most).
        let far = Path::line(
            Vector3::new(0.5, 0.0, 0.3),
            Vector3::new(0.05, 0.0, 0.3),
            2.0,
        )
        .expect("line");
        match JointReference::from_path(&robot, &far, grips, Elbow::Down) {
            Err(e @ DlccError::Unreachable { .. }) => {
                assert!(e.to_string().contains("r_ee"), "{e}");
                assert!(e.to_string().contains("t = 0.0000 s"), "{e}");
            }
            other => panic!("{other:?}"),
        }
        // Stretching the arm towards its reach: singular before unreachable.
        let stretch = Path::line(
            Vector3::new(0.05, 0.0, 0.3),
            Vector3::new(0.5, 0.0, 0.3),
            2.0,
        )
        .expect("line");
        match JointReference::from_path(&robot, &stretch, grips, Elbow::Down) {
            Err(DlccError::SingularJacobian {
                arm, t, sigma_min, ..
            }) => {
                assert_eq!(arm, "r_ee");
                assert!(t > 0.0 && t < 2.0 && sigma_min < 0.01);
            }
            other => panic!("{other:?}"),
        }
        // The Up branch at the start point needs theta2 = -2.25 rad (limit 2.094).
        let z = Path::line(
            Vector3::new(0.05, 0.0, 0.3),
            Vector3::new(0.1, 0.0, 0.3),
            1.0,
        )
        .expect("line");
        match JointReference::from_path(&robot, &z, grips, Elbow::Up) {
            Err(DlccError::JointLimit { joint, t, .. }) => {
                assert_eq!(joint, "r_joint2");
                assert_eq!(t, 0.0);
            }
            other => panic!("{other:?}"),
        }
        // Through the joint-1 axis of the right arm (x = 0, y = -0.1): J singular.
        let axis = Path::line(
            Vector3::new(0.05, 0.05, 0.25),
            Vector3::new(-0.05, 0.05, 0.25),
            2.0,
        )
        .expect("line");
        match JointReference::from_path(&robot, &axis, grips, Elbow::Down) {
            Err(DlccError::SingularJacobian { sigma_min, .. }) => assert!(sigma_min < 0.01),
            Err(DlccError::BranchJump { .. }) => {}
            other => panic!("{other:?}"),
        }
        // A bad grip offset.
        let g = [Vector3::new(f64::NAN, 0.0, 0.0), grips[1]];
        assert!(matches!(
            JointReference::from_path(&robot, &z, g, Elbow::Down),
            Err(DlccError::InvalidParameter { .. })
        ));
    }
}
