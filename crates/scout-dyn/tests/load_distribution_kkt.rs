//! The load distribution of eqs (39)-(46) for N = 1, 2, 3 grippers, with
//! independent arms and arms sharing a torso joint, against a dense KKT solve
//! of the constrained least-squares problem assembled here (nalgebra LU),
//! optimal by perturbation within the balance constraints, allocation-free.

use nalgebra::{DMatrix, DVector, Vector3, Vector6};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use scout_dyn::{
    grip_centre, Balance, Data, JointLock, LoadDistribution, ModelError, Payload, Robot, Share,
    UrdfOptions,
};

mod common;
use common::random_state;

#[global_allocator]
static ALLOC: test_support::CountingAlloc = test_support::CountingAlloc;

fn data_file(name: &str) -> String {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/example-robot-data")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

/// The robot body of a URDF file with every link and joint name prefixed.
fn prefixed_body(file: &str, prefix: &str) -> String {
    let text = std::fs::read_to_string(data_file(file)).expect("URDF");
    let start = text.find("<robot").expect("<robot");
    let open_end = start + text[start..].find('>').expect(">") + 1;
    let close = text.rfind("</robot>").expect("</robot>");
    text[open_end..close]
        .replace("<link name=\"", &format!("<link name=\"{prefix}"))
        .replace("<joint name=\"", &format!("<joint name=\"{prefix}"))
        .replace(" link=\"", &format!(" link=\"{prefix}"))
        .replace("<mimic joint=\"", &format!("<mimic joint=\"{prefix}"))
}

/// Three independent arms on one base: two Pandas facing each other and a
/// UR5 between them (combined from the `example-robot-data` copies).
fn three_arms() -> Robot {
    let mount = |name: &str, child: &str, xyz: &str, yaw: f64| {
        format!(
            "<joint name=\"{name}\" type=\"fixed\"><parent link=\"world\"/>\
             <child link=\"{child}\"/><origin xyz=\"{xyz}\" rpy=\"0 0 {yaw}\"/></joint>"
        )
    };
    let urdf = format!(
        "<?xml version=\"1.0\"?><robot name=\"three_arms\"><link name=\"world\"/>{}{}{}{}{}{}</robot>",
        mount("mount_a", "a_panda_link0", "0 0.6 0", -std::f64::consts::FRAC_PI_2),
        mount("mount_b", "b_panda_link0", "0 -0.6 0", std::f64::consts::FRAC_PI_2),
        mount("mount_c", "c_world", "0.7 0 0", std::f64::consts::PI),
        prefixed_body("panda.urdf", "a_"),
        prefixed_body("panda.urdf", "b_"),
        prefixed_body("ur5.urdf", "c_"),
    );
    Robot::from_urdf_str(&urdf, &["a_panda_hand", "b_panda_hand", "c_ee_link"]).expect("three arms")
}

fn panda() -> Robot {
    Robot::from_urdf_file(
        std::path::Path::new(&data_file("panda.urdf")),
        &["panda_hand"],
    )
    .expect("Panda")
}

fn baxter() -> Robot {
    Robot::from_urdf_file(
        std::path::Path::new(&data_file("baxter.urdf")),
        &["left_gripper", "right_gripper"],
    )
    .expect("Baxter")
}

fn tiago() -> Robot {
    Robot::from_urdf_file(
        std::path::Path::new(&data_file("tiago_dual.urdf")),
        &["arm_left_tool_link", "arm_right_tool_link"],
    )
    .expect("TIAGo dual")
}

/// Two arms on a revolute waist (`tests/data/torso_tree.urdf`, its floating
/// root and head held). TIAGo's shared torso joint is prismatic: it moves
/// both grippers alike, so its torque carries the total force whatever the
/// split; the waist moves them differently, and its weight matters.
fn waist_tree() -> Robot {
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
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/torso_tree.urdf");
    Robot::from_urdf_file_with(
        &path,
        &UrdfOptions {
            end_effectors: &["l_tool", "r_tool"],
            locked: &locks,
        },
    )
    .expect("torso tree")
}

fn robots() -> Vec<(&'static str, Robot)> {
    vec![
        ("panda", panda()),
        ("scout", Robot::scout()),
        ("baxter", baxter()),
        ("tiago_dual", tiago()),
        ("waist_tree", waist_tree()),
        ("three_arms", three_arms()),
    ]
}

fn zero_shares(n: usize) -> Vec<Share> {
    vec![
        Share {
            force: Vector3::zeros(),
            percent: 0.0,
        };
        n
    ]
}

/// A random symmetric positive definite weight per chain.
fn random_weights(robot: &Robot, rng: &mut ChaCha8Rng) -> Vec<DMatrix<f64>> {
    robot
        .chains
        .iter()
        .map(|c| {
            let d = c.dof();
            let a = DMatrix::from_fn(d, d, |_, _| rng.random_range(-0.5..0.5));
            &a * a.transpose() + DMatrix::identity(d, d)
        })
        .collect()
}

/// One random step: posture, velocities, accelerations, payload wrench and
/// object point.
struct Step {
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    wrench: Vector6<f64>,
    object: Vector3<f64>,
}

/// A random posture within the joint limits where every arm is well
/// conditioned (`J_i J_i^T` with an eigenvalue ratio above 1e-3): near a
/// singular posture both solves lose digits to the conditioning, not to the
/// formulation.
fn random_posture(robot: &Robot, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
    loop {
        let (q, qd) = random_state(robot, rng);
        let conditioned = (0..robot.chains.len()).all(|e| {
            let j = robot.position_jacobian(&q, e).expect("J");
            let ev = (&j * j.transpose()).symmetric_eigenvalues();
            ev.min() > 1e-3 * ev.max()
        });
        if conditioned {
            return (q, qd);
        }
    }
}

fn random_step(robot: &Robot, rng: &mut ChaCha8Rng, balance: Balance) -> Step {
    let (q, qd) = random_posture(robot, rng);
    let qd: Vec<f64> = qd.iter().map(|v| 0.3 * v).collect();
    let qdd = (0..robot.dof())
        .map(|_| rng.random_range(-2.0..2.0))
        .collect();
    let mut data = robot.data();
    robot.update(&mut data, &q, &qd).expect("update");
    let grippers: Vec<Vector3<f64>> = (0..robot.chains.len())
        .map(|e| robot.ee_pose(&data, e).expect("pose").translation)
        .collect();
    let mut v = || {
        Vector3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        )
    };
    let (acc, omega, omega_dot, off) = (v(), v(), v(), v());
    let mean = grippers.iter().sum::<Vector3<f64>>() / grippers.len() as f64;
    let near = mean + off * 0.1;
    // Three grippers can make any moment: a payload with inertia, spinning.
    // Fewer only balance a point load's weight about the grip centre.
    let (payload, omega, omega_dot) = if grippers.len() >= 3 {
        let inertia = nalgebra::Matrix3::new(0.02, 0.0, 0.0, 0.0, 0.03, 0.0, 0.0, 0.0, 0.04);
        (
            Payload::new(1.2, inertia).expect("payload"),
            omega,
            omega_dot,
        )
    } else {
        (
            Payload::point(1.2).expect("payload"),
            Vector3::zeros(),
            Vector3::zeros(),
        )
    };
    let wrench = payload.wrench_on_arms(&robot.gravity, &acc, &omega, &omega_dot);
    let object = match balance {
        Balance::Force => near,
        Balance::ForceAndMoment => grip_centre(&grippers, &near),
    };
    Step {
        q,
        qd,
        qdd,
        wrench,
        object,
    }
}

