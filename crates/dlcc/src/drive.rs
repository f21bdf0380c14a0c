//! The scenario over the serial drive loop: the adaptor `cooparm drive`
//! runs (a homing move, then the configured path, through an `osmc`
//! [`Controller`]), the settings it adapts to the loop rate, and an
//! in-process model of the drive loop with ideal timing.
//!
//! **The adaptor.** [`PathController`] implements the drive loop's
//! [`TorqueController`]: for `t < HOMING_TIME` a quintic joint-space move
//! from the first measured posture to the path's start (at rest at both
//! ends), then the path's [`JointReference`] (held at its end once it is
//! over).
//!
//! **State estimate** ([`Estimator`], default [`Observer`]): the drive
//! loop measures 12-bit angles and a filtered finite difference, one
//! period before the command applies; the observer runs the nominal model
//! under the commanded torques, corrects it with the angles and predicts
//! one period ahead (see [`Observer`] for why the raw measurement fails).
//!
//! **Rate-dependent settings** ([`DriveOptions`], docs/scenario.md, drive
//! section):
//!
//! - *OSMC boundary layer.* The simulator's default bandwidth `lambda =
//!   500 rad/s` was chosen for its 1 kHz loop (`lambda T = 0.5`); at the
//!   drive loop's default 200 Hz it is `lambda T = 2.5` and the sampled
//!   correction overshoots every period. The drive loop's default is therefore
//!   `lambda = DEFAULT_LAMBDA_T / T` ([`LambdaChoice::PerPeriod`]); the
//!   configuration's value is used with [`LambdaChoice::Config`].
//! - *SDRE.* With the paper's weights (Table IV) the SDRE closed loop has
//!   poles to -1.2e5 rad/s and diverges under any zero-order hold at a
//!   serial-link rate. [`PathController::new`] checks the fastest pole at
//!   the path's start against the loop rate and refuses the controller with
//!   [`DlccError::UnstableAtRate`] unless `|p| T` is below
//!   [`MAX_POLE_PERIOD`]. The weights are not changed behind the user's
//!   back: other weights are configuration keys (`[controller] r`, `q`).
//!
//! **The loop model.** [`simulate_loop`] runs a [`TorqueController`]
//! against the emulator's plant ([`due_link::plant::Plant`]) exactly as
//! the drive loop and the emulator do, but in simulated time with ideal
//! timing: the ADC sampled at each deadline through the calibration, the
//! drive loop's velocity filter on the sample times, eq (52) clipping and
//! the motor model, one period between measurement and command. Its
//! [`LoopModel`] switches the quantisation, the velocity estimate and the
//! delay, for the diagnosis in docs/scenario.md.

use std::error::Error;

use due_link::calibration::Calibration;
use due_link::drive::{TorqueController, VelocityFilter};
use due_link::motor::MotorModel;
use due_link::plant::Plant;
use nalgebra::Vector3;
use osmc::nominal::NominalModel;
use osmc::{Controller, Joints, Reference, Settings, State, StepOutput, Switching};
use scout_dyn::{Data, Robot};

use crate::error::{invalid, DlccError, Result};
use crate::path::JointReference;
use crate::scenario::{ControllerKind, Scenario};

/// Seconds to move from wherever the robot is to the path's start posture
/// (a quintic joint-space move, at rest at both ends) before the path begins.
pub const HOMING_TIME: f64 = 2.0;

/// Default `lambda T` of the OSMC boundary layer in the drive loop.
///
/// The simulator's `lambda = 500 rad/s` is `lambda T = 0.5` at its 1 kHz
/// loop; the drive loop keeps that `lambda T` at every rate (100 rad/s at
/// 200 Hz, where 500 rad/s would be `lambda T = 2.5` and the sampled
/// correction overshoots every period). Measured on the Z path with the
/// observer (docs/scenario.md): 0.27 mm at 200 Hz against 5.1 mm with
/// 500 rad/s.
pub const DEFAULT_LAMBDA_T: f64 = 0.5;

/// The largest `|p| T` (fastest closed-loop pole times the period) accepted
/// for a feedback law with a zero-order hold and one period of delay: the
/// loop `x_{k+1} = x_k + p T x_{k-1}` is stable for `|p| T < 1`.
pub const MAX_POLE_PERIOD: f64 = 1.0;

