//! `cooparm info`: describe a robot model.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Context;
use scout_dyn::{JointKind, Robot};

/// Loads the model as the configuration's `[robot]` section does (the
/// embedded Scout, or `urdf`, with end effectors `ee`, default every leaf
/// link, and the joints of `locks`, `JOINT` or `JOINT=POSITION`, held
/// fixed) and prints its description.
pub fn run(urdf: Option<&Path>, ee: &[String], locks: &[String]) -> anyhow::Result<()> {
    let robot = if urdf.is_none() && ee.is_empty() && locks.is_empty() {
        Robot::scout()
    } else {
        let section = dlcc::config::RobotConfig {
            urdf: urdf.map(|p| p.to_string_lossy().into_owned()),
            end_effectors: ee.to_vec(),
            lock: locks.to_vec(),
            arms: Vec::new(),
        };
        let what = urdf.map_or("the embedded Scout".to_string(), |p| {
            p.display().to_string()
        });
        section.load().with_context(|| format!("loading {what}"))?.0
    };
    say!("{}", describe(&robot).trim_end());
    Ok(())
}

/// The text `cooparm info` prints.
pub fn describe(robot: &Robot) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "robot '{}': {} chains, {} joints, moving mass {:.4} kg, gravity [{:.3}, {:.3}, {:.3}] m/s^2",
        robot.name,
        robot.chains.len(),
        robot.dof(),
        robot.total_mass(),
        robot.gravity.x,
        robot.gravity.y,
        robot.gravity.z
    );
    for (c, chain) in robot.chains.iter().enumerate() {
        let _ = writeln!(
            s,
            "\nchain {c}: end effector '{}', q{:?}",
            chain.end_effector, chain.joints
        );
        let _ = writeln!(
            s,
            "  {:<4} {:<10} {:<10} {:<9} {:>8} {:>26} {:>30} {:>19} {:>10} {:>10} {:>24}",
            "q",
            "joint",
            "link",
            "type",
            "mass kg",
            "centre of mass m (body)",
            "inertia diag kg m^2 (at com)",
            "limits rad",
            "stall N m",
            "no-load",
            "friction v/d/s/eps"
        );
        for &k in &chain.joints {
            let b = &robot.bodies[k];
            let a = &robot.actuators[k];
            let f = &robot.friction[k];
            let kind = match b.kind {
                JointKind::Revolute if b.lower.is_finite() => "revolute",
                JointKind::Revolute => "continuous",
                JointKind::Prismatic => "prismatic",
            };
            let limits = if b.lower.is_finite() {
                format!("[{:.3}, {:.3}]", b.lower, b.upper)
            } else {
                "none".to_string()
            };
            let _ =
                writeln!(
                s,
                "  {:<4} {:<10} {:<10} {:<9} {:>8.4} {:>26} {:>30} {:>19} {:>10.3} {:>10.3} {:>24}",
                k,
                b.joint,
                b.link,
                kind,
                b.mass,
                format!("[{:.4}, {:.4}, {:.4}]", b.com.x, b.com.y, b.com.z),
                format!(
                    "[{:.3e}, {:.3e}, {:.3e}]",
                    b.inertia[(0, 0)],
                    b.inertia[(1, 1)],
                    b.inertia[(2, 2)]
                ),
                limits,
                a.stall_torque,
                a.no_load_speed,
                format!("{}/{}/{}/{}", f.viscous, f.dynamic, f.static_, f.stribeck_velocity)
            );
        }
        let tip = chain.tip.translation;
        let _ = writeln!(
            s,
            "  tip offset from the last joint's frame: [{:.4}, {:.4}, {:.4}] m",
            tip.x, tip.y, tip.z
        );
    }
    if !robot.chains_independent() {
        let _ = writeln!(
            s,
            "\nthe chains share joints (a torso): M couples the arms through them"
        );
    }
    if !robot.locked.is_empty() {
        let _ = writeln!(
            s,
            "\nlocked joints (held fixed, merged into their parent link):"
        );
        for l in &robot.locked {
            let _ = writeln!(
                s,
                "  {:<28} {:<10} at {:>9.4}  {}",
                l.joint,
                l.kind,
                l.value,
                l.reason.describe()
            );
        }
    }
    for n in &robot.inertia_notes {
        let _ = writeln!(
            s,
            "\nnote: link '{}' has principal moments {:?} kg m^2, outside the physical set by \
             less than the rounding tolerance; used as written",
            n.link, n.moments
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scout_description_names_every_joint_and_the_paper_values() {
        let text = describe(&Robot::scout());
        for j in [
            "r_joint1", "r_joint2", "r_joint3", "l_joint1", "l_joint2", "l_joint3",
        ] {
            assert!(text.contains(j), "{j} missing from\n{text}");
        }
        assert!(text.contains("0.2310") && text.contains("0.550") && text.contains("5.850"));
        assert!(text.contains("2 chains, 6 joints"));
        assert!(!text.contains("locked joints"));
    }

    #[test]
    fn urdf_description_lists_locked_joints_and_why() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("crates/scout-dyn/tests/data/torso_tree.urdf");
        // As `cooparm info --urdf ... --ee l_tool,r_tool --lock base_float
        // --lock head_pan=0.4` loads it.
        let section = dlcc::config::RobotConfig {
            urdf: Some(path.to_string_lossy().into_owned()),
            end_effectors: vec!["l_tool".into(), "r_tool".into()],
            lock: vec!["base_float".into(), "head_pan=0.4".into()],
            arms: Vec::new(),
        };
        let text = describe(&section.load().expect("loads").0);
        assert!(text.contains("share joints"), "{text}");
        for (joint, why) in [
            ("base_float", "named by the user"),
            ("head_pan", "named by the user"),
            ("l_finger_a_joint", "on no chain"),
            ("l_finger_b_joint", "mimics"),
        ] {
            let line = text.lines().find(|l| l.contains(joint)).expect(joint);
            assert!(line.contains(why), "{line}");
        }
    }
}
