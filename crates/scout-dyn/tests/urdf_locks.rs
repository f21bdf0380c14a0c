//! Locked joints, massless frames and the inertia tolerance: what the loader
//! accepts, and each refusal with its error naming the joint or link.

use scout_dyn::{JointLock, LockReason, ModelError, Robot, UrdfOptions, INERTIA_TOLERANCE};

fn inertial(ixx: f64, iyy: f64, izz: f64, ixy: f64) -> String {
    format!(
        r#"<inertial><origin xyz="0.1 0 0"/><mass value="1"/>
        <inertia ixx="{ixx}" ixy="{ixy}" ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"/></inertial>"#
    )
}

/// base -(root_joint)- body -(j1)- arm -(tool_joint, fixed)- tool (massless frame),
/// arm -(finger)- finger, arm -(finger2, mimic)- finger2.
fn robot(root_joint: &str, arm_inertial: &str, mimic: &str) -> String {
    let i = inertial(0.01, 0.02, 0.025, 0.0);
    format!(
        r#"<robot name="t"><link name="base"/><link name="body">{i}</link>
        <link name="arm">{arm_inertial}<visual><geometry><mesh filename="package://nowhere/arm.stl"/></geometry></visual></link>
        <link name="tool"/><link name="finger">{i}</link><link name="finger2">{i}</link>
        <joint name="root_joint" type="{root_joint}"><parent link="base"/><child link="body"/>
          <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
        <joint name="j1" type="revolute"><parent link="body"/><child link="arm"/><axis xyz="0 1 0"/>
          <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
        <joint name="tool_joint" type="fixed"><parent link="arm"/><child link="tool"/><origin xyz="0.3 0 0"/></joint>
        <joint name="finger" type="prismatic"><parent link="arm"/><child link="finger"/><axis xyz="1 0 0"/>
          <limit lower="0.01" upper="0.04" effort="1" velocity="1"/></joint>
        <joint name="finger2" type="prismatic"><parent link="arm"/><child link="finger2"/><axis xyz="1 0 0"/>
          <limit lower="-1" upper="1" effort="1" velocity="1"/>{mimic}</joint>
        <transmission name="tr"><joint name="j1"/></transmission><gazebo reference="arm"/></robot>"#
    )
}

const MIMIC: &str = r#"<mimic joint="finger" multiplier="2" offset="0.1"/>"#;

fn load(urdf: &str, locked: &[JointLock]) -> Result<Robot, ModelError> {
    Robot::from_urdf_with(
        urdf,
        &UrdfOptions {
            end_effectors: &["tool"],
            locked,
        },
    )
}

fn refused(urdf: &str, locked: &[JointLock], names: &[&str]) -> ModelError {
    let e = match load(urdf, locked) {
        Ok(_) => panic!("the loader accepted:\n{urdf}"),
        Err(e) => e,
    };
    let text = e.to_string();
    for n in names {
        assert!(
            text.contains(&format!("'{n}'")),
            "error {text:?} does not name '{n}'"
        );
    }
    e
}

#[test]
fn off_chain_and_mimic_joints_are_locked_and_a_massless_frame_is_an_end_effector() {
    let urdf = robot("revolute", &inertial(0.01, 0.02, 0.025, 0.0), MIMIC);
    let r = load(&urdf, &[]).expect("loads");
    assert_eq!(r.joint_names(), ["root_joint", "j1"]);
    assert_eq!(r.chains[0].end_effector, "tool");
    let locked: Vec<(&str, f64, LockReason)> = r
        .locked
        .iter()
        .map(|l| (l.joint.as_str(), l.value, l.reason))
        .collect();
    // 0 clamped into [0.01, 0.04]; the mimic at 2 * 0.01 + 0.1.
    assert_eq!(
        locked,
        [
            ("finger", 0.01, LockReason::OffChains),
            ("finger2", 2.0 * 0.01 + 0.1, LockReason::Mimic)
        ]
    );
    // The fingers' masses are merged into the arm body.
    assert_eq!(r.bodies[1].mass, 3.0);
}

