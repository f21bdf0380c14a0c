//! The numerical inverse kinematics of the whole robot on real robots: two
//! Pandas, TIAGo dual (arms sharing the torso lift joint) and Baxter, from
//! the committed `example-robot-data` URDFs. Every solution is checked by
//! forward kinematics, against the joint limits, and for the first-order
//! optimality of "nearest the rest posture" (the step toward the rest
//! posture has no component left in the null space of the stacked
//! Jacobian).

use nalgebra::{DMatrix, Vector3};
use scout_dyn::{IkSettings, JointLock, ModelError, Robot, UrdfOptions};
use test_support::robots::{tiago, two_pandas, two_pandas_q0, PANDA_Q0};

fn data_file(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/example-robot-data")
        .join(name)
}

fn baxter() -> Robot {
    Robot::from_urdf_file(
        &data_file("baxter.urdf"),
        &["left_gripper", "right_gripper"],
    )
    .expect("Baxter")
}

fn positions(robot: &Robot, q: &[f64]) -> Vec<Vector3<f64>> {
    (0..robot.chains.len())
        .map(|i| robot.forward_kinematics(q, i).expect("FK").translation)
        .collect()
}

fn middle(robot: &Robot) -> Vec<f64> {
    robot
        .bodies
        .iter()
        .map(|b| {
            if b.lower.is_finite() && b.upper.is_finite() {
                0.5 * (b.lower + b.upper)
            } else {
                0.0
            }
        })
        .collect()
}

/// Solves for the end-effector positions of `q_target` from `rest`, and
/// checks the solution: targets hit to 1e-10 m, inside the limits, no
/// farther from the rest posture than `q_target`, and first-order optimal.
fn solve_and_check(name: &str, robot: &Robot, q_target: &[f64], rest: &[f64]) -> Vec<f64> {
    let targets = positions(robot, q_target);
    let q = robot
        .inverse_kinematics_all(&targets, rest, &IkSettings::default())
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    for (i, (p, t)) in positions(robot, &q).iter().zip(&targets).enumerate() {
        assert!(
            (p - t).norm() < 1e-10,
            "{name} end effector {i}: {p} vs {t}"
        );
    }
    let mut at_limit = vec![false; robot.dof()];
    for (k, (b, v)) in robot.bodies.iter().zip(&q).enumerate() {
        assert!(
            *v >= b.lower && *v <= b.upper,
            "{name}: joint {} at {v} outside [{}, {}]",
            b.joint,
            b.lower,
            b.upper
        );
        at_limit[k] = *v <= b.lower + 1e-9 || *v >= b.upper - 1e-9;
    }
    let d = |a: &[f64]| -> f64 { a.iter().zip(rest).map(|(x, r)| (x - r).powi(2)).sum() };
    assert!(
        d(&q) <= d(q_target) + 1e-12,
        "{name}: farther from rest than the target posture"
    );
    // Stationarity: (q_rest - q) restricted to the joints not at a limit is
    // in the row space of the stacked position Jacobian (those columns).
    let m = robot.chains.len();
    let mut j = DMatrix::zeros(3 * m, robot.dof());
    for i in 0..m {
        let ji = robot.position_jacobian(&q, i).expect("Jacobian");
        j.rows_mut(3 * i, 3).copy_from(&ji);
    }
    let free: Vec<usize> = (0..robot.dof()).filter(|&k| !at_limit[k]).collect();
    let jf = DMatrix::from_fn(3 * m, free.len(), |r, c| j[(r, free[c])]);
    let z = nalgebra::DVector::from_fn(free.len(), |c, _| rest[free[c]] - q[free[c]]);
    let svd = jf.clone().svd(true, true);
    let projected = &z - svd.solve(&(&jf * &z), 1e-12).expect("solve");
    assert!(
        projected.norm() < 1e-7 * (1.0 + z.norm()),
        "{name}: null-space part of the rest pull {}",
        projected.norm()
    );
    q
}

#[test]
fn two_pandas_reach_both_targets_nearest_the_rest_posture() {
    let robot = two_pandas();
    let rest = two_pandas_q0();
    // Each hand moved by a few centimetres to a posture away from the rest.
    let mut q_target = rest.clone();
    for (k, dq) in [0.2, 0.15, -0.1, 0.25, 0.1, -0.2, 0.3].iter().enumerate() {
        q_target[k] += dq;
        q_target[7 + k] -= 0.5 * dq;
    }
    let q = solve_and_check("two Pandas", &robot, &q_target, &rest);
    // Redundant arms: the solution is not the generating posture.
    let dq: f64 = q.iter().zip(&q_target).map(|(a, b)| (a - b).abs()).sum();
    assert!(dq > 1e-3, "{q:?}");
    // Deterministic.
    let targets = positions(&robot, &q_target);
    let again = robot
        .inverse_kinematics_all(&targets, &rest, &IkSettings::default())
        .expect("again");
    assert_eq!(q, again);
    // At the rest posture's own end-effector positions the rest posture is
    // the answer.
    let q = solve_and_check("two Pandas at rest", &robot, &rest, &rest);
    assert!(q.iter().zip(&rest).all(|(a, b)| (a - b).abs() < 1e-9));
}

