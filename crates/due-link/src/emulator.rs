//! A device emulator: the Due's protocol over a pseudo-terminal, with the
//! simulated Scout behind it.
//!
//! [`Emulator::spawn`] opens a pty pair (`serialport::TTYPort::pair`), keeps
//! the master end and both file descriptors, and runs one thread that
//!
//! 1. integrates the plant ([`crate::emulator_plant::EmulatorPlant`], RK4 at a fine step,
//!    default 0.1 ms) on the device clock, with the applied duties held
//!    between Commands, and checks the device's link watchdog at the end of
//!    every plant step;
//! 2. reads the bytes the host writes to the pty's other end (its path is
//!    [`Emulator::path`]), runs them through the optional fault injection
//!    ([`crate::faults`]), the [`Framer`] and the device state machine
//!    [`Device`] (watchdog 50 ms by default);
//! 3. answers with the device's replies. The ADC readings in Telemetry are
//!    the plant's joint angles through the inverse calibration
//!    ([`Calibration::counts_saturating`]), plus optional seeded noise,
//!    sampled when the message is handled, just before the new duties apply.
//!
//! It records every Command the device applied and every change of its
//! outputs ([`EmulatorLog`]), so tests can check that no corrupted command
//! was ever applied and how fast the outputs went to zero.
//!
//! Fault injection beyond bytes: `stall` stops the whole loop (no reads, no
//! replies, no watchdog checks) for its duration while the plant keeps
//! moving with the held outputs; a stall of at least the hardware watchdog
//! period (250 ms) is taken as the Due's hardware watchdog resetting the
//! chip at that point: outputs zero, a fresh [`Device`] that latches
//! `HW_WATCHDOG_RESET` at boot. `disconnect` closes the device's end of the
//! pty, so the host sees end of file / hang-up, and ends the thread.
//!
//! By default the joints are braked while the device is not Armed
//! ([`EmulatorConfig::brake_when_disarmed`]), so that a connection starts from
//! the configured pose at rest.
//!
//! The device clock (its `micros()`, the watchdog, the plant's time) is
//! [`EmulatorConfig::clock`]. By default ([`Clock::Wall`]) it is the wall
//! clock since the start less the times the operating system froze the
//! emulator thread for more than [`FREEZE_THRESHOLD`] (a busy or virtual
//! machine): a real Due is not stopped by the host's scheduler, so such a
//! freeze must not trip its watchdog. Freezes are logged
//! ([`EmulatorLog::freezes`]); the injected `stall` is not one. A
//! [`Clock::Simulated`] clock moves only when its owner moves it
//! ([`SimulatedClock::advance`]): the device then lives through exactly the
//! time it is given, plant step by plant step, however loaded the machine,
//! and answers the host at once (the host's own timeouts stay on the wall
//! clock).
//!
//! The firmware sends nothing while DTR is low; a pty has no DTR line, so
//! the emulator always answers.

use std::collections::VecDeque;
use std::io::{self, Read, Write};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serialport::{SerialPort, TTYPort};
use thiserror::Error;

use crate::calibration::Calibration;
use crate::device::{Device, DeviceConfig, LinkState};
use crate::emulator_plant::{EmulatorPlant, EmulatorPlantError, DEFAULT_PLANT_STEP};
use crate::faults::{Corrupter, CorruptionStats, FaultSpec};
use crate::framer::Framer;
use crate::message::{Body, Counters, FaultCode, Message, Status};
use crate::JOINTS;

/// Period of the Due's hardware watchdog (SAM3X WDT as the firmware sets it).
pub const HW_WATCHDOG: Duration = Duration::from_millis(250);

