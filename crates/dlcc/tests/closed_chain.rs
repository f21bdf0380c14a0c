//! The payload closing the chain between the grippers (`dlcc::closed_chain`):
//! checked against the laws it must obey, each computed independently of
//! the constrained solve (inverse dynamics by RNEA, Newton's law for the
//! payload, the constraint's second derivative, energy, statics).

use dlcc::closed_chain::ClosedChain;
use dlcc::config::Attachment;
use dlcc::scenario::{ControllerKind, Scenario};
use dlcc::simulate::Timing;
use dlcc::{Config, DlccError};
use nalgebra::{DVector, Vector3};
use scout_dyn::{Friction, Robot};

const GRIPS: [[f64; 3]; 2] = [[0.0, -0.15, 0.0], [0.0, 0.15, 0.0]];

fn grips() -> Vec<Vector3<f64>> {
    GRIPS.iter().map(|g| Vector3::from(*g)).collect()
}

/// The default path's reference at `t`: the grippers its width apart and
/// moving together (the constraint and its rate are zero).
fn held_state(t: f64) -> (Robot, Vec<f64>, Vec<f64>) {
    let s = Scenario::new(&Config::default()).expect("valid input");
    let r = s
        .scout_reference("the Scout's reference")
        .expect("the Scout")
        .at(t)
        .expect("valid input");
    (
        s.robot.clone(),
        r.q.as_slice().to_vec(),
        r.qd.as_slice().to_vec(),
    )
}

fn solve(
    robot: &Robot,
    chain: &mut ClosedChain,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
) -> (Vec<f64>, Vec<Vector3<f64>>) {
    let mut data = robot.data();
    robot.update(&mut data, q, qd).expect("valid input");
    let mut qdd = vec![0.0; robot.dof()];
    let mut f = vec![Vector3::zeros(); 2];
    chain
        .accelerations(robot, &mut data, qd, tau, &mut qdd, &mut f)
        .expect("valid input");
    (qdd, f)
}

/// Acceleration of end effector `e`: `J q_ddot + J_dot q_dot`.
fn ee_acceleration(robot: &Robot, q: &[f64], qd: &[f64], qdd: &[f64], e: usize) -> Vector3<f64> {
    let j = robot.jacobian(q, e).expect("valid input");
    let a = j.rows(0, 3) * DVector::from_column_slice(qdd);
    Vector3::new(a[0], a[1], a[2])
        + robot
            .jacobian_dot_qd(q, qd, e)
            .expect("valid input")
            .fixed_rows::<3>(0)
}

#[test]
fn the_arms_payload_and_grip_obey_their_laws() {
    let m = 0.7;
    for t in [0.3, 1.7, 3.9] {
        let (robot, q, qd) = held_state(t);
        let mut chain = ClosedChain::new(&robot, &grips(), m).expect("valid input");
        assert!(chain.weights().iter().all(|w| (w - 0.5).abs() < 1e-12));
        let tau: Vec<f64> = (0..6).map(|k| 0.3 * ((k as f64) * 1.3 + t).sin()).collect();
        let (qdd, f) = solve(&robot, &mut chain, &q, &qd, &tau);
        // The arms: M q_ddot + h(q, q_dot) + friction = tau + sum_i J_i' f_i.
        let id = robot.rnea(&q, &qd, &qdd).expect("valid input")
            + robot.friction_torque(&qd).expect("valid input");
        let mut load = DVector::zeros(6);
        for (e, fe) in f.iter().enumerate() {
            load += robot
                .jacobian(&q, e)
                .expect("valid input")
                .rows(0, 3)
                .transpose()
                * fe;
        }
        let arms = (&id - DVector::from_column_slice(&tau) - &load).amax();
        assert!(arms < 1e-10, "equation of motion off by {arms:e}");
        // The payload at the grip centre: m (c_ddot - g) = -sum_i f_i.
        let a: Vec<Vector3<f64>> = (0..2)
            .map(|e| ee_acceleration(&robot, &q, &qd, &qdd, e))
            .collect();
        let c_ddot = 0.5 * (a[0] + a[1]);
        let newton = (m * (c_ddot - robot.gravity) + f[0] + f[1]).norm();
        assert!(newton < 1e-10, "Newton's law off by {newton:e}");
        // The grip: d^2/dt^2 |p_0 - p_1|^2 = 0 on a held state.
        let v: Vec<Vector3<f64>> = (0..2)
            .map(|e| {
                let j = robot.jacobian(&q, e).expect("valid input");
                let v = j.rows(0, 3) * DVector::from_column_slice(&qd);
                Vector3::new(v[0], v[1], v[2])
            })
            .collect();
        let p: Vec<Vector3<f64>> = (0..2)
            .map(|e| {
                robot
                    .forward_kinematics(&q, e)
                    .expect("valid input")
                    .translation
            })
            .collect();
        let dp = p[0] - p[1];
        assert!((dp.norm() - 0.3).abs() < 1e-12);
        assert!(dp.dot(&(v[0] - v[1])).abs() < 1e-12);
        let phi_ddot = 2.0 * (v[0] - v[1]).norm_squared() + 2.0 * dp.dot(&(a[0] - a[1]));
        assert!(
            phi_ddot.abs() < 1e-10,
            "the grippers move apart: {phi_ddot:e}"
        );
        // The forces across the grip line are the payload's only.
        let e = dp.normalize();
        let across = |x: Vector3<f64>| x - x.dot(&e) * e;
        let weight = m * (robot.gravity - c_ddot);
        assert!((across(f[0]) - across(0.5 * weight)).norm() < 1e-10);
    }
}

