//! `cooparm simulate`, `cooparm dlcc`, `cooparm config`: the paper's
//! experiment from the command line.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use dlcc::output_file::Input;
use dlcc::scenario::{ControllerKind, Scenario};
use dlcc::search::SearchResult;
use dlcc::simulate::TimingKind;
use dlcc::{Config, DlccError, McapRecorder};

/// Rate (Hz) of the time series of the final DLCC trials in the recording
/// (at most `output.record_rate`): enough to plot 6 s runs, and it keeps the
/// file and the time to write it small beside the search.
const DLCC_RECORD_HZ: f64 = 250.0;

/// Loads `--config FILE` or the default (the paper's scenario).
pub fn load_config(path: Option<&Path>) -> anyhow::Result<Config> {
    Ok(match path {
        Some(p) => Config::load(p)?,
        None => Config::default(),
    })
}

/// The output file: `--out`, else the configuration's `output.mcap` (empty = none).
fn output(out: Option<&Path>, config: &Config) -> Option<PathBuf> {
    match out {
        Some(p) => Some(p.to_path_buf()),
        None if config.output.mcap.is_empty() => None,
        None => Some(PathBuf::from(&config.output.mcap)),
    }
}

/// The files a run reads, which its output must not replace: the
/// configuration file and the URDFs it names.
pub fn inputs(config_file: Option<&Path>, config: &Config) -> Vec<Input> {
    let mut v = Vec::new();
    if let Some(p) = config_file {
        v.push(Input {
            what: "configuration".into(),
            path: p.to_path_buf(),
        });
    }
    for u in config.robot.urdf_files() {
        v.push(Input {
            what: "URDF".into(),
            path: PathBuf::from(u),
        });
    }
    v
}

/// Opens the MCAP recording at `path` (checked against the run's `inputs`)
/// with the configuration and the URDF attached.
pub fn open_recorder(
    path: &Path,
    scenario: &Scenario,
    inputs: Vec<Input>,
) -> anyhow::Result<McapRecorder> {
    let names = scenario
        .robot
        .joint_names()
        .iter()
        .map(|s| s.to_string())
        .collect();
    let mut rec = McapRecorder::create_with_inputs(path, names, inputs)?
        .with_arm_labels(dlcc::mcap_out::arm_labels(&scenario.robot));
    for stale in rec.removed_stale() {
        eprintln!(
            "removed {}, the temporary file of a run that was killed",
            stale.display()
        );
    }
    rec.attach_config(&scenario.config.to_toml_string())?;
    rec.attach_urdf(&scenario.urdf)?;
    Ok(rec)
}

/// `cooparm config --print`.
pub fn config(print: bool, check: Option<&Path>) -> anyhow::Result<()> {
    if let Some(p) = check {
        let config = Config::load(p)?;
        // What `simulate` and `dlcc` build before their first step: the
        // robot (a `[robot] urdf` file is read), the path and its survey
        // (reachability, singularities, joint limits), the controllers.
        let scenario = Scenario::new(&config).with_context(|| format!("{}", p.display()))?;
        let survey = scenario.motion.margins();
        say!(
            "{}: valid ({} joints, a {:.3} s path: closest to a joint limit {:.3} rad, smallest Jacobian singular value {:.4} m/rad)",
            p.display(),
            scenario.robot.dof(),
            scenario.motion.path().duration(),
            survey.min_limit_margin,
            survey.min_singular_value
        );
    }
    if print || check.is_none() {
        say!("{}", Config::default().to_toml_string().trim_end());
    }
    Ok(())
}

