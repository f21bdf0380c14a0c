//! A scenario of a robot other than the Scout, built from its configuration
//! as `cooparm simulate` and `cooparm dlcc` build it: the two-Panda example
//! of `examples/two_pandas` (2 x 7 joints carrying a box) runs the
//! resolved-rate reference and the dynamic-size controllers; what only the
//! Scout runs is a typed error naming the robot's layout.

use std::path::PathBuf;

use dlcc::motion::Motion;
use dlcc::scenario::{ControllerKind, Scenario};
use dlcc::simulate::{Timing, TimingKind};
use dlcc::{Config, DlccError, ReferenceSource};

fn example(name: &str) -> Config {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join(format!("../../examples/{name}/config.toml"));
    Config::load(&p).expect("example configuration")
}

fn pandas() -> Scenario {
    Scenario::new(&example("two_pandas")).expect("the two-Panda example")
}

/// The largest end-effector error E(t) of eq (59) over both arms (m).
fn max_error(s: &Scenario, kind: ControllerKind, timing: Timing, mass: f64) -> f64 {
    let o = s
        .simulate(kind, timing, mass, false, None)
        .expect("simulation");
    assert!(o.failure.is_none());
    o.max_error.iter().copied().fold(0.0, f64::max)
}

#[test]
fn the_two_panda_example_builds_the_resolved_rate_reference_at_its_sizes() {
    let s = pandas();
    assert!(matches!(s.motion, Motion::Any(_)));
    assert_eq!((s.settings.R.nrows(), s.settings.Q.nrows()), (14, 28));
    assert_eq!(s.settings.eta.len(), 14);
    assert_eq!(s.settings.load_weights.len(), 2);
    assert_eq!(s.settings.load_weights[0].nrows(), 7);
    // The hands start where the path and the grips put them.
    let robot = s.motion.robot();
    let mut data = robot.data();
    let mut r = osmc::DynReference::zeros(robot.dof());
    s.motion
        .reference_into(0.0, &mut data, &mut r)
        .expect("t = 0");
    let mut targets = [nalgebra::Vector3::zeros(); 2];
    s.motion
        .targets_into(0.0, &mut data, &mut targets)
        .expect("targets");
    for (e, target) in targets.iter().enumerate() {
        let p = robot
            .forward_kinematics(r.q.as_slice(), e)
            .expect("FK")
            .translation;
        assert!((p - target).norm() < 1e-6, "{e}: {p} vs {target}");
    }
}

#[test]
fn what_only_the_scout_runs_is_an_error_naming_the_layout() {
    let s = pandas();
    let scout_only = |e: DlccError| match e {
        DlccError::ScoutOnly { what, layout } => (what, layout),
        other => panic!("{other:?}"),
    };
    let (what, layout) = scout_only(s.scout_reference("the drive loop").expect_err("Pandas"));
    assert_eq!(
        (what.as_str(), layout.as_str()),
        ("the drive loop", "2 arms of 7 joints")
    );
    let e = s.scout_settings("the drive loop").expect_err("Pandas");
    assert!(
        e.to_string().contains("this robot has 2 arms of 7 joints"),
        "{e}"
    );
    assert!(matches!(
        s.controller(ControllerKind::Osmc, 0.0),
        Err(DlccError::ScoutOnly { .. })
    ));
    assert!(matches!(
        dlcc::stepper::Stepper::new(&s, ControllerKind::Osmc, 0.0),
        Err(DlccError::ScoutOnly { .. })
    ));
    // The Scout's own scenario has them.
    let scout = Scenario::new(&Config::default()).expect("the Scout");
    assert!(matches!(scout.motion, Motion::Scout(_)));
    assert!(scout.scout_reference("the drive loop").is_ok());
    assert!(scout.scout_settings("the drive loop").is_ok());
}

#[test]
fn per_joint_lists_of_another_length_are_errors_naming_the_key() {
    let mut c = example("two_pandas");
    c.controller.r = vec![0.01; 6];
    let e = Scenario::new(&c).expect_err("six weights for fourteen joints");
    let text = e.to_string();
    assert!(
        text.contains("controller.r must be 1 value") && text.contains("14 values"),
        "{text}"
    );
    // The Scout refuses the Pandas' length.
    let mut c = Config::default();
    c.controller.eta = vec![0.1; 14];
    let e = Scenario::new(&c).expect_err("fourteen rates for six joints");
    assert!(
        e.to_string().contains("controller.eta must be 1 value"),
        "{e}"
    );
    assert!(e.to_string().contains("6 values"), "{e}");
}