/// Settings of an emulator.
#[derive(Debug, Clone)]
pub struct EmulatorConfig {
    /// The device's properties (watchdog period etc.).
    pub device: DeviceConfig,
    /// Faults to inject.
    pub faults: FaultSpec,
    /// Seed of the fault and noise generators.
    pub seed: u64,
    /// Plant integration step, seconds.
    pub plant_step: f64,
    /// Initial joint angles (rad), at rest.
    pub q0: [f64; JOINTS],
    /// ADC noise: each reading gets a uniform integer in `-n..=n` counts added.
    pub adc_noise_counts: u16,
    /// Potentiometer calibration (its inverse makes the ADC readings).
    pub calibration: Calibration,
    /// The robot; `None` for the Scout.
    pub robot: Option<scout_dyn::Robot>,
    /// Most applied commands and output changes kept in the log.
    pub log_limit: usize,
    /// While the device is not Armed the joints are held still (the plant
    /// is not integrated and its speeds are zero), as by a holding brake or
    /// self-locking gears; `false` lets the unpowered arm fall under gravity.
    pub brake_when_disarmed: bool,
    /// Run the emulator thread under `SCHED_FIFO` if allowed ([`crate::rt`]).
    /// Default: in optimised builds only; an unoptimised build cannot keep
    /// the plant in real time and would spin at real-time priority.
    pub realtime: bool,
    /// Where the device's time comes from (default: the wall clock).
    pub clock: Clock,
}

/// Where the emulated device's time comes from (see the module docs).
#[derive(Debug, Clone, Default)]
pub enum Clock {
    /// The wall clock since the start, less the freezes of the emulator
    /// thread: the device lives in real time.
    #[default]
    Wall,
    /// A clock that its owner moves on.
    Simulated(SimulatedClock),
}

/// A device clock that moves only by [`SimulatedClock::advance`], shared by
/// the emulator and its owner (clones share the time).
#[derive(Debug, Clone, Default)]
pub struct SimulatedClock(Arc<AtomicU64>);

impl SimulatedClock {
    /// A clock at zero.
    pub fn new() -> Self {
        Self::default()
    }

    /// Time since the start.
    pub fn now(&self) -> Duration {
        Duration::from_nanos(self.0.load(Ordering::SeqCst))
    }

    /// Moves the clock on by `by` (saturating at about 584 years).
    pub fn advance(&self, by: Duration) {
        let by = u64::try_from(by.as_nanos()).unwrap_or(u64::MAX);
        let _ = self
            .0
            .fetch_update(Ordering::SeqCst, Ordering::SeqCst, |t| {
                Some(t.saturating_add(by))
            });
    }
}

impl Default for EmulatorConfig {
    fn default() -> Self {
        Self {
            device: DeviceConfig::default(),
            faults: FaultSpec::none(),
            seed: 0,
            plant_step: DEFAULT_PLANT_STEP,
            q0: [0.0; JOINTS],
            adc_noise_counts: 0,
            calibration: Calibration::default(),
            robot: None,
            log_limit: 2_000_000,
            brake_when_disarmed: true,
            realtime: !cfg!(debug_assertions),
            clock: Clock::Wall,
        }
    }
}

