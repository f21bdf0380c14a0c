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

use nalgebra::{Const, SVector};
use osmc::{Controller, Joints, Reference, State, StepOutput, ARMS, DOF, STATES};

use crate::error::{ControlFailure, DlccError, Result};
use crate::path::JointReference;
use crate::perturbed_plant::PerturbedPlant;
use crate::record::{BindingLimit, StepRecord};
use crate::rope::PayloadState;
use crate::trial::{TrialMonitor, TrialSample};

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

/// What a simulation produced.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// `None` when the run passed (or no rules were given).
    pub failure: Option<Failure>,
    /// Largest E(t) of each arm (m).
    pub max_error: [f64; ARMS],
    /// Time of the largest E(t) over both arms (s).
    pub max_error_time: f64,
    /// RMS of E(t) of each arm over the control instants (m).
    pub rms_error: [f64; ARMS],
    /// Largest applied |torque| per joint (N m).
    pub peak_torque: Joints,
    /// Largest commanded (unclipped) |torque| per joint (N m).
    pub peak_command: Joints,
    /// Total time with at least one clipped joint (s).
    pub saturated_time: f64,
    /// First clipping: time and joint index.
    pub first_clip: Option<(f64, usize)>,
    /// Mean load share of each arm (percent).
    pub mean_load_share: [f64; ARMS],
    /// Simulated time (s); shorter than the run when it stopped early.
    pub simulated_time: f64,
    /// True when the cancel flag ended the run early (the records stop there).
    pub cancelled: bool,
    /// Recorded samples (empty without `record_rate`).
    pub records: Vec<StepRecord>,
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
/// Entries of [`StateVector`].
const PLANT_STATES: usize = STATES + PAYLOAD_STATES;
/// The closed loop's state `[q; q_dot; p; v]`: the arms' and, with ropes,
/// the payload's (zero and constant when it is held).
type StateVector = SVector<f64, PLANT_STATES>;
/// The Rosenbrock matrix on [`StateVector`].
type PlantMatrix = nalgebra::SMatrix<f64, PLANT_STATES, PLANT_STATES>;

fn split(y: &StateVector) -> State {
    State {
        q: y.fixed_rows::<DOF>(0).into_owned(),
        qd: y.fixed_rows::<DOF>(DOF).into_owned(),
    }
}

fn payload_of(y: &StateVector) -> PayloadState {
    PayloadState {
        p: y.fixed_rows::<3>(STATES).into_owned(),
        v: y.fixed_rows::<3>(STATES + 3).into_owned(),
    }
}

/// The closed loop at one evaluation point.
struct Loop<'a> {
    controller: &'a mut dyn Controller,
    plant: &'a mut PerturbedPlant,
    reference: &'a JointReference,
    out: StepOutput,
    reference_now: Reference,
    reference_data: scout_dyn::Data,
}

impl Loop<'_> {
    fn reference(&mut self, t: f64) -> Result<Reference> {
        crate::stepper::reference_at(self.reference, t, &mut self.reference_data)
    }

    /// Runs the controller at `(t, y)` (recomputing the gain if `update`),
    /// with the rope forces measured at the grippers when the payload hangs
    /// on ropes.
    fn control(&mut self, t: f64, y: &StateVector, update: bool) -> Result<()> {
        let x = &split(y);
        let mut r = self.reference(t)?;
        r.grip_forces = self.plant.grip_forces(x, &payload_of(y))?;
        let result = if update {
            self.controller.step(t, x, &r, &mut self.out)
        } else {
            self.controller.step_holding_gain(t, x, &r, &mut self.out)
        };
        result.map_err(|error| {
            DlccError::Control(Box::new(ControlFailure {
                controller: self.controller.name(),
                t,
                error,
            }))
        })?;
        self.reference_now = r;
        Ok(())
    }

    /// Plant derivative under the torque of the last `control`.
    fn plant_rate(&mut self, t: f64, y: &StateVector) -> Result<StateVector> {
        let mut qdd = Joints::zeros();
        let mut payload_acceleration = nalgebra::Vector3::zeros();
        let tau = self.out.torque;
        let r = self.reference_now;
        let x = split(y);
        let payload = payload_of(y);
        self.plant
            .rates(&x, &payload, &tau, &r, &mut qdd, &mut payload_acceleration)?;
        let mut d = StateVector::zeros();
        d.fixed_rows_mut::<DOF>(0).copy_from(&x.qd);
        d.fixed_rows_mut::<DOF>(DOF).copy_from(&qdd);
        d.fixed_rows_mut::<3>(STATES).copy_from(&payload.v);
        d.fixed_rows_mut::<3>(STATES + 3)
            .copy_from(&payload_acceleration);
        if !d.iter().all(|v| v.is_finite()) {
            return Err(DlccError::Diverged {
                t,
                what: "the state derivative",
            });
        }
        Ok(d)
    }

    /// Closed-loop derivative: controller (gain held) then plant.
    fn closed_rate(&mut self, t: f64, y: &StateVector) -> Result<StateVector> {
        self.control(t, y, false)?;
        self.plant_rate(t, y)
    }

    /// How many entries of [`StateVector`] move: the arms' and, with ropes,
    /// the payload's.
    fn moving_states(&self) -> usize {
        STATES
            + if self.plant.ropes().is_some() {
                PAYLOAD_STATES
            } else {
                0
            }
    }
}

