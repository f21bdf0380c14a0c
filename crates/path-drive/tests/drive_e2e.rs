//! End to end over a real pseudo-terminal: `cooparm drive`'s adaptor
//! (homing move + the whole Z path) with each controller, through the
//! drive loop, against the device emulator; compared with the in-process
//! model of the same loop (`path_drive::simulate_loop`: same plant,
//! calibration, velocity filter, one-period delay, controller and rate,
//! ideal timing) and with the desired path.
//!
//! The emulator runs in real time (it has no faster mode), so each test
//! takes the run's 8 s (2 s homing + 6 s path) plus setup; they are
//! release-only (an unoptimised build cannot keep the plant in real time)
//! and serialised (two real-time loops on two cores steal each other's CPU).
#![allow(clippy::unwrap_used, clippy::indexing_slicing, missing_docs)]

use std::sync::atomic::AtomicBool;
use std::sync::{Mutex, MutexGuard};
use std::time::{Duration, Instant};

use dlcc::scenario::{ControllerKind, Scenario};
use dlcc::Config;
use due_link::calibration::Calibration;
use due_link::drive_loop::{drive, DriveConfig, DriveError};
use due_link::emulator::{Emulator, EmulatorConfig};
use due_link::link::{Link, LinkConfig, LinkError, LossReason};
use due_link::message::Counters;
use osmc::Joints;
use path_drive::{
    simulate_loop, tracking, DriveOptions, LoopModel, PathController, PathDriveError, SdreWeights,
    Tracking, DEFAULT_SDRE_POLE_PERIOD,
};

static SERIAL: Mutex<()> = Mutex::new(());

fn serial() -> MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|p| p.into_inner())
}

/// Where the emulated arms rest before the homing move: 0.1-0.15 rad off
/// the path's start on every joint (the example `drive_loop` uses the same).
const HOME_OFFSET: [f64; 6] = [0.1, 0.15, -0.15, -0.1, 0.15, -0.15];

/// Tolerance of the emulated run's measured angles against the loop
/// model's, rad, beyond what the model's angle moves in one period either
/// side: four 1.28 mrad ADC counts, as for the PD fixture in
/// `crates/due-link/tests/e2e.rs`. The two runs share plant, controller,
/// quantisation, filter and delay and differ only in timing: over the pty
/// each command applies some 100 us after its deadline, with millisecond
/// hiccups and the odd missed period on a busy machine. Most of the run
/// that moves the angles by one or two counts; at the path's corners,
/// where the joints stop and break loose against static friction, a shift
/// in time of a fraction of a period becomes up to 9 mrad at the joint
/// speeds there (measured raw differences 5-9 mrad, both controllers, at
/// step 811, just after corner 1), hence the one-period allowance. The
/// comparison catches defects of the link and the loop (a duty mis-scaled
/// by 5 % moves the states by more than this, `crates/due-link/tests/e2e.rs`);
/// defects of the adaptor, which both runs share, are caught by the
/// tracking bounds (the finite-horizon gain ending 2 s early made the
/// error 0.3 rad, the raw measured state 34 mm). Eight counts, not four: a
/// full test-suite run (other test binaries building and running beside
/// it) saw 7.7 mrad beyond the one-period allowance at a friction stop,
/// with two missed deadlines, while the tracking stayed at 0.7 mm.
const EMULATED_VS_SIMULATED: f64 = 0.010;

/// The emulated run's largest end-effector error may exceed the loop
/// model's by at most this, m: the statement "tracks the path as in
/// simulation". Half an ADC count of quantisation in the measured angles
/// is about 0.3 mm at the arms' reach; timing at the friction stops adds
/// the rest (measured: 0.48-0.78 mm against 0.27 mm).
const TRACKING_EXCESS: f64 = 1.0e-3;

/// The same for the SDRE with the rate-limited weights, rad. Its `R` is
/// scaled up some 2e7 times to bring the fastest pole to `|p| T = 0.3`, so
/// its feedback is weak and it tracks mostly by its model feed-forward: a
/// timing difference at a friction stop is not corrected and persists
/// (measured 16.6 mrad after corner 2). The tolerance is six times the
/// OSMC one and still 10 times below what a wrong time base does.
const SDRE_EMULATED_VS_SIMULATED: f64 = 0.03;

struct Run {
    worst_dq: f64,
    emulated: Tracking,
    simulated: Tracking,
    wall: Duration,
}

/// Runs of [`run`] allowed for one clean one.
const RUNS: usize = 5;

/// [`run`] until the machine keeps the loop in real time, at most [`RUNS`]
/// times.
fn clean_run(kind: ControllerKind, options: &DriveOptions) -> Run {
    let mut why = String::new();
    for attempt in 1..=RUNS {
        match run(kind, options) {
            Ok(r) => return r,
            Err(w) => {
                eprintln!("the machine stalled the loop ({w}) in run {attempt} of {RUNS}");
                why = w;
            }
        }
    }
    panic!("stalled in all {RUNS} runs, the last: {why}")
}

