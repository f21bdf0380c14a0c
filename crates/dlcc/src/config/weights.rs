//! `[controller]`'s per-joint lists sized for the loaded robot: a list of one
//! value applies to every joint (every state for `q`), a list of the full
//! length is taken as it is, and any other length is an error naming the key,
//! the robot's joint count and the accepted lengths.

use nalgebra::{DMatrix, DVector};
use scout_dyn::Robot;

use super::ControllerConfig;
use crate::error::{invalid, Result};

/// The weights and per-joint bounds of `[controller]` at the robot's sizes.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerWeights {
    /// Diagonal of R, one per joint.
    pub r: DVector<f64>,
    /// Diagonal of Q, one per state (positions, then speeds).
    pub q: DVector<f64>,
    /// Reaching rates eta of eq (23), one per joint.
    pub eta: DVector<f64>,
    /// Unmodelled torque bound per joint (N m).
    pub disturbance: DVector<f64>,
    /// The load-distribution weight Qbar of each end effector (eq 44),
    /// square of its arm's joint count.
    pub load_weights: Vec<DMatrix<f64>>,
}

/// `v` of `key` as `n` values: one value repeated, or `n` values (`what`
/// one value weights, for the error).
fn sized(key: &str, v: &[f64], n: usize, what: &str) -> Result<DVector<f64>> {
    match v {
        [x] => Ok(DVector::from_element(n, *x)),
        _ if v.len() == n => Ok(DVector::from_column_slice(v)),
        _ => Err(invalid(
            key,
            format!("1 value (for all {n}) or {n} values (one per {what})"),
            format!("{} values", v.len()),
        )),
    }
}

impl ControllerConfig {
    /// The per-joint lists at the sizes of `robot` (its joints, states and
    /// end effectors); errors name the key and the lengths it accepts.
    pub fn weights(&self, robot: &Robot) -> Result<ControllerWeights> {
        let n = robot.dof();
        let joints = "joint of the robot";
        let q = match self.q.as_slice() {
            [x] => DVector::from_element(2 * n, *x),
            v if v.len() == 2 * n => DVector::from_column_slice(v),
            v if v.len() == n => DVector::from_iterator(2 * n, v.iter().chain(v).copied()),
            v => {
                return Err(invalid(
                    "controller.q",
                    format!(
                        "1 value (for all {}), {n} values (one per joint of the robot, the same \
                         on its position and speed) or {} values (one per state: positions, \
                         then speeds)",
                        2 * n,
                        2 * n
                    ),
                    format!("{} values", v.len()),
                ))
            }
        };
        Ok(ControllerWeights {
            r: sized("controller.r", &self.r, n, joints)?,
            q,
            eta: sized("controller.eta", &self.eta, n, joints)?,
            disturbance: sized(
                "controller.bounds.disturbance",
                &self.bounds.disturbance,
                n,
                joints,
            )?,
            load_weights: self.load_weights(robot)?,
        })
    }

