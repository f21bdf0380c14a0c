//! The discrete-time design (`Design::Discrete`) on dynamic sizes: on two
//! Pandas (2 x 7 joints, 28 states) the control steps allocate nothing
//! once the workspaces exist (counting allocator), for OSMC and the SDRE
//! baseline: the zero-order hold of the SDC pair, the DARE problem's new
//! pair and the warm-started DARE with its certificate all run in
//! preallocated workspaces. The first step solves the DARE cold; the
//! second is the first warm start, whose Newton steps meet the arms'
//! blocks for the first time and make their Stein solvers; the steps
//! after those two are counted.
#![allow(clippy::unwrap_used)]

use osmc::{
    Controller, Design, DynOsmc, DynReference, DynSdre, DynSettings, DynState, DynStepOutput,
    Horizon,
};
use test_support::robots;

#[global_allocator]
static ALLOC: test_support::CountingAlloc = test_support::CountingAlloc;

/// A smooth reference about `q0` (each joint on its own phase).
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
fn discrete_design_steps_on_two_pandas_do_not_allocate() {
    let robot = robots::two_pandas();
    let q0 = robots::two_pandas_q0();
    let layout = robot.layout();
    let period = 1e-3;
    let settings = DynSettings {
        design: Design::Discrete { period },
        horizon: Horizon::Steady,
        payload_mass: 0.5,
        ..DynSettings::for_layout(&layout)
    };
    let cases: Vec<(&str, Box<dyn Controller<_, DynStepOutput>>)> = vec![
        (
            "osmc",
            Box::new(DynOsmc::new(robot.clone(), &settings).unwrap()),
        ),
        (
            "sdre",
            Box::new(DynSdre::new(robot.clone(), &settings).unwrap()),
        ),
    ];
    let steps = 32;
    let inputs: Vec<(f64, DynState, DynReference)> = (0..=steps)
        .map(|k| {
            let t = k as f64 * period;
            let r = reference(&q0, t);
            let x = DynState {
                q: r.q.add_scalar(1e-3),
                qd: r.qd.add_scalar(-2e-3),
            };
            (t, x, r)
        })
        .collect();
    let mut failures = Vec::new();
    for (name, mut ctrl) in cases {
        let mut out = DynStepOutput::new(&layout);
        for (t, x, r) in &inputs[..2] {
            ctrl.step(*t, x, r, &mut out).unwrap();
        }
        let count = test_support::allocations_in(|| {
            for (t, x, r) in &inputs[2..] {
                ctrl.step(*t, x, r, &mut out).unwrap();
            }
        });
        assert!(out.torque.iter().all(|u| u.is_finite()), "{name}: torque");
        assert_eq!(out.torque.len(), layout.inputs());
        eprintln!(
            "two_pandas/{name} discrete: {count} allocations in {} steps",
            steps - 1
        );
        if count != 0 {
            failures.push(format!("{name}: {count}"));
        }
    }
    assert!(
        failures.is_empty(),
        "allocating discrete steps: {failures:?}"
    );
}
