//! The CARE with E and S, and lqr, against closed forms and the exact
//! reductions.
#![allow(clippy::unwrap_used)]
#![allow(non_snake_case)]
mod common;

use nalgebra::{DMatrix, Matrix1, Matrix2, Vector2};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sdre::{care, care_general, care_general_residual, lqr, SdreError, Settings};

fn m1(x: f64) -> Matrix1<f64> {
    Matrix1::new(x)
}

/// The stabilising root of `2 a e x - (e b x + s)^2 / r + q = 0`: the
/// quadratic `e^2 b^2 x^2 + 2 e (b s - a r) x + s^2 - q r = 0`, the root
/// with `(a - b k) / e < 0`, `k = (b x e + s) / r`.
fn scalar_care(a: f64, b: f64, q: f64, r: f64, s: f64, e: f64) -> f64 {
    let (qa, qb, qc) = (e * e * b * b, 2.0 * e * (b * s - a * r), s * s - q * r);
    let d = (qb * qb - 4.0 * qa * qc).sqrt();
    *[(-qb + d) / (2.0 * qa), (-qb - d) / (2.0 * qa)]
        .iter()
        .find(|&&x| (a - b * (b * x * e + s) / r) / e < 0.0)
        .unwrap()
}

#[test]
fn scalar_closed_form_with_e_and_s() {
    for &(a, b, q, r, s, e) in &[
        (1.0, 1.0, 1.0, 1.0, 0.0, 1.0),
        (1.0, 1.0, 2.0, 1.0, 0.5, 1.0),
        (-2.0, 0.5, 1.0, 0.1, -0.2, 3.0),
        (3.0, 2.0, 1.0, 2.0, 1.0, 0.5),
        (0.5, 1.0, 0.0, 1.0, 0.0, 2.0),
    ] {
        let sol = care_general(
            &m1(a),
            &m1(b),
            &m1(q),
            &m1(r),
            Some(&m1(e)),
            Some(&m1(s)),
            Settings::one_shot(),
        )
        .unwrap();
        let x = scalar_care(a, b, q, r, s, e);
        assert!(
            (sol.X[(0, 0)] - x).abs() <= 1e-12 * x.abs().max(1.0),
            "{a} {b} {q} {r} {s} {e}: {} vs {x}",
            sol.X[(0, 0)]
        );
        let k = (b * x * e + s) / r;
        assert!((sol.K[(0, 0)] - k).abs() <= 1e-12 * k.abs().max(1.0));
        assert!(sol.report.residual < 1e-14, "{:?}", sol.report);
        assert_eq!(sol.report.e_rcond, Some(1.0));
    }
}

#[test]
fn reductions_are_exact() {
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    for n in [2usize, 3, 5] {
        let (A, B, Q, R) = common::random_system(100 + n as u64, n);
        let m = B.ncols();
        // E = I and S = 0 is eq. (6).
        let plain = care(&A, &B, &Q, &R).unwrap();
        let gen = care_general(
            &A,
            &B,
            &Q,
            &R,
            Some(&DMatrix::identity(n, n)),
            Some(&DMatrix::zeros(n, m)),
            Settings::one_shot(),
        )
        .unwrap();
        assert!((&gen.X - &plain.K).norm() < 1e-11 * plain.K.norm());
        // S: the CARE of (A - B R^-1 S', Q - S R^-1 S').
        let S = common::rand_mat(&mut rng, n, m) * 0.2;
        let Ri = R.clone().try_inverse().unwrap();
        let Qs = &Q - &S * &Ri * S.transpose();
        let Qs = (&Qs + Qs.transpose()) * 0.5;
        let reduced = care(&(&A - &B * &Ri * S.transpose()), &B, &Qs, &R).unwrap();
        let gen = care_general(&A, &B, &Q, &R, None, Some(&S), Settings::one_shot()).unwrap();
        assert!((&gen.X - &reduced.K).norm() < 1e-10 * reduced.K.norm());
        // E: X = E^-T Y E^-1 with Y the CARE solution of (E^-1 A, E^-1 B).
        let E = common::rand_mat(&mut rng, n, n) + DMatrix::identity(n, n) * 2.0;
        let Ei = E.clone().try_inverse().unwrap();
        let y = care(&(&Ei * &A), &(&Ei * &B), &Q, &R).unwrap().K;
        let gen = care_general(&A, &B, &Q, &R, Some(&E), None, Settings::one_shot()).unwrap();
        let want = Ei.transpose() * y * &Ei;
        assert!((&gen.X - &want).norm() < 1e-9 * want.norm());
        // Its own residual, recomputed independently.
        let K = &Ri * (B.transpose() * &gen.X * &E);
        let res = A.transpose() * &gen.X * &E + E.transpose() * &gen.X * &A
            - (E.transpose() * &gen.X * &B) * &K
            + &Q;
        assert!(res.norm() < 1e-11 * (Q.norm() + (A.transpose() * &gen.X * &E).norm()));
        let r = care_general_residual(&A, &B, &Q, &R, Some(&E), None, &gen.X).unwrap();
        assert!(
            (r - gen.report.residual).abs() < 1e-15,
            "{r} {}",
            gen.report.residual
        );
        // The generalised closed loop (A - B K, E) is stable.
        let acl = &Ei * (&A - &B * &gen.K);
        assert!(common::max_re(&acl) < 0.0);
    }
}