/// `cooparm simulate`.
pub fn simulate(
    kind: ControllerKind,
    payload: Option<f64>,
    timing: Option<TimingKind>,
    config_file: Option<&Path>,
    out: Option<&Path>,
) -> anyhow::Result<()> {
    let config = load_config(config_file)?;
    let mass = payload.unwrap_or(config.payload.mass);
    if !(mass.is_finite() && mass >= 0.0) {
        bail!("--payload must be a mass in kg >= 0 (got {mass})");
    }
    let scenario = Scenario::new(&config)?;
    let timing = scenario.timing(timing);
    let out = output(out, &config);
    let cancel = crate::signals::install()?;
    // Open the file before simulating: an unwritable path fails at once.
    let mut recorder = match &out {
        Some(p) => Some(open_recorder(p, &scenario, inputs(config_file, &config))?),
        None => None,
    };
    let started = std::time::Instant::now();
    let result = scenario.simulate(kind, timing, mass, recorder.is_some(), Some(cancel));
    let outcome = match result {
        Ok(o) => o,
        Err(e @ (DlccError::Control(_) | DlccError::Diverged { .. })) => {
            // The loop left any physical motion: say so when the payload is
            // beyond what any controller could carry on this path.
            return Err(match scenario.physical_limit() {
                Ok(l) if mass > l.payload => anyhow::Error::new(e).context(format!(
                    "the payload of {mass} kg is beyond the physical limit of {:.3} kg on this path \
                     (perfect tracking then needs {:.3} N m at {}, outside its motor envelope)",
                    l.payload, l.torque, l.joint
                )),
                _ => e.into(),
            });
        }
        Err(e) => return Err(e.into()),
    };
    let names = scenario.robot.joint_names();
    say!(
        "{} ({} loop), payload {mass:.3} kg, {:.2} s simulated in {:.2} s",
        kind.name(),
        timing.name(),
        outcome.simulated_time,
        started.elapsed().as_secs_f64()
    );
    for (e, chain) in scenario.robot.chains.iter().enumerate() {
        say!(
            "  {:<6} E(t) max {:8.3} mm, RMS {:8.3} mm, mean load share {:5.1} %",
            chain.end_effector,
            outcome.max_error[e] * 1e3,
            outcome.rms_error[e] * 1e3,
            outcome.mean_load_share[e]
        );
    }
    say!("  peak torque (applied / commanded) N m:");
    for (j, name) in names.iter().enumerate() {
        let stall = scenario.robot.actuators[j].stall_torque;
        say!(
            "    {name:<9} {:7.3} / {:8.3}   (stall {stall:.2})",
            outcome.peak_torque[j],
            outcome.peak_command[j]
        );
    }
    match outcome.first_clip {
        Some((t, j)) => say!(
            "  saturated {:.3} s in total, first at t = {t:.3} s ({})",
            outcome.saturated_time,
            names[j]
        ),
        None => say!("  never saturated"),
    }
    if let Some(mut rec) = recorder.take() {
        // No topic prefix: the layout of `cooparm layout` (docs/foxglove-layout.json
        // on the Scout) opens the file as it is.
        let mut meta = std::collections::BTreeMap::new();
        meta.insert("controller".to_string(), kind.name().to_string());
        meta.insert("timing".to_string(), timing.name().to_string());
        meta.insert(
            "design".to_string(),
            scenario.config.controller.design.name().to_string(),
        );
        meta.insert("payload_kg".to_string(), format!("{mass}"));
        meta.insert("cancelled".to_string(), outcome.cancelled.to_string());
        rec.metadata("run", meta)?;
        for r in &outcome.records {
            rec.write_step("", r)?;
        }
        let written = rec.finish()?;
        say!(
            "wrote {} ({} samples)",
            written.display(),
            outcome.records.len()
        );
    }
    if outcome.cancelled {
        // The file above is complete up to the stop; main exits 128 + N.
        eprintln!(
            "cancelled by {} at t = {:.3} s",
            crate::signals::received_name(),
            outcome.simulated_time
        );
    }
    Ok(())
}

fn fmt_dlcc(r: &SearchResult) -> String {
    match r.dlcc {
        Some(m) if r.reached_max => format!(">= {m:.3}"),
        Some(m) => format!("{m:.3}"),
        None => "none".to_string(),
    }
}

