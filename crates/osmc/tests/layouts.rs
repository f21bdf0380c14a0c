//! The controllers for any layout: the dynamic-size path against the
//! Scout's fixed-size path, two Pandas in closed loop with their own
//! forward dynamics as the plant, TIAGo dual's coupled Riccati problem, no
//! allocation per step, and bad inputs.
#![allow(clippy::unwrap_used, non_snake_case)]

use nalgebra::{DMatrix, DVector};
use osmc::{
    ControlError, Controller, DynOsmc, DynReference, DynSdre, DynSettings, DynState, DynStepOutput,
    GainSource, GainSourceOf, Horizon, Osmc, PsaForm, PsaFormOf, Reference, Sdre, SdreBaseline,
    Settings, State, StepOutput,
};
use scout_dyn::Robot;
use test_support::robots;
use test_support::scout::{state_and_reference, Q0, Q1};

/// A fixed-size controller and its dynamic-size twin, named.
type Pair = (
    String,
    Box<dyn Controller>,
    Box<dyn Controller<nalgebra::Dyn, DynStepOutput>>,
);

#[global_allocator]
static ALLOC: test_support::CountingAlloc = test_support::CountingAlloc;

fn dyn_state(s: &State) -> DynState {
    DynState {
        q: DVector::from_column_slice(s.q.as_slice()),
        qd: DVector::from_column_slice(s.qd.as_slice()),
    }
}

fn dyn_reference(r: &Reference) -> DynReference {
    DynReference {
        q: DVector::from_column_slice(r.q.as_slice()),
        qd: DVector::from_column_slice(r.qd.as_slice()),
        qdd: DVector::from_column_slice(r.qdd.as_slice()),
        object_acceleration: r.object_acceleration,
        object_position: r.object_position,
        grip_forces: r.grip_forces,
    }
}

/// The Scout's settings for the comparison cases: exact finite-horizon
/// OSMC, the PSA series, the exact CARE (payload and optimal split on).
fn scout_cases() -> Vec<(&'static str, Settings)> {
    let base = Settings {
        payload_mass: 0.5,
        load_split: scout_dyn::LoadSplit::Optimal,
        ..Settings::default()
    };
    let series = GainSource::Psa {
        max_order: 4,
        form: PsaForm::Series {
            from: Q0.into(),
            to: Q1.into(),
        },
    };
    vec![
        ("exact_finite", base.clone()),
        (
            "psa_series",
            Settings {
                gain: series,
                horizon: Horizon::Steady,
                ..base.clone()
            },
        ),
        (
            "exact_steady",
            Settings {
                horizon: Horizon::Steady,
                ..base.clone()
            },
        ),
        (
            "exact_steady_regulator",
            Settings {
                horizon: Horizon::Steady,
                sdre_baseline: SdreBaseline::Regulator,
                ..base
            },
        ),
    ]
}

fn assert_same(what: &str, k: usize, fixed: &StepOutput, general: &DynStepOutput) {
    let scale = fixed.torque_unclipped.abs().max().max(1.0);
    for j in 0..6 {
        let du = (fixed.torque_unclipped[j] - general.torque_unclipped[j]).abs();
        let ds = (fixed.s[j] - general.s[j]).abs();
        let s_scale = fixed.s.abs().max().max(1.0);
        assert!(
            du <= 1e-12 * scale && ds <= 1e-12 * s_scale,
            "{what} step {k} joint {j}: torque {} vs {} ({du:e}), s {} vs {} ({ds:e})",
            fixed.torque_unclipped[j],
            general.torque_unclipped[j],
            fixed.s[j],
            general.s[j]
        );
    }
    assert_eq!(fixed.clipped as u64, general.clipped, "{what} step {k}");
    for e in 0..2 {
        let df = (fixed.load_force[e] - general.load_force[e]).abs().max();
        assert!(
            df <= 1e-12 * fixed.load_force[e].abs().max().max(1.0),
            "{what} step {k}"
        );
    }
}