#[test]
fn at_rest_the_torques_choose_the_internal_force() {
    // Torques that hold the arms still against gravity and a chosen split
    // (the weight halved plus an internal squeeze s along the grip line):
    // the arms stay at rest, and the constraint force is that split.
    let (robot, q, _) = held_state(0.0);
    let zero = vec![0.0; 6];
    let m = 0.9;
    let p0 = robot
        .forward_kinematics(&q, 0)
        .expect("valid input")
        .translation;
    let p1 = robot
        .forward_kinematics(&q, 1)
        .expect("valid input")
        .translation;
    let e = (p0 - p1).normalize();
    let gravity = robot.rnea(&q, &zero, &zero).expect("valid input");
    for s in [0.0, 3.0, -2.0] {
        let half = 0.5 * m * robot.gravity;
        let f = [half + s * e, half - s * e];
        let mut tau = gravity.clone();
        for (k, fk) in f.iter().enumerate() {
            tau -= robot
                .jacobian(&q, k)
                .expect("valid input")
                .rows(0, 3)
                .transpose()
                * fk;
        }
        let mut chain = ClosedChain::new(&robot, &grips(), m).expect("valid input");
        let (qdd, got) = solve(&robot, &mut chain, &q, &zero, tau.as_slice());
        let still = qdd.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
        assert!(still < 1e-9, "s = {s}: q_ddot {still:e}");
        for k in 0..2 {
            assert!(
                (got[k] - f[k]).norm() < 1e-9,
                "s = {s}: {:?} {:?}",
                got[k],
                f[k]
            );
        }
    }
}