#[test]
fn named_locks_hold_joints_at_their_values() {
    let urdf = robot("revolute", &inertial(0.01, 0.02, 0.025, 0.0), MIMIC);
    let r = load(
        &urdf,
        &[
            JointLock {
                joint: "root_joint",
                value: Some(0.5),
            },
            JointLock {
                joint: "finger",
                value: Some(0.03),
            },
        ],
    )
    .expect("loads");
    assert_eq!(r.joint_names(), ["j1"]);
    let values: Vec<(&str, f64)> = r
        .locked
        .iter()
        .map(|l| (l.joint.as_str(), l.value))
        .collect();
    assert_eq!(
        values,
        [
            ("root_joint", 0.5),
            ("finger", 0.03),
            ("finger2", 2.0 * 0.03 + 0.1)
        ]
    );
    // The joint frame of j1 is turned by the locked root joint: its axis y
    // becomes (-sin 0.5, cos 0.5, 0) in the world.
    let j = r.jacobian(&[0.0], 0).expect("J");
    assert!((j[(3, 0)] + 0.5f64.sin()).abs() < 1e-15 && (j[(4, 0)] - 0.5f64.cos()).abs() < 1e-15);
}

#[test]
fn floating_and_planar_roots_load_only_when_named() {
    for kind in ["floating", "planar"] {
        let urdf = robot(kind, &inertial(0.01, 0.02, 0.025, 0.0), MIMIC);
        let e = refused(&urdf, &[], &["root_joint"]);
        assert!(
            matches!(&e, ModelError::UnsupportedJoint { joint, kind: k } if joint == "root_joint" && k == kind)
        );
        assert!(e.to_string().contains("lock it"), "{e}");
        let r = load(
            &urdf,
            &[JointLock {
                joint: "root_joint",
                value: None,
            }],
        )
        .expect("named");
        assert_eq!(r.joint_names(), ["j1"]);
        assert_eq!(r.locked[0].reason, LockReason::Named);
        let e = refused(
            &urdf,
            &[JointLock {
                joint: "root_joint",
                value: Some(0.1),
            }],
            &["root_joint"],
        );
        assert!(matches!(e, ModelError::BadLock { .. }));
    }
}

#[test]
fn bad_locks_are_refused_naming_the_joint() {
    let urdf = robot("revolute", &inertial(0.01, 0.02, 0.025, 0.0), MIMIC);
    let e = refused(
        &urdf,
        &[JointLock {
            joint: "elbow",
            value: None,
        }],
        &["elbow"],
    );
    assert!(matches!(e, ModelError::UnknownJoint { .. }));
    let e = refused(
        &urdf,
        &[JointLock {
            joint: "tool_joint",
            value: None,
        }],
        &["tool_joint"],
    );
    assert!(matches!(e, ModelError::BadLock { .. }));
    let e = refused(
        &urdf,
        &[JointLock {
            joint: "finger",
            value: Some(0.5),
        }],
        &["finger"],
    );
    assert!(
        matches!(&e, ModelError::BadLock { reason, .. } if reason.contains("outside its limits"))
    );
    let e = refused(
        &urdf,
        &[JointLock {
            joint: "j1",
            value: Some(f64::NAN),
        }],
        &["j1"],
    );
    assert!(matches!(e, ModelError::NonFinite { .. }));
    let twice = [
        JointLock {
            joint: "finger",
            value: None,
        },
        JointLock {
            joint: "finger",
            value: None,
        },
    ];
    assert!(matches!(
        refused(&urdf, &twice, &["finger"]),
        ModelError::BadLock { .. }
    ));
    // Locking every moving joint leaves the end effector without one.
    let all = [
        JointLock {
            joint: "root_joint",
            value: None,
        },
        JointLock {
            joint: "j1",
            value: None,
        },
    ];
    assert!(matches!(
        refused(&urdf, &all, &["tool"]),
        ModelError::NoMovingJoint { .. }
    ));
}