/// The independent reference: the problem assembled densely from the
/// Jacobians of `Robot::position_jacobian` and solved through its KKT system.
struct Reference {
    /// `J = [J_1; ...; J_N]` (3N x n).
    j: DMatrix<f64>,
    /// The robot's weight, the chains' weights summed.
    w: DMatrix<f64>,
    /// `tau = M qdd + C qd + G + b`.
    tau: DVector<f64>,
    /// Independent rows of the balance `C f = d`.
    c: DMatrix<f64>,
    d: DVector<f64>,
    /// The optimal forces (3N) and torques.
    f: DVector<f64>,
    u: DVector<f64>,
}

impl Reference {
    fn cost(&self, f: &DVector<f64>) -> f64 {
        let u = &self.tau - self.j.transpose() * f;
        0.5 * (u.transpose() * &self.w * &u)[(0, 0)]
    }
}

fn reference(robot: &Robot, weights: &[DMatrix<f64>], step: &Step, balance: Balance) -> Reference {
    let n = robot.dof();
    let e = robot.chains.len();
    let mut data = robot.data();
    robot.update(&mut data, &step.q, &step.qd).expect("update");
    let mut j = DMatrix::zeros(3 * e, n);
    for k in 0..e {
        let jk = robot.position_jacobian(&step.q, k).expect("J");
        j.view_mut((3 * k, 0), (3, n)).copy_from(&jk);
    }
    let mut w = DMatrix::zeros(n, n);
    for (q, chain) in weights.iter().zip(&robot.chains) {
        for (a, &ka) in chain.joints.iter().enumerate() {
            for (b, &kb) in chain.joints.iter().enumerate() {
                w[(ka, kb)] += q[(a, b)];
            }
        }
    }
    let tau = robot.rnea(&step.q, &step.qd, &step.qdd).expect("rnea")
        + robot.friction_torque(&step.qd).expect("b");
    // The balance A f = w_e: forces, then moments about the object point.
    let rows = match balance {
        Balance::Force => 3,
        Balance::ForceAndMoment => 6,
    };
    let mut a = DMatrix::zeros(rows, 3 * e);
    for k in 0..e {
        let r = robot.ee_pose(&data, k).expect("pose").translation - step.object;
        a.view_mut((0, 3 * k), (3, 3))
            .copy_from(&DMatrix::identity(3, 3));
        if rows == 6 {
            let rx = r.cross_matrix();
            for i in 0..3 {
                for l in 0..3 {
                    a[(3 + i, 3 * k + l)] = rx[(i, l)];
                }
            }
        }
    }
    let wrench = DVector::from_iterator(rows, step.wrench.iter().copied().take(rows));
    // Keep the independent rows (two grippers cannot make the moment about
    // their line, one gripper none): an orthonormal basis of A's range, the
    // eigenvectors of A A^T with non-zero eigenvalues.
    let eig = (&a * a.transpose()).symmetric_eigen();
    let top = eig.eigenvalues.max();
    let keep: Vec<usize> = (0..rows)
        .filter(|&i| eig.eigenvalues[i] > 1e-12 * top)
        .collect();
    let basis = DMatrix::from_fn(rows, keep.len(), |r, c| eig.eigenvectors[(r, keep[c])]);
    let c = basis.transpose() * &a;
    let d = basis.transpose() * &wrench;
    // The wrench must lie in the range of A (the chosen object point).
    let residual = &wrench - &basis * &d;
    assert!(
        residual.norm() < 1e-9 * (1.0 + wrench.norm()),
        "{}: infeasible test wrench {residual}",
        robot.name
    );
    // KKT: [[J W J^T, C^T], [C, 0]] [f; lambda] = [J W tau; d].
    let k = c.nrows();
    let m = 3 * e;
    let mut kkt = DMatrix::zeros(m + k, m + k);
    kkt.view_mut((0, 0), (m, m))
        .copy_from(&(&j * &w * j.transpose()));
    kkt.view_mut((0, m), (m, k)).copy_from(&c.transpose());
    kkt.view_mut((m, 0), (k, m)).copy_from(&c);
    let mut rhs = DVector::zeros(m + k);
    rhs.rows_mut(0, m).copy_from(&(&j * &w * &tau));
    rhs.rows_mut(m, k).copy_from(&d);
    let sol = kkt.lu().solve(&rhs).expect("KKT system solvable");
    let f = sol.rows(0, m).into_owned();
    let u = &tau - j.transpose() * &f;
    Reference {
        j,
        w,
        tau,
        c,
        d,
        f,
        u,
    }
}

