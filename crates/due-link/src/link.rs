//! The host end of the link (docs/protocol.md section 7), over the
//! `serialport` crate.
//!
//! * [`Link::open`] opens a port by path, or finds the Due by its USB
//!   VID:PID 2341:003E ([`PortSpec::Auto`]); it refuses 1200 baud (which
//!   erases and resets the Due into its bootloader), asserts DTR, clears
//!   stale input and sends a lone 0x00 to flush any partial frame.
//! * [`Link::handshake`] sends Hello and waits up to 500 ms for the matching
//!   HelloAck, twice more on silence, and checks versions and capabilities.
//! * [`Link::arm`], [`Link::disarm`], [`Link::send_command`] and
//!   [`Link::recv_telemetry`] (or [`Link::exchange`], both in one) run the
//!   connection. Every frame goes out in one `write` call.
//! * Link loss (section 7): a closed port or end of file, any I/O error other
//!   than a read timeout, or no valid Telemetry for the telemetry timeout
//!   (default 25 ms) while a Command is unanswered, all give
//!   [`LinkError::LinkLost`]; a Fault message or a Telemetry without `ARMED`
//!   while armed give [`LinkError::DeviceFault`] / [`LinkError::Disarmed`].
//!   After any of them the link refuses to command ([`LinkError::Closed`]);
//!   after a device fault it sends one Disarm first.
//!
//! Port enumeration uses `serialport::available_ports`, built without
//! libudev: on Linux it walks `/sys/class/tty` and still reads the USB
//! vendor and product ids from sysfs.

use std::io::{self, Read};
use std::time::{Duration, Instant};

use serialport::{SerialPort, SerialPortType};
use thiserror::Error;

use crate::framer::Framer;
use crate::message::{
    Body, Command, Counters, FaultCode, Hello, HelloAck, HelloResult, Message, Status, Telemetry,
};
use crate::{Version, JOINTS, PROTOCOL_VERSION};

/// USB vendor id of Arduino.
pub const DUE_VID: u16 = 0x2341;
/// USB product id of the Due's native USB port.
pub const DUE_PID: u16 = 0x003E;
/// The baud rate that resets the Due into its bootloader; never used.
pub const FORBIDDEN_BAUD: u32 = 1200;
/// Before declaring a telemetry timeout the host reads once more for up to
/// this long (an answer may be waiting if the host itself was descheduled).
pub const TIMEOUT_GRACE: Duration = Duration::from_millis(2);

/// Which port to open.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PortSpec {
    /// The only port with USB VID:PID 2341:003E.
    Auto,
    /// A device path (`/dev/ttyACM0`, `COM3`, a pty).
    Path(String),
}

impl std::str::FromStr for PortSpec {
    type Err = std::convert::Infallible;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Ok(if s == "auto" {
            PortSpec::Auto
        } else {
            PortSpec::Path(s.to_string())
        })
    }
}

/// Host-side settings.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkConfig {
    /// Baud rate (ignored by USB CDC; anything but 1200).
    pub baud: u32,
    /// How long to wait for a HelloAck (default 500 ms).
    pub hello_timeout: Duration,
    /// Hellos sent after the first when unanswered (default 2).
    pub hello_retries: u32,
    /// How long to wait for the Telemetry answering Arm or Disarm.
    pub reply_timeout: Duration,
    /// Link loss when no valid Telemetry arrives for this long while a
    /// Command is unanswered (default 25 ms, half the device watchdog).
    pub telemetry_timeout: Duration,
    /// Joint count the host expects (6).
    pub joint_count: u8,
    /// ADC resolution the host expects (12).
    pub adc_bits: u8,
    /// PWM resolution the host expects (12).
    pub pwm_bits: u8,
    /// Identifies this connection in Hello; `None` picks one from the clock.
    pub host_id: Option<u32>,
}

