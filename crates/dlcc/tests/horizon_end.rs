//! OSMC's finite-horizon gain at and after the horizon's end, in closed loop:
//! the sample at `t_f` commands no more than the samples before it, runs
//! longer than the horizon settle instead of diverging, and with the envelope
//! torque criterion both controllers get a DLCC whose binding limit is not the
//! final sample.

use dlcc::config::{ControlTiming, HorizonChoice, TorqueCriterion};
use dlcc::scenario::{ControllerKind, Scenario};
use dlcc::simulate::{Outcome, Timing};
use dlcc::Config;

fn continuous() -> Timing {
    Timing::Continuous {
        gain_period: dlcc::scenario::GAIN_PERIOD,
        jacobian_period: dlcc::scenario::JACOBIAN_PERIOD,
    }
}

fn run(c: &Config, timing: Timing, mass: f64) -> Outcome {
    Scenario::new(c)
        .expect("scenario")
        .simulate(ControllerKind::Osmc, timing, mass, true, None)
        .expect("simulation")
}

fn max_error(o: &Outcome) -> f64 {
    o.max_error.iter().copied().fold(0.0, f64::max)
}

/// The finite-horizon gain differs from the steady-state one only within
/// microseconds of `t_f` (Table IV's weights), so at the 1 ms gain period
/// the finite-horizon OSMC and the steady-state OSMC command the same
/// torques: the peak commands of the two agree, and the final sample is not
/// saturated.
#[test]
fn the_final_sample_commands_what_the_steady_gain_commands() {
    let finite = Config::default();
    let mut steady = Config::default();
    steady.controller.horizon = HorizonChoice::Steady;
    for timing in [continuous(), Timing::Sampled { rate: 1000.0 }] {
        let a = run(&finite, timing, 0.3);
        let b = run(&steady, timing, 0.3);
        for j in 0..a.peak_command.len() {
            let (pa, pb) = (a.peak_command[j], b.peak_command[j]);
            assert!(
                (pa - pb).abs() <= 1e-3 * pb,
                "{}: joint {j} peak command {pa} N m (finite) vs {pb} N m (steady)",
                timing.name()
            );
        }
        let last = a.records.last().expect("records");
        assert_eq!(
            last.clipped,
            0,
            "{}: clipped at t = {}: {:?}",
            timing.name(),
            last.t,
            last.torque_unclipped
        );
    }
}

/// A run longer than the horizon (`extra_time`, or a path longer than an
/// explicit `final_time`) holds the steady-state gain after `t_f`: its error
/// stays that of a run whose horizon covers it.
#[test]
fn runs_past_the_horizon_settle() {
    let mut longer = Config::default();
    longer.simulation.extra_time = 1.0;
    let mut matched = longer.clone();
    matched.controller.final_time = Some(7.0);
    let mut short = Config::default();
    short.controller.final_time = Some(3.0);
    for timing in [continuous(), Timing::Sampled { rate: 1000.0 }] {
        let reference = max_error(&run(&matched, timing, 0.3));
        for c in [&longer, &short] {
            let e = max_error(&run(c, timing, 0.3));
            assert!(
                e < 1.05 * reference && e < 0.005,
                "{}: max E {e} m against {reference} m with the horizon matched",
                timing.name()
            );
        }
    }
}

/// With `torque_criterion = "envelope"` a trial fails at the first command
/// outside eq (52): both controllers carry a payload in the continuous loop,
/// and what binds is a command inside the run, not the final sample.
#[test]
fn envelope_criterion_gives_both_controllers_a_dlcc() {
    let mut c = Config::default();
    c.dlcc.torque_criterion = TorqueCriterion::Envelope;
    c.dlcc.step = 0.3;
    c.dlcc.refinement = 0.1;
    c.simulation.control = ControlTiming::Continuous;
    let s = Scenario::new(&c).expect("scenario");
    let duration = s
        .scout_reference("the Scout's reference")
        .expect("the Scout")
        .path()
        .duration();
    let results = s.dlcc(false, None, &|_| {}).expect("search");
    assert_eq!(results.len(), 2);
    for r in &results {
        let dlcc = r.dlcc.unwrap_or(0.0);
        let f = r.failure.as_ref().expect("a binding limit");
        println!("{} {}: {dlcc} kg, {}", r.controller, r.timing, f.message);
        assert!(dlcc >= 0.5, "{}: DLCC {:?}", r.controller, r.dlcc);
        assert!(
            f.t < duration - 0.01,
            "{}: binds at t = {} s, the final sample",
            r.controller,
            f.t
        );
    }
}
