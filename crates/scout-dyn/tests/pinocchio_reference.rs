//! Agreement with Pinocchio, an independent implementation: reference values
//! from `scripts/make_reference.py` (Pinocchio 4.1) on the same URDFs, stored in
//! `tests/data/pinocchio_reference.json`. Tolerance 1e-12 absolute.

use nalgebra::{DMatrix, DVector, Vector6};
use scout_dyn::Robot;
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
    let err = (ours - reference).abs().max();
    assert!(
        err <= TOL,
        "{model} sample {sample}: {what} differs from Pinocchio by {err:e}\nours {ours}\npinocchio {reference}"
    );
}

fn reference() -> Value {
    let text = include_str!("data/pinocchio_reference.json");
    serde_json::from_str(text).expect("valid reference JSON")
}

fn load(model: &Value) -> Robot {
    let path = format!(
        "{}/../../{}",
        env!("CARGO_MANIFEST_DIR"),
        model["urdf"].as_str().expect("urdf")
    );
    let ees: Vec<String> = model["ee_frames"]
        .as_array()
        .expect("ee list")
        .iter()
        .map(|e| e.as_str().expect("name").to_string())
        .collect();
    let ee_refs: Vec<&str> = ees.iter().map(String::as_str).collect();
    let robot = Robot::from_urdf_file(std::path::Path::new(&path), &ee_refs).expect("model loads");
    let names: Vec<String> = vector_names(&model["joint_names"]);
    assert_eq!(robot.joint_names(), names, "joint order");
    robot
}

fn vector_names(v: &Value) -> Vec<String> {
    v.as_array()
        .expect("names")
        .iter()
        .map(|x| x.as_str().expect("name").to_string())
        .collect()
}

#[test]
fn every_model_and_sample_matches_pinocchio() {
    let reference = reference();
    let models = reference["models"].as_array().expect("models");
    let names: Vec<&str> = models
        .iter()
        .map(|m| m["name"].as_str().expect("name"))
        .collect();
    assert!(
        names.contains(&"single_arm")
            && names.contains(&"scout")
            && names.contains(&"rotated_inertia")
    );
    for model in models {
        let name = model["name"].as_str().expect("name");
        let robot = load(model);
        let n = robot.dof();
        let samples = model["samples"].as_array().expect("samples");
        assert!(samples.len() >= 10, "{name}: at least 10 configurations");
        let mut data = robot.data();
        for (i, s) in samples.iter().enumerate() {
            let (q, qd, qdd) = (vector(&s["q"]), vector(&s["qd"]), vector(&s["qdd"]));
            robot.update(&mut data, &q, &qd).expect("update");

            let mut m = DMatrix::zeros(n, n);
            robot.mass_matrix_into(&data, &mut m).expect("M");
            assert_close("M", name, i, &m, &matrix(&s["M"]));

            let mut c = DMatrix::zeros(n, n);
            robot.coriolis_matrix_into(&mut data, &mut c).expect("C");
            let c_qd = &c * DVector::from_vec(qd.clone());
            assert_close(
                "C q_dot",
                name,
                i,
                &DMatrix::from_column_slice(n, 1, c_qd.as_slice()),
                &DMatrix::from_column_slice(n, 1, &vector(&s["C_qd"])),
            );

            let mut g = DVector::zeros(n);
            robot.gravity_into(&data, &mut g).expect("G");
            assert_close(
                "G",
                name,
                i,
                &DMatrix::from_column_slice(n, 1, g.as_slice()),
                &DMatrix::from_column_slice(n, 1, &vector(&s["G"])),
            );

            let mut tau = DVector::zeros(n);
            robot.rnea_into(&mut data, &qdd, &mut tau).expect("RNEA");
            assert_close(
                "RNEA",
                name,
                i,
                &DMatrix::from_column_slice(n, 1, tau.as_slice()),
                &DMatrix::from_column_slice(n, 1, &vector(&s["tau"])),
            );

            for (e, frame) in s["frames"].as_array().expect("frames").iter().enumerate() {
                assert_eq!(
                    robot.chains[e].end_effector,
                    frame["frame"].as_str().expect("frame")
                );
                let pose = robot.ee_pose(&data, e).expect("pose");
                let p = DMatrix::from_column_slice(3, 1, pose.translation.as_slice());
                assert_close(
                    "FK position",
                    name,
                    i,
                    &p,
                    &DMatrix::from_column_slice(3, 1, &vector(&frame["position"])),
                );
                let rot = DMatrix::from_fn(3, 3, |r, c| pose.rotation[(r, c)]);
                assert_close("FK rotation", name, i, &rot, &matrix(&frame["rotation"]));

                let mut j = DMatrix::zeros(6, n);
                robot.jacobian_into(&data, e, &mut j).expect("J");
                let j_ref = matrix(&frame["J"]);
                assert_close("Jacobian", name, i, &j, &j_ref);
                let jp = robot.position_jacobian(&q, e).expect("Jp");
                let jp = DMatrix::from_fn(3, n, |r, c| jp[(r, c)]);
                assert_close(
                    "position Jacobian",
                    name,
                    i,
                    &jp,
                    &j_ref.rows(0, 3).into_owned(),
                );

                let mut jdot = Vector6::zeros();
                robot
                    .jacobian_dot_qd_into(&data, e, &mut jdot)
                    .expect("Jdot qd");
                assert_close(
                    "Jdot qd",
                    name,
                    i,
                    &DMatrix::from_column_slice(6, 1, jdot.as_slice()),
                    &DMatrix::from_column_slice(6, 1, &vector(&frame["Jdot_qd"])),
                );
            }
        }
    }
}