#[test]
fn a_mimic_of_a_moving_joint_is_refused() {
    let urdf = robot(
        "revolute",
        &inertial(0.01, 0.02, 0.025, 0.0),
        r#"<mimic joint="j1"/>"#,
    );
    let e = refused(&urdf, &[], &["finger2", "j1"]);
    assert!(matches!(e, ModelError::MimicOfMovingJoint { .. }));
    let urdf = robot(
        "revolute",
        &inertial(0.01, 0.02, 0.025, 0.0),
        r#"<mimic joint="nothing"/>"#,
    );
    assert!(matches!(
        refused(&urdf, &[], &["finger2", "nothing"]),
        ModelError::BadLock { .. }
    ));
}

#[test]
fn inertia_rounding_is_accepted_and_noted_and_beyond_it_refused() {
    let largest = 0.025;
    let tiny = 0.1 * INERTIA_TOLERANCE * largest;
    // Smallest moment -tiny: accepted and noted.
    let urdf = robot("revolute", &inertial(-tiny, largest, largest, 0.0), MIMIC);
    let r = load(&urdf, &[]).expect("rounding accepted");
    assert_eq!(r.inertia_notes.len(), 1);
    assert_eq!(r.inertia_notes[0].link, "arm");
    assert!(r.inertia_notes[0].moments[0] < 0.0);
    // Triangle inequality broken by less than the tolerance: noted.
    let urdf = robot("revolute", &inertial(0.01, 0.015, 0.025 + tiny, 0.0), MIMIC);
    assert_eq!(
        load(&urdf, &[]).expect("accepted").inertia_notes[0].link,
        "arm"
    );
    // Beyond the tolerance: refused, naming the link and the numbers.
    let far = 10.0 * INERTIA_TOLERANCE * largest;
    let urdf = robot("revolute", &inertial(-far, largest, largest, 0.0), MIMIC);
    let e = refused(&urdf, &[], &["arm"]);
    assert!(matches!(e, ModelError::InertiaNotPositiveDefinite { .. }));
    assert!(e.to_string().contains(&format!("{:e}", -far)), "{e}");
    let urdf = robot("revolute", &inertial(0.01, 0.015, 0.025 + far, 0.0), MIMIC);
    assert!(matches!(
        refused(&urdf, &[], &["arm"]),
        ModelError::InertiaTriangleInequality { .. }
    ));
    // A clean inertia has no note.
    let urdf = robot("revolute", &inertial(0.01, 0.02, 0.025, 0.0), MIMIC);
    assert!(load(&urdf, &[]).expect("loads").inertia_notes.is_empty());
}

#[test]
fn massless_links_are_frames_but_mass_without_inertia_rules_hold() {
    // A massless arm link: the body still moves the fingers' mass.
    let zero = r#"<inertial><mass value="0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>"#;
    assert!(load(&robot("revolute", zero, MIMIC), &[]).is_ok());
    let inertia_only = r#"<inertial><mass value="0"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>"#;
    let e = refused(&robot("revolute", inertia_only, MIMIC), &[], &["arm"]);
    assert!(matches!(e, ModelError::MasslessInertia { .. }));
    let negative = r#"<inertial><mass value="-1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>"#;
    let e = refused(&robot("revolute", negative, MIMIC), &[], &["arm"]);
    assert!(matches!(e, ModelError::NonPositiveMass { .. }));
}

#[test]
fn links_welded_to_the_root_do_not_enter_the_dynamics() {
    // A CAD inertia far outside the physical set on a link fixed to the base
    // (an antenna) is not used, so not refused.
    let bad = inertial(2.4e-8, 2.8e-8, 3.8e-8, 6.1e-8);
    let urdf = robot("revolute", &inertial(0.01, 0.02, 0.025, 0.0), MIMIC).replace(
        "</robot>",
        &format!(r#"<link name="antenna">{bad}</link><joint name="antenna_joint" type="fixed"><parent link="base"/><child link="antenna"/></joint></robot>"#),
    );
    assert!(load(&urdf, &[]).is_ok());
    // The same inertia on the arm is refused.
    assert!(matches!(
        refused(&robot("revolute", &bad, MIMIC), &[], &["arm"]),
        ModelError::InertiaNotPositiveDefinite { .. }
    ));
}
