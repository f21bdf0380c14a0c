//! The crate's error type.

use dlcc::DlccError;
use due_link::calibration::CalibrationError;
use due_link::emulator_plant::EmulatorPlantError;
use due_link::motor::MotorError;
use due_link::JOINTS;
use scout_dyn::ModelError;
use thiserror::Error;

/// What can go wrong in the drive adaptor and the loop model. A wrapped
/// error is the variant's source (not repeated in its message), so a
/// report of the chain prints each cause once.
#[derive(Debug, Error)]
pub enum PathDriveError {
    /// A drive option outside its range ([`crate::DriveOptions`]).
    #[error("{name} must be {requirement} (got {value})")]
    InvalidOption {
        /// The option.
        name: &'static str,
        /// What it must satisfy.
        requirement: &'static str,
        /// The value given.
        value: f64,
    },
    /// A controller whose closed loop is too fast for the loop's rate
    /// (docs/scenario.md, drive section).
    #[error(
        "the {controller} closed loop has a pole at -{pole:.3e} rad/s, too fast for a {rate} Hz \
         loop with a zero-order hold and one period of delay (|p| T = {:.3e} >= 1): it would \
         diverge. It needs a loop of at least {needed:.3e} Hz, or weights giving slower poles \
         ([controller] r, q); the paper's Table IV weights are not changed silently",
        pole / rate
    )]
    UnstableAtRate {
        /// The controller's name.
        controller: &'static str,
        /// Its fastest closed-loop pole, |Re p| (rad/s).
        pole: f64,
        /// The loop rate asked for (Hz).
        rate: f64,
        /// The rate it would need (Hz).
        needed: f64,
    },
    /// A run (homing move and path) of more steps at the rate than one run
    /// may record.
    #[error(
        "a run of {duration} s (homing and path) at {rate_hz} Hz takes {steps} steps, more than \
         the {max} a run may record (dlcc::limits::MAX_RECORDED_SAMPLES): shorten the path or \
         lower the rate"
    )]
    RunTooLong {
        /// Homing move and path, s.
        duration: f64,
        /// The loop rate, Hz.
        rate_hz: f64,
        /// Controller steps the run takes.
        steps: f64,
        /// The bound.
        max: f64,
    },
    /// More controller steps than the run takes
    /// ([`crate::PathController::capacity`]): the loop was run for longer
    /// than the adaptor's duration.
    #[error(
        "{steps} controller steps asked of a run that has {capacity} left (its duration times \
         its rate): run the loop for at most the adaptor's duration at its rate"
    )]
    StepsBeyondRun {
        /// Steps asked for.
        steps: usize,
        /// Steps the run has left.
        capacity: usize,
    },
    /// The controller refuses its settings (or the SDRE's nominal model for
    /// the pole check does).
    #[error("the {controller} controller refuses its settings")]
    Settings {
        /// The controller's name.
        controller: &'static str,
        /// What the controller said.
        #[source]
        source: osmc::ControlError,
    },
    /// The SDRE closed loop's poles cannot be computed with these weights.
    #[error("the SDRE closed loop's poles cannot be computed with these weights")]
    Poles {
        /// What the solver said.
        #[source]
        source: sdre::SdreError,
    },
    /// A controller step failed.
    #[error("the {controller} controller failed at path time {t:.4} s")]
    Control {
        /// The controller's name.
        controller: &'static str,
        /// Path time (s): loop time less the homing move.
        t: f64,
        /// What the controller said.
        #[source]
        source: osmc::ControlError,
    },
    /// The loop model's controller gave a torque that is not finite.
    #[error("the controller gave a non-finite torque {torque:?} at t = {t} s")]
    NonFiniteTorque {
        /// Loop time (s).
        t: f64,
        /// The torques, N m.
        torque: [f64; JOINTS],
    },
    /// The path's reference (inverse kinematics, singular arm, ...).
    #[error(transparent)]
    Path(#[from] DlccError),
    /// The robot model (observer, clipping, tracking).
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The loop model's emulator plant.
    #[error(transparent)]
    Plant(#[from] EmulatorPlantError),
    /// The loop model's motor model.
    #[error(transparent)]
    Motor(#[from] MotorError),
    /// The loop model's ADC calibration.
    #[error(transparent)]
    Calibration(#[from] CalibrationError),
}

/// Shorthand for results of this crate.
pub type Result<T, E = PathDriveError> = std::result::Result<T, E>;