/// Whether a failed drive only timed out waiting for telemetry, with no
/// error on the link.
fn is_stall(error: &DriveError) -> bool {
    matches!(
        error,
        DriveError::Link(LinkError::LinkLost {
            reason: LossReason::TelemetryTimeout { .. },
            counters,
        }) if *counters == Counters::default()
    )
}

fn run(kind: ControllerKind, options: &DriveOptions) -> Result<Run, String> {
    let scenario = Scenario::new(&Config::default()).unwrap();
    let start = scenario
        .scout_reference("the Scout's reference")
        .expect("the Scout")
        .at(0.0)
        .unwrap()
        .q;
    let q0: [f64; 6] = std::array::from_fn(|j| start[j] + HOME_OFFSET[j]);
    let from = Joints::from(q0);
    let cal = Calibration::default();

    // The model of the loop, first (it also gives the step count).
    let mut sim_ctrl = PathController::new(&scenario, kind, options).unwrap();
    let steps = (sim_ctrl.duration() * options.rate_hz).round() as usize;
    let model = LoopModel::drive(options.rate_hz);
    let sim = simulate_loop(&mut sim_ctrl, &scenario.robot, q0, &model, &cal, steps).unwrap();
    let simulated = tracking(
        scenario
            .scout_reference("the Scout's reference")
            .expect("the Scout"),
        &from,
        sim.iter().map(|s| (s.t, s.q_true)),
    )
    .unwrap();

    // The emulator over its pty.
    let emu = Emulator::spawn(EmulatorConfig {
        q0,
        seed: 11,
        ..EmulatorConfig::default()
    })
    .unwrap();
    let mut link = Link::open_path(emu.path(), LinkConfig::default()).unwrap();
    link.handshake().unwrap();
    let mut ctrl = PathController::new(&scenario, kind, options).unwrap();
    let cfg = DriveConfig {
        rate_hz: options.rate_hz,
        duration: Some(Duration::from_secs_f64(ctrl.duration())),
        ..DriveConfig::default()
    };
    let stop = AtomicBool::new(false);
    let t0 = Instant::now();
    let report = match drive(&mut link, &scenario.robot, &mut ctrl, &cfg, &stop) {
        Ok(report) => report,
        // A telemetry timeout on a clean link (no error in the device's
        // counters) is the machine holding the emulator or the loop off the
        // cores for tens of milliseconds: a stall, which `clean_run` repeats.
        Err(f) if is_stall(&f.error) => {
            return Err(format!("{} after {} steps", f.error, f.report.steps));
        }
        Err(f) => panic!("drive failed after {} steps: {}", f.report.steps, f.error),
    };
    let wall = t0.elapsed();
    let log = emu.stop().unwrap();
    assert!(report.disarmed);
    assert_eq!(report.link_errors(), 0);
    // Whether the machine kept the loop in real time: slots are skipped only
    // when the loop falls a whole period behind, telemetry goes missing when
    // a step stalls for most of a period. A missed deadline shifts every
    // later command against the model's, so the comparison below holds only
    // for a run without one. A stalled run says nothing about the link or
    // the loop; `clean_run` repeats it.
    let stalled = if (report.steps as usize) < steps - 10 {
        Some(format!("{} of {steps} steps", report.steps))
    } else if report.deadline_misses > 0 {
        Some(format!("{} deadline misses", report.deadline_misses))
    } else if report.missing_telemetry > 20 {
        Some(format!(
            "{} steps without telemetry",
            report.missing_telemetry
        ))
    } else if log.max_plant_lag >= 0.01 {
        Some(format!("plant lagged {} s", log.max_plant_lag))
    } else {
        None
    };
    if let Some(why) = stalled {
        return Err(why);
    }

    // Largest difference beyond the allowance: the tolerance plus what the
    // simulated angle moves in one period either side (a timing shift of
    // up to one period, see EMULATED_VS_SIMULATED).
    let mut worst_dq = 0.0f64;
    let mut worst_raw = 0.0f64;
    let mut worst_at = (0, 0);
    for r in &report.records {
        let k = r.step as usize;
        let Some(s) = sim.get(k) else {
            continue;
        };
        for j in 0..6 {
            let d = (r.q[j] - s.q[j]).abs();
            let shift = [k.checked_sub(1), Some(k + 1)]
                .into_iter()
                .flatten()
                .filter_map(|i| sim.get(i))
                .map(|n| (n.q[j] - s.q[j]).abs())
                .fold(0.0, f64::max);
            worst_raw = worst_raw.max(d);
            if d - shift > worst_dq {
                worst_dq = d - shift;
                worst_at = (r.step, j);
            }
        }
    }
    eprintln!("raw largest difference {:.2} mrad", worst_raw * 1e3);
    eprintln!(
        "largest difference at step {} joint {}",
        worst_at.0, worst_at.1
    );
    // The emulated run's measured angles (quantised) against the path.
    let emulated = tracking(
        scenario
            .scout_reference("the Scout's reference")
            .expect("the Scout"),
        &from,
        report.records.iter().map(|r| (r.t, r.q)),
    )
    .unwrap();
    eprintln!(
        "{} at {} Hz (lambda {:?}, R x {:?}): emulated vs simulated max |dq| beyond a one-period shift = {:.2} mrad over {} steps; \
         tracking, emulated: max E {:.3} mm, rms {:.3} mm, max joint error {:.4} rad; \
         simulated: max E {:.3} mm, rms {:.3} mm; wall {:.1} s, {} deadline misses, {} without telemetry",
        kind.name(),
        options.rate_hz,
        ctrl.lambda(),
        ctrl.r_scale(),
        worst_dq * 1e3,
        report.steps,
        emulated.max_ee_error * 1e3,
        emulated.rms_ee_error * 1e3,
        emulated.max_joint_error,
        simulated.max_ee_error * 1e3,
        simulated.rms_ee_error * 1e3,
        wall.as_secs_f64(),
        report.deadline_misses,
        report.missing_telemetry,
    );
    Ok(Run {
        worst_dq,
        emulated,
        simulated,
        wall,
    })
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "real time: the emulated plant keeps up only in a release build"
)]
fn osmc_drives_the_whole_z_path_over_the_pty_like_the_simulation() {
    let _serial = serial();
    let r = clean_run(ControllerKind::Osmc, &DriveOptions::default());
    assert!(
        r.worst_dq < EMULATED_VS_SIMULATED,
        "emulated run departs from the simulation by {} rad",
        r.worst_dq
    );
    // The loop model tracks the Z path within 0.27 mm (docs/scenario.md);
    // the emulated run's measured angles carry half an ADC count of
    // quantisation (0.64 mrad, about 0.3 mm at the 0.25-0.3 m reach).
    assert!(
        r.simulated.max_ee_error < 1e-3,
        "{:?}",
        r.simulated.max_ee_error
    );
    assert!(r.emulated.max_ee_error < 2e-3, "{:?}", r.emulated);
    assert!(
        r.emulated.max_ee_error - r.simulated.max_ee_error < TRACKING_EXCESS,
        "emulated {:?} vs simulated {:?}",
        r.emulated,
        r.simulated
    );
    assert!(r.wall < Duration::from_secs(12), "{:?}", r.wall);
}

