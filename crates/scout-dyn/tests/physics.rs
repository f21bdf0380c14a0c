//! Physical laws and algorithm cross-checks on the Scout and on the loader
//! test chain (non-normalised axes, prismatic and continuous joints, merged
//! fixed links).

use nalgebra::{DMatrix, DVector, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use scout_dyn::{Elbow, Friction, IkMethod, ModelError, Robot};

mod common;
use common::random_state;

fn rotated() -> Robot {
    let path = format!(
        "{}/tests/data/rotated_inertia.urdf",
        env!("CARGO_MANIFEST_DIR")
    );
    Robot::from_urdf_file(std::path::Path::new(&path), &["tool"]).expect("test chain loads")
}

fn models() -> Vec<(&'static str, Robot)> {
    vec![("scout", Robot::scout()), ("rotated_inertia", rotated())]
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for (name, robot) in models() {
        for _ in 0..50 {
            let (q, _) = random_state(&robot, &mut rng);
            let m = robot.mass_matrix(&q).expect("M");
            assert!(
                (&m - m.transpose()).abs().max() < 1e-16,
                "{name}: M symmetric"
            );
            let eig = m.clone().symmetric_eigenvalues();
            assert!(
                eig.min() > 0.0,
                "{name}: M positive definite, eigenvalues {eig}"
            );
        }
    }
}

/// `M_dot - 2C` is skew-symmetric, with `M_dot` from central differences of
/// `M(q + t q_dot)`; and `C` is the Christoffel factorisation
/// `C_ij = sum_k 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i) q_dot_k`.
#[test]
fn coriolis_is_christoffel_consistent() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let h = 1e-6;
    for (name, robot) in models() {
        let n = robot.dof();
        for _ in 0..20 {
            let (q, qd) = random_state(&robot, &mut rng);
            let c = robot.coriolis_matrix(&q, &qd).expect("C");
            let shifted =
                |t: f64| -> Vec<f64> { q.iter().zip(&qd).map(|(a, b)| a + t * b).collect() };
            let m_dot = (robot.mass_matrix(&shifted(h)).expect("M")
                - robot.mass_matrix(&shifted(-h)).expect("M"))
                / (2.0 * h);
            let n_mat = &m_dot - &c * 2.0;
            let scale = m_dot.abs().max().max(1e-12);
            assert!(
                (&n_mat + n_mat.transpose()).abs().max() < 1e-7 * scale.max(1.0),
                "{name}: M_dot - 2C not skew: {}",
                (&n_mat + n_mat.transpose()).abs().max()
            );
            // Christoffel symbols from dM/dq_k.
            let dm: Vec<DMatrix<f64>> = (0..n)
                .map(|k| {
                    let mut qp = q.clone();
                    let mut qm = q.clone();
                    qp[k] += h;
                    qm[k] -= h;
                    (robot.mass_matrix(&qp).expect("M") - robot.mass_matrix(&qm).expect("M"))
                        / (2.0 * h)
                })
                .collect();
            let christoffel = DMatrix::from_fn(n, n, |i, j| {
                (0..n)
                    .map(|k| 0.5 * (dm[k][(i, j)] + dm[j][(i, k)] - dm[i][(j, k)]) * qd[k])
                    .sum::<f64>()
            });
            let err = (&christoffel - &c).abs().max();
            assert!(
                err < 1e-7 * scale.max(1.0),
                "{name}: C differs from Christoffel symbols by {err:e}"
            );
        }
    }
}

#[test]
fn rnea_equals_m_qdd_plus_c_qd_plus_g() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for (name, robot) in models() {
        for _ in 0..50 {
            let (q, qd) = random_state(&robot, &mut rng);
            let qdd: Vec<f64> = (0..robot.dof())
                .map(|_| rng.random_range(-5.0..5.0))
                .collect();
            let tau = robot.rnea(&q, &qd, &qdd).expect("rnea");
            let m = robot.mass_matrix(&q).expect("M");
            let c = robot.coriolis_matrix(&q, &qd).expect("C");
            let g = robot.gravity_torque(&q).expect("G");
            let rhs = m * DVector::from_vec(qdd) + c * DVector::from_vec(qd) + g;
            assert!((&tau - &rhs).abs().max() < 1e-12, "{name}: {tau} vs {rhs}");
        }
    }
}

