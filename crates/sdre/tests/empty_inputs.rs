//! Every solver takes the empty (0 x 0) problem and returns the empty answer.
#![allow(clippy::unwrap_used)]
#![allow(non_snake_case)]

use nalgebra::DMatrix;
use sdre::{
    care, care_general, dare, dare_general, discretise_zoh, dlqr, dlyap, expm, lqr, lyapunov,
    stein, sylvester, DiscreteStability, Settings, StabilityCertificate,
};

fn z(r: usize, c: usize) -> DMatrix<f64> {
    DMatrix::zeros(r, c)
}

#[test]
fn empty_riccati() {
    let (A, Q) = (z(0, 0), z(0, 0));
    for m in [0usize, 2] {
        let (B, R) = (z(0, m), DMatrix::identity(m, m));
        let c = care(&A, &B, &Q, &R).unwrap();
        assert_eq!(c.K.shape(), (0, 0));
        assert_eq!(c.report.residual, 0.0);
        assert_eq!(c.report.stability, StabilityCertificate::Lyapunov);
        let g = care_general(
            &A,
            &B,
            &Q,
            &R,
            Some(&z(0, 0)),
            Some(&z(0, m)),
            Settings::one_shot(),
        )
        .unwrap();
        assert_eq!((g.X.shape(), g.K.shape()), ((0, 0), (m, 0)));
        let d = dare(&A, &B, &Q, &R).unwrap();
        assert_eq!((d.X.shape(), d.K.shape()), ((0, 0), (m, 0)));
        assert_eq!(d.report.stability, DiscreteStability::Stein);
        let d = dare_general(&A, &B, &Q, &R, Some(&z(0, 0)), Some(&z(0, m))).unwrap();
        assert_eq!(d.X.shape(), (0, 0));
        let l = lqr(&A, &B, &Q, &R, None).unwrap();
        assert_eq!(
            (l.K.shape(), l.X.shape(), l.poles.len()),
            ((m, 0), (0, 0), 0)
        );
        let l = dlqr(&A, &B, &Q, &R, Some(&z(0, m))).unwrap();
        assert_eq!(
            (l.K.shape(), l.X.shape(), l.poles.len()),
            ((m, 0), (0, 0), 0)
        );
    }
}

#[test]
fn empty_linear_equations() {
    let e = z(0, 0);
    assert_eq!(lyapunov(&e, &e).unwrap().shape(), (0, 0));
    assert_eq!(dlyap(&e, &e).unwrap().shape(), (0, 0));
    assert_eq!(expm(&e).unwrap().shape(), (0, 0));
    // SciPy's solve_sylvester cases: (0, 0) with (2, 2) and the other way.
    let two = DMatrix::identity(2, 2);
    assert_eq!(sylvester(&e, &two, &z(0, 2)).unwrap().shape(), (0, 2));
    assert_eq!(sylvester(&two, &e, &z(2, 0)).unwrap().shape(), (2, 0));
    assert_eq!(sylvester(&e, &e, &e).unwrap().shape(), (0, 0));
    assert_eq!(stein(&e, &two, &z(0, 2)).unwrap().shape(), (0, 2));
    assert_eq!(stein(&two, &e, &z(2, 0)).unwrap().shape(), (2, 0));
    let (Ad, Bd) = discretise_zoh(&e, &z(0, 1), 0.1).unwrap();
    assert_eq!((Ad.shape(), Bd.shape()), ((0, 0), (0, 1)));
}
