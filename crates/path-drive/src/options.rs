//! The settings of the drive-loop adaptor that depend on the loop rate
//! (docs/scenario.md, drive section): the OSMC boundary layer, the SDRE
//! weights, and the state the controller is given.

use crate::error::{PathDriveError, Result};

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
    /// A model-based observer (see [`crate::Observer`]): the nominal model
    /// driven by the torques commanded, corrected by the measured angles
    /// with the gains `alpha` (angle) and `beta` (speed, per period), and
    /// predicted one period ahead to when the command applies.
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
    /// (the SDRE check, see the crate documentation). `false` runs it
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

fn invalid(name: &'static str, requirement: &'static str, value: f64) -> PathDriveError {
    PathDriveError::InvalidOption {
        name,
        requirement,
        value,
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

    /// Checks every option against its range.
    pub(crate) fn validate(&self) -> Result<()> {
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
