//! Power series approximation (eqs. 32-38).
#![allow(clippy::unwrap_used)]
#![allow(non_snake_case)]
mod common;

use nalgebra::DMatrix;
use sdre::{CareSolver, PsaGeneral, PsaSeries, PsaSettings, RiccatiProblem, SdreError, Settings};

fn exact(A: &DMatrix<f64>, S: &DMatrix<f64>, Q: &DMatrix<f64>) -> DMatrix<f64> {
    let p = RiccatiProblem::from_s(A, S, Q).unwrap();
    CareSolver::<nalgebra::Dyn>::new(A.nrows(), Settings::default())
        .unwrap()
        .solve_cold(&p)
        .unwrap()
        .K
}

fn fixture() -> (RiccatiProblem<nalgebra::Dyn>, DMatrix<f64>, DMatrix<f64>) {
    let n = 6;
    let (A, B, Q, R) = common::random_system(7, n);
    let p = RiccatiProblem::new(&A, &B, &Q, &R).unwrap();
    let dA = DMatrix::from_fn(n, n, |i, j| ((i * 13 + j * 7) % 9) as f64 / 4.0 - 1.0);
    let W = DMatrix::from_fn(n, n, |i, j| ((i * 5 + j * 11) % 7) as f64 / 7.0 - 0.4);
    let dS = &W * W.transpose() * 0.2;
    (p, dA, dS)
}

#[test]
fn series_converges_geometrically_to_exact_care() {
    let (p, dA, _) = fixture();
    let g = 0.01;
    let A = p.a() + &dA * g;
    let Kx = exact(&A, p.s(), p.q());
    let mut errs = vec![];
    for order in 1..=7 {
        let s = PsaSeries::new(
            &p,
            &dA,
            None,
            PsaSettings {
                max_order: order,
                tol: 1e-300,
                g_max: 1.0,
            },
        )
        .unwrap();
        assert_eq!(s.order(), order);
        let K = s.eval(g).unwrap();
        errs.push((&K - &Kx).norm() / Kx.norm());
    }
    eprintln!("PSA errors by order: {errs:?}");
    for w in errs.windows(2) {
        if w[0] > 1e-12 {
            assert!(w[1] < 0.5 * w[0], "not decreasing geometrically: {errs:?}");
        }
    }
    assert!(errs[6] < 1e-4 * errs[0], "{errs:?}");
    // Status: truncation residual small and converging.
    let mut s = PsaSeries::new(
        &p,
        &dA,
        None,
        PsaSettings {
            max_order: 7,
            tol: 1e-300,
            g_max: 1.0,
        },
    )
    .unwrap();
    let st = s.status(g).unwrap();
    assert!(st.converging && st.ratio < 1.0, "{st:?}");
    // The truncation residual is of the order of the first neglected term.
    let Kn = s.eval(g).unwrap();
    assert!(
        st.truncation_residual < 1e-6 && (&Kn - &Kx).norm() / Kx.norm() < 1e-6,
        "{st:?}"
    );
}

#[test]
fn first_term_is_the_derivative_of_the_exact_gain() {
    // K_1 = dK/dg at g = 0, with and without dS (checks the dS extension).
    let (p, dA, dS) = fixture();
    for with_ds in [false, true] {
        let s = PsaSeries::new(
            &p,
            &dA,
            if with_ds { Some(&dS) } else { None },
            PsaSettings::default(),
        )
        .unwrap();
        // One-sided (g >= 0 keeps S + g dS positive semidefinite) second-order differences.
        let h = 1e-4;
        let kx = |g: f64| {
            let S = if with_ds {
                p.s() + &dS * g
            } else {
                p.s().clone()
            };
            exact(&(p.a() + &dA * g), &S, p.q())
        };
        let (k0, k1, k2) = (kx(0.0), kx(h), kx(2.0 * h));
        let d1 = (&k1 * 4.0 - &k0 * 3.0 - &k2) / (2.0 * h);
        let K1 = &s.terms()[1];
        assert!(
            (&d1 - K1).norm() / K1.norm() < 1e-6,
            "with_ds={with_ds}: {:e}",
            (&d1 - K1).norm() / K1.norm()
        );
        // Second term: K_2 = (1/2) d2K/dg2 (second-order one-sided difference).
        let h = 2e-4;
        let (k1, k2, k3) = (kx(h), kx(2.0 * h), kx(3.0 * h));
        let d2 = (&k0 * 2.0 - &k1 * 5.0 + &k2 * 4.0 - &k3) / (h * h) / 2.0;
        let K2 = &s.terms()[2];
        assert!(
            (&d2 - K2).norm() / K2.norm() < 1e-3,
            "with_ds={with_ds}: K2 {:e}",
            (&d2 - K2).norm() / K2.norm()
        );
    }
}

