//! One full control step (dynamics + SDC + gain + law + saturation) of each
//! controller on the Scout, for each gain source. Budgets: benches/budgets.toml
//! (wall time), benches/instruction_budgets.toml (instructions).
//! (The general-form PSA, eqs 32-37 evaluated online about the first step's
//! pair, is not benched: along this trajectory its series diverges and says
//! so, `PsaDiverged`; the paper's precomputed series is the real-time form.)

mod harness;

use criterion::{criterion_group, Criterion};
use osmc::{Controller, Reference, State, StepOutput};
use std::hint::black_box;
use test_support::scout::{control_step_cases, state_and_reference};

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
    for (group, name, ctrl) in control_step_cases() {
        bench_controller(c, group, name, ctrl);
    }
}

criterion_group!(benches, controllers);
fn main() {
    harness::main(&[benches]);
}