#[test]
fn tiago_solves_both_arms_jointly_through_the_shared_torso() {
    let robot = tiago();
    assert!(!robot.chains_independent());
    let rest = middle(&robot);
    let mut q_target = rest.clone();
    for (k, v) in q_target.iter_mut().enumerate() {
        *v += 0.15 * ((k as f64) * 1.3).sin();
    }
    let q = solve_and_check("TIAGo", &robot, &q_target, &rest);
    // Both targets raised by 5 cm: reachable by the torso lift alone, so the
    // solution nearest the rest moves the torso (shared by both chains).
    let shared = robot.chains[0]
        .joints
        .iter()
        .copied()
        .find(|j| robot.chains[1].joints.contains(j))
        .expect("a shared joint");
    let up: Vec<Vector3<f64>> = positions(&robot, &q)
        .iter()
        .map(|p| p + Vector3::new(0.0, 0.0, 0.05))
        .collect();
    let q_up = robot
        .inverse_kinematics_all(&up, &q, &IkSettings::default())
        .expect("raised targets");
    for (p, t) in positions(&robot, &q_up).iter().zip(&up) {
        assert!((p - t).norm() < 1e-10);
    }
    assert!(
        q_up[shared] - q[shared] > 1e-3,
        "torso {} -> {}",
        q[shared],
        q_up[shared]
    );
}

#[test]
fn baxter_reaches_targets_of_both_grippers() {
    let robot = baxter();
    let rest = middle(&robot);
    let mut q_target = rest.clone();
    for (k, v) in q_target.iter_mut().enumerate() {
        *v += 0.2 * ((k as f64) * 0.7).cos();
    }
    solve_and_check("Baxter", &robot, &q_target, &rest);
}

#[test]
fn a_target_out_of_reach_names_the_end_effector() {
    let robot = two_pandas();
    let rest = two_pandas_q0();
    let mut targets = positions(&robot, &rest);
    targets[1] += Vector3::new(3.0, 0.0, 0.0);
    match robot.inverse_kinematics_all(&targets, &rest, &IkSettings::default()) {
        Err(ModelError::IkTargetUnreachable {
            end_effector,
            residual,
            ..
        }) => {
            assert_eq!(end_effector, robot.chains[1].end_effector);
            // A Panda reaches about 1.2 m from its shoulder at most.
            assert!(residual > 1.5, "{residual}");
        }
        other => panic!("{other:?}"),
    }
}

/// A Panda moving only joints 1, 2 and 4 (the others locked at 0): a 3-DOF
/// position problem with finitely many solutions.
fn panda_124() -> Robot {
    let text = std::fs::read_to_string(data_file("panda.urdf")).expect("panda.urdf");
    let locked: Vec<JointLock> = [
        "panda_joint3",
        "panda_joint5",
        "panda_joint6",
        "panda_joint7",
    ]
    .iter()
    .map(|joint| JointLock {
        joint,
        value: Some(0.0),
    })
    .collect();
    Robot::from_urdf_with(
        &text,
        &UrdfOptions {
            end_effectors: &["panda_hand"],
            locked: &locked,
        },
    )
    .expect("Panda, joints 1, 2, 4")
}

#[test]
fn a_target_that_needs_a_joint_beyond_its_limit_names_the_joint() {
    let robot = panda_124();
    assert_eq!(
        robot.joint_names(),
        ["panda_joint1", "panda_joint2", "panda_joint4"]
    );
    let limit = robot.bodies[1].upper;
    assert!((limit - 1.7628).abs() < 1e-9, "{limit}");
    // The shoulder tipped forward past its limit, the elbow nearly straight:
    // the other elbow branch tips the shoulder farther still, and turning
    // joint 1 by half a turn is outside its +-2.8973 rad.
    let target = positions(&robot, &[0.0, 2.1, -0.3]);
    match robot.inverse_kinematics_all(&target, &[0.0, 0.0, -1.5], &IkSettings::default()) {
        Err(ModelError::OutsideJointLimits { joint, value, .. }) => {
            assert_eq!(joint, "panda_joint2");
            assert!(value > limit, "{value}");
        }
        other => panic!("{other:?}"),
    }
    // Inside the limit the same arm reaches.
    let target = positions(&robot, &[0.0, 1.5, -0.3]);
    let q = robot
        .inverse_kinematics_all(&target, &[0.0, 0.0, -1.5], &IkSettings::default())
        .expect("inside the limits");
    assert!((positions(&robot, &q)[0] - target[0]).norm() < 1e-10);
}

#[test]
fn a_target_on_a_joint_axis_is_singular() {
    // The Scout's right arm with its tip on the axis of joint 1: joint 1
    // does not move the tip, the position Jacobian has rank 2.
    let robot = Robot::scout();
    let q0 = [0.3, -0.4, -1.2, -0.3, -0.4, -1.2];
    let mut targets = positions(&robot, &q0);
    let base = robot.bodies[robot.chains[0].joints[0]].origin.translation;
    targets[0] = Vector3::new(base.x, base.y, base.z + 0.25);
    match robot.inverse_kinematics_all(&targets, &q0, &IkSettings::default()) {
        Err(ModelError::IkSingular {
            end_effector,
            sigma_min,
            threshold,
        }) => {
            assert_eq!(end_effector, "r_ee");
            assert!(sigma_min < threshold, "{sigma_min}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn bad_arguments_are_errors() {
    let robot = two_pandas();
    let rest = two_pandas_q0();
    let targets = positions(&robot, &rest);
    let s = IkSettings::default();
    assert!(matches!(
        robot.inverse_kinematics_all(&targets[..1], &rest, &s),
        Err(ModelError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        robot.inverse_kinematics_all(&targets, &PANDA_Q0, &s),
        Err(ModelError::DimensionMismatch { .. })
    ));
    let mut bad = targets.clone();
    bad[0].x = f64::NAN;
    assert!(matches!(
        robot.inverse_kinematics_all(&bad, &rest, &s),
        Err(ModelError::NonFinite { .. })
    ));
    let zero = IkSettings {
        tolerance: 0.0,
        ..s
    };
    assert!(robot
        .inverse_kinematics_all(&targets, &rest, &zero)
        .is_err());
}
