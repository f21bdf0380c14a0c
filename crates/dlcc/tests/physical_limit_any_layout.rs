//! The physical limit (eq 52 along a path tracked exactly) on robots other
//! than the Scout: one, two and three Pandas along a joint-space quintic,
//! checked against torques computed here independently of the limit's code:
//! the inverse dynamics (RNEA) plus friction less `sum_i J_i^T f_i`, with
//! each gripper's position Jacobian `J_i` from central differences of the
//! forward kinematics and the split `f_i` from its definition (the optimal
//! one from the KKT system of eqs 43-45 solved by SVD). A single Panda is
//! checked against the closed form of a point mass at the hand: the robot
//! with the payload folded into the hand's link; the best internal forces of
//! three grippers against the vertices of their linear programme.
#![allow(clippy::unwrap_used)]

mod common;

use common::quintic::Quintic;
use dlcc::physical_limit::{perfect_tracking_torques, physical_limit, LimitModel, PhysicalLimit};
use dlcc::rope::Ropes;
use dlcc::{DlccError, ReferenceSource};
use nalgebra::{DMatrix, DVector, Matrix3, Matrix4, Vector3, Vector4, Vector6};
use osmc::DynReference;
use scout_dyn::{equal_shares, ArmSpec, LoadDistribution, Robot, Share};
use test_support::robots;

/// Sampling step of the limit along the path (s).
const STEP: f64 = 2e-3;

/// Agreement of the limit's torques with the independent ones, relative to
/// the joint's stall torque: the central differences of the Jacobian are
/// good to about 1e-10 m/rad.
const TOL: f64 = 1e-7;

/// A path moving every joint by `amplitude` rad (alternating sign) from the
/// Pandas' reference posture in `duration` s.
fn quintic<const N: usize>(robot: Robot, amplitude: f64, duration: f64) -> Quintic<N> {
    let q0: Vec<f64> = (0..N).map(|k| robots::PANDA_Q0[k % 7]).collect();
    let dq: Vec<f64> = (0..N)
        .map(|k| if k % 2 == 0 { amplitude } else { -amplitude })
        .collect();
    Quintic::new(robot, &q0, &dq, duration)
}

/// One Panda (the first of the two).
fn one_panda() -> Robot {
    robots::two_pandas().single_chain(0).unwrap()
}

/// Pandas with their bases at these `(x, y)` (m), prefixed `a_`, `b_`, ...
fn pandas(bases: &[(f64, f64)]) -> Robot {
    let panda = std::fs::read_to_string(robots::data_dir().join("panda.urdf")).unwrap();
    let prefixes: Vec<String> = (0..bases.len())
        .map(|i| format!("{}_", (b'a' + i as u8) as char))
        .collect();
    let arms: Vec<ArmSpec> = bases
        .iter()
        .zip(&prefixes)
        .map(|(&(x, y), prefix)| ArmSpec {
            urdf: &panda,
            prefix,
            xyz: [x, y, 0.0],
            rpy: [0.0; 3],
            end_effector: "panda_hand",
            locked: &[],
        })
        .collect();
    Robot::compose("pandas", &arms).unwrap().robot
}

/// Three Pandas whose bases (and so hands) are not on one line.
fn three_pandas() -> Robot {
    pandas(&[(0.0, 0.5), (0.0, -0.5), (0.5, 0.0)])
}

/// The reference at `t`.
fn reference_at(path: &dyn ReferenceSource, t: f64) -> DynReference {
    let robot = path.robot();
    let mut data = robot.data();
    let mut r = DynReference::zeros(robot.dof());
    path.reference_into(t, &mut data, &mut r).unwrap();
    r
}

/// Every hand's position at `q` (forward kinematics).
fn hands(robot: &Robot, q: &[f64]) -> Vec<Vector3<f64>> {
    let mut data = robot.data();
    robot.update(&mut data, q, &vec![0.0; q.len()]).unwrap();
    (0..robot.chains.len())
        .map(|e| robot.ee_pose(&data, e).unwrap().translation)
        .collect()
}

