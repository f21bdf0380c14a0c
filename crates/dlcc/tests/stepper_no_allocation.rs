//! [`dlcc::stepper::Stepper::step`], the Rust side of the Python controller
//! objects' `step`, allocates nothing once the controller has taken its
//! first step: a counting global allocator watches every further step of
//! the whole Z path (and a second past its end) for both controllers, with
//! the measured state slightly off the reference.
#![allow(clippy::unwrap_used, clippy::indexing_slicing, missing_docs)]

use dlcc::scenario::{ControllerKind, Scenario};
use dlcc::stepper::Stepper;
use dlcc::Config;
use osmc::State;

#[global_allocator]
static ALLOC: test_support::CountingAlloc = test_support::CountingAlloc;

fn allocations(kind: ControllerKind) -> usize {
    let scenario = Scenario::new(&Config::default()).unwrap();
    let mut stepper = Stepper::new(&scenario, kind, 0.5).unwrap();
    let end = scenario
        .scout_reference("the Scout's reference")
        .expect("the Scout")
        .path()
        .duration()
        + 1.0;
    let rate = 1000.0;
    let states: Vec<(f64, State)> = (0..=(end * rate) as usize)
        .map(|k| {
            let t = k as f64 / rate;
            let r = dlcc::stepper::reference_at(
                scenario
                    .scout_reference("the Scout's reference")
                    .expect("the Scout"),
                t,
                &mut scenario.robot.data(),
            )
            .unwrap();
            let mut x = State { q: r.q, qd: r.qd };
            x.q.iter_mut().for_each(|q| *q += 1e-3);
            (t, x)
        })
        .collect();
    stepper.step(states[0].0, &states[0].1).unwrap();
    test_support::allocations_in(|| {
        for (t, x) in &states[1..] {
            stepper.step(*t, x).unwrap();
        }
    })
}

#[test]
fn osmc_steps_allocate_nothing() {
    assert_eq!(allocations(ControllerKind::Osmc), 0);
}

#[test]
fn sdre_steps_allocate_nothing() {
    assert_eq!(allocations(ControllerKind::Sdre), 0);
}

/// The trial predicate that judges an outside plant's steps
/// ([`dlcc::trial::TrialMonitor::observe`]) allocates nothing while the
/// trial passes, clipped or not.
#[test]
fn trial_monitor_observations_allocate_nothing() {
    use dlcc::trial::{TrialMonitor, TrialSample};
    let scenario = Scenario::new(&Config::default()).unwrap();
    let mut monitor = TrialMonitor::new(scenario.stop_rule()).unwrap();
    let (errors, unclipped, lower, upper) = ([1e-3, 2e-3], [0.5; 6], [-1.0; 6], [1.0; 6]);
    let samples: Vec<TrialSample> = (0..1000u32)
        .map(|k| TrialSample {
            t: f64::from(k) * 1e-3,
            dt: 1e-3,
            error_norm: &errors,
            clipped: u64::from(k % 3),
            torque_unclipped: &unclipped,
            torque_min: &lower,
            torque_max: &upper,
        })
        .collect();
    let n = test_support::allocations_in(|| {
        for s in &samples {
            assert!(monitor.observe(s).is_none());
        }
    });
    assert_eq!(n, 0);
    assert!(monitor.saturated_time() > 0.0);
}