/// Default `|p| T` the [`SdreWeights::RateLimited`] weights aim at.
pub const DEFAULT_SDRE_POLE_PERIOD: f64 = 0.3;

/// Path times (s) at which the SDRE's fastest pole is checked: the start,
/// the corners, the end and every half second between.
const POLE_CHECK_STEP: f64 = 0.5;

/// The SDRE weights in the drive loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SdreWeights {
    /// The configuration's `R`, `Q` (Table IV by default); refused at any
    /// rate they are too stiff for.
    Configured,
    /// The configuration's `Q` with `R` scaled up by the factor that puts
    /// the fastest closed-loop pole on the path at `|p| T = pole_period`
    /// (default [`DEFAULT_SDRE_POLE_PERIOD`]): *not* the paper's weights,
    /// a named alternative that lets the SDRE run at a serial-link rate.
    RateLimited {
        /// Target `|p| T`, in (0, 1).
        pole_period: f64,
    },
}

/// The state the adaptor gives the controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Estimator {
    /// The drive loop's measurement as it comes: the quantised angles and
    /// the filtered finite-difference speed, one period old when the
    /// command applies.
    Measured,
    /// A model-based observer (see [`Observer`]): the nominal model driven
    /// by the torques commanded, corrected by the measured angles with the
    /// gains `alpha` (angle) and `beta` (speed, per period), and predicted
    /// one period ahead to when the command applies.
    Observer {
        /// Angle correction per sample, in (0, 1].
        alpha: f64,
        /// Speed correction per sample (times the angle innovation / T), in (0, 2).
        beta: f64,
    },
}

impl Default for Estimator {
    /// The observer with `alpha = 0.3`, `beta = 0.05` (a critically damped
    /// innovation loop of about `0.05 / T` rad/s: 10 rad/s at 200 Hz).
    fn default() -> Self {
        Estimator::Observer {
            alpha: 0.3,
            beta: 0.05,
        }
    }
}

/// The drive adaptor's state observer.
///
/// Per step `k` (period `T`), with the angles `q_k` measured at `t_k`:
///
/// 1. correct the prediction for `t_k`: `e = q_k - q^-`,
///    `q^ = q^- + alpha e`, `qd^ = qd^- + (beta / T) e`;
/// 2. predict to `t_{k+1}` with the nominal model under the torque applied
///    during `[t_k, t_{k+1}]` (the one commanded at the previous step):
///    semi-implicit Euler, `qd^- = qd^ + T a`, `q^- = q^ + T qd^-`,
///    `a = M^-1 (tau - C qd - G - b(qd))` (eq 39 with the friction of
///    eq 41);
/// 3. the controller computes the command for `t_{k+1}` at the predicted
///    state (the one period of delay compensated).
///
/// Why: the 12-bit angles move one count (1.28 mrad) at a time, so at the
/// path's slow starts and stops the filtered difference is exactly zero
/// for several periods; the controllers' friction compensation (eq 51,
/// `sgn(q_dot)`) then vanishes and the OSMC correction, bounded by
/// `K_corr` from 20 % of the friction, cannot break the joint loose. The
/// model keeps the speed estimate moving with the torque.
#[derive(Debug, Clone)]
pub struct Observer {
    alpha: f64,
    beta: f64,
    period: f64,
    q: Joints,
    qd: Joints,
    /// Torque applied during the coming period.
    tau: Joints,
    started: bool,
}

impl Observer {
    /// An observer for a loop of `rate_hz`.
    pub fn new(alpha: f64, beta: f64, rate_hz: f64) -> Self {
        Self {
            alpha,
            beta,
            period: 1.0 / rate_hz,
            q: Joints::zeros(),
            qd: Joints::zeros(),
            tau: Joints::zeros(),
            started: false,
        }
    }

    /// Corrects with the angles measured now and predicts one period ahead
    /// under the torque being applied; returns the predicted state.
    pub fn update(&mut self, robot: &Robot, data: &mut Data, q: &Joints) -> Result<State> {
        if !self.started {
            // At rest where it was first seen (the drive loop arms a still arm).
            self.q = *q;
            self.qd = Joints::zeros();
            self.started = true;
        } else {
            let e = q - self.q;
            self.q += e * self.alpha;
            self.qd += e * (self.beta / self.period);
        }
        robot.update(data, self.q.as_slice(), self.qd.as_slice())?;
        let mut qdd = [0.0; 6];
        robot.forward_dynamics(data, self.tau.as_slice(), &mut qdd)?;
        let qdd = Joints::from_column_slice(&qdd);
        self.qd += qdd * self.period;
        self.q += self.qd * self.period;
        Ok(State {
            q: self.q,
            qd: self.qd,
        })
    }

