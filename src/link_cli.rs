//! `cooparm emulate` and `cooparm ports`: the serial link to the Due.

use std::sync::atomic::Ordering;
use std::time::Duration;

use anyhow::Context;
use due_link::faults::FaultSpec;
use due_link::link::{list_ports, DUE_PID, DUE_VID};
use due_link::message::FaultCode;

/// Starts the emulator, prints the pty path and runs until a signal
/// (`crate::signals`: Ctrl-C, SIGTERM, SIGHUP) or an injected `disconnect`
/// ends it.
#[cfg(unix)]
pub fn emulate(faults: &str, seed: u64, adc_noise: u16) -> anyhow::Result<()> {
    use due_link::emulator::{Emulator, EmulatorConfig};

    let spec = FaultSpec::parse(faults).context("--faults")?;
    let stop = crate::signals::install()?;
    // The emulated arms rest at the default path's start posture, where
    // `cooparm drive` begins (the real robot is parked there by hand; the
    // stretched q = 0 is a singular posture of both arms).
    let scenario = dlcc::scenario::Scenario::new(&dlcc::Config::default())?;
    let start = scenario
        .scout_reference("`cooparm emulate` (the Due's firmware)")?
        .at(0.0)?
        .q;
    let mut q0 = [0.0; 6];
    q0.copy_from_slice(start.as_slice());
    let emu = Emulator::spawn(EmulatorConfig {
        faults: spec,
        seed,
        adc_noise_counts: adc_noise,
        q0,
        ..EmulatorConfig::default()
    })
    .context("starting the emulator")?;
    println!("{}", emu.path());
    eprintln!(
        "emulating the Scout's Arduino Due on {} (faults: {}); Ctrl-C to stop",
        emu.path(),
        if faults.trim().is_empty() {
            "none"
        } else {
            faults
        }
    );
    let mut report = Report::default();
    let mut last_status = std::time::Instant::now();
    while !stop.load(Ordering::SeqCst) && emu.is_running() {
        std::thread::sleep(Duration::from_millis(20));
        let status_due = last_status.elapsed() >= STATUS_PERIOD;
        emu.with_log(|log| report.events(log, status_due));
        if status_due {
            last_status = std::time::Instant::now();
        }
    }
    let log = emu.stop().context("emulator")?;
    report.events(&log, true);
    eprintln!(
        "frames in {}, out {}; commands applied {}; device counters {:?}",
        log.frames_in,
        log.frames_out,
        log.applied.len(),
        log.counters
    );
    if log.max_plant_lag > 0.01 {
        eprintln!(
            "warning: the plant fell {:.0} ms behind real time; build with --release",
            log.max_plant_lag * 1e3
        );
    }
    if let Some(e) = log.error {
        anyhow::bail!("emulator stopped: {e}");
    }
    Ok(())
}

/// How often `cooparm emulate` prints the device's outputs.
#[cfg(unix)]
const STATUS_PERIOD: Duration = Duration::from_secs(1);

/// What `cooparm emulate` has printed of the emulator's log so far: it prints
/// every state change (arming, disarming, the watchdog zeroing the outputs)
/// and every fault message as it happens, and once per [`STATUS_PERIOD`] the
/// duties and the bytes the injected faults changed.
#[cfg(unix)]
#[derive(Default)]
struct Report {
    outputs: usize,
    faults: usize,
    state: Option<due_link::device::LinkState>,
    rx: due_link::faults::CorruptionStats,
    tx: due_link::faults::CorruptionStats,
}

#[cfg(unix)]
impl Report {
    fn events(&mut self, log: &due_link::emulator::EmulatorLog, status: bool) {
        for change in log.outputs.iter().skip(self.outputs) {
            if self.state != Some(change.state) {
                let why = match (self.state, change.state) {
                    (Some(due_link::device::LinkState::Armed), _) => " (outputs zeroed)",
                    _ => "",
                };
                eprintln!(
                    "t = {:8.3} s  state {:?}{why}",
                    change.at.as_secs_f64(),
                    change.state
                );
                self.state = Some(change.state);
            }
        }
        self.outputs = log.outputs.len();
        for (code, at) in log.faults.iter().skip(self.faults) {
            let what = match *code {
                FaultCode::LINK_WATCHDOG => {
                    "link watchdog: no valid Command within the watchdog period, outputs zeroed"
                }
                FaultCode::HW_WATCHDOG_RESET => "hardware watchdog reset",
                FaultCode::ADC_RANGE => "potentiometer reading at a rail",
                FaultCode::DRIVER => "motor driver fault",
                _ => "fault",
            };
            eprintln!(
                "t = {:8.3} s  fault {} sent: {what}",
                at.as_secs_f64(),
                code.0
            );
        }
        self.faults = log.faults.len();
        if !status {
            return;
        }
        let duties = log.outputs.last().map(|c| c.outputs).unwrap_or_default();
        let injected = |now: &due_link::faults::CorruptionStats,
                        before: &due_link::faults::CorruptionStats| {
            format!(
                "{} flipped, {} dropped, {} duplicated, {} inserted",
                now.flipped - before.flipped,
                now.dropped - before.dropped,
                now.duplicated - before.duplicated,
                now.inserted - before.inserted
            )
        };
        let mut line = format!(
            "status: {:?}, duties {duties:?}, {} commands applied, {} watchdog resets",
            self.state
                .unwrap_or(due_link::device::LinkState::Disconnected),
            log.applied.len(),
            log.resets
        );
        let changed = |now: &due_link::faults::CorruptionStats,
                       before: &due_link::faults::CorruptionStats| {
            now.flipped + now.dropped + now.duplicated + now.inserted
                != before.flipped + before.dropped + before.duplicated + before.inserted
        };
        if changed(&log.rx_corruption, &self.rx) || changed(&log.tx_corruption, &self.tx) {
            line += &format!(
                "; injected since the last status: host->device {}, device->host {}",
                injected(&log.rx_corruption, &self.rx),
                injected(&log.tx_corruption, &self.tx)
            );
        }
        eprintln!("{line}");
        self.rx = log.rx_corruption;
        self.tx = log.tx_corruption;
    }
}

/// The emulator needs a Unix pseudo-terminal.
#[cfg(not(unix))]
pub fn emulate(_faults: &str, _seed: u64, _adc_noise: u16) -> anyhow::Result<()> {
    anyhow::bail!("cooparm emulate needs a Unix pseudo-terminal")
}

/// Prints every serial port, with USB VID:PID where known; marks the Due.
pub fn ports() -> anyhow::Result<()> {
    let ports = list_ports()?;
    if ports.is_empty() {
        println!("no serial ports found");
        return Ok(());
    }
    for p in ports {
        let usb = match p.usb {
            Some((vid, pid)) => format!("{vid:04x}:{pid:04x}"),
            None => "-".to_string(),
        };
        let due = if p.is_due {
            format!("  <- Arduino Due native USB ({DUE_VID:04x}:{DUE_PID:04x})")
        } else {
            String::new()
        };
        println!(
            "{:<20} {:<10} {}{}",
            p.path,
            usb,
            p.description.unwrap_or_default(),
            due
        );
    }
    Ok(())
}