/// Bookkeeping of errors, torques and records at the control instants.
struct Monitor<'a> {
    settings: &'a SimSettings,
    outcome: Outcome,
    samples: usize,
    sq_error: [f64; ARMS],
    share_sum: [f64; ARMS],
    next_record: f64,
    data: scout_dyn::Data,
    /// The trial predicate, when the run stops at a failure.
    trial: Option<TrialMonitor>,
}

impl Monitor<'_> {
    /// Looks at the control instant `t` (state `x`, output `out`, held for
    /// `dt`); returns a failure when the trial predicate
    /// ([`crate::trial`]) fails it.
    fn observe(
        &mut self,
        t: f64,
        dt: f64,
        x: &State,
        lp: &mut Loop<'_>,
    ) -> Result<Option<Failure>> {
        let out = lp.out;
        let desired = {
            let end = lp.reference.path().duration();
            let targets = lp.reference.end_effector_targets(t.min(end));
            [targets[0].p, targets[1].p]
        };
        let robot = lp.plant.robot();
        let rec = StepRecord::capture(
            robot,
            &mut self.data,
            t,
            x,
            &lp.reference_now,
            &out,
            &desired,
        )?;
        let o = &mut self.outcome;
        self.samples += 1;
        for (e, arm) in rec.arms.iter().enumerate() {
            if arm.error_norm > o.max_error[e] {
                o.max_error[e] = arm.error_norm;
                if arm.error_norm >= o.max_error[1 - e] {
                    o.max_error_time = t;
                }
            }
            self.sq_error[e] += arm.error_norm * arm.error_norm;
            self.share_sum[e] += arm.load_share;
        }
        for j in 0..DOF {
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
                self.outcome.records.push(rec);
                self.next_record += 1.0 / rate;
            }
        }
        let Some(trial) = self.trial.as_mut() else {
            return Ok(None);
        };
        let sample = TrialSample {
            t,
            dt,
            error_norm: std::array::from_fn(|e| rec.arms[e].error_norm),
            clipped: out.clipped,
            torque_unclipped: out.torque_unclipped,
            torque_min: rec.torque_min,
            torque_max: rec.torque_max,
        };
        Ok(trial
            .observe(&sample)
            .map(|v| trial.failure(&v, &sample, robot)))
    }

    fn finish(mut self, failure: Option<Failure>) -> Outcome {
        let n = self.samples.max(1) as f64;
        for e in 0..ARMS {
            self.outcome.rms_error[e] = (self.sq_error[e] / n).sqrt();
            self.outcome.mean_load_share[e] = self.share_sum[e] / n;
        }
        self.outcome.failure = failure;
        self.outcome
    }
}

