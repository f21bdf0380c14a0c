//! How the payload hangs: the attachments' plants and physical limits, the
//! continuity of the model at zero payload, and the moment balance of the
//! optimal split on a path that is not mirrored.

use dlcc::config::{Attachment, Distribution, LimitReport};
use dlcc::physical_limit::{perfect_tracking_torques, InstantTorques, LimitModel};
use dlcc::scenario::{ControllerKind, Scenario};
use dlcc::simulate::Timing;
use dlcc::Config;
use nalgebra::{Vector3, Vector6};
use osmc::{Joints, State, StepOutput, ARMS, DOF};
use scout_dyn::{Balance, LoadDistribution, Payload, Share};

fn scenario(attachment: Attachment, distribution: Distribution) -> Scenario {
    let mut c = Config::default();
    c.payload.attachment = attachment;
    c.payload.distribution = distribution;
    Scenario::new(&c).expect("scenario")
}

const MODELS: [(Attachment, Distribution); 4] = [
    (Attachment::Rigid, Distribution::Optimal),
    (Attachment::Rigid, Distribution::Halved),
    (Attachment::Halved, Distribution::Optimal),
    (Attachment::Halved, Distribution::Halved),
];

fn rel(a: &[f64], b: &[f64]) -> f64 {
    let d: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum();
    let n: f64 = b.iter().map(|y| y * y).sum();
    d.sqrt() / n.sqrt().max(1e-300)
}

/// A state off the reference (the controllers then have an error to act on).
fn state_near(s: &Scenario, t: f64) -> (State, osmc::Reference) {
    let r = s
        .scout_reference("the Scout's reference")
        .expect("the Scout")
        .at(t)
        .expect("reference");
    let mut q = r.q;
    let mut qd = r.qd;
    for k in 0..DOF {
        q[k] += 1e-3 * (k as f64 + 1.0);
        qd[k] -= 2e-3 * (k as f64 - 2.5);
    }
    (State { q, qd }, r)
}

/// The plant's accelerations and both controllers' commands at 0 kg and at
/// 1e-9 kg agree to 1e-6 relative, for every attachment and distribution.
#[test]
fn plant_and_controllers_are_continuous_at_zero_payload() {
    for (attachment, distribution) in MODELS {
        let s = scenario(attachment, distribution);
        for t in [0.3, 1.7, 3.0, 5.75] {
            let (x, r) = state_near(&s, t);
            let tau = Joints::from_fn(|k, _| 0.05 * (k as f64 - 2.0));
            let mut a0 = Joints::zeros();
            let mut a1 = Joints::zeros();
            s.plant(0.0)
                .expect("plant")
                .acceleration(&x, &tau, &r, &mut a0)
                .expect("acceleration");
            s.plant(1e-9)
                .expect("plant")
                .acceleration(&x, &tau, &r, &mut a1)
                .expect("acceleration");
            assert!(
                rel(a1.as_slice(), a0.as_slice()) < 1e-6,
                "{attachment} {distribution} t {t}: {a0} vs {a1}"
            );
            for kind in [ControllerKind::Osmc, ControllerKind::Sdre] {
                let mut o0 = StepOutput::default();
                let mut o1 = StepOutput::default();
                s.controller(kind, 0.0)
                    .expect("controller")
                    .step(t, &x, &r, &mut o0)
                    .expect("step");
                s.controller(kind, 1e-9)
                    .expect("controller")
                    .step(t, &x, &r, &mut o1)
                    .expect("step");
                let d = rel(
                    o1.torque_unclipped.as_slice(),
                    o0.torque_unclipped.as_slice(),
                );
                assert!(d < 1e-6, "{attachment} {distribution} {kind} t {t}: {d:e}");
            }
        }
    }
}