/// Pinocchio's `computeCoriolisMatrix` is also the Christoffel-consistent
/// factorisation, so the whole matrix (not only `C q_dot`) must agree.
#[test]
fn coriolis_matrix_matches_pinocchio() {
    let reference = reference();
    for model in reference["models"].as_array().expect("models") {
        let name = model["name"].as_str().expect("name");
        let robot = load(model);
        for (i, s) in model["samples"]
            .as_array()
            .expect("samples")
            .iter()
            .enumerate()
        {
            let c = robot
                .coriolis_matrix(&vector(&s["q"]), &vector(&s["qd"]))
                .expect("C");
            assert_close("C", name, i, &c, &matrix(&s["C"]));
        }
    }
}

/// Each arm of the Scout on its own is the single-arm model: its M, C, G
/// equal Pinocchio's single-arm values (the mounting offset along y changes
/// neither inertia nor gravity torques), and its FK is shifted by the mount.
#[test]
fn scout_arms_as_single_chains_match_the_single_arm_reference() {
    let reference = reference();
    let single = reference["models"]
        .as_array()
        .expect("models")
        .iter()
        .find(|m| m["name"] == "single_arm")
        .expect("single_arm model");
    let scout = Robot::scout();
    for arm in 0..2 {
        let robot = scout.single_chain(arm).expect("chain");
        assert_eq!(robot.dof(), 3);
        for (i, s) in single["samples"]
            .as_array()
            .expect("samples")
            .iter()
            .enumerate()
        {
            let (q, qd) = (vector(&s["q"]), vector(&s["qd"]));
            assert_close(
                "M",
                "arm",
                i,
                &robot.mass_matrix(&q).expect("M"),
                &matrix(&s["M"]),
            );
            assert_close(
                "C",
                "arm",
                i,
                &robot.coriolis_matrix(&q, &qd).expect("C"),
                &matrix(&s["C"]),
            );
            let g = robot.gravity_torque(&q).expect("G");
            assert_close(
                "G",
                "arm",
                i,
                &DMatrix::from_column_slice(3, 1, g.as_slice()),
                &DMatrix::from_column_slice(3, 1, &vector(&s["G"])),
            );
            let p = robot.forward_kinematics(&q, 0).expect("fk").translation;
            let p_ref = vector(&s["frames"][0]["position"]);
            let mount_y = if arm == 0 { -0.1 } else { 0.1 };
            assert!(
                (p.x - p_ref[0]).abs() < TOL
                    && (p.y - p_ref[1] - mount_y).abs() < TOL
                    && (p.z - p_ref[2]).abs() < TOL
            );
        }
    }
    assert!(scout.single_chain(2).is_err());
}
