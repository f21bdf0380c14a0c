//! The MCAP recording read back with the mcap crate's reader (chunk CRCs
//! checked) and every message checked against its channel's JSON Schema
//! (`test_support::mcap`), a message that violates its schema rejected, and
//! an interrupted writer that must leave no file under the requested name.

use std::collections::{BTreeMap, HashMap};
use std::io::Cursor;
use std::path::PathBuf;

use dlcc::config::Config;
use dlcc::mcap_out::{schema, McapRecorder};
use dlcc::path::JointReference;
use dlcc::record::{BindingLimit, StepRecord, TrialRecord};
use osmc::{State, StepOutput};
use serde_json::{json, Value};
use test_support::mcap::{check, check_each, McapError};

fn scratch(name: &str) -> PathBuf {
    test_support::scratch("dlcc-readback", name)
}

/// Records the default Z path under perfect tracking (state = reference) at
/// 100 Hz.
fn record(path: &std::path::Path) -> (usize, Vec<u64>) {
    let config = Config::default();
    let (robot, urdf) = config.robot.load().expect("robot");
    let (task, grips) = config.path.build(&robot).expect("path");
    let reference = JointReference::from_path(&robot, &task, grips, config.path.elbow.into())
        .expect("reference");
    let names = robot.joint_names().iter().map(|s| s.to_string()).collect();
    let mut rec = McapRecorder::create(path, names).expect("create");
    rec.attach_config(&config.to_toml_string()).expect("config");
    rec.attach_urdf(&urdf).expect("urdf");
    let mut data = robot.data();
    let mut times = Vec::new();
    let n = 600;
    for k in 0..=n {
        let t = k as f64 * 0.01;
        let r = reference.at(t).expect("reference");
        let state = State { q: r.q, qd: r.qd };
        let out = StepOutput {
            load_share: [50.0, 50.0],
            ..Default::default()
        };
        let desired = reference.end_effector_targets(t).map(|p| p.p);
        let step =
            StepRecord::capture(&robot, &mut data, t, &state, &r, &out, &desired).expect("capture");
        rec.write_step("", &step).expect("write");
        times.push((t * 1e9).round() as u64);
    }
    rec.finish().expect("finish");
    (n + 1, times)
}

#[test]
fn every_channel_reads_back_as_json_with_sim_timestamps() {
    let dir = scratch("ok");
    let path = dir.join("run.mcap");
    let (steps, times) = record(&path);
    let bytes = std::fs::read(&path).expect("read");
    let mut per_topic: HashMap<String, Vec<u64>> = HashMap::new();
    let mut max_error: f64 = 0.0;
    check_each(&bytes, |m, v| {
        let schema = m.channel.schema.as_ref().expect("checked: has a schema");
        match m.channel.topic.as_str() {
            "/joint_states" => {
                assert_eq!(schema.name, "foxglove.JointStates");
                let joints = v["joints"].as_array().expect("joints");
                let names: Vec<&str> = joints
                    .iter()
                    .map(|j| j["name"].as_str().expect("name"))
                    .collect();
                assert_eq!(
                    names,
                    ["r_joint1", "r_joint2", "r_joint3", "l_joint1", "l_joint2", "l_joint3"]
                );
            }
            "/end_effector" => {
                max_error = max_error.max(v["max_error_norm"].as_f64().expect("E"));
                // FK of the desired joints is the desired point (perfect tracking).
                let x = v["right"]["position"]["x"].as_f64().expect("x");
                let xd = v["right"]["desired"]["x"].as_f64().expect("xd");
                assert!((x - xd).abs() < 1e-9);
            }
            "/robot_description" => assert!(v["data"].as_str().expect("urdf").contains("r_joint1")),
            _ => {}
        }
        per_topic
            .entry(m.channel.topic.clone())
            .or_default()
            .push(m.log_time);
    })
    .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    for topic in [
        "/joint_states",
        "/joints",
        "/end_effector",
        "/torque",
        "/sliding_surface",
        "/load_share",
    ] {
        let t = per_topic
            .get(topic)
            .unwrap_or_else(|| panic!("{topic} missing"));
        assert_eq!(t.len(), steps, "{topic}");
        assert_eq!(t, &times, "{topic} timestamps");
    }
    assert_eq!(per_topic["/robot_description"], vec![0]);
    assert!(
        max_error < 1e-9,
        "perfect tracking has E = 0, got {max_error}"
    );
    // Attachments: the config and the URDF.
    let summary = mcap::Summary::read(&bytes)
        .expect("summary")
        .expect("has a summary");
    let names: Vec<String> = summary
        .attachment_indexes
        .iter()
        .map(|a| a.name.clone())
        .collect();
    assert_eq!(names, ["config.toml", "robot.urdf"]);
    let config =
        mcap::read::attachment(&bytes, &summary.attachment_indexes[0]).expect("attachment");
    let text = std::str::from_utf8(&config.data).expect("utf8");
    assert_eq!(
        Config::from_toml_str(text).expect("attached config parses"),
        Config::default()
    );
    std::fs::remove_dir_all(&dir).ok();
}

