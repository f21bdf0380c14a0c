//! DARE (with E and S), dlqr and the discrete-time design against closed
//! forms: scalar equations (a quadratic), diagonal systems, manufactured
//! solutions, deadbeat control with R = 0, and the error paths.
#![allow(clippy::unwrap_used)]
#![allow(non_snake_case)]
mod common;

use nalgebra::{DMatrix, Matrix1, Matrix2, SMatrix, Vector2, U1, U2};
use sdre::{
    dare, dare_general, dare_residual, discretise_zoh, dlqr, DareMethod, DareProblem, DareSolver,
    DiscreteStability, SdreError, Settings,
};

/// The stabilising root of the scalar DARE with cross term `s`:
/// `x = a^2 x - (a b x + s)^2 / (r + b^2 x) + q`, i.e.
/// `b^2 x^2 + (r (1 - a^2) - q b^2 + 2 a b s) x + s^2 - q r = 0`; the root
/// with `|a - b k| < 1`, `k = (a b x + s) / (r + b^2 x)`.
fn scalar_dare(a: f64, b: f64, q: f64, r: f64, s: f64) -> f64 {
    let (qa, qb, qc) = (
        b * b,
        r * (1.0 - a * a) - q * b * b + 2.0 * a * b * s,
        s * s - q * r,
    );
    let d = (qb * qb - 4.0 * qa * qc).sqrt();
    let roots = [(-qb + d) / (2.0 * qa), (-qb - d) / (2.0 * qa)];
    *roots
        .iter()
        .find(|&&x| {
            let k = (a * b * x + s) / (r + b * b * x);
            (a - b * k).abs() < 1.0
        })
        .unwrap()
}

fn m1(x: f64) -> Matrix1<f64> {
    Matrix1::new(x)
}

#[test]
fn scalar_dare_matches_the_quadratic() {
    for &(a, b, q, r) in &[
        (0.5, 1.0, 1.0, 1.0),
        (2.0, 1.0, 1.0, 1.0),
        (-3.0, 0.5, 3.0, 0.1),
        (1.0, 2.0, 1e-4, 1e4),
        (0.999, 0.001, 100.0, 0.01),
    ] {
        let s = dare(&m1(a), &m1(b), &m1(q), &m1(r)).unwrap();
        let x = scalar_dare(a, b, q, r, 0.0);
        assert!(
            (s.X[(0, 0)] - x).abs() <= 1e-12 * x.abs().max(1.0),
            "{a} {b} {q} {r}: {} vs {x}",
            s.X[(0, 0)]
        );
        let k = a * b * x / (r + b * b * x);
        assert!((s.K[(0, 0)] - k).abs() <= 1e-12 * k.abs().max(1.0));
        assert_eq!(s.report.method, DareMethod::Sda);
        assert!(s.report.residual < 1e-14);
    }
}

#[test]
fn scalar_dare_with_cross_term_and_descriptor() {
    // E = e scales the unknown: e^2 x solves the DARE of (a/e, b/e, q, r, s).
    for &(a, b, q, r, s, e) in &[
        (0.5, 1.0, 2.0, 1.0, 0.5, 1.0),
        (1.5, 0.7, 1.0, 2.0, -0.3, 1.0),
        (0.9, 1.0, 3.0, 1.0, 1.0, 2.0),
        (3.0, 2.0, 1.0, 0.5, 0.2, 0.5),
    ] {
        let y = scalar_dare(a / e, b / e, q, r, s);
        let sol = dare_general(&m1(a), &m1(b), &m1(q), &m1(r), Some(&m1(e)), Some(&m1(s))).unwrap();
        let x = y / (e * e);
        assert!(
            (sol.X[(0, 0)] - x).abs() <= 1e-12 * x.abs(),
            "{} vs {x}",
            sol.X[(0, 0)]
        );
        let k = (a * b * x + s) / (r + b * b * x);
        assert!((sol.K[(0, 0)] - k).abs() <= 1e-12 * k.abs().max(1.0));
        assert!(((a - b * k) / e).abs() < 1.0);
        assert!(sol.report.residual < 1e-14, "{:?}", sol.report);
        assert!(sol.report.e_rcond.is_some());
    }
}

