//! The trial predicate of the DLCC search (Fig. 8): at every control
//! instant, E(t) of eq (59) of each arm against `dlcc.error_tolerance`, and
//! the torque criterion (`dlcc.torque_criterion`) on the clipping of eq (52).
//!
//! Every plant's search judges its trials here: cooparm's simulator
//! ([`crate::simulate`]) and an outside plant stepping a
//! [`crate::stepper::Stepper`] (the Python binding `cooparm.TrialMonitor`,
//! which the MuJoCo search feeds). [`TrialMonitor::observe`] allocates
//! nothing; only [`TrialMonitor::failure`], called once when a trial fails,
//! writes the sentence.

use scout_dyn::Robot;

use crate::error::Result;
use crate::record::BindingLimit;
use crate::simulate::{Failure, StopRule, TorqueRule};

/// What the predicate looks at in one control instant (any layout: one
/// error per end effector, one torque per joint).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrialSample<'a> {
    /// Time of the control instant (s).
    pub t: f64,
    /// How long this instant's command is held (s): the control period.
    pub dt: f64,
    /// E(t) of eq (59) of each arm (m).
    pub error_norm: &'a [f64],
    /// Bit j set: joint j's command was clipped to eq (52).
    pub clipped: u64,
    /// Commanded torques before clipping (N m), for the failure's sentence.
    pub torque_unclipped: &'a [f64],
    /// Lower limit of eq (52) at the measured speeds (N m), for the sentence.
    pub torque_min: &'a [f64],
    /// Upper limit of eq (52) at the measured speeds (N m), for the sentence.
    pub torque_max: &'a [f64],
}

/// Where a trial failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Place {
    /// The end effector of arm `e` (its error passed the tolerance).
    Arm(usize),
    /// Joint `j` (its torque failed the criterion).
    Joint(usize),
}

/// A failed trial, as the predicate found it (no text: see
/// [`TrialMonitor::failure`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Verdict {
    /// Which limit.
    pub binding: BindingLimit,
    /// When (s).
    pub t: f64,
    /// Where.
    pub place: Place,
}

/// The predicate with its one piece of state, the total time any joint was
/// clipped (the `saturation_time` criterion).
#[derive(Debug, Clone, PartialEq)]
pub struct TrialMonitor {
    rule: StopRule,
    saturated_time: f64,
}

