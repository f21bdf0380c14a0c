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
