//! The closed-loop simulator and the DLCC search on robots other than the
//! Scout: two Pandas (2 x 7 joints, independent arms) and TIAGo dual (two
//! 7-joint arms on a shared torso lift), each along a joint-space quintic
//! built here (the object's motion from forward kinematics), with the
//! robot's own forward dynamics perturbed as the plant.
#![allow(clippy::unwrap_used)]

use dlcc::perturbed_plant::{Deviations, PerturbedPlant};
use dlcc::search::{search, SearchGrid};
use dlcc::simulate::{
    simulate, LoopController, Outcome, SimSettings, StopRule, Timing, TorqueRule,
};
use dlcc::{DlccError, ReferenceSource};
use nalgebra::{DMatrix, Vector3};
use osmc::{AnyLayout, DynOsmc, DynSettings, Horizon, Law};
use scout_dyn::{LoadSplit, Robot};
use test_support::robots;

mod common;
use common::quintic::Quintic;

#[global_allocator]
static ALLOC: test_support::CountingAlloc = test_support::CountingAlloc;

const PANDA_JOINTS: usize = 14;

/// Two Pandas moving every joint by 0.3 rad (alternating sign) from
/// `PANDA_Q0` in 2 s.
fn pandas_path() -> Quintic<PANDA_JOINTS> {
    let q0 = robots::two_pandas_q0();
    let dq: Vec<f64> = (0..PANDA_JOINTS)
        .map(|k| if k % 2 == 0 { 0.3 } else { -0.3 })
        .collect();
    Quintic::new(robots::two_pandas(), &q0, &dq, 2.0)
}

/// Table IV's weights for the layout, the exact steady gain, `mass` kg
/// assumed and split optimally.
fn settings(robot: &Robot, mass: f64) -> DynSettings {
    DynSettings {
        horizon: Horizon::Steady,
        payload_mass: mass,
        load_split: LoadSplit::Optimal,
        ..DynSettings::for_layout(&robot.layout())
    }
}

/// The Scout's default plant deviations (`[uncertainty]`): links 10 %
/// heavier, 10 % more rotational inertia, 20 % more friction.
const DEVIATIONS: Deviations = Deviations {
    mass: 0.1,
    inertia: 0.1,
    friction: 0.2,
    payload: 0.0,
};

/// Identity load weights, one per end effector.
fn weights(robot: &Robot) -> Vec<DMatrix<f64>> {
    robot
        .chains
        .iter()
        .map(|c| DMatrix::identity(c.dof(), c.dof()))
        .collect()
}

/// The plant with [`DEVIATIONS`] carrying `mass` kg split optimally.
fn plant(robot: &Robot, mass: f64) -> dlcc::Result<PerturbedPlant> {
    PerturbedPlant::new(
        robot,
        &DEVIATIONS,
        mass,
        &weights(robot),
        LoadSplit::Optimal,
    )
}

fn controller(law: Law, robot: &Robot, mass: f64) -> dlcc::Result<Box<LoopController>> {
    AnyLayout::new(law, robot.clone(), &settings(robot, mass))
        .map(|c| Box::new(c) as Box<LoopController>)
        .map_err(|e| DlccError::InvalidParameter {
            name: "controller".into(),
            requirement: "valid controller settings".into(),
            value: e.to_string(),
        })
}

fn continuous(plant_step: f64) -> SimSettings {
    SimSettings {
        plant_step,
        timing: Timing::Continuous {
            gain_period: dlcc::scenario::GAIN_PERIOD,
            jacobian_period: dlcc::scenario::JACOBIAN_PERIOD,
        },
        extra_time: 0.0,
        record_rate: None,
        stop: None,
        cancel: None,
    }
}

fn run(law: Law, path: &dyn ReferenceSource, mass: f64, settings: &SimSettings) -> Outcome {
    run_on(law, path, mass, settings, &DEVIATIONS)
}