fn run(
    dist: &mut LoadDistribution,
    robot: &Robot,
    data: &mut Data,
    step: &Step,
    balance: Balance,
) -> Result<(Vec<Share>, Vec<f64>), ModelError> {
    robot.update(data, &step.q, &step.qd)?;
    let mut shares = zero_shares(robot.chains.len());
    let mut u = vec![0.0; robot.dof()];
    dist.distribute(
        robot,
        data,
        &step.qdd,
        &step.wrench,
        &step.object,
        balance,
        &mut shares,
        &mut u,
    )?;
    Ok((shares, u))
}

#[test]
fn n_grippers_match_a_kkt_solve_and_are_optimal() {
    let mut rng = ChaCha8Rng::seed_from_u64(41);
    for (name, robot) in robots() {
        for balance in [Balance::Force, Balance::ForceAndMoment] {
            for trial in 0..8 {
                let weights = random_weights(&robot, &mut rng);
                let mut dist = LoadDistribution::new(&robot, weights.clone()).expect("weights");
                assert_eq!(
                    dist.is_coupled(),
                    matches!(name, "tiago_dual" | "waist_tree"),
                    "{name}: path"
                );
                let mut data = robot.data();
                let step = random_step(&robot, &mut rng, balance);
                let (shares, u) = run(&mut dist, &robot, &mut data, &step, balance)
                    .unwrap_or_else(|e| panic!("{name} {balance:?} #{trial}: {e}"));
                let r = reference(&robot, &weights, &step, balance);
                let scale_f = 1.0 + r.f.norm();
                for (k, s) in shares.iter().enumerate() {
                    let fr = Vector3::new(r.f[3 * k], r.f[3 * k + 1], r.f[3 * k + 2]);
                    assert!(
                        (s.force - fr).norm() < 1e-10 * scale_f,
                        "{name} {balance:?} #{trial} gripper {k}: {} vs {fr}",
                        s.force
                    );
                }
                let scale_u = 1.0 + r.u.norm();
                for k in 0..robot.dof() {
                    assert!(
                        (u[k] - r.u[k]).abs() < 1e-10 * scale_u,
                        "{name} {balance:?} #{trial} u[{k}]: {} vs {}",
                        u[k],
                        r.u[k]
                    );
                }
                let percent: f64 = shares.iter().map(|s| s.percent).sum();
                assert!(
                    (percent - 100.0).abs() < 1e-9,
                    "{name}: shares sum {percent}"
                );

                // Optimality: feasible perturbations (C dp = 0) never lower
                // the cost.
                let f: DVector<f64> = DVector::from_iterator(
                    3 * shares.len(),
                    shares.iter().flat_map(|s| s.force.iter().copied()),
                );
                assert!(
                    (&r.c * &f - &r.d).norm() < 1e-9 * scale_f,
                    "{name}: balance"
                );
                let m = f.len();
                let projector = DMatrix::identity(m, m)
                    - r.c.transpose()
                        * (&r.c * r.c.transpose())
                            .try_inverse()
                            .expect("independent rows")
                        * &r.c;
                let c0 = r.cost(&f);
                for _ in 0..20 {
                    let z = DVector::from_fn(m, |_, _| rng.random_range(-1.0..1.0));
                    let dp = &projector * z * (1e-2 * scale_f);
                    if dp.norm() < 1e-12 * scale_f {
                        continue; // one gripper: no freedom at all
                    }
                    assert!(
                        (&r.c * &dp).norm() < 1e-9 * dp.norm(),
                        "feasible perturbation"
                    );
                    let c1 = r.cost(&(&f + &dp));
                    assert!(
                        c1 >= c0 - 1e-12 * c0.abs(),
                        "{name} {balance:?}: perturbation lowered the cost {c0} to {c1}"
                    );
                }
            }
        }
    }
}

