//! Zero-order-hold discretisation against closed forms.
#![allow(clippy::unwrap_used)]
#![allow(non_snake_case)]

use nalgebra::{Matrix1, Matrix2, Vector2};
use sdre::{discretise_zoh, SdreError, Zoh};

#[test]
fn scalar_and_double_integrator() {
    for &(a, b, dt) in &[(-2.0, 3.0, 0.1), (0.5, 1.0, 1e-3), (-1e4, 2.0, 1e-3)] {
        let (Ad, Bd) = discretise_zoh(&Matrix1::new(a), &Matrix1::new(b), dt).unwrap();
        let ad = (a * dt).exp();
        let bd = (a * dt).exp_m1() / a * b;
        assert!((Ad[(0, 0)] - ad).abs() <= 1e-15 * ad.max(1e-300) + 1e-300);
        assert!(
            (Bd[(0, 0)] - bd).abs() <= 1e-14 * bd.abs(),
            "{} {bd}",
            Bd[(0, 0)]
        );
    }
    // Singular A: the double integrator, A_d = [[1, dt], [0, 1]], B_d = [dt^2/2; dt].
    let A = Matrix2::new(0.0, 1.0, 0.0, 0.0);
    let B = Vector2::new(0.0, 1.0);
    let dt = 0.05;
    let (Ad, Bd) = discretise_zoh(&A, &B, dt).unwrap();
    assert!((Ad - Matrix2::new(1.0, dt, 0.0, 1.0)).norm() < 1e-16);
    assert!((Bd - Vector2::new(dt * dt / 2.0, dt)).norm() < 1e-17);
}

#[test]
fn two_half_periods_make_one_period() {
    let A = Matrix2::new(-0.3, 2.0, -1.5, -0.1);
    let B = Vector2::new(0.2, 1.0);
    let mut z = Zoh::new(2, 1);
    let (mut Ad, mut Bd) = (Matrix2::zeros(), Vector2::zeros());
    let (mut Ah, mut Bh) = (Matrix2::zeros(), Vector2::zeros());
    z.discretise(&A, &B, 0.4, &mut Ad, &mut Bd).unwrap();
    z.discretise(&A, &B, 0.2, &mut Ah, &mut Bh).unwrap();
    // x(2h) = Ah (Ah x + Bh u) + Bh u
    assert!((Ad - Ah * Ah).norm() < 1e-14);
    assert!((Bd - (Ah * Bh + Bh)).norm() < 1e-14);
}

#[test]
fn invalid_period_and_shapes() {
    let A = Matrix2::identity();
    let B = Vector2::new(0.0, 1.0);
    for dt in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            discretise_zoh(&A, &B, dt),
            Err(SdreError::InvalidSamplePeriod { .. })
        ));
    }
    let mut z = Zoh::new(3, 1);
    let (mut Ad, mut Bd) = (Matrix2::zeros(), Vector2::zeros());
    assert!(matches!(
        z.discretise(&A, &B, 0.1, &mut Ad, &mut Bd),
        Err(SdreError::DimensionMismatch { .. })
    ));
}
