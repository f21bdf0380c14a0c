//! Closed-loop simulation and the DLCC search on the default scenario: the
//! result must not depend on the plant step, trials must be deterministic,
//! the search must be consistent around its answer, the SDRE loop with the
//! paper's weights is unstable under a 200 Hz or 1 kHz zero-order hold with
//! the paper's continuous-time gain and stable with the discrete-time one,
//! and the physical limit bounds what perfect tracking can carry.

use dlcc::scenario::{ControllerKind, Scenario};
use dlcc::simulate::Timing;
use dlcc::Config;

/// The default scenario with both plant steps scaled by `factor`.
fn scenario_scaled(factor: f64) -> Scenario {
    let mut c = Config::default();
    c.simulation.plant_step *= factor;
    c.simulation.continuous_step *= factor;
    Scenario::new(&c).expect("default scenario")
}

fn continuous() -> Timing {
    Timing::Continuous {
        gain_period: dlcc::scenario::GAIN_PERIOD,
        jacobian_period: dlcc::scenario::JACOBIAN_PERIOD,
    }
}

fn max_error(s: &Scenario, kind: ControllerKind, timing: Timing, mass: f64) -> f64 {
    let o = s
        .simulate(kind, timing, mass, false, None)
        .expect("simulation");
    o.max_error.iter().copied().fold(0.0, f64::max)
}

/// Halving the plant step changes the largest end-effector error by less
/// than 1 %, for both controllers in the continuous loop and OSMC
/// in the sampled loop, with the default (Table IV) weights.
#[test]
fn result_does_not_depend_on_the_plant_step() {
    let coarse = scenario_scaled(1.0);
    let fine = scenario_scaled(0.5);
    let mass = 0.5;
    for (kind, timing) in [
        (ControllerKind::Osmc, continuous()),
        (ControllerKind::Sdre, continuous()),
        (ControllerKind::Osmc, Timing::Sampled { rate: 1000.0 }),
    ] {
        let a = max_error(&coarse, kind, timing, mass);
        let b = max_error(&fine, kind, timing, mass);
        let rel = (a - b).abs() / b;
        println!(
            "{} {}: max E {a:.6e} m (h) vs {b:.6e} m (h/2): {:.3} %",
            kind.name(),
            timing.name(),
            rel * 100.0
        );
        assert!(
            rel < 0.01,
            "{} {}: {:.3} % change",
            kind.name(),
            timing.name(),
            rel * 100.0
        );
    }
}

/// The paper's weights make the SDRE loop stiff (fastest closed-loop pole
/// about -1.2e5 rad/s): under a 1 kHz zero-order hold it is unstable, and the
/// end-effector error leaves the 1 cm tolerance even without a payload.
#[test]
fn sdre_with_table_iv_weights_is_unstable_under_a_1khz_hold() {
    let s = scenario_scaled(1.0);
    let e = max_error(
        &s,
        ControllerKind::Sdre,
        Timing::Sampled { rate: 1000.0 },
        0.0,
    );
    assert!(e > 0.01, "max E {e} m");
}

/// The nominal plant (no model error) in the sampled loop at `rate` Hz,
/// with the gain design `design`, on the default Z path.
fn nominal_sampled(rate: f64, design: dlcc::config::DesignChoice) -> Scenario {
    let mut c = Config::default();
    c.uncertainty.mass = 0.0;
    c.uncertainty.inertia = 0.0;
    c.uncertainty.friction = 0.0;
    c.simulation.control = dlcc::config::ControlTiming::Sampled;
    c.simulation.control_rate = rate;
    c.controller.design = design;
    // OSMC's boundary layer at lambda T = 0.5 at every rate, as the drive
    // loop keeps it (docs/scenario.md): the configured 500 rad/s is that
    // at 1 kHz.
    c.controller.lambda = 0.5 * rate;
    Scenario::new(&c).expect("scenario")
}