#[test]
fn the_dynamic_path_on_the_scout_equals_the_fixed_size_path() {
    let layout = Robot::scout().layout();
    for (name, settings) in scout_cases() {
        let general = DynSettings::from(&settings);
        let pairs: Vec<Pair> = vec![
            (
                format!("osmc/{name}"),
                Box::new(Osmc::new(Robot::scout(), &settings).unwrap()),
                Box::new(DynOsmc::new(Robot::scout(), &general).unwrap()),
            ),
            (
                format!("sdre/{name}"),
                Box::new(Sdre::new(Robot::scout(), &settings).unwrap()),
                Box::new(DynSdre::new(Robot::scout(), &general).unwrap()),
            ),
        ];
        for (what, mut fixed, mut dynamic) in pairs {
            let mut out_f = StepOutput::default();
            let mut out_d = DynStepOutput::new(&layout);
            for k in 0..400 {
                let t = k as f64 * 1e-3;
                let (s, r) = state_and_reference(t);
                let (ds, dr) = (dyn_state(&s), dyn_reference(&r));
                if k % 4 == 3 {
                    fixed.step_holding_gain(t, &s, &r, &mut out_f).unwrap();
                    dynamic.step_holding_gain(t, &ds, &dr, &mut out_d).unwrap();
                } else {
                    fixed.step(t, &s, &r, &mut out_f).unwrap();
                    dynamic.step(t, &ds, &dr, &mut out_d).unwrap();
                }
                assert_same(&what, k, &out_f, &out_d);
            }
        }
    }
}

/// A smooth joint-space reference about `q0`: joint k moves by
/// `0.15 sin(w t + 0.4 k)` rad, with its derivatives.
fn reference(q0: &[f64], t: f64) -> DynReference {
    let n = q0.len();
    let mut r = DynReference::zeros(n);
    let w = 1.5;
    for k in 0..n {
        let ph = w * t + 0.4 * k as f64;
        r.q[k] = q0[k] + 0.15 * ph.sin();
        r.qd[k] = 0.15 * w * ph.cos();
        r.qdd[k] = -0.15 * w * w * ph.sin();
    }
    r
}

/// `q_ddot` of the plant (the model's own forward dynamics) under `tau`.
fn acceleration(
    robot: &Robot,
    data: &mut scout_dyn::Data,
    x: &DynState,
    tau: &DVector<f64>,
) -> DVector<f64> {
    robot.update(data, x.q.as_slice(), x.qd.as_slice()).unwrap();
    let mut qdd = DVector::zeros(robot.dof());
    robot
        .forward_dynamics(data, tau.as_slice(), qdd.as_mut_slice())
        .unwrap();
    qdd
}

