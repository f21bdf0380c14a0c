//! One test per input the loader must refuse, each asserting its error, plus
//! a closed-form check that an inertial's origin rotation is applied.

use scout_dyn::{ModelError, Robot};

const INERTIAL: &str = r#"<inertial><origin xyz="0.1 0 0" rpy="0 0 0"/><mass value="1"/>
  <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/></inertial>"#;

fn one_joint(joint_type: &str, extra_link: &str) -> String {
    format!(
        r#"<robot name="t"><link name="base"/><link name="l1">{INERTIAL}</link>{extra_link}
        <joint name="j1" type="{joint_type}"><parent link="base"/><child link="l1"/>
        <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#
    )
}

fn link_with(inertial: &str) -> String {
    format!(
        r#"<robot name="t"><link name="base"/><link name="l1">{inertial}</link>
        <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
        <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#
    )
}

fn err(urdf: &str, ees: &[&str]) -> ModelError {
    match Robot::from_urdf_str(urdf, ees) {
        Ok(_) => panic!("the loader accepted an invalid URDF:\n{urdf}"),
        Err(e) => e,
    }
}

#[test]
fn valid_baseline_loads() {
    let r = Robot::from_urdf_str(&one_joint("revolute", ""), &["l1"]).expect("valid");
    assert_eq!(r.dof(), 1);
}

#[test]
fn floating_joint() {
    assert!(matches!(err(&one_joint("floating", ""), &["l1"]),
        ModelError::UnsupportedJoint { joint, kind } if joint == "j1" && kind == "floating"));
}

#[test]
fn planar_joint() {
    assert!(matches!(err(&one_joint("planar", ""), &["l1"]),
        ModelError::UnsupportedJoint { joint, kind } if joint == "j1" && kind == "planar"));
}

#[test]
fn kinematic_loop_child_of_two_joints() {
    let urdf = format!(
        r#"<robot name="t"><link name="base"/><link name="a">{INERTIAL}</link><link name="b">{INERTIAL}</link>
        <joint name="j1" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/>
          <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
        <joint name="j2" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
          <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
        <joint name="j3" type="revolute"><parent link="base"/><child link="b"/><axis xyz="0 0 1"/>
          <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#
    );
    assert!(matches!(err(&urdf, &["b"]), ModelError::KinematicLoop { link, .. } if link == "b"));
}

#[test]
fn kinematic_loop_cycle_without_root() {
    let urdf = format!(
        r#"<robot name="t"><link name="base"/><link name="a">{INERTIAL}</link><link name="b">{INERTIAL}</link>
        <link name="c">{INERTIAL}</link>
        <joint name="j0" type="revolute"><parent link="base"/><child link="c"/><axis xyz="0 0 1"/>
          <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
        <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
          <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
        <joint name="j2" type="revolute"><parent link="b"/><child link="a"/><axis xyz="0 0 1"/>
          <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#
    );
    assert!(matches!(
        err(&urdf, &["c"]),
        ModelError::KinematicLoop { .. }
    ));
}

