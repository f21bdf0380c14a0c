//! End to end over a real pseudo-terminal: host link and drive loop against
//! the device emulator with the simulated Scout behind it.
//!
//! The emulator integrates the plant in real time, which an unoptimised
//! build cannot do: the real-time tests run in release builds only (the
//! project's test command, `scripts/test-all.sh`, uses `--release`).
//!
//! Every test is bounded in time: drive loops have a duration, waits have
//! deadlines, and the emulator thread stops when its handle drops.
#![allow(clippy::unwrap_used, clippy::indexing_slicing, missing_docs)]

use std::sync::atomic::AtomicBool;
use std::sync::{Mutex, MutexGuard};
use std::time::{Duration, Instant};

use due_link::calibration::Calibration;
use due_link::device::DeviceConfig;
use due_link::drive_loop::{drive, DriveConfig, DriveError, TorqueController, VelocityFilter};
use due_link::emulator::{Clock, Emulator, EmulatorConfig, SimulatedClock};
use due_link::emulator_plant::EmulatorPlant;
use due_link::faults::FaultSpec;
use due_link::link::{Link, LinkConfig, LinkError, LossReason};
use due_link::message::FaultCode;
use due_link::motor::MotorModel;
use due_link::JOINTS;
use nalgebra::DVector;
use scout_dyn::{ModelError, Robot};

/// A slow joint-space path: `q0 + a (1 - cos(2 pi t / P)) / 2`, period 4 s,
/// starting at rest.
struct Path {
    q0: [f64; JOINTS],
    a: [f64; JOINTS],
}

impl Path {
    const PERIOD: f64 = 4.0;
    fn at(&self, t: f64) -> ([f64; JOINTS], [f64; JOINTS]) {
        let w = 2.0 * std::f64::consts::PI / Self::PERIOD;
        let mut q = [0.0; JOINTS];
        let mut v = [0.0; JOINTS];
        for j in 0..JOINTS {
            q[j] = self.q0[j] + self.a[j] * 0.5 * (1.0 - (w * t).cos());
            v[j] = self.a[j] * 0.5 * w * (w * t).sin();
        }
        (q, v)
    }
}

/// PD plus gravity compensation (a test fixture, not a controller of ours).
struct PdGravity {
    robot: Robot,
    data: scout_dyn::Data,
    g: DVector<f64>,
    path: Path,
    kp: f64,
    kd: f64,
}

impl PdGravity {
    fn new(path: Path) -> Self {
        let robot = Robot::scout();
        let data = robot.data();
        Self {
            robot,
            data,
            g: DVector::zeros(JOINTS),
            path,
            kp: 3.0,
            kd: 0.1,
        }
    }
}

impl TorqueController for PdGravity {
    type Error = ModelError;

    fn torques(
        &mut self,
        t: f64,
        q: &[f64; JOINTS],
        qd: &[f64; JOINTS],
        out: &mut [f64; JOINTS],
    ) -> Result<(), ModelError> {
        let (qr, vr) = self.path.at(t);
        self.robot.update(&mut self.data, q, &[0.0; JOINTS])?;
        self.robot.gravity_into(&self.data, &mut self.g)?;
        for j in 0..JOINTS {
            out[j] = self.kp * (qr[j] - q[j]) + self.kd * (vr[j] - qd[j]) + self.g[j];
        }
        Ok(())
    }
}

/// The tests run real-time loops: one at a time, or they steal each other's
/// CPU (the machine has two cores).
static SERIAL: Mutex<()> = Mutex::new(());

fn serial() -> MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|p| p.into_inner())
}

const Q0: [f64; JOINTS] = [0.0, -0.6, 0.9, 0.0, -0.6, 0.9];
const AMP: [f64; JOINTS] = [0.4, 0.3, -0.4, -0.4, 0.25, 0.4];

fn path() -> Path {
    Path { q0: Q0, a: AMP }
}

/// The same plant, controller, calibration, velocity filter and one-period
/// delay as the drive loop, in simulated time with ideal timing: the ADC
/// is sampled at each deadline, just before the command sent then applies.
fn simulate(rate_hz: f64, steps: usize) -> Vec<[f64; JOINTS]> {
    simulate_with(rate_hz, steps, 1.0, 0)
}

