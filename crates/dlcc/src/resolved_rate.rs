//! The joint reference of any robot carrying the payload along a [`Path`]:
//! resolved-rate motion from the inverse-kinematics start posture.
//!
//! End effector `i` follows `p_i(t) = path(t) + grips[i]`, all of them with
//! the path's velocity `v(t)` and acceleration `a(t)` (the payload is held
//! rigidly and translates). With the end effectors' position Jacobians
//! stacked into `J(q)` (`3 m x n`, chains sharing a torso solved jointly)
//! the joint speeds are
//!
//! `q_dot = J^+ (v + K_p (p - f(q))) + (I - J^+ J) k w(t) (q_rest - q)`,
//!
//! `J^+ = J^T (J J^T)^-1`: the least-norm speeds that move the end effectors
//! with the path, a position feedback `K_p` that removes the integration
//! drift, and a pull toward the rest posture in the null space of `J` (the
//! spare joints of redundant arms), weighted by the path's speed relative to
//! its peak, `w = |v| / |v|_max`, so the posture rests where the payload
//! rests. The motion is integrated by classical Runge-Kutta (RK4) on a
//! uniform grid from the start posture found by
//! [`scout_dyn::Robot::inverse_kinematics_all`]; at each node
//! `q_ddot = J^+ (a + K_p (v - J q_dot) - J_dot q_dot) + (I - J^+ J) d`, the
//! derivative of the speed law along the motion (`d` its central difference,
//! the task-space part exact). Between the nodes `q` is the quintic Hermite
//! interpolant of the nodes' `(q, q_dot, q_ddot)`, and the reference's
//! `q_dot`, `q_ddot` are its first and second derivatives: the three are
//! consistent with each other at every time, and with the path to the
//! integration and interpolation error (well under a micrometre on the
//! default grid).
//!
//! The constructor surveys the grid as [`crate::JointReference`] does for
//! the Scout: joint limits, the smallest singular value of each end
//! effector's position Jacobian (and of their stack), joint jumps between
//! nodes; a path that cannot be followed is an error naming the end
//! effector or the joint and the time.

use nalgebra::{DMatrix, DVector, Vector3, Vector6};
use osmc::DynReference;
use scout_dyn::{smallest_singular_value, Data, IkSettings, ModelError, Robot};

use crate::error::{invalid, DlccError, Result};
use crate::path::{Path, TaskPoint};

/// Settings of [`DynJointReference::new`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResolvedRateSettings {
    /// Grid step of the integration and the interpolation (s). Default
    /// 1 ms: the interpolation error, of order `step^6`, is then far below
    /// the integration's, and a 6 s path has 6000 nodes.
    pub step: f64,
    /// Position feedback `K_p` of the speed law (1/s). Default 20/s: drift
    /// decays in 50 ms, far slower than the grid.
    pub position_gain: f64,
    /// Null-space pull `k` toward the rest posture at the path's peak speed
    /// (1/s). Default 1/s.
    pub rest_gain: f64,
    /// Smallest admissible singular value of an end effector's position
    /// Jacobian on the path (m/rad); the default is the Scout's
    /// (`ReferenceSettings::min_singular_value`).
    pub min_singular_value: f64,
    /// Largest joint change between two nodes (rad) before it is reported
    /// as a jump. Default 0.1 rad, as for the Scout.
    pub max_joint_step: f64,
    /// The inverse kinematics of the start posture.
    pub ik: IkSettings,
}

impl Default for ResolvedRateSettings {
    fn default() -> Self {
        let scout = crate::path::ReferenceSettings::default();
        Self {
            step: 1e-3,
            position_gain: 20.0,
            rest_gain: 1.0,
            min_singular_value: scout.min_singular_value,
            max_joint_step: scout.max_joint_step,
            ik: IkSettings::default(),
        }
    }
}

