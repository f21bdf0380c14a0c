//! The example configurations of `examples/` load as their READMEs describe
//! them: the robot of each `[robot]` section (arms, joints, end effectors)
//! and the carried box, so that the examples follow the configuration's keys.

use std::path::PathBuf;

use dlcc::Config;

fn example(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../../examples/{name}/config.toml"))
}

/// The inertia of a uniform `a` x `b` x `c` box of mass `m` about its centre.
fn box_inertia(m: f64, a: f64, b: f64, c: f64) -> [[f64; 3]; 3] {
    let k = m / 12.0;
    [
        [k * (b * b + c * c), 0.0, 0.0],
        [0.0, k * (a * a + c * c), 0.0],
        [0.0, 0.0, k * (a * a + b * b)],
    ]
}

fn assert_box(c: &Config) {
    assert_eq!(c.payload.mass, 1.0);
    let expected = box_inertia(1.0, 0.2, 0.3, 0.2);
    for (row, want) in c.payload.inertia.iter().zip(expected) {
        for (x, w) in row.iter().zip(want) {
            assert!((x - w).abs() < 1e-15, "{:?}", c.payload.inertia);
        }
    }
    // The grips hold the box at its side faces, 0.3 m apart.
    assert_eq!(c.path.grip_offsets[1][1] - c.path.grip_offsets[0][1], 0.3);
}

#[test]
fn the_scout_example_is_the_default_configuration() {
    let c = Config::load(example("scout")).expect("examples/scout/config.toml");
    assert_eq!(c, Config::default());
}

#[test]
fn the_two_panda_example_is_two_independent_seven_joint_arms() {
    let c = Config::load(example("two_pandas")).expect("examples/two_pandas/config.toml");
    let (robot, urdf) = c.robot.load().expect("the two Pandas");
    let layout = robot.layout();
    assert_eq!(layout.arm_count(), 2);
    assert_eq!(layout.arm_dofs(), [7, 7]);
    assert_eq!((layout.states(), layout.inputs()), (28, 14));
    assert!(!layout.shared_joints);
    let ee: Vec<&str> = robot
        .chains
        .iter()
        .map(|c| c.end_effector.as_str())
        .collect();
    assert_eq!(ee, ["right_panda_hand", "left_panda_hand"]);
    // Right arm at y = -0.5 m, left at +0.5 m: 1 m apart.
    let base_y: Vec<f64> = layout
        .arms
        .iter()
        .map(|a| robot.bodies[a.joints[0]].origin.translation.y)
        .collect();
    assert_eq!(base_y, [-0.5, 0.5]);
    assert!(urdf.contains("left_mount"));
    assert_box(&c);
}

#[test]
fn the_baxter_example_is_two_independent_seven_joint_arms() {
    let c = Config::load(example("baxter")).expect("examples/baxter/config.toml");
    let (robot, _) = c.robot.load().expect("Baxter");
    let layout = robot.layout();
    assert_eq!(layout.arm_dofs(), [7, 7]);
    assert!(!layout.shared_joints);
    assert_eq!(robot.chains[0].end_effector, "right_gripper");
    assert!(robot.locked.iter().any(|l| l.joint == "head_pan"));
    assert_box(&c);
}
