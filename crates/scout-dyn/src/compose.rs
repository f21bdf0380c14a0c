//! A robot made of several arms, each from its maker's single-arm URDF: two
//! Pandas side by side, a Panda beside a UR5.
//!
//! Each arm is parsed on its own, checked alone (its end effector, its locked
//! joints, its inertias: errors name the arm), then every link, joint and
//! material name is prefixed by the arm's prefix and the arm's root link is
//! welded to a common base link, [`BASE_LINK`], by a fixed joint
//! `<prefix>mount` at the arm's mount pose. The composed tree is built as any
//! URDF ([`Robot::from_urdf_with`]), the end effectors in the order of the
//! arms, so `q` is the first arm's joints, then the second's, and the layout
//! is one independent arm per end effector. The composed tree is also written
//! back as URDF text (for the recording and for viewers).

use crate::error::ModelError;
use crate::model::Robot;
use crate::urdf::{build, parse, JointLock, UrdfOptions};

/// Name of the link every arm is mounted on: the base frame of the composed
/// robot, in which gravity points along -z.
pub const BASE_LINK: &str = "world";

/// One arm of a composed robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmSpec<'a> {
    /// The arm's URDF text (one arm: one root link).
    pub urdf: &'a str,
    /// Put before every link, joint and material name of this arm (e.g.
    /// `"left_"`); unique among the arms.
    pub prefix: &'a str,
    /// Where the arm's root link sits in the base frame (m).
    pub xyz: [f64; 3],
    /// Its orientation there, as a URDF origin's roll, pitch, yaw (rad).
    pub rpy: [f64; 3],
    /// The arm's end-effector link, named as in its own URDF.
    pub end_effector: &'a str,
    /// Joints to hold fixed, named as in the arm's own URDF.
    pub locked: &'a [JointLock<'a>],
}

/// A composed robot: the model and the composed tree as URDF text.
#[derive(Debug, Clone, PartialEq)]
pub struct ComposedRobot {
    /// The model: one chain per arm, in the order of the arms.
    pub robot: Robot,
    /// The composed tree as URDF (prefixed names, the mount joints).
    pub urdf: String,
}

impl Robot {
    /// Composes a robot named `name` from `arms` (see the module doc).
    ///
    /// Errors: no arm; two arms with one prefix; an arm whose URDF, end
    /// effector or locks are wrong ([`ModelError::Arm`], naming the arm); a
    /// mount pose that is not finite; names that still collide after
    /// prefixing.
    pub fn compose(name: &str, arms: &[ArmSpec]) -> Result<ComposedRobot, ModelError> {
        if arms.is_empty() {
            return Err(ModelError::NoArms);
        }
        for (second, arm) in arms.iter().enumerate() {
            if let Some(first) = arms[..second].iter().position(|a| a.prefix == arm.prefix) {
                return Err(ModelError::DuplicatePrefix {
                    prefix: arm.prefix.to_string(),
                    first,
                    second,
                });
            }
        }
        let mut tree = urdf_rs::Robot {
            name: name.to_string(),
            version: None,
            links: vec![urdf_rs::Link {
                name: BASE_LINK.to_string(),
                inertial: urdf_rs::Inertial::default(),
                visual: Vec::new(),
                collision: Vec::new(),
            }],
            joints: Vec::new(),
            materials: Vec::new(),
        };
        let mut end_effectors = Vec::with_capacity(arms.len());
        let mut lock_names = Vec::new();
        for (index, arm) in arms.iter().enumerate() {
            let in_arm = |error: ModelError| ModelError::Arm {
                index,
                prefix: arm.prefix.to_string(),
                error: Box::new(error),
            };
            for (what, v) in [("xyz", arm.xyz), ("rpy", arm.rpy)] {
                if !v.iter().all(|x| x.is_finite()) {
                    return Err(in_arm(ModelError::NonFinite {
                        name: format!("the mount {what} {v:?}"),
                    }));
                }
            }
            let parsed = parse(arm.urdf).map_err(in_arm)?;
            // The arm alone: its own errors, in its own names.
            build(
                &parsed,
                &UrdfOptions {
                    end_effectors: &[arm.end_effector],
                    locked: arm.locked,
                },
            )
            .map_err(in_arm)?;
            let root = root_link(&parsed);
            let parsed = prefixed(parsed, arm.prefix);
            tree.joints.push(urdf_rs::Joint {
                name: format!("{}mount", arm.prefix),
                joint_type: urdf_rs::JointType::Fixed,
                origin: urdf_rs::Pose {
                    xyz: urdf_rs::Vec3(arm.xyz),
                    rpy: urdf_rs::Vec3(arm.rpy),
                },
                parent: urdf_rs::LinkName {
                    link: BASE_LINK.to_string(),
                },
                child: urdf_rs::LinkName {
                    link: format!("{}{root}", arm.prefix),
                },
                axis: urdf_rs::Axis::default(),
                limit: urdf_rs::JointLimit::default(),
                calibration: None,
                dynamics: None,
                mimic: None,
                safety_controller: None,
            });
            tree.links.extend(parsed.links);
            tree.joints.extend(parsed.joints);
            tree.materials.extend(parsed.materials);
            end_effectors.push(format!("{}{}", arm.prefix, arm.end_effector));
            lock_names.extend(
                arm.locked
                    .iter()
                    .map(|l| (format!("{}{}", arm.prefix, l.joint), l.value)),
            );
        }
        let ee: Vec<&str> = end_effectors.iter().map(String::as_str).collect();
        let locked: Vec<JointLock> = lock_names
            .iter()
            .map(|(joint, value)| JointLock {
                joint,
                value: *value,
            })
            .collect();
        let robot = build(
            &tree,
            &UrdfOptions {
                end_effectors: &ee,
                locked: &locked,
            },
        )?;
        let urdf =
            urdf_rs::write_to_string(&tree).map_err(|e| ModelError::UrdfWrite(e.to_string()))?;
        Ok(ComposedRobot { robot, urdf })
    }
}