impl TrialMonitor {
    /// A monitor of `rule`, nothing clipped yet; errors name the
    /// configuration key of a tolerance or time that is not finite and > 0.
    pub fn new(rule: StopRule) -> Result<TrialMonitor> {
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(crate::error::invalid(name, "finite and > 0", v))
            }
        };
        positive("dlcc.error_tolerance", rule.error_tolerance)?;
        if let TorqueRule::SaturationTime(t) = rule.torque {
            positive("dlcc.max_saturation_time", t)?;
        }
        Ok(TrialMonitor {
            rule,
            saturated_time: 0.0,
        })
    }

    /// The rule it applies.
    pub fn rule(&self) -> StopRule {
        self.rule
    }

    /// Total time with at least one clipped joint so far (s).
    pub fn saturated_time(&self) -> f64 {
        self.saturated_time
    }

    /// Back to the start of a trial.
    pub fn reset(&mut self) {
        self.saturated_time = 0.0;
    }

    /// Looks at one control instant; `Some` when the trial fails there.
    ///
    /// An arm's E(t) above the tolerance fails it, bound by the torque when
    /// joints are clipped at that instant (the arm could not follow because
    /// the motors could not), else by the error. Otherwise the torque
    /// criterion: `clip` never fails, `envelope` fails at any clipping,
    /// `saturation_time` when the clipped time exceeds its limit.
    pub fn observe(&mut self, s: &TrialSample<'_>) -> Option<Verdict> {
        if s.clipped != 0 {
            self.saturated_time += s.dt;
        }
        if let Some(e) =
            (0..s.error_norm.len()).find(|&e| s.error_norm[e] > self.rule.error_tolerance)
        {
            let torque_bound = self.saturated_time > 0.0 && s.clipped != 0;
            return Some(Verdict {
                binding: if torque_bound {
                    BindingLimit::Torque
                } else {
                    BindingLimit::ErrorTolerance
                },
                t: s.t,
                place: Place::Arm(e),
            });
        }
        let torque_fail = match self.rule.torque {
            TorqueRule::Clip => false,
            TorqueRule::Envelope => s.clipped != 0,
            TorqueRule::SaturationTime(max) => self.saturated_time > max,
        };
        torque_fail.then(|| Verdict {
            binding: BindingLimit::Torque,
            t: s.t,
            place: Place::Joint(first_clipped(s.clipped)),
        })
    }

    /// The failure of `verdict` (found at `sample`) with the names of
    /// `robot` and its sentence for the DLCC table.
    pub fn failure(&self, verdict: &Verdict, sample: &TrialSample<'_>, robot: &Robot) -> Failure {
        let names = robot.joint_names();
        let t = verdict.t;
        match verdict.place {
            Place::Arm(e) => {
                let arm = robot
                    .chains
                    .get(e)
                    .map(|c| c.end_effector.clone())
                    .unwrap_or_default();
                let clipped = if verdict.binding == BindingLimit::Torque {
                    let joints: Vec<&str> = (0..names.len().min(64))
                        .filter(|j| sample.clipped & (1u64 << j) != 0)
                        .filter_map(|j| names.get(j).copied())
                        .collect();
                    format!(" while {} clipped", joints.join(", "))
                } else {
                    String::new()
                };
                Failure {
                    binding: verdict.binding,
                    t,
                    message: format!(
                        "E = {:.2} mm > {:.2} mm at the {arm} end effector at t = {t:.3} s{clipped}",
                        sample.error_norm.get(e).copied().unwrap_or(f64::NAN) * 1e3,
                        self.rule.error_tolerance * 1e3,
                    ),
                    place: arm,
                }
            }
            Place::Joint(j) => {
                let joint = names.get(j).map(|s| s.to_string()).unwrap_or_default();
                let at = |v: &[f64]| v.get(j).copied().unwrap_or(f64::NAN);
                Failure {
                    binding: verdict.binding,
                    t,
                    message: format!(
                        "commanded torque {:.3} N m of joint {joint} leaves the motor envelope [{:.3}, {:.3}] N m at t = {t:.3} s",
                        at(sample.torque_unclipped), at(sample.torque_min), at(sample.torque_max)
                    ),
                    place: joint,
                }
            }
        }
    }
}