/// Each hand's 3 x n position Jacobian by central differences.
fn jacobians(robot: &Robot, q: &[f64]) -> Vec<DMatrix<f64>> {
    let n = q.len();
    let h = 1e-6;
    let mut out = vec![DMatrix::zeros(3, n); robot.chains.len()];
    for k in 0..n {
        let mut qp = q.to_vec();
        let mut qm = q.to_vec();
        qp[k] += h;
        qm[k] -= h;
        let (pp, pm) = (hands(robot, &qp), hands(robot, &qm));
        for (e, j) in out.iter_mut().enumerate() {
            let d = (pp[e] - pm[e]) / (2.0 * h);
            for r in 0..3 {
                j[(r, k)] = d[r];
            }
        }
    }
    out
}

/// The actuator torques of exact tracking at `r` with `mass` kg split by
/// `model` (Optimal with identity weights, or Equal), and the internal-force
/// direction `b` of two grippers (zero otherwise): `u = tau + friction -
/// sum_i J_i^T f_i`.
fn torques(
    robot: &Robot,
    r: &DynReference,
    mass: f64,
    model: LimitModel,
) -> (DVector<f64>, DVector<f64>) {
    let n = robot.dof();
    let grippers = robot.chains.len();
    let q = r.q.as_slice();
    let mut tau = robot.rnea(q, r.qd.as_slice(), r.qdd.as_slice()).unwrap();
    for k in 0..n {
        tau[k] += robot.friction[k].torque(r.qd[k]);
    }
    let jac = jacobians(robot, q);
    let p = hands(robot, q);
    let force = (robot.gravity - r.object_acceleration) * mass;
    let forces: Vec<Vector3<f64>> = match model {
        LimitModel::Equal => vec![force / grippers as f64; grippers],
        LimitModel::Optimal | LimitModel::BestInternalForce => {
            // min 1/2 |tau - J^T f|^2 subject to sum_i f_i = F and
            // sum_i (p_i - c) x f_i = 0 (a point mass at c): the KKT system
            // [J J^T, A^T; A, 0] [f; gamma] = [J tau; w], consistent but
            // singular for one or two grippers (the minimum-norm solution).
            let m = 3 * grippers;
            let mut j = DMatrix::zeros(m, n);
            let mut a = DMatrix::zeros(6, m);
            for e in 0..grippers {
                j.view_mut((3 * e, 0), (3, n)).copy_from(&jac[e]);
                a.view_mut((0, 3 * e), (3, 3))
                    .copy_from(&Matrix3::identity());
                a.view_mut((3, 3 * e), (3, 3))
                    .copy_from(&(p[e] - r.object_position).cross_matrix());
            }
            let mut k = DMatrix::zeros(m + 6, m + 6);
            k.view_mut((0, 0), (m, m)).copy_from(&(&j * j.transpose()));
            k.view_mut((0, m), (m, 6)).copy_from(&a.transpose());
            k.view_mut((m, 0), (6, m)).copy_from(&a);
            let mut rhs = DVector::zeros(m + 6);
            rhs.rows_mut(0, m).copy_from(&(&j * &tau));
            rhs.rows_mut(m, 3).copy_from(&force);
            let x = k.svd(true, true).solve(&rhs, 1e-12).unwrap();
            (0..grippers)
                .map(|e| Vector3::new(x[3 * e], x[3 * e + 1], x[3 * e + 2]))
                .collect()
        }
        LimitModel::Ropes(_) => unreachable!("held payloads only"),
    };
    let mut u = tau;
    for e in 0..grippers {
        u -= jac[e].transpose() * forces[e];
    }
    // The internal force of two grippers: f_0 = s e, f_1 = -s e.
    let mut b = DVector::zeros(n);
    if grippers == 2 {
        let e = (p[1] - p[0]).normalize();
        b = -(jac[0].transpose() * e - jac[1].transpose() * e);
    }
    (u, b)
}