#[test]
fn lqr_closed_forms() {
    // python-control's check_LQR: integrator, S = sqrt(Q R), K = S / R.
    let l = lqr(&m1(0.0), &m1(1.0), &m1(10.0), &m1(2.0), None).unwrap();
    let s = (20.0f64).sqrt();
    assert!((l.X[(0, 0)] - s).abs() < 1e-14 * s);
    assert!((l.K[(0, 0)] - s / 2.0).abs() < 1e-14 * s);
    assert!((l.poles[0].re + s / 2.0).abs() < 1e-13 && l.poles[0].im == 0.0);
    // Double integrator: K = [1, sqrt 3], poles -sqrt(3)/2 +- i/2.
    let A = Matrix2::new(0.0, 1.0, 0.0, 0.0);
    let B = Vector2::new(0.0, 1.0);
    let l = lqr(&A, &B, &Matrix2::identity(), &m1(1.0), None).unwrap();
    assert!((l.K[(0, 0)] - 1.0).abs() < 1e-13 && (l.K[(0, 1)] - 3f64.sqrt()).abs() < 1e-13);
    for p in &l.poles {
        assert!((p.re + 3f64.sqrt() / 2.0).abs() < 1e-13 && (p.im.abs() - 0.5).abs() < 1e-13);
    }
    // Cross weight: the scalar closed form.
    let (a, b, q, r, n) = (1.0, 2.0, 3.0, 0.5, 0.4);
    let l = lqr(&m1(a), &m1(b), &m1(q), &m1(r), Some(&m1(n))).unwrap();
    let x = scalar_care(a, b, q, r, n, 1.0);
    assert!((l.X[(0, 0)] - x).abs() < 1e-13 * x);
    assert!((l.poles[0].re - (a - b * (b * x + n) / r)).abs() < 1e-12);
}

#[test]
fn error_paths() {
    let A = Matrix2::new(0.0, 1.0, 0.0, 0.0);
    let B = Vector2::new(0.0, 1.0);
    let E = Matrix2::new(1.0, 2.0, 0.5, 1.0);
    assert!(matches!(
        care_general(
            &A,
            &B,
            &Matrix2::identity(),
            &m1(1.0),
            Some(&E),
            None,
            Settings::one_shot()
        ),
        Err(SdreError::SingularDescriptor { .. })
    ));
    assert!(matches!(
        care_general(
            &A,
            &B,
            &Matrix2::identity(),
            &m1(-1.0),
            None,
            Some(&B),
            Settings::one_shot()
        ),
        Err(SdreError::RNotPositiveDefinite)
    ));
    let Sb = DMatrix::zeros(3, 1);
    let Ad = DMatrix::identity(2, 2);
    assert!(matches!(
        care_general(
            &Ad,
            &DMatrix::zeros(2, 1),
            &Ad,
            &DMatrix::identity(1, 1),
            None,
            Some(&Sb),
            Settings::one_shot()
        ),
        Err(SdreError::DimensionMismatch { name: "S", .. })
    ));
    let mut En = Matrix2::identity();
    En[(1, 0)] = f64::NAN;
    assert!(matches!(
        care_general(
            &A,
            &B,
            &Matrix2::identity(),
            &m1(1.0),
            Some(&En),
            None,
            Settings::one_shot()
        ),
        Err(SdreError::NonFinite { name: "E" })
    ));
    // A residual tolerance no answer meets.
    let st = Settings {
        residual_tol: 1e-30,
        ..Settings::one_shot()
    };
    let E2 = Matrix2::new(2.0, 1.0, 1.0, 2.0);
    assert!(matches!(
        care_general(
            &Matrix2::new(-1.0, 0.3, 0.2, -2.0),
            &B,
            &Matrix2::identity(),
            &m1(1.0),
            Some(&E2),
            Some(&Vector2::new(0.1, 0.2)),
            st
        ),
        Err(SdreError::ResidualTooLarge { .. })
    ));
}