/// What the survey of the grid found.
#[derive(Debug, Clone, PartialEq)]
pub struct DynPathSurvey {
    /// Smallest value of each joint on the path (rad or m).
    pub q_min: DVector<f64>,
    /// Largest value of each joint.
    pub q_max: DVector<f64>,
    /// Largest `|q_dot|` of each joint.
    pub qd_max: DVector<f64>,
    /// Largest `|q_ddot|` of each joint.
    pub qdd_max: DVector<f64>,
    /// Smallest distance of any joint to its nearest limit.
    pub min_limit_margin: f64,
    /// The joint (index into `q`) where that happens.
    pub min_limit_margin_joint: usize,
    /// Smallest singular value of an end effector's position Jacobian, or of
    /// their stack (m/rad).
    pub min_singular_value: f64,
    /// The end effector where that happens (`None`: the stack).
    pub min_singular_value_arm: Option<usize>,
    /// Largest distance of an end effector from its target at a node (m).
    pub max_task_error: f64,
    /// Number of nodes.
    pub samples: usize,
}

/// Buffers of the speed law.
struct Work {
    data: Data,
    zeros: Vec<f64>,
    jac: DMatrix<f64>,
    jjt: DMatrix<f64>,
    r: DVector<f64>,
    z: DVector<f64>,
}

/// Joint references for a robot of any layout carrying a payload along a
/// [`Path`] (see the module documentation). Immutable after construction.
#[derive(Debug, Clone)]
pub struct DynJointReference {
    robot: Robot,
    path: Path,
    grips: Vec<Vector3<f64>>,
    /// Grid step (s): the path's duration over the number of intervals.
    step: f64,
    /// Node values, node-major: `q[k * n .. (k + 1) * n]`.
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    survey: DynPathSurvey,
    /// The posture the null-space pull aims at.
    rest: Vec<f64>,
    settings: ResolvedRateSettings,
    /// The path's peak speed (m/s), the scale of the null-space weight.
    peak: f64,
}

impl DynJointReference {
    /// Builds the reference: the start posture by inverse kinematics of all
    /// end effectors at `path(0) + grips[i]`, nearest `rest` (also the
    /// posture the null-space pull aims at), then the integration and the
    /// survey.
    ///
    /// Errors: one grip per end effector, finite; `rest` of the robot's size;
    /// [`DlccError::Unreachable`] / [`DlccError::JointLimit`] /
    /// [`DlccError::SingularJacobian`] at `t = 0` from the inverse
    /// kinematics; on the path, [`DlccError::JointLimit`],
    /// [`DlccError::SingularJacobian`], [`DlccError::BranchJump`] with the
    /// time, the end effector and the joint.
    pub fn new(
        robot: &Robot,
        path: &Path,
        grips: &[Vector3<f64>],
        rest: &[f64],
        settings: &ResolvedRateSettings,
    ) -> Result<Self> {
        Self::with_start(robot, path, grips, rest, rest, settings)
    }

