//! `cooparm drive`: the controller in real time against the robot's Arduino
//! Due (or `cooparm emulate`) over the serial link, recording to MCAP.

use std::path::Path;
use std::time::Duration;

use anyhow::{bail, Context};
use dlcc::scenario::{ControllerKind, Scenario};
use dlcc::{Config, McapRecorder, StepRecord};
use due_link::drive_loop::{drive, DriveConfig, DriveRecord};
use due_link::link::{Link, LinkConfig, PortSpec};
use osmc::{Joints, Reference, State, StepOutput};
use path_drive::{
    DriveOptions, PathController, SdreWeights, DEFAULT_SDRE_POLE_PERIOD, DRIVE_LOOP, HOMING_TIME,
};

/// `cooparm drive`.
pub fn run(
    port: &str,
    kind: ControllerKind,
    config: Option<&Path>,
    out: Option<&Path>,
    rate: f64,
    payload: f64,
    sdre_weights: &str,
) -> anyhow::Result<()> {
    if !(payload.is_finite() && payload >= 0.0) {
        bail!("--payload must be a mass in kg >= 0 (got {payload})");
    }
    let config_file = config;
    let config = match config_file {
        Some(p) => Config::load(p)?,
        None => Config::default(),
    };
    let rate_check = DriveConfig {
        rate_hz: rate,
        ..DriveConfig::default()
    };
    rate_check.validate().context("--rate")?;
    let scenario = Scenario::new(&config)?;
    let sdre_weights = match sdre_weights {
        "configured" => SdreWeights::Configured,
        "rate-limited" => SdreWeights::RateLimited {
            pole_period: DEFAULT_SDRE_POLE_PERIOD,
        },
        other => bail!("--sdre-weights must be 'configured' or 'rate-limited' (got '{other}')"),
    };
    let options = DriveOptions {
        rate_hz: rate,
        payload,
        sdre_weights,
        ..DriveOptions::default()
    };
    // Refuses a controller the rate cannot hold (the SDRE with Table IV's
    // weights), before anything is opened.
    let mut ctrl = PathController::new(&scenario, kind, &options)?;
    if let Some(k) = ctrl.r_scale() {
        eprintln!(
            "SDRE with rate-limited weights: R = {k:.3e} x the configured R (not the paper's)"
        );
    }
    if let Some(l) = ctrl.lambda() {
        eprintln!(
            "OSMC boundary-layer bandwidth {l} rad/s at {rate} Hz (lambda T = {:.2})",
            l / rate
        );
    }
    let stop = crate::signals::install()?;
    let mut recorder: Option<McapRecorder> = match out {
        Some(p) => Some(crate::experiment::open_recorder(
            p,
            &scenario,
            crate::experiment::inputs(config_file, &config),
        )?),
        None => None,
    };
    let spec: PortSpec = port.parse().unwrap_or(PortSpec::Auto);
    let mut link = Link::open(&spec, LinkConfig::default())?;
    let info = link.handshake().context("handshake with the device")?;
    eprintln!("connected: {info:?}");
    let duration = ctrl.duration();
    let cfg = DriveConfig {
        rate_hz: rate,
        duration: Some(Duration::from_secs_f64(duration)),
        record: true,
        ..DriveConfig::default()
    };
    let result = drive(&mut link, &scenario.robot, &mut ctrl, &cfg, &stop);
    if stop.load(std::sync::atomic::Ordering::SeqCst) {
        eprintln!(
            "stopped by {}: disarmed; recording what was driven",
            crate::signals::received_name()
        );
    }
    let (report, failure) = match result {
        Ok(r) => (r, None),
        // Refused before the loop ran (e.g. the device's watchdog needs a
        // higher rate): nothing to summarise or record.
        Err(f) if f.report.steps == 0 => {
            return Err(anyhow::Error::new(f.error).context("the drive loop did not start"));
        }
        Err(f) => (*f.report, Some(f.error)),
    };
    say!(
        "{} steps at {rate} Hz: {} deadline misses, {} without telemetry, {} with clipped torques; disarmed: {}",
        report.steps,
        report.deadline_misses,
        report.missing_telemetry,
        report.clipped_steps,
        report.disarmed
    );
    if let Some(from) = ctrl.home_from().copied() {
        // Measured (quantised) angles against the homing move and the path.
        let tr = path_drive::tracking(
            scenario.scout_reference(DRIVE_LOOP)?,
            &from,
            report
                .records
                .iter()
                .filter(|r| r.telemetry_ok)
                .map(|r| (r.t, r.q)),
        )?;
        say!(
            "tracking (measured angles): end-effector error on the path max {:.2} mm, rms {:.2} mm; largest joint error {:.4} rad",
            tr.max_ee_error * 1e3,
            tr.rms_ee_error * 1e3,
            tr.max_joint_error
        );
    }
    if let Some(mut rec) = recorder.take() {
        let mut data = scenario.robot.data();
        for (d, (r, o)) in report.records.iter().zip(ctrl.log()) {
            let step = drive_step(&scenario, &mut data, d, r, o)?;
            rec.write_step("", &step)?;
        }
        let written = rec.finish()?;
        say!("wrote {}", written.display());
    }
    if let Some(e) = failure {
        return Err(anyhow::Error::new(e).context("the drive loop stopped"));
    }
    Ok(())
}

/// A drive step as a simulation record (same channels in the MCAP file).
fn drive_step(
    scenario: &Scenario,
    data: &mut scout_dyn::Data,
    d: &DriveRecord,
    r: &Reference,
    o: &StepOutput,
) -> anyhow::Result<StepRecord> {
    let state = State {
        q: Joints::from_column_slice(&d.q),
        qd: Joints::from_column_slice(&d.qd),
    };
    let reference = scenario.scout_reference(DRIVE_LOOP)?;
    let tp = (d.t - HOMING_TIME).clamp(0.0, reference.path().duration());
    let targets = reference.end_effector_targets(tp);
    let mut out = *o;
    out.torque = Joints::from_column_slice(&d.tau);
    out.torque_unclipped = Joints::from_column_slice(&d.tau_requested);
    out.clipped = d.clipped;
    Ok(StepRecord::capture(
        &scenario.robot,
        data,
        d.t,
        &state,
        r,
        &out,
        &[targets[0].p, targets[1].p],
    )?)
}
