//! The crate's error type.

use thiserror::Error;

/// What can go wrong in a controller's construction or step.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ControlError {
    /// A setting is out of range; names the setting and says what is allowed.
    #[error("invalid setting {name}: {reason}")]
    InvalidSetting {
        /// The setting.
        name: &'static str,
        /// What is wrong and what would be valid.
        reason: String,
    },
    /// An input of the step (state, reference, time) is NaN or infinite.
    #[error("{name} is not finite (NaN or infinite)")]
    NonFinite {
        /// What was not finite.
        name: &'static str,
    },
    /// A vector or matrix has the wrong size for the robot's layout.
    #[error("{name} has {found} entries where the layout needs {expected}")]
    Dimension {
        /// What was mis-sized.
        name: &'static str,
        /// The size the layout needs.
        expected: usize,
        /// The size given.
        found: usize,
    },
    /// The robot model cannot be used by these controllers.
    #[error("the model cannot be controlled: {0}")]
    UnsupportedModel(String),
    /// The robot model failed (singular mass matrix, singular arm, ...).
    /// (The inner error is in the message, not chained as a source, so an
    /// error report prints it once.)
    #[error("robot model: {0}")]
    Model(scout_dyn::ModelError),
    /// The Riccati machinery failed (no stabilising solution, ...).
    #[error("gain computation: {0}")]
    Gain(sdre::SdreError),
    /// `B^T K B` of eq (14) is singular: the sliding surface cannot be held.
    #[error("B^T K B (eq 14) is singular at t = {t}: the equivalent control is undefined")]
    SingularSurface {
        /// Time of the step.
        t: f64,
    },
}

impl From<scout_dyn::ModelError> for ControlError {
    fn from(e: scout_dyn::ModelError) -> Self {
        ControlError::Model(e)
    }
}

impl From<sdre::SdreError> for ControlError {
    fn from(e: sdre::SdreError) -> Self {
        ControlError::Gain(e)
    }
}