#[test]
fn one_gripper_carries_the_whole_load() {
    let robot = panda();
    let mut dist = LoadDistribution::identity(&robot);
    let mut data = robot.data();
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    for balance in [Balance::Force, Balance::ForceAndMoment] {
        let step = random_step(&robot, &mut rng, balance);
        let (shares, u) = run(&mut dist, &robot, &mut data, &step, balance).expect("one arm");
        let fe = Vector3::new(step.wrench[0], step.wrench[1], step.wrench[2]);
        assert_eq!(shares[0].force, fe);
        assert!((shares[0].percent - 100.0).abs() < 1e-12);
        // u = tau - J^T f_e from the separate algorithms.
        let tau = robot.rnea(&step.q, &step.qd, &step.qdd).expect("rnea")
            + robot.friction_torque(&step.qd).expect("b");
        let expected = tau - robot.position_jacobian(&step.q, 0).expect("J").transpose() * fe;
        for k in 0..robot.dof() {
            assert!((u[k] - expected[k]).abs() < 1e-12 * (1.0 + expected.norm()));
        }
    }
    // The moment about a point off the gripper cannot be made by one point
    // contact: a typed error naming the gripper and the distance.
    let mut step = random_step(&robot, &mut rng, Balance::ForceAndMoment);
    step.object += Vector3::new(0.0, 0.2, 0.0);
    let err = run(&mut dist, &robot, &mut data, &step, Balance::ForceAndMoment)
        .expect_err("moment off the gripper");
    match &err {
        ModelError::SingleGripperMoment {
            end_effector,
            distance,
            moment,
        } => {
            assert_eq!(end_effector, "panda_hand");
            assert!((distance - 0.2).abs() < 1e-9, "{distance}");
            // |r x f_e| with f_e the weight (plus inertia) of 1.2 kg.
            assert!(*moment > 0.1, "{moment}");
        }
        other => panic!("{other}"),
    }
    assert!(err.to_string().contains("panda_hand"), "{err}");
}