impl Default for LinkConfig {
    fn default() -> Self {
        Self {
            baud: 115_200,
            hello_timeout: Duration::from_millis(500),
            hello_retries: 2,
            reply_timeout: Duration::from_millis(100),
            telemetry_timeout: Duration::from_millis(25),
            joint_count: JOINTS as u8,
            adc_bits: 12,
            pwm_bits: 12,
            host_id: None,
        }
    }
}

/// Which link-loss rule fired.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum LossReason {
    /// The port closed or reached end of file.
    Closed,
    /// An I/O error other than a timeout.
    Io(String),
    /// No valid Telemetry within the timeout of an unanswered Command.
    TelemetryTimeout {
        /// How long since the oldest unanswered Command.
        waited: Duration,
    },
}

impl std::fmt::Display for LossReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LossReason::Closed => write!(f, "the port closed (Due unplugged or reset)"),
            LossReason::Io(e) => write!(f, "I/O error: {e}"),
            LossReason::TelemetryTimeout { waited } => write!(
                f,
                "no valid telemetry for {:.1} ms after a command",
                waited.as_secs_f64() * 1e3
            ),
        }
    }
}

/// Errors of the host link.
#[derive(Debug, Error)]
pub enum LinkError {
    /// 1200 baud was asked for.
    #[error("refusing to open at 1200 baud: it erases the Due and resets it into the bootloader; use 115200")]
    Baud1200,
    /// The port could not be opened (the reason is the error's source, so
    /// that a report of the whole chain names it once).
    #[error("cannot open {path} as a serial port")]
    Open {
        /// The path.
        path: String,
        /// Why.
        source: serialport::Error,
    },
    /// Listing ports failed.
    #[error("cannot list serial ports: {0}")]
    Enumerate(String),
    /// `auto` found no Due.
    #[error("no Arduino Due (USB 2341:003E) found; plug it into its native USB port or pass --port PATH")]
    NoDue,
    /// `auto` found several.
    #[error("several Arduino Dues found ({0}); pass --port PATH")]
    SeveralDues(String),
    /// No HelloAck after all tries.
    #[error("no answer from the Due after {tries} Hello messages")]
    NoAnswer {
        /// Hellos sent.
        tries: u32,
    },
    /// Major versions differ, or the device refused our version.
    #[error("protocol version mismatch: host {host}, device {device}; flash the firmware from this repository")]
    VersionMismatch {
        /// Ours.
        host: Version,
        /// The device's.
        device: Version,
    },
    /// The device's capabilities differ from what the host expects.
    #[error("the device reports {what} = {found}, the host expects {expected}; flash the firmware from this repository")]
    Capabilities {
        /// Which property.
        what: &'static str,
        /// Expected value.
        expected: u32,
        /// Reported value.
        found: u32,
    },
    /// Arm was not confirmed.
    #[error("arming failed: device status {status:#06x}, fault code {fault}")]
    ArmFailed {
        /// Status bits of the answer.
        status: u16,
        /// Latched fault.
        fault: u8,
    },
    /// No Telemetry answered an Arm or Disarm in time.
    #[error("no telemetry answered the {what} within {timeout:?}")]
    NoReply {
        /// Which message.
        what: &'static str,
        /// How long we waited.
        timeout: Duration,
    },
    /// The operation needs a handshake first.
    #[error("no handshake yet: call handshake() first")]
    NotHandshaken,
    /// The link was lost (docs/protocol.md section 7).
    #[error("link lost: {reason}; device counters {counters:?}")]
    LinkLost {
        /// Which rule fired.
        reason: LossReason,
        /// The device's counters in its last telemetry.
        counters: Counters,
    },
    /// The device latched a fault.
    #[error("device fault {code} (detail {detail}); the motors are stopped, re-run to re-arm")]
    DeviceFault {
        /// Fault code.
        code: u8,
        /// Code-specific detail.
        detail: u32,
    },
    /// The device disarmed on its own.
    #[error("the device disarmed unexpectedly (status {status:#06x}, fault {fault})")]
    Disarmed {
        /// Status bits.
        status: u16,
        /// Latched fault code.
        fault: u8,
    },
    /// The link was already declared lost or faulted.
    #[error("the link is closed after an earlier error; open a new one")]
    Closed,
}

