#![allow(non_snake_case)]
//! The discrete-time gain design (`Design::Discrete`): against the DLQR of
//! decoupled double integrators computed here by iterating the Riccati
//! difference equation, its limit as the period shrinks (the paper's
//! continuous-time gain), and the closed loop of the Scout's sampled loop
//! (spectral radius of the discretised SDC pair under each design's gain,
//! by Gelfand's formula on an exponential computed by nalgebra).

use nalgebra::{Matrix2, SMatrix, Vector2, Vector3};
use osmc::{
    ControlError, Controller, Design, GainSource, Horizon, Joints, Osmc, PsaForm, Reference, Sdre,
    Settings, State, StepOutput,
};
use scout_dyn::Robot;
use test_support::scout::Q0;

fn cartesian() -> Robot {
    let path = format!("{}/tests/data/cartesian.urdf", env!("CARGO_MANIFEST_DIR"));
    let mut r =
        Robot::from_urdf_file(std::path::Path::new(&path), &["r_ee", "l_ee"]).expect("fixture");
    r.gravity = Vector3::zeros();
    r
}

fn discrete(period: f64) -> Settings {
    Settings {
        design: Design::Discrete { period },
        horizon: Horizon::Steady,
        ..Settings::default()
    }
}

/// The DLQR of `m x_ddot = u` held over `T`, with the weights `q T I`,
/// `r T`: the Riccati difference equation iterated from `P = Q_d` to its
/// fixed point. Returns `(P, K_d)`.
fn double_integrator_dlqr(m: f64, q: f64, r: f64, T: f64) -> (Matrix2<f64>, [f64; 2]) {
    let Ad = Matrix2::new(1.0, T, 0.0, 1.0);
    let Bd = Vector2::new(T * T / (2.0 * m), T / m);
    let Qd = Matrix2::identity() * (q * T);
    let Rd = r * T;
    let mut P = Qd;
    for _ in 0..2_000_000 {
        let pb = P * Bd;
        let g = Rd + Bd.dot(&pb);
        let next = Qd + Ad.transpose() * (P - pb * pb.transpose() / g) * Ad;
        let change = (next - P).norm() / next.norm();
        P = next;
        if change < 1e-15 {
            break;
        }
    }
    let pb = P * Bd;
    let k = (Ad.transpose() * pb) / (Rd + Bd.dot(&pb));
    (P, [k[0], k[1]])
}

/// On two Cartesian arms the SDC pair is constant: six decoupled double
/// integrators, so the discrete design's P and K_d are each joint's DLQR,
/// and the torque is `-K_d x` for a zero reference.
#[test]
fn discrete_gain_is_the_dlqr_of_a_constant_system() {
    let masses = [1.5 + 0.8 + 0.4, 0.8 + 0.4, 0.4];
    let (q, r) = (100.0, 0.01);
    let state = State {
        q: Joints::from_column_slice(&[0.1, -0.2, 0.3, 0.0, 0.2, -0.1]),
        qd: Joints::from_column_slice(&[0.5, 0.1, -0.3, 0.2, 0.0, 0.4]),
    };
    for T in [1e-3, 5e-3] {
        let mut ctrl = Sdre::new(cartesian(), &discrete(T)).expect("controller");
        let mut out = StepOutput::default();
        ctrl.step(0.0, &state, &Reference::default(), &mut out)
            .expect("step");
        let (P, Kd) = (ctrl.K(), ctrl.feedback());
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        for j in 0..6 {
            let (p, k) = double_integrator_dlqr(masses[j % 3], q, r, T);
            for (got, want, what) in [
                (P[(j, j)], p[(0, 0)], "p11"),
                (P[(j, 6 + j)], p[(0, 1)], "p12"),
                (P[(6 + j, 6 + j)], p[(1, 1)], "p22"),
                (Kd[(j, j)], k[0], "k_q"),
                (Kd[(j, 6 + j)], k[1], "k_qd"),
            ] {
                assert!(
                    rel(got, want) < 1e-9,
                    "T {T} joint {j} {what}: {got} vs {want}"
                );
            }
            let u = -(k[0] * state.q[j] + k[1] * state.qd[j]);
            assert!(
                (out.torque[j] - u).abs() < 1e-9 * u.abs().max(1.0),
                "T {T} joint {j}: u {} vs {u}",
                out.torque[j]
            );
        }
        for i in 0..6 {
            for j in 0..12 {
                if i != j % 6 {
                    assert!(Kd[(i, j)].abs() < 1e-9, "K_d[{i},{j}] = {}", Kd[(i, j)]);
                }
            }
        }
    }
}

