//! Problems that split into independent subsystems (`decoupling.rs`): the
//! split solves against closed forms, independent residuals and
//! eigenvalues, and the same problem forced through the whole-matrix path
//! by a coupling entry of 1e-300 (numerically nothing, structurally a link).
#![allow(clippy::unwrap_used)]
#![allow(non_snake_case)]
mod common;

use common::{max_re, random_system, residual, s_of};
use nalgebra::{DMatrix, Dyn};
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sdre::{CareMethod, CareSolver, FiniteHorizon, LyapunovSolver, RiccatiProblem, Settings};

/// Block-diagonal `(A, S, Q)` of the seeded random systems of the given
/// sizes, with the states shuffled (so the blocks interleave).
fn split_problem(
    seed: u64,
    sizes: &[usize],
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, Vec<usize>) {
    let n: usize = sizes.iter().sum();
    let mut perm: Vec<usize> = (0..n).collect();
    perm.shuffle(&mut ChaCha8Rng::seed_from_u64(seed));
    let (mut A, mut S, mut Q) = (
        DMatrix::zeros(n, n),
        DMatrix::zeros(n, n),
        DMatrix::zeros(n, n),
    );
    let mut off = 0;
    for (b, &k) in sizes.iter().enumerate() {
        let (a, bb, q, r) = random_system(seed * 31 + b as u64, k);
        let s = s_of(&bb, &r);
        for j in 0..k {
            for i in 0..k {
                let (pi, pj) = (perm[off + i], perm[off + j]);
                A[(pi, pj)] = a[(i, j)];
                S[(pi, pj)] = 0.5 * (s[(i, j)] + s[(j, i)]);
                Q[(pi, pj)] = q[(i, j)];
            }
        }
        off += k;
    }
    (A, S, Q, perm)
}

/// The same problem with structural (numerically void) links from the
/// first state of each block to the next block's, which force the
/// whole-matrix path.
fn linked(A: &DMatrix<f64>, perm: &[usize], sizes: &[usize]) -> DMatrix<f64> {
    let mut A = A.clone();
    let mut off = 0;
    for w in sizes.windows(2) {
        A[(perm[off], perm[off + w[0]])] = 1e-300;
        off += w[0];
    }
    A
}

#[test]
fn split_care_agrees_with_the_whole_problem() {
    let cases: [&[usize]; 5] = [&[3, 4], &[5, 5], &[1, 6, 2], &[6, 6], &[2, 2, 2, 2, 2, 2]];
    for (seed, sizes) in cases.iter().enumerate() {
        let (A, S, Q, perm) = split_problem(seed as u64 + 1, sizes);
        let n = A.nrows();
        let p = RiccatiProblem::from_s(&A, &S, &Q).unwrap();
        let mut solver = CareSolver::<Dyn>::new(n, Settings::default()).unwrap();
        let split = solver.solve(&p).unwrap();
        assert_eq!(split.report.subsystems, sizes.len(), "sizes {sizes:?}");
        let r = residual(&A, &S, &Q, &split.K);
        assert!(r < 1e-12, "sizes {sizes:?}: residual {r:e}");
        // The report's residual is the whole problem's, not a bound.
        let whole = sdre::care_residual(&A, &S, &Q, &split.K).unwrap();
        assert!(
            (split.report.residual - whole).abs() <= 1e-15 + 1e-9 * whole,
            "sizes {sizes:?}: reported {:e}, whole {whole:e}",
            split.report.residual
        );
        let acl = &A - &S * &split.K;
        assert!(max_re(&acl) < 0.0, "sizes {sizes:?}: not stabilising");
        // K is exactly zero between subsystems.
        let mut off = 0;
        for &k in sizes.iter() {
            for i in off..off + k {
                for j in (0..n).filter(|j| !(off..off + k).contains(j)) {
                    assert_eq!(split.K[(perm[i], perm[j])], 0.0);
                }
            }
            off += k;
        }
        // The whole-matrix path on the linked problem.
        let pl = RiccatiProblem::from_s(&linked(&A, &perm, sizes), &S, &Q).unwrap();
        let mut whole = CareSolver::<Dyn>::new(n, Settings::default()).unwrap();
        let w = whole.solve(&pl).unwrap();
        assert_eq!(w.report.subsystems, 1);
        let diff = (&w.K - &split.K).norm() / w.K.norm();
        assert!(
            diff < 1e-11,
            "sizes {sizes:?}: split and whole differ by {diff:e}"
        );
    }
}

