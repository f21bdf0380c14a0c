//! Closed-loop simulation of the cooperative arms: a controller of `osmc`, the
//! plant of [`crate::perturbed_plant`], a joint reference of [`crate::path`].
//!
//! Two timing models (the DLCC table reports both, because the ranking of the
//! controllers may depend on it):
//!
//! - [`Timing::Continuous`]: the idealised loop of an ODE simulation, the
//!   controller evaluated wherever the integrator evaluates the plant. The
//!   Riccati gain is held over `gain_period` (the law itself, with the model
//!   terms at the current state, runs at every evaluation). With Table IV's
//!   weights the SDRE loop is stiff (closed-loop poles from -1 to about
//!   -1.2e5 rad/s at the path's start, up to -5e5 elsewhere), so the plant is
//!   integrated by the L-stable Rosenbrock method ROS2 (Verwer et al. 1999),
//!   which keeps order 2 with any approximation of the Jacobian (a
//!   W-method): the closed-loop Jacobian is formed by forward differences and
//!   held over `jacobian_period`.
//! - [`Timing::Sampled`]: zero-order hold at a real robot's control rate; the
//!   torque is constant over each period and the plant (not stiff on its own)
//!   is integrated by classical RK4 at `plant_step`.
//!
//! Torques are clipped to eq (52) by the controllers. The end-effector error
//! E(t) of eq (59) is checked at every control instant (every `gain_period`
//! in the continuous loop).

use nalgebra::{DVector, Dyn, Vector3};
use osmc::{Controller, DynReference, DynState, DynStepOutput};

use crate::error::{ControlFailure, DlccError, Result};
use crate::lu_in_place::LuInPlace;
use crate::perturbed_plant::PerturbedPlant;
use crate::record::{BindingLimit, StepInputs, StepRecord};
use crate::reference_source::ReferenceSource;
use crate::rope::PayloadState;
use crate::trial::{TrialMonitor, TrialSample};

/// A controller of any layout, as the simulator steps it.
pub type LoopController = dyn Controller<Dyn, DynStepOutput>;

/// When and how often the controller runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Timing {
    /// The controller at every plant evaluation, gain held over `gain_period`,
    /// the Rosenbrock Jacobian over `jacobian_period` (both s).
    Continuous {
        /// Period of the Riccati gain update (s).
        gain_period: f64,
        /// Period of the Jacobian update of the ROS2 integrator (s).
        jacobian_period: f64,
    },
    /// Zero-order hold at `rate` (Hz).
    Sampled {
        /// Control rate (Hz).
        rate: f64,
    },
}

crate::named_enum! {
    /// Which timing model (a [`Timing`] without its periods): `--timing` of
    /// the CLI, `timing=` of the Python binding.
    pub enum TimingKind: "timing" {
        /// The controller at every plant evaluation (the idealised
        /// continuous loop).
        Continuous = "continuous",
        /// A zero-order hold at `simulation.control_rate`.
        Sampled = "sampled",
    }
}

impl Timing {
    /// Which model this is.
    pub fn kind(&self) -> TimingKind {
        match self {
            Timing::Continuous { .. } => TimingKind::Continuous,
            Timing::Sampled { .. } => TimingKind::Sampled,
        }
    }

    /// Short name for tables and records.
    pub fn name(&self) -> &'static str {
        self.kind().name()
    }
}

/// When a torque makes a trial fail (the torque criterion of Fig. 8).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TorqueRule {
    /// Never: torques are clipped and only the error decides.
    Clip,
    /// As soon as a commanded torque leaves the envelope of eq (52).
    Envelope,
    /// When the commands have been clipped for longer than this (s) in total.
    SaturationTime(f64),
}

/// Pass/fail rules of a DLCC trial; the simulation stops at the first failure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StopRule {
    /// Largest admissible E(t) of eq (59) (m).
    pub error_tolerance: f64,
    /// The torque criterion.
    pub torque: TorqueRule,
}

/// Settings of one simulation.
#[derive(Debug, Clone)]
pub struct SimSettings {
    /// Plant integration step (s).
    pub plant_step: f64,
    /// The timing model.
    pub timing: Timing,
    /// Time simulated after the path's end (s).
    pub extra_time: f64,
    /// Rate of recorded samples (Hz); `None` records nothing.
    pub record_rate: Option<f64>,
    /// Stop at the first failure of these rules; `None` runs to the end.
    pub stop: Option<StopRule>,
    /// Set (e.g. by a Ctrl-C handler) to end the run early with
    /// [`DlccError::Cancelled`]; checked at every control instant and every
    /// [`crate::limits::CANCEL_CHECK_STEPS`] plant steps between them.
    pub cancel: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
}

