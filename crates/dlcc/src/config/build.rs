//! From a configuration to what it describes: the path of the payload with
//! the grip offsets, the payload (the robot model: `robot.rs`).

use nalgebra::{Matrix3, Vector3};
use scout_dyn::{Elbow, Payload, Robot};

use super::{ElbowBranch, PathConfig, PathKind, PayloadConfig, StartFrame};
use crate::error::{invalid, DlccError, Result};
use crate::path::{Path, ZPath};
use crate::resolved_rate::{DynJointReference, ResolvedRateSettings};

impl From<ElbowBranch> for Elbow {
    fn from(e: ElbowBranch) -> Elbow {
        match e {
            ElbowBranch::Down => Elbow::Down,
            ElbowBranch::Up => Elbow::Up,
        }
    }
}

/// What `[path]` describes for a robot: the payload centre's path, where
/// each end effector holds the payload, and the rest posture.
#[derive(Debug, Clone, PartialEq)]
pub struct Task {
    /// The path of the payload centre (world, m).
    pub path: Path,
    /// End effector `i` holds the payload at `path(t) + grips[i]`.
    pub grips: Vec<Vector3<f64>>,
    /// The posture the inverse kinematics of `t = 0` searches nearest:
    /// `path.start`, else `rest`.
    pub start: Vec<f64>,
    /// The posture the spare joints are drawn toward along the path
    /// ([`crate::DynJointReference::with_start`]).
    pub rest: Vec<f64>,
}

/// A posture of `key` (`path.start`, `path.rest`): one value per joint,
/// inside the joint limits.
fn check_posture(key: &str, q: &[f64], robot: &Robot) -> Result<()> {
    if q.len() != robot.dof() {
        return Err(invalid(
            key,
            format!(
                "one value per joint, {} in the order [{}]",
                robot.dof(),
                robot.joint_names().join(", ")
            ),
            format!("{} values", q.len()),
        ));
    }
    for (b, v) in robot.bodies.iter().zip(q) {
        if !(*v >= b.lower && *v <= b.upper) {
            return Err(invalid(
                key,
                format!(
                    "inside the joint limits: joint '{}' in [{}, {}]",
                    b.joint, b.lower, b.upper
                ),
                v,
            ));
        }
    }
    Ok(())
}