#[test]
fn sdre_with_the_papers_weights_is_refused_at_serial_link_rates() {
    let _serial = serial();
    let scenario = Scenario::new(&Config::default()).unwrap();
    for rate in [200.0, 1000.0] {
        let options = DriveOptions {
            rate_hz: rate,
            ..DriveOptions::default()
        };
        match PathController::new(&scenario, ControllerKind::Sdre, &options) {
            Err(PathDriveError::UnstableAtRate {
                controller,
                pole,
                rate: r,
                needed,
            }) => {
                assert_eq!(controller, "sdre");
                assert_eq!(r, rate);
                // docs/scenario.md: -1.2e5 rad/s at the start, more elsewhere.
                assert!(pole > 1e5, "{pole}");
                assert!(needed > 1e5, "{needed}");
            }
            Err(e) => panic!("{rate} Hz: wrong error {e}"),
            Ok(_) => panic!("{rate} Hz: the SDRE with Table IV weights was accepted"),
        }
    }
    // And it is right to refuse: run anyway, the loop model diverges or
    // saturates within the homing move.
    let options = DriveOptions {
        check_stability: false,
        ..DriveOptions::default()
    };
    let mut ctrl = PathController::new(&scenario, ControllerKind::Sdre, &options).unwrap();
    let start = scenario
        .scout_reference("the Scout's reference")
        .expect("the Scout")
        .at(0.0)
        .unwrap()
        .q;
    let q0: [f64; 6] = std::array::from_fn(|j| start[j] + HOME_OFFSET[j]);
    let model = LoopModel::drive(200.0);
    let cal = Calibration::default();
    match simulate_loop(&mut ctrl, &scenario.robot, q0, &model, &cal, 100) {
        Err(_) => {}
        Ok(s) => {
            let tr = tracking(
                scenario
                    .scout_reference("the Scout's reference")
                    .expect("the Scout"),
                &Joints::from(q0),
                s.iter().map(|x| (x.t, x.q_true)),
            )
            .unwrap();
            assert!(tr.max_joint_error > 0.1, "{tr:?}");
        }
    }
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "real time: the emulated plant keeps up only in a release build"
)]
fn sdre_with_rate_limited_weights_drives_the_whole_z_path_over_the_pty() {
    let _serial = serial();
    let options = DriveOptions {
        sdre_weights: SdreWeights::RateLimited {
            pole_period: DEFAULT_SDRE_POLE_PERIOD,
        },
        ..DriveOptions::default()
    };
    let r = clean_run(ControllerKind::Sdre, &options);
    assert!(
        r.worst_dq < SDRE_EMULATED_VS_SIMULATED,
        "emulated run departs from the simulation by {} rad",
        r.worst_dq
    );
    assert!(r.simulated.max_ee_error < 5e-3, "{:?}", r.simulated);
    assert!(r.emulated.max_ee_error < 6e-3, "{:?}", r.emulated);
    assert!(r.wall < Duration::from_secs(12), "{:?}", r.wall);
}