    /// The torque commanded for the next period (what the plant will feel).
    pub fn commanded(&mut self, tau: &Joints) {
        self.tau = *tau;
    }
}

/// The OSMC boundary-layer bandwidth in the drive loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LambdaChoice {
    /// `lambda = lambda_t * rate`: a fixed fraction of the sample rate
    /// (default [`DEFAULT_LAMBDA_T`]).
    PerPeriod(f64),
    /// The configuration's `[controller] lambda` (500 rad/s by default,
    /// made for the simulator's 1 kHz loop).
    Config,
    /// This bandwidth, rad/s.
    Fixed(f64),
}

/// Settings of the drive-loop adaptor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveOptions {
    /// Loop rate, hertz (the drive loop's `rate_hz`).
    pub rate_hz: f64,
    /// Payload the controller assumes, kg.
    pub payload: f64,
    /// OSMC boundary-layer bandwidth (ignored unless the configuration
    /// asks for `switching = "boundary_layer"`).
    pub lambda: LambdaChoice,
    /// SDRE weights.
    pub sdre_weights: SdreWeights,
    /// The state the controller is given.
    pub estimator: Estimator,
    /// Refuse a controller whose closed loop is too fast for the rate
    /// (the SDRE check, see the module documentation). `false` runs it
    /// anyway (for showing what happens).
    pub check_stability: bool,
}

impl Default for DriveOptions {
    fn default() -> Self {
        Self {
            rate_hz: 200.0,
            payload: 0.0,
            lambda: LambdaChoice::PerPeriod(DEFAULT_LAMBDA_T),
            sdre_weights: SdreWeights::Configured,
            estimator: Estimator::default(),
            check_stability: true,
        }
    }
}

impl DriveOptions {
    /// The bandwidth used for a configured `lambda`.
    pub fn lambda_for(&self, configured: f64) -> f64 {
        match self.lambda {
            LambdaChoice::PerPeriod(x) => x * self.rate_hz,
            LambdaChoice::Config => configured,
            LambdaChoice::Fixed(l) => l,
        }
    }

    fn validate(&self) -> Result<()> {
        if !(self.rate_hz.is_finite() && self.rate_hz > 0.0) {
            return Err(invalid("drive rate", "finite and > 0 Hz", self.rate_hz));
        }
        if !(self.payload.is_finite() && self.payload >= 0.0) {
            return Err(invalid("payload", "a mass in kg >= 0", self.payload));
        }
        let l = match self.lambda {
            LambdaChoice::PerPeriod(x) => x,
            LambdaChoice::Fixed(l) => l,
            LambdaChoice::Config => 1.0,
        };
        if !(l.is_finite() && l > 0.0) {
            return Err(invalid("drive lambda", "finite and > 0", l));
        }
        if let Estimator::Observer { alpha, beta } = self.estimator {
            if !(alpha.is_finite() && alpha > 0.0 && alpha <= 1.0) {
                return Err(invalid("observer alpha", "in (0, 1]", alpha));
            }
            if !(beta.is_finite() && beta > 0.0 && beta < 2.0) {
                return Err(invalid("observer beta", "in (0, 2)", beta));
            }
        }
        if let SdreWeights::RateLimited { pole_period } = self.sdre_weights {
            if !(pole_period.is_finite() && pole_period > 0.0 && pole_period < MAX_POLE_PERIOD) {
                return Err(invalid("sdre pole_period", "in (0, 1)", pole_period));
            }
        }
        Ok(())
    }
}