    /// As [`DynJointReference::new`], with the start posture found by the
    /// inverse kinematics nearest `start` (exactly `start` when it puts the
    /// end effectors at `path(0) + grips[i]`) and the null-space pull along
    /// the path toward `rest`.
    pub fn with_start(
        robot: &Robot,
        path: &Path,
        grips: &[Vector3<f64>],
        start: &[f64],
        rest: &[f64],
        settings: &ResolvedRateSettings,
    ) -> Result<Self> {
        let n = robot.dof();
        if start.len() != n || !start.iter().all(|x| x.is_finite()) {
            return Err(invalid(
                "start posture",
                format!("{n} finite values, one per joint"),
                format!("{start:?}"),
            ));
        }
        let m = robot.chains.len();
        if grips.len() != m {
            return Err(invalid(
                "path.grip_offsets",
                format!("one offset per end effector ({m})"),
                format!("{} offsets", grips.len()),
            ));
        }
        for (k, g) in grips.iter().enumerate() {
            if !g.iter().all(|x| x.is_finite()) {
                return Err(invalid(
                    format!("path.grip_offsets[{k}]"),
                    "finite",
                    format!("[{}, {}, {}]", g.x, g.y, g.z),
                ));
            }
        }
        if rest.len() != n || !rest.iter().all(|x| x.is_finite()) {
            return Err(invalid(
                "rest posture",
                format!("{n} finite values, one per joint"),
                format!("{rest:?}"),
            ));
        }
        for (name, x) in [
            ("step", settings.step),
            ("position_gain", settings.position_gain),
            ("min_singular_value", settings.min_singular_value),
            ("max_joint_step", settings.max_joint_step),
        ] {
            if !(x.is_finite() && x > 0.0) {
                return Err(invalid(name, "> 0 and finite", x));
            }
        }
        if !(settings.rest_gain.is_finite() && settings.rest_gain >= 0.0) {
            return Err(invalid("rest_gain", ">= 0 and finite", settings.rest_gain));
        }
        let total = path.duration();
        let intervals = (total / settings.step).ceil().max(1.0);
        if crate::limits::exceeds(intervals, crate::limits::MAX_SURVEY_SAMPLES) {
            return Err(invalid(
                "path duration",
                format!(
                    "at most {:e} reference nodes of {} s: a shorter path",
                    crate::limits::MAX_SURVEY_SAMPLES,
                    settings.step
                ),
                total,
            ));
        }
        let intervals = intervals as usize;
        let mut me = Self {
            robot: robot.clone(),
            path: path.clone(),
            grips: grips.to_vec(),
            step: total / intervals as f64,
            q: Vec::with_capacity((intervals + 1) * n),
            qd: Vec::with_capacity((intervals + 1) * n),
            qdd: Vec::with_capacity((intervals + 1) * n),
            survey: DynPathSurvey {
                q_min: DVector::from_element(n, f64::INFINITY),
                q_max: DVector::from_element(n, f64::NEG_INFINITY),
                qd_max: DVector::zeros(n),
                qdd_max: DVector::zeros(n),
                min_limit_margin: f64::INFINITY,
                min_limit_margin_joint: 0,
                min_singular_value: f64::INFINITY,
                min_singular_value_arm: None,
                max_task_error: 0.0,
                samples: 0,
            },
            rest: rest.to_vec(),
            settings: *settings,
            peak: path
                .strokes()
                .iter()
                .map(|s| path.sample(s.t0 + 0.5 * s.duration).v.norm())
                .fold(0.0, f64::max),
        };
        let q0 = me.start_posture(start)?;
        me.integrate(q0, intervals)?;
        Ok(me)
    }

    /// The start posture: every end effector at its target at `t = 0`.
    fn start_posture(&self, start: &[f64]) -> Result<Vec<f64>> {
        let targets = self.targets(0.0);
        self.robot
            .inverse_kinematics_all(&targets, start, &self.settings.ik)
            .map_err(|e| self.ik_error(e, &targets))
    }

    fn ik_error(&self, e: ModelError, targets: &[Vector3<f64>]) -> DlccError {
        let chain_of = |name: &str| {
            self.robot
                .chains
                .iter()
                .position(|c| c.end_effector == name)
        };
        match e {
            ModelError::OutsideJointLimits {
                joint,
                value,
                lower,
                upper,
            } => {
                let j = self.robot.joint_names().iter().position(|n| *n == joint);
                DlccError::JointLimit {
                    t: 0.0,
                    arm: j.map_or_else(String::new, |j| self.arm_of_joint(j)),
                    joint,
                    value,
                    lower,
                    upper,
                }
            }
            ModelError::IkSingular {
                end_effector,
                sigma_min,
                threshold,
            } => DlccError::SingularJacobian {
                t: 0.0,
                arm: end_effector,
                sigma_min,
                threshold,
            },
            other => {
                let (arm, point) = match &other {
                    ModelError::IkTargetUnreachable { end_effector, .. } => {
                        let p = chain_of(end_effector).map_or(Vector3::zeros(), |i| targets[i]);
                        (end_effector.clone(), p)
                    }
                    _ => (String::new(), Vector3::zeros()),
                };
                DlccError::Unreachable {
                    t: 0.0,
                    arm,
                    point: [point.x, point.y, point.z],
                    reason: Box::new(other),
                }
            }
        }
    }

