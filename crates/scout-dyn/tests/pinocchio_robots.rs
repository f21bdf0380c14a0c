//! Agreement with Pinocchio on real robots' URDFs (from the PyPI package
//! `example-robot-data`, copied into `tests/data/example-robot-data/`) and on
//! `tests/data/torso_tree.urdf`: trees whose arms share joints, locked joints,
//! massless frames. Reference values from `scripts/make_reference.py`
//! (Pinocchio's `buildReducedModel` with the same locked joints and values),
//! stored in `tests/data/pinocchio_robots.json`. Tolerance 1e-12 relative to
//! each quantity's scale (its largest entry, at least 1).

use nalgebra::{DMatrix, DVector, Vector6};
use scout_dyn::{JointLock, LockReason, Robot, UrdfOptions};
use serde_json::Value;

const TOL: f64 = 1e-12;

fn vector(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

fn matrix(v: &Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = v.as_array().expect("rows").iter().map(vector).collect();
    DMatrix::from_fn(rows.len(), rows[0].len(), |r, c| rows[r][c])
}

fn column(v: &[f64]) -> DMatrix<f64> {
    DMatrix::from_column_slice(v.len(), 1, v)
}

thread_local! {
    /// The largest relative error seen, printed with `--nocapture`.
    static WORST: std::cell::Cell<f64> = const { std::cell::Cell::new(0.0) };
}

/// Error relative to the reference's scale, asserted.
fn assert_close(
    what: &str,
    model: &str,
    sample: usize,
    ours: &DMatrix<f64>,
    reference: &DMatrix<f64>,
) {
    assert_eq!(
        ours.shape(),
        reference.shape(),
        "{model} #{sample} {what}: shape"
    );
    let scale = reference.abs().max().max(1.0);
    let err = (ours - reference).abs().max();
    WORST.with(|w| w.set(w.get().max(err / scale)));
    assert!(
        err <= TOL * scale,
        "{model} sample {sample}: {what} differs from Pinocchio by {err:e} (scale {scale:e})"
    );
}

fn reference() -> Value {
    let text = include_str!("data/pinocchio_robots.json");
    serde_json::from_str(text).expect("valid reference JSON")
}

fn strings(v: &Value) -> Vec<String> {
    v.as_array()
        .expect("names")
        .iter()
        .map(|x| x.as_str().expect("name").to_string())
        .collect()
}

fn load(model: &Value) -> Robot {
    let path = format!(
        "{}/../../{}",
        env!("CARGO_MANIFEST_DIR"),
        model["urdf"].as_str().expect("urdf")
    );
    let ees = strings(&model["ee_frames"]);
    let ee_refs: Vec<&str> = ees.iter().map(String::as_str).collect();
    let named: Vec<(String, Option<f64>)> = model["named_locks"]
        .as_array()
        .expect("named locks")
        .iter()
        .map(|l| {
            (
                l["joint"].as_str().expect("joint").to_string(),
                l["value"].as_f64(),
            )
        })
        .collect();
    let locks: Vec<JointLock> = named
        .iter()
        .map(|(j, v)| JointLock {
            joint: j,
            value: *v,
        })
        .collect();
    let options = UrdfOptions {
        end_effectors: &ee_refs,
        locked: &locks,
    };
    let robot =
        Robot::from_urdf_file_with(std::path::Path::new(&path), &options).expect("model loads");
    assert_eq!(
        robot.joint_names(),
        strings(&model["joint_names"]),
        "joint order"
    );
    // The locked joints, values and reasons of the script's independent rule.
    let locked = model["locked"].as_array().expect("locked");
    assert_eq!(
        robot.locked.len(),
        locked.len(),
        "{}: locked joints",
        robot.name
    );
    for (ours, theirs) in robot.locked.iter().zip(locked) {
        assert_eq!(ours.joint, theirs["joint"].as_str().expect("joint"));
        assert_eq!(
            ours.value,
            theirs["value"].as_f64().expect("value"),
            "{}",
            ours.joint
        );
        let reason = match ours.reason {
            LockReason::OffChains => "off_chains",
            LockReason::Named => "named",
            LockReason::Mimic => "mimic",
        };
        assert_eq!(
            reason,
            theirs["reason"].as_str().expect("reason"),
            "{}",
            ours.joint
        );
    }
    robot
}

#[test]
fn real_robots_match_pinocchio_reduced_models() {
    let reference = reference();
    let models = reference["models"].as_array().expect("models");
    let names: Vec<&str> = models
        .iter()
        .map(|m| m["name"].as_str().expect("name"))
        .collect();
    assert_eq!(
        names,
        ["panda", "ur5", "baxter", "tiago_dual", "torso_tree"]
    );
    for model in models {
        let name = model["name"].as_str().expect("name");
        let robot = load(model);
        let n = robot.dof();
        let samples = model["samples"].as_array().expect("samples");
        assert_eq!(samples.len(), 20, "{name}: 20 states");
        WORST.with(|w| w.set(0.0));
        let mut data = robot.data();
        let mut m = DMatrix::zeros(n, n);
        let mut c = DMatrix::zeros(n, n);
        let mut g = DVector::zeros(n);
        let mut tau = DVector::zeros(n);
        let mut j = DMatrix::zeros(6, n);
        for (i, s) in samples.iter().enumerate() {
            let (q, qd, qdd) = (vector(&s["q"]), vector(&s["qd"]), vector(&s["qdd"]));
            robot.update(&mut data, &q, &qd).expect("update");
            robot.mass_matrix_into(&data, &mut m).expect("M");
            assert_close("M", name, i, &m, &matrix(&s["M"]));
            robot.coriolis_matrix_into(&mut data, &mut c).expect("C");
            assert_close("C", name, i, &c, &matrix(&s["C"]));
            let c_qd = &c * DVector::from_vec(qd.clone());
            assert_close(
                "C q_dot",
                name,
                i,
                &column(c_qd.as_slice()),
                &column(&vector(&s["C_qd"])),
            );
            robot.gravity_into(&data, &mut g).expect("G");
            assert_close(
                "G",
                name,
                i,
                &column(g.as_slice()),
                &column(&vector(&s["G"])),
            );
            robot.rnea_into(&mut data, &qdd, &mut tau).expect("RNEA");
            assert_close(
                "RNEA",
                name,
                i,
                &column(tau.as_slice()),
                &column(&vector(&s["tau"])),
            );
            for (e, frame) in s["frames"].as_array().expect("frames").iter().enumerate() {
                assert_eq!(
                    robot.chains[e].end_effector,
                    frame["frame"].as_str().expect("frame")
                );
                let pose = robot.ee_pose(&data, e).expect("pose");
                assert_close(
                    "FK position",
                    name,
                    i,
                    &column(pose.translation.as_slice()),
                    &column(&vector(&frame["position"])),
                );
                let rot = DMatrix::from_fn(3, 3, |r, c| pose.rotation[(r, c)]);
                assert_close("FK rotation", name, i, &rot, &matrix(&frame["rotation"]));
                robot.jacobian_into(&data, e, &mut j).expect("J");
                assert_close("Jacobian", name, i, &j, &matrix(&frame["J"]));
                let mut jdot = Vector6::zeros();
                robot
                    .jacobian_dot_qd_into(&data, e, &mut jdot)
                    .expect("Jdot qd");
                assert_close(
                    "Jdot qd",
                    name,
                    i,
                    &column(jdot.as_slice()),
                    &column(&vector(&frame["Jdot_qd"])),
                );
            }
        }
        let worst = WORST.with(|w| w.get());
        eprintln!("{name}: {n} joints, largest relative difference from Pinocchio {worst:.1e}");
    }
}

/// The trees say which joints each end effector depends on, and M couples
/// the arms exactly through the shared joints.
#[test]
fn shared_joints_are_in_both_supports_and_couple_m() {
    let reference = reference();
    for model in reference["models"].as_array().expect("models") {
        let robot = load(model);
        let name = model["name"].as_str().expect("name");
        let shared = matches!(name, "tiago_dual" | "torso_tree");
        assert_eq!(robot.chains_independent(), !shared, "{name}");
        if robot.chains.len() == 2 {
            let (a, b) = (&robot.chains[0].joints, &robot.chains[1].joints);
            let common: Vec<usize> = a.iter().filter(|k| b.contains(k)).copied().collect();
            assert_eq!(common, if shared { vec![0] } else { vec![] }, "{name}");
            // M between a joint only on arm 0 and one only on arm 1 is zero.
            let s = &model["samples"][0];
            let m = robot.mass_matrix(&vector(&s["q"])).expect("M");
            for &i in a.iter().filter(|k| !b.contains(k)) {
                for &k in b.iter().filter(|k| !a.contains(k)) {
                    assert_eq!(m[(i, k)], 0.0, "{name} M[{i},{k}]");
                }
                for &k in &common {
                    assert!(m[(i, k)] != 0.0, "{name}: arm couples to shared joint");
                }
            }
        }
    }
}
