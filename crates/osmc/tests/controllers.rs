#![allow(non_snake_case)]
//! The controllers against closed forms, the sliding-mode conditions and
//! closed-loop tracking.

mod support;

use nalgebra::{SMatrix, Vector3};
use osmc::nominal::NominalModel;
use osmc::{
    ControlError, Controller, GainSource, Horizon, Joints, Osmc, PsaForm, Reference, Sdre,
    Settings, State, StepOutput, Switching, UncertaintyBounds,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use scout_dyn::Robot;
use support::{perturbed_scout, run, slow_reference, Plant};
use test_support::scout::Q0;

fn cartesian() -> Robot {
    let path = format!("{}/tests/data/cartesian.urdf", env!("CARGO_MANIFEST_DIR"));
    let mut r =
        Robot::from_urdf_file(std::path::Path::new(&path), &["r_ee", "l_ee"]).expect("fixture");
    r.gravity = Vector3::zeros();
    r
}

/// On two Cartesian arms `M` is constant and diagonal and `C = 0`, so the SDC
/// pair is constant and the SDRE gain must be the LQR gain of six decoupled
/// double integrators `m x_ddot = u`: with `Q = q I`, `R = r I`,
/// `p12 = m sqrt(q r)`, `p22 = m sqrt(r (q + 2 p12))`, `p11 = p12 p22 / (r m^2)`.
#[test]
fn sdre_gain_is_the_lqr_gain_of_a_constant_system() {
    let robot = cartesian();
    let settings = Settings::default();
    let (q, r): (f64, f64) = (100.0, 0.01);
    let masses = [1.5 + 0.8 + 0.4, 0.8 + 0.4, 0.4];
    let mut ctrl = Sdre::new(robot, &settings).expect("controller");
    let mut out = StepOutput::default();
    let state = State {
        q: Joints::from_column_slice(&[0.1, -0.2, 0.3, 0.0, 0.2, -0.1]),
        qd: Joints::from_column_slice(&[0.5, 0.1, -0.3, 0.2, 0.0, 0.4]),
    };
    let reference = Reference::default();
    ctrl.step(0.0, &state, &reference, &mut out).expect("step");
    let K = ctrl.K();
    for j in 0..6 {
        let m = masses[j % 3];
        let p12 = m * (q * r).sqrt();
        let p22 = m * (r * (q + 2.0 * p12)).sqrt();
        let p11 = p12 * p22 / (r * m * m);
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        assert!(
            rel(K[(j, j)], p11) < 1e-10,
            "p11 joint {j}: {} vs {p11}",
            K[(j, j)]
        );
        assert!(rel(K[(j, 6 + j)], p12) < 1e-10, "p12 joint {j}");
        assert!(rel(K[(6 + j, 6 + j)], p22) < 1e-10, "p22 joint {j}");
        // The law: u = -(1/(r m)) (p12 q + p22 q_dot) for a zero reference.
        let u = -(p12 * state.q[j] + p22 * state.qd[j]) / (r * m);
        assert!(
            (out.torque[j] - u).abs() < 1e-9 * u.abs().max(1.0),
            "u joint {j}: {} vs {u}",
            out.torque[j]
        );
    }
    // Decoupled: no cross-joint gain.
    for i in 0..12 {
        for j in 0..12 {
            if i % 6 != j % 6 {
                assert!(K[(i, j)].abs() < 1e-9, "K[{i},{j}] = {}", K[(i, j)]);
            }
        }
    }
}

fn steady_sign_settings() -> Settings {
    Settings {
        horizon: Horizon::Steady,
        switching: Switching::Sign,
        ..Settings::default()
    }
}

/// `s_dot = d/dt [B(q)^T K x_tilde]` with `K` held at the controller's
/// `(K, K_dot)` (the law's own derivative, eq 13), for the plant's true
/// `x_dot`.
fn s_dot(ctrl: &Osmc, state: &State, reference: &Reference, qdd_true: &Joints) -> Joints {
    let n = ctrl.nominal();
    let (K, K_dot) = ctrl.gain();
    let mut x_tilde = nalgebra::SVector::<f64, 12>::zeros();
    let mut x_tilde_dot = nalgebra::SVector::<f64, 12>::zeros();
    for k in 0..6 {
        x_tilde[k] = state.q[k] - reference.q[k];
        x_tilde[6 + k] = state.qd[k] - reference.qd[k];
        x_tilde_dot[k] = state.qd[k] - reference.qd[k];
        x_tilde_dot[6 + k] = qdd_true[k] - reference.qdd[k];
    }
    let kx: Joints = (K * x_tilde).fixed_rows::<6>(6).into_owned();
    let kdx: Joints = (K * x_tilde_dot + K_dot * x_tilde)
        .fixed_rows::<6>(6)
        .into_owned();
    // B_dot^T K x = -M^-1 M_dot M^-1 (K x)_vel.
    n.M_inv * kdx - n.M_inv * n.M_dot * n.M_inv * kx
}

/// Eq (25): with the plant inside the configured bounds (each body's mass and
/// inertia within +-10 %, friction +-20 %, a matched disturbance within its
/// bound), `s_i s_dot_i <= -eta_i |s_i|` at every sampled state.
#[test]
fn reaching_condition_holds_inside_the_bounds() {
    let settings = steady_sign_settings();
    let bounds = settings.uncertainty;
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let mut checked = 0;
    for trial in 0..40 {
        let eps: [f64; 6] =
            std::array::from_fn(|_| rng.random_range(-bounds.inertia..bounds.inertia));
        let eps_f = rng.random_range(-bounds.friction..bounds.friction);
        let mut plant = Plant::new(perturbed_scout(&eps, eps_f));
        let d: Joints = Joints::from_fn(|j, _| rng.random_range(-1.0..1.0) * bounds.disturbance[j]);
        plant.disturbance = Box::new(move |_, _| d);
        let mut ctrl = Osmc::new(Robot::scout(), &settings).expect("controller");
        let t = rng.random_range(0.0..3.0);
        let reference = slow_reference(t, &Q0);
        let state = State {
            q: reference.q + Joints::from_fn(|_, _| rng.random_range(-0.02..0.02)),
            qd: reference.qd + Joints::from_fn(|_, _| rng.random_range(-0.1..0.1)),
        };
        let mut out = StepOutput::default();
        ctrl.step(t, &state, &reference, &mut out).expect("step");
        assert_eq!(
            out.clipped, 0,
            "trial {trial}: torques must stay inside the envelope for this check"
        );
        let qdd = plant.acceleration(t, &state, &out.torque);
        let sd = s_dot(&ctrl, &state, &reference, &qdd);
        let s = ctrl.diagnostics().s;
        for i in 0..6 {
            let lhs = s[i] * sd[i];
            let rhs = -settings.eta[i] * s[i].abs();
            assert!(
                lhs <= rhs + 1e-9 * s[i].abs(),
                "trial {trial} joint {i}: s s_dot = {lhs:e} > -eta |s| = {rhs:e}"
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 240);
}

/// Outside the bounds (a disturbance five times its bound, pushing s away
/// from zero) the reaching condition may fail, and it does.
#[test]
fn reaching_condition_fails_outside_the_bounds() {
    let settings = Settings {
        uncertainty: UncertaintyBounds {
            disturbance: Joints::repeat(0.01),
            ..UncertaintyBounds::default()
        },
        ..steady_sign_settings()
    };
    let mut ctrl = Osmc::new(Robot::scout(), &settings).expect("controller");
    let mut violated = 0;
    let mut rng = ChaCha8Rng::seed_from_u64(22);
    for _ in 0..20 {
        let t = rng.random_range(0.0..3.0);
        let reference = slow_reference(t, &Q0);
        let state = State {
            q: reference.q + Joints::from_fn(|_, _| rng.random_range(-0.02..0.02)),
            qd: reference.qd,
        };
        let mut out = StepOutput::default();
        ctrl.step(t, &state, &reference, &mut out).expect("step");
        let s = ctrl.diagnostics().s;
        // A disturbance that pushes every s_i away from zero: B^T K B d has the
        // sign of s when d = (B^T K B)^-1 ... use d = M K22^-1 M sgn(s) scaled.
        let n = ctrl.nominal();
        let K22: SMatrix<f64, 6, 6> = ctrl.gain().0.fixed_view::<6, 6>(6, 6).into_owned();
        let dir = n.M * K22.try_inverse().expect("K22") * n.M * s.map(f64::signum);
        let scale = 5.0 * 0.01 / dir.abs().max();
        let d = dir * scale;
        let mut plant = Plant::new(Robot::scout());
        plant.disturbance = Box::new(move |_, _| d);
        let qdd = plant.acceleration(t, &state, &out.torque);
        let sd = s_dot(&ctrl, &state, &reference, &qdd);
        for i in 0..6 {
            if s[i] * sd[i] > -settings.eta[i] * s[i].abs() {
                violated += 1;
            }
        }
    }
    assert!(
        violated > 0,
        "a disturbance five times the bound must break eq (25) somewhere"
    );
}

/// Eq (14) on the nominal plant: with the correction off, `s_dot = 0`, by
/// central differences of `s(t) = B(q(t))^T K(x0, t) x_tilde(t)` along the
/// plant's motion under the held torque (K at the frozen state x0, its time
/// argument moving: the finite-horizon gain of eqs 8-12).
#[test]
fn equivalent_control_makes_s_dot_zero() {
    let settings = Settings {
        horizon: Horizon::Finite {
            final_time: 6.0,
            final_weight: 100.0,
        },
        switching: Switching::Sign,
        eta: Joints::repeat(1e-300),
        uncertainty: UncertaintyBounds {
            inertia: 0.0,
            friction: 0.0,
            payload: 0.0,
            disturbance: Joints::zeros(),
        },
        ..Settings::default()
    };
    let mut ctrl = Osmc::new(Robot::scout(), &settings).expect("controller");
    let t0 = 1.0;
    let reference = |t: f64| slow_reference(t, &Q0);
    let r0 = reference(t0);
    let x0 = State {
        q: r0.q + Joints::from_column_slice(&[0.01, -0.02, 0.015, -0.01, 0.02, 0.005]),
        qd: r0.qd + Joints::from_column_slice(&[0.05, 0.03, -0.04, 0.02, -0.05, 0.01]),
    };
    let mut out = StepOutput::default();
    ctrl.step(t0, &x0, &r0, &mut out).expect("step");
    let tau = out.torque;
    assert_eq!(out.clipped, 0);
    let mut plant = Plant::new(Robot::scout());
    // The plant from x0 over +-h under the held torque (RK4, fine steps).
    let mut integrate = |h: f64| -> State {
        let steps = 20;
        let dt = h / steps as f64;
        let mut x = x0;
        for i in 0..steps {
            let t = t0 + i as f64 * dt;
            let k1v = plant.acceleration(t, &x, &tau);
            let k1q = x.qd;
            let x2 = State {
                q: x.q + k1q * (dt / 2.0),
                qd: x.qd + k1v * (dt / 2.0),
            };
            let k2v = plant.acceleration(t, &x2, &tau);
            let x3 = State {
                q: x.q + x2.qd * (dt / 2.0),
                qd: x.qd + k2v * (dt / 2.0),
            };
            let k3v = plant.acceleration(t, &x3, &tau);
            let x4 = State {
                q: x.q + x3.qd * dt,
                qd: x.qd + k3v * dt,
            };
            let k4v = plant.acceleration(t, &x4, &tau);
            x.q += (k1q + x2.qd * 2.0 + x3.qd * 2.0 + x4.qd) * (dt / 6.0);
            x.qd += (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (dt / 6.0);
        }
        x
    };
    // K(x0, t) at t0 +- h from the finite-horizon gain of the frozen pair.
    let mut model =
        NominalModel::new(Robot::scout(), &settings.R, &settings.load_weights, 0.0).expect("model");
    model.evaluate(&x0, &r0).expect("model");
    let (A, S) = (model.step.A, model.step.S);
    let mut fh =
        sdre::FiniteHorizon::<nalgebra::U12>::new(12, sdre::Settings::default()).expect("fh");
    let problem = sdre::RiccatiProblem::from_s(&A, &S, &settings.Q).expect("problem");
    let F = SMatrix::<f64, 12, 12>::identity() * 100.0;
    let s_at = |x: &State,
                t: f64,
                fh: &mut sdre::FiniteHorizon<nalgebra::U12>,
                model: &mut NominalModel|
     -> Joints {
        let k = fh.gain(&problem, &F, 6.0 - t).expect("gain").K;
        model.evaluate(x, &reference(t)).expect("model");
        let r = reference(t);
        let mut xt = nalgebra::SVector::<f64, 12>::zeros();
        for j in 0..6 {
            xt[j] = x.q[j] - r.q[j];
            xt[6 + j] = x.qd[j] - r.qd[j];
        }
        model.step.M_inv * (k * xt).fixed_rows::<6>(6).into_owned()
    };
    let h = 1e-4;
    let xp = integrate(h);
    let xm = integrate(-h);
    let sp = s_at(&xp, t0 + h, &mut fh, &mut model);
    let sm = s_at(&xm, t0 - h, &mut fh, &mut model);
    let sdot = (sp - sm) / (2.0 * h);
    // Scale: the s_dot that a 1 % torque error causes (it must be clearly
    // non-zero, and the equivalent control's s_dot far below it).
    let tau_off = tau * 1.01;
    let mut plant2 = Plant::new(Robot::scout());
    let qdd = plant2.acceleration(t0, &x0, &tau_off);
    let sd_off = s_dot(&ctrl, &x0, &r0, &qdd);
    assert!(
        sd_off.abs().max() > 1e-3,
        "a 1 % torque error moves s: {}",
        sd_off.transpose()
    );
    assert!(
        sdot.abs().max() < 1e-3 * sd_off.abs().max(),
        "s_dot = {} under u_n, {} under 1.01 u_n",
        sdot.transpose(),
        sd_off.transpose()
    );
}

#[test]
fn osmc_holds_s_at_zero_on_the_nominal_plant() {
    let settings = Settings::default();
    let mut ctrl = Osmc::new(Robot::scout(), &settings).expect("controller");
    let mut plant = Plant::new(Robot::scout());
    let (err, s) = run(
        &mut ctrl,
        &mut plant,
        &|t| slow_reference(t, &Q0),
        2.0,
        1e-3,
        1e-3,
        0.0,
    );
    assert!(s < 1e-7, "|s| grew to {s:e}");
    assert!(err < 1e-7, "joint error {err:e}");
}

#[test]
fn both_controllers_track_a_slow_trajectory_on_the_nominal_plant() {
    let settings = Settings::default();
    let reference = |t| slow_reference(t, &Q0);
    let mut osmc = Osmc::new(Robot::scout(), &settings).expect("osmc");
    let (e_osmc, _) = run(
        &mut osmc,
        &mut Plant::new(Robot::scout()),
        &reference,
        3.0,
        1e-3,
        1e-3,
        0.0,
    );
    assert!(e_osmc < 1e-4, "OSMC joint error {e_osmc:e} rad");
    // The SDRE loop is stiff (fastest pole ~ -1.2e5 rad/s at the start
    // posture): RK4 needs h < 2.8 / 1.2e5; the gain is held over 1 ms.
    let mut sdre = Sdre::new(Robot::scout(), &settings).expect("sdre");
    let (e_sdre, _) = run(
        &mut sdre,
        &mut Plant::new(Robot::scout()),
        &reference,
        0.5,
        5e-6,
        1e-3,
        0.0,
    );
    assert!(e_sdre < 1e-4, "SDRE joint error {e_sdre:e} rad");
}

/// The uncertain plant (masses +10 %, friction +20 %, 0.01 N m disturbance):
/// tracking errors of both controllers, printed, with what sliding-mode
/// theory predicts checked: with ideal switching OSMC stays on the surface,
/// so its error decays; the boundary layer trades that for a bounded error.
#[test]
fn tracking_under_uncertainty() {
    let reference = |t| slow_reference(t, &Q0);
    let eps = [0.1; 6];
    let make_plant = || {
        let mut p = Plant::new(perturbed_scout(&eps, 0.2));
        p.disturbance = Box::new(|t, _| Joints::repeat(0.01 * (3.0 * t).sin()));
        p
    };
    let duration = 0.5;
    let h = 5e-6;
    let mut sdre = Sdre::new(Robot::scout(), &Settings::default()).expect("sdre");
    let (e_sdre, _) = run(
        &mut sdre,
        &mut make_plant(),
        &reference,
        duration,
        h,
        1e-3,
        0.2,
    );
    let sign = Settings {
        switching: Switching::Sign,
        ..Settings::default()
    };
    let mut osmc_sign = Osmc::new(Robot::scout(), &sign).expect("osmc");
    let (e_sign, s_sign) = run(
        &mut osmc_sign,
        &mut make_plant(),
        &reference,
        duration,
        h,
        1e-3,
        0.2,
    );
    let phi = 0.01;
    let sat = Settings {
        switching: Switching::Saturation { phi },
        ..Settings::default()
    };
    let mut osmc_sat = Osmc::new(Robot::scout(), &sat).expect("osmc");
    let (e_sat, s_sat) = run(
        &mut osmc_sat,
        &mut make_plant(),
        &reference,
        duration,
        h,
        1e-3,
        0.2,
    );
    let mut osmc_bl = Osmc::new(Robot::scout(), &Settings::default()).expect("osmc");
    let (e_bl, s_bl) = run(
        &mut osmc_bl,
        &mut make_plant(),
        &reference,
        duration,
        h,
        1e-3,
        0.2,
    );
    println!(
        "max joint error after 0.2 s: SDRE {e_sdre:.3e} rad; OSMC sign {e_sign:.3e} rad (|s| {s_sign:.1e}), \
         saturation phi = {phi} {e_sat:.3e} rad (|s| {s_sat:.1e}), boundary layer lambda = 500 {e_bl:.3e} rad (|s| {s_bl:.1e})"
    );
    assert!(
        e_sign < e_sdre,
        "ideal sliding must beat the SDRE: {e_sign:e} vs {e_sdre:e}"
    );
    assert!(
        s_sat <= phi * 1.01,
        "boundary layer: |s| {s_sat:e} must stay within phi = {phi}"
    );
}

#[test]
fn every_gain_source_runs_the_same_law() {
    let reference = |t| slow_reference(t, &Q0);
    let far = slow_reference(1.0, &Q0).q;
    for gain in [
        GainSource::Exact,
        GainSource::Psa {
            max_order: 6,
            form: PsaForm::General,
        },
        GainSource::Psa {
            max_order: 6,
            form: PsaForm::Series {
                from: Joints::from(Q0),
                to: far,
            },
        },
        GainSource::Frozen,
    ] {
        for horizon in [Horizon::Steady, Settings::default().horizon] {
            let settings = Settings {
                gain,
                horizon,
                ..Settings::default()
            };
            let mut osmc = Osmc::new(Robot::scout(), &settings).expect("osmc");
            let (e, _) = run(
                &mut osmc,
                &mut Plant::new(Robot::scout()),
                &reference,
                1.0,
                1e-3,
                1e-3,
                0.0,
            );
            assert!(e < 1e-4, "{gain:?} {horizon:?}: error {e:e}");
        }
    }
}

#[test]
fn gain_scheduler_refuses_an_indefinite_cost_weight() {
    // The CARE solver accepts any symmetric Q; the controllers' cost (eq. 4)
    // needs Q >= 0, and the gain scheduler checks it.
    let mut Q = nalgebra::SMatrix::<f64, 6, 6>::identity();
    Q[(2, 2)] = -1e-3;
    let r = osmc::gain::GainScheduler::<nalgebra::U6>::new(GainSource::Exact, Horizon::Steady, &Q);
    assert!(
        matches!(
            r,
            Err(ControlError::Gain(
                sdre::SdreError::NotPositiveSemidefinite { name: "Q" }
            ))
        ),
        "{:?}",
        r.err()
    );
}

#[test]
fn settings_and_inputs_are_validated() {
    let bad = |f: &dyn Fn(&mut Settings), name: &str| {
        let mut s = Settings::default();
        f(&mut s);
        match Osmc::new(Robot::scout(), &s) {
            Err(ControlError::InvalidSetting { name: n, .. }) => assert_eq!(n, name),
            other => panic!("{name}: expected InvalidSetting, got {other:?}"),
        }
        assert!(matches!(
            Sdre::new(Robot::scout(), &s),
            Err(ControlError::InvalidSetting { .. })
        ));
    };
    bad(&|s| s.R[(0, 0)] = -1.0, "R");
    bad(&|s| s.R[(0, 1)] = 0.5, "R");
    bad(&|s| s.Q[(3, 3)] = -1.0, "Q");
    bad(&|s| s.Q[(0, 0)] = f64::NAN, "Q");
    bad(
        &|s| s.switching = Switching::Saturation { phi: 0.0 },
        "switching.phi",
    );
    bad(
        &|s| s.switching = Switching::Saturation { phi: -1.0 },
        "switching.phi",
    );
    bad(
        &|s| {
            s.horizon = Horizon::Finite {
                final_time: 0.0,
                final_weight: 1.0,
            }
        },
        "horizon.final_time",
    );
    bad(
        &|s| {
            s.horizon = Horizon::Finite {
                final_time: f64::NAN,
                final_weight: 1.0,
            }
        },
        "horizon.final_time",
    );
    bad(&|s| s.eta[2] = 0.0, "eta");
    bad(&|s| s.uncertainty.inertia = 1.5, "uncertainty.inertia");
    bad(&|s| s.payload_mass = -0.1, "payload_mass");
    bad(
        &|s| {
            s.gain = GainSource::Psa {
                max_order: 0,
                form: PsaForm::General,
            }
        },
        "gain.max_order",
    );
    bad(
        &|s| s.load_weights[1] = -nalgebra::Matrix3::identity(),
        "load_weights",
    );

    let mut ctrl = Osmc::new(Robot::scout(), &Settings::default()).expect("osmc");
    let mut out = StepOutput::default();
    let mut state = State::default();
    state.q[1] = f64::NAN;
    assert!(matches!(
        ctrl.step(0.0, &state, &Reference::default(), &mut out),
        Err(ControlError::NonFinite { .. })
    ));
    let mut r = Reference::default();
    r.qdd[0] = f64::INFINITY;
    assert!(matches!(
        ctrl.step(0.0, &State::default(), &r, &mut out),
        Err(ControlError::NonFinite { .. })
    ));
    assert!(matches!(
        ctrl.step(f64::NAN, &State::default(), &Reference::default(), &mut out),
        Err(ControlError::NonFinite { .. })
    ));
    let arm = Robot::scout().single_chain(0).expect("arm");
    assert!(matches!(
        Osmc::new(arm, &Settings::default()),
        Err(ControlError::UnsupportedModel(_))
    ));
}

#[test]
fn torques_are_clipped_and_flagged() {
    let mut ctrl = Sdre::new(Robot::scout(), &Settings::default()).expect("sdre");
    let mut out = StepOutput::default();
    let reference = slow_reference(0.0, &Q0);
    // A large error asks for far more torque than the motors have.
    let state = State {
        q: reference.q + Joints::repeat(0.5),
        qd: reference.qd,
    };
    ctrl.step(0.0, &state, &reference, &mut out).expect("step");
    assert_eq!(out.clipped, 0b111111);
    let robot = Robot::scout();
    for k in 0..6 {
        let (lo, hi) = robot.actuators[k].limits(state.qd[k]);
        assert!(out.torque[k] >= lo - 1e-15 && out.torque[k] <= hi + 1e-15);
        assert!(out.torque_unclipped[k].abs() > out.torque[k].abs());
    }
}