    /// Qbar of each end effector: `qbar`, else `qbar_right` and `qbar_left`
    /// for the first two.
    fn load_weights(&self, robot: &Robot) -> Result<Vec<DMatrix<f64>>> {
        let m = robot.chains.len();
        let defaults = ControllerConfig::default();
        let lists: Vec<(String, &Vec<f64>)> = match &self.qbar {
            Some(q) => {
                if self.qbar_right != defaults.qbar_right || self.qbar_left != defaults.qbar_left {
                    return Err(invalid(
                        "controller.qbar",
                        "set alone: qbar_right and qbar_left at their defaults (qbar gives \
                         every end effector's weight)",
                        "qbar with qbar_right or qbar_left",
                    ));
                }
                if q.len() != m {
                    return Err(invalid(
                        "controller.qbar",
                        format!("one list per end effector ({m})"),
                        format!("{} lists", q.len()),
                    ));
                }
                q.iter()
                    .enumerate()
                    .map(|(i, v)| (format!("controller.qbar[{i}]"), v))
                    .collect()
            }
            None if m > 2 => {
                return Err(invalid(
                    "controller.qbar",
                    format!(
                        "set for a robot with {m} end effectors (qbar_right and qbar_left \
                         cover two)"
                    ),
                    "unset",
                ))
            }
            None => [
                ("controller.qbar_right".to_string(), &self.qbar_right),
                ("controller.qbar_left".to_string(), &self.qbar_left),
            ]
            .into_iter()
            .take(m)
            .collect(),
        };
        lists
            .iter()
            .zip(&robot.chains)
            .map(|((key, v), chain)| {
                let what = format!("joint of the {} arm", chain.end_effector);
                sized(key, v, chain.dof(), &what).map(|d| DMatrix::from_diagonal(&d))
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::DlccError;

    fn refusal(c: &ControllerConfig, robot: &Robot) -> (String, String, String) {
        match c.weights(robot) {
            Err(DlccError::InvalidParameter {
                name,
                requirement,
                value,
            }) => (name, requirement, value),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn one_value_applies_to_every_joint_and_a_full_list_is_taken_as_it_is() {
        let scout = Robot::scout();
        let w = ControllerConfig::default()
            .weights(&scout)
            .expect("defaults");
        assert_eq!(w.r, DVector::from_element(6, 0.01));
        assert_eq!(w.q, DVector::from_element(12, 100.0));
        assert_eq!(w.eta, DVector::from_element(6, 0.1));
        assert_eq!(w.disturbance, DVector::from_element(6, 0.01));
        assert_eq!(w.load_weights, vec![DMatrix::identity(3, 3); 2]);
        let pandas = test_support::robots::two_pandas();
        let c = ControllerConfig {
            r: (1..=14).map(f64::from).collect(),
            q: (1..=28).map(f64::from).collect(),
            ..ControllerConfig::default()
        };
        let w = c.weights(&pandas).expect("pandas");
        assert_eq!(w.r[13], 14.0);
        assert_eq!(w.q.len(), 28);
        assert_eq!((w.q[0], w.q[13], w.q[14], w.q[27]), (1.0, 14.0, 15.0, 28.0));
        assert_eq!(w.eta.len(), 14);
        assert_eq!(w.load_weights, vec![DMatrix::identity(7, 7); 2]);
        // A joints-long Q weights a joint's position and speed alike.
        let c = ControllerConfig {
            q: (1..=14).map(f64::from).collect(),
            ..ControllerConfig::default()
        };
        let w = c.weights(&pandas).expect("joints-long Q");
        for j in 0..14 {
            assert_eq!((w.q[j], w.q[14 + j]), (j as f64 + 1.0, j as f64 + 1.0));
        }
        let c = ControllerConfig {
            qbar: Some(vec![vec![2.0], (1..=7).map(f64::from).collect()]),
            ..ControllerConfig::default()
        };
        let w = c.weights(&pandas).expect("qbar");
        assert_eq!(w.load_weights[0], DMatrix::identity(7, 7) * 2.0);
        assert_eq!(w.load_weights[1][(6, 6)], 7.0);
    }

    #[test]
    fn other_lengths_are_errors_naming_the_key_and_the_accepted_lengths() {
        let pandas = test_support::robots::two_pandas();
        let six = vec![1.0; 6];
        for key in ["r", "eta", "bounds.disturbance"] {
            let mut c = ControllerConfig::default();
            match key {
                "r" => c.r = six.clone(),
                "eta" => c.eta = six.clone(),
                _ => c.bounds.disturbance = six.clone(),
            }
            let (name, req, value) = refusal(&c, &pandas);
            assert_eq!(name, format!("controller.{key}"));
            assert_eq!(
                req,
                "1 value (for all 14) or 14 values (one per joint of the robot)"
            );
            assert_eq!(value, "6 values");
        }
        let c = ControllerConfig {
            q: vec![1.0; 12],
            ..ControllerConfig::default()
        };
        let (name, req, _) = refusal(&c, &pandas);
        assert_eq!(name, "controller.q");
        assert!(
            req.contains("1 value") && req.contains("14 values") && req.contains("28 values"),
            "{req}"
        );
        let c = ControllerConfig {
            qbar_left: vec![1.0; 3],
            ..ControllerConfig::default()
        };
        let (name, req, _) = refusal(&c, &pandas);
        assert_eq!(name, "controller.qbar_left");
        assert_eq!(
            req,
            "1 value (for all 7) or 7 values (one per joint of the r_panda_hand arm)"
        );
        let c = ControllerConfig {
            qbar: Some(vec![vec![1.0]; 3]),
            ..ControllerConfig::default()
        };
        let (name, req, value) = refusal(&c, &pandas);
        assert_eq!(name, "controller.qbar");
        assert!(req.contains("one list per end effector (2)"), "{req}");
        assert_eq!(value, "3 lists");
        let c = ControllerConfig {
            qbar: Some(vec![vec![1.0], vec![1.0, 2.0]]),
            ..ControllerConfig::default()
        };
        assert_eq!(refusal(&c, &pandas).0, "controller.qbar[1]");
        let c = ControllerConfig {
            qbar: Some(vec![vec![1.0]; 2]),
            qbar_right: vec![2.0],
            ..ControllerConfig::default()
        };
        assert_eq!(refusal(&c, &pandas).0, "controller.qbar");
    }

    #[test]
    fn one_gripper_takes_qbar_right_and_three_need_qbar() {
        let mut one = test_support::robots::two_pandas();
        one.chains.truncate(1);
        let c = ControllerConfig {
            qbar_right: vec![3.0],
            ..ControllerConfig::default()
        };
        let w = c.weights(&one).expect("one gripper");
        assert_eq!(w.load_weights, vec![DMatrix::identity(7, 7) * 3.0]);
        let mut three = test_support::robots::two_pandas();
        three.chains.push(three.chains[0].clone());
        let (name, req, value) = refusal(&ControllerConfig::default(), &three);
        assert_eq!(name, "controller.qbar");
        assert!(req.contains("3 end effectors"), "{req}");
        assert_eq!(value, "unset");
        let c = ControllerConfig {
            qbar: Some(vec![vec![1.0], vec![2.0], vec![3.0]]),
            ..ControllerConfig::default()
        };
        let w = c.weights(&three).expect("qbar for three");
        assert_eq!(w.load_weights[2], DMatrix::identity(7, 7) * 3.0);
    }
}
