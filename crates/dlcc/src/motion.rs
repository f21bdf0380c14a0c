//! The desired motion of a scenario, chosen by the robot's layout: the
//! Scout's closed-form joint reference ([`JointReference`]) or the
//! resolved-rate reference of any other robot ([`DynJointReference`]), both
//! a [`ReferenceSource`] for the closed loop.

use nalgebra::Vector3;
use osmc::DynReference;
use scout_dyn::{Data, Layout, Robot};

use crate::error::{DlccError, Result};
use crate::path::{JointReference, Path};
use crate::reference_source::ReferenceSource;
use crate::resolved_rate::DynJointReference;

/// A scenario's desired motion.
#[derive(Debug, Clone)]
pub enum Motion {
    /// The Scout's closed-form inverse kinematics along the path.
    Scout(JointReference),
    /// Resolved-rate inverse kinematics along the path, any layout.
    Any(DynJointReference),
}

/// What the path's survey found, whichever reference made it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurveyMargins {
    /// Smallest distance of any joint to its nearest limit (rad or m).
    pub min_limit_margin: f64,
    /// Smallest singular value of an end effector's position Jacobian (m/rad).
    pub min_singular_value: f64,
}

/// The robot's layout in words: "2 arms of 7 joints", "arms of 7 and 8
/// joints (14 in all, a shared torso)".
pub fn describe_layout(layout: &Layout) -> String {
    let dofs = layout.arm_dofs();
    let arms = match dofs.as_slice() {
        [] => "no arms".to_string(),
        [d] => format!("1 arm of {d} joints"),
        [d, rest @ ..] if rest.iter().all(|x| x == d) => {
            format!("{} arms of {d} joints", dofs.len())
        }
        _ => format!(
            "arms of {} joints",
            dofs.iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };
    match (
        layout.shared_joints,
        dofs.iter().sum::<usize>() == layout.dof,
    ) {
        (false, true) => arms,
        (true, _) => format!("{arms} ({} in all, shared between arms)", layout.dof),
        (false, false) => format!("{arms} ({} in all)", layout.dof),
    }
}

impl Motion {
    /// The path of the payload centre.
    pub fn path(&self) -> &Path {
        match self {
            Motion::Scout(r) => r.path(),
            Motion::Any(r) => r.path(),
        }
    }

    /// The grip offsets: end effector `i` is at `path(t) + grips[i]`.
    pub fn grips(&self) -> &[Vector3<f64>] {
        match self {
            Motion::Scout(r) => r.grips(),
            Motion::Any(r) => r.grips(),
        }
    }

    /// The survey's margins to the joint limits and singularities.
    pub fn margins(&self) -> SurveyMargins {
        match self {
            Motion::Scout(r) => SurveyMargins {
                min_limit_margin: r.survey().min_limit_margin,
                min_singular_value: r.survey().min_singular_value,
            },
            Motion::Any(r) => SurveyMargins {
                min_limit_margin: r.survey().min_limit_margin,
                min_singular_value: r.survey().min_singular_value,
            },
        }
    }

    /// The Scout's closed-form reference, for what runs only on the Scout's
    /// layout (`what`, e.g. "`cooparm drive` (the Due's firmware)"); for any
    /// other robot an error naming `what` and the robot's layout.
    pub fn scout(&self, what: &str) -> Result<&JointReference> {
        match self {
            Motion::Scout(r) => Ok(r),
            Motion::Any(r) => Err(DlccError::ScoutOnly {
                what: what.to_string(),
                layout: describe_layout(&r.robot().layout()),
            }),
        }
    }
}

impl ReferenceSource for Motion {
    fn robot(&self) -> &Robot {
        match self {
            Motion::Scout(r) => JointReference::robot(r),
            Motion::Any(r) => DynJointReference::robot(r),
        }
    }

    fn duration(&self) -> f64 {
        self.path().duration()
    }

    fn reference_into(&self, t: f64, data: &mut Data, out: &mut DynReference) -> Result<()> {
        match self {
            Motion::Scout(r) => r.reference_into(t, data, out),
            Motion::Any(r) => r.reference_into(t, data, out),
        }
    }

    fn targets_into(&self, t: f64, data: &mut Data, out: &mut [Vector3<f64>]) -> Result<()> {
        match self {
            Motion::Scout(r) => r.targets_into(t, data, out),
            Motion::Any(r) => r.targets_into(t, data, out),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layouts_in_words() {
        assert_eq!(
            describe_layout(&Robot::scout().layout()),
            "2 arms of 3 joints"
        );
        assert_eq!(
            describe_layout(&test_support::robots::two_pandas().layout()),
            "2 arms of 7 joints"
        );
    }
}
