//! From a configuration to what it describes: the path of the payload with
//! the grip offsets, the payload (the robot model: `robot.rs`).

use nalgebra::{Matrix3, Vector3};
use scout_dyn::{Elbow, Payload, Robot};

use super::{ElbowBranch, PathConfig, PathKind, PayloadConfig, StartFrame};
use crate::error::{DlccError, Result};
use crate::path::{Path, ZPath};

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
