//! The real-time drive loop: telemetry in, controller, eq (52) clipping,
//! duties out, at a fixed rate.
//!
//! Step `k` (period `T = 1 / rate`, default 200 Hz, at most 1 kHz):
//!
//! 1. wait for the absolute deadline `t_k = start + k T` (sleep until
//!    `spin` before it, then spin; deadlines never drift);
//! 2. send the Command `u_k` computed in step `k - 1` (the heartbeat);
//! 3. receive its Telemetry (until `t_{k+1}` less a guard of
//!    `min(T / 5, 200 us)`): ADC counts -> joint angles `q_k` through the
//!    calibration, `q-dot` from the velocity filter below;
//! 4. compute `u_{k+1}` for `t_{k+1}`: controller torques, clipped to the
//!    eq (52) envelope at the estimated speed ([`Robot::clip_torques`]),
//!    converted to duties through the motor model ([`crate::motor`]);
//! 5. record the step.
//!
//! The command sent at `t_{k+1}` thus uses the measurement taken at
//! `t_k` (one period of delay, inherent to a link where readings answer
//! commands).
//!
//! A step whose command leaves more than a quarter period after its
//! deadline (250 us at 1 kHz, 1.25 ms at 200 Hz; the command still goes out
//! in its own period and the schedule is kept) is a *deadline miss*; if the loop falls more than a whole period
//! behind, the missed slots are skipped (counted as misses), never bunched.
//!
//! **Velocity estimate.** A first-order low-pass filtered finite difference
//! on the device's timestamps: with `dt = (ts_k - ts_{k-1}) 1e-6` s (wrapping
//! u32 subtraction of the Telemetry timestamps, i.e. the device's ADC sample
//! times) and `v = (q_k - q_{k-1}) / dt`,
//! `qd_k = qd_{k-1} + a (v - qd_{k-1})` with `a = dt / (dt + 1 / (2 pi f_c))`,
//! the exact discretisation's first-order approximation of a filter with
//! cut-off `f_c` (default 25 Hz: well above the slow motions tracked, well
//! below the 200 Hz sample rate that makes one ADC count look like 0.26
//! rad/s). Steps without Telemetry keep the last estimate.
//!
//! **Scheduling.** With [`DriveConfig::realtime`] (default) the calling
//! thread runs under `SCHED_FIFO` for the run when the system allows it
//! ([`crate::rt`]; [`DriveReport::realtime`] says whether it did).
//!
//! **Stopping.** The loop ends when its duration is up or when the stop flag
//! (set by Ctrl-C) is seen, and then disarms. On link loss or a device fault
//! it stops commanding at once and returns the typed error together with the
//! steps recorded so far ([`DriveFailure`]).

use std::error::Error;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use scout_dyn::{ModelError, Robot};
use thiserror::Error;

use crate::calibration::{Calibration, CalibrationError};
use crate::device::DeviceConfig;
use crate::link::{Link, LinkError, LinkStats};
use crate::message::Counters;
use crate::motor::{MotorError, MotorModel};
use crate::JOINTS;

/// A controller the drive loop calls once per step.
pub trait TorqueController {
    /// Why the controller gives no torques: the implementation's own typed
    /// error, kept as the source of [`DriveError::Controller`].
    type Error: Error + Send + Sync + 'static;

    /// Joint torques (N m) for time `t` (s since the loop started) at the
    /// measured angles `q` (rad) and estimated speeds `qd` (rad/s).
    fn torques(
        &mut self,
        t: f64,
        q: &[f64; JOINTS],
        qd: &[f64; JOINTS],
        out: &mut [f64; JOINTS],
    ) -> Result<(), Self::Error>;
}

/// Highest loop rate accepted.
pub const MAX_RATE_HZ: f64 = 1000.0;

/// Settings of the drive loop.
#[derive(Debug, Clone, PartialEq)]
pub struct DriveConfig {
    /// Loop rate, hertz (default 200, at most 1000, and above the 20 Hz the
    /// 50 ms device watchdog needs).
    pub rate_hz: f64,
    /// How long to run; `None` until the stop flag.
    pub duration: Option<Duration>,
    /// Cut-off of the velocity filter, hertz.
    pub velocity_cutoff_hz: f64,
    /// Spin (busy-wait) this long before each deadline instead of sleeping.
    pub spin: Duration,
    /// ADC to angle.
    pub calibration: Calibration,
    /// Keep per-step records.
    pub record: bool,
    /// Run the loop under `SCHED_FIFO` if the system allows it ([`crate::rt`]).
    pub realtime: bool,
}