/// Errors of the emulator.
#[derive(Debug, Error)]
pub enum EmulatorError {
    /// The pseudo-terminal could not be opened.
    #[error("cannot open a pseudo-terminal")]
    Pty(#[from] serialport::Error),
    /// The plant could not be built or integrated.
    #[error("the emulated plant failed")]
    Plant(#[from] EmulatorPlantError),
    /// Reading or writing the pty failed.
    #[error("pty I/O failed")]
    Io(#[from] io::Error),
    /// The emulator thread could not be started or panicked.
    #[error("emulator thread: {0}")]
    Thread(String),
}

/// A Command the device applied.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AppliedCommand {
    /// When, since the emulator's start.
    pub at: Duration,
    /// The Command's sequence number.
    pub seq: u16,
    /// The duties applied.
    pub duty: [i16; JOINTS],
}

/// A change of the device's outputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OutputChange {
    /// When, since the emulator's start.
    pub at: Duration,
    /// The outputs from then on.
    pub outputs: [i16; JOINTS],
    /// The device's state from then on.
    pub state: LinkState,
}

/// What the emulator did, shared with its owner.
#[derive(Debug, Clone, Default)]
pub struct EmulatorLog {
    /// Commands applied, in order.
    pub applied: Vec<AppliedCommand>,
    /// Output changes, in order.
    pub outputs: Vec<OutputChange>,
    /// Fault messages sent (code, when).
    pub faults: Vec<(FaultCode, Duration)>,
    /// The device's counters.
    pub counters: Counters,
    /// Corruption done to host -> device bytes.
    pub rx_corruption: CorruptionStats,
    /// Corruption done to device -> host bytes.
    pub tx_corruption: CorruptionStats,
    /// Frames received (valid or not).
    pub frames_in: u64,
    /// Frames sent.
    pub frames_out: u64,
    /// Plant steps taken.
    pub plant_steps: u64,
    /// Plant joint angles at the last update.
    pub q: [f64; JOINTS],
    /// Plant joint speeds at the last update.
    pub qd: [f64; JOINTS],
    /// Largest lag of the plant behind the device clock seen, seconds.
    pub max_plant_lag: f64,
    /// Hardware-watchdog resets emulated (stalls of 250 ms or more).
    pub resets: u32,
    /// The device end was closed (disconnect fault or [`Emulator::disconnect`]).
    pub disconnected: bool,
    /// Why the thread ended, if it ended on an error.
    pub error: Option<String>,
    /// Whether the thread ran under real-time scheduling.
    pub realtime: bool,
    /// Freezes of the emulator thread (device time, length) excluded from
    /// the device clock ([`FREEZE_THRESHOLD`]).
    pub freezes: Vec<(Duration, Duration)>,
}

#[derive(Debug, Default)]
struct Shared {
    log: Mutex<EmulatorLog>,
    stop: AtomicBool,
    disconnect: AtomicBool,
}

impl Shared {
    fn log(&self) -> MutexGuard<'_, EmulatorLog> {
        match self.log.lock() {
            Ok(g) => g,
            Err(p) => p.into_inner(),
        }
    }
}

/// A running emulator; dropping it stops the thread and closes the pty.
#[derive(Debug)]
pub struct Emulator {
    path: String,
    shared: Arc<Shared>,
    thread: Option<JoinHandle<Result<(), EmulatorError>>>,
}

impl Emulator {
    /// Opens a pty and starts the emulator thread.
    pub fn spawn(cfg: EmulatorConfig) -> Result<Self, EmulatorError> {
        let (master, slave) = TTYPort::pair()?;
        let path = slave
            .name()
            .ok_or_else(|| EmulatorError::Thread("the pty has no path".into()))?;
        let robot = cfg.robot.clone().unwrap_or_else(scout_dyn::Robot::scout);
        let plant = EmulatorPlant::new(robot, cfg.q0, cfg.plant_step)?;
        let shared = Arc::new(Shared::default());
        let sh = Arc::clone(&shared);
        let thread = std::thread::Builder::new()
            .name("due-emulator".into())
            .spawn(move || {
                let rt = cfg
                    .realtime
                    .then(|| crate::rt::enter_realtime(crate::rt::EMULATOR_PRIORITY));
                sh.log().realtime = rt.as_ref().is_some_and(|g| g.granted());
                let r = run(master, slave, plant, cfg, &sh);
                let mut log = sh.log();
                if let Err(e) = &r {
                    log.error = Some(message_chain(e));
                }
                r
            })
            .map_err(|e| EmulatorError::Thread(e.to_string()))?;
        Ok(Self {
            path,
            shared,
            thread: Some(thread),
        })
    }

    /// Path of the pty end the host opens (e.g. `/dev/pts/3`).
    pub fn path(&self) -> &str {
        &self.path
    }

    /// A copy of the log so far.
    pub fn log(&self) -> EmulatorLog {
        self.shared.log().clone()
    }

    /// Runs `f` on the log without copying it.
    pub fn with_log<R>(&self, f: impl FnOnce(&EmulatorLog) -> R) -> R {
        f(&self.shared.log())
    }

