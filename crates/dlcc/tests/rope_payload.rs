//! The payload on ropes in the closed loop: the plant at rest carries the
//! weight through the ropes, the model is continuous at zero payload, the
//! physical limit agrees with a brute-force check, and bad rope settings are
//! refused naming their key.

use dlcc::config::Attachment;
use dlcc::physical_limit::{perfect_tracking_torques, InstantTorques, LimitModel};
use dlcc::scenario::{ControllerKind, Scenario};
use dlcc::simulate::Timing;
use dlcc::Config;
use nalgebra::Vector3;
use osmc::{Joints, State, ARMS, DOF};
use scout_dyn::LoadDistribution;

fn ropes() -> Scenario {
    let mut c = Config::default();
    c.payload.attachment = Attachment::Ropes;
    Scenario::new(&c).expect("scenario")
}

/// At the path's start, at rest on the two vertical ropes, the forces on the
/// grippers add up to the payload's weight `m g` (straight down) and the
/// payload does not accelerate.
#[test]
fn at_rest_on_vertical_ropes_the_grippers_carry_the_weight() {
    let s = ropes();
    let mut plant = s.plant(0.6).expect("plant");
    let m = plant.payload().mass;
    let g = plant.robot().gravity;
    let r = s
        .scout_reference("the Scout's reference")
        .expect("the Scout")
        .at(0.0)
        .expect("reference");
    let x = State {
        q: r.q,
        qd: Joints::zeros(),
    };
    let rest = plant.payload_at_rest(r.q.as_slice()).expect("rest");
    let f = plant
        .grip_forces(&x, &rest)
        .expect("forces")
        .expect("ropes");
    let weight = m * g.norm();
    assert!(((f[0] + f[1]) - g * m).norm() <= 1e-9 * weight, "{f:?}");
    // Each rope vertical: a force straight down on each gripper.
    for fi in f {
        assert!(fi.x.abs() + fi.y.abs() <= 1e-9 * weight, "{fi}");
    }
    let mut qdd = Joints::zeros();
    let mut a = Vector3::zeros();
    plant
        .rates(&x, &rest, &Joints::zeros(), &r, &mut qdd, &mut a)
        .expect("rates");
    assert!(a.norm() <= 1e-9 * g.norm(), "{a}");
    // The arms feel the rope forces: the shares are the measured forces.
    for e in 0..ARMS {
        assert_eq!(plant.shares()[e].force, f[e]);
    }
}

/// The closed loop's largest error and peak torques at 0 kg and at 1e-9 kg
/// agree to 1e-6 relative, with the payload on ropes (both controllers).
#[test]
fn closed_loop_with_ropes_is_continuous_at_zero_payload() {
    let s = ropes();
    let timing = Timing::Continuous {
        gain_period: dlcc::scenario::GAIN_PERIOD,
        jacobian_period: dlcc::scenario::JACOBIAN_PERIOD,
    };
    for kind in [ControllerKind::Osmc, ControllerKind::Sdre] {
        let a = s.simulate(kind, timing, 0.0, false, None).expect("0 kg");
        let b = s
            .simulate(kind, timing, 1e-9, false, None)
            .expect("1e-9 kg");
        for e in 0..ARMS {
            let d = (a.max_error[e] - b.max_error[e]).abs() / a.max_error[e];
            assert!(d < 1e-6, "{kind} arm {e}: {d:e}");
        }
        let d = (&b.peak_torque - &a.peak_torque).norm() / a.peak_torque.norm();
        assert!(d < 1e-6, "{kind}: peak torques {d:e}");
    }
}

/// The rope limit: feasible just below it and at lower payloads, infeasible
/// just above (every joint inside its envelope at every instant), and the
/// configuration's own limit. Carrying a swinging payload costs capacity
/// against the static halving's worst instant only where the swing adds to
/// it, so it is compared with nothing else.
#[test]
fn rope_limit_agrees_with_brute_force() {
    let s = ropes();
    let model = LimitModel::Ropes(s.ropes().expect("ropes").expect("ropes"));
    let limit = s.physical_limit().expect("limit");
    assert_eq!(
        limit.payload,
        s.physical_limit_of(model).expect("limit").payload
    );
    let plant = s.plant(0.0).expect("plant");
    let load = LoadDistribution::identity(plant.robot());
    let mut xs: Vec<InstantTorques> = Vec::new();
    perfect_tracking_torques(
        plant.robot(),
        s.deviations.payload,
        &load,
        model,
        s.scout_reference("the Scout's reference")
            .expect("the Scout"),
        1e-3,
        &mut |_, x| xs.push(x.clone()),
    )
    .expect("torques");
    let inside = |m: f64| {
        xs.iter().all(|x| {
            (0..DOF).all(|j| {
                let u = x.u0[j] + m * x.u1[j];
                x.lo[j] <= u && u <= x.hi[j]
            })
        })
    };
    let m = limit.payload;
    assert!(m.is_finite() && m > 0.1, "{m}");
    for f in [0.0, 0.5, 0.9, 0.999] {
        assert!(inside(f * m), "{} kg", f * m);
    }
    assert!(!inside(1.001 * m), "{m}");
}

#[test]
fn bad_rope_settings_are_refused_naming_the_key() {
    for (toml, key) in [
        ("attachment = \"ropes\"\nrope_length = 0.0", "payload.rope_length"),
        ("attachment = \"ropes\"\nrope_length = -0.2", "payload.rope_length"),
        ("attachment = \"ropes\"\nrope_length = nan", "payload.rope_length"),
        // Tied at the centre, 0.3 m apart at the grippers: 0.15 m cannot reach.
        (
            "attachment = \"ropes\"\nrope_length = 0.15\nrope_attachments = [[0, 0.15, 0], [0, -0.15, 0]]",
            "payload.rope_length",
        ),
        (
            "attachment = \"ropes\"\nrope_attachments = [[0, 0.15, 0]]",
            "rope_attachments",
        ),
    ] {
        let text = format!("[payload]\n{toml}\n");
        let e = Config::from_toml_str(&text)
            .and_then(|c| Scenario::new(&c).map(|_| ()))
            .expect_err(&text)
            .to_string();
        assert!(e.contains(key), "{text}: {e}");
    }
    // A V of ropes long enough to reach is fine.
    let c = Config::from_toml_str(
        "[payload]\nattachment = \"ropes\"\nrope_length = 0.2\nrope_attachments = [[0, 0.15, 0], [0, -0.15, 0]]\n",
    )
    .expect("config");
    assert!(Scenario::new(&c).is_ok());
}