    /// The end-effector name of the first chain through joint `j`.
    fn arm_of_joint(&self, j: usize) -> String {
        self.robot
            .chains
            .iter()
            .find(|c| c.joints.contains(&j))
            .map_or_else(String::new, |c| c.end_effector.clone())
    }

    fn arm_name(&self, arm: Option<usize>) -> String {
        match arm {
            Some(i) => self.robot.chains[i].end_effector.clone(),
            None => self
                .robot
                .chains
                .iter()
                .map(|c| c.end_effector.as_str())
                .collect::<Vec<_>>()
                .join("+"),
        }
    }

    fn targets(&self, t: f64) -> Vec<Vector3<f64>> {
        let c = self.path.sample(t).p;
        self.grips.iter().map(|g| c + g).collect()
    }

    fn work(&self) -> Work {
        let n = self.robot.dof();
        let rows = 3 * self.robot.chains.len();
        Work {
            data: self.robot.data(),
            zeros: vec![0.0; n],
            jac: DMatrix::zeros(rows, n),
            jjt: DMatrix::zeros(rows, rows),
            r: DVector::zeros(rows),
            z: DVector::zeros(n),
        }
    }

    /// The speed law at `(q, t)` into `qd`; returns the task error (largest
    /// end-effector distance from its target, m). Leaves `w.jac` at `q`.
    fn rate(&self, w: &mut Work, q: &[f64], t: f64, qd: &mut DVector<f64>) -> Result<f64> {
        let (settings, peak) = (&self.settings, self.peak);
        let c = self.path.sample(t);
        self.robot.update(&mut w.data, q, &w.zeros)?;
        self.robot
            .stacked_position_jacobian_into(&w.data, &mut w.jac)?;
        let mut worst: f64 = 0.0;
        for (i, g) in self.grips.iter().enumerate() {
            let f = self.robot.ee_pose(&w.data, i)?.translation;
            let e = c.p + g - f;
            worst = worst.max(e.norm());
            w.r.fixed_rows_mut::<3>(3 * i)
                .copy_from(&(c.v + e * settings.position_gain));
        }
        let weight = if peak > 0.0 {
            settings.rest_gain * c.v.norm() / peak
        } else {
            0.0
        };
        for (k, zk) in w.z.iter_mut().enumerate() {
            *zk = weight * (self.rest[k] - q[k]);
        }
        // q_dot = J^T (J J^T)^-1 (r - J z) + z.
        w.r -= &w.jac * &w.z;
        let y = self.solve_jjt(w, t)?;
        *qd = w.jac.transpose() * y + &w.z;
        Ok(worst)
    }

    /// `(J J^T)^-1 r` for the `J` and `r` in `w`.
    fn solve_jjt(&self, w: &mut Work, t: f64) -> Result<DVector<f64>> {
        w.jjt.gemm(1.0, &w.jac, &w.jac.transpose(), 0.0);
        let chol = w
            .jjt
            .clone()
            .cholesky()
            .ok_or_else(|| DlccError::SingularJacobian {
                t,
                arm: self.arm_name(None),
                sigma_min: 0.0,
                threshold: 0.0,
            })?;
        Ok(chol.solve(&w.r))
    }

