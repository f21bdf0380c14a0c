//! Discrete Lyapunov / Stein equations (and the descriptor forms) against
//! their Kronecker-vectorised linear systems and closed forms.
#![allow(clippy::unwrap_used)]
#![allow(non_snake_case)]
mod common;

use nalgebra::{DMatrix, DVector, Matrix2};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sdre::{dlyap, dlyap_descriptor, lyap_descriptor, stein, SdreError, SteinSolver};

/// `vec(A X B') = (B kron A) vec X`: solve `(I - B kron A) vec X = vec C`.
fn kron_stein(A: &DMatrix<f64>, B: &DMatrix<f64>, C: &DMatrix<f64>) -> DMatrix<f64> {
    let (n, m) = (A.nrows(), B.nrows());
    let K = DMatrix::identity(n * m, n * m) - B.kronecker(A);
    let v = DVector::from_column_slice(C.as_slice());
    let x = K.lu().solve(&v).unwrap();
    DMatrix::from_column_slice(n, m, x.as_slice())
}

#[test]
fn dlyap_matches_kronecker() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for n in 1..=8 {
        for scale in [0.3, 0.9, 1.7] {
            // scale 1.7: eigenvalues outside the circle (still solvable
            // unless a product is 1, which random data avoids).
            let A = common::rand_mat(&mut rng, n, n) * (scale / (n as f64).sqrt());
            let Q = common::rand_mat(&mut rng, n, n);
            let X = dlyap(&A, &Q).unwrap();
            let Xk = kron_stein(&A, &A, &Q);
            let err = (&X - &Xk).norm() / Xk.norm().max(1e-300);
            assert!(err < 1e-10, "n {n} scale {scale}: {err:e}");
            let res = &A * &X * A.transpose() - &X + &Q;
            assert!(res.norm() < 1e-12 * (Q.norm() + X.norm() * (1.0 + A.norm().powi(2))));
        }
    }
}

#[test]
fn stein_matches_kronecker() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    for (n, m) in [(1, 1), (2, 3), (4, 2), (5, 5), (3, 7)] {
        let A = common::rand_mat(&mut rng, n, n) * 0.8;
        let B = common::rand_mat(&mut rng, m, m) * 0.8;
        let C = common::rand_mat(&mut rng, n, m);
        let X = stein(&A, &B, &C).unwrap();
        // A X B' - X + C = 0  <=>  (I - B kron A) vec X = vec C
        let Xk = kron_stein(&A, &B, &C);
        assert!((&X - &Xk).norm() < 1e-11 * Xk.norm(), "{n}x{m}");
    }
}

#[test]
fn diagonal_closed_form() {
    // x_ij = q_ij / (1 - a_i a_j)
    let a = [0.5, -0.9, 0.1, 1.5];
    let A = DMatrix::from_diagonal(&DVector::from_row_slice(&a));
    let Q = DMatrix::from_fn(4, 4, |i, j| 1.0 + (i + 2 * j) as f64);
    let X = dlyap(&A, &Q).unwrap();
    for i in 0..4 {
        for j in 0..4 {
            let want = Q[(i, j)] / (1.0 - a[i] * a[j]);
            assert!((X[(i, j)] - want).abs() < 1e-14 * want.abs().max(1.0));
        }
    }
}

#[test]
fn solver_orientations_and_reuse() {
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    let A = common::rand_mat(&mut rng, 6, 6) * 0.4;
    let C = common::rand_mat(&mut rng, 6, 6);
    let mut s = SteinSolver::new(&A).unwrap();
    // A X A' - X = C
    let X = s.solve_transposed(&C).unwrap();
    assert!((&A * &X * A.transpose() - &X - &C).norm() < 1e-13 * C.norm());
    // A' X A - X = C
    let Y = s.solve(&C).unwrap();
    assert!((A.transpose() * &Y * &A - &Y - &C).norm() < 1e-13 * C.norm());
    let rho = A
        .complex_eigenvalues()
        .iter()
        .fold(0.0f64, |r, l| r.max(l.norm()));
    assert!((s.spectral_radius() - rho).abs() < 1e-12);
    // Re-factored for another matrix (with a 2x2 Schur block).
    let A2 = Matrix2::new(0.3, -0.8, 0.9, 0.2);
    let A2 = DMatrix::from_column_slice(2, 2, A2.as_slice());
    let mut s2 = SteinSolver::new(&DMatrix::identity(2, 2)).unwrap();
    s2.refactor(&A2).unwrap();
    let C2 = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 3.0, 4.0]);
    let X2 = s2.solve_transposed(&C2).unwrap();
    assert!((&A2 * &X2 * A2.transpose() - &X2 - &C2).norm() < 1e-14 * C2.norm());
}