/// [`simulate`] with the duties scaled by `duty_scale` and `extra_delay`
/// more periods between measurement and command: link defects the
/// comparison must detect.
fn simulate_with(
    rate_hz: f64,
    steps: usize,
    duty_scale: f64,
    extra_delay: usize,
) -> Vec<[f64; JOINTS]> {
    let cal = Calibration::default();
    let robot = Robot::scout();
    let motor = MotorModel::new(&robot.actuators).unwrap();
    let mut plant = EmulatorPlant::scout(Q0, 1e-4).unwrap();
    let mut ctrl = PdGravity::new(path());
    let mut filter = VelocityFilter::new(25.0);
    let period = 1.0 / rate_hz;
    let command = |ctrl: &mut PdGravity, t: f64, q: &[f64; JOINTS], qd: &[f64; JOINTS]| {
        let mut tau = [0.0; JOINTS];
        ctrl.torques(t, q, qd, &mut tau).unwrap();
        robot.clip_torques(&mut tau, qd).unwrap();
        motor.duties(&tau, qd).unwrap().0
    };
    let (adc, _) = cal.counts_saturating(&plant.q());
    let q = cal.angles(&adc).unwrap();
    let first = command(&mut ctrl, 0.0, &q, &[0.0; JOINTS]);
    let mut queue = std::collections::VecDeque::from(vec![first; extra_delay + 1]);
    let scale = |d: [i16; JOINTS]| d.map(|v| (f64::from(v) * duty_scale).round() as i16);
    let mut measured = Vec::with_capacity(steps);
    for k in 0..steps {
        let t = k as f64 * period;
        let (adc, _) = cal.counts_saturating(&plant.q());
        let q = cal.angles(&adc).unwrap();
        let qd = if k == 0 {
            filter.update(&q, 0);
            [0.0; JOINTS]
        } else {
            filter.update(&q, (t * 1e6).round() as u32)
        };
        measured.push(q);
        let next = command(&mut ctrl, t + period, &q, &qd);
        let duty = scale(queue.pop_front().unwrap());
        plant.advance_to(t + period, &duty).unwrap();
        queue.push_back(next);
    }
    measured
}

fn emulator(faults: &str, seed: u64) -> Emulator {
    Emulator::spawn(EmulatorConfig {
        faults: FaultSpec::parse(faults).unwrap(),
        seed,
        q0: Q0,
        ..EmulatorConfig::default()
    })
    .unwrap()
}

/// Tolerance of the emulated run against the ideal simulation, rad (about
/// four 1.28 mrad ADC counts). The two runs have the same plant,
/// controller, quantisation, filter and one-period delay, and differ only in
/// timing: over the pty each command applies some 100 us after its
/// deadline instead of at it, with millisecond hiccups when the two cores
/// are busy. Measured: 1.3 to 2.6 mrad (the latter with other builds
/// running). The test `the_tracking_comparison_detects_link_defects` shows
/// what the check catches: duties 5 % weak move the states by more than
/// this; one extra period of delay (1.3 mrad) does not.
const TRACKING_TOLERANCE: f64 = 0.005;

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "real time: the emulated plant keeps up only in a release build"
)]
fn drives_the_emulator_like_the_in_process_simulation() {
    let _serial = serial();
    let emu = emulator("", 1);
    let mut link = Link::open_path(emu.path(), LinkConfig::default()).unwrap();
    let info = link.handshake().unwrap();
    assert_eq!(info.ack.joint_count, 6);
    assert_eq!(info.ack.watchdog_ms, 50);
    let cfg = DriveConfig {
        rate_hz: 200.0,
        duration: Some(Duration::from_secs(3)),
        ..DriveConfig::default()
    };
    let robot = Robot::scout();
    let mut ctrl = PdGravity::new(path());
    let stop = AtomicBool::new(false);
    let report = drive(&mut link, &robot, &mut ctrl, &cfg, &stop).unwrap();
    assert!(report.disarmed);
    // Slots are skipped only if the loop falls a whole period behind.
    assert!(report.steps >= 590, "{} steps", report.steps);
    assert_eq!(report.records.len() as u64, report.steps);
    for r in report.records.iter().filter(|r| !r.telemetry_ok) {
        eprintln!(
            "step {} at {:.4} s: no telemetry (late {:.0} us)",
            r.step,
            r.t,
            r.lateness * 1e6
        );
    }
    // A step misses its telemetry only when the machine stalls the loop
    // for most of a period (seen: a few per run with other builds on the
    // two cores); the link itself loses nothing (no errors on either end).
    assert!(
        report.missing_telemetry <= 12,
        "{} steps without telemetry",
        report.missing_telemetry
    );
    assert_eq!(report.link_errors(), 0);

    let reference = simulate(200.0, 600);
    let mut worst = 0.0f64;
    let mut worst_tracking = 0.0f64;
    for r in &report.records {
        let q_ref = &reference[r.step as usize];
        let (q_des, _) = path().at(r.t);
        for j in 0..JOINTS {
            worst = worst.max((r.q[j] - q_ref[j]).abs());
            worst_tracking = worst_tracking.max((r.q[j] - q_des[j]).abs());
        }
    }
    eprintln!(
        "emulated vs simulated: max |dq| = {worst:.5} rad; tracking error max {worst_tracking:.4} rad"
    );
    assert!(
        worst < TRACKING_TOLERANCE,
        "emulated run departs from the simulation by {worst} rad"
    );
    // The controller does track: the path moves up to 0.4 rad.
    assert!(worst_tracking < 0.15, "tracking error {worst_tracking}");
    let log = emu.stop().unwrap();
    let applied = log.applied.len() as u64;
    assert!(applied >= report.steps - report.missing_telemetry && applied <= report.steps + 2);
    assert!(
        log.max_plant_lag < 0.01,
        "plant lagged {} s",
        log.max_plant_lag
    );
}

