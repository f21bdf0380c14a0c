//! The drive loop in simulated time with ideal timing ([`simulate_loop`]),
//! its defects switchable one at a time ([`LoopModel`]) for the diagnosis
//! in docs/scenario.md (drive section).

use std::collections::VecDeque;

use due_link::calibration::Calibration;
use due_link::drive_loop::{TorqueController, VelocityFilter};
use due_link::emulator_plant::{EmulatorPlant, DEFAULT_PLANT_STEP};
use due_link::motor::MotorModel;
use due_link::JOINTS;
use scout_dyn::Robot;

use crate::error::{PathDriveError, Result};
use crate::path_controller::PathController;

/// The velocity the loop model feeds the controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum VelocitySource {
    /// The drive loop's filtered finite difference with this cut-off, Hz.
    Filter(f64),
    /// The emulator plant's true speed at the sample (diagnosis only).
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
            plant_step: DEFAULT_PLANT_STEP,
        }
    }
}

/// One step of [`simulate_loop`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopSample {
    /// Deadline, s.
    pub t: f64,
    /// Angles the controller saw (quantised if the model quantises), rad.
    pub q: [f64; JOINTS],
    /// Speeds the controller saw, rad/s.
    pub qd: [f64; JOINTS],
    /// The plant's true angles at the sample, rad.
    pub q_true: [f64; JOINTS],
    /// Torques commanded (after eq 52 clipping), N m.
    pub tau: [f64; JOINTS],
}

/// Runs `ctrl` for `steps` periods against an emulator plant of `robot`
/// starting at rest at `q0`, as the drive loop does over the emulator but
/// in simulated time with ideal timing (see the crate documentation).
///
/// Refused before the first step with [`PathDriveError::StepsBeyondRun`]
/// if the controller calls it needs (`steps`, and the first command when
/// `model.delay > 0`) are more than `ctrl`'s run holds
/// ([`PathController::capacity`]).
pub fn simulate_loop(
    ctrl: &mut PathController,
    robot: &Robot,
    q0: [f64; JOINTS],
    model: &LoopModel,
    calibration: &Calibration,
    steps: usize,
) -> Result<Vec<LoopSample>> {
    let calls = steps.saturating_add(usize::from(model.delay > 0));
    let left = ctrl.capacity() - ctrl.log().len();
    if calls > left {
        return Err(PathDriveError::StepsBeyondRun {
            steps: calls,
            capacity: left,
        });
    }
    let motor = MotorModel::new(&robot.actuators)?;
    let mut plant = EmulatorPlant::new(robot.clone(), q0, model.plant_step)?;
    let mut filter = match model.velocity {
        VelocitySource::Filter(fc) => Some(VelocityFilter::new(fc)),
        VelocitySource::Plant => None,
    };
    let period = 1.0 / model.rate_hz;
    let measure = |plant: &EmulatorPlant| -> Result<[f64; JOINTS]> {
        if model.quantise {
            let (adc, _) = calibration.counts_saturating(&plant.q());
            Ok(calibration.angles(&adc)?)
        } else {
            Ok(plant.q())
        }
    };
    let command = |ctrl: &mut PathController,
                   t: f64,
                   q: &[f64; JOINTS],
                   qd: &[f64; JOINTS]|
     -> Result<([i16; JOINTS], [f64; JOINTS])> {
        let mut tau = [0.0; JOINTS];
        ctrl.torques(t, q, qd, &mut tau)?;
        if tau.iter().any(|v| !v.is_finite()) {
            return Err(PathDriveError::NonFiniteTorque { t, torque: tau });
        }
        robot.clip_torques(&mut tau, qd)?;
        Ok((motor.duties(&tau, qd)?.0, tau))
    };
    let mut out = Vec::with_capacity(steps);
    let mut queue = VecDeque::with_capacity(model.delay + 1);
    if model.delay > 0 {
        // The command computed from the Arm's telemetry, before step 0.
        let q = measure(&plant)?;
        let (first, _) = command(ctrl, 0.0, &q, &[0.0; JOINTS])?;
        queue.extend(std::iter::repeat_n(first, model.delay));
    }
    for k in 0..steps {
        let t = k as f64 * period;
        let q = measure(&plant)?;
        let qd = match &mut filter {
            Some(f) => {
                if k == 0 {
                    f.update(&q, 0);
                    [0.0; JOINTS]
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
        let duty = queue.pop_front().unwrap_or([0; JOINTS]);
        plant.advance_to(t + period, &duty)?;
    }
    Ok(out)
}