/// Fastest closed-loop pole (largest `|Re p|`, rad/s) of the SDRE loop
/// `A - B R^-1 B^T K` at posture `q` at rest, with the weights of
/// `settings`.
pub fn sdre_fastest_pole(robot: &Robot, settings: &Settings, q: &Joints) -> Result<f64> {
    let map = |e: &dyn std::fmt::Display| invalid("controller", "valid controller settings", e);
    let mut model = NominalModel::new(
        robot.clone(),
        &settings.R,
        &settings.load_weights,
        settings.payload_mass,
    )
    .map_err(|e| map(&e))?;
    let state = State {
        q: *q,
        qd: Joints::zeros(),
    };
    model
        .evaluate(&state, &Reference::default())
        .map_err(|e| map(&e))?;
    let n = &model.step;
    let sol = sdre::care(&n.A, &n.B, &settings.Q, &settings.R).map_err(|e| map(&e))?;
    let acl = n.A - n.S * sol.K;
    // The largest eigenvalue of -A_cl by sdre's own real Schur form (bounded
    // iteration, with the shifts that converge at the clustered slow poles).
    sdre::max_real_eigenvalue(&(-acl)).map_err(|e| {
        invalid(
            "controller",
            "weights whose SDRE closed loop has computable poles",
            e,
        )
    })
}

/// The fastest SDRE closed-loop pole (rad/s) over the path (sampled at
/// the start, every [`POLE_CHECK_STEP`] and at the rest points), with the
/// weights of `settings`.
pub fn sdre_fastest_pole_on_path(scenario: &Scenario, settings: &Settings) -> Result<f64> {
    let total = scenario.reference.path().duration();
    let n = (total / POLE_CHECK_STEP).ceil().max(1.0) as usize;
    let mut times: Vec<f64> = (0..=n).map(|k| total * k as f64 / n as f64).collect();
    times.extend(
        scenario
            .reference
            .path()
            .rest_points()
            .iter()
            .map(|(t, _)| *t),
    );
    let mut fastest = 0.0f64;
    for t in times {
        let q = scenario.reference.at(t)?.q;
        fastest = fastest.max(sdre_fastest_pole(&scenario.robot, settings, &q)?);
    }
    Ok(fastest)
}

/// `settings` with `R` scaled so that the fastest SDRE pole on the path is
/// at `pole_period * rate_hz` (within 10 %); returns them and the scale.
pub fn rate_limited_sdre_weights(
    scenario: &Scenario,
    settings: &Settings,
    rate_hz: f64,
    pole_period: f64,
) -> Result<(Settings, f64)> {
    let target = pole_period * rate_hz;
    let mut scale = 1.0f64;
    let mut s = settings.clone();
    // The fast poles go as sqrt(q_velocity / r) / inertia: as scale^-1/2,
    // nearly; a few fixed-point steps land within 10 %.
    for _ in 0..8 {
        s.R = settings.R * scale;
        let pole = sdre_fastest_pole_on_path(scenario, &s)?;
        let ratio = pole / target;
        if (0.9..=1.0).contains(&ratio) {
            return Ok((s, scale));
        }
        scale *= (ratio / 0.95).powi(2).max(1e-3);
    }
    s.R = settings.R * scale;
    let pole = sdre_fastest_pole_on_path(scenario, &s)?;
    if pole / rate_hz >= MAX_POLE_PERIOD {
        return Err(DlccError::UnstableAtRate {
            controller: "sdre",
            pole,
            rate: rate_hz,
            needed: pole / MAX_POLE_PERIOD,
        });
    }
    Ok((s, scale))
}

fn quintic(s: f64) -> (f64, f64, f64) {
    let s = s.clamp(0.0, 1.0);
    (
        10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5),
        30.0 * s.powi(2) - 60.0 * s.powi(3) + 30.0 * s.powi(4),
        60.0 * s - 180.0 * s.powi(2) + 120.0 * s.powi(3),
    )
}

/// The osmc controller behind the drive loop's interface: a homing move,
/// then the configured path (see the module documentation).
pub struct PathController {
    controller: Box<dyn Controller>,
    kind: ControllerKind,
    reference: JointReference,
    data: Data,
    start: Joints,
    home_from: Option<Joints>,
    out: StepOutput,
    lambda: Option<f64>,
    r_scale: Option<f64>,
    observer: Option<Observer>,
    /// Back-EMF slope `tau_stall / w_nl` of each motor (N m s/rad).
    back_emf: Joints,
    /// Per step: the reference and the controller output (for the recording).
    log: Vec<(Reference, StepOutput)>,
}

impl std::fmt::Debug for PathController {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PathController")
            .field("controller", &self.kind.name())
            .field("start", &self.start)
            .field("home_from", &self.home_from)
            .field("lambda", &self.lambda)
            .field("r_scale", &self.r_scale)
            .field("steps", &self.log.len())
            .finish_non_exhaustive()
    }
}