/// The envelope of every joint at the reference's speeds.
fn envelope(robot: &Robot, r: &DynReference) -> Vec<(f64, f64)> {
    (0..robot.dof())
        .map(|j| robot.actuators[j].limits(r.qd[j]))
        .collect()
}

/// The sampling instants of the limit.
fn instants(duration: f64) -> impl Iterator<Item = f64> {
    let samples = (duration / STEP).ceil() as usize;
    (0..=samples).map(move |k| (k as f64 * STEP).min(duration))
}

/// Whether the torques `u` are inside the envelope, within `slack` of each
/// joint's stall torque.
fn inside(robot: &Robot, r: &DynReference, u: &DVector<f64>, slack: f64) -> bool {
    envelope(robot, r).iter().enumerate().all(|(j, (lo, hi))| {
        let tol = slack * robot.actuators[j].stall_torque;
        *lo - tol <= u[j] && u[j] <= *hi + tol
    })
}

/// The internal forces `s` keeping `u + s b` inside the envelope (within
/// `slack`): each joint bounds `s` to an interval; `None` when they do not
/// meet.
fn internal_force_interval(
    robot: &Robot,
    r: &DynReference,
    u: &DVector<f64>,
    b: &DVector<f64>,
    slack: f64,
) -> Option<(f64, f64)> {
    let (mut lo_s, mut hi_s) = (f64::NEG_INFINITY, f64::INFINITY);
    for (j, (lo, hi)) in envelope(robot, r).into_iter().enumerate() {
        let tol = slack * robot.actuators[j].stall_torque;
        let (a, c) = (lo - tol - u[j], hi + tol - u[j]);
        if b[j] == 0.0 {
            if a > 0.0 || c < 0.0 {
                return None;
            }
        } else {
            let (p, q) = (a / b[j], c / b[j]);
            lo_s = lo_s.max(p.min(q));
            hi_s = hi_s.min(p.max(q));
        }
    }
    (lo_s <= hi_s).then_some((lo_s, hi_s))
}

/// The index of the reported joint.
fn joint_index(robot: &Robot, limit: &PhysicalLimit) -> usize {
    robot
        .joint_names()
        .iter()
        .position(|n| *n == limit.joint)
        .unwrap()
}

/// The independent check of a held payload's limit: at the reported mass
/// the reported joint is on its envelope at the reported time with the
/// reported torque, every joint is inside it at every instant, and 0.1 %
/// more mass leaves it there.
fn check_held(path: &dyn ReferenceSource, model: LimitModel, limit: &PhysicalLimit) {
    let robot = path.robot();
    let m = limit.payload;
    assert!(m.is_finite() && m > 0.5, "{model:?}: {limit:?}");
    let j = joint_index(robot, limit);
    let stall = robot.actuators[j].stall_torque;
    let r = reference_at(path, limit.t);
    let (u, _) = torques(robot, &r, m, model);
    let (lo, hi) = robot.actuators[j].limits(r.qd[j]);
    let gap = (u[j] - hi).abs().min((u[j] - lo).abs());
    assert!(
        gap <= TOL * stall,
        "{model:?}: {} off its envelope by {gap:.3e} N m",
        limit.joint
    );
    assert!(
        (u[j] - limit.torque).abs() <= TOL * stall,
        "{model:?}: {} vs {limit:?}",
        u[j]
    );
    let (over, _) = torques(robot, &r, 1.001 * m, model);
    assert!(!inside(robot, &r, &over, 0.0), "{model:?}: 0.1 % more fits");
    for t in instants(path.duration()) {
        let r = reference_at(path, t);
        let (u, _) = torques(robot, &r, m, model);
        assert!(inside(robot, &r, &u, TOL), "{model:?}: outside at t = {t}");
    }
}