/// Closed loop over `duration` s with RK4 at step `h`, the controller evaluated
/// at every stage with its gain recomputed at the first; the state starts
/// `offset` rad off the reference. Returns (initial error, largest error
/// over the last second, largest |torque| after the first half second),
/// errors in rad; asserts that no torque is clipped after the first half
/// second (the actuator envelope of eq 52 from the URDF's effort and
/// velocity limits).
fn closed_loop(
    robot: &Robot,
    controller: &mut dyn Controller<nalgebra::Dyn, DynStepOutput>,
    q0: &[f64],
    duration: f64,
    offset: f64,
    h: f64,
) -> (f64, f64, f64) {
    let n = robot.dof();
    let layout = robot.layout();
    let mut data = robot.data();
    let mut out = DynStepOutput::new(&layout);
    let r0 = reference(q0, 0.0);
    let mut x = DynState {
        q: r0.q.add_scalar(offset),
        qd: r0.qd.clone(),
    };
    let steps = (duration / h).round() as usize;
    let (mut late_err, mut max_tau, mut clipped) = (0.0f64, 0.0f64, 0u64);
    let initial = offset.abs();
    for i in 0..steps {
        let t = i as f64 * h;
        let mut f = |tt: f64, s: &DynState, update: bool, out: &mut DynStepOutput| {
            let r = reference(q0, tt);
            if update {
                controller.step(tt, s, &r, out).unwrap();
            } else {
                controller.step_holding_gain(tt, s, &r, out).unwrap();
            }
            (s.qd.clone(), acceleration(robot, &mut data, s, &out.torque))
        };
        let stage = |x: &DynState, dq: &DVector<f64>, dv: &DVector<f64>, c: f64| DynState {
            q: &x.q + dq * c,
            qd: &x.qd + dv * c,
        };
        let (k1q, k1v) = f(t, &x, true, &mut out);
        if t >= duration - 1.0 {
            late_err = late_err.max((&x.q - reference(q0, t).q).abs().max());
        }
        if t >= 0.5 {
            clipped |= out.clipped;
            max_tau = max_tau.max(out.torque_unclipped.abs().max());
        }
        let (k2q, k2v) = f(
            t + h / 2.0,
            &stage(&x, &k1q, &k1v, h / 2.0),
            false,
            &mut out,
        );
        let (k3q, k3v) = f(
            t + h / 2.0,
            &stage(&x, &k2q, &k2v, h / 2.0),
            false,
            &mut out,
        );
        let (k4q, k4v) = f(t + h, &stage(&x, &k3q, &k3v, h), false, &mut out);
        x.q += (&k1q + &k2q * 2.0 + &k3q * 2.0 + &k4q) * (h / 6.0);
        x.qd += (&k1v + &k2v * 2.0 + &k3v * 2.0 + &k4v) * (h / 6.0);
        assert!(
            x.q.iter().all(|v| v.is_finite()),
            "state diverged at t = {t}"
        );
    }
    assert_eq!(x.q.len(), n);
    assert_eq!(clipped, 0, "torques clipped after 0.5 s (mask {clipped:b})");
    (initial, late_err, max_tau)
}