impl PathController {
    /// The adaptor for `kind` on `scenario`'s path at `options.rate_hz`.
    ///
    /// Fails with [`DlccError::UnstableAtRate`] for a controller whose
    /// closed loop is too fast for the rate (the SDRE with Table IV's
    /// weights at any serial-link rate), unless
    /// `options.check_stability` is off.
    pub fn new(scenario: &Scenario, kind: ControllerKind, options: &DriveOptions) -> Result<Self> {
        options.validate()?;
        let start = scenario.reference.at(0.0)?.q;
        let mut settings = Settings {
            payload_mass: options.payload,
            ..scenario.settings.clone()
        };
        let mut lambda = None;
        let mut r_scale = None;
        if let Switching::BoundaryLayer { lambda: l } = settings.switching {
            let l = options.lambda_for(l);
            settings.switching = Switching::BoundaryLayer { lambda: l };
            lambda = Some(l);
        }
        let map = |e| invalid("controller", "valid controller settings", e);
        let controller: Box<dyn Controller> = match kind {
            ControllerKind::Osmc => {
                Box::new(osmc::Osmc::new(scenario.robot.clone(), &settings).map_err(map)?)
            }
            ControllerKind::Sdre => {
                if let SdreWeights::RateLimited { pole_period } = options.sdre_weights {
                    let (s, scale) = rate_limited_sdre_weights(
                        scenario,
                        &settings,
                        options.rate_hz,
                        pole_period,
                    )?;
                    settings = s;
                    r_scale = Some(scale);
                }
                if options.check_stability {
                    let pole = sdre_fastest_pole_on_path(scenario, &settings)?;
                    let pole_period = pole / options.rate_hz;
                    if pole_period >= MAX_POLE_PERIOD {
                        return Err(DlccError::UnstableAtRate {
                            controller: kind.name(),
                            pole,
                            rate: options.rate_hz,
                            needed: pole / MAX_POLE_PERIOD,
                        });
                    }
                }
                Box::new(osmc::Sdre::new(scenario.robot.clone(), &settings).map_err(map)?)
            }
        };
        Ok(Self {
            controller,
            kind,
            reference: scenario.reference.clone(),
            data: scenario.robot.data(),
            start,
            home_from: None,
            out: StepOutput::default(),
            lambda,
            r_scale,
            observer: match options.estimator {
                Estimator::Measured => None,
                Estimator::Observer { alpha, beta } => {
                    Some(Observer::new(alpha, beta, options.rate_hz))
                }
            },
            back_emf: Joints::from_fn(|j, _| {
                scenario
                    .robot
                    .actuators
                    .get(j)
                    .map_or(0.0, |a| a.stall_torque / a.no_load_speed)
            }),
            log: Vec::new(),
        })
    }

    /// How long a whole run lasts: the homing move and the path, s.
    pub fn duration(&self) -> f64 {
        HOMING_TIME + self.reference.path().duration()
    }

    /// The OSMC boundary-layer bandwidth in use (rad/s), if any.
    pub fn lambda(&self) -> Option<f64> {
        self.lambda
    }

    /// The factor `R` was scaled by ([`SdreWeights::RateLimited`]), if any.
    pub fn r_scale(&self) -> Option<f64> {
        self.r_scale
    }

    /// The controller's name.
    pub fn name(&self) -> &'static str {
        self.kind.name()
    }

    /// Per step: the reference and the controller output.
    pub fn log(&self) -> &[(Reference, StepOutput)] {
        &self.log
    }

    /// The path's start posture (where the homing move ends).
    pub fn start(&self) -> &Joints {
        &self.start
    }

    /// The joint reference at loop time `t` for a run whose first measured
    /// posture was `from`.
    pub fn reference_at(&mut self, t: f64, from: &Joints) -> Result<Reference> {
        if t < HOMING_TIME {
            let (s, ds, dds) = quintic(t / HOMING_TIME);
            let d = self.start - from;
            let mut r = self.reference.at_with(0.0, &mut self.data)?;
            r.q = from + d * s;
            r.qd = d * (ds / HOMING_TIME);
            r.qdd = d * (dds / (HOMING_TIME * HOMING_TIME));
            r.object_acceleration = Vector3::zeros();
            return Ok(r);
        }
        let tp = (t - HOMING_TIME).min(self.reference.path().duration());
        self.reference.at_with(tp, &mut self.data)
    }

    /// The posture the homing move started from (the first one measured).
    pub fn home_from(&self) -> Option<&Joints> {
        self.home_from.as_ref()
    }
}

