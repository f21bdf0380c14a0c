//! One full control step (dynamics, SDC, gain, law, saturation) of the
//! dynamic-size controllers on robots other than the Scout: two Pandas side
//! by side (2 x 7 joints, 28 states, independent arms: sdre splits the
//! Riccati problem into two 14-state blocks) and TIAGo dual (2 x 7 arm
//! joints and the shared torso lift, 30 states, solved coupled), with the
//! exact finite-horizon gain (OSMC), the exact CARE (SDRE) and the
//! precomputed PSA series; and, for TIAGo, the finite-horizon Riccati gain
//! alone (`riccati_exact_finite`), the share of its OSMC step. Budgets:
//! benches/budgets.toml (wall time).

mod harness;

use criterion::{criterion_group, Criterion};
use nalgebra::DVector;
use osmc::{
    Controller, DynOsmc, DynReference, DynSdre, DynSettings, DynState, DynStepOutput, GainSourceOf,
    Horizon, PsaFormOf,
};
use scout_dyn::Robot;
use std::hint::black_box;
use test_support::robots;

/// At time `t`: a smooth reference about `q0` (joint k moves by
/// `0.1 sin(1.3 t + k)` rad) and a state a little off it.
fn state_and_reference(q0: &[f64], t: f64) -> (DynState, DynReference) {
    let n = q0.len();
    let mut r = DynReference::zeros(n);
    for k in 0..n {
        let a = (1.3 * t + k as f64).sin();
        r.q[k] = q0[k] + 0.1 * a;
        r.qd[k] = 0.13 * (1.3 * t + k as f64).cos();
        r.qdd[k] = -0.169 * a;
    }
    let x = DynState {
        q: r.q.add_scalar(1e-3),
        qd: r.qd.add_scalar(-2e-3),
    };
    (x, r)
}

/// Each iteration advances the time by 1 ms along 5 s of the trajectory.
fn bench_controller(
    c: &mut Criterion,
    group: &str,
    name: &str,
    q0: &[f64],
    mut ctrl: Box<dyn Controller<nalgebra::Dyn, DynStepOutput>>,
    mut out: DynStepOutput,
) {
    let inputs: Vec<(f64, DynState, DynReference)> = (0..5000)
        .map(|k| {
            let t = k as f64 * 1e-3;
            let (x, r) = state_and_reference(q0, t);
            (t, x, r)
        })
        .collect();
    let (t0, x0, r0) = &inputs[0];
    ctrl.step(*t0, x0, r0, &mut out).expect("first step");
    let mut k = 0;
    let mut g = harness::Group::new(c, group);
    g.bench(name, || {
        k = (k + 1) % inputs.len();
        if k == 0 {
            ctrl.reset();
        }
        let (t, x, r) = &inputs[k];
        ctrl.step(black_box(*t), black_box(x), black_box(r), &mut out)
            .expect("step");
        black_box(&out);
    });
    g.finish();
}

fn robot_cases(c: &mut Criterion, group: &str, robot: Robot, q0: Vec<f64>) {
    let layout = robot.layout();
    let finite = DynSettings::for_layout(&layout);
    let steady = DynSettings {
        horizon: Horizon::Steady,
        ..finite.clone()
    };
    let series = DynSettings {
        gain: GainSourceOf::Psa {
            max_order: 4,
            form: PsaFormOf::Series {
                from: DVector::from_vec(q0.clone()),
                to: DVector::from_vec(q0.iter().map(|q| q + 0.2).collect()),
            },
        },
        ..steady.clone()
    };
    let out = || DynStepOutput::new(&layout);
    let osmc = |s: &DynSettings| -> Box<dyn Controller<_, DynStepOutput>> {
        Box::new(DynOsmc::new(robot.clone(), s).expect("osmc"))
    };
    let sdre = |s: &DynSettings| -> Box<dyn Controller<_, DynStepOutput>> {
        Box::new(DynSdre::new(robot.clone(), s).expect("sdre"))
    };
    bench_controller(c, group, "osmc_exact_finite", &q0, osmc(&finite), out());
    bench_controller(c, group, "sdre_exact", &q0, sdre(&steady), out());
    bench_controller(c, group, "osmc_psa_series", &q0, osmc(&series), out());
    bench_controller(c, group, "sdre_psa_series", &q0, sdre(&series), out());
}

/// The finite-horizon gain alone (eqs 5, 8-12 with the warm CARE) on the
/// SDC pairs of TIAGo's OSMC steps along the trajectory.
fn riccati_share(c: &mut Criterion) {
    let robot = robots::tiago();
    let layout = robot.layout();
    let n = layout.inputs();
    let q0: Vec<f64> = (0..n).map(|k| 0.2 + 0.05 * k as f64).collect();
    let settings = DynSettings::for_layout(&layout);
    let mut ctrl = DynOsmc::new(robot, &settings).expect("osmc");
    let mut out = DynStepOutput::new(&layout);
    let pairs: Vec<(f64, nalgebra::DMatrix<f64>, nalgebra::DMatrix<f64>)> = (0..2000)
        .map(|k| {
            let t = k as f64 * 1e-3;
            let (x, r) = state_and_reference(&q0, t);
            ctrl.step(t, &x, &r, &mut out).expect("step");
            (t, ctrl.nominal().A.clone(), ctrl.nominal().S.clone())
        })
        .collect();
    let mut gain = osmc::gain::GainScheduler::<nalgebra::Dyn>::new(
        settings.gain.clone(),
        settings.horizon,
        &settings.Q,
    )
    .expect("gain");
    gain.update(pairs[0].0, &pairs[0].1, &pairs[0].2)
        .expect("first gain");
    let mut k = 0;
    let mut g = harness::Group::new(c, "tiago");
    g.bench("riccati_exact_finite", || {
        k = (k + 1) % pairs.len();
        if k == 0 {
            gain.reset();
        }
        let (t, a, s) = &pairs[k];
        gain.update(*t, a, s).expect("gain");
        black_box(&gain.K);
    });
    g.finish();
}

fn layouts(c: &mut Criterion) {
    robot_cases(
        c,
        "two_pandas",
        robots::two_pandas(),
        robots::two_pandas_q0(),
    );
    let tiago = robots::tiago();
    let n = tiago.dof();
    robot_cases(
        c,
        "tiago",
        tiago,
        (0..n).map(|k| 0.2 + 0.05 * k as f64).collect(),
    );
    riccati_share(c);
}

criterion_group!(benches, layouts);
fn main() {
    harness::main(&[benches]);
}