#[test]
fn missing_parent_link() {
    let urdf = one_joint("revolute", "")
        .replace(r#"<parent link="base"/>"#, r#"<parent link="nowhere"/>"#);
    assert!(matches!(err(&urdf, &["l1"]),
        ModelError::MissingParentLink { joint, link } if joint == "j1" && link == "nowhere"));
}

#[test]
fn missing_child_link() {
    let urdf =
        one_joint("revolute", "").replace(r#"<child link="l1"/>"#, r#"<child link="ghost"/>"#);
    assert!(
        matches!(err(&urdf, &[]), ModelError::MissingChildLink { link, .. } if link == "ghost")
    );
}

#[test]
fn zero_mass_moving_body() {
    let e = err(&link_with(""), &["l1"]);
    assert!(
        matches!(&e, ModelError::MasslessBody { joint, link } if joint == "j1" && link == "l1")
    );
    assert!(e.to_string().contains("'j1'") && e.to_string().contains("'l1'"));
}

#[test]
fn zero_mass_with_inertia() {
    let urdf = link_with(&INERTIAL.replace(r#"<mass value="1"/>"#, r#"<mass value="0"/>"#));
    let e = err(&urdf, &["l1"]);
    assert!(matches!(&e, ModelError::MasslessInertia { link } if link == "l1"));
    assert!(e.to_string().contains("'l1'"));
}

#[test]
fn negative_mass() {
    let urdf = link_with(&INERTIAL.replace(r#"<mass value="1"/>"#, r#"<mass value="-0.5"/>"#));
    assert!(matches!(err(&urdf, &["l1"]),
        ModelError::NonPositiveMass { link, mass } if link == "l1" && mass == -0.5));
}

#[test]
fn inertia_not_positive_definite() {
    // Symmetric but indefinite (ixy larger than the diagonal allows).
    let urdf = link_with(&INERTIAL.replace(r#"ixy="0""#, r#"ixy="0.05""#));
    assert!(matches!(err(&urdf, &["l1"]),
        ModelError::InertiaNotPositiveDefinite { link, min_eigenvalue } if link == "l1" && min_eigenvalue < 0.0));
    assert!(err(&urdf, &["l1"]).to_string().contains("'l1'"));
    // Positive semi-definite but no rigid body: 0.02 > 0.01 + 0.
    let zero = link_with(&INERTIAL.replace(r#"izz="0.03""#, r#"izz="0""#));
    let e = err(&zero, &["l1"]);
    assert!(
        matches!(&e, ModelError::InertiaTriangleInequality { link, .. } if link == "link 'l1'")
    );
    assert!(e.to_string().contains("'l1'"));
}

#[test]
fn zero_axis() {
    let urdf =
        one_joint("revolute", "").replace(r#"<axis xyz="0 0 1"/>"#, r#"<axis xyz="0 0 0"/>"#);
    assert!(matches!(err(&urdf, &["l1"]), ModelError::ZeroAxis { joint } if joint == "j1"));
}

#[test]
fn other_refusals() {
    // Not XML.
    assert!(matches!(err("<robot", &[]), ModelError::UrdfParse(_)));
    // Unknown end effector.
    assert!(
        matches!(err(&one_joint("revolute", ""), &["tool"]), ModelError::UnknownLink { link } if link == "tool")
    );
    // Two roots.
    let two_roots = one_joint("revolute", r#"<link name="floating_part"/>"#);
    assert!(matches!(
        err(&two_roots, &["l1"]),
        ModelError::RootCount { count: 2, .. }
    ));
    // A moving joint on no chain.
    assert!(matches!(
        Robot::from_urdf_str(&one_joint("revolute", ""), &["base"]),
        Err(ModelError::NoMovingJoint { .. })
    ));
    // Limits.
    let inverted =
        one_joint("revolute", "").replace(r#"lower="-1" upper="1""#, r#"lower="1" upper="-1""#);
    assert!(matches!(
        err(&inverted, &["l1"]),
        ModelError::BadLimit { .. }
    ));
    let no_effort = one_joint("revolute", "").replace(r#"effort="1""#, r#"effort="0""#);
    assert!(matches!(
        err(&no_effort, &["l1"]),
        ModelError::BadLimit { .. }
    ));
    // Non-finite numbers.
    let nan =
        one_joint("revolute", "").replace(r#"<origin xyz="0 0 0""#, r#"<origin xyz="NaN 0 0""#);
    assert!(matches!(err(&nan, &["l1"]), ModelError::NonFinite { .. }));
    // Duplicate names.
    let dup = one_joint("revolute", r#"<link name="l1"/>"#);
    assert!(matches!(
        err(&dup, &["l1"]),
        ModelError::DuplicateName { what: "link", .. }
    ));
}

#[test]
fn bad_state_arguments_are_errors() {
    let robot = Robot::scout();
    let mut data = robot.data();
    assert!(matches!(
        robot.update(&mut data, &[0.0; 5], &[0.0; 6]),
        Err(ModelError::DimensionMismatch {
            name: "q",
            expected: 6,
            found: 5
        })
    ));
    assert!(matches!(
        robot.update(&mut data, &[0.0; 6], &[f64::NAN; 6]),
        Err(ModelError::NonFinite { .. })
    ));
    assert!(matches!(
        robot.mass_matrix(&[f64::INFINITY; 6]),
        Err(ModelError::NonFinite { .. })
    ));
    let mut small = nalgebra::DMatrix::zeros(5, 6);
    robot
        .update(&mut data, &[0.0; 6], &[0.0; 6])
        .expect("update");
    assert!(matches!(
        robot.mass_matrix_into(&data, &mut small),
        Err(ModelError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        robot.jacobian(&[0.0; 6], 2),
        Err(ModelError::NoSuchEndEffector { index: 2, count: 2 })
    ));
    let mut tau = [0.0; 6];
    assert!(matches!(
        robot.clip_torques(&mut tau, &[0.0; 3]),
        Err(ModelError::DimensionMismatch { .. })
    ));
}

/// One revolute joint about z, a link whose inertial frame is rotated by
/// rpy = (0, pi/2, 0) with principal moments (a, b, c) = (0.01, 0.02, 0.03):
/// the rotation maps the inertial x axis onto -z, so the moment about the
/// joint axis is a + m d^2 (parallel axis, d = 0.1 m), not c + m d^2.
#[test]
fn inertial_origin_rotation_is_applied() {
    let urdf = link_with(&INERTIAL.replace(r#"rpy="0 0 0""#, r#"rpy="0 1.5707963267948966 0""#));
    let robot = Robot::from_urdf_str(&urdf, &["l1"]).expect("valid");
    let m = robot.mass_matrix(&[0.3]).expect("M");
    let expected = 0.01 + 1.0 * 0.1 * 0.1;
    assert!(
        (m[(0, 0)] - expected).abs() < 1e-15,
        "M = {} expected {}",
        m[(0, 0)],
        expected
    );
    // And the off-diagonal products of inertia survive the rotation: with
    // rpy about z only, izz is unchanged, but a tilted axis sees ixy terms.
    let tilted = link_with(&INERTIAL.replace(r#"ixy="0""#, r#"ixy="0.004""#))
        .replace(r#"<axis xyz="0 0 1"/>"#, r#"<axis xyz="1 1 0"/>"#);
    let robot = Robot::from_urdf_str(&tilted, &["l1"]).expect("valid");
    let m = robot.mass_matrix(&[0.0]).expect("M");
    // u = (1, 1, 0)/sqrt2: u' I u = (ixx + iyy + 2 ixy)/2, COM (0.1,0,0) at
    // distance^2 = 0.01 - (0.1/sqrt2)^2 = 0.005 from the axis.
    let expected = (0.01 + 0.02 + 2.0 * 0.004) / 2.0 + 1.0 * 0.005;
    assert!(
        (m[(0, 0)] - expected).abs() < 1e-15,
        "M = {} expected {}",
        m[(0, 0)],
        expected
    );
}

#[test]
fn the_root_link_is_the_link_no_joint_moves() {
    assert_eq!(
        scout_dyn::root_link(&one_joint("revolute", "")).expect("one root"),
        "base"
    );
    let two_roots = one_joint("revolute", r#"<link name="floating_part"/>"#);
    assert!(matches!(
        scout_dyn::root_link(&two_roots),
        Err(ModelError::RootCount { count: 2, .. })
    ));
    assert!(matches!(
        scout_dyn::root_link("<robot"),
        Err(ModelError::UrdfParse(_))
    ));
}