impl TorqueController for PathController {
    fn torques(
        &mut self,
        t: f64,
        q: &[f64; 6],
        qd: &[f64; 6],
        out: &mut [f64; 6],
    ) -> std::result::Result<(), Box<dyn Error + Send + Sync>> {
        let measured = State {
            q: Joints::from_column_slice(q),
            qd: Joints::from_column_slice(qd),
        };
        let from = *self.home_from.get_or_insert(measured.q);
        let state = match &mut self.observer {
            Some(o) => o.update(self.reference.robot(), &mut self.data, &measured.q)?,
            None => measured,
        };
        let r = self.reference_at(t, &from)?;
        // The controller runs on path time, as in the simulator: a
        // finite-horizon gain's `final_time` is the path's end, not the
        // end of the homing move's first `final_time` seconds.
        self.controller
            .step(t - HOMING_TIME, &state, &r, &mut self.out)?;
        let mut tau = self.out.torque;
        if let Some(o) = &mut self.observer {
            o.commanded(&tau);
            // The drive loop turns torques into duties with its own
            // (filtered) speed: `d = tau / tau_stall + qd / w_nl`. Shift the
            // torque so that the back-EMF feed-forward uses the observer's
            // speed instead: the motor then delivers `out.torque` at the
            // observed speed.
            tau += self.back_emf.component_mul(&(state.qd - measured.qd));
        }
        out.copy_from_slice(tau.as_slice());
        self.log.push((r, self.out));
        Ok(())
    }
}

/// The velocity the loop model feeds the controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum VelocitySource {
    /// The drive loop's filtered finite difference with this cut-off, Hz.
    Filter(f64),
    /// The plant's true speed at the sample (diagnosis only).
    Plant,
}

/// What the loop model reproduces of the drive loop ([`simulate_loop`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopModel {
    /// Loop rate, Hz.
    pub rate_hz: f64,
    /// Read the angles through the ADC calibration (12-bit counts) as the
    /// emulator does; `false` gives the controller the plant's angles.
    pub quantise: bool,
    /// The velocity estimate.
    pub velocity: VelocitySource,
    /// Periods between the measurement and the command it produces
    /// applying (1 in the drive loop; 0 applies it at once, diagnosis only).
    pub delay: usize,
    /// Plant integration step, s (the emulator's default 0.1 ms).
    pub plant_step: f64,
}

impl LoopModel {
    /// The drive loop as it is at `rate_hz` (quantised, 25 Hz filter, one
    /// period of delay).
    pub fn drive(rate_hz: f64) -> Self {
        Self {
            rate_hz,
            quantise: true,
            velocity: VelocitySource::Filter(25.0),
            delay: 1,
            plant_step: due_link::plant::DEFAULT_PLANT_STEP,
        }
    }
}

/// One step of [`simulate_loop`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopSample {
    /// Deadline, s.
    pub t: f64,
    /// Angles the controller saw (quantised if the model quantises), rad.
    pub q: [f64; 6],
    /// Speeds the controller saw, rad/s.
    pub qd: [f64; 6],
    /// The plant's true angles at the sample, rad.
    pub q_true: [f64; 6],
    /// Torques commanded (after eq 52 clipping), N m.
    pub tau: [f64; 6],
}