/// Why a run failed.
#[derive(Debug, Clone, PartialEq)]
pub struct Failure {
    /// Which limit.
    pub binding: BindingLimit,
    /// When (s).
    pub t: f64,
    /// Where: the arm (error) or joint (torque) name.
    pub place: String,
    /// A sentence for the table.
    pub message: String,
}

/// What a simulation produced (per arm: one entry per end effector; per
/// joint: one per joint of the robot).
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// `None` when the run passed (or no rules were given).
    pub failure: Option<Failure>,
    /// Largest E(t) of each arm (m).
    pub max_error: Vec<f64>,
    /// Time of the largest E(t) over all arms (s).
    pub max_error_time: f64,
    /// RMS of E(t) of each arm over the control instants (m).
    pub rms_error: Vec<f64>,
    /// Largest applied |torque| per joint (N m).
    pub peak_torque: DVector<f64>,
    /// Largest commanded (unclipped) |torque| per joint (N m).
    pub peak_command: DVector<f64>,
    /// Total time with at least one clipped joint (s).
    pub saturated_time: f64,
    /// First clipping: time and joint index.
    pub first_clip: Option<(f64, usize)>,
    /// Mean load share of each arm (percent).
    pub mean_load_share: Vec<f64>,
    /// Simulated time (s); shorter than the run when it stopped early.
    pub simulated_time: f64,
    /// True when the cancel flag ended the run early (the records stop there).
    pub cancelled: bool,
    /// Recorded samples (empty without `record_rate`).
    pub records: Vec<StepRecord>,
}

impl Outcome {
    /// The outcome of nothing simulated yet, for `arms` end effectors and
    /// `joints` joints.
    pub fn empty(arms: usize, joints: usize) -> Outcome {
        Outcome {
            failure: None,
            max_error: vec![0.0; arms],
            max_error_time: 0.0,
            rms_error: vec![0.0; arms],
            peak_torque: DVector::zeros(joints),
            peak_command: DVector::zeros(joints),
            saturated_time: 0.0,
            first_clip: None,
            mean_load_share: vec![0.0; arms],
            simulated_time: 0.0,
            cancelled: false,
            records: Vec::new(),
        }
    }
}

fn positive(name: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(crate::error::invalid(name, "finite and > 0", v))
    }
}

impl SimSettings {
    /// Checks the settings; errors name the configuration key.
    pub fn validate(&self) -> Result<()> {
        positive("simulation.plant_step", self.plant_step)?;
        if !(self.extra_time.is_finite() && self.extra_time >= 0.0) {
            return Err(crate::error::invalid(
                "simulation.extra_time",
                "finite and >= 0",
                self.extra_time,
            ));
        }
        match self.timing {
            Timing::Continuous {
                gain_period,
                jacobian_period,
            } => {
                positive("simulation.gain_period", gain_period)?;
                positive("simulation.jacobian_period", jacobian_period)?;
            }
            Timing::Sampled { rate } => {
                positive("simulation.control_rate", rate)?;
                let per = 1.0 / (rate * self.plant_step);
                if (per - per.round()).abs() > 1e-6 || per.round() < 1.0 {
                    return Err(crate::error::invalid(
                        "simulation.control_rate",
                        format!(
                            "a whole number of plant steps ({} s) per period",
                            self.plant_step
                        ),
                        rate,
                    ));
                }
            }
        }
        if let Some(r) = self.record_rate {
            positive("output.record_rate", r)?;
        }
        if let Some(s) = self.stop {
            TrialMonitor::new(s)?;
        }
        Ok(())
    }
}

/// The states of a payload on ropes: position and velocity of its centre.
const PAYLOAD_STATES: usize = 6;

