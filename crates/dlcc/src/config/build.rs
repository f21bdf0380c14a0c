//! From a configuration to what it describes: the robot model, the path of
//! the payload with the grip offsets, the payload.

use nalgebra::{Matrix3, Vector3};
use scout_dyn::{Elbow, JointLock, Payload, Robot, UrdfOptions, SCOUT_END_EFFECTORS, SCOUT_URDF};

use super::{ElbowBranch, PathConfig, PathKind, PayloadConfig, RobotConfig, StartFrame};
use crate::error::{DlccError, Result};
use crate::path::{Path, ZPath};

impl RobotConfig {
    /// The robot model and its URDF text (for the recording), with the
    /// joints of [`RobotConfig::lock`] held fixed.
    pub fn load(&self) -> Result<(Robot, String)> {
        let ee: Vec<&str> = self.end_effectors.iter().map(String::as_str).collect();
        let locks = self
            .lock
            .iter()
            .map(|arg| {
                parse_lock(arg).map_err(|requirement| DlccError::InvalidParameter {
                    name: "robot.lock".into(),
                    requirement,
                    value: format!("{arg:?}"),
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let locked: Vec<JointLock> = locks
            .iter()
            .map(|(joint, value)| JointLock {
                joint,
                value: *value,
            })
            .collect();
        let options = UrdfOptions {
            end_effectors: &ee,
            locked: &locked,
        };
        match &self.urdf {
            None if self.end_effectors == SCOUT_END_EFFECTORS && self.lock.is_empty() => {
                Ok((Robot::scout(), SCOUT_URDF.to_string()))
            }
            None => {
                let mut robot = Robot::from_urdf_with(SCOUT_URDF, &options)?;
                robot.friction.fill(scout_dyn::SCOUT_FRICTION);
                Ok((robot, SCOUT_URDF.to_string()))
            }
            Some(file) => {
                let text = scout_dyn::read_urdf_file(std::path::Path::new(file))?;
                Ok((Robot::from_urdf_with(&text, &options)?, text))
            }
        }
    }
}

/// A joint to hold fixed, as `[robot] lock` and `cooparm info --lock` write
/// it: `joint` (at 0 clamped into its limits) or `joint=position`.
pub fn parse_lock(arg: &str) -> std::result::Result<(String, Option<f64>), String> {
    let form = || "a joint name, or JOINT=POSITION with a finite position".to_string();
    match arg.split_once('=') {
        None if !arg.trim().is_empty() => Ok((arg.trim().to_string(), None)),
        Some((joint, value)) if !joint.trim().is_empty() => {
            let v: f64 = value.trim().parse().map_err(|_| form())?;
            if !v.is_finite() {
                return Err(form());
            }
            Ok((joint.trim().to_string(), Some(v)))
        }
        _ => Err(form()),
    }
}

impl From<ElbowBranch> for Elbow {
    fn from(e: ElbowBranch) -> Elbow {
        match e {
            ElbowBranch::Down => Elbow::Down,
            ElbowBranch::Up => Elbow::Up,
        }
    }
}

impl PathConfig {
    /// The path of the payload centre and the grip offsets, for `robot`
    /// (needed to place the right arm's base frame for
    /// [`StartFrame::RightArm`]).
    pub fn build(&self, robot: &Robot) -> Result<(Path, [Vector3<f64>; 2])> {
        let grips = [
            Vector3::from(self.grip_offsets[0]),
            Vector3::from(self.grip_offsets[1]),
        ];
        let path = match self.kind {
            PathKind::Z => {
                let z = &self.z;
                let start = Vector3::from(z.start);
                let object = match z.start_frame {
                    StartFrame::Object => start,
                    StartFrame::RightWorld => start - grips[0],
                    StartFrame::RightArm => {
                        let chain = robot.chains.first().ok_or(DlccError::RobotShape {
                            expected: "at least one arm".into(),
                            found: "none".into(),
                        })?;
                        let base = &robot.bodies[chain.joints[0]].origin;
                        base.rotation * start + base.translation - grips[0]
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
        };
        Ok((path, grips))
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
    fn locked_joints_of_the_configuration_are_held_at_their_positions() {
        let c = Config::from_toml_str("[robot]\nlock = [\"r_joint3=0.5\"]\n").expect("config");
        let (robot, _) = c.robot.load().expect("robot");
        let names = robot.joint_names();
        assert_eq!(
            names,
            ["r_joint1", "r_joint2", "l_joint1", "l_joint2", "l_joint3"]
        );
        assert_eq!(robot.locked.len(), 1);
        let l = &robot.locked[0];
        assert_eq!((l.joint.as_str(), l.value), ("r_joint3", 0.5));
        assert_eq!(l.reason, scout_dyn::LockReason::Named);
        // Locked at 0.5 rad, the right tip is where the full model puts it
        // with q3 = 0.5.
        let full = Robot::scout();
        let mut d_full = full.data();
        let mut q = [0.0; 6];
        q[2] = 0.5;
        full.update(&mut d_full, &q, &[0.0; 6]).expect("update");
        let mut d = robot.data();
        robot.update(&mut d, &[0.0; 5], &[0.0; 5]).expect("update");
        let (a, b) = (
            full.ee_pose(&d_full, 0).expect("pose").translation,
            robot.ee_pose(&d, 0).expect("pose").translation,
        );
        assert!((a - b).norm() < 1e-12, "{a} against {b}");
    }

    #[test]
    fn a_lock_of_an_unknown_joint_is_an_error_naming_it() {
        let c = Config::from_toml_str("[robot]\nlock = [\"elbow=0.1\"]\n").expect("config");
        let e = c.robot.load().expect_err("unknown joint").to_string();
        assert!(e.contains("'elbow'"), "{e}");
        let c = Config::from_toml_str("[robot]\nlock = [\"r_joint2=100\"]\n").expect("config");
        let e = c.robot.load().expect_err("outside its limits").to_string();
        assert!(e.contains("r_joint2"), "{e}");
        let c = Config::from_toml_str("[robot]\nlock = [\"r_joint2=up\"]\n").expect("config");
        let e = c.robot.load().expect_err("not a number").to_string();
        assert!(e.contains("robot.lock") && e.contains("r_joint2=up"), "{e}");
    }

    #[test]
    fn lock_arguments_parse_and_bad_ones_are_refused() {
        assert_eq!(parse_lock("head_pan"), Ok(("head_pan".into(), None)));
        assert_eq!(
            parse_lock("head_pan=0.25"),
            Ok(("head_pan".into(), Some(0.25)))
        );
        for bad in ["", "=1", "head_pan=up", "head_pan=nan", "head_pan=inf"] {
            assert!(parse_lock(bad).is_err(), "{bad}");
        }
    }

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
}