fn trial(index: usize, passed: bool) -> TrialRecord {
    TrialRecord {
        index,
        controller: "osmc".into(),
        timing: "sampled".into(),
        payload: 0.5 + index as f64 * 0.25,
        passed,
        binding: (!passed).then_some(BindingLimit::Torque),
        time: (!passed).then_some(2.5),
        joint: (!passed).then(|| "r_joint2".into()),
        max_error: if passed { 1e-3 } else { f64::NAN },
        saturated_time: 0.0,
        message: String::new(),
    }
}

/// What `cooparm dlcc` writes besides the plain steps: trial summaries,
/// steps under a run prefix (a diverged one among them, whose non-finite
/// values are null) and a metadata record; each message valid against its
/// channel's schema.
#[test]
fn dlcc_channels_and_diverged_steps_match_their_schemas() {
    let dir = scratch("dlcc");
    let path = dir.join("dlcc.mcap");
    let mut rec = McapRecorder::create(&path, vec!["j0".into(); 6]).expect("create");
    rec.write_trial(0.0, &trial(0, true)).expect("trial");
    rec.write_trial(1e-3, &trial(1, false)).expect("trial");
    let mut step = StepRecord::default();
    rec.write_step("/osmc/sampled/last_pass", &step)
        .expect("step");
    step.q.fill(f64::NAN);
    step.torque[2] = f64::INFINITY;
    rec.write_step("/osmc/sampled/first_fail", &step)
        .expect("step");
    rec.metadata(
        "run",
        BTreeMap::from([("cancelled".into(), "false".into())]),
    )
    .expect("metadata");
    rec.finish().expect("finish");
    let bytes = std::fs::read(&path).expect("read");
    let mut nulls = 0;
    let got = check_each(&bytes, |m, v| {
        if m.channel.topic == "/osmc/sampled/first_fail/joints" {
            nulls += v["q"]
                .as_array()
                .expect("q")
                .iter()
                .filter(|x| x.is_null())
                .count();
        }
    })
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(got.topics["/dlcc/trials"], 2);
    for prefix in ["/osmc/sampled/last_pass", "/osmc/sampled/first_fail"] {
        for topic in [
            "joint_states",
            "joints",
            "end_effector",
            "torque",
            "sliding_surface",
            "load_share",
        ] {
            assert_eq!(
                got.topics[&format!("{prefix}/{topic}")],
                1,
                "{prefix}/{topic}"
            );
        }
    }
    assert_eq!(nulls, 6, "the diverged angles are null");
    assert_eq!(got.metadata["run"]["cancelled"], "false");
    std::fs::remove_dir_all(&dir).ok();
}

/// A file of one channel with the recorder's schema `schema_name`, carrying
/// `messages` at 1 ms intervals (each given the matching `timestamp` unless
/// it has one).
fn one_channel(topic: &str, schema_name: &str, messages: &[Value]) -> Vec<u8> {
    let mut w = mcap::Writer::new(Cursor::new(Vec::new())).expect("writer");
    let text = schema(schema_name).to_string();
    let schema_id = w
        .add_schema(schema_name, "jsonschema", text.as_bytes())
        .expect("schema");
    let channel = w
        .add_channel(schema_id, topic, "json", &BTreeMap::new())
        .expect("channel");
    for (k, m) in messages.iter().enumerate() {
        let ns = k as u64 * 1_000_000;
        let mut m = m.clone();
        if m.get("timestamp").is_none() {
            m["timestamp"] = json!({ "sec": 0, "nsec": ns });
        }
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: k as u32,
            log_time: ns,
            publish_time: ns,
        };
        w.write_to_known_channel(&header, m.to_string().as_bytes())
            .expect("message");
    }
    w.finish().expect("finish");
    w.into_inner().into_inner()
}