/// OSMC and SDRE carry nothing along the example's path within 1 cm (the
/// SDRE in the continuous loop: its continuous-time gain is unstable under
/// the sampled loop's hold, as on the Scout, where the discrete design is
/// the remedy).
#[test]
fn osmc_and_sdre_track_the_two_panda_path_within_a_centimetre() {
    let s = pandas();
    let (continuous, sampled) = (
        s.timing(Some(TimingKind::Continuous)),
        s.timing(Some(TimingKind::Sampled)),
    );
    for (kind, timing) in [
        (ControllerKind::Osmc, continuous),
        (ControllerKind::Osmc, sampled),
        (ControllerKind::Sdre, continuous),
    ] {
        let e = max_error(&s, kind, timing, 0.0);
        println!("{} {}: max E {:.4} mm", kind.name(), timing.name(), e * 1e3);
        assert!(e < 0.01, "{} {}: {e} m", kind.name(), timing.name());
    }
    let mut c = example("two_pandas");
    c.controller.design = dlcc::config::DesignChoice::Discrete;
    let discrete = Scenario::new(&c).expect("discrete design");
    let e = max_error(&discrete, ControllerKind::Sdre, sampled, 0.0);
    println!("sdre sampled, discrete design: max E {:.4} mm", e * 1e3);
    assert!(e < 0.01, "discrete SDRE sampled: {e} m");
}

/// The DLCC search of the example finishes below its largest payload and
/// names the joint whose clipped torque lets the error grow, and when.
#[test]
fn the_two_panda_dlcc_search_reports_the_binding_joint() {
    let mut c = example("two_pandas");
    c.controller.which = dlcc::config::ControllerChoice::Osmc;
    c.simulation.control = dlcc::config::ControlTiming::Sampled;
    let s = Scenario::new(&c).expect("scenario");
    let results = s.dlcc(false, None, &|_| {}).expect("search");
    let [r] = results.as_slice() else {
        panic!("{} results", results.len())
    };
    let m = r.dlcc.expect("a payload passes");
    assert!(!r.reached_max && m > 1.0 && m < c.dlcc.max_payload, "{m}");
    let f = r.failure.as_ref().expect("a binding limit");
    println!("DLCC {m:.3} kg: {}", f.message);
    assert!(f.t > 0.0 && f.t <= s.motion.duration());
    assert!(
        f.message.contains("panda_joint") && f.message.contains("clipped"),
        "{}",
        f.message
    );
    // The search is consistent around its answer.
    let passed = r.trials.iter().filter(|t| t.passed).map(|t| t.payload);
    let failed = r.trials.iter().filter(|t| !t.passed).map(|t| t.payload);
    assert_eq!(passed.fold(0.0, f64::max), m);
    assert!(failed.fold(f64::INFINITY, f64::min) > m);
}

/// Halving the plant step changes the largest end-effector error by less
/// than 1 %.
#[test]
fn the_two_panda_result_does_not_depend_on_the_plant_step() {
    let coarse = pandas();
    let mut c = example("two_pandas");
    c.simulation.plant_step *= 0.5;
    c.simulation.continuous_step *= 0.5;
    let fine = Scenario::new(&c).expect("half the step");
    for (kind, timing) in [
        (
            ControllerKind::Osmc,
            coarse.timing(Some(TimingKind::Continuous)),
        ),
        (
            ControllerKind::Sdre,
            coarse.timing(Some(TimingKind::Continuous)),
        ),
        (
            ControllerKind::Osmc,
            coarse.timing(Some(TimingKind::Sampled)),
        ),
    ] {
        let a = max_error(&coarse, kind, timing, 0.0);
        let b = max_error(&fine, kind, timing, 0.0);
        let rel = (a - b).abs() / b;
        println!(
            "{} {}: max E {a:.6e} m (h) vs {b:.6e} m (h/2): {:.3} %",
            kind.name(),
            timing.name(),
            rel * 100.0
        );
        assert!(
            rel < 0.01,
            "{} {}: {:.3} %",
            kind.name(),
            timing.name(),
            rel * 100.0
        );
    }
}

/// The Baxter example (2 x 7 joints on a fixed torso).
fn baxter() -> Scenario {
    Scenario::new(&example("baxter")).expect("the Baxter example")
}

/// OSMC and SDRE carry nothing along Baxter's path within 1 cm.
#[test]
fn osmc_and_sdre_track_the_baxter_path_within_a_centimetre() {
    let s = baxter();
    assert!(matches!(s.motion, Motion::Any(_)));
    for (kind, timing) in [
        (ControllerKind::Osmc, s.timing(Some(TimingKind::Sampled))),
        (ControllerKind::Sdre, s.timing(Some(TimingKind::Continuous))),
    ] {
        let e = max_error(&s, kind, timing, 0.0);
        println!(
            "baxter {} {}: max E {:.4} mm",
            kind.name(),
            timing.name(),
            e * 1e3
        );
        assert!(e < 0.01, "{} {}: {e} m", kind.name(), timing.name());
    }
}