/// The closed loop at one evaluation point. Its state `y = [q; q_dot; p; v]`
/// holds the arms' and, with ropes, the payload's states (zero and constant
/// when it is held): `2 n + 6` entries for `n` joints.
struct Loop<'a> {
    controller: &'a mut LoopController,
    plant: &'a mut PerturbedPlant,
    reference: &'a dyn ReferenceSource,
    out: DynStepOutput,
    reference_now: DynReference,
    reference_data: scout_dyn::Data,
    /// The arms' state at the current evaluation.
    x: DynState,
    /// The plant's joint accelerations at the current evaluation.
    qdd: DVector<f64>,
    /// Joints `n`.
    n: usize,
}

impl Loop<'_> {
    /// Copies the arms' part of `y` into `self.x`; returns the payload's.
    fn split(&mut self, y: &DVector<f64>) -> PayloadState {
        let n = self.n;
        self.x.q.copy_from(&y.rows(0, n));
        self.x.qd.copy_from(&y.rows(n, n));
        PayloadState {
            p: Vector3::new(y[2 * n], y[2 * n + 1], y[2 * n + 2]),
            v: Vector3::new(y[2 * n + 3], y[2 * n + 4], y[2 * n + 5]),
        }
    }

    /// Runs the controller at `(t, y)` (recomputing the gain if `update`),
    /// with the rope forces measured at the grippers when the payload hangs
    /// on ropes.
    fn control(&mut self, t: f64, y: &DVector<f64>, update: bool) -> Result<()> {
        let payload = self.split(y);
        self.reference
            .reference_or_hold(t, &mut self.reference_data, &mut self.reference_now)?;
        self.reference_now.grip_forces = self.plant.grip_forces(&self.x, &payload)?;
        let result = if update {
            self.controller
                .step(t, &self.x, &self.reference_now, &mut self.out)
        } else {
            self.controller
                .step_holding_gain(t, &self.x, &self.reference_now, &mut self.out)
        };
        result.map_err(|error| {
            DlccError::Control(Box::new(ControlFailure {
                controller: self.controller.name(),
                t,
                error,
            }))
        })
    }

    /// Plant derivative `d` at `(t, y)` under the torque of the last
    /// `control`.
    fn plant_rate(&mut self, t: f64, y: &DVector<f64>, d: &mut DVector<f64>) -> Result<()> {
        let n = self.n;
        let payload = self.split(y);
        let mut payload_acceleration = Vector3::zeros();
        self.plant.rates(
            &self.x,
            &payload,
            &self.out.torque,
            &self.reference_now,
            &mut self.qdd,
            &mut payload_acceleration,
        )?;
        d.rows_mut(0, n).copy_from(&self.x.qd);
        d.rows_mut(n, n).copy_from(&self.qdd);
        for i in 0..3 {
            d[2 * n + i] = payload.v[i];
            d[2 * n + 3 + i] = payload_acceleration[i];
        }
        if !d.iter().all(|v| v.is_finite()) {
            return Err(DlccError::Diverged {
                t,
                what: "the state derivative",
            });
        }
        Ok(())
    }

    /// Closed-loop derivative: controller (gain held) then plant.
    fn closed_rate(&mut self, t: f64, y: &DVector<f64>, d: &mut DVector<f64>) -> Result<()> {
        self.control(t, y, false)?;
        self.plant_rate(t, y, d)
    }

    /// How many entries of the state move: the arms' and, with ropes, the
    /// payload's.
    fn moving_states(&self) -> usize {
        2 * self.n
            + if self.plant.ropes().is_some() {
                PAYLOAD_STATES
            } else {
                0
            }
    }
}

/// The integrators' workspace: stage derivatives and states, the
/// Rosenbrock matrix and its LU (allocated once per run).
struct Work {
    k: [DVector<f64>; 4],
    stage: DVector<f64>,
    perturbed: DVector<f64>,
    lu: LuInPlace,
}

impl Work {
    fn new(m: usize) -> Work {
        let z = DVector::zeros(m);
        Work {
            k: [z.clone(), z.clone(), z.clone(), z.clone()],
            stage: z.clone(),
            perturbed: z,
            lu: LuInPlace::new(m),
        }
    }
}

/// Bookkeeping of errors, torques and records at the control instants.
struct Monitor<'a> {
    settings: &'a SimSettings,
    outcome: Outcome,
    samples: usize,
    sq_error: Vec<f64>,
    share_sum: Vec<f64>,
    next_record: f64,
    data: scout_dyn::Data,
    /// The record of the current control instant.
    rec: StepRecord,
    /// The end-effector targets at the current control instant.
    desired: Vec<Vector3<f64>>,
    /// E(t) of each arm at the current control instant.
    errors: Vec<f64>,
    /// The trial predicate, when the run stops at a failure.
    trial: Option<TrialMonitor>,
}