#[test]
fn per_chain_path_equals_the_whole_robot_path() {
    let mut rng = ChaCha8Rng::seed_from_u64(43);
    for (name, robot) in [
        ("scout", Robot::scout()),
        ("baxter", baxter()),
        ("three_arms", three_arms()),
    ] {
        for balance in [Balance::Force, Balance::ForceAndMoment] {
            for _ in 0..5 {
                let weights = random_weights(&robot, &mut rng);
                let mut fast = LoadDistribution::new(&robot, weights.clone()).expect("weights");
                let mut whole = LoadDistribution::new_coupled(&robot, weights).expect("weights");
                assert!(!fast.is_coupled() && whole.is_coupled());
                let mut data = robot.data();
                let step = random_step(&robot, &mut rng, balance);
                let (sa, ua) = run(&mut fast, &robot, &mut data, &step, balance).expect("fast");
                let (sb, ub) = run(&mut whole, &robot, &mut data, &step, balance).expect("whole");
                let scale: f64 = 1.0 + sa.iter().map(|s| s.force.norm()).sum::<f64>();
                for (a, b) in sa.iter().zip(&sb) {
                    assert!(
                        (a.force - b.force).norm() < 1e-12 * scale,
                        "{name} {balance:?}: {} vs {}",
                        a.force,
                        b.force
                    );
                }
                let scale_u = 1.0 + ua.iter().map(|x| x.abs()).sum::<f64>();
                for (a, b) in ua.iter().zip(&ub) {
                    assert!((a - b).abs() < 1e-12 * scale_u, "{name}: u {a} vs {b}");
                }
            }
        }
    }
}