#[test]
fn diagonal_system_is_the_scalar_solutions() {
    let p = [
        (0.5, 1.0, 1.0, 1.0),
        (1.2, 0.3, 2.0, 0.5),
        (-0.8, 2.0, 0.1, 3.0),
    ];
    let A = DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(3, p.iter().map(|x| x.0)));
    let B = DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(3, p.iter().map(|x| x.1)));
    let Q = DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(3, p.iter().map(|x| x.2)));
    let R = DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(3, p.iter().map(|x| x.3)));
    let s = dare(&A, &B, &Q, &R).unwrap();
    for (i, &(a, b, q, r)) in p.iter().enumerate() {
        let x = scalar_dare(a, b, q, r, 0.0);
        assert!((s.X[(i, i)] - x).abs() <= 1e-12 * x);
        for j in 0..3 {
            if j != i {
                assert!(s.X[(i, j)].abs() <= 1e-14 * x);
            }
        }
    }
}

/// Q manufactured from a chosen stabilising X: X is then the solution.
#[test]
fn manufactured_solution_is_recovered() {
    for seed in 0..10u64 {
        let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(seed);
        let n = 2 + (seed as usize % 5);
        let m = 1 + (seed as usize % 3);
        let A = common::rand_mat(&mut rng, n, n) * 1.2;
        let B = common::rand_mat(&mut rng, n, m);
        let G = common::rand_mat(&mut rng, n, n);
        let X = &G * G.transpose() + DMatrix::identity(n, n);
        let R = DMatrix::identity(m, m) * 0.5;
        let S = common::rand_mat(&mut rng, n, m) * 0.1;
        let gm = &R + B.transpose() * &X * &B;
        let nm = B.transpose() * &X * &A + S.transpose();
        let K = gm.clone().lu().solve(&nm).unwrap();
        let acl = &A - &B * &K;
        let rho = acl
            .complex_eigenvalues()
            .iter()
            .fold(0.0f64, |r, l| r.max(l.norm()));
        if rho >= 0.99 {
            continue; // not the stabilising solution of its equation
        }
        // X = A'XA - (A'XB + S) K + Q
        let Q = &X - A.transpose() * &X * &A + nm.transpose() * &K;
        let Q = (&Q + Q.transpose()) * 0.5;
        let sol = dare_general(&A, &B, &Q, &R, None, Some(&S)).unwrap();
        let err = (&sol.X - &X).norm() / X.norm();
        assert!(err < 1e-10, "seed {seed}: {err:e} {:?}", sol.report);
        assert!((&sol.K - &K).norm() <= 1e-9 * K.norm().max(1.0));
    }
}

/// R = 0 with an invertible B: X = Q and the deadbeat gain K = B^-1 A
/// (the DARE's quadratic term is A'XA exactly).
#[test]
fn singular_r_gives_deadbeat() {
    let A = Matrix2::new(2.0, -1.0, 1.0, 0.5);
    let B = Matrix2::new(1.0, 0.5, 0.0, 2.0);
    let Q = Matrix2::new(2.0, 0.5, 0.5, 1.0);
    let R = Matrix2::zeros();
    let s = dare(&A, &B, &Q, &R).unwrap();
    assert!((s.X - Q).norm() < 1e-13, "{}", s.X);
    let K = B.try_inverse().unwrap() * A;
    assert!((s.K - K).norm() < 1e-12, "{}", s.K);
    // SciPy's DAREX 3 (R = 0, X = I) is solved exactly.
    let A = Matrix2::new(2.0, -1.0, 1.0, 0.0);
    let B = Vector2::new(1.0, 0.0);
    let Q = Matrix2::new(0.0, 0.0, 0.0, 1.0);
    let s = dare(&A, &B, &Q, &m1(0.0)).unwrap();
    assert_eq!(s.X, Matrix2::identity());
}

