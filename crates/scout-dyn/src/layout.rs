//! The shape of a robot as the controllers see it: its arms (one per end
//! effector), the joints each one depends on, and the sizes of the state
//! `x = [q; q_dot]` (eq 54) and of the input `u`.

use crate::model::Robot;

/// One arm: an end effector and the joints it depends on.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ArmLayout {
    /// Name of the end-effector link.
    pub end_effector: String,
    /// The joints the end effector depends on, ascending indices into `q`
    /// (joints shared with another arm, a torso, included).
    pub joints: Vec<usize>,
}

impl ArmLayout {
    /// Number of joints the end effector depends on.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }
}

/// The layout of a robot: arms, joints and sizes, taken from its chains.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Layout {
    /// The arms in the order of the robot's end effectors.
    pub arms: Vec<ArmLayout>,
    /// Joints of the robot (length of `q`, the input size `n`).
    pub dof: usize,
    /// Whether two arms depend on a common joint (a torso): then `M(q)`
    /// couples the arms and their Riccati problems do not separate.
    pub shared_joints: bool,
}

/// Joints per arm of the Scout (eq 53).
const SCOUT_ARM_DOF: usize = 3;
/// Arms of the Scout.
const SCOUT_ARMS: usize = 2;

impl Layout {
    /// The layout of `robot`.
    pub fn of(robot: &Robot) -> Layout {
        Layout {
            arms: robot
                .chains
                .iter()
                .map(|c| ArmLayout {
                    end_effector: c.end_effector.clone(),
                    joints: c.joints.clone(),
                })
                .collect(),
            dof: robot.dof(),
            shared_joints: !robot.chains_independent(),
        }
    }

    /// Number of arms (end effectors).
    pub fn arm_count(&self) -> usize {
        self.arms.len()
    }

    /// Size of the state `x = [q; q_dot]`: `2 n`.
    pub fn states(&self) -> usize {
        2 * self.dof
    }

    /// Size of the input `u` (joint torques): `n`.
    pub fn inputs(&self) -> usize {
        self.dof
    }

    /// Joints of each arm, in arm order.
    pub fn arm_dofs(&self) -> Vec<usize> {
        self.arms.iter().map(ArmLayout::dof).collect()
    }

    /// True for the Scout's shape: two independent arms of three joints,
    /// the first arm's joints `0..3`, the second's `3..6` (eq 53).
    pub fn is_scout(&self) -> bool {
        self.dof == SCOUT_ARMS * SCOUT_ARM_DOF
            && self.arms.len() == SCOUT_ARMS
            && !self.shared_joints
            && self.arms.iter().enumerate().all(|(a, arm)| {
                arm.joints
                    .iter()
                    .copied()
                    .eq(SCOUT_ARM_DOF * a..SCOUT_ARM_DOF * (a + 1))
            })
    }

    /// Groups of joints that no arm couples: the joints of each arm when
    /// the arms share nothing and together cover every joint, else one group
    /// of all joints. `M(q)` is block diagonal over these groups.
    pub fn joint_blocks(&self) -> Vec<Vec<usize>> {
        let covered: usize = self.arms.iter().map(ArmLayout::dof).sum();
        if !self.shared_joints && covered == self.dof && !self.arms.is_empty() {
            self.arms.iter().map(|a| a.joints.clone()).collect()
        } else {
            vec![(0..self.dof).collect()]
        }
    }
}

impl Robot {
    /// The robot's [`Layout`].
    pub fn layout(&self) -> Layout {
        Layout::of(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scout_is_two_independent_three_joint_arms() {
        let l = Robot::scout().layout();
        assert!(l.is_scout());
        assert_eq!(l.arm_count(), 2);
        assert_eq!(l.arm_dofs(), vec![3, 3]);
        assert_eq!((l.states(), l.inputs()), (12, 6));
        assert!(!l.shared_joints);
        assert_eq!(l.joint_blocks(), vec![vec![0, 1, 2], vec![3, 4, 5]]);
    }

    #[test]
    fn a_single_arm_is_not_the_scout() {
        let l = Robot::scout().single_chain(0).expect("arm").layout();
        assert!(!l.is_scout());
        assert_eq!((l.arm_count(), l.states(), l.inputs()), (1, 6, 3));
        assert_eq!(l.joint_blocks(), vec![vec![0, 1, 2]]);
    }
}