    fn integrate(&mut self, q0: Vec<f64>, intervals: usize) -> Result<()> {
        let n = self.robot.dof();
        let h = self.step;
        let max_joint_step = self.settings.max_joint_step;
        let mut w = self.work();
        let mut q = DVector::from_vec(q0);
        let (mut k1, mut k2, mut k3, mut k4) = (
            DVector::zeros(n),
            DVector::zeros(n),
            DVector::zeros(n),
            DVector::zeros(n),
        );
        let mut qdd = DVector::zeros(n);
        let mut stage = DVector::zeros(n);
        for k in 0..=intervals {
            let t = k as f64 * h;
            let err = self.rate(&mut w, q.as_slice(), t, &mut k1)?;
            self.node_acceleration(&mut w, &q, &k1, t, &mut qdd)?;
            self.survey_node(&w, t, &q, &k1, &qdd, err)?;
            self.q.extend_from_slice(q.as_slice());
            self.qd.extend_from_slice(k1.as_slice());
            self.qdd.extend_from_slice(qdd.as_slice());
            if k == intervals {
                break;
            }
            stage.copy_from(&q);
            stage.axpy(0.5 * h, &k1, 1.0);
            self.rate(&mut w, stage.as_slice(), t + 0.5 * h, &mut k2)?;
            stage.copy_from(&q);
            stage.axpy(0.5 * h, &k2, 1.0);
            self.rate(&mut w, stage.as_slice(), t + 0.5 * h, &mut k3)?;
            stage.copy_from(&q);
            stage.axpy(h, &k3, 1.0);
            self.rate(&mut w, stage.as_slice(), t + h, &mut k4)?;
            let previous = q.clone();
            q.axpy(h / 6.0, &k1, 1.0);
            q.axpy(h / 3.0, &k2, 1.0);
            q.axpy(h / 3.0, &k3, 1.0);
            q.axpy(h / 6.0, &k4, 1.0);
            if let Some(j) = (0..n).find(|&j| !q[j].is_finite()) {
                return Err(DlccError::BranchJump {
                    t0: t,
                    t1: t + h,
                    arm: self.arm_of_joint(j),
                    joint: self.robot.bodies[j].joint.clone(),
                    jump: f64::INFINITY,
                });
            }
            for j in 0..n {
                let jump = (q[j] - previous[j]).abs();
                if jump > max_joint_step {
                    return Err(DlccError::BranchJump {
                        t0: t,
                        t1: t + h,
                        arm: self.arm_of_joint(j),
                        joint: self.robot.bodies[j].joint.clone(),
                        jump,
                    });
                }
            }
        }
        Ok(())
    }

    /// `q_ddot` at a node: the task-space part exact, the null-space part by
    /// the central difference of the speed law along the motion.
    fn node_acceleration(
        &self,
        w: &mut Work,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        t: f64,
        qdd: &mut DVector<f64>,
    ) -> Result<()> {
        let kp = self.settings.position_gain;
        const EPS: f64 = 1e-5;
        let n = q.len();
        let mut plus = DVector::zeros(n);
        let mut minus = DVector::zeros(n);
        let qp = q + qd * EPS;
        let qm = q - qd * EPS;
        self.rate(w, qp.as_slice(), t + EPS, &mut plus)?;
        self.rate(w, qm.as_slice(), t - EPS, &mut minus)?;
        let d = (plus - minus) / (2.0 * EPS);
        // Task part: J q_ddot = a + K_p (v - J q_dot) - J_dot q_dot.
        let c = self.path.sample(t);
        self.robot
            .update(&mut w.data, q.as_slice(), qd.as_slice())?;
        self.robot
            .stacked_position_jacobian_into(&w.data, &mut w.jac)?;
        let jqd = &w.jac * qd;
        let mut jdqd = Vector6::zeros();
        for i in 0..self.grips.len() {
            self.robot.jacobian_dot_qd_into(&w.data, i, &mut jdqd)?;
            for r in 0..3 {
                w.r[3 * i + r] = c.a[r] + kp * (c.v[r] - jqd[3 * i + r]) - jdqd[r];
            }
        }
        // q_ddot = d + J^+ (rhs - J d).
        w.r -= &w.jac * &d;
        let y = self.solve_jjt(w, t)?;
        *qdd = w.jac.transpose() * y + d;
        Ok(())
    }

