//! Robots composed of single-arm URDFs ([`Robot::compose`]) against
//! independent models of the same robots: a two-arm URDF written by hand
//! (text), each arm alone with its base moved (the mass matrix does not
//! depend on where the base is; gravity turns with it), and Pinocchio's
//! `appendModel` (reference values from `scripts/make_compose_reference.py`).

use nalgebra::{DMatrix, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use scout_dyn::{ArmSpec, JointLock, ModelError, Robot, Transform};

fn data_file(name: &str) -> String {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/example-robot-data")
        .join(name);
    std::fs::read_to_string(path).expect("committed URDF")
}

fn panda_arm<'a>(urdf: &'a str, prefix: &'a str, xyz: [f64; 3], rpy: [f64; 3]) -> ArmSpec<'a> {
    ArmSpec {
        urdf,
        prefix,
        xyz,
        rpy,
        end_effector: "panda_hand",
        locked: &[],
    }
}

/// Two Pandas 1 m apart along y as one URDF written by text substitution:
/// the independent composition.
fn two_pandas_by_text(panda: &str) -> Robot {
    let start = panda.find('>').expect("xml tag") + 1;
    let body_start = panda[start..].find("<link").expect("first link") + start;
    let end = panda.rfind("</robot>").expect("closing tag");
    let body = |prefix: &str| {
        panda[body_start..end]
            .replace("name=\"panda_", &format!("name=\"{prefix}panda_"))
            .replace("link=\"panda_", &format!("link=\"{prefix}panda_"))
            .replace("joint=\"panda_", &format!("joint=\"{prefix}panda_"))
    };
    let urdf = format!(
        r#"<robot name="two_pandas"><link name="world"/>
  <joint name="a" type="fixed"><parent link="world"/><child link="l_panda_link0"/>
    <origin xyz="0 0.5 0"/></joint>
  <joint name="b" type="fixed"><parent link="world"/><child link="r_panda_link0"/>
    <origin xyz="0 -0.5 0"/></joint>
  {}{}</robot>"#,
        body("l_"),
        body("r_")
    );
    Robot::from_urdf_str(&urdf, &["l_panda_hand", "r_panda_hand"]).expect("two Pandas by text")
}

/// Uniform joint positions inside the limits (at most +-pi), velocities in [-1, 1].
fn random_state(robot: &Robot, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
    let q = robot
        .bodies
        .iter()
        .map(|b| rng.random_range(b.lower.max(-3.1)..=b.upper.min(3.1)))
        .collect();
    let qd = (0..robot.dof())
        .map(|_| rng.random_range(-1.0..=1.0))
        .collect();
    (q, qd)
}

fn max_abs(m: &DMatrix<f64>) -> f64 {
    m.abs().max()
}

#[test]
fn two_composed_pandas_are_the_two_pandas_written_by_hand() {
    let panda = data_file("panda.urdf");
    let composed = Robot::compose(
        "two_pandas",
        &[
            panda_arm(&panda, "l_", [0.0, 0.5, 0.0], [0.0; 3]),
            panda_arm(&panda, "r_", [0.0, -0.5, 0.0], [0.0; 3]),
        ],
    )
    .expect("composed");
    // The written tree reads back as the same robot (mimic joints, limits,
    // dynamics kept).
    let back = Robot::from_urdf_str(&composed.urdf, &["l_panda_hand", "r_panda_hand"])
        .expect("composed URDF reads back");
    assert_eq!(back, composed.robot);
    let composed = composed.robot;
    let by_text = two_pandas_by_text(&panda);
    assert_eq!(composed.joint_names(), by_text.joint_names());
    assert_eq!(composed.locked, by_text.locked);
    // The same model to the bit: bodies, chains, locks.
    assert_eq!(composed, by_text);
    assert_eq!(test_support::robots::two_pandas(), composed);
    let layout = composed.layout();
    assert_eq!(layout.arm_dofs(), [7, 7]);
    assert!(!layout.shared_joints);
    assert_eq!(
        layout.joint_blocks(),
        [(0..7).collect::<Vec<_>>(), (7..14).collect()]
    );
    let mut rng = ChaCha8Rng::seed_from_u64(15);
    for _ in 0..20 {
        let (q, qd) = random_state(&composed, &mut rng);
        let pairs = [
            (
                "M",
                composed.mass_matrix(&q).expect("M"),
                by_text.mass_matrix(&q).expect("M"),
            ),
            (
                "C",
                composed.coriolis_matrix(&q, &qd).expect("C"),
                by_text.coriolis_matrix(&q, &qd).expect("C"),
            ),
            (
                "G",
                DMatrix::from_column_slice(
                    14,
                    1,
                    composed.gravity_torque(&q).expect("G").as_slice(),
                ),
                DMatrix::from_column_slice(
                    14,
                    1,
                    by_text.gravity_torque(&q).expect("G").as_slice(),
                ),
            ),
        ];
        for (what, a, b) in pairs {
            let err = max_abs(&(&a - &b));
            assert!(err <= 1e-12 * max_abs(&b).max(1.0), "{what}: {err:e}");
        }
        for ee in 0..2 {
            let a = composed.forward_kinematics(&q, ee).expect("pose");
            let b = by_text.forward_kinematics(&q, ee).expect("pose");
            assert!((a.translation - b.translation).norm() <= 1e-12, "ee {ee}");
            assert!((a.rotation - b.rotation).norm() <= 1e-12, "ee {ee}");
        }
    }
}

/// Two Pandas and a UR5, turned and raised: each arm's block of `M` is the arm
/// alone's `M`, its gravity torques the arm alone's with gravity turned into
/// the arm's frame, its end effector the arm alone's moved by the mount.
#[test]
fn a_three_arm_robot_is_its_arms_on_their_mounts() {
    let panda = data_file("panda.urdf");
    let ur5 = data_file("ur5.urdf");
    let finger = [JointLock {
        joint: "panda_finger_joint1",
        value: Some(0.02),
    }];
    let arms = [
        ArmSpec {
            locked: &finger,
            ..panda_arm(&panda, "a_", [0.0, 0.6, 0.0], [0.0, 0.0, -1.2])
        },
        panda_arm(&panda, "b_", [0.1, -0.6, 0.2], [0.3, -0.2, 2.0]),
        ArmSpec {
            urdf: &ur5,
            prefix: "c_",
            xyz: [1.0, 0.0, 0.4],
            rpy: [std::f64::consts::PI, 0.0, 0.5],
            end_effector: "tool0",
            locked: &[],
        },
    ];
    let robot = Robot::compose("trio", &arms).expect("composed").robot;
    let layout = robot.layout();
    assert_eq!(layout.arm_count(), 3);
    assert_eq!(layout.arm_dofs(), [7, 7, 6]);
    assert_eq!((layout.states(), layout.inputs()), (40, 20));
    assert!(!layout.shared_joints);
    assert_eq!(robot.chains[2].end_effector, "c_tool0");
    let locked: Vec<(&str, f64)> = robot
        .locked
        .iter()
        .map(|l| (l.joint.as_str(), l.value))
        .collect();
    assert!(
        locked.contains(&("a_panda_finger_joint1", 0.02)),
        "{locked:?}"
    );
    assert!(
        locked.contains(&("a_panda_finger_joint2", 0.02)),
        "{locked:?}"
    );

    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..10 {
        let (q, _) = random_state(&robot, &mut rng);
        let m = robot.mass_matrix(&q).expect("M");
        let g = robot.gravity_torque(&q).expect("G");
        for (a, arm) in arms.iter().enumerate() {
            let joints = &layout.arms[a].joints;
            let qa: Vec<f64> = joints.iter().map(|&j| q[j]).collect();
            let mount = Transform::from_xyz_rpy(arm.xyz, arm.rpy);
            let mut alone = Robot::from_urdf_with(
                arm.urdf,
                &scout_dyn::UrdfOptions {
                    end_effectors: &[arm.end_effector],
                    locked: arm.locked,
                },
            )
            .expect("arm alone");
            let ma = alone.mass_matrix(&qa).expect("M alone");
            let block =
                DMatrix::from_fn(joints.len(), joints.len(), |r, c| m[(joints[r], joints[c])]);
            let err = max_abs(&(&block - &ma));
            assert!(err <= 1e-12 * max_abs(&ma).max(1.0), "arm {a} M: {err:e}");
            // Other arms' joints do not couple.
            for r in 0..robot.dof() {
                for &c in joints {
                    if !joints.contains(&r) {
                        assert_eq!(m[(r, c)], 0.0, "M[{r}, {c}]");
                    }
                }
            }
            alone.gravity = mount.rotation.transpose() * robot.gravity;
            let ga = alone.gravity_torque(&qa).expect("G alone");
            for (k, &j) in joints.iter().enumerate() {
                assert!(
                    (g[j] - ga[k]).abs() <= 1e-12 * ga.amax().max(1.0),
                    "arm {a} G"
                );
            }
            let pose = robot.forward_kinematics(&q, a).expect("pose");
            let pa = mount.compose(&alone.forward_kinematics(&qa, 0).expect("pose alone"));
            assert!(
                (pose.translation - pa.translation).norm() <= 1e-12,
                "arm {a}"
            );
            assert!((pose.rotation - pa.rotation).norm() <= 1e-12, "arm {a}");
        }
    }
    // Gravity is along -z of the common base, whatever the mounts.
    assert_eq!(robot.gravity, Vector3::new(0.0, 0.0, -scout_dyn::GRAVITY));
}

#[test]
fn two_arms_with_one_prefix_are_refused() {
    let panda = data_file("panda.urdf");
    let e = Robot::compose(
        "twins",
        &[
            panda_arm(&panda, "p_", [0.0; 3], [0.0; 3]),
            panda_arm(&panda, "q_", [0.0, 1.0, 0.0], [0.0; 3]),
            panda_arm(&panda, "p_", [0.0, 2.0, 0.0], [0.0; 3]),
        ],
    )
    .expect_err("duplicate prefix");
    assert_eq!(
        e,
        ModelError::DuplicatePrefix {
            prefix: "p_".into(),
            first: 0,
            second: 2
        }
    );
    assert!(e.to_string().contains("'p_'"), "{e}");
}

#[test]
fn an_end_effector_that_does_not_exist_is_named_with_its_arm() {
    let panda = data_file("panda.urdf");
    let e = Robot::compose(
        "two",
        &[
            panda_arm(&panda, "l_", [0.0; 3], [0.0; 3]),
            ArmSpec {
                end_effector: "panda_hnd",
                ..panda_arm(&panda, "r_", [0.0, 1.0, 0.0], [0.0; 3])
            },
        ],
    )
    .expect_err("no such link");
    let ModelError::Arm {
        index,
        prefix,
        error,
    } = &e
    else {
        panic!("{e:?}");
    };
    assert_eq!((*index, prefix.as_str()), (1, "r_"));
    assert_eq!(
        **error,
        ModelError::UnknownLink {
            link: "panda_hnd".into()
        }
    );
    let msg = e.to_string();
    assert!(
        msg.contains("arm 1") && msg.contains("'panda_hnd'"),
        "{msg}"
    );
}

#[test]
fn a_bad_mount_pose_or_lock_is_named_with_its_arm() {
    let panda = data_file("panda.urdf");
    for (xyz, rpy, what) in [
        ([0.0, f64::NAN, 0.0], [0.0; 3], "mount xyz"),
        ([0.0; 3], [0.0, 0.0, f64::INFINITY], "mount rpy"),
    ] {
        let e = Robot::compose("one", &[panda_arm(&panda, "", xyz, rpy)]).expect_err(what);
        let msg = e.to_string();
        assert!(msg.contains("arm 0") && msg.contains(what), "{msg}");
    }
    let lock = [JointLock {
        joint: "panda_elbow",
        value: None,
    }];
    let e = Robot::compose(
        "one",
        &[ArmSpec {
            locked: &lock,
            ..panda_arm(&panda, "x_", [0.0; 3], [0.0; 3])
        }],
    )
    .expect_err("unknown joint");
    let msg = e.to_string();
    assert!(
        msg.contains("arm 0") && msg.contains("'panda_elbow'"),
        "{msg}"
    );
}

#[test]
fn names_that_collide_after_prefixing_are_refused() {
    // An arm whose root is called like the common base link.
    let urdf = data_file("panda.urdf").replace("panda_link0", "world");
    let e = Robot::compose("one", &[panda_arm(&urdf, "", [0.0; 3], [0.0; 3])])
        .expect_err("two links 'world'");
    assert_eq!(
        e,
        ModelError::DuplicateName {
            what: "link",
            name: "world".into()
        }
    );
}

fn numbers(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

fn rows(v: &serde_json::Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = v.as_array().expect("rows").iter().map(numbers).collect();
    DMatrix::from_fn(rows.len(), rows[0].len(), |r, c| rows[r][c])
}

fn three(v: &serde_json::Value) -> [f64; 3] {
    let n = numbers(v);
    [n[0], n[1], n[2]]
}

/// Two Pandas composed on turned mounts against Pinocchio's `appendModel`
/// of the same two arms (`data/pinocchio_compose.json`): `M`, `C`, `G` and
/// both hands' poses, within 1e-10 of each quantity's scale.
#[test]
fn two_composed_pandas_match_pinocchios_append_model() {
    let reference: serde_json::Value =
        serde_json::from_str(include_str!("data/pinocchio_compose.json")).expect("JSON");
    let panda = data_file("panda.urdf");
    let prefixes: Vec<String> = reference["arms"]
        .as_array()
        .expect("arms")
        .iter()
        .map(|a| a["prefix"].as_str().expect("prefix").to_string())
        .collect();
    let arms: Vec<ArmSpec> = reference["arms"]
        .as_array()
        .expect("arms")
        .iter()
        .zip(&prefixes)
        .map(|(a, prefix)| panda_arm(&panda, prefix, three(&a["xyz"]), three(&a["rpy"])))
        .collect();
    let robot = Robot::compose("two_pandas", &arms).expect("composed").robot;
    let names: Vec<&str> = reference["joint_names"]
        .as_array()
        .expect("names")
        .iter()
        .map(|n| n.as_str().expect("name"))
        .collect();
    assert_eq!(robot.joint_names(), names);
    let close = |what: &str, ours: &DMatrix<f64>, theirs: &DMatrix<f64>| {
        let scale = max_abs(theirs).max(1.0);
        let err = max_abs(&(ours - theirs));
        assert!(err <= 1e-10 * scale, "{what}: {err:e} (scale {scale:e})");
    };
    let samples = reference["samples"].as_array().expect("samples");
    assert!(samples.len() >= 10);
    for s in samples {
        let (q, qd) = (numbers(&s["q"]), numbers(&s["qd"]));
        close("M", &robot.mass_matrix(&q).expect("M"), &rows(&s["M"]));
        close(
            "C",
            &robot.coriolis_matrix(&q, &qd).expect("C"),
            &rows(&s["C"]),
        );
        let g = robot.gravity_torque(&q).expect("G");
        let g_ref = numbers(&s["G"]);
        close(
            "G",
            &DMatrix::from_column_slice(g.len(), 1, g.as_slice()),
            &DMatrix::from_column_slice(g_ref.len(), 1, &g_ref),
        );
        for (ee, hand) in s["hands"].as_array().expect("hands").iter().enumerate() {
            let pose = robot.forward_kinematics(&q, ee).expect("pose");
            let p = numbers(&hand["translation"]);
            close(
                "hand position",
                &DMatrix::from_column_slice(3, 1, pose.translation.as_slice()),
                &DMatrix::from_column_slice(3, 1, &p),
            );
            close(
                "hand rotation",
                &DMatrix::from_fn(3, 3, |r, c| pose.rotation[(r, c)]),
                &rows(&hand["rotation"]),
            );
        }
    }
}
