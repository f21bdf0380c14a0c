//! The generated Foxglove layout of the two-Panda example names fields a
//! simulation's recording writes: every plot path resolves to a number in
//! the first message of its topic, read back from the MCAP file.

use std::collections::HashMap;
use std::path::PathBuf;

use dlcc::foxglove_layout::foxglove_layout;
use dlcc::scenario::{ControllerKind, Scenario};
use dlcc::{Config, McapRecorder};
use serde_json::Value;

/// Steps of the simulation written to the recording (the first message of
/// each topic is what the paths are resolved in).
const RECORDED_STEPS: usize = 10;

fn pandas() -> Config {
    let file =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/two_pandas/config.toml");
    Config::load(&file).expect("examples/two_pandas/config.toml")
}

/// The first message of every topic of the recording of a two-Panda OSMC
/// simulation.
fn first_messages(scenario: &Scenario) -> HashMap<String, Value> {
    let timing = scenario.timing(None);
    let outcome = scenario
        .simulate(
            ControllerKind::Osmc,
            timing,
            scenario.config.payload.mass,
            true,
            None,
        )
        .expect("the two-Panda simulation");
    assert!(outcome.records.len() >= RECORDED_STEPS);
    let path = test_support::scratch("dlcc-layout", "pandas").join("run.mcap");
    let names = scenario
        .robot
        .joint_names()
        .iter()
        .map(|s| s.to_string())
        .collect();
    let mut rec = McapRecorder::create(&path, names)
        .expect("create")
        .with_arm_labels(dlcc::mcap_out::arm_labels(&scenario.robot));
    rec.attach_config(&scenario.config.to_toml_string())
        .expect("config");
    rec.attach_urdf(&scenario.urdf).expect("urdf");
    for r in &outcome.records[..RECORDED_STEPS] {
        rec.write_step("", r).expect("write");
    }
    rec.finish().expect("finish");
    let bytes = std::fs::read(&path).expect("read");
    let mut first = HashMap::new();
    test_support::mcap::check_each(&bytes, |m, v| {
        first
            .entry(m.channel.topic.clone())
            .or_insert_with(|| v.clone());
    })
    .expect("a valid recording");
    first
}

/// Follows a Foxglove message path `field.sub[3]` in `v`.
fn resolve<'a>(mut v: &'a Value, path: &str) -> Option<&'a Value> {
    for part in path.split('.') {
        let (key, index) = match part.split_once('[') {
            Some((k, i)) => (k, Some(i.strip_suffix(']')?.parse::<usize>().ok()?)),
            None => (part, None),
        };
        v = v.get(key)?;
        if let Some(i) = index {
            v = v.get(i)?;
        }
    }
    Some(v)
}

/// Every plot path of `layout` (`/topic.field[3]`) that is not a number in
/// the first message of its topic.
fn unresolved(layout: &Value, first: &HashMap<String, Value>) -> Vec<String> {
    let mut bad = Vec::new();
    let panels = layout["configById"].as_object().expect("configById");
    for panel in panels.values() {
        for p in panel["paths"].as_array().into_iter().flatten() {
            let value = p["value"].as_str().expect("a path");
            let (topic, field) = value.split_once('.').expect("/topic.field");
            let found = first.get(topic).and_then(|m| resolve(m, field));
            if !found.is_some_and(Value::is_number) {
                bad.push(value.to_string());
            }
        }
    }
    bad
}

fn plot_values(layout: &Value, panel: &str) -> Vec<String> {
    layout["configById"][panel]["paths"]
        .as_array()
        .expect("a plot")
        .iter()
        .map(|p| p["value"].as_str().expect("a path").to_string())
        .collect()
}

#[test]
fn every_plot_path_of_the_two_panda_layout_is_in_its_recording() {
    let scenario = Scenario::new(&pandas()).expect("the two-Panda example");
    let root = scout_dyn::root_link(&scenario.urdf).expect("the composed URDF");
    assert_eq!(root, scout_dyn::BASE_LINK);
    let layout = foxglove_layout(&scenario.robot, &root);
    let first = first_messages(&scenario);
    assert_eq!(unresolved(&layout, &first), Vec::<String>::new());

    // One line per arm, named by the end-effector links the configuration
    // gives (prefix + link), and one per joint: two seven-joint arms.
    assert_eq!(
        plot_values(&layout, "Plot!error"),
        [
            "/end_effector.right_panda_hand.error_norm",
            "/end_effector.left_panda_hand.error_norm"
        ]
    );
    assert_eq!(plot_values(&layout, "Plot!torques").len(), 14);
    // The per-arm torque plots: the second joint of each arm.
    let title = |id: &str| {
        layout["configById"][id]["title"]
            .as_str()
            .map(str::to_owned)
    };
    assert_eq!(
        title("Plot!torque_right_panda_hand").as_deref(),
        Some("right_panda_joint2 torque and eq (52) limits [N m]")
    );
    assert_eq!(
        plot_values(&layout, "Plot!torque_left_panda_hand")[0],
        "/torque.applied[8]"
    );

    // The check can fail: the Scout's layout names arms and joints the
    // two-Panda recording does not have.
    let scout: Value = serde_json::from_str(include_str!("../../../docs/foxglove-layout.json"))
        .expect("docs/foxglove-layout.json");
    let bad = unresolved(&scout, &first);
    assert!(
        bad.contains(&"/end_effector.right.error_norm".to_string()),
        "{bad:?}"
    );
}