impl Default for DriveConfig {
    fn default() -> Self {
        Self {
            rate_hz: 200.0,
            duration: None,
            velocity_cutoff_hz: 25.0,
            spin: Duration::from_micros(150),
            calibration: Calibration::default(),
            record: true,
            realtime: true,
        }
    }
}

impl DriveConfig {
    /// Checks what can be checked before a port is opened: the rate against
    /// [`MAX_RATE_HZ`] and the watchdog of the firmware's default
    /// configuration ([`DeviceConfig::default`]), the filter cut-off. The
    /// watchdog a device reports in its handshake is checked again by
    /// [`drive`].
    pub fn validate(&self) -> Result<(), DriveError> {
        if !(self.rate_hz.is_finite() && self.rate_hz > 0.0 && self.rate_hz <= MAX_RATE_HZ) {
            return Err(DriveError::Config(format!(
                "rate {} Hz must be in (0, {MAX_RATE_HZ}]",
                self.rate_hz
            )));
        }
        check_watchdog(self.rate_hz, DeviceConfig::default().watchdog_ms)?;
        if !(self.velocity_cutoff_hz.is_finite() && self.velocity_cutoff_hz > 0.0) {
            return Err(DriveError::Config(
                "velocity cut-off must be positive".into(),
            ));
        }
        Ok(())
    }
}

/// A loop of `rate_hz` must send a command within every watchdog period.
fn check_watchdog(rate_hz: f64, watchdog_ms: u16) -> Result<(), DriveError> {
    let min = 1000.0 / f64::from(watchdog_ms.max(1));
    if rate_hz <= min {
        return Err(DriveError::Config(format!(
            "rate {rate_hz} Hz must exceed {min} Hz for the device's {watchdog_ms} ms watchdog"
        )));
    }
    Ok(())
}

/// One step of the loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveRecord {
    /// Step index.
    pub step: u64,
    /// Deadline of the step, seconds since the loop started.
    pub t: f64,
    /// How late the command left, seconds.
    pub lateness: f64,
    /// Sequence number of the Command sent.
    pub seq: u16,
    /// Duties sent.
    pub duty: [i16; JOINTS],
    /// Whether Telemetry answering this Command arrived in the step.
    pub telemetry_ok: bool,
    /// Command -> Telemetry round trip, seconds (when `telemetry_ok`).
    pub rtt: Option<f64>,
    /// Device timestamp of the Telemetry used, microseconds.
    pub device_time_us: u32,
    /// ADC readings used.
    pub adc: [u16; JOINTS],
    /// Status bits of the Telemetry used.
    pub status: u16,
    /// Measured joint angles, rad.
    pub q: [f64; JOINTS],
    /// Estimated joint speeds, rad/s.
    pub qd: [f64; JOINTS],
    /// Controller torques for the next step, before clipping, N m.
    pub tau_requested: [f64; JOINTS],
    /// After clipping to eq (52).
    pub tau: [f64; JOINTS],
    /// Bit mask of the joints clipped.
    pub clipped: u8,
}

/// Why the loop ended normally.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// The configured duration ran out.
    Duration,
    /// The stop flag was set (Ctrl-C).
    StopFlag,
}

/// What a run did.
#[derive(Debug, Clone, Default)]
pub struct DriveReport {
    /// Per-step records (if enabled).
    pub records: Vec<DriveRecord>,
    /// Commands sent.
    pub steps: u64,
    /// Steps whose command left late (see the module documentation).
    pub deadline_misses: u64,
    /// Steps without Telemetry answering their Command.
    pub missing_telemetry: u64,
    /// Steps with at least one clipped torque.
    pub clipped_steps: u64,
    /// Host-side link counters at the end.
    pub link: LinkStats,
    /// Device counters at the start (after arming) and at the end.
    pub device_counters: (Counters, Counters),
    /// Why it stopped, if it stopped normally.
    pub stop: Option<StopReason>,
    /// Whether the final Disarm was confirmed.
    pub disarmed: bool,
    /// Whether the loop ran under real-time scheduling.
    pub realtime: bool,
}

impl DriveReport {
    /// Errors the device counted during the run (all five counters).
    pub fn device_errors(&self) -> u64 {
        let (a, b) = self.device_counters;
        let d = |x: u32, y: u32| u64::from(y.wrapping_sub(x));
        d(a.crc_errors, b.crc_errors)
            + d(a.framing_errors, b.framing_errors)
            + d(a.length_errors, b.length_errors)
            + d(a.seq_gaps, b.seq_gaps)
            + d(a.other_errors, b.other_errors)
    }
    /// Link errors seen by either end: device counters plus host decode errors.
    pub fn link_errors(&self) -> u64 {
        self.device_errors() + self.link.decode_errors
    }
}

