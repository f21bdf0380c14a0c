//! The Foxglove layout of a recording ([`crate::mcap_out`]) for any robot.
//!
//! Panels: the 3D view of the URDF following the robot's root link; E(t) of
//! eq (59) per arm; the internal force of a two-gripper grasp and each
//! arm's vertical load (eqs 43-46); for each arm, the torque of its second
//! joint (its first joint that lifts against gravity on the Scout and the
//! Panda) with the eq (52) limits; the applied torque of every joint. Arms
//! are named by [`arm_labels`], joints by the URDF. `cooparm layout` prints
//! it; `docs/foxglove-layout.json` is the Scout's.

use scout_dyn::Robot;
use serde_json::{json, Map, Value};

use crate::mcap_out::arm_labels;

/// The layout's share (percent) of the 3D panel beside the plots.
const SPLIT_3D: u32 = 45;
/// The share of the E(t) and load plots above the torque plots.
const SPLIT_TOP: u32 = 35;
/// The share of the per-arm torque plots above the all-joints plot.
const SPLIT_ARM_TORQUES: u32 = 60;

/// One plot line of `value` (`/topic.field[3]`), stamped by receive time
/// (= simulation time in a recording).
fn line(value: String, label: String) -> Value {
    json!({ "value": value, "enabled": true, "timestampMethod": "receiveTime", "label": label })
}

fn plot(title: String, paths: Vec<Value>) -> Value {
    json!({
        "title": title,
        "paths": paths,
        "showXAxisLabels": true,
        "showYAxisLabels": true,
        "showLegend": true,
        "legendDisplay": "floating",
        "isSynced": true,
        "xAxisVal": "timestamp"
    })
}

fn split(direction: &str, first: Value, second: Value, percent: u32) -> Value {
    json!({ "direction": direction, "first": first, "second": second, "splitPercentage": percent })
}

/// The panels `ids` side by side in equal shares (one panel alone fills
/// the space).
fn row_of(ids: &[String]) -> Value {
    match ids {
        [] => Value::Null,
        [only] => json!(only),
        [first, rest @ ..] => split("row", json!(first), row_of(rest), (100 / ids.len()) as u32),
    }
}

fn view_3d(root_frame: &str) -> Value {
    json!({
        "followTf": root_frame,
        "followMode": "follow-pose",
        "scene": {
            "transforms": { "showLabel": false, "axisScale": 0.3 }
        },
        "cameraState": {
            "distance": 1.2,
            "perspective": true,
            "phi": 60,
            "thetaOffset": 135,
            "target": [0.1, 0, 0.15],
            "targetOffset": [0, 0, 0],
            "targetOrientation": [0, 0, 0, 1],
            "fovy": 45,
            "near": 0.01,
            "far": 100
        },
        "topics": {
            "/robot_description": { "visible": true }
        },
        "layers": {
            "grid": {
                "layerId": "foxglove.Grid",
                "instanceId": "grid",
                "label": "Grid",
                "visible": true,
                "frameLocked": true,
                "size": 1,
                "divisions": 20,
                "lineWidth": 1,
                "color": "#248eff",
                "position": [0, 0, 0],
                "rotation": [0, 0, 0]
            }
        }
    })
}

/// The Foxglove layout (a JSON document to import in Foxglove) of a
/// recording of `robot` without a topic prefix, its 3D panel following
/// `root_frame` (the URDF's root link, [`scout_dyn::root_link`]).
pub fn foxglove_layout(robot: &Robot, root_frame: &str) -> Value {
    let labels = arm_labels(robot);
    let names = robot.joint_names();
    let mut panels = Map::new();
    panels.insert("3D!robot".into(), view_3d(root_frame));

    let errors = labels
        .iter()
        .map(|a| line(format!("/end_effector.{a}.error_norm"), format!("{a} E(t)")))
        .collect();
    panels.insert(
        "Plot!error".into(),
        plot("End-effector error E(t), eq (59) [m]".into(), errors),
    );

    let mut loads = Vec::new();
    if labels.len() == 2 {
        loads.push(line(
            "/load_share.internal_force".into(),
            "internal force".into(),
        ));
    }
    loads.extend(
        labels
            .iter()
            .map(|a| line(format!("/load_share.{a}.force.z"), format!("{a} f_z"))),
    );
    panels.insert(
        "Plot!load".into(),
        plot(
            "Grasp: internal force and vertical shares, eqs (43)-(46) [N]".into(),
            loads,
        ),
    );

    let mut arm_panels = Vec::new();
    for (a, chain) in labels.iter().zip(&robot.chains) {
        let Some(&j) = chain.joints.get(1).or(chain.joints.first()) else {
            continue;
        };
        let id = format!("Plot!torque_{a}");
        let limits = [
            ("applied", "applied"),
            ("unclipped", "commanded"),
            ("min", "tau_min"),
            ("max", "tau_max"),
        ];
        let paths = limits
            .iter()
            .map(|(field, label)| line(format!("/torque.{field}[{j}]"), label.to_string()))
            .collect();
        panels.insert(
            id.clone(),
            plot(
                format!("{} torque and eq (52) limits [N m]", names[j]),
                paths,
            ),
        );
        arm_panels.push(id);
    }

    let all = names
        .iter()
        .enumerate()
        .map(|(j, name)| line(format!("/torque.applied[{j}]"), name.to_string()))
        .collect();
    panels.insert(
        "Plot!torques".into(),
        plot("Applied torques, all joints [N m]".into(), all),
    );

    let torques = if arm_panels.is_empty() {
        json!("Plot!torques")
    } else {
        split(
            "column",
            row_of(&arm_panels),
            json!("Plot!torques"),
            SPLIT_ARM_TORQUES,
        )
    };
    let plots = split(
        "column",
        split("row", json!("Plot!error"), json!("Plot!load"), 50),
        torques,
        SPLIT_TOP,
    );
    json!({
        "configById": panels,
        "globalVariables": {},
        "userNodes": {},
        "playbackConfig": { "speed": 1 },
        "layout": split("row", json!("3D!robot"), plots, SPLIT_3D)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The committed layout is this module's Scout layout: `cooparm layout`
    /// writes it (README, Commands).
    #[test]
    fn the_committed_layout_is_the_scouts() {
        let text = include_str!("../../../docs/foxglove-layout.json");
        let committed: Value = serde_json::from_str(text).expect("docs/foxglove-layout.json");
        let robot = Robot::scout();
        let root = scout_dyn::root_link(scout_dyn::SCOUT_URDF).expect("the Scout's URDF");
        assert_eq!(root, "base_link");
        assert_eq!(foxglove_layout(&robot, &root), committed);
    }

    #[test]
    fn panels_side_by_side_share_the_row_equally() {
        let ids: Vec<String> = ["a", "b", "c"].iter().map(|s| s.to_string()).collect();
        assert_eq!(
            row_of(&ids),
            split(
                "row",
                json!("a"),
                split("row", json!("b"), json!("c"), 50),
                33
            )
        );
        assert_eq!(row_of(&ids[..1]), json!("a"));
    }
}