/// The mirrored Scout posture on the whole-robot path: the symmetric split of
/// the per-chain path (and of the paper, Table IV weights).
#[test]
fn mirrored_scout_splits_evenly_on_the_whole_robot_path() {
    let robot = Robot::scout();
    let mut whole = LoadDistribution::new_coupled(
        &robot,
        vec![DMatrix::identity(3, 3), DMatrix::identity(3, 3)],
    )
    .expect("weights");
    let mut data = robot.data();
    let q = [0.3, -0.6, -1.2, -0.3, -0.6, -1.2];
    let qd = [0.2, 0.1, -0.3, -0.2, 0.1, -0.3];
    let qdd = [0.5, -0.4, 0.2, -0.5, -0.4, 0.2];
    robot.update(&mut data, &q, &qd).expect("update");
    let p0 = robot.ee_pose(&data, 0).expect("pose").translation;
    let p1 = robot.ee_pose(&data, 1).expect("pose").translation;
    let payload = Payload::point(0.756).expect("payload");
    let w = payload.wrench_on_arms(
        &robot.gravity,
        &Vector3::new(0.3, 0.0, -0.2),
        &Vector3::zeros(),
        &Vector3::zeros(),
    );
    let centre = grip_centre(&[p0, p1], &Vector3::new(0.1, 0.0, 0.0));
    assert_eq!(
        centre,
        scout_dyn::centre_on_grip_line(&p0, &p1, &Vector3::new(0.1, 0.0, 0.0))
    );
    for balance in [Balance::Force, Balance::ForceAndMoment] {
        let mut shares = zero_shares(2);
        let mut u = [0.0; 6];
        whole
            .distribute(
                &robot,
                &mut data,
                &qdd,
                &w,
                &centre,
                balance,
                &mut shares,
                &mut u,
            )
            .expect("distribute");
        assert!((shares[0].percent - 50.0).abs() < 1e-9, "{shares:?}");
        let (a, b) = (shares[0].force, shares[1].force);
        assert!(
            (a.x - b.x).abs() < 1e-12 && (a.y + b.y).abs() < 1e-12 && (a.z - b.z).abs() < 1e-12,
            "{a} vs {b}"
        );
    }
}

#[test]
fn grip_centre_is_where_the_grippers_can_balance_a_point_mass() {
    let object = Vector3::new(0.3, 0.4, 0.5);
    let a = Vector3::new(0.0, 0.0, 0.0);
    let b = Vector3::new(1.0, 0.0, 0.0);
    let c = Vector3::new(2.0, 0.0, 0.0);
    assert_eq!(grip_centre(&[a], &object), a);
    assert_eq!(grip_centre(&[a, b], &object), Vector3::new(0.3, 0.0, 0.0));
    // Three on a line: the line's nearest point; off a line: the object.
    assert!((grip_centre(&[b, a, c], &object) - Vector3::new(0.3, 0.0, 0.0)).norm() < 1e-15);
    let d = Vector3::new(0.0, 1.0, 0.0);
    assert_eq!(grip_centre(&[a, b, d], &object), object);
    assert_eq!(grip_centre(&[b, b, b], &object), b);
    assert_eq!(grip_centre(&[], &object), object);
}