/// The closed loop's largest error and peak torques at 0 kg and at 1e-9 kg
/// agree to 1e-6 relative, for every attachment with the controllers'
/// distribution matching it (OSMC, continuous loop).
#[test]
fn closed_loop_is_continuous_at_zero_payload() {
    let timing = Timing::Continuous {
        gain_period: dlcc::scenario::GAIN_PERIOD,
        jacobian_period: dlcc::scenario::JACOBIAN_PERIOD,
    };
    for (attachment, distribution) in [
        (Attachment::Rigid, Distribution::Optimal),
        (Attachment::Halved, Distribution::Halved),
    ] {
        let s = scenario(attachment, distribution);
        let a = s
            .simulate(ControllerKind::Osmc, timing, 0.0, false, None)
            .expect("simulation");
        let b = s
            .simulate(ControllerKind::Osmc, timing, 1e-9, false, None)
            .expect("simulation");
        for e in 0..ARMS {
            let d = (a.max_error[e] - b.max_error[e]).abs() / a.max_error[e];
            assert!(d < 1e-6, "{attachment} arm {e}: {d:e}");
        }
        let d = rel(b.peak_torque.as_slice(), a.peak_torque.as_slice());
        assert!(d < 1e-6, "{attachment}: peak torques {d:e}");
    }
}

/// `halved`: each gripper gets exactly half the payload's wrench (eq 40 for
/// the desired motion, from Newton's law here), so there is no internal force,
/// whatever the controllers' distribution.
#[test]
fn halved_attachment_gives_each_gripper_half() {
    let mass = 0.7;
    for distribution in [Distribution::Optimal, Distribution::Halved] {
        let s = scenario(Attachment::Halved, distribution);
        let mut plant = s.plant(mass).expect("plant");
        for t in [0.0, 0.9, 2.2, 4.9] {
            let (x, r) = state_near(&s, t);
            let mut qdd = Joints::zeros();
            plant
                .acceleration(&x, &Joints::zeros(), &r, &mut qdd)
                .expect("acceleration");
            let g = Vector3::new(0.0, 0.0, -9.81);
            let weight_and_inertia = (g - r.object_acceleration) * mass;
            let sh = plant.shares();
            for share in sh {
                assert_eq!(share.force, weight_and_inertia / 2.0, "t {t}");
            }
            assert_eq!(sh[0].force - sh[1].force, Vector3::zeros());
        }
    }
}

fn torques(s: &Scenario, model: LimitModel) -> Vec<InstantTorques> {
    let plant = s.plant(0.0).expect("plant");
    let load = LoadDistribution::identity(plant.robot());
    let mut out = Vec::new();
    perfect_tracking_torques(
        plant.robot(),
        0.0,
        &load,
        model,
        s.scout_reference("the Scout's reference")
            .expect("the Scout"),
        1e-3,
        &mut |_, x| out.push(x.clone()),
    )
    .expect("torques");
    out
}

/// Brute force: is there an internal force `s` at every instant with the
/// torques of payload `m` inside the envelope? Each joint bounds `s` to an
/// interval; the intervals must meet.
fn feasible(xs: &[InstantTorques], m: f64) -> bool {
    xs.iter().all(|x| {
        let (mut lo_s, mut hi_s) = (f64::NEG_INFINITY, f64::INFINITY);
        for j in 0..DOF {
            let base = x.u0[j] + m * x.u1[j];
            let (a, b) = (x.lo[j] - base, x.hi[j] - base);
            if x.b[j] == 0.0 {
                if a > 0.0 || b < 0.0 {
                    return false;
                }
            } else {
                let (p, q) = (a / x.b[j], b / x.b[j]);
                lo_s = lo_s.max(p.min(q));
                hi_s = hi_s.min(p.max(q));
            }
        }
        lo_s <= hi_s
    })
}

