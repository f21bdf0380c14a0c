//! The load feed-forward from measured grip forces (`Reference::grip_forces`):
//! it replaces the modelled split of eqs (40)-(46) in `u_add` (eq 51) and in
//! the correction gain, and enters the torque as `-J^T f` per gripper.

use nalgebra::Vector3;
use osmc::{ControlError, Controller, Osmc, Reference, Sdre, Settings, State, StepOutput};
use scout_dyn::{LoadSplit, Robot};
use test_support::scout::state_and_reference;

fn controllers(settings: &Settings) -> Vec<Box<dyn Controller>> {
    vec![
        Box::new(Osmc::new(Robot::scout(), settings).expect("osmc")),
        Box::new(Sdre::new(Robot::scout(), settings).expect("sdre")),
    ]
}

fn step(c: &mut dyn Controller, state: &State, reference: &Reference) -> StepOutput {
    let mut out = StepOutput::default();
    c.step(0.3, state, reference, &mut out).expect("step");
    out
}

fn assert_close(a: &osmc::Joints, b: &osmc::Joints, rel: f64, what: &str) {
    let scale = a.amax().max(b.amax()).max(1e-12);
    assert!(
        (a - b).amax() <= rel * scale,
        "{what}: {a:?} vs {b:?} (max difference {:e})",
        (a - b).amax()
    );
}

/// Measured forces equal to the eq-46 forces give the torques of the optimal
/// split, also for a controller that assumes no payload and the halving.
#[test]
fn measured_eq46_forces_give_the_optimal_split_torques() {
    let (state, reference) = state_and_reference(0.3);
    let optimal = Settings {
        payload_mass: 0.6,
        load_split: LoadSplit::Optimal,
        ..Settings::default()
    };
    let unaware = Settings {
        payload_mass: 0.0,
        load_split: LoadSplit::Equal,
        ..Settings::default()
    };
    for (mut a, mut b) in controllers(&optimal).into_iter().zip(controllers(&unaware)) {
        let out_a = step(a.as_mut(), &state, &reference);
        // The optimal split carries an internal force: the two forces differ.
        assert!((out_a.load_force[0] - out_a.load_force[1]).norm() > 0.1);
        let measured = Reference {
            grip_forces: Some(out_a.load_force),
            ..reference
        };
        let out_b = step(b.as_mut(), &state, &measured);
        assert_close(
            &out_a.torque_unclipped,
            &out_b.torque_unclipped,
            1e-12,
            a.name(),
        );
        for e in 0..2 {
            assert_eq!(out_b.load_force[e], out_a.load_force[e]);
            assert!((out_b.load_share[e] - out_a.load_share[e]).abs() < 1e-9);
        }
        // Without the measurement, the unaware controller commands other torques.
        let out_c = step(b.as_mut(), &state, &reference);
        assert!((out_c.torque_unclipped - out_a.torque_unclipped).amax() > 1e-3);
    }
}

/// The SDRE law is linear in `u_add`: measured forces `f_i` change the torque
/// by `-sum_i J_i^T f_i`, with the Jacobians from the robot model.
#[test]
fn measured_forces_enter_the_sdre_torque_through_the_jacobian_transpose() {
    let (state, reference) = state_and_reference(0.7);
    let forces = [Vector3::new(0.4, -1.5, -3.0), Vector3::new(-0.2, 0.9, -4.1)];
    let robot = Robot::scout();
    let mut expected = osmc::Joints::zeros();
    for (e, f) in forces.iter().enumerate() {
        let j = robot.jacobian(state.q.as_slice(), e).expect("jacobian");
        for k in 0..6 {
            expected[k] -= (0..3).map(|r| j[(r, k)] * f[r]).sum::<f64>();
        }
    }
    let settings = Settings::default();
    let mut sdre = Sdre::new(Robot::scout(), &settings).expect("sdre");
    let zero = Reference {
        grip_forces: Some([Vector3::zeros(); 2]),
        ..reference
    };
    let out0 = step(&mut sdre, &state, &zero);
    // Zero measured force is no payload: the default (no payload) model split.
    let out_model = step(&mut sdre, &state, &reference);
    assert_close(
        &out0.torque_unclipped,
        &out_model.torque_unclipped,
        1e-12,
        "zero force",
    );
    let measured = Reference {
        grip_forces: Some(forces),
        ..reference
    };
    let out = step(&mut sdre, &state, &measured);
    assert_close(
        &(out.torque_unclipped - out0.torque_unclipped),
        &expected,
        1e-9,
        "J^T f",
    );
    // The shares' percent is the projection on the total force (eq 46).
    let total = forces[0] + forces[1];
    let p0 = 100.0 * forces[0].dot(&total) / total.norm_squared();
    assert!((out.load_share[0] - p0).abs() < 1e-9);
    assert!((out.load_share[0] + out.load_share[1] - 100.0).abs() < 1e-9);
}

#[test]
fn non_finite_measured_forces_are_refused() {
    let (state, reference) = state_and_reference(0.1);
    for mut c in controllers(&Settings::default()) {
        let mut forces = [Vector3::zeros(); 2];
        forces[1].y = f64::NAN;
        let bad = Reference {
            grip_forces: Some(forces),
            ..reference
        };
        let mut out = StepOutput::default();
        assert!(matches!(
            c.step(0.0, &state, &bad, &mut out),
            Err(ControlError::NonFinite { name: "reference" })
        ));
    }
}