/// Runs `controller` on `plant` along `reference` from the reference's
/// initial state.
pub fn simulate(
    controller: &mut dyn Controller,
    plant: &mut PerturbedPlant,
    reference: &JointReference,
    settings: &SimSettings,
) -> Result<Outcome> {
    settings.validate()?;
    controller.reset();
    let duration = reference.path().duration() + settings.extra_time;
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
    let r0 = reference.at(0.0)?;
    let mut y = StateVector::zeros();
    y.fixed_rows_mut::<DOF>(0).copy_from(&r0.q);
    y.fixed_rows_mut::<DOF>(DOF).copy_from(&r0.qd);
    let rest = plant.payload_at_rest(&r0.q)?;
    y.fixed_rows_mut::<3>(STATES).copy_from(&rest.p);
    let data = plant.robot().data();
    let mut monitor = Monitor {
        settings,
        outcome: Outcome {
            failure: None,
            max_error: [0.0; ARMS],
            max_error_time: 0.0,
            rms_error: [0.0; ARMS],
            peak_torque: Joints::zeros(),
            peak_command: Joints::zeros(),
            saturated_time: 0.0,
            first_clip: None,
            mean_load_share: [0.0; ARMS],
            simulated_time: 0.0,
            records: Vec::new(),
            cancelled: false,
        },
        samples: 0,
        sq_error: [0.0; ARMS],
        share_sum: [0.0; ARMS],
        next_record: 0.0,
        data,
        trial: settings.stop.map(TrialMonitor::new).transpose()?,
    };
    let mut lp = Loop {
        controller,
        plant,
        reference,
        out: StepOutput::default(),
        reference_now: r0,
        reference_data: reference.robot().data(),
    };
    let h = settings.plant_step;
    let failure = match settings.timing {
        Timing::Sampled { rate } => {
            let period = 1.0 / rate;
            let sub = (period / h).round() as usize;
            let periods = (duration / period).round() as usize;
            let mut failure = None;
            'periods: for k in 0..=periods {
                let t = k as f64 * period;
                let x = split(&y);
                lp.control(t, &y, true)?;
                match monitor.observe(t, period, &x, &mut lp) {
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
                    y = rk4(&mut lp, ti, &y, h)?;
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
            let mut lu = None;
            let mut failure = None;
            'periods: for k in 0..=periods {
                let t = k as f64 * gain_dt;
                let x = split(&y);
                lp.control(t, &y, true)?;
                match monitor.observe(t, gain_dt, &x, &mut lp) {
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
                if k % gains_per_jacobian == 0 || lu.is_none() {
                    lu = Some(rosenbrock_matrix(&mut lp, t, &y, h)?);
                }
                if let Some(w) = lu.as_ref() {
                    for i in 0..steps_per_gain {
                        if i % crate::limits::CANCEL_CHECK_STEPS == 0 && i > 0 && cancelled() {
                            monitor.outcome.cancelled = true;
                            break 'periods;
                        }
                        let ti = t + i as f64 * h;
                        y = ros2(&mut lp, w, ti, &y, h)?;
                    }
                }
            }
            failure
        }
    };
    Ok(monitor.finish(failure))
}

/// Classical RK4 on the plant with the held torque of the last control.
fn rk4(lp: &mut Loop<'_>, t: f64, y: &StateVector, h: f64) -> Result<StateVector> {
    let k1 = lp.plant_rate(t, y)?;
    let k2 = lp.plant_rate(t + h / 2.0, &(y + k1 * (h / 2.0)))?;
    let k3 = lp.plant_rate(t + h / 2.0, &(y + k2 * (h / 2.0)))?;
    let k4 = lp.plant_rate(t + h, &(y + k3 * h))?;
    Ok(y + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0))
}

/// `gamma` of ROS2: `1 + 1/sqrt(2)` makes it L-stable.
const ROS2_GAMMA: f64 = 1.0 + std::f64::consts::FRAC_1_SQRT_2;

/// LU of `W = I - gamma h J`, `J` the closed-loop Jacobian by forward
/// differences at `(t, y)`.
fn rosenbrock_matrix(
    lp: &mut Loop<'_>,
    t: f64,
    y: &StateVector,
    h: f64,
) -> Result<nalgebra::LU<f64, Const<PLANT_STATES>, Const<PLANT_STATES>>> {
    let f0 = lp.closed_rate(t, y)?;
    let mut jac = PlantMatrix::zeros();
    for j in 0..lp.moving_states() {
        let delta = 1e-7 * y[j].abs().max(1e-2);
        let mut yp = *y;
        yp[j] += delta;
        let fj = lp.closed_rate(t, &yp)?;
        jac.set_column(j, &((fj - f0) / delta));
    }
    let w = PlantMatrix::identity() - jac * (ROS2_GAMMA * h);
    let lu = w.lu();
    if !lu.is_invertible() {
        return Err(DlccError::Diverged {
            t,
            what: "the Rosenbrock matrix",
        });
    }
    Ok(lu)
}

/// One ROS2 step (Verwer, Spee, Blom, Hundsdorfer 1999):
/// `W k1 = F(t, y)`, `W k2 = F(t + h, y + h k1) - 2 k1`,
/// `y_next = y + h (3/2 k1 + 1/2 k2)`, `W = I - gamma h J`.
fn ros2(
    lp: &mut Loop<'_>,
    w: &nalgebra::LU<f64, Const<PLANT_STATES>, Const<PLANT_STATES>>,
    t: f64,
    y: &StateVector,
    h: f64,
) -> Result<StateVector> {
    let f1 = lp.closed_rate(t, y)?;
    let k1 = w.solve(&f1).ok_or(DlccError::Diverged {
        t,
        what: "ROS2 stage 1",
    })?;
    let f2 = lp.closed_rate(t + h, &(y + k1 * h))?;
    let k2 = w.solve(&(f2 - k1 * 2.0)).ok_or(DlccError::Diverged {
        t,
        what: "ROS2 stage 2",
    })?;
    let next = y + (k1 * 1.5 + k2 * 0.5) * h;
    if !next.iter().all(|v| v.is_finite()) {
        return Err(DlccError::Diverged {
            t,
            what: "the state",
        });
    }
    Ok(next)
}