/// With Table IV's weights the discrete-time design (DARE gain of the pair
/// discretised over the period) keeps both controllers on the nominal
/// plant within a few millimetres at 200 Hz and 1 kHz, where the paper's
/// continuous-time SDRE gain leaves the 1 cm tolerance at both rates.
#[test]
fn discrete_design_is_stable_under_a_hold_where_the_continuous_one_is_not() {
    use dlcc::config::DesignChoice;
    for rate in [200.0, 1000.0] {
        let timing = Timing::Sampled { rate };
        // The continuous design as a DLCC trial, stopped where it leaves
        // the tolerance (run on, the unstable loop throws the arms into
        // postures where the rigid grasp cannot be balanced at all).
        let cont = nominal_sampled(rate, DesignChoice::Continuous);
        let o = cont
            .trial(ControllerKind::Sdre, timing, 0.0)
            .expect("trial");
        let e = o.max_error.iter().copied().fold(0.0, f64::max);
        println!("{rate} Hz continuous design sdre: max E {e:.3e} m");
        assert!(o.failure.is_some(), "{rate} Hz continuous design passed");
        assert!(e > 0.01, "{rate} Hz continuous design: max E {e} m");
        let disc = nominal_sampled(rate, DesignChoice::Discrete);
        for kind in [ControllerKind::Sdre, ControllerKind::Osmc] {
            let e = max_error(&disc, kind, timing, 0.0);
            println!("{rate} Hz discrete design {}: max E {e:.3e} m", kind.name());
            assert!(
                e < 0.005,
                "{rate} Hz discrete design {}: max E {e} m",
                kind.name()
            );
        }
    }
}

/// Same configuration, same answer (no hidden state between runs).
#[test]
fn runs_are_deterministic() {
    let s = scenario_scaled(1.0);
    let a = s
        .simulate(
            ControllerKind::Osmc,
            Timing::Sampled { rate: 1000.0 },
            0.3,
            false,
            None,
        )
        .expect("run");
    let b = s
        .simulate(
            ControllerKind::Osmc,
            Timing::Sampled { rate: 1000.0 },
            0.3,
            false,
            None,
        )
        .expect("run");
    assert_eq!(a.max_error, b.max_error);
    assert_eq!(a.peak_command, b.peak_command);
}

/// Perfect tracking with the physical limit's payload touches the envelope,
/// and no payload above it can be tracked by any controller without leaving
/// the envelope (checked for both controllers 5 % above the limit: they
/// must saturate).
#[test]
fn physical_limit_bounds_the_controllers() {
    let s = scenario_scaled(1.0);
    let limit = s.physical_limit().expect("limit");
    assert!(limit.payload > 0.1 && limit.payload < 5.0, "{limit:?}");
    for kind in [ControllerKind::Osmc, ControllerKind::Sdre] {
        let o = s
            .simulate(kind, continuous(), limit.payload * 1.05, false, None)
            .expect("run");
        assert!(
            o.saturated_time > 0.0,
            "{} tracks 5 % above the physical limit without saturating",
            kind.name()
        );
    }
}

/// The search's answer is consistent with single trials around it: for each
/// controller (continuous loop), 50 g below the DLCC passes and 2 g above it
/// fails.
#[test]
fn dlcc_is_consistent_around_its_answer() {
    let mut c = Config::default();
    c.simulation.control = dlcc::config::ControlTiming::Continuous;
    let s = Scenario::new(&c).expect("scenario");
    let results = s.dlcc(false, None, &|_| {}).expect("search");
    assert_eq!(results.len(), 2);
    for r in &results {
        let kind = if r.controller == "osmc" {
            ControllerKind::Osmc
        } else {
            ControllerKind::Sdre
        };
        let m = r.dlcc.expect("a DLCC above zero");
        assert!(!r.reached_max);
        let below = s.trial(kind, continuous(), m - 0.05).expect("trial");
        assert!(
            below.failure.is_none(),
            "{} fails 50 g below its DLCC {m}: {:?}",
            r.controller,
            below.failure
        );
        let above = s.trial(kind, continuous(), m + 0.002).expect("trial");
        assert!(
            above.failure.is_some(),
            "{} passes 2 g above its DLCC {m}",
            r.controller
        );
        // The search's record agrees: its last trial sequence ends on a 1 g bracket.
        let passes: Vec<f64> = r
            .trials
            .iter()
            .filter(|t| t.passed)
            .map(|t| t.payload)
            .collect();
        let fails: Vec<f64> = r
            .trials
            .iter()
            .filter(|t| !t.passed)
            .map(|t| t.payload)
            .collect();
        let top_pass = passes.iter().copied().fold(0.0, f64::max);
        let low_fail = fails.iter().copied().fold(f64::INFINITY, f64::min);
        assert!(
            (top_pass - m).abs() < 1e-9 && low_fail - top_pass <= 0.001 + 1e-9,
            "{top_pass} .. {low_fail}"
        );
    }
}
