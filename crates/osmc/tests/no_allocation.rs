//! One control step of each controller, for each gain source, allocates
//! nothing once the controller exists and has taken its first step (the
//! workspaces, the warm-start history and the PSA terms are made then): a
//! counting global allocator watches 500 steps along a smooth trajectory.
#![allow(clippy::unwrap_used)]

use osmc::{Controller, Reference, State, StepOutput};
use test_support::scout::{control_step_cases, state_and_reference};

#[global_allocator]
static ALLOC: test_support::CountingAlloc = test_support::CountingAlloc;

fn allocations_per_run(mut ctrl: Box<dyn Controller>) -> usize {
    let mut out = StepOutput::default();
    let (s, r) = state_and_reference(0.0);
    ctrl.step(0.0, &s, &r, &mut out).unwrap();
    let steps: Vec<(f64, State, Reference)> = (1..=500)
        .map(|k| {
            let t = k as f64 * 1e-3;
            let (s, r) = state_and_reference(t);
            (t, s, r)
        })
        .collect();
    test_support::allocations_in(|| {
        for (t, s, r) in &steps {
            ctrl.step(*t, s, r, &mut out).unwrap();
        }
    })
}

#[test]
fn control_steps_do_not_allocate() {
    let mut failures = Vec::new();
    for (group, name, ctrl) in control_step_cases() {
        let n = allocations_per_run(ctrl);
        eprintln!("{group}/{name}: {n} allocations in 500 steps");
        if n != 0 {
            failures.push(format!("{group}/{name}: {n}"));
        }
    }
    assert!(failures.is_empty(), "allocating steps: {failures:?}");
}