/// Q = 0 with an unstable a: the doubling's maximal solution x = 0 does
/// not stabilise; the symplectic Schur method finds x = (a^2 - 1) r / b^2.
#[test]
fn schur_method_finds_the_stabilising_solution() {
    let (a, b, r) = (2.0, 1.0, 1.0);
    let s = dare(&m1(a), &m1(b), &m1(0.0), &m1(r)).unwrap();
    assert_eq!(s.report.method, DareMethod::Schur);
    assert!((s.X[(0, 0)] - (a * a - 1.0) * r / (b * b)).abs() < 1e-13);
    // An indefinite R (even the shifted one): r + b^2 x < 0 at the
    // stabilising solution, which the symplectic pencil gives.
    let (a, b, q, r) = (0.5, 1.0, 1.0, -10.0);
    let s = dare(&m1(a), &m1(b), &m1(q), &m1(r)).unwrap();
    assert_eq!(s.report.method, DareMethod::Schur);
    let x = scalar_dare(a, b, q, r, 0.0);
    assert!(
        (s.X[(0, 0)] - x).abs() < 1e-12 * x,
        "{} vs {x}",
        s.X[(0, 0)]
    );
    // A 2 x 2 with an unobserved unstable mode (Q = 0 on it).
    let A = Matrix2::new(1.5, 0.0, 0.0, 0.5);
    let B = Vector2::new(1.0, 1.0);
    let Q = Matrix2::new(0.0, 0.0, 0.0, 1.0);
    let s = dare(&A, &B, &Q, &m1(1.0)).unwrap();
    let acl = A - B * s.K;
    assert!(acl.complex_eigenvalues().iter().all(|l| l.norm() < 1.0));
    assert!(dare_residual(&DareProblem::new(&A, &B, &Q, &m1(1.0)).unwrap(), &s.X).unwrap() < 1e-14);
}

