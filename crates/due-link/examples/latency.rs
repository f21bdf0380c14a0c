//! Round trip host -> emulator -> host over a real pty, and a fixed-rate
//! run with deadline misses.
//!
//! ```text
//! cargo run --release -p due-link --example latency -- [N_ROUND_TRIPS] [RATE_HZ] [SECONDS] [nort]
//! ```
//!
//! Defaults: 5000 round trips, 1000 Hz, 10 s, real-time scheduling where
//! allowed (`nort` turns it off for all three loops). Prints median / p99 / max of
//! the Command -> Telemetry round trip and the drive loop's deadline misses.
#![allow(clippy::unwrap_used, missing_docs)]

use std::error::Error;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use due_link::drive_loop::{drive, DriveConfig, TorqueController};
use due_link::emulator::{Emulator, EmulatorConfig};
use due_link::link::{Link, LinkConfig};
use due_link::JOINTS;

struct Zero;
impl TorqueController for Zero {
    type Error = std::convert::Infallible;

    fn torques(
        &mut self,
        _t: f64,
        _q: &[f64; JOINTS],
        _qd: &[f64; JOINTS],
        out: &mut [f64; JOINTS],
    ) -> Result<(), Self::Error> {
        out.fill(0.0);
        Ok(())
    }
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    let i = ((sorted.len() as f64 - 1.0) * p).round() as usize;
    sorted[i.min(sorted.len() - 1)]
}

fn main() -> Result<(), Box<dyn Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n: usize = args.first().map_or(Ok(5000), |s| s.parse())?;
    let rate: f64 = args.get(1).map_or(Ok(1000.0), |s| s.parse())?;
    let secs: f64 = args.get(2).map_or(Ok(10.0), |s| s.parse())?;
    let realtime = args.get(3).map(String::as_str) != Some("nort");

    let emu = Emulator::spawn(EmulatorConfig {
        realtime,
        ..EmulatorConfig::default()
    })?;
    let mut link = Link::open_path(emu.path(), LinkConfig::default())?;
    link.handshake()?;
    link.arm()?;
    // Round trips, paced at 1 kHz so the emulator works as in a run, under
    // the same scheduling as the drive loop (SCHED_FIFO when allowed).
    let rt = realtime.then(|| due_link::rt::enter_realtime(due_link::rt::DRIVE_PRIORITY));
    let mut rtt = Vec::with_capacity(n);
    let mut next = Instant::now();
    for _ in 0..n {
        next += Duration::from_millis(1);
        let t0 = Instant::now();
        link.exchange([0; JOINTS])?;
        rtt.push(t0.elapsed().as_secs_f64() * 1e6);
        while Instant::now() < next {
            std::thread::sleep(Duration::from_micros(50));
        }
    }
    link.disarm()?;
    drop(rt);
    rtt.sort_by(f64::total_cmp);
    println!(
        "round trip over the pty, {n} Command/Telemetry pairs: median {:.0} us, p99 {:.0} us, max {:.0} us",
        percentile(&rtt, 0.5),
        percentile(&rtt, 0.99),
        rtt[rtt.len() - 1]
    );

    let cfg = DriveConfig {
        rate_hz: rate,
        duration: Some(Duration::from_secs_f64(secs)),
        record: true,
        realtime,
        ..DriveConfig::default()
    };
    let robot = scout_dyn::Robot::scout();
    let stop = AtomicBool::new(false);
    let report = drive(&mut link, &robot, &mut Zero, &cfg, &stop)?;
    let mut late: Vec<f64> = report.records.iter().map(|r| r.lateness * 1e6).collect();
    late.sort_by(f64::total_cmp);
    let mut loop_rtt: Vec<f64> = report
        .records
        .iter()
        .filter_map(|r| r.rtt)
        .map(|r| r * 1e6)
        .collect();
    loop_rtt.sort_by(f64::total_cmp);
    println!(
        "drive loop at {rate} Hz for {secs} s: {} steps, {} deadline misses ({:.3} %), {} without telemetry; lateness p50 {:.0} us, p99 {:.0} us, max {:.0} us; round trip p50 {:.0} us, p99 {:.0} us",
        report.steps,
        report.deadline_misses,
        100.0 * report.deadline_misses as f64 / report.steps.max(1) as f64,
        report.missing_telemetry,
        percentile(&late, 0.5),
        percentile(&late, 0.99),
        late[late.len() - 1],
        percentile(&loop_rtt, 0.5),
        percentile(&loop_rtt, 0.99),
    );
    let log = emu.stop()?;
    println!(
        "emulator: {} plant steps, max plant lag {:.0} us, {} commands applied; real-time scheduling: loop {}, emulator {}",
        log.plant_steps,
        log.max_plant_lag * 1e6,
        log.applied.len(),
        report.realtime,
        log.realtime
    );
    Ok(())
}