/// Each limit agrees with the brute-force check (feasible just below it,
/// infeasible just above), and the best internal force carries at least as
/// much as the optimal split of eq (46) and the halving.
#[test]
fn physical_limits_agree_with_brute_force_and_are_ordered() {
    let s = scenario(Attachment::Rigid, Distribution::Optimal);
    let mut limits = Vec::new();
    for model in [
        LimitModel::Optimal,
        LimitModel::Equal,
        LimitModel::BestInternalForce,
    ] {
        let limit = s.physical_limit_of(model).expect("limit").payload;
        let xs = torques(&s, model);
        println!("{model:?}: {limit:.4} kg");
        assert!(limit.is_finite() && limit > 0.1, "{model:?}: {limit}");
        assert!(feasible(&xs, 0.999 * limit), "{model:?} below {limit}");
        assert!(!feasible(&xs, 1.001 * limit), "{model:?} above {limit}");
        for m in [0.0, 0.5 * limit, 0.9 * limit] {
            assert!(feasible(&xs, m), "{model:?} at {m}");
        }
        limits.push(limit);
    }
    let (optimal, equal, best) = (limits[0], limits[1], limits[2]);
    assert!(best >= optimal - 1e-9, "{best} < {optimal}");
    assert!(best >= equal - 1e-9, "{best} < {equal}");
    // The default configuration's limit is the optimal split's.
    assert_eq!(s.physical_limit().expect("limit").payload, optimal);
    let h = scenario(Attachment::Halved, Distribution::Optimal);
    assert_eq!(h.physical_limit().expect("limit").payload, equal);
    // The brute force can fail: without the internal force the halving's
    // torques leave the envelope at the best limit.
    assert!(!feasible(&torques(&s, LimitModel::Equal), best * 1.001));
    let mut c = Config::default();
    c.dlcc.limits = LimitReport::All;
    assert!(c.validate().is_ok());
}

/// The net moment about the payload's centre of the forces the grippers
/// exert (`sum_i (p_i - p_obj) x f_e,i`), and the shares, along a path.
fn moments(config: &Config, balance: Balance) -> Vec<(f64, [Share; ARMS])> {
    let s = Scenario::new(config).expect("scenario");
    let robot = &s.robot;
    let mut load = LoadDistribution::identity(robot);
    let payload = Payload::point(0.5).expect("payload");
    let mut data = robot.data();
    let mut shares = [Share {
        force: Vector3::zeros(),
        percent: 0.0,
    }; ARMS];
    let mut u = [0.0; DOF];
    let mut out = Vec::new();
    for k in 0..=24 {
        let t = k as f64 * 0.25;
        let r = s
            .scout_reference("the Scout's reference")
            .expect("the Scout")
            .at(t)
            .expect("reference");
        robot
            .update(&mut data, r.q.as_slice(), r.qd.as_slice())
            .expect("update");
        let w: Vector6<f64> = payload.wrench_on_arms(
            &robot.gravity,
            &r.object_acceleration,
            &Vector3::zeros(),
            &Vector3::zeros(),
        );
        load.distribute(
            robot,
            &mut data,
            r.qdd.as_slice(),
            &w,
            &r.object_position,
            balance,
            &mut shares,
            &mut u,
        )
        .expect("distribute");
        let mut n = Vector3::zeros();
        let mut f = Vector3::zeros();
        for (e, sh) in shares.iter().enumerate() {
            let p = robot.ee_pose(&data, e).expect("pose").translation;
            n += (p - r.object_position).cross(&sh.force);
            f += sh.force;
        }
        assert!((f - w.fixed_rows::<3>(0)).norm() < 1e-9, "force balance");
        out.push((n.norm(), shares));
    }
    out
}

/// On a tilted Z (strokes along (1, 0.3, 0)) balancing the force only leaves
/// a net moment on the point-mass payload; balancing the moment too leaves
/// none. On the mirrored default path both give the same split.
#[test]
fn force_and_moment_balance_on_a_tilted_path() {
    let mut tilted = Config::default();
    tilted.path.z.across = [1.0, 0.3, 0.0];
    let force_only = moments(&tilted, Balance::Force);
    let worst = force_only.iter().map(|(n, _)| *n).fold(0.0, f64::max);
    assert!(worst > 0.05, "force-only split: largest moment {worst} N m");
    for (n, _) in moments(&tilted, Balance::ForceAndMoment) {
        assert!(n < 1e-9, "{n} N m");
    }
    let mirrored = Config::default();
    let a = moments(&mirrored, Balance::Force);
    let b = moments(&mirrored, Balance::ForceAndMoment);
    for ((na, sa), (nb, sb)) in a.iter().zip(&b) {
        assert!(*na < 1e-9 && *nb < 1e-9);
        for e in 0..ARMS {
            assert!((sa[e].force - sb[e].force).norm() < 1e-9);
        }
    }
}
