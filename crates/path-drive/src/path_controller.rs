//! [`PathController`]: the osmc controller behind the drive loop's
//! [`TorqueController`] interface, a homing move and then the configured
//! path (see the crate documentation).

use dlcc::limits::MAX_RECORDED_SAMPLES;
use dlcc::path::JointReference;
use dlcc::scenario::{ControllerKind, Scenario};
use due_link::drive_loop::TorqueController;
use due_link::JOINTS;
use nalgebra::Vector3;
use osmc::{Controller, Joints, Reference, State, StepOutput, Switching};
use scout_dyn::Data;

/// What the drive loop is, for the error on a robot of another layout: the
/// Due's firmware drives the Scout's six joints.
pub const DRIVE_LOOP: &str = "`cooparm drive` (the Due's firmware)";

use crate::error::{PathDriveError, Result};
use crate::homing::{homing_move, HOMING_TIME};
use crate::observer::Observer;
use crate::options::{DriveOptions, Estimator, SdreWeights};
use crate::sdre_poles::{check_pole, rate_limited_sdre_weights, sdre_fastest_pole_on_path};

// The serial link carries the joints of the fixed-size Scout controllers
// the drive loop runs: one size, checked when this crate is compiled.
const _: () = assert!(
    JOINTS == osmc::DOF,
    "due_link::JOINTS must equal the Scout controllers' osmc::DOF"
);

/// The most controller steps a run of `duration` seconds at `rate_hz` takes
/// in the drive loop: one per period, `ceil(duration rate)`; one more for
/// the deadline that the loop's rounding of the period to nanoseconds may
/// let in before the end; and the command computed from the arming
/// telemetry before the first deadline.
fn run_steps(duration: f64, rate_hz: f64) -> f64 {
    (duration * rate_hz).ceil() + 2.0
}

/// The osmc controller behind the drive loop's interface: a homing move,
/// then the configured path (see the crate documentation).
pub struct PathController {
    controller: Box<dyn Controller>,
    kind: ControllerKind,
    reference: JointReference,
    /// The path's reference at every period of the run: `path[k]` at loop
    /// time `k T`, path time `k T - HOMING_TIME` clamped to the path.
    /// Tabulated before the run, so that a step solves no inverse
    /// kinematics (which allocates).
    path: Vec<Reference>,
    rate_hz: f64,
    data: Data,
    start: Joints,
    home_from: Option<Joints>,
    out: StepOutput,
    lambda: Option<f64>,
    r_scale: Option<f64>,
    observer: Option<Observer>,
    /// Back-EMF slope `tau_stall / w_nl` of each motor (N m s/rad).
    back_emf: Joints,
    /// Per step: the reference and the controller output (for the
    /// recording), allocated for the whole run before it starts.
    log: Vec<(Reference, StepOutput)>,
    /// Steps the run may take ([`run_steps`]); `log` holds as many.
    capacity: usize,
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
            .field("capacity", &self.capacity)
            .finish_non_exhaustive()
    }
}