#[test]
fn zero_ds_reduces_exactly_to_the_paper() {
    let (p, dA, _) = fixture();
    let z = DMatrix::zeros(6, 6);
    let a = PsaSeries::new(&p, &dA, None, PsaSettings::default()).unwrap();
    let b = PsaSeries::new(&p, &dA, Some(&z), PsaSettings::default()).unwrap();
    for (x, y) in a.terms().iter().zip(b.terms()) {
        assert_eq!(x, y);
    }
}

#[test]
fn series_with_varying_s_converges() {
    let (p, dA, dS) = fixture();
    let g = 0.01;
    let Kx = exact(&(p.a() + &dA * g), &(p.s() + &dS * g), p.q());
    let s = PsaSeries::new(
        &p,
        &dA,
        Some(&dS),
        PsaSettings {
            max_order: 24,
            tol: 1e-13,
            g_max: g,
        },
    )
    .unwrap();
    let K = s.eval(g).unwrap();
    assert!(
        (&K - &Kx).norm() / Kx.norm() < 1e-10,
        "{:e}",
        (&K - &Kx).norm() / Kx.norm()
    );
    assert!(s.order() < 24, "early stop expected, order {}", s.order());
}

#[test]
fn general_form_converges_and_reports_divergence() {
    let (p, dA, dS) = fixture();
    let mut psa = PsaGeneral::new(
        &p,
        PsaSettings {
            max_order: 20,
            tol: 1e-13,
            g_max: 1.0,
        },
    )
    .unwrap();
    let A = p.a() + &dA * 0.02;
    let S = p.s() + &dS * 0.02;
    let r = psa.eval(&A, Some(&S)).unwrap();
    let Kx = exact(&A, &S, p.q());
    assert!(r.converged && r.order < 20, "{} {}", r.converged, r.order);
    assert!((&r.K - &Kx).norm() / Kx.norm() < 1e-11);
    assert!(r.truncation_residual < 1e-11);
    // In place: the same sum into the caller's matrix; a wrong size is refused.
    let mut K = &Kx * 0.0;
    let report = psa.eval_into(&A, Some(&S), &mut K).unwrap();
    assert!(report.converged && report.order == r.order);
    assert!((&K - &Kx).norm() / Kx.norm() < 1e-11);
    let mut wrong = DMatrix::<f64>::zeros(1, 1);
    assert!(matches!(
        psa.eval_into(&A, Some(&S), &mut wrong),
        Err(SdreError::DimensionMismatch { .. })
    ));
    // Large perturbation: the series diverges and says so.
    let A = p.a() + &dA * 3.0;
    match psa.eval(&A, None) {
        Err(SdreError::PsaDiverged { order, ratio }) => assert!(ratio > 1.0 && order >= 2),
        other => panic!(
            "expected divergence, got {:?}",
            other.map(|r| (r.order, r.truncation_residual))
        ),
    }
    // Paper form flags the same.
    let mut s = PsaSeries::new(
        &p,
        &dA,
        None,
        PsaSettings {
            max_order: 8,
            tol: 1e-300,
            g_max: 1.0,
        },
    )
    .unwrap();
    let st = s.status(3.0).unwrap();
    assert!(!st.converging && st.ratio > 1.0, "{st:?}");
}