#[test]
fn two_pandas_track_a_smooth_reference_with_osmc_and_sdre() {
    let robot = robots::two_pandas();
    let layout = robot.layout();
    assert_eq!(layout.arm_dofs(), vec![7, 7]);
    assert!(!layout.shared_joints && !layout.is_scout());
    assert_eq!((layout.states(), layout.inputs()), (28, 14));
    let q0 = robots::two_pandas_q0();
    let duration = 2.0;
    let osmc_settings = DynSettings {
        horizon: Horizon::Finite {
            final_time: 2.0 * duration,
            final_weight: 100.0,
        },
        ..DynSettings::for_layout(&layout)
    };
    let sdre_settings = DynSettings {
        horizon: Horizon::Steady,
        ..DynSettings::for_layout(&layout)
    };
    let mut osmc = DynOsmc::new(robot.clone(), &osmc_settings).unwrap();
    let mut sdre = DynSdre::new(robot.clone(), &sdre_settings).unwrap();
    let offset = 0.01;
    // OSMC: on the sliding surface s = B^T K x_tilde = 0 (eq 3) the
    // position error obeys q_tilde_dot = -K_22^-1 K_21 q_tilde, which the
    // correction (eq 15) reaches within milliseconds; with Table IV's
    // weights that decay is slow (rates near 1/s). The rate expected from
    // the gain at the start posture:
    let mut out = DynStepOutput::new(&layout);
    let r0 = reference(&q0, 0.0);
    let x0 = DynState {
        q: r0.q.clone(),
        qd: r0.qd.clone(),
    };
    Controller::<_, DynStepOutput>::step(&mut osmc, 0.0, &x0, &r0, &mut out).unwrap();
    let n = layout.inputs();
    let K = osmc.gain().0;
    let K21 = K.view((n, 0), (n, n)).into_owned();
    let K22 = K.view((n, n), (n, n)).into_owned();
    let surface = K22.clone().try_inverse().unwrap() * K21;
    let rate = surface
        .complex_eigenvalues()
        .iter()
        .map(|l| l.re)
        .fold(f64::INFINITY, f64::min);
    assert!(
        rate > 0.0,
        "the sliding surface is not attractive: rate {rate}"
    );
    Controller::<_, DynStepOutput>::reset(&mut osmc);
    let (initial, late, max_tau) = closed_loop(&robot, &mut osmc, &q0, duration, offset, 1e-3);
    eprintln!(
        "two Pandas osmc: initial error {initial} rad, last second {late:e} rad (surface rate {rate:.3}/s), max |u| {max_tau:.1} N m"
    );
    // The slowest rate over the last second, with room for the posture's
    // change along the path and a transient of a non-normal surface matrix.
    let expected = initial * (-rate * (duration - 1.0)).exp();
    assert!(
        late < 2.0 * expected && late < 0.5 * initial,
        "osmc: error {late:e} rad, expected about {expected:e}"
    );
    assert!(
        max_tau < 87.0,
        "osmc: torque {max_tau} N m (the Panda's largest effort limit)"
    );
    // SDRE: the closed loop A - S K (eq 6) is stiff: Q weights the speeds
    // too, so a joint of small inertia gets a speed pole near
    // sqrt(Q / R) / M_jj (thousands of rad/s at the Panda's wrists); the
    // plant step resolves the fastest pole (RK4 is stable for
    // |lambda| h < 2.78).
    Controller::<_, DynStepOutput>::step(&mut sdre, 0.0, &x0, &r0, &mut out).unwrap();
    let nominal = sdre.nominal();
    let acl = &nominal.A - &nominal.S * sdre.K();
    let poles = acl.complex_eigenvalues();
    let fastest = poles.iter().map(|l| l.norm()).fold(0.0, f64::max);
    let slowest = poles.iter().map(|l| -l.re).fold(f64::INFINITY, f64::min);
    assert!(
        slowest > 0.0,
        "the SDRE closed loop is not Hurwitz: {slowest}"
    );
    let mut h = 1e-3;
    while fastest * h > 1.0 {
        h /= 2.0;
    }
    eprintln!("two Pandas sdre: fastest closed-loop pole {fastest:.0} rad/s, plant step {h:e} s");
    Controller::<_, DynStepOutput>::reset(&mut sdre);
    let (initial, late, max_tau) = closed_loop(&robot, &mut sdre, &q0, duration, offset, h);
    eprintln!("two Pandas sdre: initial error {initial} rad, last second {late:e} rad, max |u| {max_tau:.1} N m");
    // The slowest closed-loop pole sets the decay (the speed weight makes
    // it slow, near sqrt(Q_q / Q_qdot) = 1 rad/s).
    let expected = initial * (-slowest * (duration - 1.0)).exp();
    assert!(
        late < 2.0 * expected && late < 0.5 * initial,
        "sdre: error {late:e} rad, expected about {expected:e} (slowest pole {slowest:.3}/s)"
    );
    assert!(
        max_tau < 87.0,
        "sdre: torque {max_tau} N m (the Panda's largest effort limit)"
    );
    // The Riccati problem went to sdre whole and split into the two arms.
    assert_eq!(osmc.riccati_subsystems(), 2);
    assert_eq!(sdre.riccati_subsystems(), 2);
}