/// With the weights of the cost over one period (`Q T`, `R T`) the DARE
/// solution tends to the CARE solution of eq (6) as the period shrinks:
/// the closed form `p12 = m sqrt(q r)`, `p22 = m sqrt(r (q + 2 p12))`,
/// `p11 = p12 p22 / (r m^2)` of the continuous-time double integrator.
#[test]
fn discrete_gain_tends_to_the_continuous_gain() {
    let masses = [1.5 + 0.8 + 0.4, 0.8 + 0.4, 0.4];
    let (q, r): (f64, f64) = (100.0, 0.01);
    let state = State {
        q: Joints::repeat(0.1),
        qd: Joints::zeros(),
    };
    let mut errors = Vec::new();
    for T in [1e-3, 1e-4, 1e-5] {
        let mut ctrl = Sdre::new(cartesian(), &discrete(T)).expect("controller");
        let mut out = StepOutput::default();
        ctrl.step(0.0, &state, &Reference::default(), &mut out)
            .expect("step");
        let P = ctrl.K();
        let mut worst: f64 = 0.0;
        for j in 0..6 {
            let m = masses[j % 3];
            let p12 = m * (q * r).sqrt();
            let p22 = m * (r * (q + 2.0 * p12)).sqrt();
            let p11 = p12 * p22 / (r * m * m);
            for (got, want) in [
                (P[(j, j)], p11),
                (P[(j, 6 + j)], p12),
                (P[(6 + j, 6 + j)], p22),
            ] {
                worst = worst.max((got - want).abs() / want);
            }
        }
        errors.push(worst);
    }
    // First order in T: each tenfold shorter period is about ten times closer.
    assert!(errors[2] < 1e-2, "{errors:?}");
    assert!(
        errors[1] < errors[0] / 5.0 && errors[2] < errors[1] / 5.0,
        "{errors:?}"
    );
}

/// `exp([A B; 0 0] T)` by nalgebra: `(A_d, B_d)`.
fn zoh(
    A: &SMatrix<f64, 12, 12>,
    B: &SMatrix<f64, 12, 6>,
    T: f64,
) -> (SMatrix<f64, 12, 12>, SMatrix<f64, 12, 6>) {
    let mut M = SMatrix::<f64, 18, 18>::zeros();
    M.fixed_view_mut::<12, 12>(0, 0).copy_from(&(A * T));
    M.fixed_view_mut::<12, 6>(0, 12).copy_from(&(B * T));
    let E = M.exp();
    (
        E.fixed_view::<12, 12>(0, 0).into_owned(),
        E.fixed_view::<12, 6>(0, 12).into_owned(),
    )
}

/// Spectral radius by Gelfand's formula, `||M^k||^(1/k)` for `k = 2^40`,
/// the powers renormalised as they are squared (the bound's overestimate is
/// a factor `c^(1/k)`, negligible here).
fn spectral_radius(M: &SMatrix<f64, 12, 12>) -> f64 {
    let mut P = *M;
    let mut log = 0.0;
    let mut k = 1.0;
    for _ in 0..40 {
        let s = P.norm();
        if s == 0.0 {
            return 0.0;
        }
        P /= s;
        log += s.ln() / k;
        P = P * P;
        k *= 2.0;
    }
    (log + P.norm().ln() / k).exp()
}