/// Forward dynamics inverts RNEA (friction off).
#[test]
fn forward_dynamics_inverts_rnea() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for (name, mut robot) in models() {
        robot.friction.fill(Friction::ZERO);
        let mut data = robot.data();
        for _ in 0..20 {
            let (q, qd) = random_state(&robot, &mut rng);
            let qdd: Vec<f64> = (0..robot.dof())
                .map(|_| rng.random_range(-5.0..5.0))
                .collect();
            let tau = robot.rnea(&q, &qd, &qdd).expect("rnea");
            robot.update(&mut data, &q, &qd).expect("update");
            let mut out = vec![0.0; robot.dof()];
            robot
                .forward_dynamics(&mut data, tau.as_slice(), &mut out)
                .expect("fd");
            let err = out
                .iter()
                .zip(&qdd)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(err < 1e-9, "{name}: forward dynamics error {err:e}");
        }
    }
}

/// A frictionless, unactuated simulation conserves `T + V`. RK4 with a 0.2 ms
/// step over 2 s; the drift is measured against the largest kinetic energy of
/// the run (a much smaller scale than the total energy).
#[test]
fn energy_is_conserved_without_friction_and_torque() {
    for (name, mut robot) in models() {
        robot.friction.fill(Friction::ZERO);
        let n = robot.dof();
        let mut data = robot.data();
        let zero = vec![0.0; n];
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let (q0, qd0) = random_state(&robot, &mut rng);
        let mut x: Vec<f64> = q0
            .iter()
            .chain(qd0.iter().map(|v| v * 0.3).collect::<Vec<_>>().iter())
            .copied()
            .collect();
        let mut deriv = |x: &[f64]| -> Vec<f64> {
            robot.update(&mut data, &x[..n], &x[n..]).expect("update");
            let mut qdd = vec![0.0; n];
            robot
                .forward_dynamics(&mut data, &zero, &mut qdd)
                .expect("fd");
            x[n..].iter().copied().chain(qdd).collect()
        };
        let energy = |x: &[f64]| -> (f64, f64) {
            let mut d = robot.data();
            robot.update(&mut d, &x[..n], &x[n..]).expect("update");
            (robot.kinetic_energy(&d), robot.potential_energy(&d))
        };
        let (t0, v0) = energy(&x);
        let e0 = t0 + v0;
        let dt = 2e-4;
        let mut max_drift: f64 = 0.0;
        let mut max_kinetic = t0;
        for step in 0..10_000 {
            let k1 = deriv(&x);
            let x2: Vec<f64> = x.iter().zip(&k1).map(|(a, k)| a + 0.5 * dt * k).collect();
            let k2 = deriv(&x2);
            let x3: Vec<f64> = x.iter().zip(&k2).map(|(a, k)| a + 0.5 * dt * k).collect();
            let k3 = deriv(&x3);
            let x4: Vec<f64> = x.iter().zip(&k3).map(|(a, k)| a + dt * k).collect();
            let k4 = deriv(&x4);
            for i in 0..2 * n {
                x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
            if step % 50 == 0 {
                let (t, v) = energy(&x);
                max_kinetic = max_kinetic.max(t);
                max_drift = max_drift.max((t + v - e0).abs());
            }
        }
        let (t, v) = energy(&x);
        max_drift = max_drift.max((t + v - e0).abs());
        assert!(
            max_kinetic > 1e-3,
            "{name}: the run must actually move (max kinetic {max_kinetic})"
        );
        let rel = max_drift / max_kinetic;
        assert!(rel < 1e-6, "{name}: relative energy drift {rel:e}");
    }
}

/// With friction and gravity moved to the input as eq (51) does, the SDC form
/// reproduces the dynamics: `A(x) x + B(x) (u - G - b_nl) = [q_dot; q_ddot]`.
#[test]
fn sdc_form_reproduces_forward_dynamics() {
    let robot = Robot::scout();
    let n = robot.dof();
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let mut data = robot.data();
    for _ in 0..20 {
        let (q, qd) = random_state(&robot, &mut rng);
        let u: Vec<f64> = (0..n).map(|_| rng.random_range(-0.5..0.5)).collect();
        let (a, b) = robot.sdc(&q, &qd).expect("sdc");
        let g = robot.gravity_torque(&q).expect("G");
        let v: DVector<f64> =
            DVector::from_fn(n, |k, _| u[k] - g[k] - robot.friction[k].nonlinear(qd[k]));
        let x = DVector::from_iterator(2 * n, q.iter().chain(&qd).copied());
        let x_dot = &a * &x + &b * v;
        robot.update(&mut data, &q, &qd).expect("update");
        let mut qdd = vec![0.0; n];
        robot.forward_dynamics(&mut data, &u, &mut qdd).expect("fd");
        for k in 0..n {
            assert!((x_dot[k] - qd[k]).abs() < 1e-12);
            assert!(
                (x_dot[n + k] - qdd[k]).abs() < 1e-8 * (1.0 + qdd[k].abs()),
                "joint {k}: {} vs {}",
                x_dot[n + k],
                qdd[k]
            );
        }
    }
}

#[test]
fn closed_form_ik_round_trips_on_both_arms_and_elbows() {
    let robot = Robot::scout();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut checked = 0;
    for _ in 0..400 {
        let (q, _) = random_state(&robot, &mut rng);
        for ee in 0..2 {
            let p = robot.forward_kinematics(&q, ee).expect("fk").translation;
            for elbow in [Elbow::Up, Elbow::Down] {
                match robot.inverse_kinematics(ee, &p, elbow, None) {
                    Ok(sol) => {
                        assert_eq!(sol.method, IkMethod::ClosedForm);
                        let mut q_full = q.clone();
                        q_full[3 * ee..3 * ee + 3].copy_from_slice(&sol.q);
                        let back = robot
                            .forward_kinematics(&q_full, ee)
                            .expect("fk")
                            .translation;
                        assert!((back - p).norm() < 1e-12, "FK(IK(p)) = {back} for p = {p}");
                        checked += 1;
                    }
                    // The other branch may leave the joint limits: acceptable.
                    Err(ModelError::OutsideJointLimits { .. }) => {}
                    Err(e) => panic!("unexpected IK error {e}"),
                }
            }
        }
    }
    assert!(checked > 1000, "most targets solved ({checked})");
}

#[test]
fn elbow_branches_lie_on_either_side_of_the_shoulder_target_line() {
    let robot = Robot::scout();
    let target = Vector3::new(0.05, -0.05 - 0.1, 0.3);
    // A target in front of the shoulder at its height, and the path's start
    // point (nearly above the shoulder, where the Up branch leaves the limits).
    let front = Vector3::new(0.2, -0.1, 0.06);
    let up = robot
        .inverse_kinematics(0, &front, Elbow::Up, None)
        .expect("up");
    let down = robot
        .inverse_kinematics(0, &front, Elbow::Down, None)
        .expect("down");
    assert!(
        (up.q[2] + down.q[2]).abs() < 1e-12 && up.q[2] > 1e-3,
        "mirror elbows"
    );
    // In the arm's plane (radial, height above the shoulder) the Up elbow lies
    // to the left of the shoulder-to-target line, the Down elbow to its right.
    let side = |q: &[f64]| {
        let (ex, ez) = (0.1 * q[1].cos(), -0.1 * q[1].sin());
        0.2 * ez - 0.0 * ex
    };
    assert!(side(&up.q) > 0.0 && side(&down.q) < 0.0);
    assert!(matches!(
        robot.inverse_kinematics(0, &target, Elbow::Up, None),
        Err(ModelError::OutsideJointLimits { ref joint, .. }) if joint == "r_joint2"
    ));
    let start = robot
        .inverse_kinematics(0, &target, Elbow::Down, None)
        .expect("down at start");
    assert!(start.q[2] < 0.0);
}

#[test]
fn unreachable_targets_are_errors() {
    let robot = Robot::scout();
    // The right arm's shoulder is at (0, -0.1, 0.06); reach 0.11..0.31 m.
    let far = Vector3::new(0.5, -0.1, 0.06);
    assert!(matches!(
        robot.inverse_kinematics(0, &far, Elbow::Up, None),
        Err(ModelError::Unreachable { reach_max, .. }) if (reach_max - 0.31).abs() < 1e-12
    ));
    let near = Vector3::new(0.05, -0.1, 0.06);
    assert!(matches!(
        robot.inverse_kinematics(0, &near, Elbow::Up, None),
        Err(ModelError::Unreachable { .. })
    ));
    let nan = Vector3::new(f64::NAN, 0.0, 0.0);
    assert!(matches!(
        robot.inverse_kinematics(0, &nan, Elbow::Up, None),
        Err(ModelError::NonFinite { .. })
    ));
    assert!(matches!(
        robot.inverse_kinematics(2, &far, Elbow::Up, None),
        Err(ModelError::NoSuchEndEffector { .. })
    ));
}

#[test]
fn damped_least_squares_ik_on_a_general_chain() {
    let robot = rotated();
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    for _ in 0..20 {
        let (q, _) = random_state(&robot, &mut rng);
        let p = robot.forward_kinematics(&q, 0).expect("fk").translation;
        // Seed near the answer, as a trajectory would.
        let seed: Vec<f64> = q.iter().map(|v| v + 0.05).collect();
        let sol = robot
            .inverse_kinematics(0, &p, Elbow::Up, Some(&seed))
            .expect("dls");
        assert_eq!(sol.method, IkMethod::DampedLeastSquares);
        let back = robot.forward_kinematics(&sol.q, 0).expect("fk").translation;
        assert!(
            (back - p).norm() < 1e-10,
            "FK(IK(p)) error {}",
            (back - p).norm()
        );
    }
}

#[test]
fn terms_agree_with_the_separate_algorithms() {
    let robot = Robot::scout();
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let mut data = robot.data();
    let mut t = scout_dyn::Terms::<6, 2>::default();
    for _ in 0..10 {
        let (q, qd) = random_state(&robot, &mut rng);
        robot.terms(&mut data, &q, &qd, &mut t).expect("terms");
        let m = robot.mass_matrix(&q).expect("M");
        let c = robot.coriolis_matrix(&q, &qd).expect("C");
        let g = robot.gravity_torque(&q).expect("G");
        assert!((DMatrix::from_fn(6, 6, |i, j| t.M[(i, j)]) - m).abs().max() == 0.0);
        assert!((DMatrix::from_fn(6, 6, |i, j| t.C[(i, j)]) - c).abs().max() == 0.0);
        assert!((DVector::from_fn(6, |i, _| t.G[i]) - g).abs().max() == 0.0);
        for e in 0..2 {
            let j = robot.jacobian(&q, e).expect("J");
            assert!(
                (DMatrix::from_fn(6, 6, |r, c| t.J[e][(r, c)]) - j)
                    .abs()
                    .max()
                    == 0.0
            );
        }
    }
    let mut wrong = scout_dyn::Terms::<6, 3>::default();
    assert!(matches!(
        robot.terms(&mut data, &[0.0; 6], &[0.0; 6], &mut wrong),
        Err(ModelError::DimensionMismatch { .. })
    ));
}

/// Eq (52) clipping through the model: a torque beyond the envelope is
/// clipped to it and flagged.
#[test]
fn torques_are_clipped_to_the_motor_envelope() {
    let robot = Robot::scout();
    let mut tau = vec![1.0, 0.5, -2.0, 0.0, 0.96, -0.1];
    let qd = vec![0.0, 1.5, 0.0, 0.0, 0.0, -3.0];
    let mask = robot.clip_torques(&mut tau, &qd).expect("clip");
    // Joint 0: stall 0.55; joint 1 at 1.5 rad/s: 0.96 - 0.32*1.5 = 0.48;
    // joint 2: -0.96; joint 5 at -3 rad/s: lower limit -0.96 + 0.96 = 0.
    assert_eq!(mask, 0b100111);
    let expected = [0.55, 0.48, -0.96, 0.0, 0.96, 0.0];
    for (a, b) in tau.iter().zip(expected) {
        assert!((a - b).abs() < 1e-12, "{tau:?}");
    }
}
