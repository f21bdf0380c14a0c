//! The control-loop calls allocate nothing: a counting global allocator
//! watches `Robot::terms`, `Robot::sdc_into`, `Robot::rnea_into` and
//! `Robot::forward_dynamics` after the workspace is made.

use nalgebra::{SMatrix, SVector};
use scout_dyn::{Robot, Terms};
use test_support::scout::{STATE_Q, STATE_QD};

#[global_allocator]
static ALLOC: test_support::CountingAlloc = test_support::CountingAlloc;

#[test]
fn control_loop_calls_do_not_allocate() {
    let robot = Robot::scout();
    let mut data = robot.data();
    let mut terms = Terms::<6, 2>::default();
    let mut a = SMatrix::<f64, 12, 12>::zeros();
    let mut b = SMatrix::<f64, 12, 6>::zeros();
    let mut tau = SVector::<f64, 6>::zeros();
    let mut qdd = [0.0; 6];
    // Warm up once (nothing lazily allocated may hide in the first call).
    robot
        .terms(&mut data, &STATE_Q, &STATE_QD, &mut terms)
        .expect("terms");
    let n = test_support::allocations_in(|| {
        for _ in 0..100 {
            robot
                .terms(&mut data, &STATE_Q, &STATE_QD, &mut terms)
                .expect("terms");
            robot.sdc_into(&mut data, &mut a, &mut b).expect("sdc");
            robot
                .rnea_into(&mut data, &qdd.clone(), &mut tau)
                .expect("rnea");
            robot
                .forward_dynamics(&mut data, &[0.1; 6], &mut qdd)
                .expect("fd");
        }
    });
    assert_eq!(n, 0, "heap allocations in the control-loop calls");
}

/// The same for real robots loaded from their makers' URDFs (copies of
/// `example-robot-data`): M, C, G and every end effector's Jacobian and
/// `J_dot q_dot` into dynamic-size outputs made once, on an arm (Panda,
/// fingers locked), two arms (Baxter) and a tree whose arms share a torso
/// joint (TIAGo dual).
#[test]
fn real_robots_dynamics_do_not_allocate() {
    use nalgebra::{DMatrix, DVector};
    let dir =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/example-robot-data");
    for (file, ees) in [
        ("panda.urdf", &["panda_hand"][..]),
        ("baxter.urdf", &["left_gripper", "right_gripper"][..]),
        (
            "tiago_dual.urdf",
            &["arm_left_tool_link", "arm_right_tool_link"][..],
        ),
    ] {
        let robot = Robot::from_urdf_file(&dir.join(file), ees).expect(file);
        let n = robot.dof();
        let q: Vec<f64> = (0..n).map(|k| 0.1 * k as f64 - 0.2).collect();
        let qd = vec![0.3; n];
        let mut data = robot.data();
        let mut m = DMatrix::zeros(n, n);
        let mut c = DMatrix::zeros(n, n);
        let mut g = DVector::zeros(n);
        let mut jac = vec![DMatrix::zeros(6, n); robot.chains.len()];
        let mut jdqd = nalgebra::Vector6::zeros();
        let mut calls = || {
            robot.update(&mut data, &q, &qd).expect("update");
            robot.mass_matrix_into(&data, &mut m).expect("M");
            robot.coriolis_matrix_into(&mut data, &mut c).expect("C");
            robot.gravity_into(&data, &mut g).expect("G");
            for (e, j) in jac.iter_mut().enumerate() {
                robot.jacobian_into(&data, e, j).expect("J");
                robot
                    .jacobian_dot_qd_into(&data, e, &mut jdqd)
                    .expect("J_dot q_dot");
            }
        };
        calls();
        let count = test_support::allocations_in(|| {
            for _ in 0..20 {
                calls();
            }
        });
        assert_eq!(count, 0, "heap allocations in the dynamics of {file}");
    }
}