/// Runs `ctrl` for `steps` periods against a plant of `robot` starting at
/// rest at `q0`, as the drive loop does over the emulator but in simulated
/// time with ideal timing (see the module documentation).
pub fn simulate_loop(
    ctrl: &mut dyn TorqueController,
    robot: &Robot,
    q0: [f64; 6],
    model: &LoopModel,
    calibration: &Calibration,
    steps: usize,
) -> std::result::Result<Vec<LoopSample>, Box<dyn Error + Send + Sync>> {
    let motor = MotorModel::new(&robot.actuators)?;
    let mut plant = Plant::new(robot.clone(), q0, model.plant_step)?;
    let mut filter = match model.velocity {
        VelocitySource::Filter(fc) => Some(VelocityFilter::new(fc)),
        VelocitySource::Plant => None,
    };
    let period = 1.0 / model.rate_hz;
    let measure = |plant: &Plant| -> std::result::Result<[f64; 6], Box<dyn Error + Send + Sync>> {
        if model.quantise {
            let (adc, _) = calibration.counts_saturating(&plant.q());
            Ok(calibration.angles(&adc)?)
        } else {
            Ok(plant.q())
        }
    };
    let command = |ctrl: &mut dyn TorqueController,
                   t: f64,
                   q: &[f64; 6],
                   qd: &[f64; 6]|
     -> std::result::Result<([i16; 6], [f64; 6]), Box<dyn Error + Send + Sync>> {
        let mut tau = [0.0; 6];
        ctrl.torques(t, q, qd, &mut tau)?;
        if tau.iter().any(|v| !v.is_finite()) {
            return Err(format!("non-finite torque {tau:?} at t = {t} s").into());
        }
        robot.clip_torques(&mut tau, qd)?;
        Ok((motor.duties(&tau, qd)?.0, tau))
    };
    let mut out = Vec::with_capacity(steps);
    let mut queue = std::collections::VecDeque::new();
    if model.delay > 0 {
        // The command computed from the Arm's telemetry, before step 0.
        let q = measure(&plant)?;
        let (first, _) = command(ctrl, 0.0, &q, &[0.0; 6])?;
        queue.extend(std::iter::repeat_n(first, model.delay));
    }
    for k in 0..steps {
        let t = k as f64 * period;
        let q = measure(&plant)?;
        let qd = match &mut filter {
            Some(f) => {
                if k == 0 {
                    f.update(&q, 0);
                    [0.0; 6]
                } else {
                    f.update(&q, (t * 1e6).round() as u32)
                }
            }
            None => plant.qd(),
        };
        // With a delay the command is for the deadline it will be sent at.
        let t_cmd = t + period * model.delay as f64;
        let (next, tau) = command(ctrl, t_cmd, &q, &qd)?;
        out.push(LoopSample {
            t,
            q,
            qd,
            q_true: plant.q(),
            tau,
        });
        queue.push_back(next);
        let duty = queue.pop_front().unwrap_or([0; 6]);
        plant.advance_to(t + period, &duty)?;
    }
    Ok(out)
}

/// How closely a run followed its reference.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Tracking {
    /// Largest end-effector position error on the path (after the homing
    /// move), either arm, m: `E` of eq (59).
    pub max_ee_error: f64,
    /// RMS end-effector error on the path, both arms, m.
    pub rms_ee_error: f64,
    /// Largest joint-angle error against the reference over the whole run
    /// (homing and path), rad.
    pub max_joint_error: f64,
    /// Samples on the path.
    pub samples: usize,
}

/// The tracking error of the angles `q` sampled at loop times `t` against
/// the homing move from `from` and then `reference` (the reference at `t`
/// is the one the adaptor aimed at, without its one-period look-ahead).
pub fn tracking(
    reference: &JointReference,
    from: &Joints,
    samples: impl IntoIterator<Item = (f64, [f64; 6])>,
) -> Result<Tracking> {
    let robot = reference.robot();
    let mut data = robot.data();
    let start = reference.at(0.0)?.q;
    let (mut max_ee, mut sum2, mut n, mut max_j) = (0.0f64, 0.0f64, 0usize, 0.0f64);
    for (t, q) in samples {
        let q_ref = if t < HOMING_TIME {
            let (s, _, _) = quintic(t / HOMING_TIME);
            from + (start - from) * s
        } else {
            let tp = (t - HOMING_TIME).min(reference.path().duration());
            reference.at_with(tp, &mut data)?.q
        };
        for j in 0..6 {
            max_j = max_j.max((q[j] - q_ref[j]).abs());
        }
        if t >= HOMING_TIME {
            let tp = (t - HOMING_TIME).min(reference.path().duration());
            robot.update(&mut data, &q, &[0.0; 6])?;
            let targets = reference.end_effector_targets(tp);
            for (arm, target) in targets.iter().enumerate() {
                let p = robot.ee_pose(&data, arm)?.translation;
                let e = (p - target.p).norm();
                max_ee = max_ee.max(e);
                sum2 += e * e;
                n += 1;
            }
        }
    }
    Ok(Tracking {
        max_ee_error: max_ee,
        rms_ee_error: if n > 0 { (sum2 / n as f64).sqrt() } else { 0.0 },
        max_joint_error: max_j,
        samples: n / 2,
    })
}
