//! Warm starts from a predicted solution (`CareSolver::solve_predicted`):
//! along a smoothly varying system the linear extrapolation of the last two
//! solutions saves Newton steps, and a bad prediction costs nothing but time.
#![allow(clippy::unwrap_used)]
#![allow(non_snake_case)]
mod common;

use nalgebra::{DMatrix, Dyn};
use sdre::{CareMethod, CareSolver, RiccatiProblem, Settings};

/// `A(t) = A0 + sin(t) A1` (smooth), with the random system's B, Q, R.
fn path(
    seed: u64,
    n: usize,
) -> impl Fn(f64) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let (A0, B, Q, R) = common::random_system(seed, n);
    let (A1, _, _, _) = common::random_system(seed + 7, n);
    move |t: f64| (&A0 + &A1 * (0.3 * t.sin()), B.clone(), Q.clone(), R.clone())
}

#[test]
fn extrapolated_guess_needs_fewer_newton_steps() {
    let h = 1e-3;
    for (n, seed) in [(4usize, 11u64), (6, 12), (12, 13), (20, 14)] {
        let sys = path(seed, n);
        let mut plain = CareSolver::<Dyn>::new(n, Settings::default()).unwrap();
        let mut predicted = CareSolver::<Dyn>::new(n, Settings::default()).unwrap();
        let (mut k1, mut k2): (Option<DMatrix<f64>>, Option<DMatrix<f64>>) = (None, None);
        let (mut steps_plain, mut steps_predicted) = (0, 0);
        for k in 0..200 {
            let t = k as f64 * h;
            let (A, B, Q, R) = sys(t);
            let p = RiccatiProblem::new(&A, &B, &Q, &R).unwrap();
            let a = plain.solve(&p).unwrap();
            let b = match (&k1, &k2) {
                (Some(x1), Some(x2)) => predicted.solve_predicted(&p, &(x1 * 2.0 - x2)).unwrap(),
                _ => predicted.solve(&p).unwrap(),
            };
            if k >= 2 {
                assert_eq!(b.report.method, CareMethod::NewtonKleinman);
                assert!(!b.report.fell_back);
                steps_plain += a.report.iterations;
                steps_predicted += b.report.iterations;
            }
            // Both are the stabilising solution, checked independently.
            let S = common::s_of(&B, &R);
            for K in [&a.K, &b.K] {
                assert!(common::residual(&A, &S, &Q, K) <= 1e-10);
                assert!(common::max_re(&(&A - &S * K)) < 0.0);
            }
            assert!((&a.K - &b.K).norm() <= 1e-8 * a.K.norm(), "n={n} t={t}");
            k2 = k1.take();
            k1 = Some(b.K);
        }
        eprintln!("n = {n}: Newton steps {steps_plain} from the last solution, {steps_predicted} predicted");
        assert!(
            steps_predicted < steps_plain,
            "n={n}: {steps_predicted} predicted vs {steps_plain}"
        );
    }
}

#[test]
fn bad_predictions_fall_back_to_the_last_solution() {
    let n = 6;
    let (A, B, Q, R) = common::random_system(21, n);
    let p = RiccatiProblem::new(&A, &B, &Q, &R).unwrap();
    let mut solver = CareSolver::<Dyn>::new(n, Settings::default()).unwrap();
    // No last solution: cold, whatever the guess.
    let cold = solver.solve_predicted(&p, &DMatrix::zeros(n, n)).unwrap();
    assert_eq!(cold.report.method, CareMethod::Sda);
    let S = common::s_of(&B, &R);
    // A destabilising guess (A - S K unstable for K = -1e3 I), a NaN guess:
    // the result is still the stabilising solution, from the last one.
    let mut nan = DMatrix::zeros(n, n);
    nan[(2, 3)] = f64::NAN;
    for guess in [DMatrix::identity(n, n) * -1e3, nan] {
        let s = solver.solve_predicted(&p, &guess).unwrap();
        assert!(common::residual(&A, &S, &Q, &s.K) <= 1e-10);
        assert!(common::max_re(&(&A - &S * &s.K)) < 0.0);
        assert!((&s.K - &cold.K).norm() <= 1e-8 * cold.K.norm());
    }
    // A guess of the wrong size is an error.
    assert!(solver
        .solve_predicted(&p, &DMatrix::zeros(n + 1, n + 1))
        .is_err());
}