    /// Whether the thread is still running.
    pub fn is_running(&self) -> bool {
        self.thread.as_ref().is_some_and(|t| !t.is_finished())
    }

    /// Closes the device's end of the pty now (as unplugging the Due).
    pub fn disconnect(&self) {
        self.shared.disconnect.store(true, Ordering::SeqCst);
    }

    /// Stops the thread and returns the final log.
    pub fn stop(mut self) -> Result<EmulatorLog, EmulatorError> {
        let r = self.join();
        let log = self.log();
        r.map(|()| log)
    }

    fn join(&mut self) -> Result<(), EmulatorError> {
        self.shared.stop.store(true, Ordering::SeqCst);
        match self.thread.take() {
            Some(t) => match t.join() {
                Ok(r) => r,
                Err(_) => Err(EmulatorError::Thread("the emulator thread panicked".into())),
            },
            None => Ok(()),
        }
    }
}

impl Drop for Emulator {
    fn drop(&mut self) {
        let _ = self.join();
    }
}

struct Core<'a> {
    cfg: EmulatorConfig,
    shared: &'a Shared,
    device: Device,
    plant: EmulatorPlant,
    start: Instant,
    /// The plant's step.
    step: Duration,
    /// The device time the plant has reached (whole steps).
    plant_time: Duration,
    master: TTYPort,
    tx_corrupter: Option<Corrupter>,
    noise: ChaCha8Rng,
    /// Delayed frames and the device time they are due.
    tx_queue: VecDeque<(Duration, Vec<u8>)>,
    scratch: Vec<u8>,
    last_outputs: [i16; JOINTS],
    last_state: LinkState,
    /// Total time the thread was frozen (excluded from the device clock).
    frozen: Duration,
    /// Wall time since the start at the last clock reading.
    last_wall: Duration,
    /// Device time at the last clock reading.
    last_device: Duration,
    /// Inside the injected stall (its time is the device's own).
    in_stall: bool,
}

/// A gap between two iterations of the emulator loop longer than this is
/// the operating system freezing the emulator's thread (or the whole
/// machine), not time the emulated device lived through: its clock pauses.
pub const FREEZE_THRESHOLD: Duration = Duration::from_millis(20);

fn micros(d: Duration) -> u32 {
    // Wraps every 2^32 us like the Due's micros().
    (d.as_micros() & 0xFFFF_FFFF) as u32
}