/// Why the loop failed.
#[derive(Debug, Error)]
pub enum DriveError {
    /// A setting is out of range.
    #[error("drive configuration: {0}")]
    Config(String),
    /// The link failed (link loss, device fault, ...).
    #[error(transparent)]
    Link(#[from] LinkError),
    /// The controller returned an error.
    #[error("the controller failed at t = {t} s")]
    Controller {
        /// Loop time of the step, s.
        t: f64,
        /// The controller's error ([`TorqueController::Error`]).
        #[source]
        source: Box<dyn Error + Send + Sync>,
    },
    /// The controller returned a torque that is not finite.
    #[error("the controller returned a non-finite torque {torque:?} at t = {t} s")]
    NonFiniteTorque {
        /// Loop time of the step, s.
        t: f64,
        /// The torques returned, N m.
        torque: [f64; JOINTS],
    },
    /// A reading could not be converted.
    #[error(transparent)]
    Calibration(#[from] CalibrationError),
    /// The motor model rejected a torque.
    #[error(transparent)]
    Motor(#[from] MotorError),
    /// The robot model rejected a torque or speed.
    #[error("the robot model rejected a torque or speed")]
    Model(#[from] ModelError),
}

/// A failed run: the error and what was recorded until then.
#[derive(Debug, Error)]
#[error("the drive loop failed after {} steps", report.steps)]
pub struct DriveFailure {
    /// What went wrong.
    #[source]
    pub error: DriveError,
    /// The run until then.
    pub report: Box<DriveReport>,
}

/// First-order filtered finite difference (see the module documentation).
#[derive(Debug, Clone)]
pub struct VelocityFilter {
    tau_f: f64,
    prev: Option<([f64; JOINTS], u32)>,
    qd: [f64; JOINTS],
}

impl VelocityFilter {
    /// A filter with cut-off `cutoff_hz`.
    pub fn new(cutoff_hz: f64) -> Self {
        Self {
            tau_f: 1.0 / (2.0 * std::f64::consts::PI * cutoff_hz),
            prev: None,
            qd: [0.0; JOINTS],
        }
    }

    /// The current estimate.
    pub const fn qd(&self) -> [f64; JOINTS] {
        self.qd
    }

    /// Feeds angles sampled at device time `t_us`; returns the estimate.
    pub fn update(&mut self, q: &[f64; JOINTS], t_us: u32) -> [f64; JOINTS] {
        if let Some((pq, pt)) = self.prev {
            let dt = f64::from(t_us.wrapping_sub(pt)) * 1e-6;
            if dt <= 0.0 {
                return self.qd;
            }
            // Over a gap of a second the old sample says nothing; restart.
            if dt < 1.0 {
                let a = dt / (dt + self.tau_f);
                for ((v, (&qn, &qo)), _) in self.qd.iter_mut().zip(q.iter().zip(&pq)).zip(0..) {
                    *v += a * ((qn - qo) / dt - *v);
                }
            }
        }
        self.prev = Some((*q, t_us));
        self.qd
    }
}

fn sleep_until(deadline: Instant, spin: Duration) {
    loop {
        let now = Instant::now();
        if now >= deadline {
            return;
        }
        let left = deadline - now;
        if left > spin {
            std::thread::sleep(left - spin);
        } else {
            std::hint::spin_loop();
        }
    }
}

fn fail(error: impl Into<DriveError>, report: DriveReport) -> DriveFailure {
    DriveFailure {
        error: error.into(),
        report: Box::new(report),
    }
}

struct Step {
    tau_req: [f64; JOINTS],
    tau: [f64; JOINTS],
    duty: [i16; JOINTS],
    clipped: u8,
}

fn compute<C: TorqueController + ?Sized>(
    robot: &Robot,
    motor: &MotorModel,
    controller: &mut C,
    t: f64,
    q: &[f64; JOINTS],
    qd: &[f64; JOINTS],
) -> Result<Step, DriveError> {
    let mut tau_req = [0.0; JOINTS];
    controller
        .torques(t, q, qd, &mut tau_req)
        .map_err(|e| DriveError::Controller {
            t,
            source: Box::new(e),
        })?;
    if tau_req.iter().any(|v| !v.is_finite()) {
        return Err(DriveError::NonFiniteTorque { t, torque: tau_req });
    }
    let mut tau = tau_req;
    // Eq (52): every commanded torque inside the torque-speed envelope.
    let mask = robot.clip_torques(&mut tau, qd)?;
    let (duty, _) = motor.duties(&tau, qd)?;
    Ok(Step {
        tau_req,
        tau,
        duty,
        clipped: (mask & 0x3F) as u8,
    })
}

/// Runs the loop on a handshaken link: arms, drives until the duration or
/// the stop flag, disarms. See the module documentation.
pub fn drive<C: TorqueController + ?Sized>(
    link: &mut Link,
    robot: &Robot,
    controller: &mut C,
    cfg: &DriveConfig,
    stop: &AtomicBool,
) -> Result<DriveReport, DriveFailure> {
    let mut report = DriveReport::default();
    if let Err(e) = cfg.validate() {
        return Err(fail(e, report));
    }
    if let Some(dev) = link.device() {
        if let Err(e) = check_watchdog(cfg.rate_hz, dev.ack.watchdog_ms) {
            return Err(fail(e, report));
        }
    }
    let two_periods = Duration::from_secs_f64(2.0 / cfg.rate_hz);
    if link.config().telemetry_timeout < two_periods {
        return Err(fail(
            DriveError::Config(format!(
                "the telemetry timeout {:?} must span at least two periods ({two_periods:?}) at {} Hz (docs/protocol.md section 7); raise the rate or the timeout",
                link.config().telemetry_timeout,
                cfg.rate_hz
            )),
            report,
        ));
    }
    let motor = match MotorModel::new(&robot.actuators) {
        Ok(m) => m,
        Err(e) => return Err(fail(e, report)),
    };
    let period = Duration::from_secs_f64(1.0 / cfg.rate_hz);
    let miss_tolerance = period / 4;
    let guard = (period / 5).min(Duration::from_micros(200));
    if cfg.record {
        // The records of a run of known length are allocated before the
        // loop starts; a run until the stop flag grows them as it goes.
        if let Some(d) = cfg.duration {
            let steps = (d.as_secs_f64() * cfg.rate_hz).ceil() as usize + 1;
            report.records.reserve(steps);
        }
    }

    let rt_guard = cfg
        .realtime
        .then(|| crate::rt::enter_realtime(crate::rt::DRIVE_PRIORITY));
    report.realtime = rt_guard.as_ref().is_some_and(|g| g.granted());
    let armed = match link.arm() {
        Ok(t) => t,
        Err(e) => return Err(fail(e, report)),
    };
    report.device_counters = (armed.counters, armed.counters);
    let mut filter = VelocityFilter::new(cfg.velocity_cutoff_hz);
    let mut q = match cfg.calibration.angles(&armed.adc) {
        Ok(q) => q,
        Err(e) => return Err(finish_error(link, e.into(), report)),
    };
    let mut qd = filter.update(&q, 0);
    let mut last_adc = armed.adc;
    let mut last_status = armed.status.0;
    let mut last_ts = 0u32;
    let mut first_ts = true;
    let mut next = match compute(robot, &motor, controller, 0.0, &q, &qd) {
        Ok(s) => s,
        Err(e) => return Err(finish_error(link, e, report)),
    };

    let start = Instant::now();
    let mut k: u64 = 0;
    let stop_reason = loop {
        if stop.load(Ordering::SeqCst) {
            break StopReason::StopFlag;
        }
        let t_k = period.mul_f64(k as f64);
        if cfg.duration.is_some_and(|d| t_k >= d) {
            break StopReason::Duration;
        }
        let deadline = start + t_k;
        sleep_until(deadline, cfg.spin);
        let sent_at = Instant::now();
        let late = sent_at - deadline;
        if late > miss_tolerance {
            report.deadline_misses += 1;
        }
        let seq = match link.send_command(next.duty) {
            Ok(s) => s,
            Err(e) => return Err(lost(link, e, report)),
        };
        report.steps += 1;
        let sent_duty = next.duty;
        let (tau_req, tau, clipped) = (next.tau_req, next.tau, next.clipped);

        // Skip slots we are already too late for.
        let mut k_next = k + 1;
        let behind = sent_at.saturating_duration_since(start);
        let slot = (behind.as_secs_f64() / period.as_secs_f64()).floor() as u64;
        if slot >= k_next {
            report.deadline_misses += slot + 1 - k_next;
            k_next = slot + 1;
        }
        let next_deadline = start + period.mul_f64(k_next as f64);
        let wait_until = next_deadline.checked_sub(guard).unwrap_or(next_deadline);
        let got = match link.recv_telemetry(wait_until.max(sent_at)) {
            Ok(g) => g,
            Err(e) => return Err(lost(link, e, report)),
        };
        let mut telemetry_ok = false;
        let mut rtt = None;
        if let Some((m, t)) = got {
            telemetry_ok = t.ack_seq == seq;
            if telemetry_ok {
                rtt = Some(sent_at.elapsed().as_secs_f64());
            }
            match cfg.calibration.angles(&t.adc) {
                Ok(v) => q = v,
                Err(e) => return Err(finish_error(link, e.into(), report)),
            }
            if first_ts {
                // The Arm's telemetry was taken as time 0 of the filter.
                filter = VelocityFilter::new(cfg.velocity_cutoff_hz);
                first_ts = false;
            }
            qd = filter.update(&q, m.timestamp_us);
            last_adc = t.adc;
            last_status = t.status.0;
            last_ts = m.timestamp_us;
            report.device_counters.1 = t.counters;
        }
        if !telemetry_ok {
            report.missing_telemetry += 1;
        }
        if clipped != 0 {
            report.clipped_steps += 1;
        }
        if cfg.record {
            report.records.push(DriveRecord {
                step: k,
                t: t_k.as_secs_f64(),
                lateness: late.as_secs_f64(),
                seq,
                duty: sent_duty,
                telemetry_ok,
                rtt,
                device_time_us: last_ts,
                adc: last_adc,
                status: last_status,
                q,
                qd,
                tau_requested: tau_req,
                tau,
                clipped,
            });
        }
        let t_next = period.mul_f64(k_next as f64).as_secs_f64();
        next = match compute(robot, &motor, controller, t_next, &q, &qd) {
            Ok(s) => s,
            Err(e) => return Err(finish_error(link, e, report)),
        };
        k = k_next;
    };
    report.stop = Some(stop_reason);
    report.link = link.stats();
    match link.disarm() {
        Ok(t) => {
            report.disarmed = true;
            report.device_counters.1 = t.counters;
            Ok(report)
        }
        Err(e) => Err(fail(e, report)),
    }
}

/// Link loss or device fault: stop commanding, keep the report.
fn lost(link: &mut Link, e: LinkError, mut report: DriveReport) -> DriveFailure {
    report.link = link.stats();
    fail(e, report)
}

/// A host-side error with the link still up: disarm, then fail.
fn finish_error(link: &mut Link, e: DriveError, mut report: DriveReport) -> DriveFailure {
    report.disarmed = link.disarm().is_ok();
    report.link = link.stats();
    fail(e, report)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    /// A controller error of its own type.
    #[derive(Debug, Error)]
    #[error("no torques for {what}")]
    struct Refusal {
        what: &'static str,
    }

    /// Refuses every step.
    struct Refusing;

    impl TorqueController for Refusing {
        type Error = Refusal;

        fn torques(
            &mut self,
            _t: f64,
            _q: &[f64; JOINTS],
            _qd: &[f64; JOINTS],
            _out: &mut [f64; JOINTS],
        ) -> Result<(), Refusal> {
            Err(Refusal { what: "this test" })
        }
    }

    /// Gives a NaN torque on joint 2.
    struct NotFinite;

    impl TorqueController for NotFinite {
        type Error = std::convert::Infallible;

        fn torques(
            &mut self,
            _t: f64,
            _q: &[f64; JOINTS],
            _qd: &[f64; JOINTS],
            out: &mut [f64; JOINTS],
        ) -> Result<(), Self::Error> {
            *out = [0.0; JOINTS];
            out[2] = f64::NAN;
            Ok(())
        }
    }

    /// The messages of `e` and its sources, outermost first.
    fn chain(e: &dyn Error) -> Vec<String> {
        let mut out = vec![e.to_string()];
        let mut next = e.source();
        while let Some(s) = next {
            out.push(s.to_string());
            next = s.source();
        }
        out
    }

    #[test]
    fn a_controller_error_is_the_drive_errors_source_and_printed_once() {
        let robot = Robot::scout();
        let motor = MotorModel::new(&robot.actuators).unwrap();
        let zero = [0.0; JOINTS];
        let Err(e) = compute(&robot, &motor, &mut Refusing, 0.25, &zero, &zero) else {
            panic!("a refusing controller gave torques");
        };
        assert_eq!(
            chain(&e),
            [
                "the controller failed at t = 0.25 s",
                "no torques for this test"
            ]
        );
        let source = e.source().and_then(|s| s.downcast_ref::<Refusal>());
        assert!(
            matches!(source, Some(Refusal { what: "this test" })),
            "{e:?}"
        );

        let Err(e) = compute(&robot, &motor, &mut NotFinite, 0.5, &zero, &zero) else {
            panic!("a NaN torque was accepted");
        };
        match e {
            DriveError::NonFiniteTorque { t, torque } => {
                assert_eq!(t, 0.5);
                assert!(torque[2].is_nan());
            }
            other => panic!("a NaN torque gave {other:?}"),
        }
    }
}