#[test]
fn without_friction_or_torque_the_energy_is_kept() {
    // The arms fall from rest holding 1 kg; no friction, no torque, no
    // Baumgarte drift (a held start): the arms' and the payload's energy is
    // constant (RK4 at 0.1 ms for 0.3 s), and the grippers stay apart.
    let (mut robot, q0, _) = held_state(0.0);
    for f in robot.friction.iter_mut() {
        *f = Friction::ZERO;
    }
    let m = 1.0;
    let n = robot.dof();
    let mut chain = ClosedChain::new(&robot, &grips(), m).expect("valid input");
    let zero = vec![0.0; n];
    let energy = |q: &[f64], qd: &[f64]| {
        let mut data = robot.data();
        robot.update(&mut data, q, qd).expect("valid input");
        let arms = robot.kinetic_energy(&data) + robot.potential_energy(&data);
        let p: Vec<Vector3<f64>> = (0..2)
            .map(|e| robot.ee_pose(&data, e).expect("valid input").translation)
            .collect();
        let mut v = Vector3::zeros();
        for e in 0..2 {
            let j = robot.jacobian(q, e).expect("valid input");
            let ve = j.rows(0, 3) * DVector::from_column_slice(qd);
            v += 0.5 * Vector3::new(ve[0], ve[1], ve[2]);
        }
        let c = 0.5 * (p[0] + p[1]);
        arms + 0.5 * m * v.norm_squared() - m * robot.gravity.dot(&c)
    };
    let mut rate = |x: &[f64]| {
        let (qdd, _) = solve(&robot, &mut chain, &x[..n], &x[n..], &zero);
        let mut dx = x[n..].to_vec();
        dx.extend(qdd);
        dx
    };
    let mut x: Vec<f64> = q0.iter().chain(zero.iter()).copied().collect();
    let e0 = energy(&x[..n], &x[n..]);
    let h = 1e-4;
    for _ in 0..3000 {
        let add = |a: &[f64], b: &[f64], s: f64| -> Vec<f64> {
            a.iter().zip(b).map(|(x, y)| x + s * y).collect()
        };
        let k1 = rate(&x);
        let k2 = rate(&add(&x, &k1, h / 2.0));
        let k3 = rate(&add(&x, &k2, h / 2.0));
        let k4 = rate(&add(&x, &k3, h));
        for i in 0..2 * n {
            x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    let speed = x[n..].iter().fold(0.0_f64, |a, v| a.max(v.abs()));
    assert!(speed > 0.5, "the arms fell: {speed} rad/s");
    let drift = (energy(&x[..n], &x[n..]) - e0).abs();
    assert!(drift < 1e-7, "energy drift {drift:e} J");
    let p0 = robot
        .forward_kinematics(&x[..n], 0)
        .expect("valid input")
        .translation;
    let p1 = robot
        .forward_kinematics(&x[..n], 1)
        .expect("valid input")
        .translation;
    assert!(((p0 - p1).norm() - 0.3).abs() < 1e-9);
}

#[test]
fn bad_grips_are_refused_naming_the_key() {
    let (robot, _, _) = held_state(0.0);
    let name = |e: DlccError| match e {
        DlccError::InvalidParameter { name, .. } => name,
        other => panic!("{other}"),
    };
    let one = [Vector3::new(0.0, -0.15, 0.0)];
    assert_eq!(
        name(ClosedChain::new(&robot, &one, 1.0).expect_err("refused")),
        "path.grip_offsets"
    );
    // The centre off the grip line: a point mass there cannot be held by
    // two ball joints.
    let off = [
        Vector3::new(0.0, -0.15, 0.05),
        Vector3::new(0.0, 0.15, 0.05),
    ];
    assert_eq!(
        name(ClosedChain::new(&robot, &off, 1.0).expect_err("refused")),
        "path.grip_offsets"
    );
    let same = [Vector3::zeros(), Vector3::zeros()];
    assert_eq!(
        name(ClosedChain::new(&robot, &same, 1.0).expect_err("refused")),
        "path.grip_offsets"
    );
    assert!(ClosedChain::new(&robot, &grips(), f64::NAN).is_err());
}

#[test]
fn the_closed_loop_holds_the_grippers_apart() {
    // OSMC at 1 kHz carrying 0.5 kg: the payload keeps the grippers its
    // width apart along the whole path, and the grippers carry its weight.
    let mut config = Config::default();
    config.payload.attachment = Attachment::ClosedChain;
    let s = Scenario::new(&config).expect("valid input");
    let timing = Timing::Sampled { rate: 1000.0 };
    let run = s
        .simulate(ControllerKind::Osmc, timing, 0.5, true, None)
        .expect("valid input");
    assert!(run.failure.is_none());
    let mut worst: f64 = 0.0;
    let mut lift = 0.0;
    for r in &run.records {
        let gap = (r.arms[0].position - r.arms[1].position).norm();
        worst = worst.max((gap - 0.3).abs());
        lift -= r.arms[0].load_force.z + r.arms[1].load_force.z;
    }
    assert!(worst < 1e-8, "the grippers moved apart by {worst:e} m");
    let mean = lift / run.records.len() as f64;
    let weight = 0.5 * 9.81;
    assert!(
        (mean - weight).abs() < 0.05 * weight,
        "{mean} against {weight}"
    );
    assert!(run.max_error.iter().all(|e| *e < 0.01));
}