impl Monitor<'_> {
    /// Looks at the control instant `t` (state `y`, the loop's last output,
    /// held for `dt`); returns a failure when the trial predicate
    /// ([`crate::trial`]) fails it.
    fn observe(
        &mut self,
        t: f64,
        dt: f64,
        y: &DVector<f64>,
        lp: &mut Loop<'_>,
    ) -> Result<Option<Failure>> {
        let n = lp.n;
        let end = lp.reference.duration();
        lp.reference
            .targets_into(t.min(end), &mut self.data, &mut self.desired)?;
        let robot = lp.plant.robot();
        let out = &lp.out;
        self.rec.capture_into(
            robot,
            &mut self.data,
            t,
            &StepInputs {
                q: &y.as_slice()[..n],
                qd: &y.as_slice()[n..2 * n],
                q_des: lp.reference_now.q.as_slice(),
                qd_des: lp.reference_now.qd.as_slice(),
                out,
            },
            &self.desired,
        )?;
        let rec = &self.rec;
        let o = &mut self.outcome;
        self.samples += 1;
        for (e, arm) in rec.arms.iter().enumerate() {
            if arm.error_norm > o.max_error[e] {
                o.max_error[e] = arm.error_norm;
                if o.max_error.iter().all(|m| arm.error_norm >= *m) {
                    o.max_error_time = t;
                }
            }
            self.sq_error[e] += arm.error_norm * arm.error_norm;
            self.share_sum[e] += arm.load_share;
            self.errors[e] = arm.error_norm;
        }
        for j in 0..n {
            o.peak_torque[j] = o.peak_torque[j].max(out.torque[j].abs());
            o.peak_command[j] = o.peak_command[j].max(out.torque_unclipped[j].abs());
        }
        if out.clipped != 0 {
            o.saturated_time += dt;
            if o.first_clip.is_none() {
                o.first_clip = Some((t, out.clipped.trailing_zeros() as usize));
            }
        }
        o.simulated_time = t;
        if let Some(c) = &self.settings.cancel {
            if c.load(std::sync::atomic::Ordering::Relaxed) {
                return Err(DlccError::Cancelled { t });
            }
        }
        if let Some(rate) = self.settings.record_rate {
            if t + 1e-12 >= self.next_record {
                self.outcome.records.push(self.rec.clone());
                self.next_record += 1.0 / rate;
            }
        }
        let Some(trial) = self.trial.as_mut() else {
            return Ok(None);
        };
        let rec = &self.rec;
        let sample = TrialSample {
            t,
            dt,
            error_norm: &self.errors,
            clipped: out.clipped,
            torque_unclipped: out.torque_unclipped.as_slice(),
            torque_min: rec.torque_min.as_slice(),
            torque_max: rec.torque_max.as_slice(),
        };
        Ok(trial
            .observe(&sample)
            .map(|v| trial.failure(&v, &sample, robot)))
    }

    fn finish(mut self, failure: Option<Failure>) -> Outcome {
        let n = self.samples.max(1) as f64;
        for e in 0..self.sq_error.len() {
            self.outcome.rms_error[e] = (self.sq_error[e] / n).sqrt();
            self.outcome.mean_load_share[e] = self.share_sum[e] / n;
        }
        self.outcome.failure = failure;
        self.outcome
    }
}