fn max_diff(a: &[[f64; JOINTS]], b: &[[f64; JOINTS]]) -> f64 {
    a.iter()
        .zip(b)
        .flat_map(|(x, y)| x.iter().zip(y).map(|(p, q)| (p - q).abs()))
        .fold(0.0, f64::max)
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "three plant simulations: minutes unoptimised"
)]
fn the_tracking_comparison_detects_link_defects() {
    let _serial = serial();
    let good = simulate(200.0, 600);
    let weak = simulate_with(200.0, 600, 0.95, 0);
    let late = simulate_with(200.0, 600, 1.0, 1);
    let (dw, dl) = (max_diff(&good, &weak), max_diff(&good, &late));
    eprintln!("duties 5 % weak: {dw:.4} rad; one period more delay: {dl:.4} rad");
    // A 5 % torque error (a wrong motor constant, a mis-scaled duty) is
    // caught; one extra period of delay moves the states by about one ADC
    // count only, below what the comparison resolves (see the tolerance).
    assert!(dw > TRACKING_TOLERANCE, "{dw}");
    assert!(dl < TRACKING_TOLERANCE, "{dl}");
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "real time: the emulated plant keeps up only in a release build"
)]
fn one_percent_corrupted_bytes_never_apply_a_corrupted_command() {
    let _serial = serial();
    // 1 % of the bytes in each direction get a bit flipped, plus drops,
    // duplicates and insertions. A Command/Telemetry pair then survives
    // with probability 0.99^89 = 41 %; at 1 kHz a 40 ms telemetry timeout
    // (still below the 50 ms device watchdog) spans 40 pairs, which all
    // fail with probability 0.59^40 = 7e-10, so the link holds. The
    // corruption starts 0.3 s after the emulator, once the handshake and
    // Arm are through (three Arm tries fit in the 50 ms watchdog; at 41 %
    // per pair they would all fail one time in five).
    let emu = emulator(
        "flip=0.01,drop=0.0005,dup=0.0005,insert=0.0005,from=300ms",
        7,
    );
    let link_cfg = LinkConfig {
        telemetry_timeout: Duration::from_millis(40),
        ..LinkConfig::default()
    };
    let mut link = Link::open_path(emu.path(), link_cfg).unwrap();
    link.handshake().unwrap();
    let cfg = DriveConfig {
        rate_hz: 1000.0,
        duration: Some(Duration::from_secs(3)),
        ..DriveConfig::default()
    };
    let robot = Robot::scout();
    let mut ctrl = PdGravity::new(path());
    let stop = AtomicBool::new(false);
    let report = match drive(&mut link, &robot, &mut ctrl, &cfg, &stop) {
        Ok(r) => r,
        Err(f) => {
            for r in f.report.records.iter().rev().take(80).rev() {
                eprintln!(
                    "step {} t {:.4} late {:.0} us ok {} rtt {:?} dev_t {}",
                    r.step,
                    r.t,
                    r.lateness * 1e6,
                    r.telemetry_ok,
                    r.rtt.map(|x| (x * 1e6) as u64),
                    r.device_time_us
                );
            }
            let log = emu.log();
            eprintln!(
                "emulator: realtime {} (loop {}), freezes {:?}, applied {}, last applied {:?}, faults {:?}, rx {:?}, counters {:?}, lag {}",
                log.realtime,
                f.report.realtime,
                log.freezes,
                log.applied.len(),
                log.applied.last(),
                log.faults,
                log.rx_corruption,
                log.counters,
                log.max_plant_lag
            );
            panic!("drive failed: {} after {} steps", f.error, f.report.steps)
        }
    };
    let log = emu.stop().unwrap();
    // It ran its whole duration; slots are skipped only if the machine
    // stalls the loop for a whole period.
    assert_eq!(
        report.stop,
        Some(due_link::drive_loop::StopReason::Duration)
    );
    assert!(report.steps >= 2400, "{} steps", report.steps);
    // Errors are seen and counted on both ends.
    assert!(log.rx_corruption.flipped > 500, "{:?}", log.rx_corruption);
    assert!(log.tx_corruption.flipped > 1000, "{:?}", log.tx_corruption);
    assert!(
        report.missing_telemetry > 500,
        "{}",
        report.missing_telemetry
    );
    assert!(report.device_errors() > 300, "{:?}", report.device_counters);
    assert!(report.link.decode_errors > 300, "{:?}", report.link);
    eprintln!(
        "{} steps, {} without telemetry, device errors {}, host decode errors {}, applied {}, emulator freezes {:?}",
        report.steps,
        report.missing_telemetry,
        report.device_errors(),
        report.link.decode_errors,
        log.applied.len(),
        log.freezes
    );
    // Every applied Command is one the host sent, bit for bit.
    let sent: std::collections::HashMap<u16, [i16; JOINTS]> =
        report.records.iter().map(|r| (r.seq, r.duty)).collect();
    assert_eq!(sent.len(), report.records.len(), "sequence numbers repeat");
    let mut checked = 0;
    for a in &log.applied {
        match sent.get(&a.seq) {
            Some(d) => assert_eq!(*d, a.duty, "command {} applied corrupted", a.seq),
            None => panic!("applied command {} was never sent", a.seq),
        }
        checked += 1;
    }
    assert!(checked > 1000, "only {checked} commands got through");
}