#[test]
fn a_shared_torso_is_solved_as_one_coupled_riccati_problem() {
    let robot = robots::tiago();
    let layout = robot.layout();
    assert!(layout.shared_joints, "TIAGo's arms share the torso lift");
    let n = layout.inputs();
    let settings = DynSettings::for_layout(&layout);
    let mut osmc = DynOsmc::new(robot.clone(), &settings).unwrap();
    let mut sdre = DynSdre::new(
        robot.clone(),
        &DynSettings {
            horizon: Horizon::Steady,
            ..settings.clone()
        },
    )
    .unwrap();
    let q0: Vec<f64> = (0..n).map(|k| 0.2 + 0.05 * k as f64).collect();
    let mut out = DynStepOutput::new(&layout);
    for k in 0..3 {
        let t = k as f64 * 1e-3;
        let r = reference(&q0, t);
        let x = DynState {
            q: r.q.add_scalar(0.01),
            qd: r.qd.clone(),
        };
        osmc.step(t, &x, &r, &mut out).unwrap();
        assert!(out.torque.iter().all(|u| u.is_finite()));
        sdre.step(t, &x, &r, &mut out).unwrap();
        assert!(out.torque.iter().all(|u| u.is_finite()));
    }
    assert_eq!(osmc.riccati_subsystems(), 1);
    assert_eq!(sdre.riccati_subsystems(), 1);
    // The gain couples the arms through the torso: K has entries between
    // the two arms' own joints.
    let K = osmc.gain().0;
    let (left, right) = (&layout.arms[0].joints, &layout.arms[1].joints);
    let own = |j: &usize, other: &Vec<usize>| !other.contains(j);
    let cross = left
        .iter()
        .filter(|j| own(j, right))
        .flat_map(|&i| right.iter().filter(|j| own(j, left)).map(move |&j| (i, j)))
        .map(|(i, j)| K[(i, j)].abs())
        .fold(0.0, f64::max);
    assert!(cross > 0.0, "no coupling between the arms in K");
}

/// Steps after the first allocate nothing, for the dynamic-size path on
/// the Scout, two Pandas and TIAGo dual (exact finite-horizon and steady
/// gains, the PSA series and the general PSA; OSMC and SDRE).
#[test]
fn dynamic_steps_do_not_allocate() {
    let scout = Robot::scout();
    let pandas = robots::two_pandas();
    let tiago = robots::tiago();
    let mut failures = Vec::new();
    for (robot_name, robot, steps) in [
        ("scout", scout, 200),
        ("two_pandas", pandas, 100),
        ("tiago", tiago, 20),
    ] {
        let layout = robot.layout();
        let n = layout.inputs();
        let q0: Vec<f64> = if robot_name == "two_pandas" {
            robots::two_pandas_q0()
        } else if robot_name == "scout" {
            Q0.to_vec()
        } else {
            (0..n).map(|k| 0.2 + 0.05 * k as f64).collect()
        };
        let q1: Vec<f64> = q0.iter().map(|q| q + 0.2).collect();
        let base = DynSettings {
            payload_mass: if layout.shared_joints { 0.0 } else { 0.5 },
            ..DynSettings::for_layout(&layout)
        };
        let series = DynSettings {
            gain: GainSourceOf::Psa {
                max_order: 4,
                form: PsaFormOf::Series {
                    from: DVector::from_vec(q0.clone()),
                    to: DVector::from_vec(q1),
                },
            },
            horizon: Horizon::Steady,
            ..base.clone()
        };
        let steady = DynSettings {
            horizon: Horizon::Steady,
            ..base.clone()
        };
        let general = DynSettings {
            gain: GainSourceOf::Psa {
                max_order: 4,
                form: PsaFormOf::General,
            },
            ..steady.clone()
        };
        let cases: Vec<(&str, Box<dyn Controller<_, DynStepOutput>>)> = vec![
            (
                "osmc/exact_finite",
                Box::new(DynOsmc::new(robot.clone(), &base).unwrap()),
            ),
            (
                "osmc/exact_steady",
                Box::new(DynOsmc::new(robot.clone(), &steady).unwrap()),
            ),
            (
                "osmc/psa_series",
                Box::new(DynOsmc::new(robot.clone(), &series).unwrap()),
            ),
            (
                "sdre/exact",
                Box::new(DynSdre::new(robot.clone(), &steady).unwrap()),
            ),
            (
                "sdre/psa_series",
                Box::new(DynSdre::new(robot.clone(), &series).unwrap()),
            ),
            (
                "osmc/psa_general",
                Box::new(DynOsmc::new(robot.clone(), &general).unwrap()),
            ),
            (
                "sdre/psa_general",
                Box::new(DynSdre::new(robot.clone(), &general).unwrap()),
            ),
        ];
        for (name, mut ctrl) in cases {
            let mut out = DynStepOutput::new(&layout);
            let inputs: Vec<(f64, DynState, DynReference)> = (0..=steps)
                .map(|k| {
                    let t = k as f64 * 1e-3;
                    let r = reference(&q0, t);
                    let x = DynState {
                        q: r.q.add_scalar(1e-3),
                        qd: r.qd.add_scalar(-2e-3),
                    };
                    (t, x, r)
                })
                .collect();
            let (t0, x0, r0) = &inputs[0];
            ctrl.step(*t0, x0, r0, &mut out).unwrap();
            let count = test_support::allocations_in(|| {
                for (t, x, r) in &inputs[1..] {
                    ctrl.step(*t, x, r, &mut out).unwrap();
                    ctrl.step_holding_gain(*t, x, r, &mut out).unwrap();
                }
            });
            eprintln!("{robot_name}/{name}: {count} allocations in {steps} steps");
            if count != 0 {
                failures.push(format!("{robot_name}/{name}: {count}"));
            }
        }
    }
    assert!(failures.is_empty(), "allocating steps: {failures:?}");
}