/// The lowest clipped joint (0 when none is).
fn first_clipped(mask: u64) -> usize {
    if mask == 0 {
        0
    } else {
        mask.trailing_zeros() as usize
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TOL: f64 = 0.01;
    const DT: f64 = 1e-3;
    const ARMS: usize = 2;
    const UNCLIPPED: [f64; 6] = [2.0, 3.0, 4.0, 5.0, 6.0, 7.0];
    const LOWER: [f64; 6] = [-1.0; 6];
    const UPPER: [f64; 6] = [1.0; 6];

    fn sample(k: usize, error: &[f64], clipped: u64) -> TrialSample<'_> {
        TrialSample {
            t: k as f64 * DT,
            dt: DT,
            error_norm: error,
            clipped,
            torque_unclipped: &UNCLIPPED,
            torque_min: &LOWER,
            torque_max: &UPPER,
        }
    }

    /// The first failing sample of a trace (index, verdict).
    fn judge(rule: TorqueRule, trace: &[([f64; ARMS], u64)]) -> Option<(usize, Verdict)> {
        let mut m = TrialMonitor::new(StopRule {
            error_tolerance: TOL,
            torque: rule,
        })
        .expect("rule");
        trace
            .iter()
            .enumerate()
            .find_map(|(k, (e, c))| m.observe(&sample(k, e, *c)).map(|v| (k, v)))
    }

    #[test]
    fn an_error_above_the_tolerance_fails_on_that_arm() {
        // The left arm reaches exactly the tolerance (not above: passes),
        // then passes it at sample 3.
        let trace = [
            ([0.0, 0.005], 0),
            ([0.0, TOL], 0),
            ([0.001, 0.009], 0),
            ([0.002, 0.0101], 0),
        ];
        for rule in [
            TorqueRule::Clip,
            TorqueRule::Envelope,
            TorqueRule::SaturationTime(1.0),
        ] {
            let (k, v) = judge(rule, &trace).expect("fails");
            assert_eq!(k, 3);
            assert_eq!(v.binding, BindingLimit::ErrorTolerance);
            assert_eq!(v.place, Place::Arm(1));
            assert_eq!(v.t, 3.0 * DT);
        }
    }

    #[test]
    fn an_error_while_clipped_is_bound_by_the_torque() {
        let trace = [([0.0, 0.0], 0b10), ([0.0, 0.0], 0), ([0.02, 0.0], 0b100)];
        let (k, v) = judge(TorqueRule::Clip, &trace).expect("fails");
        assert_eq!(
            (k, v.binding, v.place),
            (2, BindingLimit::Torque, Place::Arm(0))
        );
        // Clipped earlier but not at the failing instant: the error binds.
        let trace = [([0.0, 0.0], 0b10), ([0.02, 0.0], 0)];
        let (_, v) = judge(TorqueRule::Clip, &trace).expect("fails");
        assert_eq!(v.binding, BindingLimit::ErrorTolerance);
    }

    #[test]
    fn the_torque_criteria() {
        let trace = [
            ([0.0, 0.0], 0),
            ([0.0, 0.0], 0b1000),
            ([0.0, 0.0], 0b1000),
            ([0.0, 0.0], 0),
            ([0.0, 0.0], 0b0100),
        ];
        assert_eq!(judge(TorqueRule::Clip, &trace), None);
        let (k, v) = judge(TorqueRule::Envelope, &trace).expect("fails");
        assert_eq!(
            (k, v.binding, v.place),
            (1, BindingLimit::Torque, Place::Joint(3))
        );
        // 2.5 ms allowed: the third clipped millisecond (sample 4) fails.
        let (k, v) = judge(TorqueRule::SaturationTime(2.5e-3), &trace).expect("fails");
        assert_eq!((k, v.place), (4, Place::Joint(2)));
        assert_eq!(judge(TorqueRule::SaturationTime(3.5e-3), &trace), None);
    }

    #[test]
    fn the_failure_names_the_arm_or_joint() {
        let robot = Robot::scout();
        let mut m = TrialMonitor::new(StopRule {
            error_tolerance: TOL,
            torque: TorqueRule::Envelope,
        })
        .expect("rule");
        let s = sample(7, &[0.0, 0.0], 0b100);
        let v = m.observe(&s).expect("fails");
        let f = m.failure(&v, &s, &robot);
        assert_eq!(f.place, robot.joint_names()[2]);
        assert!(f.message.contains("4.000 N m"), "{}", f.message);
        let s = sample(8, &[0.0, 0.0123], 0b1);
        let v = m.observe(&s).expect("fails");
        let f = m.failure(&v, &s, &robot);
        assert_eq!(f.place, robot.chains[1].end_effector);
        assert!(
            f.message.contains("E = 12.30 mm > 10.00 mm"),
            "{}",
            f.message
        );
        assert!(f
            .message
            .ends_with(&format!("while {} clipped", robot.joint_names()[0])));
    }

    #[test]
    fn bad_rules_are_errors_naming_the_key() {
        let bad = TrialMonitor::new(StopRule {
            error_tolerance: f64::NAN,
            torque: TorqueRule::Clip,
        });
        assert!(bad
            .expect_err("nan")
            .to_string()
            .contains("error_tolerance"));
        let bad = TrialMonitor::new(StopRule {
            error_tolerance: TOL,
            torque: TorqueRule::SaturationTime(0.0),
        });
        assert!(bad
            .expect_err("zero")
            .to_string()
            .contains("max_saturation_time"));
    }
}