/// The host dies (its port closes, no Disarm is sent) while the device is
/// Armed with non-zero duties: on the emulator's simulated clock, which
/// moves only by what the test gives it, every command applies at the
/// device time it was sent and the outputs go to zero exactly one watchdog
/// period (50 ms) of device time after the last command, with one
/// `LINK_WATCHDOG` fault then, whatever the load of the machine.
#[test]
fn killed_host_leaves_zero_output_after_exactly_the_watchdog_period() {
    let _serial = serial();
    let clock = SimulatedClock::new();
    let emu = Emulator::spawn(EmulatorConfig {
        q0: Q0,
        seed: 2,
        clock: Clock::Simulated(clock.clone()),
        ..EmulatorConfig::default()
    })
    .unwrap();
    let mut link = Link::open_path(emu.path(), LinkConfig::default()).unwrap();
    let watchdog = Duration::from_millis(u64::from(link.handshake().unwrap().ack.watchdog_ms));
    assert_eq!(watchdog, Duration::from_millis(50));
    link.arm().unwrap();
    let duty = [2000, -2000, 1500, -1500, 1000, -1000];
    let period = Duration::from_millis(5);
    let commands = 60;
    for _ in 0..commands {
        let t = link.exchange(duty).unwrap();
        assert_eq!(t.applied, duty);
        clock.advance(period);
    }
    link.abandon();
    // 200 ms of device time with no host: the emulator works through it
    // plant step by plant step (on the wall clock, as fast as it can).
    clock.advance(Duration::from_millis(200));
    let deadline = Instant::now() + Duration::from_secs(60);
    while !emu.with_log(|l| l.faults.iter().any(|(c, _)| *c == FaultCode::LINK_WATCHDOG)) {
        assert!(
            Instant::now() < deadline,
            "no watchdog trip: {:?}",
            emu.log().faults
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    let log = emu.stop().unwrap();
    let applied: Vec<Duration> = log.applied.iter().map(|c| c.at).collect();
    let sent: Vec<Duration> = (0..commands).map(|k| period * k).collect();
    assert_eq!(
        applied, sent,
        "each command applies at the time it was sent"
    );
    let last = log.applied.last().unwrap();
    assert_eq!(last.duty, duty);
    let zero = log
        .outputs
        .iter()
        .find(|c| c.at > last.at && c.outputs == [0; JOINTS])
        .unwrap();
    assert_eq!(zero.at - last.at, watchdog, "outputs zero {:?}", zero.at);
    let trips: Vec<Duration> = log
        .faults
        .iter()
        .filter(|(c, _)| *c == FaultCode::LINK_WATCHDOG)
        .map(|(_, at)| *at)
        .collect();
    assert_eq!(trips, [zero.at]);
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "real time: the emulated plant keeps up only in a release build"
)]
fn closed_device_side_is_link_loss_within_the_timeout() {
    let _serial = serial();
    let emu = emulator("", 3);
    let mut link = Link::open_path(emu.path(), LinkConfig::default()).unwrap();
    link.handshake().unwrap();
    let cfg = DriveConfig {
        rate_hz: 200.0,
        duration: Some(Duration::from_secs(5)),
        ..DriveConfig::default()
    };
    let robot = Robot::scout();
    let mut ctrl = PdGravity::new(path());
    let stop = AtomicBool::new(false);
    let (result, closed_at, returned_at) = std::thread::scope(|s| {
        let closer = s.spawn(|| {
            std::thread::sleep(Duration::from_millis(500));
            emu.disconnect();
            Instant::now()
        });
        let r = drive(&mut link, &robot, &mut ctrl, &cfg, &stop);
        let returned = Instant::now();
        (r, closer.join().unwrap(), returned)
    });
    let failure = result.unwrap_err();
    let took = returned_at.saturating_duration_since(closed_at);
    eprintln!(
        "link loss reported {:.2} ms after the device closed: {}",
        took.as_secs_f64() * 1e3,
        failure.error
    );
    match &failure.error {
        DriveError::Link(LinkError::LinkLost { reason, .. }) => {
            assert!(
                matches!(
                    reason,
                    LossReason::Closed | LossReason::TelemetryTimeout { .. }
                ),
                "{reason:?}"
            );
        }
        other => panic!("expected link loss, got {other:?}"),
    }
    // Typically 0.3-5 ms (the write of the next command fails at once);
    // the bound is the 25 ms telemetry timeout, plus scheduling slack for a
    // machine whose two cores are shared with other builds.
    assert!(took < Duration::from_millis(25 + 25), "{took:?}");
    assert!(failure.report.steps > 50);
    // The link refuses to go on.
    assert!(matches!(
        link.send_command([0; JOINTS]),
        Err(LinkError::Closed)
    ));
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "real time: the emulated plant keeps up only in a release build"
)]
fn stalled_device_is_link_loss_by_telemetry_timeout() {
    let _serial = serial();
    let emu = emulator("stall=300ms@700ms", 4);
    let mut link = Link::open_path(emu.path(), LinkConfig::default()).unwrap();
    link.handshake().unwrap();
    let cfg = DriveConfig {
        rate_hz: 200.0,
        duration: Some(Duration::from_secs(5)),
        ..DriveConfig::default()
    };
    let robot = Robot::scout();
    let mut ctrl = PdGravity::new(path());
    let stop = AtomicBool::new(false);
    let failure = drive(&mut link, &robot, &mut ctrl, &cfg, &stop).unwrap_err();
    match failure.error {
        DriveError::Link(LinkError::LinkLost {
            reason: LossReason::TelemetryTimeout { waited },
            ..
        }) => {
            eprintln!(
                "telemetry timeout after {:.2} ms",
                waited.as_secs_f64() * 1e3
            );
            assert!(waited > Duration::from_millis(25));
            assert!(waited < Duration::from_millis(25 + 25), "{waited:?}");
        }
        other => panic!("expected a telemetry timeout, got {other:?}"),
    }
    // Give the stall time to end: a 300 ms hang is a hardware watchdog reset.
    std::thread::sleep(Duration::from_millis(400));
    let log = emu.stop().unwrap();
    assert_eq!(log.resets, 1);
    assert!(log
        .faults
        .iter()
        .any(|(c, _)| *c == FaultCode::HW_WATCHDOG_RESET));
}

