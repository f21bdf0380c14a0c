//! The joint reference of any robot (`DynJointReference`): consistent with
//! the path in task space (forward kinematics, `J q_dot = v`,
//! `J q_ddot + J_dot q_dot = a`) and with itself (finite differences of `q`
//! against `q_dot`, of `q_dot` against `q_ddot`), on two Pandas and TIAGo
//! (shared torso); on the Scout equal to the closed-form reference; paths
//! that cannot be followed are errors naming the end effector or joint.

use dlcc::{DlccError, DynJointReference, JointReference, Path, ResolvedRateSettings, ZPath};
use nalgebra::{DVector, Vector3};
use osmc::DynReference;
use scout_dyn::{Elbow, JointLock, Robot, UrdfOptions};
use test_support::robots::{tiago, two_pandas, two_pandas_q0};

#[global_allocator]
static ALLOC: test_support::CountingAlloc = test_support::CountingAlloc;

fn positions(robot: &Robot, q: &[f64]) -> Vec<Vector3<f64>> {
    (0..robot.chains.len())
        .map(|i| robot.forward_kinematics(q, i).expect("FK").translation)
        .collect()
}

/// The grip centre of a posture and each end effector's offset from it.
fn grip_centre(robot: &Robot, q: &[f64]) -> (Vector3<f64>, Vec<Vector3<f64>>) {
    let p = positions(robot, q);
    let c = p.iter().sum::<Vector3<f64>>() / p.len() as f64;
    (c, p.iter().map(|x| x - c).collect())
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

/// Checks the reference at times between the grid nodes.
fn check_consistency(name: &str, r: &DynJointReference, task_tol: f64) {
    let robot = r.robot();
    let n = robot.dof();
    let m = robot.chains.len();
    let mut x = DynReference::zeros(n);
    let mut xp = DynReference::zeros(n);
    let mut xm = DynReference::zeros(n);
    let h = 1e-5;
    let duration = r.path().duration();
    let mut worst = [0.0f64; 5];
    for k in 0..97 {
        // Irrational-ish times, off the grid.
        let t = duration * (k as f64 + 0.5 + 0.3 * (k as f64).sin()) / 97.0;
        r.at_into(t, &mut x).expect("t");
        r.at_into(t + h, &mut xp).expect("t + h");
        r.at_into(t - h, &mut xm).expect("t - h");
        let c = r.path().sample(t);
        // Forward kinematics on the path.
        for (i, p) in positions(robot, x.q.as_slice()).iter().enumerate() {
            worst[0] = worst[0].max((p - (c.p + r.grips()[i])).norm());
        }
        // J q_dot = v and J q_ddot + J_dot q_dot = a, each end effector.
        for i in 0..m {
            let j = robot.position_jacobian(x.q.as_slice(), i).expect("J");
            worst[1] = worst[1].max((&j * &x.qd - c.v).norm());
            let jdqd = robot
                .jacobian_dot_qd(x.q.as_slice(), x.qd.as_slice(), i)
                .expect("J_dot q_dot");
            let acc = &j * &x.qdd + jdqd.fixed_rows::<3>(0);
            worst[2] = worst[2].max((acc - c.a).norm());
        }
        // Finite differences.
        let fd_qd = (&xp.q - &xm.q) / (2.0 * h);
        let fd_qdd = (&xp.qd - &xm.qd) / (2.0 * h);
        worst[3] = worst[3].max((&x.qd - fd_qd).amax());
        worst[4] = worst[4].max((&x.qdd - fd_qdd).amax());
        assert_eq!(x.object_position, c.p);
        assert_eq!(x.object_acceleration, c.a);
    }
    println!(
        "{name}: task {:.1e} m, J qd - v {:.1e} m/s, J qdd + Jd qd - a {:.1e} m/s^2, \
         qd - FD {:.1e}, qdd - FD {:.1e}",
        worst[0], worst[1], worst[2], worst[3], worst[4]
    );
    assert!(worst[0] < task_tol, "{name}: task error {:e} m", worst[0]);
    assert!(worst[1] < 1e-8, "{name}: J q_dot - v {:e} m/s", worst[1]);
    assert!(
        worst[2] < 1e-6,
        "{name}: J q_ddot + J_dot q_dot - a {:e}",
        worst[2]
    );
    assert!(
        worst[3] < 1e-8,
        "{name}: q_dot against FD of q {:e}",
        worst[3]
    );
    assert!(
        worst[4] < 1e-6,
        "{name}: q_ddot against FD of q_dot {:e}",
        worst[4]
    );
}

/// Two Pandas carrying a box forward and down from the grip centre of their
/// reference posture.
fn pandas_reference() -> DynJointReference {
    let robot = two_pandas();
    let rest = two_pandas_q0();
    let (c, grips) = grip_centre(&robot, &rest);
    let path = Path::waypoints(
        &[
            c,
            c + Vector3::new(0.1, 0.0, 0.05),
            c + Vector3::new(0.1, 0.0, -0.05),
        ],
        &[2.0, 2.0],
    )
    .expect("path");
    DynJointReference::new(
        &robot,
        &path,
        &grips,
        &rest,
        &ResolvedRateSettings::default(),
    )
    .expect("reference")
}

#[test]
fn two_pandas_follow_the_path_with_consistent_derivatives() {
    let r = pandas_reference();
    // The start posture is the rest posture: its own grip centre.
    let rest = two_pandas_q0();
    assert!(r
        .start()
        .iter()
        .zip(&rest)
        .all(|(a, b)| (a - b).abs() < 1e-9));
    check_consistency("two Pandas", &r, 1e-6);
    let s = r.survey();
    assert!(s.max_task_error < 1e-6, "{s:?}");
    assert!(
        s.min_limit_margin > 0.0 && s.min_singular_value > 0.01,
        "{s:?}"
    );
    assert_eq!(s.samples, 4001);
    // At rest at the end: the last posture, still.
    let mut x = DynReference::zeros(14);
    r.at_into(10.0, &mut x).expect("after the end");
    assert_eq!(x.qd.amax(), 0.0);
    let c = r.path().sample(4.0).p;
    for (i, p) in positions(r.robot(), x.q.as_slice()).iter().enumerate() {
        assert!((p - (c + r.grips()[i])).norm() < 1e-6);
    }
}

/// The part of `rest - q` that the end effectors' targets leave free: its
/// projection on the null space of the stacked position Jacobian at `q`.
fn null_space_pull(robot: &Robot, q: &[f64], rest: &[f64]) -> f64 {
    let m = robot.chains.len();
    let mut j = nalgebra::DMatrix::zeros(3 * m, robot.dof());
    for i in 0..m {
        j.rows_mut(3 * i, 3)
            .copy_from(&robot.position_jacobian(q, i).expect("J"));
    }
    let z = DVector::from_column_slice(rest) - DVector::from_column_slice(q);
    let svd = j.clone().svd(true, true);
    (&z - svd.solve(&(&j * &z), 1e-12).expect("solve")).norm()
}

#[test]
fn the_spare_joints_are_drawn_toward_the_rest_posture() {
    // Start at the Pandas' reference posture (the rest posture of the IK),
    // and draw the spare joints toward another posture along the path.
    let robot = two_pandas();
    let start = two_pandas_q0();
    let (c, grips) = grip_centre(&robot, &start);
    let path = Path::line(c, c + Vector3::new(0.15, 0.0, -0.05), 2.0).expect("line");
    let mut rest = start.clone();
    rest[2] += 0.4;
    rest[9] -= 0.4;
    let end_pull = |rest_gain: f64| {
        let s = ResolvedRateSettings {
            rest_gain,
            ..ResolvedRateSettings::default()
        };
        // The IK of the start rests at `start`; the path pulls toward `rest`.
        let r = DynJointReference::new(&robot, &path, &grips, &start, &s).expect("start");
        assert!(r
            .start()
            .iter()
            .zip(&start)
            .all(|(a, b)| (a - b).abs() < 1e-9));
        let r = DynJointReference::with_start(&robot, &path, &grips, r.start(), &rest, &s)
            .expect("reference");
        check_consistency("two Pandas, rest pull", &r, 1e-6);
        let mut x = DynReference::zeros(robot.dof());
        r.at_into(2.0, &mut x).expect("end");
        null_space_pull(&robot, x.q.as_slice(), &rest)
    };
    let at_start = null_space_pull(&robot, &start, &rest);
    let (free, pulled) = (end_pull(0.0), end_pull(5.0));
    println!("null-space pull toward rest: start {at_start:.3e}, end without {free:.3e}, with {pulled:.3e}");
    assert!(at_start > 0.1, "{at_start}");
    assert!(pulled < 0.1 * free, "{pulled} vs {free}");
}

#[test]
fn the_reference_is_evaluated_without_allocating() {
    let r = pandas_reference();
    let mut x = DynReference::zeros(r.dof());
    let count = test_support::allocations_in(|| {
        for k in 0..100 {
            r.at_into(k as f64 * 0.041, &mut x).expect("reference");
        }
    });
    assert_eq!(count, 0);
    let mut wrong = DynReference::zeros(6);
    assert!(matches!(
        r.at_into(0.0, &mut wrong),
        Err(DlccError::InvalidParameter { .. })
    ));
}

#[test]
fn tiago_follows_the_path_through_its_shared_torso() {
    let robot = tiago();
    assert!(!robot.chains_independent());
    let mut rest = middle(&robot);
    // Elbows bent, away from the stretched singularity.
    for (k, b) in robot.bodies.iter().enumerate() {
        if b.joint.ends_with("_4_joint") {
            rest[k] = 1.2;
        }
    }
    let (c, grips) = grip_centre(&robot, &rest);
    let path = Path::line(c, c + Vector3::new(0.05, 0.0, 0.08), 2.0).expect("line");
    let r = DynJointReference::new(
        &robot,
        &path,
        &grips,
        &rest,
        &ResolvedRateSettings::default(),
    )
    .expect("reference");
    check_consistency("TIAGo", &r, 1e-6);
}

fn scout_z() -> (Robot, Path, [Vector3<f64>; 2]) {
    let robot = Robot::scout();
    let grips = [Vector3::new(0.0, -0.15, 0.0), Vector3::new(0.0, 0.15, 0.0)];
    let path = Path::z_path(&ZPath {
        start: Vector3::new(0.05, 0.0, 0.3),
        across: Vector3::x(),
        down: -Vector3::z(),
        width: 0.1,
        height: 0.1,
        duration: 6.0,
        time_split: dlcc::TimeSplit::EqualSpeed,
    })
    .expect("Z path");
    (robot, path, grips)
}

#[test]
fn on_the_scout_it_equals_the_closed_form_reference() {
    let (robot, path, grips) = scout_z();
    let fixed = JointReference::from_path(&robot, &path, grips, Elbow::Down).expect("closed form");
    let q0 = fixed.at(0.0).expect("t = 0").q;
    let general = DynJointReference::new(
        &robot,
        &path,
        &grips,
        q0.as_slice(),
        &ResolvedRateSettings::default(),
    )
    .expect("resolved rate");
    let mut x = DynReference::zeros(6);
    let mut y = DynReference::zeros(6);
    let mut data = robot.data();
    let mut worst = [0.0f64; 3];
    for k in 0..=600 {
        let t = k as f64 * 0.01 + 0.0037;
        general.at_into(t, &mut x).expect("general");
        let f = fixed.at(t).expect("fixed");
        worst[0] = worst[0].max((&x.q - DVector::from_column_slice(f.q.as_slice())).amax());
        worst[1] = worst[1].max((&x.qd - DVector::from_column_slice(f.qd.as_slice())).amax());
        worst[2] = worst[2].max((&x.qdd - DVector::from_column_slice(f.qdd.as_slice())).amax());
        // The Scout's dynamic form is its fixed form.
        fixed.at_into(t, &mut data, &mut y).expect("dynamic form");
        assert_eq!(y.q.as_slice(), f.q.as_slice());
        assert_eq!(y.qd.as_slice(), f.qd.as_slice());
        assert_eq!(y.qdd.as_slice(), f.qdd.as_slice());
        assert_eq!(y.object_position, f.object_position);
        assert_eq!(y.object_acceleration, f.object_acceleration);
    }
    println!(
        "Scout, general against closed form: q {:.1e}, q_dot {:.1e}, q_ddot {:.1e}",
        worst[0], worst[1], worst[2]
    );
    assert!(worst[0] < 1e-9, "q {:e}", worst[0]);
    assert!(worst[1] < 1e-8, "q_dot {:e}", worst[1]);
    assert!(worst[2] < 1e-5, "q_ddot {:e}", worst[2]);
}

#[test]
fn a_stretched_arm_is_singular_where_the_closed_form_survey_says() {
    let robot = Robot::scout();
    let grips = [Vector3::new(0.0, -0.15, 0.0), Vector3::new(0.0, 0.15, 0.0)];
    let stretch = Path::line(
        Vector3::new(0.05, 0.0, 0.3),
        Vector3::new(0.5, 0.0, 0.3),
        2.0,
    )
    .expect("line");
    let t_fixed = match JointReference::from_path(&robot, &stretch, grips, Elbow::Down) {
        Err(DlccError::SingularJacobian { t, .. }) => t,
        other => panic!("{other:?}"),
    };
    let start = JointReference::from_path(
        &robot,
        &Path::line(stretch.sample(0.0).p, stretch.sample(0.0).p, 1.0).expect("rest"),
        grips,
        Elbow::Down,
    )
    .expect("start")
    .at(0.0)
    .expect("t = 0")
    .q;
    match DynJointReference::new(
        &robot,
        &stretch,
        &grips,
        start.as_slice(),
        &ResolvedRateSettings::default(),
    ) {
        Err(DlccError::SingularJacobian {
            t, arm, sigma_min, ..
        }) => {
            assert_eq!(arm, "r_ee");
            assert!(sigma_min < 0.01);
            // The closed-form survey samples every 2 ms.
            assert!((t - t_fixed).abs() < 3e-3, "{t} vs {t_fixed}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_path_past_a_joint_limit_names_the_joint_and_the_time() {
    // A Panda moving joints 1, 2 and 4 only: the end of the line needs
    // joint 2 past its 1.7628 rad limit (see scout-dyn's IK tests).
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../scout-dyn/tests/data/example-robot-data/panda.urdf");
    let text = std::fs::read_to_string(file).expect("panda.urdf");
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
    let robot = Robot::from_urdf_with(
        &text,
        &UrdfOptions {
            end_effectors: &["panda_hand"],
            locked: &locked,
        },
    )
    .expect("Panda");
    let a = positions(&robot, &[0.0, 1.3, -1.0])[0];
    let b = positions(&robot, &[0.0, 2.1, -1.0])[0];
    let path = Path::line(a, b, 2.0).expect("line");
    match DynJointReference::new(
        &robot,
        &path,
        &[Vector3::zeros()],
        &[0.0, 1.3, -1.0],
        &ResolvedRateSettings::default(),
    ) {
        Err(DlccError::JointLimit { joint, t, arm, .. }) => {
            assert_eq!(joint, "panda_joint2");
            assert_eq!(arm, "panda_hand");
            assert!(t > 0.0 && t < 2.0, "{t}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn bad_inputs_are_errors_naming_what_is_wrong() {
    let robot = two_pandas();
    let rest = two_pandas_q0();
    let (c, grips) = grip_centre(&robot, &rest);
    let path = Path::line(c, c + Vector3::x() * 0.05, 1.0).expect("line");
    let s = ResolvedRateSettings::default();
    match DynJointReference::new(&robot, &path, &grips[..1], &rest, &s) {
        Err(DlccError::InvalidParameter { name, .. }) => assert_eq!(name, "path.grip_offsets"),
        other => panic!("{other:?}"),
    }
    let far = Path::line(c + Vector3::x() * 3.0, c, 1.0).expect("line");
    match DynJointReference::new(&robot, &far, &grips, &rest, &s) {
        Err(e @ DlccError::Unreachable { .. }) => {
            let msg = e.to_string();
            assert!(
                msg.contains("panda_hand") && msg.contains("t = 0.0000 s"),
                "{msg}"
            );
        }
        other => panic!("{other:?}"),
    }
    assert!(DynJointReference::new(&robot, &path, &grips, &rest[..7], &s).is_err());
    let bad = ResolvedRateSettings { step: 0.0, ..s };
    assert!(DynJointReference::new(&robot, &path, &grips, &rest, &bad).is_err());
}