fn run_on(
    law: Law,
    path: &dyn ReferenceSource,
    mass: f64,
    settings: &SimSettings,
    deviations: &Deviations,
) -> Outcome {
    let robot = path.robot();
    let mut c = controller(law, robot, mass).unwrap();
    let mut p =
        PerturbedPlant::new(robot, deviations, mass, &weights(robot), LoadSplit::Optimal).unwrap();
    simulate(c.as_mut(), &mut p, path, settings).unwrap()
}

fn largest(v: &[f64]) -> f64 {
    v.iter().copied().fold(0.0, f64::max)
}

/// With nothing to carry, OSMC keeps both hands within 1 cm of their
/// targets (E(t) of eq 59) on the perturbed plant (the Scout's default
/// deviations: links 10 % heavier, 10 % more rotational inertia, 20 % more
/// friction), and so does the SDRE baseline on the nominal plant. The
/// SDRE has no robust term: on the perturbed plant its error, about the
/// torque error over its stiffness `R^-1 B^T K`, is larger than OSMC's.
#[test]
fn two_pandas_track_the_path_within_a_centimetre() {
    let path = pandas_path();
    let osmc = run(Law::Osmc, &path, 0.0, &continuous(2.5e-4));
    let sdre_nominal = run_on(
        Law::Sdre,
        &path,
        0.0,
        &continuous(2.5e-4),
        &Deviations::NONE,
    );
    let sdre = run(Law::Sdre, &path, 0.0, &continuous(2.5e-4));
    for (what, o) in [
        ("osmc", &osmc),
        ("sdre nominal", &sdre_nominal),
        ("sdre", &sdre),
    ] {
        eprintln!(
            "two Pandas {what}: max E {:.3} mm (arms {:?}), peak |u| {:.2} N m",
            largest(&o.max_error) * 1e3,
            o.max_error,
            o.peak_command.max()
        );
        assert_eq!(o.max_error.len(), 2);
        assert_eq!(o.peak_torque.len(), PANDA_JOINTS);
        assert!(o.failure.is_none());
        assert!((o.simulated_time - 2.0).abs() < 1e-9);
        assert!(largest(&o.max_error) > 0.0);
    }
    assert!(largest(&osmc.max_error) < 0.01);
    assert!(largest(&sdre_nominal.max_error) < 0.01);
    assert!(largest(&sdre.max_error) > largest(&osmc.max_error));
}

/// Halving the plant step changes the largest end-effector error by less
/// than 1 % (a 2 kg payload, both controllers, the continuous loop).
#[test]
fn two_pandas_do_not_depend_on_the_plant_step() {
    let path = pandas_path();
    for law in [Law::Osmc, Law::Sdre] {
        let a = largest(&run(law, &path, 2.0, &continuous(2.5e-4)).max_error);
        let b = largest(&run(law, &path, 2.0, &continuous(1.25e-4)).max_error);
        let rel = (a - b).abs() / b;
        eprintln!(
            "two Pandas {law:?}: max E {a:.6e} m (h) vs {b:.6e} m (h/2): {:.4} %",
            rel * 100.0
        );
        assert!(rel < 0.01, "{law:?}: {:.3} % change", rel * 100.0);
    }
}