#[test]
fn two_pandas_limits_agree_with_independent_torques() {
    let path = quintic::<14>(robots::two_pandas(), 0.5, 1.5);
    let robot = path.robot();
    let load = LoadDistribution::identity(robot);
    let mut limits = Vec::new();
    for model in [LimitModel::Optimal, LimitModel::Equal] {
        let limit = physical_limit(robot, 0.0, &load, model, &path, STEP).unwrap();
        println!("two Pandas, {model:?}: {limit:?}");
        check_held(&path, model, &limit);
        limits.push(limit.payload);
    }
    // Through `dyn`, the same.
    let dyn_path: &dyn ReferenceSource = &path;
    let again = physical_limit(robot, 0.0, &load, LimitModel::Optimal, dyn_path, STEP).unwrap();
    assert_eq!(again.payload, limits[0]);

    // The best internal force: at its limit some internal force fits every
    // instant, none fits 0.1 % more at the reported instant, and it carries
    // at least as much as either split.
    let best = physical_limit(
        robot,
        0.0,
        &load,
        LimitModel::BestInternalForce,
        &path,
        STEP,
    )
    .unwrap();
    println!("two Pandas, best internal force: {best:?}");
    assert!(best.payload >= limits[0] - 1e-9 && best.payload >= limits[1] - 1e-9);
    for t in instants(path.duration()) {
        let r = reference_at(&path, t);
        let (u, b) = torques(robot, &r, best.payload, LimitModel::Optimal);
        assert!(
            internal_force_interval(robot, &r, &u, &b, TOL).is_some(),
            "no internal force fits at t = {t}"
        );
    }
    let r = reference_at(&path, best.t);
    let (u, b) = torques(robot, &r, 1.001 * best.payload, LimitModel::Optimal);
    assert!(internal_force_interval(robot, &r, &u, &b, 0.0).is_none());
}

/// The plant's view of the payload scales the split's mass: the limit of a
/// payload the plant sees 20 % heavier is 1 / 1.2 of it.
#[test]
fn the_payload_deviation_scales_the_limit() {
    let path = quintic::<14>(robots::two_pandas(), 0.5, 1.5);
    let robot = path.robot();
    let load = LoadDistribution::identity(robot);
    let base = physical_limit(robot, 0.0, &load, LimitModel::Equal, &path, STEP).unwrap();
    let heavier = physical_limit(robot, 0.2, &load, LimitModel::Equal, &path, STEP).unwrap();
    assert!((heavier.payload * 1.2 - base.payload).abs() <= 1e-9 * base.payload);
    assert_eq!(heavier.t, base.t);
    assert_eq!(heavier.joint, base.joint);
}