#[test]
fn handshake_errors_are_typed() {
    let _serial = serial();
    // 1200 baud is refused before anything is opened.
    let cfg = LinkConfig {
        baud: 1200,
        ..LinkConfig::default()
    };
    assert!(matches!(
        Link::open_path("/dev/null", cfg),
        Err(LinkError::Baud1200)
    ));
    assert!(matches!(
        Link::open_path("/nonexistent/ttyACM9", LinkConfig::default()),
        Err(LinkError::Open { .. })
    ));
    // A device with other capabilities.
    let emu = Emulator::spawn(EmulatorConfig {
        device: DeviceConfig {
            pwm_bits: 10,
            ..DeviceConfig::default()
        },
        ..EmulatorConfig::default()
    })
    .unwrap();
    let mut link = Link::open_path(emu.path(), LinkConfig::default()).unwrap();
    assert!(matches!(
        link.send_command([0; JOINTS]),
        Err(LinkError::NotHandshaken)
    ));
    match link.handshake() {
        Err(LinkError::Capabilities {
            what: "pwm_bits",
            expected: 12,
            found: 10,
        }) => {}
        other => panic!("{other:?}"),
    }
    drop(link);
    drop(emu);
    // Nobody answers: a bare pty.
    let (_master, slave) = serialport::TTYPort::pair().unwrap();
    let path = serialport::SerialPort::name(&slave).unwrap();
    let cfg = LinkConfig {
        hello_timeout: Duration::from_millis(50),
        ..LinkConfig::default()
    };
    let mut link = Link::open_path(&path, cfg).unwrap();
    let t0 = Instant::now();
    assert!(matches!(
        link.handshake(),
        Err(LinkError::NoAnswer { tries: 3 })
    ));
    assert!(t0.elapsed() < Duration::from_millis(400));
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "real time: the emulated plant keeps up only in a release build"
)]
fn ping_and_rearm_after_disarm() {
    let _serial = serial();
    let emu = emulator("", 5);
    let mut link = Link::open_path(emu.path(), LinkConfig::default()).unwrap();
    assert!(link
        .ping(0xABCD, Duration::from_millis(200))
        .unwrap()
        .is_some());
    link.handshake().unwrap();
    for _ in 0..2 {
        link.arm().unwrap();
        let t = link.exchange([100; JOINTS]).unwrap();
        assert_eq!(t.applied, [100; JOINTS]);
        let t = link.disarm().unwrap();
        assert_eq!(t.applied, [0; JOINTS]);
    }
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "real time: the emulated plant keeps up only in a release build"
)]
fn stop_flag_disarms_before_returning() {
    let _serial = serial();
    let emu = emulator("", 6);
    let mut link = Link::open_path(emu.path(), LinkConfig::default()).unwrap();
    link.handshake().unwrap();
    let cfg = DriveConfig {
        duration: Some(Duration::from_secs(5)),
        ..DriveConfig::default()
    };
    let robot = Robot::scout();
    let mut ctrl = PdGravity::new(path());
    let stop = AtomicBool::new(false);
    let t0 = Instant::now();
    let report = std::thread::scope(|s| {
        s.spawn(|| {
            std::thread::sleep(Duration::from_millis(300));
            stop.store(true, std::sync::atomic::Ordering::SeqCst);
        });
        drive(&mut link, &robot, &mut ctrl, &cfg, &stop).unwrap()
    });
    assert!(t0.elapsed() < Duration::from_secs(1));
    assert_eq!(
        report.stop,
        Some(due_link::drive_loop::StopReason::StopFlag)
    );
    assert!(report.disarmed);
    assert!(report.steps >= 50, "{}", report.steps);
    let log = emu.stop().unwrap();
    let last = log.outputs.last().unwrap();
    assert_eq!(last.outputs, [0; JOINTS]);
    assert_eq!(last.state, due_link::device::LinkState::Disconnected); // emulator closed
    let before_close = &log.outputs[log.outputs.len() - 2];
    assert_eq!(before_close.state, due_link::device::LinkState::Handshaken);
    assert_eq!(before_close.outputs, [0; JOINTS]);
    // No watchdog trip: the Disarm stopped it.
    assert!(log.faults.is_empty(), "{:?}", log.faults);
}