impl LinkError {
    /// Whether this is link loss.
    pub fn is_link_lost(&self) -> bool {
        matches!(self, LinkError::LinkLost { .. })
    }
}

/// A serial port as listed by [`list_ports`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PortEntry {
    /// Device path.
    pub path: String,
    /// USB vendor and product id, if a USB port.
    pub usb: Option<(u16, u16)>,
    /// USB manufacturer and product strings, if known.
    pub description: Option<String>,
    /// Whether it is a Due's native USB port.
    pub is_due: bool,
}

/// Lists the serial ports (with USB VID:PID where known).
pub fn list_ports() -> Result<Vec<PortEntry>, LinkError> {
    // serialport's sysfs walk panics if the directory is missing (some
    // containers); report no ports instead.
    #[cfg(target_os = "linux")]
    if !std::path::Path::new("/sys/class/tty").is_dir() {
        return Ok(Vec::new());
    }
    let ports = serialport::available_ports().map_err(|e| LinkError::Enumerate(e.to_string()))?;
    Ok(ports
        .into_iter()
        .map(|p| {
            let (usb, description) = match &p.port_type {
                SerialPortType::UsbPort(u) => {
                    let d = [u.manufacturer.as_deref(), u.product.as_deref()]
                        .into_iter()
                        .flatten()
                        .collect::<Vec<_>>()
                        .join(" ");
                    (Some((u.vid, u.pid)), (!d.is_empty()).then_some(d))
                }
                SerialPortType::PciPort => (None, Some("PCI".to_string())),
                SerialPortType::BluetoothPort => (None, Some("Bluetooth".to_string())),
                SerialPortType::Unknown => (None, None),
            };
            PortEntry {
                is_due: usb == Some((DUE_VID, DUE_PID)),
                path: p.port_name,
                usb,
                description,
            }
        })
        .collect())
}

/// The path of the only connected Due.
pub fn find_due() -> Result<String, LinkError> {
    let dues: Vec<PortEntry> = list_ports()?.into_iter().filter(|p| p.is_due).collect();
    match dues.as_slice() {
        [] => Err(LinkError::NoDue),
        [one] => Ok(one.path.clone()),
        many => Err(LinkError::SeveralDues(
            many.iter()
                .map(|p| p.path.as_str())
                .collect::<Vec<_>>()
                .join(", "),
        )),
    }
}

/// What the device said in its HelloAck.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DeviceInfo {
    /// The device's protocol version.
    pub version: Version,
    /// The HelloAck.
    pub ack: HelloAck,
}

/// Host-side counters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LinkStats {
    /// Frames written.
    pub frames_out: u64,
    /// Frames received that decoded.
    pub frames_in: u64,
    /// Received frames that did not frame or decode (bad COBS, CRC, length).
    pub decode_errors: u64,
    /// Valid messages of a type the host did not expect.
    pub unexpected: u64,
    /// Telemetry answering an older Command than the last one sent.
    pub stale_telemetry: u64,
    /// The last Telemetry's device counters.
    pub device_counters: Counters,
}

/// The host end of the link.
pub struct Link {
    port: Box<dyn SerialPort>,
    path: String,
    cfg: LinkConfig,
    framer: Framer,
    clock: Instant,
    tx_seq: u16,
    host_id: u32,
    buf: [u8; 512],
    inbox: Vec<Message>,
    device: Option<DeviceInfo>,
    armed: bool,
    closed: bool,
    dtr_asserted: bool,
    unanswered_since: Option<Instant>,
    last_cmd_seq: Option<u16>,
    last_cmd_sent: Option<Instant>,
    stats: LinkStats,
}

impl std::fmt::Debug for Link {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Link")
            .field("path", &self.path)
            .field("armed", &self.armed)
            .field("closed", &self.closed)
            .field("stats", &self.stats)
            .finish_non_exhaustive()
    }
}

