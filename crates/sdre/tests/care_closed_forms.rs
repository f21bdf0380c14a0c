//! CARE against closed-form solutions and on the Scout fixture.
#![allow(clippy::unwrap_used)]
#![allow(non_snake_case)]
mod common;

use nalgebra::{DMatrix, Matrix1, Matrix2, Vector2};
use sdre::{care, CareMethod, CareSolver, RiccatiProblem, Settings};

#[test]
fn scalar_care() {
    // 2 a k - k^2 b^2 / r + q = 0  =>  k = r (a + sqrt(a^2 + b^2 q / r)) / b^2
    for &(a, b, q, r) in &[
        (1.0, 1.0, 1.0, 1.0),
        (-2.0, 0.5, 3.0, 0.1),
        (10.0, 2.0, 0.0, 1.0),
        (0.0, 1.0, 1e-4, 1e4),
    ] {
        let s = care(
            &Matrix1::new(a),
            &Matrix1::new(b),
            &Matrix1::new(q),
            &Matrix1::new(r),
        )
        .unwrap();
        let k = r * (a + (a * a + b * b * q / r).sqrt()) / (b * b);
        assert!(
            (s.K[(0, 0)] - k).abs() <= 1e-13 * k.abs().max(1.0),
            "{} vs {}",
            s.K[(0, 0)],
            k
        );
    }
}

#[test]
fn double_integrator() {
    let A = Matrix2::new(0.0, 1.0, 0.0, 0.0);
    let B = Vector2::new(0.0, 1.0);
    let s = care(&A, &B, &Matrix2::identity(), &Matrix1::new(1.0)).unwrap();
    let r3 = 3f64.sqrt();
    let want = Matrix2::new(r3, 1.0, 1.0, r3);
    assert!((s.K - want).norm() < 1e-13, "{}", s.K);
}

#[test]
fn decoupled_lqr() {
    // Block-diagonal: each (a_i, b_i, q_i, r_i) scalar problem independent.
    let p = [
        (1.0, 2.0, 3.0, 0.5),
        (-1.0, 1.0, 1.0, 1.0),
        (0.5, 0.1, 10.0, 2.0),
        (3.0, 5.0, 0.1, 0.01),
    ];
    let n = p.len();
    let mut A = DMatrix::zeros(n, n);
    let mut B = DMatrix::zeros(n, n);
    let mut Q = DMatrix::zeros(n, n);
    let mut R = DMatrix::zeros(n, n);
    for (i, &(a, b, q, r)) in p.iter().enumerate() {
        A[(i, i)] = a;
        B[(i, i)] = b;
        Q[(i, i)] = q;
        R[(i, i)] = r;
    }
    let s = care(&A, &B, &Q, &R).unwrap();
    for (i, &(a, b, q, r)) in p.iter().enumerate() {
        let k: f64 = r * (a + (a * a + b * b * q / r).sqrt()) / (b * b);
        assert!(
            (s.K[(i, i)] - k).abs() <= 1e-12 * k,
            "{i}: {} vs {k}",
            s.K[(i, i)]
        );
    }
    let off: f64 = (0..n)
        .flat_map(|i| (0..n).map(move |j| (i, j)))
        .filter(|(i, j)| i != j)
        .map(|(i, j)| s.K[(i, j)].abs())
        .sum();
    assert!(off < 1e-12);
}

#[test]
fn scout_cold_and_warm() {
    let (A, B, Q, R) = common::scout();
    let p = RiccatiProblem::new(&A, &B, &Q, &R).unwrap();
    let mut solver = CareSolver::new(12, Settings::default()).unwrap();
    let s = solver.solve_cold(&p).unwrap();
    let Ad = DMatrix::from_column_slice(12, 12, A.as_slice());
    let Sd = DMatrix::from_column_slice(12, 12, p.s().as_slice());
    let Qd = DMatrix::from_column_slice(12, 12, Q.as_slice());
    let Kd = DMatrix::from_column_slice(12, 12, s.K.as_slice());
    let res = common::residual(&Ad, &Sd, &Qd, &Kd);
    assert!(res < 1e-12, "residual {res:e} report {:?}", s.report);
    let acl = &Ad - &Sd * &Kd;
    let mre = common::max_re(&acl);
    assert!(mre < 0.0);
    let fastest = acl
        .complex_eigenvalues()
        .iter()
        .map(|z| z.re)
        .fold(0.0, f64::min);
    eprintln!(
        "scout: report {:?}, slowest {mre:e}, fastest {fastest:e}",
        s.report
    );
    // Warm start: A perturbed by 1 % (damping block and coupling).
    let A2 = test_support::scout::perturbed(&A);
    let mut p2 = p.clone();
    p2.set_a(&A2).unwrap();
    let w = solver.solve(&p2).unwrap();
    assert_eq!(w.report.method, CareMethod::NewtonKleinman);
    assert!(w.report.iterations <= 3, "{:?}", w.report);
    assert!(w.report.residual < 1e-12, "{:?}", w.report);
    let Kw = DMatrix::from_column_slice(12, 12, w.K.as_slice());
    let Ad2 = DMatrix::from_column_slice(12, 12, A2.as_slice());
    assert!(common::residual(&Ad2, &Sd, &Qd, &Kw) < 1e-12);
}