/// A point mass `mass` at the hand of a one-arm robot, folded into the hand's
/// link: the link's mass, centre of mass and inertia about it (parallel
/// axes).
fn with_mass_at_hand(robot: &Robot, mass: f64) -> Robot {
    let mut out = robot.clone();
    let chain = &robot.chains[0];
    let body = &mut out.bodies[chain.body()];
    let p = chain.tip.translation;
    let total = body.mass + mass;
    let com = (body.com * body.mass + p * mass) / total;
    let shift =
        |m: f64, d: Vector3<f64>| (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * m;
    body.inertia += shift(body.mass, body.com - com) + shift(mass, p - com);
    body.com = com;
    body.mass = total;
    out
}

/// One Panda carries the whole payload in every model: the limits agree, and
/// the robot with the payload folded into its hand is on its envelope at
/// the limit (and inside it everywhere on the path).
#[test]
fn one_panda_carries_the_whole_payload() {
    // Fast enough for the limit to bind while the arm moves.
    let path = quintic::<7>(one_panda(), 0.5, 0.6);
    let robot = path.robot();
    let load = LoadDistribution::identity(robot);
    let limit = physical_limit(robot, 0.0, &load, LimitModel::Optimal, &path, STEP).unwrap();
    println!("one Panda: {limit:?}");
    assert!(limit.t > 0.0 && limit.t < path.duration(), "{limit:?}");
    for model in [LimitModel::Equal, LimitModel::BestInternalForce] {
        let other = physical_limit(robot, 0.0, &load, model, &path, STEP).unwrap();
        assert!(
            (other.payload - limit.payload).abs() <= 1e-9 * limit.payload,
            "{model:?}: {other:?}"
        );
        assert_eq!(other.joint, limit.joint);
    }
    check_held(&path, LimitModel::Optimal, &limit);
    let folded = |mass: f64, t: f64| {
        let loaded = with_mass_at_hand(robot, mass);
        let r = reference_at(&path, t);
        let mut u = loaded
            .rnea(r.q.as_slice(), r.qd.as_slice(), r.qdd.as_slice())
            .unwrap();
        for k in 0..robot.dof() {
            u[k] += robot.friction[k].torque(r.qd[k]);
        }
        (r, u)
    };
    let j = joint_index(robot, &limit);
    let stall = robot.actuators[j].stall_torque;
    let (r, u) = folded(limit.payload, limit.t);
    let (lo, hi) = robot.actuators[j].limits(r.qd[j]);
    let gap = (u[j] - hi).abs().min((u[j] - lo).abs());
    assert!(gap <= 1e-9 * stall, "off the envelope by {gap:.3e} N m");
    for t in instants(path.duration()) {
        let (r, u) = folded(limit.payload, t);
        assert!(inside(robot, &r, &u, 1e-9), "outside at t = {t}");
    }
}

/// The largest payload at one instant with the best internal forces of
/// three grippers, from the vertices of the programme in `(m, s_01, s_02,
/// s_12)`: every four of its constraint planes meet in a point, the best
/// feasible one is the optimum (the internal forces move the torques in
/// three independent directions, so the polytope is bounded in `s`).
fn best_by_vertices(robot: &Robot, r: &DynReference) -> f64 {
    let (u0, _) = torques(robot, r, 0.0, LimitModel::Optimal);
    let (u1, _) = torques(robot, r, 1.0, LimitModel::Optimal);
    let u1 = u1 - &u0;
    let q = r.q.as_slice();
    let jac = jacobians(robot, q);
    let p = hands(robot, q);
    // f_i = s e, f_j = -s e along each pair's line.
    let b: Vec<DVector<f64>> = [(0, 1), (0, 2), (1, 2)]
        .iter()
        .map(|&(i, j)| {
            let e = (p[j] - p[i]).normalize();
            -(jac[i].transpose() * e - jac[j].transpose() * e)
        })
        .collect();
    let mut rows: Vec<(Vector4<f64>, f64)> = Vec::new();
    for (j, (lo, hi)) in envelope(robot, r).into_iter().enumerate() {
        let a = Vector4::new(u1[j], b[0][j], b[1][j], b[2][j]);
        rows.push((a, hi - u0[j]));
        rows.push((-a, u0[j] - lo));
    }
    rows.push((Vector4::new(-1.0, 0.0, 0.0, 0.0), 0.0));
    let scale = rows.iter().fold(1.0_f64, |a, r| a.max(r.1.abs()));
    let mut best = f64::NEG_INFINITY;
    let k = rows.len();
    for a in 0..k {
        for b in a + 1..k {
            for c in b + 1..k {
                for d in c + 1..k {
                    let idx = [a, b, c, d];
                    let m = Matrix4::from_fn(|i, l| rows[idx[i]].0[l]);
                    let rhs = Vector4::from_fn(|i, _| rows[idx[i]].1);
                    let Some(x) = m.lu().solve(&rhs) else {
                        continue;
                    };
                    if x[0] > best
                        && x.iter().all(|v| v.is_finite())
                        && rows
                            .iter()
                            .all(|(a, d)| a.dot(&x) <= d + 1e-9 * scale * (1.0 + x.norm()))
                    {
                        best = x[0];
                    }
                }
            }
        }
    }
    best
}

#[test]
fn three_pandas_limits_agree_with_independent_torques() {
    let path = quintic::<21>(three_pandas(), 0.4, 1.5);
    let robot = path.robot();
    let load = LoadDistribution::identity(robot);
    let mut limits = Vec::new();
    for model in [LimitModel::Optimal, LimitModel::Equal] {
        let limit = physical_limit(robot, 0.0, &load, model, &path, STEP).unwrap();
        println!("three Pandas, {model:?}: {limit:?}");
        check_held(&path, model, &limit);
        limits.push(limit.payload);
    }
    // The best internal forces: the least over the instants of each
    // instant's optimum, which the vertices give at the reported instant
    // and bound from above at others.
    let best = physical_limit(
        robot,
        0.0,
        &load,
        LimitModel::BestInternalForce,
        &path,
        STEP,
    )
    .unwrap();
    println!("three Pandas, best internal forces: {best:?}");
    assert!(best.payload >= limits[0] - 1e-9 && best.payload >= limits[1] - 1e-9);
    let at = best_by_vertices(robot, &reference_at(&path, best.t));
    assert!(
        (at - best.payload).abs() <= 1e-6 * best.payload,
        "{at} vs {best:?}"
    );
    for t in [0.0, 0.3, 0.6, 0.9, 1.2, 1.5] {
        let m = best_by_vertices(robot, &reference_at(&path, t));
        assert!(m >= best.payload * (1.0 - 1e-6), "t = {t}: {m} < {best:?}");
    }
}

/// Ropes on three grippers and the best internal forces of four are
/// refused, naming the key.
#[test]
fn unsupported_gripper_counts_are_errors_naming_the_attachment() {
    let path = quintic::<21>(three_pandas(), 0.4, 1.5);
    let robot = path.robot();
    let load = LoadDistribution::identity(robot);
    let ropes = Ropes::new(0.2, [Vector3::zeros(); 2]).unwrap();
    let e = physical_limit(robot, 0.0, &load, LimitModel::Ropes(ropes), &path, STEP).unwrap_err();
    assert!(
        matches!(e, DlccError::UnsupportedGrippers { grippers: 3, .. }),
        "{e:?}"
    );
    let text = e.to_string();
    assert!(
        text.contains("payload.attachment") && text.contains("3 grippers"),
        "{text}"
    );
    let four = quintic::<28>(
        pandas(&[(0.0, 0.5), (0.0, -0.5), (0.5, 0.0), (-0.5, 0.0)]),
        0.4,
        1.5,
    );
    let load = LoadDistribution::identity(four.robot());
    let e = physical_limit(
        four.robot(),
        0.0,
        &load,
        LimitModel::BestInternalForce,
        &four,
        STEP,
    )
    .unwrap_err();
    assert!(
        matches!(e, DlccError::UnsupportedGrippers { grippers: 4, .. }),
        "{e:?}"
    );
    assert!(e.to_string().contains("payload.attachment"), "{e}");
}

/// The equal split of `N` grippers: `N` equal forces that add up to the
/// payload's force, and the torques per kg `-sum_i J_i^T f_i` of the
/// limit's model with them.
#[test]
fn the_equal_split_of_n_grippers_sums_to_the_wrench() {
    let wrench = Vector6::new(0.3, -1.2, -9.81, 0.0, 0.0, 0.0);
    for n in 1..=4 {
        let mut shares = vec![
            Share {
                force: Vector3::zeros(),
                percent: 0.0,
            };
            n
        ];
        equal_shares(&wrench, &mut shares);
        let total: Vector3<f64> = shares.iter().map(|s| s.force).sum();
        assert!(
            (total - wrench.fixed_rows::<3>(0)).norm() <= 1e-15 * wrench.norm(),
            "{n}"
        );
        assert!(shares.iter().all(|s| s.force == shares[0].force));
        let percent: f64 = shares.iter().map(|s| s.percent).sum();
        assert!((percent - 100.0).abs() < 1e-12);
    }
    let path = quintic::<21>(three_pandas(), 0.4, 1.5);
    let robot = path.robot();
    let load = LoadDistribution::identity(robot);
    let mut k = 0;
    perfect_tracking_torques(
        robot,
        0.0,
        &load,
        LimitModel::Equal,
        &path,
        0.125,
        &mut |t, x| {
            let r = reference_at(&path, t);
            let (u0, _) = torques(robot, &r, 0.0, LimitModel::Equal);
            let (u1, _) = torques(robot, &r, 1.0, LimitModel::Equal);
            for j in 0..robot.dof() {
                let tol = TOL * robot.actuators[j].stall_torque;
                assert!((x.u0[j] - u0[j]).abs() <= tol, "t {t} joint {j}");
                assert!((x.u1[j] - (u1[j] - u0[j])).abs() <= tol, "t {t} joint {j}");
                assert_eq!(x.b[j], 0.0);
            }
            k += 1;
        },
    )
    .unwrap();
    assert_eq!(k, 13);
}

/// A plant whose joints or grippers differ from the reference's, and a bad
/// step, are errors; ropes on one gripper are refused.
#[test]
fn mismatched_robots_and_bad_steps_are_errors() {
    let path = quintic::<14>(robots::two_pandas(), 0.5, 1.5);
    let one = one_panda();
    let load = LoadDistribution::identity(&one);
    let e = physical_limit(&one, 0.0, &load, LimitModel::Equal, &path, STEP).unwrap_err();
    assert!(matches!(e, DlccError::RobotShape { .. }), "{e:?}");
    let load = LoadDistribution::identity(path.robot());
    for step in [0.0, -1e-3, f64::NAN] {
        let e =
            physical_limit(path.robot(), 0.0, &load, LimitModel::Equal, &path, step).unwrap_err();
        assert!(e.to_string().contains("step"), "{e}");
    }
    let single = quintic::<7>(one_panda(), 0.5, 1.5);
    let load = LoadDistribution::identity(single.robot());
    let ropes = Ropes::new(0.2, [Vector3::zeros(); 2]).unwrap();
    let e = physical_limit(
        single.robot(),
        0.0,
        &load,
        LimitModel::Ropes(ropes),
        &single,
        STEP,
    )
    .unwrap_err();
    assert!(
        matches!(e, DlccError::UnsupportedGrippers { grippers: 1, .. }),
        "{e:?}"
    );
}

/// The Scout's limits of docs/reproduction.md ("Physical limits"), to the
/// gram: the optimal split 0.900 kg, the halving 0.703 kg, the best internal
/// force 0.964 kg, the ropes 0.711 kg.
#[test]
fn the_scouts_limits_are_those_of_the_reproduction() {
    let held = dlcc::scenario::Scenario::new(&dlcc::Config::default()).unwrap();
    let mut c = dlcc::Config::default();
    c.payload.attachment = dlcc::config::Attachment::Ropes;
    let roped = dlcc::scenario::Scenario::new(&c).unwrap();
    let ropes = LimitModel::Ropes(roped.ropes().unwrap().unwrap());
    for (s, model, grams) in [
        (&held, LimitModel::Optimal, 900.0),
        (&held, LimitModel::Equal, 703.0),
        (&held, LimitModel::BestInternalForce, 964.0),
        (&roped, ropes, 711.0),
    ] {
        let limit = s.physical_limit_of(model).unwrap();
        println!("Scout, {model:?}: {limit:?}");
        assert_eq!((limit.payload * 1e3).round(), grams, "{model:?}: {limit:?}");
    }
}