impl Core<'_> {
    /// The device clock now (see [`Clock`]); never runs backwards.
    fn now(&mut self) -> Duration {
        let t = match &self.cfg.clock {
            Clock::Wall => self.wall_device_time(Instant::now()),
            Clock::Simulated(c) => c.now(),
        };
        let t = t.max(self.last_device);
        self.last_device = t;
        t
    }

    /// The device time at wall time `at`: time since the start, less the
    /// freezes of the emulator thread (see [`FREEZE_THRESHOLD`]).
    fn wall_device_time(&mut self, at: Instant) -> Duration {
        let wall = at.saturating_duration_since(self.start);
        if wall > self.last_wall {
            let jump = wall - self.last_wall;
            if jump > FREEZE_THRESHOLD && !self.in_stall {
                self.frozen += jump;
                let when = wall.saturating_sub(self.frozen);
                self.shared.log().freezes.push((when, jump));
            }
            self.last_wall = wall;
        }
        wall.saturating_sub(self.frozen)
    }

    fn braked(&self) -> bool {
        self.cfg.brake_when_disarmed && self.device.state() != LinkState::Armed
    }

    /// Integrates the plant up to device time `to` in whole steps with the
    /// outputs held, at most `max_steps` steps, and runs the link watchdog
    /// at the end of each step (not inside the injected stall, when the
    /// firmware hangs): it trips at the step where it expires, the outputs
    /// zero from there, however late this runs. Braked (see
    /// [`EmulatorConfig::brake_when_disarmed`]) the joints are held still.
    fn advance(&mut self, to: Duration, max_steps: u64) -> Result<(), EmulatorError> {
        let mut n = 0;
        while self.plant_time + self.step <= to && n < max_steps {
            if self.braked() {
                // Not Armed: no watchdog to run, whole steps at once.
                let steps = (to - self.plant_time).as_nanos() / self.step.as_nanos().max(1);
                self.plant_time += self.step * u32::try_from(steps).unwrap_or(u32::MAX);
                self.plant.hold_until(self.plant_time.as_secs_f64());
                break;
            }
            let duty = self.device.outputs();
            self.plant.step(&duty)?;
            self.plant_time += self.step;
            n += 1;
            if self.in_stall {
                continue;
            }
            let at = self.plant_time;
            let r = self.device.tick(micros(at));
            if !r.is_empty() {
                self.note_outputs(at);
                self.send(r.to_vec(), at)?;
            }
        }
        let lag = to.saturating_sub(self.plant_time).as_secs_f64();
        let mut log = self.shared.log();
        log.plant_steps += n;
        if lag > log.max_plant_lag {
            log.max_plant_lag = lag;
        }
        Ok(())
    }

    /// Whether the plant has reached device time `at` (within a step).
    fn caught_up(&self, at: Duration) -> bool {
        self.plant_time + self.step > at
    }

    fn adc(&mut self) -> [u16; JOINTS] {
        let (mut adc, _) = self.cfg.calibration.counts_saturating(&self.plant.q());
        let n = i32::from(self.cfg.adc_noise_counts);
        if n > 0 {
            let full = i32::from(self.cfg.calibration.full_scale());
            for a in &mut adc {
                let v = i32::from(*a) + self.noise.random_range(-n..=n);
                *a = u16::try_from(v.clamp(0, full)).unwrap_or(0);
            }
        }
        adc
    }

    fn note_outputs(&mut self, at: Duration) {
        let (o, s) = (self.device.outputs(), self.device.state());
        if o != self.last_outputs || s != self.last_state {
            self.last_outputs = o;
            self.last_state = s;
            let mut log = self.shared.log();
            if log.outputs.len() < self.cfg.log_limit {
                log.outputs.push(OutputChange {
                    at,
                    outputs: o,
                    state: s,
                });
            }
        }
    }

    fn send(&mut self, replies: impl IntoIterator<Item = Message>, at: Duration) -> io::Result<()> {
        for m in replies {
            if let Body::Fault(f) = m.body {
                self.shared.log().faults.push((f.code, at));
            }
            let frame = m.encode_frame();
            let corrupt_now = at >= self.cfg.faults.from;
            let bytes = match &mut self.tx_corrupter {
                Some(c) if corrupt_now => {
                    self.scratch.clear();
                    c.apply(&frame, &mut self.scratch);
                    std::mem::take(&mut self.scratch)
                }
                _ => frame,
            };
            if self.cfg.faults.delay.is_zero() {
                self.write(&bytes)?;
                self.scratch = bytes;
            } else {
                self.tx_queue.push_back((at + self.cfg.faults.delay, bytes));
            }
        }
        Ok(())
    }

    fn write(&mut self, bytes: &[u8]) -> io::Result<()> {
        if bytes.is_empty() {
            return Ok(());
        }
        let _ = self.master.set_timeout(Duration::from_millis(5));
        match self.master.write_all(bytes) {
            Ok(()) => {
                let mut log = self.shared.log();
                log.frames_out += 1;
                if let Some(c) = &self.tx_corrupter {
                    log.tx_corruption = c.stats();
                }
                Ok(())
            }
            // Nobody reads the other end and its buffer is full: the frame
            // is lost, as on a USB line nobody listens to.
            Err(e) if e.kind() == io::ErrorKind::TimedOut => Ok(()),
            Err(e) => Err(e),
        }
    }

    fn flush_due(&mut self, now: Duration) -> io::Result<()> {
        while let Some((due, _)) = self.tx_queue.front() {
            if *due > now {
                break;
            }
            if let Some((_, bytes)) = self.tx_queue.pop_front() {
                self.write(&bytes)?;
            }
        }
        Ok(())
    }

    fn handle_frame(&mut self, frame: &[u8]) -> Result<(), EmulatorError> {
        let at = self.now();
        self.advance(at, u64::MAX)?;
        let adc = self.adc();
        let us = micros(at);
        self.shared.log().frames_in += 1;
        let replies = match Message::decode(frame) {
            Ok(m) => {
                let r = self.device.on_message(us, &m, &adc);
                if let Body::Command(_) = m.body {
                    let applied = r.iter().any(|reply| match reply.body {
                        Body::Telemetry(t) => {
                            t.ack_seq == m.seq
                                && t.status.has(Status::ARMED)
                                && !t.status.has(Status::REJECTED)
                        }
                        _ => false,
                    });
                    if applied {
                        let duty = self.device.outputs();
                        let mut log = self.shared.log();
                        if log.applied.len() < self.cfg.log_limit {
                            log.applied.push(AppliedCommand {
                                at,
                                seq: m.seq,
                                duty,
                            });
                        }
                    }
                }
                r
            }
            Err(_) => self.device.on_frame(us, frame, &adc),
        };
        self.note_outputs(at);
        self.shared.log().counters = self.device.counters();
        self.send(replies.to_vec(), at)?;
        Ok(())
    }

    /// The stall fault: the loop hangs until device time `until`; the
    /// plant keeps its outputs until the hardware watchdog would reset the
    /// chip.
    fn stall(&mut self, until: Duration) -> Result<(), EmulatorError> {
        let began = self.now();
        let reset_at = began + HW_WATCHDOG;
        let mut reset = false;
        while self.now() < until && !self.shared.stop.load(Ordering::SeqCst) {
            std::thread::sleep(Duration::from_millis(1));
            let now = self.now();
            if !reset && now >= reset_at {
                // The chip resets: outputs go to zero at once.
                self.advance(reset_at, u64::MAX)?;
                self.device = Device::new(self.cfg.device);
                reset = true;
                self.shared.log().resets += 1;
                self.note_outputs(reset_at);
            }
            self.advance(now, u64::MAX)?;
        }
        if reset {
            let at = self.now();
            let r = self
                .device
                .raise_fault(micros(at), FaultCode::HW_WATCHDOG_RESET, 0);
            self.send(r.to_vec(), at)?;
        }
        Ok(())
    }
}