impl Link {
    /// Opens the port of `spec` (see the module documentation).
    pub fn open(spec: &PortSpec, cfg: LinkConfig) -> Result<Self, LinkError> {
        let path = match spec {
            PortSpec::Auto => find_due()?,
            PortSpec::Path(p) => p.clone(),
        };
        Self::open_path(&path, cfg)
    }

    /// Opens the port at `path`.
    pub fn open_path(path: &str, cfg: LinkConfig) -> Result<Self, LinkError> {
        if cfg.baud == FORBIDDEN_BAUD {
            return Err(LinkError::Baud1200);
        }
        let mut port = serialport::new(path, cfg.baud)
            .timeout(Duration::from_millis(10))
            .dtr_on_open(true)
            .open()
            .map_err(|source| LinkError::Open {
                path: path.to_string(),
                source,
            })?;
        // A pty has no modem lines: DTR cannot be set there, which is fine.
        let dtr_asserted = port.write_data_terminal_ready(true).is_ok();
        let _ = port.clear(serialport::ClearBuffer::Input);
        let clock = Instant::now();
        let host_id = cfg.host_id.unwrap_or_else(|| {
            let t = std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.subsec_nanos() ^ (d.as_secs() as u32));
            t ^ std::process::id().rotate_left(16)
        });
        let mut link = Self {
            port,
            path: path.to_string(),
            cfg,
            framer: Framer::new(),
            clock,
            tx_seq: 0,
            host_id,
            buf: [0; 512],
            inbox: Vec::new(),
            device: None,
            armed: false,
            closed: false,
            dtr_asserted,
            unanswered_since: None,
            last_cmd_seq: None,
            last_cmd_sent: None,
            stats: LinkStats::default(),
        };
        link.write_raw(&[0])?;
        Ok(link)
    }

    /// The port's path.
    pub fn path(&self) -> &str {
        &self.path
    }
    /// Whether DTR could be asserted (false on a pty, which has no DTR).
    pub const fn dtr_asserted(&self) -> bool {
        self.dtr_asserted
    }
    /// The configuration.
    pub const fn config(&self) -> &LinkConfig {
        &self.cfg
    }
    /// The device, after a successful handshake.
    pub const fn device(&self) -> Option<&DeviceInfo> {
        self.device.as_ref()
    }
    /// Whether the host believes the device armed.
    pub const fn is_armed(&self) -> bool {
        self.armed
    }
    /// Counters.
    pub const fn stats(&self) -> LinkStats {
        self.stats
    }
    /// Sequence number of the last Command sent.
    pub const fn last_command_seq(&self) -> Option<u16> {
        self.last_cmd_seq
    }

    fn timestamp(&self) -> u32 {
        (self.clock.elapsed().as_micros() & 0xFFFF_FFFF) as u32
    }

    fn lost(&mut self, reason: LossReason) -> LinkError {
        self.closed = true;
        self.armed = false;
        LinkError::LinkLost {
            reason,
            counters: self.stats.device_counters,
        }
    }

    fn io_loss(&mut self, e: &io::Error) -> LinkError {
        let reason = match e.kind() {
            io::ErrorKind::BrokenPipe
            | io::ErrorKind::UnexpectedEof
            | io::ErrorKind::ConnectionReset
            | io::ErrorKind::ConnectionAborted
            | io::ErrorKind::NotConnected => LossReason::Closed,
            _ => LossReason::Io(e.to_string()),
        };
        self.lost(reason)
    }

    fn write_raw(&mut self, bytes: &[u8]) -> Result<(), LinkError> {
        // One write call per frame (docs/protocol.md section 1).
        match self.port.write(bytes) {
            Ok(n) if n == bytes.len() => Ok(()),
            Ok(_) => Err(self.lost(LossReason::Io("short write".into()))),
            Err(e) => Err(self.io_loss(&e)),
        }
    }

    fn send(&mut self, body: Body) -> Result<u16, LinkError> {
        if self.closed {
            return Err(LinkError::Closed);
        }
        let seq = self.tx_seq;
        let m = Message {
            version: PROTOCOL_VERSION,
            seq,
            timestamp_us: self.timestamp(),
            body,
        };
        self.tx_seq = self.tx_seq.wrapping_add(1);
        let frame = m.encode_frame();
        self.write_raw(&frame)?;
        self.stats.frames_out += 1;
        Ok(seq)
    }

    /// Reads what is available (waiting at most `wait`) into the inbox.
    /// Returns Ok(()) on a timeout.
    fn pump(&mut self, wait: Duration) -> Result<(), LinkError> {
        let _ = self.port.set_timeout(wait);
        let n = match self.port.read(&mut self.buf) {
            Ok(0) => return Err(self.lost(LossReason::Closed)),
            Ok(n) => n,
            Err(e) if e.kind() == io::ErrorKind::TimedOut => return Ok(()),
            Err(e) if e.kind() == io::ErrorKind::Interrupted => return Ok(()),
            Err(e) => return Err(self.io_loss(&e)),
        };
        let mut decode_errors = 0u64;
        let mut inbox = std::mem::take(&mut self.inbox);
        for &b in self.buf.get(..n).unwrap_or(&[]) {
            match self.framer.push(b) {
                None => {}
                Some(Ok(frame)) => match Message::decode(frame) {
                    Ok(m) => inbox.push(m),
                    Err(_) => decode_errors += 1,
                },
                Some(Err(_)) => decode_errors += 1,
            }
        }
        self.inbox = inbox;
        self.stats.decode_errors += decode_errors;
        Ok(())
    }

    fn check_telemetry_timeout(&mut self) -> Result<(), LinkError> {
        let Some(since) = self.unanswered_since else {
            return Ok(());
        };
        if since.elapsed() <= self.cfg.telemetry_timeout {
            return Ok(());
        }
        // One last read before declaring the loss: if our own thread was
        // frozen past the deadline, the answer may be waiting in the port.
        if !self
            .inbox
            .iter()
            .any(|m| matches!(m.body, Body::Telemetry(_)))
        {
            self.pump(TIMEOUT_GRACE)?;
        }
        if self
            .inbox
            .iter()
            .any(|m| matches!(m.body, Body::Telemetry(_)))
        {
            return Ok(());
        }
        let waited = since.elapsed();
        Err(self.lost(LossReason::TelemetryTimeout { waited }))
    }

    /// Handles one received message; returns it if it is Telemetry.
    fn handle(&mut self, m: Message) -> Result<Option<(Message, Telemetry)>, LinkError> {
        self.stats.frames_in += 1;
        match m.body {
            Body::Telemetry(t) => {
                self.stats.device_counters = t.counters;
                self.unanswered_since = None;
                if let Some(last) = self.last_cmd_seq {
                    if t.ack_seq != last && last.wrapping_sub(t.ack_seq) < 0x8000 {
                        self.stats.stale_telemetry += 1;
                    }
                }
                if self.armed && !t.status.has(Status::ARMED) {
                    self.armed = false;
                    let fault = t.fault_code.0;
                    let _ = self.send(Body::Disarm);
                    self.closed = true;
                    if fault != FaultCode::NONE.0 {
                        return Err(LinkError::DeviceFault {
                            code: fault,
                            detail: 0,
                        });
                    }
                    return Err(LinkError::Disarmed {
                        status: t.status.0,
                        fault,
                    });
                }
                Ok(Some((m, t)))
            }
            Body::Fault(f) => {
                let was_armed = self.armed;
                self.armed = false;
                if was_armed || self.device.is_some() {
                    let _ = self.send(Body::Disarm);
                }
                self.closed = true;
                Err(LinkError::DeviceFault {
                    code: f.code.0,
                    detail: f.detail,
                })
            }
            _ => {
                self.stats.unexpected += 1;
                Ok(None)
            }
        }
    }

    /// Waits until `deadline` for any message accepted by `want`, applying
    /// the link-loss rules on the way. `Ok(None)` when the deadline passed.
    fn wait_for<T>(
        &mut self,
        deadline: Instant,
        mut want: impl FnMut(&mut Self, Message) -> Result<Option<T>, LinkError>,
    ) -> Result<Option<T>, LinkError> {
        loop {
            while !self.inbox.is_empty() {
                let m = self.inbox.remove(0);
                if let Some(v) = want(self, m)? {
                    return Ok(Some(v));
                }
            }
            self.check_telemetry_timeout()?;
            let now = Instant::now();
            if now >= deadline {
                return Ok(None);
            }
            let mut wait = deadline - now;
            if let Some(since) = self.unanswered_since {
                let left = (since + self.cfg.telemetry_timeout).saturating_duration_since(now);
                wait = wait.min(left + Duration::from_micros(50));
            }
            self.pump(wait)?;
        }
    }

    /// Hello / HelloAck with version and capability checks (section 7,
    /// steps 1-3).
    pub fn handshake(&mut self) -> Result<DeviceInfo, LinkError> {
        if self.closed {
            return Err(LinkError::Closed);
        }
        let host_id = self.host_id;
        let tries = 1 + self.cfg.hello_retries;
        for _ in 0..tries {
            self.send(Body::Hello(Hello { host_id }))?;
            let deadline = Instant::now() + self.cfg.hello_timeout;
            let got = self.wait_for(deadline, |link, m| match m.body {
                Body::HelloAck(a) if a.host_id == host_id => Ok(Some((m.version, a))),
                _ => {
                    link.stats.frames_in += 1;
                    link.stats.unexpected += 1;
                    Ok(None)
                }
            })?;
            let Some((version, ack)) = got else { continue };
            self.stats.frames_in += 1;
            if !PROTOCOL_VERSION.compatible(version) || ack.result != HelloResult::ACCEPTED {
                return Err(LinkError::VersionMismatch {
                    host: PROTOCOL_VERSION,
                    device: version,
                });
            }
            let caps = [
                ("joint_count", self.cfg.joint_count, ack.joint_count),
                ("adc_bits", self.cfg.adc_bits, ack.adc_bits),
                ("pwm_bits", self.cfg.pwm_bits, ack.pwm_bits),
            ];
            for (what, expected, found) in caps {
                if expected != found {
                    return Err(LinkError::Capabilities {
                        what,
                        expected: u32::from(expected),
                        found: u32::from(found),
                    });
                }
            }
            let info = DeviceInfo { version, ack };
            self.device = Some(info);
            self.armed = false;
            return Ok(info);
        }
        Err(LinkError::NoAnswer { tries })
    }

    /// Sends `body` and waits for the Telemetry answering it; on silence
    /// sends it again, `tries` times in all (Arm and Disarm are idempotent).
    ///
    /// The wait per try is the reply timeout, but at most a third of the
    /// device's watchdog: an Arm whose answer was lost has armed the device,
    /// and the three tries of Arm must fit before its watchdog trips. Disarm
    /// is tried up to twenty times (the device stops anyway, but the host
    /// wants to know).
    fn request(
        &mut self,
        body: Body,
        what: &'static str,
        tries: u32,
    ) -> Result<Telemetry, LinkError> {
        let Some(dev) = self.device else {
            return Err(LinkError::NotHandshaken);
        };
        let wait = self.cfg.reply_timeout.min(Duration::from_millis(
            u64::from(dev.ack.watchdog_ms.max(3)) / 3,
        ));
        for _ in 0..tries {
            let seq = self.send(body)?;
            let deadline = Instant::now() + wait;
            let got = self.wait_for(deadline, |link, m| match link.handle(m)? {
                Some((_, t)) if t.ack_seq == seq => Ok(Some(t)),
                _ => Ok(None),
            })?;
            if let Some(t) = got {
                return Ok(t);
            }
        }
        Err(LinkError::NoReply {
            what,
            timeout: wait * tries,
        })
    }

    /// Arms the device (section 7 step 4); the answer must show `ARMED`.
    pub fn arm(&mut self) -> Result<Telemetry, LinkError> {
        let t = self.request(Body::Arm, "Arm", 3)?;
        if !t.status.has(Status::ARMED) {
            return Err(LinkError::ArmFailed {
                status: t.status.0,
                fault: t.fault_code.0,
            });
        }
        self.armed = true;
        self.unanswered_since = None;
        Ok(t)
    }

    /// Disarms the device (section 7 step 6).
    pub fn disarm(&mut self) -> Result<Telemetry, LinkError> {
        self.armed = false;
        self.unanswered_since = None;
        self.request(Body::Disarm, "Disarm", 20)
    }

    /// Sends one Command (the heartbeat); returns its sequence number.
    pub fn send_command(&mut self, duty: [i16; JOINTS]) -> Result<u16, LinkError> {
        if self.device.is_none() {
            return Err(LinkError::NotHandshaken);
        }
        // A Command is unanswered until Telemetry arrives; the timeout runs
        // from the oldest unanswered one.
        self.check_telemetry_timeout()?;
        let seq = self.send(Body::Command(Command { duty }))?;
        let now = Instant::now();
        self.unanswered_since.get_or_insert(now);
        self.last_cmd_seq = Some(seq);
        self.last_cmd_sent = Some(now);
        Ok(seq)
    }

    /// Waits until `deadline` for Telemetry answering the last Command.
    /// Returns the newest Telemetry received (it may answer an older
    /// Command if the last answer is late), or `None` if none arrived; the
    /// link-loss rules apply while waiting.
    pub fn recv_telemetry(
        &mut self,
        deadline: Instant,
    ) -> Result<Option<(Message, Telemetry)>, LinkError> {
        let want = self.last_cmd_seq;
        let mut newest = None;
        let got = self.wait_for(deadline, |link, m| match link.handle(m)? {
            Some((m, t)) => {
                if Some(t.ack_seq) == want {
                    Ok(Some((m, t)))
                } else {
                    newest = Some((m, t));
                    Ok(None)
                }
            }
            None => Ok(None),
        })?;
        Ok(got.or(newest))
    }

    /// Sends a Command and waits (up to the telemetry timeout) for its
    /// Telemetry; link loss if it does not come.
    pub fn exchange(&mut self, duty: [i16; JOINTS]) -> Result<Telemetry, LinkError> {
        self.send_command(duty)?;
        let sent = Instant::now();
        let seq = self.last_cmd_seq;
        let deadline = sent + self.cfg.telemetry_timeout;
        loop {
            match self.recv_telemetry(deadline)? {
                Some((_, t)) if Some(t.ack_seq) == seq => return Ok(t),
                _ if Instant::now() >= deadline => {
                    return Err(self.lost(LossReason::TelemetryTimeout {
                        waited: sent.elapsed(),
                    }))
                }
                _ => continue,
            }
        }
    }

    /// Sends a Ping and waits up to `timeout` for its Pong; returns the
    /// round trip time.
    pub fn ping(&mut self, nonce: u32, timeout: Duration) -> Result<Option<Duration>, LinkError> {
        let t0 = Instant::now();
        self.send(Body::Ping { nonce })?;
        let got = self.wait_for(t0 + timeout, |link, m| match m.body {
            Body::Pong { nonce: n } if n == nonce => Ok(Some(())),
            _ => link.handle(m).map(|_| None),
        })?;
        Ok(got.map(|()| t0.elapsed()))
    }
}

impl Link {
    /// Drops the link without the courtesy Disarm, as a killed host would:
    /// the device is left to its watchdog.
    pub fn abandon(mut self) {
        self.closed = true;
    }
}

impl Drop for Link {
    /// Best effort: a link dropped while armed sends Disarm (the device's
    /// watchdog stops the motors anyway 50 ms later).
    fn drop(&mut self) {
        if self.armed && !self.closed {
            let _ = self.send(Body::Disarm);
        }
    }
}
