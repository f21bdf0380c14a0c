//! From `[robot]` to the robot model: the embedded Scout, one URDF file, or
//! arms from single-arm URDF files composed on a common world link
//! ([`scout_dyn::Robot::compose`]).

use scout_dyn::{
    ArmSpec, JointLock, ModelError, Robot, UrdfOptions, SCOUT_END_EFFECTORS, SCOUT_URDF,
};

use super::RobotConfig;
use crate::error::{invalid, DlccError, Result};

impl RobotConfig {
    /// The robot model and its URDF text (for the recording): the arms of
    /// [`RobotConfig::arms`] composed, else the URDF of [`RobotConfig::urdf`]
    /// (or the embedded Scout) with the end effectors of
    /// [`RobotConfig::end_effectors`] and the joints of
    /// [`RobotConfig::lock`] held fixed.
    pub fn load(&self) -> Result<(Robot, String)> {
        if !self.arms.is_empty() {
            return self.load_arms();
        }
        let ee: Vec<&str> = self.end_effectors.iter().map(String::as_str).collect();
        let locks = locks("robot.lock", &self.lock)?;
        let options = UrdfOptions {
            end_effectors: &ee,
            locked: &joint_locks(&locks),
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

    /// The arms composed; an error names the arm's key
    /// (`robot.arms[1].end_effector`).
    fn load_arms(&self) -> Result<(Robot, String)> {
        let mut texts = Vec::with_capacity(self.arms.len());
        let mut arm_locks = Vec::with_capacity(self.arms.len());
        for (i, arm) in self.arms.iter().enumerate() {
            let text = scout_dyn::read_urdf_file(std::path::Path::new(&arm.urdf))
                .map_err(|e| arm_error(i, "urdf", "a readable URDF file", &arm.urdf, &e))?;
            texts.push(text);
            arm_locks.push(locks(&format!("robot.arms[{i}].lock"), &arm.lock)?);
        }
        let locked: Vec<Vec<JointLock>> = arm_locks.iter().map(|l| joint_locks(l)).collect();
        let specs: Vec<ArmSpec> = self
            .arms
            .iter()
            .zip(&texts)
            .zip(&locked)
            .map(|((arm, urdf), locked)| ArmSpec {
                urdf,
                prefix: &arm.prefix,
                xyz: arm.xyz,
                rpy: arm.rpy,
                end_effector: &arm.end_effector,
                locked,
            })
            .collect();
        let name = self
            .arms
            .iter()
            .map(|a| a.prefix.trim_end_matches(['_', '-', '/']))
            .collect::<Vec<_>>()
            .join("+");
        let name = if name.is_empty() {
            "arms".to_string()
        } else {
            name
        };
        match Robot::compose(&name, &specs) {
            Ok(c) => Ok((c.robot, c.urdf)),
            Err(ModelError::Arm { index, error, .. }) => {
                let arm = &self.arms[index];
                Err(match &*error {
                    ModelError::UnknownLink { .. } | ModelError::NoMovingJoint { .. } => arm_error(
                        index,
                        "end_effector",
                        "a link of the arm's URDF with a moving joint between it and the root",
                        &arm.end_effector,
                        &error,
                    ),
                    ModelError::UnknownJoint { .. }
                    | ModelError::BadLock { .. }
                    | ModelError::MimicOfMovingJoint { .. } => arm_error(
                        index,
                        "lock",
                        "joints of the arm's URDF that can be held fixed",
                        &arm.lock,
                        &error,
                    ),
                    _ => arm_error(
                        index,
                        "urdf",
                        "an arm's URDF cooparm can load",
                        &arm.urdf,
                        &error,
                    ),
                })
            }
            Err(e @ ModelError::DuplicateName { .. }) => Err(invalid(
                "robot.arms",
                "arms whose prefixes keep every link and joint name apart",
                e,
            )),
            Err(e) => Err(e.into()),
        }
    }

    /// With `arms`, the keys they replace (`urdf`, `end_effectors`, `lock`)
    /// must be left out.
    pub(super) fn check_arms_replace(&self) -> Result<()> {
        if self.arms.is_empty() {
            return Ok(());
        }
        let need = |what: &str| format!("left out with robot.arms, whose tables give {what}");
        if let Some(u) = &self.urdf {
            return Err(invalid(
                "robot.urdf",
                need("each arm's urdf"),
                format!("{u:?}"),
            ));
        }
        if !self.lock.is_empty() {
            return Err(invalid(
                "robot.lock",
                need("each arm's lock"),
                format!("{:?}", self.lock),
            ));
        }
        if self.end_effectors != RobotConfig::default().end_effectors {
            return Err(invalid(
                "robot.end_effectors",
                need("each arm's end_effector"),
                format!("{:?}", self.end_effectors),
            ));
        }
        Ok(())
    }

    /// Takes each relative URDF path (`urdf`, each arm's `urdf`) from `dir`,
    /// the directory of the configuration file.
    pub fn resolve_paths(&mut self, dir: &std::path::Path) {
        let resolve = |file: &mut String| {
            let p = std::path::Path::new(file.as_str());
            if p.is_relative() {
                *file = dir.join(p).display().to_string();
            }
        };
        if let Some(u) = &mut self.urdf {
            resolve(u);
        }
        for arm in &mut self.arms {
            resolve(&mut arm.urdf);
        }
    }

    /// The URDF files the section names (`urdf` or the arms' files).
    pub fn urdf_files(&self) -> Vec<&str> {
        self.urdf
            .iter()
            .map(String::as_str)
            .chain(self.arms.iter().map(|a| a.urdf.as_str()))
            .collect()
    }
}

/// An arm's key named with its value and what was wrong.
fn arm_error(
    index: usize,
    key: &str,
    requirement: &str,
    value: &dyn std::fmt::Debug,
    e: &ModelError,
) -> DlccError {
    invalid(
        format!("robot.arms[{index}].{key}"),
        requirement,
        format!("{value:?}: {e}"),
    )
}

/// The entries of a `lock` list, parsed; an error names `key`.
fn locks(key: &str, entries: &[String]) -> Result<Vec<(String, Option<f64>)>> {
    entries
        .iter()
        .map(|arg| {
            parse_lock(arg).map_err(|requirement| DlccError::InvalidParameter {
                name: key.into(),
                requirement,
                value: format!("{arg:?}"),
            })
        })
        .collect()
}

fn joint_locks(locks: &[(String, Option<f64>)]) -> Vec<JointLock<'_>> {
    locks
        .iter()
        .map(|(joint, value)| JointLock {
            joint,
            value: *value,
        })
        .collect()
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

    fn panda() -> String {
        format!(
            "{}/../scout-dyn/tests/data/example-robot-data/panda.urdf",
            env!("CARGO_MANIFEST_DIR")
        )
    }

    fn two_pandas(second: &str) -> String {
        format!(
            "[[robot.arms]]\nurdf = {p:?}\nprefix = \"left_\"\nend_effector = \"panda_hand\"\n\
             xyz = [0.0, 0.5, 0.0]\nlock = [\"panda_finger_joint1=0.01\"]\n\
             [[robot.arms]]\nurdf = {p:?}\nxyz = [0.0, -0.5, 0.0]\n{second}\n",
            p = panda()
        )
    }

    #[test]
    fn arms_of_single_arm_urdfs_are_composed_in_order() {
        let c = Config::from_toml_str(&two_pandas(
            "prefix = \"right_\"\nend_effector = \"panda_hand\"\nrpy = [0.0, 0.0, 3.0]",
        ))
        .expect("config");
        let (robot, urdf) = c.robot.load().expect("robot");
        let layout = robot.layout();
        assert_eq!(layout.arm_dofs(), [7, 7]);
        assert!(!layout.shared_joints);
        assert_eq!(robot.chains[0].end_effector, "left_panda_hand");
        assert_eq!(robot.chains[1].end_effector, "right_panda_hand");
        assert!(robot
            .locked
            .iter()
            .any(|l| l.joint == "left_panda_finger_joint1" && l.value == 0.01));
        // The right arm's base is turned by yaw 3 rad at y = -0.5 m.
        let base = &robot.bodies[layout.arms[1].joints[0]].origin;
        assert!((base.translation.y + 0.5).abs() < 1e-12);
        assert!((base.rotation[(0, 0)] - 3.0f64.cos()).abs() < 1e-12);
        assert!(urdf.contains("right_mount"));
        assert_eq!(c.robot.urdf_files(), [panda(), panda()]);
        // The default file's text round-trips the arms.
        assert_eq!(
            Config::from_toml_str(&c.to_toml_string()).expect("round trip"),
            c
        );
    }

    #[test]
    fn a_bad_arm_is_an_error_naming_its_key() {
        for (second, key) in [
            (
                "prefix = \"right_\"\nend_effector = \"panda_hnd\"",
                "robot.arms[1].end_effector",
            ),
            (
                "prefix = \"right_\"\nend_effector = \"panda_hand\"\nlock = [\"elbow\"]",
                "robot.arms[1].lock",
            ),
        ] {
            let c = Config::from_toml_str(&two_pandas(second)).expect("config");
            let e = c.robot.load().expect_err(key).to_string();
            assert!(e.contains(key), "{e}");
        }
        let missing = "[path]\ngrip_offsets = [[0.0, 0.0, 0.0]]\n\
                       [[robot.arms]]\nurdf = \"/nonexistent/arm.urdf\"\nprefix = \"a\"\n\
                       end_effector = \"tip\"\n";
        let c = Config::from_toml_str(missing).expect("config");
        let e = c.robot.load().expect_err("missing file").to_string();
        assert!(
            e.contains("robot.arms[0].urdf") && e.contains("/nonexistent/arm.urdf"),
            "{e}"
        );
        for (second, expected) in [
            (
                "prefix = \"left_\"\nend_effector = \"panda_hand\"",
                "robot.arms[1].prefix must be distinct from robot.arms[0].prefix (got \"left_\")",
            ),
            (
                "prefix = \"r\"\nend_effector = \"panda_hand\"\nrpy = [0.0, nan, 0.0]",
                "robot.arms[1].rpy must be finite",
            ),
            (
                "prefix = \"r\"\nend_effector = \"panda_hand\"\nlock = [\"a=up\"]",
                "robot.arms[1].lock must be a joint name, or JOINT=POSITION",
            ),
            (
                "prefix = \"r\"\nend_effector = \"\"",
                "robot.arms[1].end_effector must be not empty",
            ),
            (
                "prefix = \"r\"\nend_effector = \"panda_hand\"\nxyz = [1.0, 2.0]",
                "xyz",
            ),
            (
                "prefix = \"r\"\nend_effector = \"panda_hand\"\nmount = [1.0]",
                "mount",
            ),
            ("prefix = \"r\"", "end_effector"),
        ] {
            let e = Config::from_toml_str(&two_pandas(second))
                .expect_err(expected)
                .to_string();
            assert!(e.contains(expected), "expected '{expected}' in '{e}'");
        }
        let arms = two_pandas("prefix = \"r\"\nend_effector = \"panda_hand\"");
        for (robot, key) in [
            (format!("urdf = {:?}", panda()), "robot.urdf"),
            ("lock = [\"j\"]".to_string(), "robot.lock"),
            ("end_effectors = [\"a\"]".to_string(), "robot.end_effectors"),
        ] {
            let e = Config::from_toml_str(&format!("[robot]\n{robot}\n{arms}"))
                .expect_err(key)
                .to_string();
            assert!(
                e.contains(&format!("{key} must be")) && e.contains("robot.arms"),
                "{e}"
            );
        }
    }

    #[test]
    fn relative_urdf_paths_are_taken_from_the_configuration_files_directory() {
        let dir = std::env::temp_dir().join(format!("dlcc-robot-paths-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("robots")).expect("dir");
        std::fs::copy(panda(), dir.join("robots/arm.urdf")).expect("copy");
        let file = dir.join("two.toml");
        std::fs::write(
            &file,
            "[[robot.arms]]\nurdf = \"robots/arm.urdf\"\nprefix = \"a_\"\nend_effector = \"panda_hand\"\n\
             [[robot.arms]]\nurdf = \"robots/arm.urdf\"\nprefix = \"b_\"\nend_effector = \"panda_hand\"\n\
             xyz = [0.0, 1.0, 0.0]\n",
        )
        .expect("write");
        let c = Config::load(&file).expect("config");
        let expected = dir.join("robots/arm.urdf").display().to_string();
        assert_eq!(c.robot.urdf_files(), [expected.clone(), expected.clone()]);
        assert_eq!(c.robot.load().expect("robot").0.dof(), 14);
        let one = dir.join("one.toml");
        std::fs::write(
            &one,
            "[robot]\nurdf = \"robots/arm.urdf\"\nend_effectors = [\"panda_hand\"]\n\
             [path]\ngrip_offsets = [[0.0, 0.0, 0.0]]\n",
        )
        .expect("write");
        let c = Config::load(&one).expect("config");
        assert_eq!(c.robot.urdf.as_deref(), Some(expected.as_str()));
        assert_eq!(c.robot.load().expect("robot").0.dof(), 7);
        // Absolute paths stay as they are.
        let mut abs = c.robot.clone();
        abs.resolve_paths(std::path::Path::new("/elsewhere"));
        assert_eq!(abs.urdf.as_deref(), Some(expected.as_str()));
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn the_default_is_the_embedded_scout() {
        let (robot, urdf) = Config::default().robot.load().expect("robot");
        assert_eq!(robot, Robot::scout());
        assert_eq!(urdf, SCOUT_URDF);
        assert!(Config::default().robot.urdf_files().is_empty());
    }
}
