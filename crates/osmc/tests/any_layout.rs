//! The controller chosen by layout ([`AnyLayout`]): on the Scout its
//! fixed-size path equals the general path step by step, on two Pandas and
//! TIAGo dual it runs the dynamic-size laws, no step allocates, and inputs of
//! the wrong size are errors naming them.
#![allow(clippy::unwrap_used)]

use nalgebra::DVector;
use osmc::{
    AnyLayout, ControlError, Controller, DynReference, DynSettings, DynState, DynStepOutput,
    GainSourceOf, Horizon, Law, PsaFormOf, SdreBaseline, Sizes,
};
use scout_dyn::Robot;
use test_support::robots;
use test_support::scout::{state_and_reference, Q0, Q1};

#[global_allocator]
static ALLOC: test_support::CountingAlloc = test_support::CountingAlloc;

fn dyn_pair(t: f64) -> (DynState, DynReference) {
    let (s, r) = state_and_reference(t);
    let v = |x: &osmc::Joints| DVector::from_column_slice(x.as_slice());
    (
        DynState {
            q: v(&s.q),
            qd: v(&s.qd),
        },
        DynReference {
            q: v(&r.q),
            qd: v(&r.qd),
            qdd: v(&r.qdd),
            object_acceleration: r.object_acceleration,
            object_position: r.object_position,
            grip_forces: r.grip_forces,
        },
    )
}

/// The Scout's settings of the comparison: exact finite-horizon, exact
/// steady (full and regulator baselines), the PSA series; a 0.5 kg payload
/// split optimally.
fn scout_cases() -> Vec<(&'static str, DynSettings)> {
    let base = DynSettings {
        payload_mass: 0.5,
        load_split: scout_dyn::LoadSplit::Optimal,
        ..DynSettings::for_layout(&Robot::scout().layout())
    };
    let steady = DynSettings {
        horizon: Horizon::Steady,
        ..base.clone()
    };
    vec![
        ("exact_finite", base.clone()),
        ("exact_steady", steady.clone()),
        (
            "exact_steady_regulator",
            DynSettings {
                sdre_baseline: SdreBaseline::Regulator,
                ..steady.clone()
            },
        ),
        (
            "psa_series",
            DynSettings {
                gain: GainSourceOf::Psa {
                    max_order: 4,
                    form: PsaFormOf::Series {
                        from: DVector::from_column_slice(&Q0),
                        to: DVector::from_column_slice(&Q1),
                    },
                },
                ..steady
            },
        ),
    ]
}

fn close(a: &DVector<f64>, b: &DVector<f64>) -> f64 {
    (a - b).abs().max() / a.abs().max().max(1.0)
}

#[test]
fn on_the_scout_the_fixed_size_path_equals_the_general_path() {
    let scout = Robot::scout();
    for (name, settings) in scout_cases() {
        for law in [Law::Osmc, Law::Sdre] {
            let mut fixed = AnyLayout::new(law, scout.clone(), &settings).unwrap();
            let mut general =
                AnyLayout::with_sizes(law, scout.clone(), &settings, Sizes::Dynamic).unwrap();
            assert!(fixed.is_fixed_size() && !general.is_fixed_size());
            let (mut of, mut og) = (fixed.output(), general.output());
            for k in 0..400 {
                let t = k as f64 * 1e-3;
                let (x, r) = dyn_pair(t);
                if k % 4 == 3 {
                    fixed.step_holding_gain(t, &x, &r, &mut of).unwrap();
                    general.step_holding_gain(t, &x, &r, &mut og).unwrap();
                } else {
                    fixed.step(t, &x, &r, &mut of).unwrap();
                    general.step(t, &x, &r, &mut og).unwrap();
                }
                let what = format!("{law:?}/{name} step {k}");
                let du = close(&of.torque_unclipped, &og.torque_unclipped);
                let ds = close(&of.s, &og.s);
                assert!(
                    du <= 1e-12 && ds <= 1e-12,
                    "{what}: torque {du:e}, s {ds:e}"
                );
                assert_eq!(of.clipped, og.clipped, "{what}");
                for e in 0..2 {
                    let df = (of.load_force[e] - og.load_force[e]).abs().max();
                    assert!(
                        df <= 1e-12 * of.load_force[e].abs().max().max(1.0),
                        "{what}"
                    );
                    assert!(
                        (of.load_share[e] - og.load_share[e]).abs() <= 1e-10,
                        "{what}"
                    );
                }
            }
            // A payload of 0.5 kg reaches the output: the load shares sum to 100 %.
            assert!((of.load_share.iter().sum::<f64>() - 100.0).abs() < 1e-9);
        }
    }
}

