//! Real robots for the layout tests and benches: two Franka Panda arms side by side
//! (the Panda URDF of `example-robot-data`, committed in scout-dyn's test
//! data with its licence, composed twice on a common world link) and TIAGo dual,
//! whose arms share the torso lift joint.

use scout_dyn::{ArmSpec, Robot};

/// The directory of the committed `example-robot-data` URDFs.
pub fn data_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../scout-dyn/tests/data/example-robot-data")
}

/// Two Pandas on a common world link, 1 m apart along y, hands as end
/// effectors (fingers locked): 14 joints, two independent 7-joint arms,
/// composed of the single-arm URDF ([`Robot::compose`]).
///
/// # Panics
/// When the committed Panda URDF cannot be read or loaded.
pub fn two_pandas() -> Robot {
    let panda = std::fs::read_to_string(data_dir().join("panda.urdf")).expect("panda.urdf");
    let arm = |prefix, y| ArmSpec {
        urdf: &panda,
        prefix,
        xyz: [0.0, y, 0.0],
        rpy: [0.0; 3],
        end_effector: "panda_hand",
        locked: &[],
    };
    Robot::compose("two_pandas", &[arm("l_", 0.5), arm("r_", -0.5)])
        .expect("two Pandas")
        .robot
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