/// The DLCC search on two Pandas finishes and reports the limit that binds
/// at the smallest failing payload; the trial just below it passes.
#[test]
fn the_dlcc_search_on_two_pandas_reports_a_binding_limit() {
    let path = pandas_path();
    let robot = path.robot().clone();
    let make = |m: f64| controller(Law::Osmc, &robot, m);
    let carry = |m: f64| plant(&robot, m);
    let grid = SearchGrid {
        start: 0.0,
        step: 10.0,
        refinement: 1.0,
        max: 200.0,
    };
    let settings = SimSettings {
        stop: Some(StopRule {
            error_tolerance: 0.01,
            torque: TorqueRule::Envelope,
        }),
        ..continuous(5e-4)
    };
    let result = search(&make, &carry, &path, &grid, &settings, &|_| {}).unwrap();
    eprintln!(
        "two Pandas OSMC DLCC {:?} kg after {} trials: {:?}",
        result.dlcc,
        result.trials.len(),
        result.failure
    );
    let dlcc = result.dlcc.expect("the empty arms pass");
    assert!(!result.reached_max, "nothing failed up to {} kg", grid.max);
    let failure = result.failure.expect("a binding limit");
    assert!(!failure.place.is_empty() && !failure.message.is_empty());
    let fail = result.first_fail.as_ref().unwrap().payload;
    assert!(fail > dlcc && fail - dlcc <= grid.refinement + 1e-9);
    // The place is a joint or an end effector of the robot.
    let names = robot.joint_names();
    assert!(
        names.contains(&failure.place.as_str())
            || robot.chains.iter().any(|c| c.end_effector == failure.place),
        "{}",
        failure.place
    );
}

/// TIAGo dual's arms share the torso lift: the closed loop runs with the
/// Riccati problem solved coupled (one subsystem) and tracks the path.
#[test]
fn a_shared_torso_runs_in_closed_loop_with_a_coupled_riccati_problem() {
    let robot = robots::tiago();
    assert!(robot.layout().shared_joints);
    let (q0, dq) = tiago_motion(&robot, 0.1);
    let path = Quintic::<TIAGO_JOINTS>::new(robot.clone(), &q0, &dq, 1.0);
    let mut osmc = DynOsmc::new(
        robot.clone(),
        &DynSettings {
            load_split: LoadSplit::Equal,
            ..settings(&robot, 0.0)
        },
    )
    .unwrap();
    let mut p =
        PerturbedPlant::new(&robot, &DEVIATIONS, 0.0, &weights(&robot), LoadSplit::Equal).unwrap();
    let o = simulate(&mut osmc, &mut p, &path, &continuous(2.5e-4)).unwrap();
    let e = largest(&o.max_error);
    eprintln!(
        "TIAGo dual OSMC: max E {:.3} mm, first clip {:?}, saturated {} s, peak command {:.3?}",
        e * 1e3,
        o.first_clip,
        o.saturated_time,
        o.peak_command.as_slice()
    );
    assert_eq!(osmc.riccati_subsystems(), 1);
    assert!(e < 0.01, "E = {e} m");
}

const TIAGO_JOINTS: usize = 15;

/// TIAGo's start posture (away from the joint limits) and a motion that
/// moves each arm joint by `amplitude` rad (alternating sign) and the slow
/// torso lift (0.07 m/s at most) by a tenth of it in metres.
fn tiago_motion(robot: &Robot, amplitude: f64) -> (Vec<f64>, Vec<f64>) {
    let names = robot.joint_names();
    let q0 = (0..names.len()).map(|k| 0.2 + 0.05 * k as f64).collect();
    let dq = names
        .iter()
        .enumerate()
        .map(|(k, name)| {
            if name.contains("torso") {
                0.1 * amplitude
            } else if k % 2 == 0 {
                amplitude
            } else {
                -amplitude
            }
        })
        .collect();
    (q0, dq)
}