#[test]
fn torso_robot_errors_and_bad_input() {
    let robot = tiago();
    let n = robot.dof();
    let mut dist = LoadDistribution::identity(&robot);
    let mut data = robot.data();
    let mut rng = ChaCha8Rng::seed_from_u64(44);
    let step = random_step(&robot, &mut rng, Balance::Force);
    run(&mut dist, &robot, &mut data, &step, Balance::Force).expect("torso robot");
    let mut shares = zero_shares(2);
    let mut u = vec![0.0; n];
    let tau_rb = vec![0.0; n];
    // NaN wrench, object or torques.
    let mut nan_w = step.wrench;
    nan_w[2] = f64::NAN;
    let mut call = |dist: &mut LoadDistribution,
                    w: &Vector6<f64>,
                    obj: &Vector3<f64>,
                    tau: &[f64],
                    shares: &mut [Share],
                    u: &mut [f64]| {
        dist.distribute_torques(&robot, &mut data, tau, w, obj, Balance::Force, shares, u)
    };
    let nan_obj = Vector3::new(f64::NAN, 0.0, 0.0);
    let mut nan_tau = tau_rb.clone();
    nan_tau[3] = f64::NAN;
    for r in [
        call(
            &mut dist,
            &nan_w,
            &step.object,
            &tau_rb,
            &mut shares,
            &mut u,
        ),
        call(
            &mut dist,
            &step.wrench,
            &nan_obj,
            &tau_rb,
            &mut shares,
            &mut u,
        ),
        call(
            &mut dist,
            &step.wrench,
            &step.object,
            &nan_tau,
            &mut shares,
            &mut u,
        ),
    ] {
        assert!(matches!(r, Err(ModelError::NonFinite { .. })), "{r:?}");
    }
    // Wrong lengths: shares, u, torques, and a distribution made for another
    // robot.
    let mut short_u = vec![0.0; n - 1];
    let mut one_share = zero_shares(1);
    for r in [
        call(
            &mut dist,
            &step.wrench,
            &step.object,
            &tau_rb,
            &mut one_share,
            &mut u,
        ),
        call(
            &mut dist,
            &step.wrench,
            &step.object,
            &tau_rb,
            &mut shares,
            &mut short_u,
        ),
        call(
            &mut dist,
            &step.wrench,
            &step.object,
            &tau_rb[1..],
            &mut shares,
            &mut u,
        ),
        call(
            &mut LoadDistribution::identity(&Robot::scout()),
            &step.wrench,
            &step.object,
            &tau_rb,
            &mut shares,
            &mut u,
        ),
    ] {
        assert!(
            matches!(r, Err(ModelError::DimensionMismatch { .. })),
            "{r:?}"
        );
    }
    assert!(matches!(
        LoadDistribution::new(&robot, vec![DMatrix::identity(3, 3)]),
        Err(ModelError::DimensionMismatch { .. })
    ));
}

#[test]
fn singular_arm_is_an_error_on_both_paths() {
    let robot = Robot::scout();
    let weights = vec![DMatrix::identity(3, 3), DMatrix::identity(3, 3)];
    // Right arm stretched out (theta3 = 0): its position Jacobian loses rank.
    let q = [0.2, -0.3, 0.0, 0.1, -0.4, -1.0];
    let w = Payload::point(0.5).expect("payload").wrench_on_arms(
        &robot.gravity,
        &Vector3::zeros(),
        &Vector3::zeros(),
        &Vector3::zeros(),
    );
    for mut dist in [
        LoadDistribution::new(&robot, weights.clone()).expect("weights"),
        LoadDistribution::new_coupled(&robot, weights.clone()).expect("weights"),
    ] {
        let mut data = robot.data();
        robot.update(&mut data, &q, &[0.0; 6]).expect("update");
        let mut shares = zero_shares(2);
        let mut u = [0.0; 6];
        let r = dist.distribute(
            &robot,
            &mut data,
            &[0.0; 6],
            &w,
            &Vector3::zeros(),
            Balance::Force,
            &mut shares,
            &mut u,
        );
        assert!(matches!(r, Err(ModelError::Singular { .. })), "{r:?}");
        assert!(shares.iter().all(|s| s.force.iter().all(|x| x.is_finite())));
    }
}

#[test]
fn distribution_does_not_allocate() {
    let mut rng = ChaCha8Rng::seed_from_u64(45);
    for (name, robot) in robots() {
        for balance in [Balance::Force, Balance::ForceAndMoment] {
            let mut dist = LoadDistribution::identity(&robot);
            let mut whole = LoadDistribution::new_coupled(&robot, random_weights(&robot, &mut rng))
                .expect("weights");
            let mut data = robot.data();
            let step = random_step(&robot, &mut rng, balance);
            robot.update(&mut data, &step.q, &step.qd).expect("update");
            let mut shares = zero_shares(robot.chains.len());
            let mut u = vec![0.0; robot.dof()];
            let mut calls = || {
                for d in [&mut dist, &mut whole] {
                    d.distribute(
                        &robot,
                        &mut data,
                        &step.qdd,
                        &step.wrench,
                        &step.object,
                        balance,
                        &mut shares,
                        &mut u,
                    )
                    .expect("distribute");
                }
            };
            calls();
            let count = test_support::allocations_in(|| {
                for _ in 0..10 {
                    calls();
                }
            });
            assert_eq!(count, 0, "{name} {balance:?}: heap allocations");
        }
    }
}
