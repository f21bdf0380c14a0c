//! The SDRE's closed-loop poles against the drive loop's rate: the fastest
//! pole on the path, the check that a sampled loop can hold it, and the
//! rate-limited weights ([`SdreWeights::RateLimited`](crate::SdreWeights)).
//!
//! A loop with a zero-order hold and one period of delay needs
//! `|p| T < MAX_POLE_PERIOD` for its fastest pole `p`; Table IV's weights
//! put the SDRE's at -1.2e5 rad/s at the path's start (docs/scenario.md).

use dlcc::scenario::Scenario;
use osmc::nominal::NominalModel;
use osmc::{Joints, Reference, Settings, State};
use scout_dyn::Robot;

use crate::error::{PathDriveError, Result};
use crate::options::MAX_POLE_PERIOD;

/// Path times (s) at which the SDRE's fastest pole is checked: the start,
/// the corners, the end and every half second between.
const POLE_CHECK_STEP: f64 = 0.5;

/// Fastest closed-loop pole (largest `|Re p|`, rad/s) of the SDRE loop
/// `A - B R^-1 B^T K` at posture `q` at rest, with the weights of
/// `settings`.
pub fn sdre_fastest_pole(robot: &Robot, settings: &Settings, q: &Joints) -> Result<f64> {
    let refused = |source| PathDriveError::Settings {
        controller: "sdre",
        source,
    };
    let mut model = NominalModel::new(
        robot.clone(),
        &settings.R,
        &settings.load_weights,
        settings.payload_mass,
    )
    .map_err(refused)?;
    let state = State {
        q: *q,
        qd: Joints::zeros(),
    };
    model
        .evaluate(&state, &Reference::default())
        .map_err(refused)?;
    let n = &model.step;
    let sol = sdre::care(&n.A, &n.B, &settings.Q, &settings.R)
        .map_err(|source| PathDriveError::Poles { source })?;
    let acl = n.A - n.S * sol.K;
    // The largest eigenvalue of -A_cl by sdre's own real Schur form (bounded
    // iteration, with the shifts that converge at the clustered slow poles).
    sdre::max_real_eigenvalue(&(-acl)).map_err(|source| PathDriveError::Poles { source })
}

/// The fastest SDRE closed-loop pole (rad/s) over the path (sampled at
/// the start, every [`POLE_CHECK_STEP`] and at the rest points), with the
/// weights of `settings`.
pub fn sdre_fastest_pole_on_path(scenario: &Scenario, settings: &Settings) -> Result<f64> {
    let reference = scenario.scout_reference(crate::path_controller::DRIVE_LOOP)?;
    let total = reference.path().duration();
    let n = (total / POLE_CHECK_STEP).ceil().max(1.0) as usize;
    let mut times: Vec<f64> = (0..=n).map(|k| total * k as f64 / n as f64).collect();
    times.extend(reference.path().rest_points().iter().map(|(t, _)| *t));
    let mut fastest = 0.0f64;
    for t in times {
        let q = reference.at(t)?.q;
        fastest = fastest.max(sdre_fastest_pole(&scenario.robot, settings, &q)?);
    }
    Ok(fastest)
}

/// [`PathDriveError::UnstableAtRate`] if the fastest pole `pole` (rad/s) is
/// too fast for a loop of `rate_hz`.
pub(crate) fn check_pole(controller: &'static str, pole: f64, rate_hz: f64) -> Result<()> {
    if pole / rate_hz >= MAX_POLE_PERIOD {
        return Err(PathDriveError::UnstableAtRate {
            controller,
            pole,
            rate: rate_hz,
            needed: pole / MAX_POLE_PERIOD,
        });
    }
    Ok(())
}

/// `settings` with `R` scaled so that the fastest SDRE pole on the path is
/// at `pole_period * rate_hz` (within 10 %); returns them and the scale.
pub fn rate_limited_sdre_weights(
    scenario: &Scenario,
    settings: &Settings,
    rate_hz: f64,
    pole_period: f64,
) -> Result<(Settings, f64)> {
    let target = pole_period * rate_hz;
    let mut scale = 1.0f64;
    let mut s = settings.clone();
    // The fast poles go as sqrt(q_velocity / r) / inertia: as scale^-1/2,
    // nearly; a few fixed-point steps land within 10 %.
    for _ in 0..8 {
        s.R = settings.R * scale;
        let pole = sdre_fastest_pole_on_path(scenario, &s)?;
        let ratio = pole / target;
        if (0.9..=1.0).contains(&ratio) {
            return Ok((s, scale));
        }
        scale *= (ratio / 0.95).powi(2).max(1e-3);
    }
    s.R = settings.R * scale;
    let pole = sdre_fastest_pole_on_path(scenario, &s)?;
    check_pole("sdre", pole, rate_hz)?;
    Ok((s, scale))
}