#[test]
fn diagonal_problem_is_n_scalar_cares() {
    // a_i, s_i, q_i on the diagonal: k_i = (a + sqrt(a^2 + s q)) / s.
    let a = [-1.0, 0.5, 2.0, -3.0, 0.0];
    let s = [1.0, 2.0, 0.5, 4.0, 1.0];
    let q = [1.0, 3.0, 2.0, 0.5, 1.0];
    let n = a.len();
    let A = DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&a));
    let S = DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&s));
    let Q = DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&q));
    let p = RiccatiProblem::from_s(&A, &S, &Q).unwrap();
    let sol = CareSolver::<Dyn>::new(n, Settings::default())
        .unwrap()
        .solve(&p)
        .unwrap();
    assert_eq!(sol.report.subsystems, n);
    for i in 0..n {
        let k = (a[i] + (a[i] * a[i] + s[i] * q[i]).sqrt()) / s[i];
        assert!((sol.K[(i, i)] - k).abs() <= 1e-14 * k, "state {i}");
    }
}

#[test]
fn warm_starts_survive_changes_of_the_split() {
    // Two double integrators (states interleaved [x1, x2, v1, v2]), then
    // coupled by a spring between them, then apart again.
    let mut A = DMatrix::zeros(4, 4);
    A[(0, 2)] = 1.0;
    A[(1, 3)] = 1.0;
    let mut S = DMatrix::zeros(4, 4);
    S[(2, 2)] = 1.0;
    S[(3, 3)] = 1.0;
    let Q = DMatrix::identity(4, 4);
    let mut solver = CareSolver::<Dyn>::new(4, Settings::default()).unwrap();
    let p = RiccatiProblem::from_s(&A, &S, &Q).unwrap();
    let first = solver.solve(&p).unwrap();
    assert_eq!(first.report.subsystems, 2);
    // Closed form per block: [[sqrt 3, 1], [1, sqrt 3]].
    let r3 = 3f64.sqrt();
    for (i, j, v) in [(0, 0, r3), (0, 2, 1.0), (2, 2, r3), (1, 1, r3), (1, 3, 1.0)] {
        assert!((first.K[(i, j)] - v).abs() < 1e-13, "K[{i},{j}]");
    }
    let mut coupled = A.clone();
    coupled[(2, 1)] = 0.01;
    coupled[(3, 0)] = 0.01;
    for (step, a) in [&coupled, &A, &coupled, &A].into_iter().enumerate() {
        let p = RiccatiProblem::from_s(a, &S, &Q).unwrap();
        let sol = solver.solve(&p).unwrap();
        assert_eq!(sol.report.method, CareMethod::NewtonKleinman, "step {step}");
        assert!(!sol.report.fell_back, "step {step}");
        assert!(sol.report.iterations <= 3, "step {step}");
        assert!(residual(a, &S, &Q, &sol.K) < 1e-13, "step {step}");
    }
    // A reset forgets the warm state of the subsystems too.
    solver.reset();
    let cold = solver.solve(&p).unwrap();
    assert_eq!(cold.report.method, CareMethod::Sda);
    assert_eq!(cold.report.subsystems, 2);
}

#[test]
fn split_finite_horizon_agrees_with_the_whole_problem() {
    let sizes = [3usize, 4];
    let (A, S, Q, perm) = split_problem(7, &sizes);
    let n = A.nrows();
    let F = DMatrix::zeros(n, n);
    let p = RiccatiProblem::from_s(&A, &S, &Q).unwrap();
    let pl = RiccatiProblem::from_s(&linked(&A, &perm, &sizes), &S, &Q).unwrap();
    let mut split = FiniteHorizon::<Dyn>::new(n, Settings::default()).unwrap();
    let mut whole = FiniteHorizon::<Dyn>::new(n, Settings::default()).unwrap();
    for tau in [0.0, 0.05, 0.5, 3.0] {
        let gs = split.gain(&p, &F, tau).unwrap();
        let gw = whole.gain(&pl, &F, tau).unwrap();
        assert_eq!(gs.care.subsystems, 2);
        for (name, x, y) in [
            ("K", &gs.K, &gw.K),
            ("K_dot", &gs.K_dot, &gw.K_dot),
            ("K_ss", &gs.K_ss, &gw.K_ss),
        ] {
            let d = (x - y).norm() / gw.K_ss.norm();
            assert!(d < 1e-10, "tau {tau}: {name} differs by {d:e}");
        }
        // K(t_f) = F.
        if tau == 0.0 {
            assert!(gs.K.norm() < 1e-12);
        }
    }
    // A final weight that couples the blocks: the gain is computed whole.
    let mut Fc = DMatrix::identity(n, n);
    Fc[(perm[0], perm[3])] = 0.1;
    Fc[(perm[3], perm[0])] = 0.1;
    let gs = split.gain(&p, &Fc, 0.5).unwrap();
    let gw = whole.gain(&pl, &Fc, 0.5).unwrap();
    let d = (&gs.K - &gw.K).norm() / gw.K.norm();
    assert!(d < 1e-10, "coupled F: K differs by {d:e}");
}

