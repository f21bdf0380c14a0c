//! Physical laws on kinematic trees with locked joints: the torso tree of
//! `tests/data/torso_tree.urdf` (floating root held, shared waist) and the
//! real robots copied from `example-robot-data` (TIAGo dual shares its torso
//! lift joint between the arms; Baxter's arms are independent).

use nalgebra::DMatrix;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use scout_dyn::{Friction, JointLock, Robot, UrdfOptions};

mod common;
use common::random_state;

fn data_file(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

fn trees() -> Vec<(&'static str, Robot)> {
    let locks = [
        JointLock {
            joint: "base_float",
            value: None,
        },
        JointLock {
            joint: "head_pan",
            value: Some(0.4),
        },
    ];
    let torso = Robot::from_urdf_file_with(
        &data_file("torso_tree.urdf"),
        &UrdfOptions {
            end_effectors: &["l_tool", "r_tool"],
            locked: &locks,
        },
    )
    .expect("torso tree");
    let tiago = Robot::from_urdf_file(
        &data_file("example-robot-data/tiago_dual.urdf"),
        &["arm_left_tool_link", "arm_right_tool_link"],
    )
    .expect("TIAGo dual");
    let baxter = Robot::from_urdf_file(
        &data_file("example-robot-data/baxter.urdf"),
        &["left_gripper", "right_gripper"],
    )
    .expect("Baxter");
    vec![
        ("torso_tree", torso),
        ("tiago_dual", tiago),
        ("baxter", baxter),
    ]
}

#[test]
fn mass_matrix_is_symmetric_positive_definite_on_trees() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for (name, robot) in trees() {
        for _ in 0..30 {
            let (q, _) = random_state(&robot, &mut rng);
            let m = robot.mass_matrix(&q).expect("M");
            assert_eq!(m, m.transpose(), "{name}: M symmetric");
            let eig = m.symmetric_eigenvalues();
            assert!(
                eig.min() > 0.0,
                "{name}: M positive definite, eigenvalues {eig}"
            );
        }
    }
}

/// `M_dot - 2C` skew with `M_dot` from central differences of `M(q + t q_dot)`,
/// and `C + C^T = M_dot` (the identity that makes it so).
#[test]
fn m_dot_minus_2c_is_skew_on_trees() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let h = 1e-6;
    for (name, robot) in trees() {
        for _ in 0..10 {
            let (q, qd) = random_state(&robot, &mut rng);
            let c = robot.coriolis_matrix(&q, &qd).expect("C");
            let shifted =
                |t: f64| -> Vec<f64> { q.iter().zip(&qd).map(|(a, b)| a + t * b).collect() };
            let m_dot: DMatrix<f64> = (robot.mass_matrix(&shifted(h)).expect("M")
                - robot.mass_matrix(&shifted(-h)).expect("M"))
                / (2.0 * h);
            let scale = m_dot.abs().max().max(1.0);
            let s = &m_dot - &c * 2.0;
            let skew_err = (&s + s.transpose()).abs().max();
            assert!(
                skew_err < 1e-6 * scale,
                "{name}: M_dot - 2C not skew by {skew_err:e}"
            );
            let sum_err = (&c + c.transpose() - &m_dot).abs().max();
            assert!(
                sum_err < 1e-6 * scale,
                "{name}: C + C^T != M_dot by {sum_err:e}"
            );
        }
    }
}

/// A frictionless, unactuated run conserves `T + V` (RK4, 0.2 ms, 1 s); the
/// drift is measured against the largest kinetic energy of the run.
#[test]
fn energy_is_conserved_on_trees() {
    for (name, mut robot) in trees() {
        robot.friction.fill(Friction::ZERO);
        let n = robot.dof();
        let mut data = robot.data();
        let zero = vec![0.0; n];
        let mut rng = ChaCha8Rng::seed_from_u64(13);
        let (q0, qd0) = random_state(&robot, &mut rng);
        let mut x: Vec<f64> = q0
            .iter()
            .copied()
            .chain(qd0.iter().map(|v| v * 0.3))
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
        let (mut max_drift, mut max_kinetic) = (0.0f64, t0);
        for step in 0..5_000 {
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
        assert!(
            max_kinetic > 1e-3,
            "{name}: the run must move (max kinetic {max_kinetic})"
        );
        let rel = max_drift / max_kinetic;
        assert!(rel < 1e-6, "{name}: relative energy drift {rel:e}");
    }
}

/// The Jacobian of each end effector is zero off its chain and, on a tree,
/// the shared joint moves both end effectors.
#[test]
fn jacobian_columns_follow_the_supports() {
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    for (name, robot) in trees() {
        let (q, _) = random_state(&robot, &mut rng);
        for (e, chain) in robot.chains.iter().enumerate() {
            let j = robot.jacobian(&q, e).expect("J");
            for k in 0..robot.dof() {
                let on = chain.joints.contains(&k);
                let norm = j.column(k).norm();
                assert_eq!(norm > 0.0, on, "{name}: ee {e} column {k}");
            }
        }
    }
}