/// After the set-up, the loop allocates nothing per step: a run twice as
/// long allocates no more often than a short one (two Pandas and TIAGo dual, OSMC and
/// SDRE, continuous and sampled timing, no records).
#[test]
fn the_loop_allocates_nothing_per_step() {
    let tiago = robots::tiago();
    let (q0, dq) = tiago_motion(&tiago, 0.002);
    let short_t = Quintic::<TIAGO_JOINTS>::new(tiago.clone(), &q0, &dq, 0.05);
    let long_t = Quintic::<TIAGO_JOINTS>::new(tiago, &q0, &dq, 0.1);
    let pandas = robots::two_pandas();
    let q0 = robots::two_pandas_q0();
    let dq = vec![0.05; PANDA_JOINTS];
    let short_p = Quintic::<PANDA_JOINTS>::new(pandas.clone(), &q0, &dq, 0.05);
    let long_p = Quintic::<PANDA_JOINTS>::new(pandas, &q0, &dq, 0.1);
    let sampled = SimSettings {
        timing: Timing::Sampled { rate: 1000.0 },
        ..continuous(2.5e-4)
    };
    let mut failures = Vec::new();
    for (name, short, long) in [
        (
            "two_pandas",
            &short_p as &dyn ReferenceSource,
            &long_p as &dyn ReferenceSource,
        ),
        ("tiago", &short_t, &long_t),
    ] {
        for law in [Law::Osmc, Law::Sdre] {
            for settings in [continuous(2.5e-4), sampled.clone()] {
                let count = |path: &dyn ReferenceSource| {
                    let robot = path.robot();
                    let mut c = AnyLayout::new(
                        law,
                        robot.clone(),
                        &DynSettings {
                            load_split: LoadSplit::Equal,
                            ..settings_for(robot)
                        },
                    )
                    .unwrap();
                    let mut p = PerturbedPlant::new(
                        robot,
                        &DEVIATIONS,
                        0.0,
                        &weights(robot),
                        LoadSplit::Equal,
                    )
                    .unwrap();
                    test_support::allocations_in(|| {
                        simulate(&mut c, &mut p, path, &settings).unwrap();
                    })
                };
                let (a, b) = (count(short), count(long));
                eprintln!(
                    "{name}/{law:?}/{}: {a} vs {b} allocations",
                    settings.timing.name()
                );
                // Twice the steps, no more allocations. (Not always equal: a
                // step of the coupled Riccati solve may allocate once,
                // depending on the state: TIAGo's OSMC has shown 69 vs 68.)
                if b > a {
                    failures.push(format!(
                        "{name}/{law:?}/{}: {a} vs {b}",
                        settings.timing.name()
                    ));
                }
            }
        }
    }
    assert!(failures.is_empty(), "allocating loops: {failures:?}");
}

fn settings_for(robot: &Robot) -> DynSettings {
    settings(robot, 0.0)
}

/// Inputs that do not fit the robot are errors naming what is wrong.
#[test]
fn mismatched_inputs_are_errors_naming_them() {
    let path = pandas_path();
    let pandas = path.robot().clone();
    // A plant of another robot than the reference's.
    let mut c = controller(Law::Sdre, &pandas, 0.0).unwrap();
    let mut scout_plant = plant(&Robot::scout(), 0.0).unwrap();
    let e = simulate(c.as_mut(), &mut scout_plant, &path, &continuous(2.5e-4))
        .expect_err("another robot");
    assert!(e.to_string().contains("reference"), "{e}");
    // Load weights of the wrong size.
    let bad = vec![DMatrix::identity(3, 3); 2];
    let e = PerturbedPlant::new(&pandas, &Deviations::NONE, 0.0, &bad, LoadSplit::Optimal)
        .expect_err("3 x 3 weights on 7-joint arms");
    assert!(e.to_string().contains("weight"), "{e}");
    // Ropes hang from two grippers: refused on a robot of one end effector.
    let one_arm = Robot::from_urdf_str(
        &std::fs::read_to_string(test_support::robots::data_dir().join("panda.urdf")).unwrap(),
        &["panda_hand"],
    )
    .unwrap();
    let p = PerturbedPlant::new(
        &one_arm,
        &Deviations::NONE,
        0.0,
        &weights(&one_arm),
        LoadSplit::Equal,
    )
    .unwrap();
    let ropes = dlcc::rope::Ropes::new(0.3, [Vector3::zeros(); 2]).unwrap();
    let e = p.with_ropes(ropes).expect_err("one gripper");
    assert!(e.to_string().contains("payload.attachment"), "{e}");
}