#[test]
fn stability_certificates() {
    // Q > 0: Stein's theorem.
    let s = dare(&m1(0.5), &m1(1.0), &m1(1.0), &m1(1.0)).unwrap();
    assert_eq!(s.report.stability, DiscreteStability::Stein);
    // Q = 0 on a mode: X singular, the eigenvalues decide.
    let A = Matrix2::new(0.5, 0.0, 0.0, 0.2);
    let B = Vector2::new(1.0, 1.0);
    let Q = Matrix2::new(1.0, 0.0, 0.0, 0.0);
    let s = dare(&A, &B, &Q, &m1(1.0)).unwrap();
    match s.report.stability {
        DiscreteStability::Eigenvalues { spectral_radius } => {
            let acl = A - B * s.K;
            let rho = acl
                .complex_eigenvalues()
                .iter()
                .fold(0.0f64, |r, l| r.max(l.norm()));
            assert!(
                (spectral_radius - rho).abs() < 1e-12,
                "{spectral_radius} {rho}"
            );
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn near_unit_circle_is_flagged_or_refused() {
    // a = 1 barely observed: the closed loop 1 / (1 + x), x ~ sqrt(q).
    let s = dare(&m1(1.0), &m1(1.0), &m1(1e-24), &m1(1.0));
    match s {
        Ok(s) => match s.report.stability {
            DiscreteStability::NearUnitCircle {
                modulus, margin, ..
            } => {
                assert!(
                    modulus < 1.0 && modulus >= 1.0 - margin,
                    "{modulus} {margin}"
                )
            }
            other => panic!("not flagged: {other:?}"),
        },
        Err(e) => assert!(matches!(e, SdreError::NearUnitCircle { .. }), "{e}"),
    }
    // The same at q = 1e-6 (closed loop 0.999) is certified.
    let s = dare(&m1(1.0), &m1(1.0), &m1(1e-6), &m1(1.0)).unwrap();
    assert!(!matches!(
        s.report.stability,
        DiscreteStability::NearUnitCircle { .. }
    ));
    // ... unless the margin asks for more.
    let p = DareProblem::new(&m1(1.0), &m1(1.0), &m1(1e-6), &m1(1.0)).unwrap();
    let st = Settings {
        axis_margin: 5e-3,
        ..Settings::one_shot()
    };
    let s = DareSolver::<U1, U1>::new(1, 1, st)
        .unwrap()
        .solve(&p)
        .unwrap();
    assert!(matches!(
        s.report.stability,
        DiscreteStability::NearUnitCircle { .. }
    ));
}

#[test]
fn error_paths() {
    // Unstable, no input on the mode: not stabilisable.
    let A = Matrix2::new(2.0, 0.0, 0.0, 0.5);
    let B = Vector2::new(0.0, 1.0);
    match dare(&A, &B, &Matrix2::identity(), &m1(1.0)) {
        Err(SdreError::NotStabilisable { re, .. }) => assert!((re - 2.0).abs() < 1e-9),
        other => panic!("{other:?}"),
    }
    // A mode on the unit circle unseen by Q: no stabilising solution.
    let A = Matrix2::new(1.0, 0.0, 0.0, 0.5);
    let B = Vector2::new(1.0, 1.0);
    let Q = Matrix2::new(0.0, 0.0, 0.0, 1.0);
    match dare(&A, &B, &Q, &m1(1.0)) {
        Err(SdreError::NotDetectable { re, .. }) => assert!((re - 1.0).abs() < 1e-9),
        Err(SdreError::NearUnitCircle { .. }) => {}
        other => panic!("{other:?}"),
    }
    // Singular E.
    let E = Matrix2::new(1.0, 2.0, 2.0, 4.0);
    match dare_general(&A, &B, &Matrix2::identity(), &m1(1.0), Some(&E), None) {
        Err(SdreError::SingularDescriptor { rcond, .. }) => assert!(rcond < 1e-10),
        other => panic!("{other:?}"),
    }
    // Shapes, finiteness, symmetry.
    let Bd = DMatrix::zeros(3, 1);
    let Ad = DMatrix::identity(2, 2);
    assert!(matches!(
        dare(&Ad, &Bd, &Ad, &DMatrix::identity(1, 1)),
        Err(SdreError::DimensionMismatch { name: "B", .. })
    ));
    let mut An = Matrix2::identity();
    An[(0, 1)] = f64::NAN;
    assert!(matches!(
        dare(&An, &B, &Matrix2::identity(), &m1(1.0)),
        Err(SdreError::NonFinite { name: "A" })
    ));
    let Qn = Matrix2::new(1.0, 0.5, 0.0, 1.0);
    assert!(matches!(
        dare(&A, &B, &Qn, &m1(1.0)),
        Err(SdreError::NotSymmetric { name: "Q", .. })
    ));
    let S = DMatrix::zeros(2, 2);
    assert!(matches!(
        DareProblem::general(
            &Ad,
            &DMatrix::zeros(2, 1),
            &Ad,
            &DMatrix::identity(1, 1),
            None,
            Some(&S)
        ),
        Err(SdreError::DimensionMismatch { name: "S", .. })
    ));
    assert!(matches!(
        DareSolver::<U2, U1>::new(3, 1, Settings::default()),
        Err(SdreError::DimensionMismatch { .. })
    ));
}

#[test]
fn set_pair_updates_the_reductions() {
    let (Q, R) = (Matrix2::identity(), m1(1.0));
    let S = Vector2::new(0.1, 0.2);
    let E = Matrix2::new(2.0, 1.0, 1.0, 2.0);
    let A1 = Matrix2::new(0.9, 0.1, -0.2, 0.8);
    let A2 = Matrix2::new(1.1, 0.3, 0.0, 0.7);
    let B1 = Vector2::new(0.0, 1.0);
    let B2 = Vector2::new(0.5, 1.0);
    let mut p = DareProblem::general(&A1, &B1, &Q, &R, Some(&E), Some(&S)).unwrap();
    let mut solver = DareSolver::<U2, U1>::new(2, 1, Settings::default()).unwrap();
    solver.solve(&p).unwrap();
    p.set_pair(&A2, &B2).unwrap();
    let x = solver.solve(&p).unwrap().X;
    let fresh = dare_general(&A2, &B2, &Q, &R, Some(&E), Some(&S))
        .unwrap()
        .X;
    assert!((x - fresh).norm() < 1e-10 * fresh.norm());
    let mut bad = A2;
    bad[(1, 1)] = f64::INFINITY;
    assert!(p.set_pair(&bad, &B2).is_err());
    assert_eq!(p.a(), &A2);
}

#[test]
fn dlqr_closed_forms() {
    // python-control's check: A = 0 gives S = Q, K = 0, pole 0.
    let l = dlqr(&m1(0.0), &m1(1.0), &m1(10.0), &m1(2.0), None).unwrap();
    assert_eq!(l.X[(0, 0)], 10.0);
    assert_eq!(l.K[(0, 0)], 0.0);
    assert_eq!(l.poles.len(), 1);
    assert_eq!(l.poles[0].norm(), 0.0);
    // Scalar with cross weight: gain and pole of the quadratic's root.
    let (a, b, q, r, s) = (1.2, 0.8, 2.0, 1.0, 0.3);
    let l = dlqr(&m1(a), &m1(b), &m1(q), &m1(r), Some(&m1(s))).unwrap();
    let x = scalar_dare(a, b, q, r, s);
    let k = (a * b * x + s) / (r + b * b * x);
    assert!((l.X[(0, 0)] - x).abs() < 1e-12 * x);
    assert!((l.K[(0, 0)] - k).abs() < 1e-12 * k);
    assert!((l.poles[0].re - (a - b * k)).abs() < 1e-12 && l.poles[0].im == 0.0);
}

/// The spectral radius by Gelfand's formula `lim ||A^k||^(1/k)`, with
/// `k = 2^50` reached by normalised squarings (independent of any
/// eigenvalue solver; nalgebra's does not converge on the Scout's loop).
fn gelfand_radius(A: &SMatrix<f64, 12, 12>) -> f64 {
    let mut M = *A;
    let mut log = 0.0;
    for k in 0..50 {
        let s = M.norm();
        if s == 0.0 {
            return 0.0;
        }
        M /= s;
        log += s.ln() / 2f64.powi(k);
        M = M * M;
    }
    log.exp()
}

/// The discrete-time design of the SDC pair: discretised exactly over the
/// period, its DARE gain is stable on the sampled plant at 200 Hz and
/// 1 kHz, where the continuous-time gain of the same weights is not.
#[test]
fn discrete_design_is_stable_at_the_loop_rate() {
    let (A, B, Q, R) = common::scout();
    let cont = sdre::care(&A, &B, &Q, &R).unwrap();
    let Kc = R.try_inverse().unwrap() * B.transpose() * cont.K;
    for dt in [5e-3, 1e-3] {
        let (Ad, Bd) = discretise_zoh(&A, &B, dt).unwrap();
        let mut solver =
            DareSolver::<nalgebra::U12, nalgebra::U6>::new(12, 6, Settings::default()).unwrap();
        let s = solver
            .solve(&DareProblem::new(&Ad, &Bd, &Q, &R).unwrap())
            .unwrap();
        assert!(s.report.residual < 1e-12, "{:?}", s.report);
        let rho = |acl: SMatrix<f64, 12, 12>| gelfand_radius(&acl);
        let rd = rho(Ad - Bd * s.K);
        let rc = rho(Ad - Bd * Kc);
        assert!(rd < 1.0, "dt {dt}: discrete design rho {rd}");
        assert!(rc > 1.0, "dt {dt}: continuous design rho {rc}");
    }
}

/// The warm start (`solve_from`, the control loop's path): from the
/// solution of a nearby problem it reaches the quadratic's root with
/// Newton steps; from a start whose gain does not stabilise (zero, for an
/// unstable `a`) it falls back to the cold solver and still answers the
/// stabilising root; a wrong-sized or non-finite start is refused.
#[test]
fn warm_start_reaches_the_root_or_falls_back() {
    let (a, b, q, r) = (1.5, 0.5, 2.0, 0.3);
    let x = scalar_dare(a, b, q, r, 0.0);
    let x_near = scalar_dare(a * 1.01, b, q, r, 0.0);
    let p = DareProblem::new(&m1(a), &m1(b), &m1(q), &m1(r)).unwrap();
    let mut solver = DareSolver::<U1, U1>::new(1, 1, Settings::default()).unwrap();
    let warm = solver.solve_from(&p, &m1(x_near)).unwrap();
    assert_eq!(warm.report.method, DareMethod::Newton);
    assert!(warm.report.refinement_steps >= 1);
    // Newton stops at the control loop's `newton_tol` (relative residual
    // 1e-11), as the warm CARE does.
    assert!(warm.report.residual <= Settings::default().newton_tol);
    assert!(
        (warm.X[(0, 0)] - x).abs() <= 1e-10 * x,
        "{} vs {x}",
        warm.X[(0, 0)]
    );
    let k = a * b * x / (r + b * b * x);
    assert!((warm.K[(0, 0)] - k).abs() <= 1e-10 * k);
    // Gain 0 leaves a = 1.5 unstable: the Newton start is refused.
    let cold = solver.solve_from(&p, &m1(0.0)).unwrap();
    assert_ne!(cold.report.method, DareMethod::Newton);
    assert!((cold.X[(0, 0)] - x).abs() <= 1e-12 * x);
    assert!(matches!(
        solver.solve_from(&p, &m1(f64::NAN)),
        Err(SdreError::NonFinite { .. })
    ));
    let p2 = DareProblem::new(
        &Matrix2::new(0.5, 0.1, 0.0, 0.9),
        &Vector2::new(0.0, 1.0),
        &Matrix2::identity(),
        &m1(1.0),
    )
    .unwrap();
    let mut s2 = DareSolver::<U2, U1>::new(2, 1, Settings::default()).unwrap();
    let x2 = s2.solve(&p2).unwrap().X;
    let again = s2.solve_from(&p2, &x2).unwrap();
    assert_eq!(again.report.method, DareMethod::Newton);
    assert_eq!(again.report.refinement_steps, 0, "already solved: no step");
    assert!((again.X - x2).norm() <= 1e-14 * x2.norm());
    let wrong = DMatrix::<f64>::zeros(3, 3);
    let mut sd =
        DareSolver::<nalgebra::Dyn, nalgebra::Dyn>::new(2, 1, Settings::default()).unwrap();
    let pd = DareProblem::new(
        &DMatrix::from_column_slice(2, 2, &[0.5, 0.0, 0.1, 0.9]),
        &DMatrix::from_column_slice(2, 1, &[0.0, 1.0]),
        &DMatrix::identity(2, 2),
        &DMatrix::identity(1, 1),
    )
    .unwrap();
    assert!(matches!(
        sd.solve_from(&pd, &wrong),
        Err(SdreError::DimensionMismatch { .. })
    ));
}

/// The in-place forms of the control loop (`solve_into`, then
/// `solve_warm_into` with the last solution in the output) answer the
/// scalar DARE's stabilising root and its gain in closed form, and refuse
/// outputs of the wrong size.
#[test]
fn in_place_solves_reach_the_closed_form() {
    let (a, b, q, r) = (1.5, 0.5, 2.0, 0.3);
    let x = scalar_dare(a, b, q, r, 0.0);
    let k = a * b * x / (r + b * b * x);
    let x_moved = scalar_dare(a * 1.01, b, q, r, 0.0);
    let k_moved = a * 1.01 * b * x_moved / (r + b * b * x_moved);
    let dyn1 = |v: f64| DMatrix::from_element(1, 1, v);
    let mut p = DareProblem::new(&dyn1(a), &dyn1(b), &dyn1(q), &dyn1(r)).unwrap();
    let mut solver =
        DareSolver::<nalgebra::Dyn, nalgebra::Dyn>::new(1, 1, Settings::default()).unwrap();
    let (mut X, mut K) = (dyn1(0.0), dyn1(0.0));
    let cold = solver.solve_into(&p, &mut X, &mut K).unwrap();
    assert_ne!(cold.method, DareMethod::Newton);
    assert!((X[(0, 0)] - x).abs() <= 1e-12 * x, "{} vs {x}", X[(0, 0)]);
    assert!((K[(0, 0)] - k).abs() <= 1e-12 * k);
    p.set_pair(&dyn1(a * 1.01), &dyn1(b)).unwrap();
    let warm = solver.solve_warm_into(&p, &mut X, &mut K).unwrap();
    assert_eq!(warm.method, DareMethod::Newton);
    assert!((X[(0, 0)] - x_moved).abs() <= 1e-10 * x_moved);
    assert!((K[(0, 0)] - k_moved).abs() <= 1e-10 * k_moved);
    let mut wrong = DMatrix::<f64>::zeros(2, 2);
    assert!(matches!(
        solver.solve_into(&p, &mut wrong, &mut K),
        Err(SdreError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        solver.solve_warm_into(&p, &mut X, &mut wrong),
        Err(SdreError::DimensionMismatch { .. })
    ));
    let mut nan = dyn1(f64::NAN);
    assert!(matches!(
        solver.solve_warm_into(&p, &mut nan, &mut K),
        Err(SdreError::NonFinite { .. })
    ));
}