/// Runs `controller` on `plant` along `reference` from the reference's
/// initial state. The controller, the plant and the reference are for one
/// robot (any layout); the loop allocates nothing per step (recorded
/// samples aside).
pub fn simulate(
    controller: &mut LoopController,
    plant: &mut PerturbedPlant,
    reference: &dyn ReferenceSource,
    settings: &SimSettings,
) -> Result<Outcome> {
    settings.validate()?;
    let robot = plant.robot();
    let (n, arms) = (robot.dof(), robot.chains.len());
    let r_robot = reference.robot();
    if r_robot.dof() != n || r_robot.chains.len() != arms {
        return Err(crate::error::invalid(
            "reference",
            format!("for the plant's robot ({n} joints, {arms} end effectors)"),
            format!(
                "{} joints, {} end effectors",
                r_robot.dof(),
                r_robot.chains.len()
            ),
        ));
    }
    controller.reset();
    let duration = reference.duration() + settings.extra_time;
    let steps = duration / settings.plant_step;
    if crate::limits::exceeds(steps, crate::limits::MAX_PLANT_STEPS) {
        return Err(crate::error::invalid(
            "simulation.plant_step",
            format!(
                "at most {:e} plant steps per run of {duration} s",
                crate::limits::MAX_PLANT_STEPS
            ),
            settings.plant_step,
        ));
    }
    let cancelled = || {
        settings
            .cancel
            .as_ref()
            .is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed))
    };
    let mut reference_data = reference.robot().data();
    let mut r0 = DynReference::zeros(n);
    reference.reference_or_hold(0.0, &mut reference_data, &mut r0)?;
    let m = 2 * n + PAYLOAD_STATES;
    let mut y = DVector::zeros(m);
    y.rows_mut(0, n).copy_from(&r0.q);
    y.rows_mut(n, n).copy_from(&r0.qd);
    let rest = plant.payload_at_rest(r0.q.as_slice())?;
    for i in 0..3 {
        y[2 * n + i] = rest.p[i];
    }
    let mut monitor = Monitor {
        settings,
        outcome: Outcome::empty(arms, n),
        samples: 0,
        sq_error: vec![0.0; arms],
        share_sum: vec![0.0; arms],
        next_record: 0.0,
        data: plant.robot().data(),
        rec: StepRecord::zeros(n, arms),
        desired: vec![Vector3::zeros(); arms],
        errors: vec![0.0; arms],
        trial: settings.stop.map(TrialMonitor::new).transpose()?,
    };
    let out = DynStepOutput::new(&plant.robot().layout());
    let mut lp = Loop {
        controller,
        plant,
        reference,
        out,
        reference_now: r0,
        reference_data,
        x: DynState::zeros(n),
        qdd: DVector::zeros(n),
        n,
    };
    let mut work = Work::new(m);
    let h = settings.plant_step;
    let failure = match settings.timing {
        Timing::Sampled { rate } => {
            let period = 1.0 / rate;
            let sub = (period / h).round() as usize;
            let periods = (duration / period).round() as usize;
            let mut failure = None;
            'periods: for k in 0..=periods {
                let t = k as f64 * period;
                lp.control(t, &y, true)?;
                match monitor.observe(t, period, &y, &mut lp) {
                    Ok(Some(f)) => {
                        failure = Some(f);
                        break;
                    }
                    Ok(None) => {}
                    Err(DlccError::Cancelled { .. }) => {
                        monitor.outcome.cancelled = true;
                        break;
                    }
                    Err(e) => return Err(e),
                }
                if k == periods {
                    break;
                }
                for i in 0..sub {
                    if i % crate::limits::CANCEL_CHECK_STEPS == 0 && i > 0 && cancelled() {
                        monitor.outcome.cancelled = true;
                        break 'periods;
                    }
                    let ti = t + i as f64 * h;
                    rk4(&mut lp, &mut work, ti, &mut y, h)?;
                }
            }
            failure
        }
        Timing::Continuous {
            gain_period,
            jacobian_period,
        } => {
            let steps_per_gain = ((gain_period / h).round() as usize).max(1);
            let gain_dt = steps_per_gain as f64 * h;
            let gains_per_jacobian = ((jacobian_period / gain_dt).round() as usize).max(1);
            let periods = (duration / gain_dt).round() as usize;
            let mut failure = None;
            'periods: for k in 0..=periods {
                let t = k as f64 * gain_dt;
                lp.control(t, &y, true)?;
                match monitor.observe(t, gain_dt, &y, &mut lp) {
                    Ok(Some(f)) => {
                        failure = Some(f);
                        break;
                    }
                    Ok(None) => {}
                    Err(DlccError::Cancelled { .. }) => {
                        monitor.outcome.cancelled = true;
                        break;
                    }
                    Err(e) => return Err(e),
                }
                if k == periods {
                    break;
                }
                if k % gains_per_jacobian == 0 {
                    rosenbrock_matrix(&mut lp, &mut work, t, &y, h)?;
                }
                for i in 0..steps_per_gain {
                    if i % crate::limits::CANCEL_CHECK_STEPS == 0 && i > 0 && cancelled() {
                        monitor.outcome.cancelled = true;
                        break 'periods;
                    }
                    let ti = t + i as f64 * h;
                    ros2(&mut lp, &mut work, ti, &mut y, h)?;
                }
            }
            failure
        }
    };
    Ok(monitor.finish(failure))
}