/// `cooparm dlcc`.
pub fn dlcc(config_file: Option<&Path>, out: Option<&Path>) -> anyhow::Result<()> {
    let config = load_config(config_file)?;
    let scenario = Scenario::new(&config)?;
    let out = output(out, &config);
    let cancel = crate::signals::install()?;
    let mut recorder = match &out {
        Some(p) => Some(open_recorder(p, &scenario, inputs(config_file, &config))?),
        None => None,
    };
    let started = std::time::Instant::now();
    let limit = scenario.physical_limit()?;
    let bar = indicatif::ProgressBar::new_spinner();
    bar.set_style(
        indicatif::ProgressStyle::with_template("{spinner} {elapsed_precise} {pos} trials  {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_spinner()),
    );
    bar.enable_steady_tick(std::time::Duration::from_millis(120));
    let record_final = config.output.trials != dlcc::config::TrialRecording::None;
    let done = std::sync::Mutex::new(Vec::new());
    let on_trial = |t: &dlcc::TrialRecord| {
        if let Ok(mut d) = done.lock() {
            d.push(t.clone());
        }
        bar.inc(1);
        bar.set_message(format!(
            "{} {}: {:.3} kg {}",
            t.controller,
            t.timing,
            t.payload,
            if t.passed { "pass" } else { "fail" }
        ));
    };
    let results = scenario.dlcc(record_final && recorder.is_some(), Some(cancel), &on_trial);
    bar.finish_and_clear();
    let results = match results {
        Ok(r) => r,
        Err(DlccError::Cancelled { .. }) => {
            // A signal: record the trials that finished and close the file;
            // main exits 128 + N.
            let trials = done.into_inner().unwrap_or_default();
            if let Some(mut rec) = recorder.take() {
                for (k, t) in trials.iter().enumerate() {
                    rec.write_trial(k as f64 * 1e-3, t)?;
                }
                let mut meta = std::collections::BTreeMap::new();
                meta.insert("cancelled".to_string(), "true".to_string());
                meta.insert(
                    "design".to_string(),
                    config.controller.design.name().to_string(),
                );
                rec.metadata("run", meta)?;
                let written = rec.finish()?;
                eprintln!(
                    "cancelled by {} after {} trials; wrote {}",
                    crate::signals::received_name(),
                    trials.len(),
                    written.display()
                );
            } else {
                eprintln!(
                    "cancelled by {} after {} trials",
                    crate::signals::received_name(),
                    trials.len()
                );
            }
            return Ok(());
        }
        Err(e) => return Err(e.into()),
    };
    let elapsed = started.elapsed().as_secs_f64();
    print_table(&scenario, &results, &limit);
    say!(
        "\n{} trials in {elapsed:.1} s",
        results.iter().map(|r| r.trials.len()).sum::<usize>()
    );
    if let Some(mut rec) = recorder.take() {
        let mut t_index = 0.0;
        for r in &results {
            for trial in &r.trials {
                rec.write_trial(t_index, trial)?;
                t_index += 1e-3;
            }
            for (label, trial) in [("last_pass", &r.last_pass), ("first_fail", &r.first_fail)] {
                if let Some(trial) = trial {
                    let prefix = format!("/{}/{}/{}", r.controller, r.timing, label);
                    let every = (config.output.record_rate / DLCC_RECORD_HZ)
                        .round()
                        .max(1.0) as usize;
                    for s in trial.outcome.records.iter().step_by(every) {
                        rec.write_step(&prefix, s)?;
                    }
                }
            }
        }
        let mut meta = std::collections::BTreeMap::new();
        meta.insert("cancelled".to_string(), "false".to_string());
        meta.insert(
            "design".to_string(),
            config.controller.design.name().to_string(),
        );
        rec.metadata("run", meta)?;
        let written = rec.finish()?;
        say!("wrote {}", written.display());
    }
    Ok(())
}

fn print_table(
    scenario: &Scenario,
    results: &[SearchResult],
    limit: &dlcc::physical_limit::PhysicalLimit,
) {
    say!(
        "\nDLCC on the {} path, error tolerance {:.1} mm, torque criterion {:?}",
        match scenario.config.path.kind {
            dlcc::config::PathKind::Z => "Z",
            dlcc::config::PathKind::Line => "line",
            dlcc::config::PathKind::Waypoints => "waypoint",
        },
        scenario.config.dlcc.error_tolerance * 1e3,
        scenario.config.dlcc.torque_criterion
    );
    say!(
        "{:<11} {:<10} {:>10} {:>11} {:>10}  binding limit",
        "timing",
        "controller",
        "DLCC kg",
        "vs SDRE",
        "of limit"
    );
    for r in results {
        let sdre = results
            .iter()
            .find(|o| o.timing == r.timing && o.controller == "sdre")
            .and_then(|o| o.dlcc)
            .filter(|m| *m > 0.0);
        let gain = match (r.dlcc, sdre) {
            (Some(m), Some(s)) if r.controller != "sdre" => {
                format!("{:+.1} %", 100.0 * (m / s - 1.0))
            }
            _ => "".to_string(),
        };
        let frac = r
            .dlcc
            .filter(|_| limit.payload.is_finite() && limit.payload > 0.0)
            .map(|m| format!("{:.0} %", 100.0 * m / limit.payload))
            .unwrap_or_default();
        let binding = r
            .failure
            .as_ref()
            .map(|f| f.message.clone())
            .unwrap_or_else(|| "none up to dlcc.max_payload".into());
        say!(
            "{:<11} {:<10} {:>10} {:>11} {:>10}  {binding}",
            r.timing,
            r.controller,
            fmt_dlcc(r),
            gain,
            frac
        );
    }
    say!(
        "{:<11} {:<10} {:>10.3} {:>11} {:>10}  perfect tracking needs {:.3} N m at {} at t = {:.3} s",
        "any",
        "limit",
        limit.payload,
        "",
        "100 %",
        limit.torque,
        limit.joint,
        limit.t
    );
    if scenario.config.dlcc.limits == dlcc::config::LimitReport::All {
        use dlcc::physical_limit::LimitModel;
        for (label, model) in [
            ("halved", LimitModel::Equal),
            ("best rigid", LimitModel::BestInternalForce),
        ] {
            match scenario.physical_limit_of(model) {
                Ok(l) => say!(
                    "{:<11} {:<10} {:>10.3} {:>11} {:>10}  perfect tracking needs {:.3} N m at {} at t = {:.3} s",
                    label,
                    "limit",
                    l.payload,
                    "",
                    format!("{:.0} %", 100.0 * l.payload / limit.payload),
                    l.torque,
                    l.joint,
                    l.t
                ),
                Err(e) => say!("{label} limit: {e}"),
            }
        }
    }
}