#[test]
fn bad_inputs_are_typed_errors() {
    let pandas = robots::two_pandas();
    let layout = pandas.layout();
    // The fixed-size controllers refuse a robot of another shape.
    match Osmc::new(pandas.clone(), &Settings::default()) {
        Err(ControlError::Dimension { .. }) | Err(ControlError::UnsupportedModel(_)) => {}
        other => panic!("fixed-size OSMC on two Pandas: {:?}", other.map(|_| ())),
    }
    // Settings sized for another layout.
    let wrong = DynSettings::from(&Settings::default());
    match DynOsmc::new(pandas.clone(), &wrong) {
        Err(ControlError::Dimension {
            name,
            expected,
            found,
        }) => {
            assert_eq!((expected, found), (14, 6), "{name}");
        }
        other => panic!("Scout settings on two Pandas: {:?}", other.map(|_| ())),
    }
    let mut bad_q = DynSettings::for_layout(&layout);
    bad_q.Q = DMatrix::identity(27, 27);
    assert!(matches!(
        DynSdre::new(pandas.clone(), &bad_q),
        Err(ControlError::Dimension {
            name: "Q rows",
            expected: 28,
            found: 27
        })
    ));
    let mut ctrl = DynOsmc::new(pandas.clone(), &DynSettings::for_layout(&layout)).unwrap();
    let mut out = DynStepOutput::new(&layout);
    let r = reference(&robots::two_pandas_q0(), 0.0);
    // A state of the wrong length.
    let short = DynState::zeros(13);
    assert!(matches!(
        ctrl.step(0.0, &short, &r, &mut out),
        Err(ControlError::Dimension {
            name: "state.q",
            expected: 14,
            found: 13
        })
    ));
    // NaN in the state, in the reference, in the time.
    let mut x = DynState {
        q: r.q.clone(),
        qd: r.qd.clone(),
    };
    x.qd[3] = f64::NAN;
    assert!(matches!(
        ctrl.step(0.0, &x, &r, &mut out),
        Err(ControlError::NonFinite { name: "state" })
    ));
    x.qd[3] = 0.0;
    let mut r_nan = r.clone();
    r_nan.qdd[0] = f64::INFINITY;
    assert!(matches!(
        ctrl.step(0.0, &x, &r_nan, &mut out),
        Err(ControlError::NonFinite { name: "reference" })
    ));
    assert!(matches!(
        ctrl.step(f64::NAN, &x, &r, &mut out),
        Err(ControlError::NonFinite { name: "time" })
    ));
    // An output sized for another layout.
    let mut scout_out = DynStepOutput::new(&Robot::scout().layout());
    assert!(matches!(
        ctrl.step(0.0, &x, &r, &mut scout_out),
        Err(ControlError::Dimension { .. })
    ));
    // The good step still works after the errors.
    ctrl.step(0.0, &x, &r, &mut out).unwrap();
}