impl PathController {
    /// The adaptor for `kind` on `scenario`'s path at `options.rate_hz`.
    ///
    /// Fails with [`PathDriveError::UnstableAtRate`] for a controller whose
    /// closed loop is too fast for the rate (the SDRE with Table IV's
    /// weights at any serial-link rate), unless
    /// `options.check_stability` is off; with
    /// [`PathDriveError::RunTooLong`] for a run (homing and path at the
    /// rate) of more steps than
    /// [`MAX_RECORDED_SAMPLES`](dlcc::limits::MAX_RECORDED_SAMPLES).
    pub fn new(scenario: &Scenario, kind: ControllerKind, options: &DriveOptions) -> Result<Self> {
        options.validate()?;
        let reference = scenario.scout_reference(DRIVE_LOOP)?;
        let duration = HOMING_TIME + reference.path().duration();
        let steps = run_steps(duration, options.rate_hz);
        if steps > MAX_RECORDED_SAMPLES {
            return Err(PathDriveError::RunTooLong {
                duration,
                rate_hz: options.rate_hz,
                steps,
                max: MAX_RECORDED_SAMPLES,
            });
        }
        let capacity = steps as usize;
        let mut data = scenario.robot.data();
        let path_end = reference.path().duration();
        let path = (0..capacity)
            .map(|k| {
                let tp = (k as f64 / options.rate_hz - HOMING_TIME).clamp(0.0, path_end);
                reference.at_with(tp, &mut data)
            })
            .collect::<dlcc::Result<Vec<Reference>>>()?;
        let start = path.first().map_or(Joints::zeros(), |r| r.q);
        let mut settings = osmc::Settings {
            payload_mass: options.payload,
            ..scenario.scout_settings(DRIVE_LOOP)?
        };
        if let osmc::Design::Discrete { .. } = settings.design {
            // Designed for the period this loop holds each torque over.
            settings.design = osmc::Design::Discrete {
                period: 1.0 / options.rate_hz,
            };
        }
        if options.payload == 0.0 {
            // Grippers that hold nothing transmit no internal force.
            settings.load_split = scout_dyn::LoadSplit::Equal;
        }
        let mut lambda = None;
        let mut r_scale = None;
        if let Switching::BoundaryLayer { lambda: l } = settings.switching {
            let l = options.lambda_for(l);
            settings.switching = Switching::BoundaryLayer { lambda: l };
            lambda = Some(l);
        }
        let refused = |source| PathDriveError::Settings {
            controller: kind.name(),
            source,
        };
        let controller: Box<dyn Controller> = match kind {
            ControllerKind::Osmc => {
                Box::new(osmc::Osmc::new(scenario.robot.clone(), &settings).map_err(refused)?)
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
                    check_pole(kind.name(), pole, options.rate_hz)?;
                }
                Box::new(osmc::Sdre::new(scenario.robot.clone(), &settings).map_err(refused)?)
            }
        };
        Ok(Self {
            controller,
            kind,
            reference: reference.clone(),
            path,
            rate_hz: options.rate_hz,
            data,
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
            log: Vec::with_capacity(capacity),
            capacity,
        })
    }

    /// How long a whole run lasts: the homing move and the path, s.
    pub fn duration(&self) -> f64 {
        HOMING_TIME + self.reference.path().duration()
    }

    /// The most steps (calls of [`TorqueController::torques`]) the run
    /// takes in a drive loop of [`duration`](Self::duration) at the rate;
    /// the log holds that many, and a step beyond them is refused with
    /// [`PathDriveError::StepsBeyondRun`].
    pub fn capacity(&self) -> usize {
        self.capacity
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
    /// posture was `from`: the homing move at `t`, then the path's reference
    /// at the loop period nearest to `t` (the drive loop calls at whole
    /// periods).
    pub fn reference_at(&self, t: f64, from: &Joints) -> Reference {
        // NaN and negative times map to period 0 (`as` saturates).
        let k = ((t * self.rate_hz).round() as usize).min(self.path.len().saturating_sub(1));
        let mut r = self.path.get(k).copied().unwrap_or_default();
        if t < HOMING_TIME {
            (r.q, r.qd, r.qdd) = homing_move(t, from, &self.start);
            r.object_acceleration = Vector3::zeros();
        }
        r
    }

    /// The posture the homing move started from (the first one measured).
    pub fn home_from(&self) -> Option<&Joints> {
        self.home_from.as_ref()
    }
}

impl TorqueController for PathController {
    type Error = PathDriveError;

    fn torques(
        &mut self,
        t: f64,
        q: &[f64; JOINTS],
        qd: &[f64; JOINTS],
        out: &mut [f64; JOINTS],
    ) -> Result<()> {
        if self.log.len() >= self.capacity {
            return Err(PathDriveError::StepsBeyondRun {
                steps: self.log.len() + 1,
                capacity: self.capacity,
            });
        }
        let measured = State {
            q: Joints::from_column_slice(q),
            qd: Joints::from_column_slice(qd),
        };
        let from = *self.home_from.get_or_insert(measured.q);
        let state = match &mut self.observer {
            Some(o) => o.update(self.reference.robot(), &mut self.data, &measured.q)?,
            None => measured,
        };
        let r = self.reference_at(t, &from);
        // The controller runs on path time, as in the simulator: a
        // finite-horizon gain's `final_time` is the path's end, not the
        // end of the homing move's first `final_time` seconds.
        let t_path = t - HOMING_TIME;
        self.controller
            .step(t_path, &state, &r, &mut self.out)
            .map_err(|source| PathDriveError::Control {
                controller: self.kind.name(),
                t: t_path,
                source,
            })?;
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
