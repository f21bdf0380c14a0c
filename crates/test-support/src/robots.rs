//! Real robots for the layout tests and benches: two Franka Panda arms side by side
//! (the Panda URDF of `example-robot-data`, committed in scout-dyn's test
//! data with its licence, twice under a common world link) and TIAGo dual,
//! whose arms share the torso lift joint.

use scout_dyn::Robot;

/// The directory of the committed `example-robot-data` URDFs.
pub fn data_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../scout-dyn/tests/data/example-robot-data")
}

/// The Panda's body (links, joints) with every name prefixed by `prefix`.
///
/// # Panics
/// When the committed Panda URDF cannot be read.
fn prefixed_panda(prefix: &str) -> String {
    let text = std::fs::read_to_string(data_dir().join("panda.urdf")).expect("panda.urdf");
    let start = text.find('>').map(|i| i + 1).expect("robot tag");
    let body_start = text[start..].find("<link").expect("first link") + start;
    let end = text.rfind("</robot>").expect("closing robot tag");
    text[body_start..end]
        .replace("name=\"panda_", &format!("name=\"{prefix}panda_"))
        .replace("link=\"panda_", &format!("link=\"{prefix}panda_"))
        .replace("joint=\"panda_", &format!("joint=\"{prefix}panda_"))
}

/// Two Pandas on a common world link, 1 m apart along y, hands as end
/// effectors (fingers locked): 14 joints, two independent 7-joint arms.
///
/// # Panics
/// When the committed Panda URDF cannot be read or loaded.
pub fn two_pandas() -> Robot {
    let urdf = format!(
        r#"<?xml version="1.0"?>
<robot name="two_pandas">
  <link name="world"/>
  <joint name="left_mount" type="fixed">
    <parent link="world"/><child link="l_panda_link0"/>
    <origin xyz="0 0.5 0" rpy="0 0 0"/>
  </joint>
  <joint name="right_mount" type="fixed">
    <parent link="world"/><child link="r_panda_link0"/>
    <origin xyz="0 -0.5 0" rpy="0 0 0"/>
  </joint>
  {}
  {}
</robot>"#,
        prefixed_panda("l_"),
        prefixed_panda("r_")
    );
    Robot::from_urdf_str(&urdf, &["l_panda_hand", "r_panda_hand"]).expect("two Pandas")
}

/// A Panda posture away from the joint limits and singularities (rad).
pub const PANDA_Q0: [f64; 7] = [0.0, -0.6, 0.0, -2.2, 0.0, 1.7, 0.8];

/// The two Pandas' reference posture.
pub fn two_pandas_q0() -> Vec<f64> {
    PANDA_Q0.iter().chain(PANDA_Q0.iter()).copied().collect()
}

/// TIAGo dual with both arm tools as end effectors: the torso lift joint
/// is in both chains (a coupled layout).
///
/// # Panics
/// When the committed TIAGo URDF cannot be loaded.
pub fn tiago() -> Robot {
    Robot::from_urdf_file(
        &data_dir().join("tiago_dual.urdf"),
        &["arm_left_tool_link", "arm_right_tool_link"],
    )
    .expect("TIAGo dual")
}