/// A smooth joint-space reference about `q0`.
fn reference(q0: &[f64], t: f64) -> DynReference {
    let mut r = DynReference::zeros(q0.len());
    for (k, q) in q0.iter().enumerate() {
        let ph = 1.5 * t + 0.4 * k as f64;
        r.q[k] = q + 0.15 * ph.sin();
        r.qd[k] = 0.225 * ph.cos();
        r.qdd[k] = -0.3375 * ph.sin();
    }
    r
}

#[test]
fn other_layouts_run_dynamic_sizes_without_allocating() {
    let tiago = robots::tiago();
    let tiago_q0: Vec<f64> = (0..tiago.dof()).map(|k| 0.2 + 0.05 * k as f64).collect();
    let scout = Robot::scout();
    for (robot_name, robot, q0) in [
        ("scout", scout, Q0.to_vec()),
        ("two_pandas", robots::two_pandas(), robots::two_pandas_q0()),
        ("tiago", tiago, tiago_q0),
    ] {
        let layout = robot.layout();
        let settings = DynSettings {
            horizon: Horizon::Steady,
            ..DynSettings::for_layout(&layout)
        };
        for law in [Law::Osmc, Law::Sdre] {
            let mut c = AnyLayout::new(law, robot.clone(), &settings).unwrap();
            assert_eq!(c.is_fixed_size(), robot_name == "scout");
            let mut out = c.output();
            let inputs: Vec<(f64, DynState, DynReference)> = (0..=20)
                .map(|k| {
                    let t = k as f64 * 1e-3;
                    let r = reference(&q0, t);
                    let x = DynState {
                        q: r.q.add_scalar(1e-3),
                        qd: r.qd.clone(),
                    };
                    (t, x, r)
                })
                .collect();
            let (t0, x0, r0) = &inputs[0];
            c.step(*t0, x0, r0, &mut out).unwrap();
            let count = test_support::allocations_in(|| {
                for (t, x, r) in &inputs[1..] {
                    c.step(*t, x, r, &mut out).unwrap();
                    c.step_holding_gain(*t, x, r, &mut out).unwrap();
                }
            });
            assert_eq!(count, 0, "{robot_name}/{law:?}: {count} allocations");
            assert!(out.torque.iter().all(|u| u.is_finite()));
            assert_eq!(out.torque.len(), layout.inputs());
        }
    }
}

#[test]
fn wrong_sizes_are_errors_naming_them() {
    let scout = Robot::scout();
    let settings = DynSettings::for_layout(&scout.layout());
    let mut c = AnyLayout::new(Law::Osmc, scout.clone(), &settings).unwrap();
    let mut out = c.output();
    let (x, r) = dyn_pair(0.0);
    let short = DynState::zeros(5);
    assert_eq!(
        c.step(0.0, &short, &r, &mut out),
        Err(ControlError::Dimension {
            name: "state.q",
            expected: 6,
            found: 5
        })
    );
    let mut pandas_out = DynStepOutput::new(&robots::two_pandas().layout());
    assert_eq!(
        c.step(0.0, &x, &r, &mut pandas_out),
        Err(ControlError::Dimension {
            name: "output torque",
            expected: 6,
            found: 14
        })
    );
    // Settings of another layout are refused before any controller is made.
    let pandas = DynSettings::for_layout(&robots::two_pandas().layout());
    assert!(matches!(
        AnyLayout::new(Law::Sdre, scout, &pandas),
        Err(ControlError::Dimension { .. })
    ));
    c.step(0.0, &x, &r, &mut out).unwrap();
}
