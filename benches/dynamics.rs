//! Model evaluation on the embedded Scout (two 3-DOF arms) and on real robots.
//!
//! `scout-dyn/terms`: M + C + G + both end-effector Jacobians in one
//! allocation-free call, what every control step evaluates (budget in
//! `benches/budgets.toml`, instructions in `benches/instruction_budgets.toml`).
//! `robots/panda_mcgj`, `robots/baxter_mcgj`: M + C + G + every end
//! effector's Jacobian of the Panda (7 joints, fingers locked) and Baxter (two
//! 7-joint arms, head and fingers locked), from the URDFs of
//! `example-robot-data` copied into `crates/scout-dyn/tests/data`; Pinocchio's
//! crba + computeCoriolisMatrix + computeGeneralizedGravity + frame Jacobians
//! on the same URDFs are timed by `py/bench/bench_robots.py`.

mod harness;

use criterion::{criterion_group, Criterion};
use nalgebra::{DMatrix, DVector, SMatrix, SVector};
use scout_dyn::{Robot, Terms};
use std::hint::black_box;
use test_support::scout::{STATE_Q as Q, STATE_QD as QD};

fn dynamics(c: &mut Criterion) {
    let robot = Robot::scout();
    let mut data = robot.data();
    let mut group = harness::Group::new(c, "scout-dyn");

    let mut terms = Terms::<6, 2>::default();
    group.bench("terms", || {
        robot
            .terms(&mut data, black_box(&Q), black_box(&QD), &mut terms)
            .expect("terms");
        black_box(&terms);
    });

    let mut m = SMatrix::<f64, 6, 6>::zeros();
    group.bench("update+crba", || {
        robot
            .update(&mut data, black_box(&Q), black_box(&QD))
            .expect("update");
        robot.mass_matrix_into(&data, &mut m).expect("M");
        black_box(&m);
    });

    let mut tau = SVector::<f64, 6>::zeros();
    group.bench("update+rnea", || {
        robot
            .update(&mut data, black_box(&Q), black_box(&QD))
            .expect("update");
        robot
            .rnea_into(&mut data, black_box(&[0.5; 6]), &mut tau)
            .expect("rnea");
        black_box(&tau);
    });

    let mut a = SMatrix::<f64, 12, 12>::zeros();
    let mut bm = SMatrix::<f64, 12, 6>::zeros();
    group.bench("update+sdc", || {
        robot
            .update(&mut data, black_box(&Q), black_box(&QD))
            .expect("update");
        robot.sdc_into(&mut data, &mut a, &mut bm).expect("sdc");
        black_box((&a, &bm));
    });
    group.finish();
}

/// A real robot from the copied `example-robot-data` URDFs.
fn real_robot(file: &str, end_effectors: &[&str]) -> Robot {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("crates/scout-dyn/tests/data/example-robot-data")
        .join(file);
    Robot::from_urdf_file(&path, end_effectors).expect("example-robot-data URDF")
}

/// A fixed state inside the joint limits: the midpoint of each joint's
/// range shifted by a quarter of it, alternately up and down; speeds 0.3 rad/s.
fn state(robot: &Robot) -> (Vec<f64>, Vec<f64>) {
    let q = robot
        .bodies
        .iter()
        .enumerate()
        .map(|(k, b)| {
            let (lo, hi) = if b.lower.is_finite() {
                (b.lower, b.upper)
            } else {
                (-1.0, 1.0)
            };
            let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
            0.5 * (lo + hi) + sign * 0.25 * (hi - lo)
        })
        .collect();
    (q, vec![0.3; robot.dof()])
}

fn robots(c: &mut Criterion) {
    let mut group = harness::Group::new(c, "robots");
    for (label, file, ees) in [
        ("panda_mcgj", "panda.urdf", &["panda_hand"][..]),
        (
            "baxter_mcgj",
            "baxter.urdf",
            &["left_gripper", "right_gripper"][..],
        ),
    ] {
        let robot = real_robot(file, ees);
        let n = robot.dof();
        let (q, qd) = state(&robot);
        let mut data = robot.data();
        let mut m = DMatrix::zeros(n, n);
        let mut cor = DMatrix::zeros(n, n);
        let mut g = DVector::zeros(n);
        let mut jac = vec![DMatrix::zeros(6, n); robot.chains.len()];
        group.bench(label, || {
            robot
                .update(&mut data, black_box(&q), black_box(&qd))
                .expect("update");
            robot.mass_matrix_into(&data, &mut m).expect("M");
            robot.coriolis_matrix_into(&mut data, &mut cor).expect("C");
            robot.gravity_into(&data, &mut g).expect("G");
            for (e, j) in jac.iter_mut().enumerate() {
                robot.jacobian_into(&data, e, j).expect("J");
            }
            black_box((&m, &cor, &g, &jac));
        });
    }
    group.finish();
}

criterion_group!(benches, dynamics, robots);
fn main() {
    harness::main(&[benches]);
}