impl PathConfig {
    /// The path, the grips and the rest posture for `robot`.
    ///
    /// With `start` set the grip offsets may be taken from it (an empty
    /// `grip_offsets`) and the path is moved to start at its grip centre.
    /// Errors name the key: a `start` or `rest` of the wrong length or
    /// outside the joint limits, a `grip_offsets` of the wrong count.
    pub fn task(&self, robot: &Robot) -> Result<Task> {
        let m = robot.chains.len();
        let names = || {
            robot
                .chains
                .iter()
                .map(|c| c.end_effector.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        };
        if let Some(q) = &self.start {
            check_posture("path.start", q, robot)?;
        }
        if let Some(q) = &self.rest {
            check_posture("path.rest", q, robot)?;
        }
        let centre = match &self.start {
            Some(q) => {
                let mut data = robot.data();
                robot.update(&mut data, q, &vec![0.0; robot.dof()])?;
                let p = (0..m)
                    .map(|i| robot.ee_pose(&data, i).map(|x| x.translation))
                    .collect::<std::result::Result<Vec<_>, _>>()?;
                let c = p.iter().sum::<Vector3<f64>>() / m.max(1) as f64;
                Some((c, p))
            }
            None => None,
        };
        let grips: Vec<Vector3<f64>> = match (&centre, self.grip_offsets.is_empty()) {
            (Some((c, p)), true) => p.iter().map(|x| x - c).collect(),
            (None, true) => {
                return Err(invalid(
                    "path.grip_offsets",
                    format!(
                        "one offset per end effector ({m}: {}), or empty with path.start set",
                        names()
                    ),
                    "[]",
                ))
            }
            (_, false) if self.grip_offsets.len() != m => {
                return Err(invalid(
                    "path.grip_offsets",
                    format!("one offset per end effector ({m}: {})", names()),
                    format!("{} offsets", self.grip_offsets.len()),
                ))
            }
            (_, false) => self
                .grip_offsets
                .iter()
                .map(|g| Vector3::from(*g))
                .collect(),
        };
        let path = self.shape(robot, &grips)?;
        let path = match &centre {
            Some((c, _)) => path.translated(&(c - path.sample(0.0).p)),
            None => path,
        };
        let rest = match (&self.rest, &self.start) {
            (Some(r), _) | (None, Some(r)) => r.clone(),
            (None, None) => robot
                .bodies
                .iter()
                .map(|b| {
                    if b.lower.is_finite() && b.upper.is_finite() {
                        0.5 * (b.lower + b.upper)
                    } else {
                        0.0
                    }
                })
                .collect(),
        };
        let start = self.start.clone().unwrap_or_else(|| rest.clone());
        Ok(Task {
            path,
            grips,
            start,
            rest,
        })
    }

    /// The path of the payload centre and the grip offsets of a robot with
    /// two end effectors (the Scout's closed-form reference,
    /// [`crate::JointReference`]).
    pub fn build(&self, robot: &Robot) -> Result<(Path, [Vector3<f64>; 2])> {
        let task = self.task(robot)?;
        let grips: [Vector3<f64>; 2] =
            task.grips
                .clone()
                .try_into()
                .map_err(|_| DlccError::RobotShape {
                    expected: "2 end effectors".into(),
                    found: format!("{}", task.grips.len()),
                })?;
        Ok((task.path, grips))
    }

    /// The joint reference of any robot along the configured path
    /// ([`crate::DynJointReference`], default settings).
    pub fn reference(&self, robot: &Robot) -> Result<DynJointReference> {
        let task = self.task(robot)?;
        DynJointReference::with_start(
            robot,
            &task.path,
            &task.grips,
            &task.start,
            &task.rest,
            &ResolvedRateSettings::default(),
        )
    }

    /// The path as its section gives it, before any move to `start`.
    fn shape(&self, robot: &Robot, grips: &[Vector3<f64>]) -> Result<Path> {
        Ok(match self.kind {
            PathKind::Z => {
                let z = &self.z;
                let start = Vector3::from(z.start);
                let g0 = grips.first().copied().unwrap_or_else(Vector3::zeros);
                let object = match z.start_frame {
                    StartFrame::Object => start,
                    StartFrame::RightWorld => start - g0,
                    StartFrame::RightArm => {
                        let chain = robot.chains.first().ok_or(DlccError::RobotShape {
                            expected: "at least one arm".into(),
                            found: "none".into(),
                        })?;
                        let base = &robot.bodies[chain.joints[0]].origin;
                        base.rotation * start + base.translation - g0
                    }
                };
                Path::z_path(&ZPath {
                    start: object,
                    across: Vector3::from(z.across),
                    down: Vector3::from(z.down),
                    width: z.width,
                    height: z.height,
                    duration: z.duration,
                    time_split: z.time_split,
                })?
            }
            PathKind::Line => Path::line(
                Vector3::from(self.line.start),
                Vector3::from(self.line.end),
                self.line.duration,
            )?,
            PathKind::Waypoints => {
                let pts: Vec<Vector3<f64>> = self
                    .waypoints
                    .points
                    .iter()
                    .map(|p| Vector3::from(*p))
                    .collect();
                Path::waypoints(&pts, &self.waypoints.durations)?
            }
        })
    }
}

impl PayloadConfig {
    /// The payload of eq (40) with mass `mass` (the DLCC search varies it)
    /// and this section's inertia.
    pub fn payload(&self, mass: f64) -> Result<Payload> {
        let i = Matrix3::from_fn(|r, c| self.inertia[r][c]);
        Ok(Payload::new(mass, i)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Config;

    #[test]
    fn default_path_builds_the_papers_z() {
        let c = Config::default();
        let (robot, urdf) = c.robot.load().expect("robot");
        assert!(urdf.contains("<robot name=\"scout\""));
        let (path, grips) = c.path.build(&robot).expect("path");
        // Right end effector at the paper's point in its arm frame (y = -0.1 m).
        let right = path.sample(0.0).p + grips[0];
        assert!(
            (right - Vector3::new(0.05, -0.15, 0.3)).norm() < 1e-12,
            "{right}"
        );
        assert!((path.duration() - 6.0).abs() < 1e-12);
        let r = crate::path::JointReference::from_path(&robot, &path, grips, c.path.elbow.into())
            .expect("reachable");
        assert!(r.survey().min_limit_margin > 0.2);
        assert!(c.payload.payload(0.3).is_ok());
    }

    /// Two Pandas holding a box where their hands are in the reference
    /// posture, moving it 10 cm forward.
    fn pandas_config() -> (Robot, Config) {
        let robot = test_support::robots::two_pandas();
        let mut c = Config::from_toml_str(
            "[path]\nkind = \"line\"\ngrip_offsets = []\n\
             start = [0, -0.6, 0, -2.2, 0, 1.7, 0.8, 0, -0.6, 0, -2.2, 0, 1.7, 0.8]\n\
             [path.line]\nstart = [0, 0, 0]\nend = [0.1, 0, 0]\nduration = 2.0\n",
        )
        .expect("config");
        c.robot.end_effectors = vec!["l_panda_hand".into(), "r_panda_hand".into()];
        (robot, c)
    }

    #[test]
    fn a_start_posture_places_the_path_at_its_grip_centre() {
        let (robot, c) = pandas_config();
        let q0 = test_support::robots::two_pandas_q0();
        let task = c.path.task(&robot).expect("task");
        let p: Vec<Vector3<f64>> = (0..2)
            .map(|i| robot.forward_kinematics(&q0, i).expect("FK").translation)
            .collect();
        let centre = (p[0] + p[1]) / 2.0;
        assert!((task.path.sample(0.0).p - centre).norm() < 1e-12);
        assert!((task.path.sample(2.0).p - centre - Vector3::new(0.1, 0.0, 0.0)).norm() < 1e-12);
        for i in 0..2 {
            assert!((centre + task.grips[i] - p[i]).norm() < 1e-12);
        }
        assert_eq!((&task.start, &task.rest), (&q0, &q0));
        // The reference starts in that posture and carries the box.
        let r = c.path.reference(&robot).expect("reference");
        assert!(r.start().iter().zip(&q0).all(|(a, b)| (a - b).abs() < 1e-9));
        let mut x = osmc::DynReference::zeros(robot.dof());
        r.at_into(1.3, &mut x).expect("t = 1.3 s");
        let want = task.path.sample(1.3).p + task.grips[1];
        let got = robot
            .forward_kinematics(x.q.as_slice(), 1)
            .expect("FK")
            .translation;
        assert!((got - want).norm() < 1e-6, "{got} vs {want}");
        // A Z keeps its shape, moved to start at the grip centre.
        let mut z = c.clone();
        z.path.kind = PathKind::Z;
        let task = z.path.task(&robot).expect("Z task");
        let corners: Vec<Vector3<f64>> = task.path.rest_points().iter().map(|x| x.1).collect();
        assert!((corners[0] - centre).norm() < 1e-12);
        assert!((corners[1] - centre - Vector3::new(0.1, 0.0, 0.0)).norm() < 1e-12);
        assert!((corners[3] - centre - Vector3::new(0.1, 0.0, -0.1)).norm() < 1e-12);
    }

    #[test]
    fn bad_postures_and_grip_counts_are_errors_naming_the_key() {
        let (robot, c) = pandas_config();
        let key = |c: &Config| match c.path.task(&robot) {
            Err(DlccError::InvalidParameter {
                name, requirement, ..
            }) => (name, requirement),
            other => panic!("{other:?}"),
        };
        let mut short = c.clone();
        short.path.start = Some(vec![0.0; 7]);
        let (name, req) = key(&short);
        assert_eq!(name, "path.start");
        assert!(
            req.contains("14") && req.contains("l_panda_joint1"),
            "{req}"
        );
        let mut out = c.clone();
        let mut q = test_support::robots::two_pandas_q0();
        q[3] = 0.5;
        out.path.start = Some(q.clone());
        let (name, req) = key(&out);
        assert_eq!(name, "path.start");
        assert!(req.contains("l_panda_joint4"), "{req}");
        let mut rest = c.clone();
        rest.path.rest = Some(q);
        assert_eq!(key(&rest).0, "path.rest");
        let mut three = c.clone();
        three.path.grip_offsets = vec![[0.0; 3]; 3];
        let (name, req) = key(&three);
        assert_eq!(name, "path.grip_offsets");
        assert!(req.contains("l_panda_hand, r_panda_hand"), "{req}");
        // Taken from the posture, but there is none.
        let e = Config::from_toml_str("[path]\ngrip_offsets = []\n").expect_err("no start");
        assert!(e.to_string().contains("path.grip_offsets must be"), "{e}");
        let e = Config::from_toml_str("[path]\nstart = [0, 1, nan]\n").expect_err("NaN");
        assert!(e.to_string().contains("path.start must be finite"), "{e}");
        let e = Config::from_toml_str("[path]\ngrip_offsets = [[0, 0, 0]]\n").expect_err("one");
        assert!(e.to_string().contains("(got 1 offsets)"), "{e}");
    }
}
