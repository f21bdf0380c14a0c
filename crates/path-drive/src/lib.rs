//! # path-drive: the payload path of `dlcc` on the serial drive loop of `due-link`
//!
//! The adaptor `cooparm drive` runs (a homing move, then the configured
//! path, through an `osmc` [`Controller`](osmc::Controller)), the settings
//! it adapts to the loop rate, and an in-process model of the drive loop
//! with ideal timing. `dlcc` knows the scenario (robot, path, controllers'
//! settings) and nothing of serial ports; `due-link` runs the fixed-rate
//! loop for any [`TorqueController`](due_link::drive_loop::TorqueController);
//! this crate joins the two, so that neither the simulator nor the Python
//! bindings pull in the serial port and real-time scheduling.
//!
//! | module | job |
//! |---|---|
//! | [`homing`] | the quintic joint-space move to the path's start before the path begins |
//! | [`path_controller`] | [`PathController`], the drive loop's controller: homing, then the path's [`JointReference`](dlcc::JointReference) on path time, its per-step log preallocated for the run |
//! | [`observer`] | the model-based state [`Observer`] behind the measured angles |
//! | [`options`] | the rate-dependent settings ([`DriveOptions`]): OSMC boundary layer, SDRE weights, estimator |
//! | [`sdre_poles`] | the SDRE's fastest closed-loop pole on the path, the stability check against the rate, the rate-limited weights |
//! | [`loop_model`] | [`simulate_loop`]: the drive loop in simulated time with ideal timing, its defects switchable ([`LoopModel`]) |
//! | [`tracking`] | how closely a run followed the homing move and the path (`E` of eq 59) |
//! | [`error`] | [`PathDriveError`] |
//!
//! **The adaptor.** [`PathController`] implements the drive loop's
//! [`TorqueController`](due_link::drive_loop::TorqueController): for
//! `t < HOMING_TIME` a quintic joint-space move from the first measured
//! posture to the path's start (at rest at both ends), then the path's
//! joint reference (held at its end once it is over).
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
//!   serial-link rate. [`PathController::new`] checks the fastest pole on
//!   the path against the loop rate and refuses the controller with
//!   [`PathDriveError::UnstableAtRate`] unless `|p| T` is below
//!   [`MAX_POLE_PERIOD`]. The weights are not changed behind the user's
//!   back: other weights are configuration keys (`[controller] r`, `q`).
//!
//! **The loop model.** [`simulate_loop`] runs a [`PathController`] against
//! the emulator's plant ([`due_link::emulator_plant::EmulatorPlant`])
//! exactly as the drive loop and the emulator do, but in simulated time
//! with ideal timing: the ADC sampled at each deadline through the
//! calibration, the drive loop's velocity filter on the sample times,
//! eq (52) clipping and the motor model, one period between measurement
//! and command. Its [`LoopModel`] switches the quantisation, the velocity
//! estimate and the delay, for the diagnosis in docs/scenario.md.

pub mod error;
pub mod homing;
pub mod loop_model;
pub mod observer;
pub mod options;
pub mod path_controller;
pub mod sdre_poles;
pub mod tracking;

pub use error::{PathDriveError, Result};
pub use homing::HOMING_TIME;
pub use loop_model::{simulate_loop, LoopModel, LoopSample, VelocitySource};
pub use observer::Observer;
pub use options::{
    DriveOptions, Estimator, LambdaChoice, SdreWeights, DEFAULT_LAMBDA_T, DEFAULT_SDRE_POLE_PERIOD,
    MAX_POLE_PERIOD,
};
pub use path_controller::{PathController, DRIVE_LOOP};
pub use sdre_poles::{rate_limited_sdre_weights, sdre_fastest_pole, sdre_fastest_pole_on_path};
pub use tracking::{tracking, Tracking};