/// The schema check can fail: a message that its channel's schema rejects
/// (a wrong type, a missing field, a count out of range) fails the read-back,
/// naming the topic, the message and the field, while the same channel with
/// only the valid message passes.
#[test]
fn a_message_that_violates_its_schema_is_rejected() {
    let six = json!([0.0, 0.1, 0.2, 0.3, 0.4, 0.5]);
    let valid = json!({ "q": six, "qd": six, "q_des": six, "qd_des": six, "q_error": six });
    let passed = check(&one_channel(
        "/joints",
        "cooparm.Joints",
        std::slice::from_ref(&valid),
    ))
    .unwrap_or_else(|e| panic!("the valid message must pass: {e}"));
    assert_eq!(passed.topics["/joints"], 1);
    let mut wrong_type = valid.clone();
    wrong_type["q"][3] = json!("0.3");
    let mut missing = valid.clone();
    missing.as_object_mut().expect("object").remove("q_error");
    let mut negative_time = valid.clone();
    negative_time["timestamp"] = json!({ "sec": -1, "nsec": 0 });
    for (bad, field) in [
        (wrong_type, "/q/3"),
        (missing, "q_error"),
        (negative_time, "/timestamp/sec"),
    ] {
        match check(&one_channel(
            "/joints",
            "cooparm.Joints",
            &[valid.clone(), bad],
        )) {
            Err(McapError::Violates {
                topic,
                index,
                schema,
                errors,
            }) => {
                assert_eq!((topic.as_str(), index), ("/joints", 1));
                assert_eq!(schema, "cooparm.Joints");
                assert!(
                    errors.iter().any(|e| e.contains(field)),
                    "{field}: {errors:?}"
                );
            }
            other => panic!("{field}: expected a schema violation, got {other:?}"),
        }
    }
}

/// The child half of `killed_writer_leaves_no_final_file`: writes part of a
/// recording, then aborts (no destructors run, as on SIGKILL).
#[test]
#[ignore = "run by killed_writer_leaves_no_final_file as a child process"]
fn child_writer_aborts() {
    let Some(out) = std::env::var_os("DLCC_CHILD_MCAP") else {
        return;
    };
    let mut rec = McapRecorder::create(PathBuf::from(out), vec!["j".into()]).expect("create");
    for k in 0..100 {
        let step = StepRecord {
            t: k as f64 * 1e-3,
            ..Default::default()
        };
        rec.write_step("", &step).expect("write");
    }
    std::process::abort();
}

#[test]
fn killed_writer_leaves_no_final_file() {
    let dir = scratch("killed");
    let path = dir.join("killed.mcap");
    let exe = std::env::current_exe().expect("test binary");
    let status = std::process::Command::new(exe)
        .args([
            "--exact",
            "child_writer_aborts",
            "--ignored",
            "--nocapture",
            "--test-threads=1",
        ])
        .env("DLCC_CHILD_MCAP", &path)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status()
        .expect("child runs");
    assert!(!status.success(), "the child aborts");
    assert!(
        !path.exists(),
        "an interrupted run must not leave a file under the requested name"
    );
    let leftovers: Vec<String> = std::fs::read_dir(&dir)
        .expect("ls")
        .map(|e| e.expect("entry").file_name().to_string_lossy().to_string())
        .collect();
    assert_eq!(leftovers.len(), 1, "{leftovers:?}");
    assert!(
        leftovers[0].starts_with(".killed.mcap.tmp-"),
        "{leftovers:?}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn panicking_run_removes_its_temp_file() {
    let dir = scratch("panic");
    let path = dir.join("panic.mcap");
    let p = path.clone();
    let result = std::thread::spawn(move || {
        let mut rec = McapRecorder::create(&p, vec![]).expect("create");
        rec.write_step("", &StepRecord::default()).expect("write");
        panic!("simulated failure mid-run");
    })
    .join();
    assert!(result.is_err());
    assert!(!path.exists());
    assert_eq!(std::fs::read_dir(&dir).expect("ls").count(), 0);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn unwritable_directory_fails_at_create() {
    let dir = scratch("ro");
    let ro = dir.join("ro");
    std::fs::create_dir_all(&ro).expect("dir");
    let mut perms = std::fs::metadata(&ro).expect("meta").permissions();
    perms.set_readonly(true);
    std::fs::set_permissions(&ro, perms).expect("chmod");
    // root ignores directory permissions; only check where they apply.
    let probe = std::fs::File::create(ro.join("probe"));
    if probe.is_err() {
        let e = McapRecorder::create(ro.join("x.mcap"), vec![])
            .err()
            .expect("create fails");
        assert!(e.to_string().contains("x.mcap"), "{e}");
    }
    let missing = McapRecorder::create(dir.join("missing/x.mcap"), vec![])
        .err()
        .expect("no such dir");
    assert!(missing.to_string().contains("missing/x.mcap"), "{missing}");
    let mut perms = std::fs::metadata(&ro).expect("meta").permissions();
    #[allow(clippy::permissions_set_readonly_false)]
    perms.set_readonly(false);
    std::fs::set_permissions(&ro, perms).ok();
    std::fs::remove_dir_all(&dir).ok();
}
