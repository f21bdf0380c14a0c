//! A hard case for the real Schur iteration: a closed-loop matrix of one arm
//! on the Z path (1 kHz OSMC run, Table IV weights, t = 3.156 s, after
//! balancing) with a triple eigenvalue -1 (the slow poles `sqrt(q_p / q_v)`
//! of the three joints, split by rounding into -1 and -1 +- 3e-10 i) beside
//! -8.2e4, -2.6e4 and -2.0e4, where shifts formed in the expanded form
//! cancel and the iteration converges slowly or not at all (`SchurFailed`;
//! see docs/solvers.md).
#![allow(non_snake_case)]

use nalgebra::{SMatrix, U6};
use sdre::LyapunovSolver;

// Column-major, as nalgebra stores it.
const M: [f64; 36] = include!("data/scout_arm_closed_loop.in");

#[test]
fn real_schur_of_a_triple_slow_pole_beside_fast_ones() {
    let m = SMatrix::<f64, 6, 6>::from_column_slice(&M);
    let mut lyap = LyapunovSolver::<U6>::new(&m).expect("real Schur form");
    assert!(
        (lyap.max_real_part() + 1.0).abs() < 1e-6,
        "{}",
        lyap.max_real_part()
    );
    let c = SMatrix::<f64, 6, 6>::identity();
    let x = lyap.solve_transposed(&c).expect("Lyapunov");
    let res = (m * x + x * m.transpose() - c).abs().max();
    assert!(
        res < 1e-9 * (m.norm() * x.norm()).max(1.0),
        "residual {res:e}"
    );
}