#[test]
fn drive_configuration_errors_are_typed() {
    let _serial = serial();
    let emu = emulator("", 8);
    let mut link = Link::open_path(emu.path(), LinkConfig::default()).unwrap();
    link.handshake().unwrap();
    let robot = Robot::scout();
    let mut ctrl = PdGravity::new(path());
    let stop = AtomicBool::new(false);
    for rate in [2000.0, 0.0, f64::NAN, 20.0, 60.0] {
        let cfg = DriveConfig {
            rate_hz: rate,
            duration: Some(Duration::from_millis(100)),
            ..DriveConfig::default()
        };
        let f = drive(&mut link, &robot, &mut ctrl, &cfg, &stop).unwrap_err();
        assert!(
            matches!(f.error, DriveError::Config(_)),
            "{rate}: {}",
            f.error
        );
        assert_eq!(f.report.steps, 0);
    }
    // Nothing was armed by the refused runs.
    assert!(emu.log().applied.is_empty());
    assert!(due_link::link::list_ports().is_ok());
}

#[test]
fn velocity_filter_follows_a_ramp() {
    let mut f = VelocityFilter::new(25.0);
    let mut qd = [0.0; JOINTS];
    for k in 0..200u32 {
        let t = f64::from(k) * 0.005;
        let q = [0.3 * t, -t, 0.0, 2.0 * t, 0.0, 0.0];
        qd = f.update(&q, k * 5000);
    }
    for (got, want) in qd.iter().zip([0.3, -1.0, 0.0, 2.0, 0.0, 0.0]) {
        assert!((got - want).abs() < 1e-9, "{got} vs {want}");
    }
    // The step response after one sample is a = dt / (dt + 1 / (2 pi fc)).
    let mut f = VelocityFilter::new(25.0);
    f.update(&[0.0; JOINTS], 0);
    let v = f.update(&[0.005; JOINTS], 5000);
    let a = 0.005 / (0.005 + 1.0 / (2.0 * std::f64::consts::PI * 25.0));
    assert!((v[0] - a * 1.0).abs() < 1e-12);
    // The u32 microsecond clock wraps.
    let mut f = VelocityFilter::new(25.0);
    f.update(&[0.0; JOINTS], u32::MAX - 2499);
    let v = f.update(&[0.005; JOINTS], 2500);
    assert!((v[0] - a).abs() < 1e-12);
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "real time: the emulated plant keeps up only in a release build"
)]
fn injected_delay_and_disconnect_take_effect() {
    let _serial = serial();
    let emu = emulator("delay=3ms,disconnect@400ms", 9);
    let mut link = Link::open_path(emu.path(), LinkConfig::default()).unwrap();
    let rtt = link.ping(1, Duration::from_millis(100)).unwrap().unwrap();
    assert!(rtt >= Duration::from_millis(3), "{rtt:?}");
    assert!(rtt < Duration::from_millis(20), "{rtt:?}");
    link.handshake().unwrap();
    link.arm().unwrap();
    let t0 = Instant::now();
    let err = loop {
        match link.exchange([0; JOINTS]) {
            Ok(_) => std::thread::sleep(Duration::from_millis(5)),
            Err(e) => break e,
        }
        assert!(t0.elapsed() < Duration::from_secs(3), "no disconnect");
    };
    assert!(err.is_link_lost(), "{err}");
    let log = emu.stop().unwrap();
    assert!(log.disconnected);
}