/// Kronecker-product solution of `A'X + X A = C`.
fn kron_lyapunov(A: &DMatrix<f64>, C: &DMatrix<f64>) -> DMatrix<f64> {
    let n = A.nrows();
    let I = DMatrix::<f64>::identity(n, n);
    let L = I.kronecker(&A.transpose()) + A.transpose().kronecker(&I);
    let c = DMatrix::from_column_slice(n * n, 1, C.as_slice());
    let x = L.lu().solve(&c).unwrap();
    DMatrix::from_column_slice(n, n, x.as_slice())
}

#[test]
fn split_lyapunov_with_block_and_dense_right_hand_sides() {
    let sizes = [2usize, 3, 2];
    let (A, S, Q, _) = split_problem(11, &sizes);
    let n = A.nrows();
    // A stable split matrix: the closed loop of the split CARE.
    let K = CareSolver::<Dyn>::new(n, Settings::default())
        .unwrap()
        .solve(&RiccatiProblem::from_s(&A, &S, &Q).unwrap())
        .unwrap()
        .K;
    let acl = &A - &S * &K;
    let mut lyap = LyapunovSolver::new(&acl).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let dense = common::rand_mat(&mut rng, n, n);
    let blocks = -(&Q + &K * &S * &K);
    for (name, C) in [("block", &blocks), ("dense", &dense)] {
        let X = lyap.solve(C).unwrap();
        let Xk = kron_lyapunov(&acl, C);
        let d = (&X - &Xk).norm() / Xk.norm();
        assert!(d < 1e-12, "{name}: differs from Kronecker by {d:e}");
        let Xt = lyap.solve_transposed(C).unwrap();
        let Xtk = kron_lyapunov(&acl.transpose(), C);
        let d = (&Xt - &Xtk).norm() / Xtk.norm();
        assert!(d < 1e-12, "{name}, transposed: differs by {d:e}");
    }
    // The assembled Schur form: U orthogonal, T quasi-triangular with the
    // eigenvalues of A.
    let mr = lyap.max_real_part();
    assert!((mr - max_re(&acl)).abs() < 1e-10 * mr.abs().max(1.0));
    let (U, T) = lyap.schur();
    let (U, T) = (U.clone(), T.clone());
    assert!((U.transpose() * &U - DMatrix::identity(n, n)).norm() < 1e-14);
    for j in 0..n {
        for i in j + 2..n {
            assert_eq!(T[(i, j)], 0.0);
        }
    }
    let tr: f64 = (0..n).map(|i| T[(i, i)]).sum();
    assert!((tr - acl.trace()).abs() < 1e-12 * acl.norm());
    assert!((lyap.max_real_part() - mr).abs() == 0.0);
}

#[test]
fn split_expm_matches_closed_forms() {
    // Interleaved blocks: a rotation (exp = [[cos, sin], [-sin, cos]]), a
    // 3x3 Jordan block of 0 (exp = I + N + N^2 / 2) and a scalar -5.
    let order = [4usize, 0, 5, 2, 1, 3]; // block state -> matrix state
    let w = 1.3;
    let mut blk = DMatrix::<f64>::zeros(6, 6);
    blk[(0, 1)] = w;
    blk[(1, 0)] = -w;
    blk[(2, 3)] = 1.0;
    blk[(3, 4)] = 1.0;
    blk[(5, 5)] = -5.0;
    let mut exact = DMatrix::<f64>::zeros(6, 6);
    exact[(0, 0)] = w.cos();
    exact[(0, 1)] = w.sin();
    exact[(1, 0)] = -w.sin();
    exact[(1, 1)] = w.cos();
    for i in 2..5 {
        exact[(i, i)] = 1.0;
    }
    exact[(2, 3)] = 1.0;
    exact[(3, 4)] = 1.0;
    exact[(2, 4)] = 0.5;
    exact[(5, 5)] = (-5.0f64).exp();
    let permute = |m: &DMatrix<f64>| {
        DMatrix::from_fn(6, 6, |i, j| {
            m[(
                order.iter().position(|&x| x == i).unwrap(),
                order.iter().position(|&x| x == j).unwrap(),
            )]
        })
    };
    let (A, E) = (permute(&blk), permute(&exact));
    let mut ex = sdre::Expm::<Dyn>::new(6);
    let mut Y = DMatrix::zeros(6, 6);
    ex.compute(&A, 1.0, &mut Y).unwrap();
    let d = (&Y - &E).norm();
    assert!(
        d < 1e-14,
        "split expm differs from the closed forms by {d:e}"
    );
    // Scaled argument: exp(2 A) = exp(A)^2.
    ex.compute(&A, 2.0, &mut Y).unwrap();
    let d = (&Y - &E * &E).norm() / (&E * &E).norm();
    assert!(d < 1e-14, "exp(2A) differs from exp(A)^2 by {d:e}");
}