    fn survey_node(
        &mut self,
        w: &Work,
        t: f64,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        qdd: &DVector<f64>,
        task_error: f64,
    ) -> Result<()> {
        let threshold = self.settings.min_singular_value;
        let s = &mut self.survey;
        for (j, b) in self.robot.bodies.iter().enumerate() {
            if q[j] < b.lower || q[j] > b.upper {
                return Err(DlccError::JointLimit {
                    t,
                    arm: self
                        .robot
                        .chains
                        .iter()
                        .find(|c| c.joints.contains(&j))
                        .map_or_else(String::new, |c| c.end_effector.clone()),
                    joint: b.joint.clone(),
                    value: q[j],
                    lower: b.lower,
                    upper: b.upper,
                });
            }
            s.q_min[j] = s.q_min[j].min(q[j]);
            s.q_max[j] = s.q_max[j].max(q[j]);
            s.qd_max[j] = s.qd_max[j].max(qd[j].abs());
            s.qdd_max[j] = s.qdd_max[j].max(qdd[j].abs());
            let margin = (q[j] - b.lower).min(b.upper - q[j]);
            if margin < s.min_limit_margin {
                s.min_limit_margin = margin;
                s.min_limit_margin_joint = j;
            }
        }
        s.max_task_error = s.max_task_error.max(task_error);
        s.samples += 1;
        // Singular values at q (the Jacobian in `w` is at q with q_dot).
        let m = self.robot.chains.len();
        let mut found: Vec<(Option<usize>, f64)> = (0..m)
            .map(|i| {
                (
                    Some(i),
                    smallest_singular_value(&w.jac.rows(3 * i, 3).into_owned()),
                )
            })
            .collect();
        if m > 1 {
            found.push((None, smallest_singular_value(&w.jac)));
        }
        for (arm, sigma) in found {
            if sigma < self.survey.min_singular_value {
                self.survey.min_singular_value = sigma;
                self.survey.min_singular_value_arm = arm;
            }
            if sigma.is_nan() || sigma < threshold {
                return Err(DlccError::SingularJacobian {
                    t,
                    arm: self.arm_name(arm),
                    sigma_min: sigma,
                    threshold,
                });
            }
        }
        Ok(())
    }

    /// The robot model the reference was made for.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The path of the payload centre.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The grip offsets: end effector `i` is at `path(t) + grips[i]`.
    pub fn grips(&self) -> &[Vector3<f64>] {
        &self.grips
    }

    /// Number of joints of `q`.
    pub fn dof(&self) -> usize {
        self.robot.dof()
    }

    /// What the survey found.
    pub fn survey(&self) -> &DynPathSurvey {
        &self.survey
    }

    /// The grid step (s).
    pub fn step(&self) -> f64 {
        self.step
    }

    /// The posture at `t = 0` (found by inverse kinematics).
    pub fn start(&self) -> &[f64] {
        &self.q[..self.robot.dof()]
    }

    /// Desired end-effector motion at time `t`: `R_ed` of eq (59), one per
    /// end effector, into `out` (of the end-effector count).
    pub fn end_effector_targets_into(&self, t: f64, out: &mut [TaskPoint]) -> Result<()> {
        if out.len() != self.grips.len() {
            return Err(invalid(
                "end-effector target buffer",
                format!("length {}", self.grips.len()),
                out.len(),
            ));
        }
        let c = self.path.sample(t);
        for (o, g) in out.iter_mut().zip(&self.grips) {
            *o = TaskPoint { p: c.p + g, ..c };
        }
        Ok(())
    }

