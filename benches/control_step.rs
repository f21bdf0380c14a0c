//! One full control step (dynamics + SDC + gain + law + saturation) of each
//! controller on the Scout, for each gain source. Budgets: benches/budgets.toml
//! (wall time), benches/instruction_budgets.toml (instructions).
//! (The general-form PSA, eqs 32-37 evaluated online about the first step's
//! pair, is not benched: along this trajectory its series diverges and says
//! so, `PsaDiverged`; the paper's precomputed series is the real-time form.)

mod harness;

use criterion::{criterion_group, Criterion};
use osmc::{
    Controller, GainSource, Horizon, Osmc, PsaForm, Reference, Sdre, Settings, State, StepOutput,
};
use scout_dyn::Robot;
use std::hint::black_box;

/// The Z path's start posture (Down elbow) and a posture along the path.
const Q0: [f64; 6] = [0.0, -0.32, -1.37, 0.0, -0.32, -1.37];
const Q1: [f64; 6] = [0.25, -0.6, -1.1, -0.25, -0.6, -1.1];

fn state_and_reference(t: f64) -> (State, Reference) {
    let mut r = Reference::default();
    let mut s = State::default();
    for k in 0..6 {
        let a = (1.3 * t + k as f64).sin();
        r.q[k] = Q0[k] + 0.1 * a;
        r.qd[k] = 0.13 * (1.3 * t + k as f64).cos();
        r.qdd[k] = -0.169 * a;
        s.q[k] = r.q[k] + 1e-3 * (k as f64 - 2.5);
        s.qd[k] = r.qd[k] - 2e-3;
    }
    r.object_acceleration = nalgebra::Vector3::new(0.1, 0.0, -0.05);
    r.object_position = nalgebra::Vector3::new(0.05, 0.0, 0.3);
    (s, r)
}

/// Runs one controller: each iteration advances the time by 1 ms so warm
/// starts see the small changes of a real control loop. The states are
/// precomputed (5 s of the trajectory) so the timing is the controller's.
fn bench_controller(c: &mut Criterion, group: &str, name: &str, mut ctrl: Box<dyn Controller>) {
    let mut out = StepOutput::default();
    let inputs: Vec<(f64, State, Reference)> = (0..5000)
        .map(|k| {
            let t = k as f64 * 1e-3;
            let (s, r) = state_and_reference(t);
            (t, s, r)
        })
        .collect();
    // Warm up the gain source outside the timing.
    let (t0, s0, r0) = &inputs[0];
    ctrl.step(*t0, s0, r0, &mut out).expect("first step");
    let mut k = 0;
    let mut g = harness::Group::new(c, group);
    g.bench(name, || {
        k = (k + 1) % inputs.len();
        if k == 0 {
            // Back to the start of the trajectory: a new run.
            ctrl.reset();
        }
        let (t, s, r) = &inputs[k];
        ctrl.step(black_box(*t), black_box(s), black_box(r), &mut out)
            .expect("step");
        black_box(&out);
    });
    g.finish();
}

fn controllers(c: &mut Criterion) {
    let base = Settings {
        payload_mass: 0.5,
        ..Settings::default()
    };
    let series = GainSource::Psa {
        max_order: 4,
        form: PsaForm::Series {
            from: Q0.into(),
            to: Q1.into(),
        },
    };
    let with = |gain, horizon| Settings {
        gain,
        horizon,
        ..base.clone()
    };
    let scout = Robot::scout;
    let finite = base.horizon;
    let b = |s: &Settings| Box::new(Osmc::new(scout(), s).expect("osmc")) as Box<dyn Controller>;
    let d = |s: &Settings| Box::new(Sdre::new(scout(), s).expect("sdre")) as Box<dyn Controller>;
    bench_controller(
        c,
        "osmc",
        "step_exact_finite",
        b(&with(GainSource::Exact, finite)),
    );
    bench_controller(
        c,
        "osmc",
        "step_exact_steady",
        b(&with(GainSource::Exact, Horizon::Steady)),
    );
    bench_controller(
        c,
        "osmc",
        "step_psa_series",
        b(&with(series, Horizon::Steady)),
    );
    bench_controller(
        c,
        "osmc",
        "step_frozen",
        b(&with(GainSource::Frozen, Horizon::Steady)),
    );
    bench_controller(
        c,
        "sdre-controller",
        "step_exact",
        d(&with(GainSource::Exact, Horizon::Steady)),
    );
    bench_controller(
        c,
        "sdre-controller",
        "step_psa_series",
        d(&with(series, Horizon::Steady)),
    );
    bench_controller(
        c,
        "sdre-controller",
        "step_frozen",
        d(&with(GainSource::Frozen, Horizon::Steady)),
    );
}

criterion_group!(benches, controllers);
fn main() {
    harness::main(&[benches]);
}
