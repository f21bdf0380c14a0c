//! The drive adaptor's real-time step ([`TorqueController::torques`] of
//! [`PathController`]) allocates nothing once the adaptor exists and has
//! taken its first step (the controller's workspaces are made then; the
//! path's reference and the per-step log are made for the whole run by
//! `PathController::new`):
//! a counting global allocator watches every further step of a whole run,
//! through the homing move and the whole Z path. A step past the run is
//! refused, not recorded into a grown log.
#![allow(clippy::unwrap_used, clippy::indexing_slicing, missing_docs)]

use dlcc::scenario::{ControllerKind, Scenario};
use dlcc::Config;
use due_link::drive_loop::TorqueController;
use path_drive::{
    DriveOptions, Estimator, PathController, PathDriveError, SdreWeights, DEFAULT_SDRE_POLE_PERIOD,
    HOMING_TIME,
};

#[global_allocator]
static ALLOC: test_support::CountingAlloc = test_support::CountingAlloc;

/// Where the arms rest before the homing move: off the path's start on
/// every joint, so the homing move moves them.
const HOME_OFFSET: [f64; 6] = [0.1, 0.15, -0.15, -0.1, 0.15, -0.15];

/// Allocations over the steps of a whole run after the first, and the
/// result of one step more.
fn allocations_per_run(scenario: &Scenario, mut ctrl: PathController, rate: f64) -> usize {
    let steps = ctrl.capacity();
    // The measured angles and speeds of every step, made before watching:
    // the homing move's start, then the path's reference slightly off.
    let start = scenario
        .scout_reference("the Scout's reference")
        .expect("the Scout")
        .at(0.0)
        .unwrap()
        .q;
    let path_end = scenario
        .scout_reference("the Scout's reference")
        .expect("the Scout")
        .path()
        .duration();
    let inputs: Vec<(f64, [f64; 6], [f64; 6])> = (0..steps)
        .map(|k| {
            let t = k as f64 / rate;
            if t < HOMING_TIME {
                let q =
                    std::array::from_fn(|j| start[j] + HOME_OFFSET[j] * (1.0 - t / HOMING_TIME));
                (t, q, [0.0; 6])
            } else {
                let r = scenario
                    .scout_reference("the Scout's reference")
                    .expect("the Scout")
                    .at((t - HOMING_TIME).min(path_end))
                    .unwrap();
                let q = std::array::from_fn(|j| r.q[j] + 1e-3 * (j as f64 - 2.5));
                let qd = std::array::from_fn(|j| r.qd[j] - 2e-3);
                (t, q, qd)
            }
        })
        .collect();
    let mut out = [0.0; 6];
    let (t0, q0, qd0) = inputs[0];
    ctrl.torques(t0, &q0, &qd0, &mut out).unwrap();
    let n = test_support::allocations_in(|| {
        for (t, q, qd) in &inputs[1..] {
            ctrl.torques(*t, q, qd, &mut out).unwrap();
        }
    });
    assert!(out.iter().all(|v| v.is_finite()), "{out:?}");
    assert_eq!(ctrl.log().len(), steps);
    // One step more than the run takes: refused, the log as it was.
    let (t, q, qd) = inputs[steps - 1];
    match ctrl.torques(t + 1.0 / rate, &q, &qd, &mut out) {
        Err(PathDriveError::StepsBeyondRun {
            steps: asked,
            capacity,
        }) => {
            assert_eq!(asked, steps + 1);
            assert_eq!(capacity, steps);
        }
        other => panic!("a step past the run gave {other:?}"),
    }
    assert_eq!(ctrl.log().len(), steps);
    n
}

#[test]
fn the_adaptors_real_time_step_does_not_allocate() {
    let scenario = Scenario::new(&Config::default()).unwrap();
    let mut failures = Vec::new();
    for rate in [200.0, 1000.0] {
        let rate_limited = SdreWeights::RateLimited {
            pole_period: DEFAULT_SDRE_POLE_PERIOD,
        };
        let cases = [
            ("osmc, observer", ControllerKind::Osmc, Estimator::default()),
            ("osmc, measured", ControllerKind::Osmc, Estimator::Measured),
            ("sdre, observer", ControllerKind::Sdre, Estimator::default()),
        ];
        for (name, kind, estimator) in cases {
            let options = DriveOptions {
                rate_hz: rate,
                estimator,
                sdre_weights: rate_limited,
                ..DriveOptions::default()
            };
            let ctrl = PathController::new(&scenario, kind, &options).unwrap();
            // The whole run: homing move and path, one step per period.
            assert!(ctrl.capacity() as f64 >= ctrl.duration() * rate);
            let steps = ctrl.capacity();
            let n = allocations_per_run(&scenario, ctrl, rate);
            eprintln!(
                "{name} at {rate} Hz: {n} allocations in {} steps",
                steps - 1
            );
            if n != 0 {
                failures.push(format!("{name} at {rate} Hz: {n}"));
            }
        }
    }
    assert!(failures.is_empty(), "allocating steps: {failures:?}");
}