/// The Scout at rest at the Z path's start, Table IV's weights, a hold of
/// the control period: the discretised SDC pair closed by the discrete
/// design's gain is Schur stable at 200 Hz and 1 kHz, while the paper's
/// continuous-time gain `R^-1 B' K` held over the same period is unstable
/// (the reason the sampled SDRE loop fails; dlcc's tests/simulation.rs
/// shows it in the full simulation).
#[test]
fn sampled_scout_loop_is_stable_with_the_discrete_design_only() {
    let state = State {
        q: Joints::from_column_slice(&Q0),
        qd: Joints::zeros(),
    };
    let reference = Reference {
        q: state.q,
        ..Default::default()
    };
    for rate in [200.0, 1000.0] {
        let T = 1.0 / rate;
        let mut out = StepOutput::default();
        let mut disc = Sdre::new(Robot::scout(), &discrete(T)).expect("discrete");
        disc.step(0.0, &state, &reference, &mut out).expect("step");
        let (Ad, Bd) = zoh(&disc.nominal().A, &disc.nominal().B, T);
        let rho_d = spectral_radius(&(Ad - Bd * disc.feedback()));
        let mut cont = Sdre::new(Robot::scout(), &Settings::default()).expect("continuous");
        cont.step(0.0, &state, &reference, &mut out).expect("step");
        let n = cont.nominal();
        let Kc = n.B.transpose() * cont.K() * 100.0; // R^-1 = 100 I (Table IV)
        let rho_c = spectral_radius(&(Ad - Bd * Kc));
        println!("{rate} Hz: rho discrete design {rho_d:.6}, continuous design {rho_c:.3e}");
        assert!(
            rho_d < 1.0 - 1e-4,
            "{rate} Hz: discrete design rho = {rho_d}"
        );
        assert!(rho_c > 1.5, "{rate} Hz: continuous design rho = {rho_c}");
    }
}

/// The OSMC surface with the discrete design is `s = B' P x_tilde`, `P` the
/// DARE solution (`K_dot = 0`); the finite horizon and the PSA are the
/// continuous design's and are refused with the setting named.
#[test]
fn discrete_design_settings_are_checked() {
    let state = State {
        q: Joints::from_column_slice(&Q0),
        qd: Joints::repeat(0.05),
    };
    let reference = Reference {
        q: state.q,
        ..Default::default()
    };
    let mut osmc = Osmc::new(Robot::scout(), &discrete(1e-3)).expect("osmc");
    let mut sdre = Sdre::new(Robot::scout(), &discrete(1e-3)).expect("sdre");
    let mut out = StepOutput::default();
    osmc.step(0.0, &state, &reference, &mut out)
        .expect("osmc step");
    sdre.step(0.0, &state, &reference, &mut out)
        .expect("sdre step");
    let (K, K_dot) = osmc.gain();
    assert!(
        (K - sdre.K()).norm() <= 1e-9 * K.norm(),
        "the same DARE solution"
    );
    assert_eq!(K_dot.norm(), 0.0);
    let finite = Settings {
        horizon: Settings::default().horizon,
        ..discrete(1e-3)
    };
    match Osmc::new(Robot::scout(), &finite) {
        Err(ControlError::InvalidSetting { name, reason }) => {
            assert_eq!(name, "horizon");
            assert!(reason.contains("steady"), "{reason}");
        }
        other => panic!("finite horizon with the discrete design: {other:?}"),
    }
    let psa = Settings {
        gain: GainSource::Psa {
            max_order: 4,
            form: PsaForm::General,
        },
        ..discrete(1e-3)
    };
    match Sdre::new(Robot::scout(), &psa) {
        Err(ControlError::InvalidSetting { name, reason }) => {
            assert_eq!(name, "design");
            assert!(reason.contains("exact or the frozen"), "{reason}");
        }
        other => panic!("PSA with the discrete design: {other:?}"),
    }
    for period in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        match Sdre::new(Robot::scout(), &discrete(period)) {
            Err(ControlError::InvalidSetting { name, .. }) => assert_eq!(name, "design.period"),
            other => panic!("period {period}: {other:?}"),
        }
    }
}