/// The link that is no joint's child (the arm alone was built, so there is
/// exactly one).
fn root_link(robot: &urdf_rs::Robot) -> String {
    robot
        .links
        .iter()
        .find(|l| !robot.joints.iter().any(|j| j.child.link == l.name))
        .map(|l| l.name.clone())
        .unwrap_or_default()
}

/// `robot` with `prefix` before every link, joint and material name and
/// every reference to one.
fn prefixed(mut robot: urdf_rs::Robot, prefix: &str) -> urdf_rs::Robot {
    let p = |name: &mut String| name.insert_str(0, prefix);
    for link in &mut robot.links {
        p(&mut link.name);
        for visual in &mut link.visual {
            if let Some(m) = &mut visual.material {
                p(&mut m.name);
            }
        }
    }
    for joint in &mut robot.joints {
        p(&mut joint.name);
        p(&mut joint.parent.link);
        p(&mut joint.child.link);
        if let Some(m) = &mut joint.mimic {
            p(&mut m.joint);
        }
    }
    for m in &mut robot.materials {
        p(&mut m.name);
    }
    robot
}

#[cfg(test)]
mod tests {
    use super::*;

    const ONE_LINK: &str = r#"<robot name="a">
      <link name="base"/>
      <link name="tip"><inertial><mass value="1"/><origin xyz="0.1 0 0"/>
        <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
      <joint name="j" type="revolute"><parent link="base"/><child link="tip"/>
        <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    </robot>"#;

    fn arm<'a>(prefix: &'a str, xyz: [f64; 3]) -> ArmSpec<'a> {
        ArmSpec {
            urdf: ONE_LINK,
            prefix,
            xyz,
            rpy: [0.0; 3],
            end_effector: "tip",
            locked: &[],
        }
    }

    #[test]
    fn names_are_prefixed_and_the_arms_are_mounted() {
        let c = Robot::compose(
            "pair",
            &[arm("l_", [0.0, 1.0, 0.0]), arm("r_", [2.0, 0.0, 0.0])],
        )
        .expect("composed");
        assert_eq!(c.robot.name, "pair");
        assert_eq!(c.robot.joint_names(), ["l_j", "r_j"]);
        assert_eq!(c.robot.bodies[1].origin.translation.x, 2.0);
        assert!(c.urdf.contains("r_mount") && c.urdf.contains(BASE_LINK));
        // The written tree is the same robot.
        let back = Robot::from_urdf_str(&c.urdf, &["l_tip", "r_tip"]).expect("reads back");
        assert_eq!(back, c.robot);
    }

    #[test]
    fn no_arm_is_an_error() {
        assert_eq!(Robot::compose("none", &[]), Err(ModelError::NoArms));
    }
}