#[test]
fn singular_stein_is_refused() {
    // lambda_1 lambda_2 = 2 * 0.5 = 1.
    let A = DMatrix::from_row_slice(2, 2, &[2.0, 1.0, 0.0, 0.5]);
    assert!(matches!(
        dlyap(&A, &DMatrix::identity(2, 2)),
        Err(SdreError::SingularStein { .. })
    ));
    // The same product between independent subsystems (a diagonal A,
    // solved block by block): still singular.
    let A = DMatrix::from_row_slice(2, 2, &[2.0, 0.0, 0.0, 0.5]);
    assert!(matches!(
        dlyap(&A, &DMatrix::identity(2, 2)),
        Err(SdreError::SingularStein { .. })
    ));
    // An eigenvalue on the unit circle: lambda^2 = 1.
    let A = DMatrix::from_row_slice(2, 2, &[-1.0, 0.0, 0.0, 0.3]);
    assert!(matches!(
        dlyap(&A, &DMatrix::identity(2, 2)),
        Err(SdreError::SingularStein { .. })
    ));
    // stein: lambda(A) mu(B) = 1.
    let A = DMatrix::from_row_slice(1, 1, &[4.0]);
    let B = DMatrix::from_row_slice(1, 1, &[0.25]);
    assert!(matches!(
        stein(&A, &B, &DMatrix::identity(1, 1)),
        Err(SdreError::SingularStein { .. })
    ));
    let Ab = DMatrix::from_row_slice(2, 3, &[1.0; 6]);
    assert!(matches!(
        dlyap(&Ab, &DMatrix::identity(2, 2)),
        Err(SdreError::DimensionMismatch { .. })
    ));
}

#[test]
fn descriptor_forms() {
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    let A = common::rand_mat(&mut rng, 4, 4) * 0.5 - DMatrix::identity(4, 4) * 2.0;
    let E = common::rand_mat(&mut rng, 4, 4) + DMatrix::identity(4, 4) * 3.0;
    let G = common::rand_mat(&mut rng, 4, 4);
    let Q = &G * G.transpose();
    let X = lyap_descriptor(&A, &Q, &E).unwrap();
    let res = &A * &X * E.transpose() + &E * &X * A.transpose() + &Q;
    assert!(res.norm() < 1e-12 * Q.norm(), "{}", res.norm());
    let Ad = common::rand_mat(&mut rng, 4, 4) * 0.6;
    let X = dlyap_descriptor(&Ad, &Q, &E).unwrap();
    let res = &Ad * &X * Ad.transpose() - &E * &X * E.transpose() + &Q;
    assert!(res.norm() < 1e-12 * Q.norm(), "{}", res.norm());
    // Against the Kronecker form: (E kron E - A kron A) vec X = vec Q.
    let K = E.kronecker(&E) - Ad.kronecker(&Ad);
    let x = K
        .lu()
        .solve(&DVector::from_column_slice(Q.as_slice()))
        .unwrap();
    let Xk = DMatrix::from_column_slice(4, 4, x.as_slice());
    assert!((&X - &Xk).norm() < 1e-10 * Xk.norm());
    let Es = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 1.0, 1.0]);
    assert!(matches!(
        dlyap_descriptor(&DMatrix::identity(2, 2), &DMatrix::identity(2, 2), &Es),
        Err(SdreError::SingularDescriptor { .. })
    ));
}

/// Independent subsystems (states interleaved): the block-by-block solve
/// for a right-hand side with the blocks, the whole factorisation for one
/// without; both against the Kronecker form.
#[test]
fn independent_subsystems() {
    let mut rng = ChaCha8Rng::seed_from_u64(15);
    let n = 7;
    let blocks = [vec![0usize, 2, 5], vec![1, 3, 4, 6]];
    let mut A = DMatrix::zeros(n, n);
    let mut Cb = DMatrix::zeros(n, n);
    for idx in &blocks {
        let k = idx.len();
        let a = common::rand_mat(&mut rng, k, k) * 0.6;
        let c = common::rand_mat(&mut rng, k, k);
        for (i, &si) in idx.iter().enumerate() {
            for (j, &sj) in idx.iter().enumerate() {
                A[(si, sj)] = a[(i, j)];
                Cb[(si, sj)] = c[(i, j)];
            }
        }
    }
    let Cd = common::rand_mat(&mut rng, n, n);
    let mut s = SteinSolver::new(&A).unwrap();
    for C in [&Cb, &Cd] {
        // A X A' - X = C is the Stein form with -C.
        let X = s.solve_transposed(C).unwrap();
        assert!((&X - kron_stein(&A, &A, &(-C))).norm() < 1e-11 * X.norm());
        let Y = s.solve(C).unwrap();
        let At = A.transpose();
        assert!((&Y - kron_stein(&At, &At, &(-C))).norm() < 1e-11 * Y.norm());
    }
    let rho = A
        .complex_eigenvalues()
        .iter()
        .fold(0.0f64, |r, l| r.max(l.norm()));
    assert!((s.spectral_radius() - rho).abs() < 1e-12);
}
