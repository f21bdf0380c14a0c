//! Model evaluation on the embedded Scout (two 3-DOF arms).
//!
//! `scout-dyn/terms`: M + C + G + both end-effector Jacobians in one
//! allocation-free call, what every control step evaluates (budget in
//! `benches/budgets.toml`, instructions in `benches/instruction_budgets.toml`).

mod harness;

use criterion::{criterion_group, Criterion};
use nalgebra::{SMatrix, SVector};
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

criterion_group!(benches, dynamics);
fn main() {
    harness::main(&[benches]);
}