fn run(
    master: TTYPort,
    slave: TTYPort,
    plant: EmulatorPlant,
    cfg: EmulatorConfig,
    shared: &Shared,
) -> Result<(), EmulatorError> {
    let start = Instant::now();
    let faults = cfg.faults;
    let mut rx_corrupter =
        (faults.dir.rx() && faults.corrupts_bytes()).then(|| Corrupter::new(&faults, cfg.seed));
    let tx_corrupter = (faults.dir.tx() && faults.corrupts_bytes())
        .then(|| Corrupter::new(&faults, cfg.seed ^ 0x7478_7478_7478_7478));
    let step = Duration::from_secs_f64(plant.step_size());
    let mut core = Core {
        device: Device::new(cfg.device),
        noise: ChaCha8Rng::seed_from_u64(cfg.seed ^ 0x6E6F_6973_6500_0000),
        cfg,
        shared,
        plant,
        start,
        step,
        plant_time: Duration::ZERO,
        master,
        tx_corrupter,
        tx_queue: VecDeque::new(),
        scratch: Vec::with_capacity(128),
        last_outputs: [0; JOINTS],
        last_state: LinkState::Disconnected,
        frozen: Duration::ZERO,
        last_wall: Duration::ZERO,
        last_device: Duration::ZERO,
        in_stall: false,
    };
    let mut framer = Framer::new();
    let mut buf = [0u8; 1024];
    let mut rx = Vec::with_capacity(2048);
    let mut stall_pending = faults.stall;
    let result = loop {
        if shared.stop.load(Ordering::SeqCst) {
            break Ok(());
        }
        let now = core.now();
        if shared.disconnect.load(Ordering::SeqCst) || faults.disconnect.is_some_and(|at| now >= at)
        {
            break Ok(());
        }
        if let Some((dur, at)) = stall_pending {
            if now >= at {
                stall_pending = None;
                core.in_stall = true;
                let r = core.stall(at + dur);
                core.in_stall = false;
                r?;
                continue;
            }
        }
        core.flush_due(now)?;
        // Bounded catch-up so that I/O is served even if the plant lags.
        core.advance(now, 200)?;
        if core.caught_up(now) {
            let r = core.device.tick(micros(now));
            if !r.is_empty() {
                core.note_outputs(now);
                core.send(r.to_vec(), now)?;
            }
        }
        {
            let mut log = shared.log();
            log.q = core.plant.q();
            log.qd = core.plant.qd();
        }
        // Sleep in the read until the next plant step (or the next delayed
        // frame), at most 1 ms; a simulated clock is polled every 1 ms.
        let to_next = match &core.cfg.clock {
            _ if !core.caught_up(now) => Duration::ZERO,
            Clock::Wall => (core.plant_time + step).saturating_sub(core.now()),
            Clock::Simulated(_) => Duration::from_millis(1),
        };
        let mut wait = to_next.min(Duration::from_millis(1));
        if let Some((due, _)) = core.tx_queue.front() {
            let due = *due;
            wait = wait.min(due.saturating_sub(core.now()));
        }
        let _ = core.master.set_timeout(wait);
        match core.master.read(&mut buf) {
            Ok(0) => {
                // The pty reports no data: nobody holds the other end. We
                // hold it ourselves, so this does not happen; wait anyway.
                std::thread::sleep(Duration::from_micros(100));
            }
            Ok(n) => {
                let data = buf.get(..n).unwrap_or(&[]);
                rx.clear();
                match &mut rx_corrupter {
                    Some(c) if core.now() >= faults.from => {
                        c.apply(data, &mut rx);
                        shared.log().rx_corruption = c.stats();
                    }
                    _ => rx.extend_from_slice(data),
                }
                for &b in &rx {
                    match framer.push(b) {
                        None => {}
                        Some(Ok(frame)) => core.handle_frame(frame)?,
                        Some(Err(e)) => {
                            let at = core.now();
                            let r = core.device.on_frame_error(micros(at), &e);
                            core.shared.log().counters = core.device.counters();
                            core.note_outputs(at);
                            core.send(r.to_vec(), at)?;
                        }
                    }
                }
            }
            Err(e) if e.kind() == io::ErrorKind::TimedOut => {}
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            Err(e) => break Err(EmulatorError::Io(e)),
        }
    };
    // Closing: outputs to zero (the device is gone), then both fds close.
    core.device = Device::new(core.cfg.device);
    let at = core.now();
    core.note_outputs(at);
    shared.log().disconnected = true;
    drop(core);
    drop(slave);
    result
}

/// The messages of `e` and its sources, outermost first, joined by ": "
/// (each error's own message names only its own level).
fn message_chain(e: &dyn std::error::Error) -> String {
    let mut out = e.to_string();
    let mut next = e.source();
    while let Some(s) = next {
        out.push_str(": ");
        out.push_str(&s.to_string());
        next = s.source();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use scout_dyn::ModelError;

    #[test]
    fn an_error_chain_names_each_cause_once() {
        let model = || ModelError::NonFinite { name: "q".into() };
        let e = EmulatorError::Plant(EmulatorPlantError::Model(model()));
        let text = message_chain(&e);
        let cause = model().to_string();
        assert_eq!(text.matches(cause.as_str()).count(), 1, "{text}");
        assert!(
            text.starts_with("the emulated plant failed: the dynamics failed: "),
            "{text}"
        );
    }
}
