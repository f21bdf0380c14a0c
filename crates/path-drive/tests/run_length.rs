//! The adaptor's per-step log is sized from the run before it starts: a run
//! longer than a run may record is refused by `PathController::new`, and a
//! loop model asked for more steps than the run takes is refused before
//! its first step.
#![allow(clippy::unwrap_used, missing_docs)]

use dlcc::limits::MAX_RECORDED_SAMPLES;
use dlcc::scenario::{ControllerKind, Scenario};
use dlcc::Config;
use due_link::calibration::Calibration;
use path_drive::{simulate_loop, DriveOptions, LoopModel, PathController, PathDriveError};

/// The default run: the 2 s homing move and the 6 s Z path
/// (docs/scenario.md).
const RUN: f64 = 8.0;

#[test]
fn a_run_of_more_steps_than_may_be_recorded_is_refused_before_it_starts() {
    let scenario = Scenario::new(&Config::default()).unwrap();
    // 8 s at 200 kHz: 1.6e6 periods, above the 1e6 a run may record.
    let rate = 2e5;
    let options = DriveOptions {
        rate_hz: rate,
        ..DriveOptions::default()
    };
    let err = PathController::new(&scenario, ControllerKind::Osmc, &options).unwrap_err();
    let text = err.to_string();
    match err {
        PathDriveError::RunTooLong {
            duration,
            rate_hz,
            steps,
            max,
        } => {
            assert_eq!(duration, RUN);
            assert_eq!(rate_hz, rate);
            assert!(steps >= RUN * rate, "{steps}");
            assert_eq!(max, MAX_RECORDED_SAMPLES);
        }
        other => panic!("a run of {} steps gave {other:?}", RUN * rate),
    }
    assert!(text.contains("MAX_RECORDED_SAMPLES"), "{text}");
    assert!(text.contains("lower the rate"), "{text}");
    // The same run at the drive loop's highest rate fits.
    let options = DriveOptions {
        rate_hz: due_link::drive_loop::MAX_RATE_HZ,
        ..DriveOptions::default()
    };
    let ctrl = PathController::new(&scenario, ControllerKind::Osmc, &options).unwrap();
    assert!(ctrl.capacity() as f64 >= RUN * due_link::drive_loop::MAX_RATE_HZ);
}

#[test]
fn a_loop_model_longer_than_the_run_is_refused_before_its_first_step() {
    let scenario = Scenario::new(&Config::default()).unwrap();
    let rate = 200.0;
    let options = DriveOptions {
        rate_hz: rate,
        ..DriveOptions::default()
    };
    let mut ctrl = PathController::new(&scenario, ControllerKind::Osmc, &options).unwrap();
    let q0: [f64; 6] = scenario
        .scout_reference("the Scout's reference")
        .expect("the Scout")
        .at(0.0)
        .unwrap()
        .q
        .into();
    let model = LoopModel::drive(rate);
    let cal = Calibration::default();
    // Twice the run's periods.
    let steps = (2.0 * RUN * rate) as usize;
    match simulate_loop(&mut ctrl, &scenario.robot, q0, &model, &cal, steps) {
        Err(PathDriveError::StepsBeyondRun {
            steps: asked,
            capacity,
        }) => {
            // The steps and the first command (one period of delay).
            assert_eq!(asked, steps + 1);
            assert_eq!(capacity, ctrl.capacity());
            assert!(capacity < asked);
        }
        other => panic!(
            "{steps} steps of a {RUN} s run gave {:?}",
            other.map(|s| s.len())
        ),
    }
    // Nothing ran.
    assert!(ctrl.log().is_empty());
    assert!(ctrl.home_from().is_none());
}