    /// The reference at time `t` into `out` (made by
    /// `DynReference::zeros(dof)`; nothing is allocated). Before the start
    /// (and for a NaN time) the posture at `t = 0`; after the end the last
    /// posture, at rest.
    pub fn at_into(&self, t: f64, out: &mut DynReference) -> Result<()> {
        let n = self.robot.dof();
        if out.q.len() != n || out.qd.len() != n || out.qdd.len() != n {
            return Err(invalid(
                "reference buffer",
                format!("vectors of length {n} (DynReference::zeros({n}))"),
                format!("{}, {}, {}", out.q.len(), out.qd.len(), out.qdd.len()),
            ));
        }
        let c = self.path.sample(t);
        out.object_position = c.p;
        out.object_acceleration = c.a;
        out.grip_forces = None;
        let last = self.q.len() / n - 1;
        let x = if t.is_nan() || t <= 0.0 {
            0.0
        } else {
            t / self.step
        };
        if x >= last as f64 {
            let at = last * n..(last + 1) * n;
            out.q.as_mut_slice().copy_from_slice(&self.q[at]);
            out.qd.fill(0.0);
            out.qdd.fill(0.0);
            return Ok(());
        }
        let k = (x.floor() as usize).min(last - 1);
        let tau = x - k as f64;
        let h = self.step;
        let b = hermite5(tau);
        let (a, e) = (k * n, (k + 1) * n);
        for j in 0..n {
            let (q0, v0, a0) = (self.q[a + j], self.qd[a + j] * h, self.qdd[a + j] * h * h);
            let (q1, v1, a1) = (self.q[e + j], self.qd[e + j] * h, self.qdd[e + j] * h * h);
            let c = [q0, v0, a0, q1, v1, a1];
            let dot = |row: &[f64; 6]| row.iter().zip(&c).map(|(x, y)| x * y).sum::<f64>();
            out.q[j] = dot(&b[0]);
            out.qd[j] = dot(&b[1]) / h;
            out.qdd[j] = dot(&b[2]) / (h * h);
        }
        Ok(())
    }
}

/// The quintic Hermite basis on `[0, 1]` (rows: value, first and second
/// derivative in `tau`) for the coefficients `[p0, p0', p0'', p1, p1', p1'']`.
fn hermite5(tau: f64) -> [[f64; 6]; 3] {
    let t = tau;
    let t2 = t * t;
    let t3 = t2 * t;
    let t4 = t3 * t;
    let t5 = t4 * t;
    [
        [
            1.0 - 10.0 * t3 + 15.0 * t4 - 6.0 * t5,
            t - 6.0 * t3 + 8.0 * t4 - 3.0 * t5,
            0.5 * (t2 - 3.0 * t3 + 3.0 * t4 - t5),
            10.0 * t3 - 15.0 * t4 + 6.0 * t5,
            -4.0 * t3 + 7.0 * t4 - 3.0 * t5,
            0.5 * (t3 - 2.0 * t4 + t5),
        ],
        [
            -30.0 * t2 + 60.0 * t3 - 30.0 * t4,
            1.0 - 18.0 * t2 + 32.0 * t3 - 15.0 * t4,
            0.5 * (2.0 * t - 9.0 * t2 + 12.0 * t3 - 5.0 * t4),
            30.0 * t2 - 60.0 * t3 + 30.0 * t4,
            -12.0 * t2 + 28.0 * t3 - 15.0 * t4,
            0.5 * (3.0 * t2 - 8.0 * t3 + 5.0 * t4),
        ],
        [
            -60.0 * t + 180.0 * t2 - 120.0 * t3,
            -36.0 * t + 96.0 * t2 - 60.0 * t3,
            0.5 * (2.0 - 18.0 * t + 36.0 * t2 - 20.0 * t3),
            60.0 * t - 180.0 * t2 + 120.0 * t3,
            -24.0 * t + 84.0 * t2 - 60.0 * t3,
            0.5 * (6.0 * t - 24.0 * t2 + 20.0 * t3),
        ],
    ]
}