/// `to = y + c k`, entry by entry.
fn stage(to: &mut DVector<f64>, y: &DVector<f64>, k: &DVector<f64>, c: f64) {
    for ((t, y), k) in to.iter_mut().zip(y.iter()).zip(k.iter()) {
        *t = y + k * c;
    }
}

/// One classical RK4 step of `y` on the plant with the held torque of the
/// last control.
fn rk4(lp: &mut Loop<'_>, w: &mut Work, t: f64, y: &mut DVector<f64>, h: f64) -> Result<()> {
    let [k1, k2, k3, k4] = &mut w.k;
    lp.plant_rate(t, y, k1)?;
    stage(&mut w.stage, y, k1, h / 2.0);
    lp.plant_rate(t + h / 2.0, &w.stage, k2)?;
    stage(&mut w.stage, y, k2, h / 2.0);
    lp.plant_rate(t + h / 2.0, &w.stage, k3)?;
    stage(&mut w.stage, y, k3, h);
    lp.plant_rate(t + h, &w.stage, k4)?;
    for i in 0..y.len() {
        y[i] += (k1[i] + k2[i] * 2.0 + k3[i] * 2.0 + k4[i]) * (h / 6.0);
    }
    Ok(())
}

/// `gamma` of ROS2: `1 + 1/sqrt(2)` makes it L-stable.
const ROS2_GAMMA: f64 = 1.0 + std::f64::consts::FRAC_1_SQRT_2;

/// Factors `W = I - gamma h J` into `w.lu`, `J` the closed-loop Jacobian by
/// forward differences at `(t, y)`.
fn rosenbrock_matrix(
    lp: &mut Loop<'_>,
    w: &mut Work,
    t: f64,
    y: &DVector<f64>,
    h: f64,
) -> Result<()> {
    let [f0, fj, ..] = &mut w.k;
    lp.closed_rate(t, y, f0)?;
    let m = y.len();
    let scale = ROS2_GAMMA * h;
    let moving = lp.moving_states();
    let mat = w.lu.matrix_mut();
    mat.fill(0.0);
    for j in 0..moving {
        let delta = 1e-7 * y[j].abs().max(1e-2);
        w.perturbed.copy_from(y);
        w.perturbed[j] += delta;
        lp.closed_rate(t, &w.perturbed, fj)?;
        for i in 0..m {
            mat[(i, j)] = -(((fj[i] - f0[i]) / delta) * scale);
        }
    }
    for i in 0..m {
        mat[(i, i)] += 1.0;
    }
    if !w.lu.factor() {
        return Err(DlccError::Diverged {
            t,
            what: "the Rosenbrock matrix",
        });
    }
    Ok(())
}

/// One ROS2 step (Verwer, Spee, Blom, Hundsdorfer 1999):
/// `W k1 = F(t, y)`, `W k2 = F(t + h, y + h k1) - 2 k1`,
/// `y_next = y + h (3/2 k1 + 1/2 k2)`, `W = I - gamma h J`.
fn ros2(lp: &mut Loop<'_>, w: &mut Work, t: f64, y: &mut DVector<f64>, h: f64) -> Result<()> {
    let [k1, k2, ..] = &mut w.k;
    lp.closed_rate(t, y, k1)?;
    if !w.lu.solve_mut(k1) {
        return Err(DlccError::Diverged {
            t,
            what: "ROS2 stage 1",
        });
    }
    stage(&mut w.stage, y, k1, h);
    lp.closed_rate(t + h, &w.stage, k2)?;
    for i in 0..k2.len() {
        k2[i] -= k1[i] * 2.0;
    }
    if !w.lu.solve_mut(k2) {
        return Err(DlccError::Diverged {
            t,
            what: "ROS2 stage 2",
        });
    }
    for i in 0..y.len() {
        y[i] += (k1[i] * 1.5 + k2[i] * 0.5) * h;
    }
    if !y.iter().all(|v| v.is_finite()) {
        return Err(DlccError::Diverged {
            t,
            what: "the state",
        });
    }
    Ok(())
}
