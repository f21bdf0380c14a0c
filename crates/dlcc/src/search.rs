//! The DLCC search of Fig. 8.
//!
//! Raise the payload in steps (default 100 g, the paper's blocks) from the
//! start value until a trial fails (the error tolerance of eq 59, or the
//! torque criterion, see [`crate::simulate::TorqueRule`]), then bisect between
//! the last passing and the first failing payload down to the refinement
//! (default 1 g); which payloads, in which order, is
//! [`crate::payload_search`]. Every trial is an independent simulation: each
//! round's trials run on the rayon pool, and the searches of several
//! controllers and timing models run in parallel too. The answer is the
//! sequential algorithm's on any number of cores. Bisection assumes that a
//! trial that passes at some payload passes at every smaller one; the tests
//! check it around the answer.

use rayon::prelude::*;

use crate::error::Result;
use crate::payload_search::PayloadSearch;
use crate::perturbed_plant::PerturbedPlant;
use crate::record::{BindingLimit, TrialRecord};
use crate::reference_source::ReferenceSource;
use crate::simulate::{simulate, Failure, LoopController, Outcome, SimSettings};

/// The payload grid of one search, in grams (integers avoid a drifting
/// floating-point grid).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchGrid {
    /// First payload (kg).
    pub start: f64,
    /// Coarse step (kg).
    pub step: f64,
    /// Bisection resolution (kg).
    pub refinement: f64,
    /// Largest payload tried (kg).
    pub max: f64,
}

impl SearchGrid {
    /// Checks the grid; errors name the configuration key.
    pub fn validate(&self) -> Result<()> {
        let pos = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(crate::error::invalid(name, "finite and > 0", v))
            }
        };
        pos("dlcc.step", self.step)?;
        pos("dlcc.refinement", self.refinement)?;
        pos("dlcc.max_payload", self.max)?;
        if !(self.start.is_finite() && self.start >= 0.0 && self.start <= self.max) {
            return Err(crate::error::invalid(
                "dlcc.start_payload",
                "in [0, dlcc.max_payload]",
                self.start,
            ));
        }
        if self.refinement > self.step {
            return Err(crate::error::invalid(
                "dlcc.refinement",
                "<= dlcc.step",
                self.refinement,
            ));
        }
        Ok(())
    }
}

/// One evaluated trial.
#[derive(Debug, Clone)]
pub struct Trial {
    /// Payload (kg).
    pub payload: f64,
    /// The simulation's outcome (with records if they were asked for).
    pub outcome: Outcome,
}

impl Trial {
    /// Did it pass?
    pub fn passed(&self) -> bool {
        self.outcome.failure.is_none()
    }
}

/// The result of one search.
#[derive(Debug, Clone)]
pub struct SearchResult {
    /// Controller name.
    pub controller: String,
    /// Timing model name.
    pub timing: String,
    /// The DLCC (kg): the largest payload that passed; `None` if even the
    /// start payload failed.
    pub dlcc: Option<f64>,
    /// True if the largest payload tried still passed (the DLCC is at least `dlcc`).
    pub reached_max: bool,
    /// Why the smallest failing payload failed (the binding limit).
    pub failure: Option<Failure>,
    /// The last passing trial.
    pub last_pass: Option<Trial>,
    /// The first failing trial (smallest failing payload).
    pub first_fail: Option<Trial>,
    /// Every trial, in the order run.
    pub trials: Vec<TrialRecord>,
}

/// Runs the search: `controller(m)` makes a fresh controller that assumes a
/// payload of `m` kg, `plant(m)` the plant carrying it; `on_trial` is told of
/// every trial (for a progress bar).
pub fn search(
    controller: &(dyn Fn(f64) -> Result<Box<LoopController>> + Sync),
    plant: &(dyn Fn(f64) -> Result<PerturbedPlant> + Sync),
    reference: &dyn ReferenceSource,
    grid: &SearchGrid,
    settings: &SimSettings,
    on_trial: &(dyn Fn(&TrialRecord) + Sync),
) -> Result<SearchResult> {
    grid.validate()?;
    settings.validate()?;
    let name = controller(0.0)?.name().to_string();
    let robot = reference.robot();
    let (arms, joints) = (robot.chains.len(), robot.dof());
    let run = |grams: u64| -> Result<Trial> {
        let m = grams as f64 / 1000.0;
        let mut c = controller(m)?;
        let mut p = plant(m)?;
        let outcome = match simulate(c.as_mut(), &mut p, reference, settings) {
            Ok(o) if o.cancelled => {
                return Err(crate::error::DlccError::Cancelled {
                    t: o.simulated_time,
                })
            }
            Ok(o) => o,
            Err(e @ crate::error::DlccError::Cancelled { .. }) => return Err(e),
            // A solver failure or divergence fails the trial (numerical limit).
            Err(e) => Outcome {
                failure: Some(Failure {
                    binding: BindingLimit::Numerical,
                    t: f64::NAN,
                    place: String::new(),
                    message: e.to_string(),
                }),
                ..Outcome::empty(arms, joints)
            },
        };
        Ok(Trial {
            payload: m,
            outcome,
        })
    };
    let mut trials: Vec<TrialRecord> = Vec::new();
    let record = |t: &Trial, trials: &mut Vec<TrialRecord>| {
        let f = t.outcome.failure.as_ref();
        let r = TrialRecord {
            index: trials.len(),
            controller: name.clone(),
            timing: settings.timing.name().to_string(),
            payload: t.payload,
            passed: f.is_none(),
            binding: f.map(|f| f.binding),
            time: f.map(|f| f.t).filter(|t| t.is_finite()),
            joint: f.map(|f| f.place.clone()),
            max_error: t.outcome.max_error.iter().copied().fold(0.0, f64::max),
            saturated_time: t.outcome.saturated_time,
            message: f.map(|f| f.message.clone()).unwrap_or_default(),
        };
        on_trial(&r);
        trials.push(r);
    };
    // Trials run `width` at a time (independent simulations on the rayon
    // pool); the answer is that of the sequential algorithm whatever the
    // width, so it does not depend on the number of cores.
    let width = rayon::current_num_threads().max(2);
    let mut walk = PayloadSearch::new(grid, width)?;
    let mut last_pass: Option<Trial> = None;
    let mut first_fail: Option<Trial> = None;
    while !walk.is_done() {
        let round = walk.round();
        let results: Vec<Trial> = round.par_iter().map(|g| run(*g)).collect::<Result<_>>()?;
        let verdicts: Vec<bool> = results.iter().map(Trial::passed).collect();
        let used = walk.report(&round, &verdicts);
        for trial in results.into_iter().take(used) {
            record(&trial, &mut trials);
            if trial.passed() {
                last_pass = Some(trial);
            } else {
                first_fail = Some(trial);
            }
        }
    }
    Ok(SearchResult {
        controller: name,
        timing: settings.timing.name().to_string(),
        dlcc: last_pass.as_ref().map(|t| t.payload),
        reached_max: first_fail.is_none(),
        failure: first_fail.as_ref().and_then(|t| t.outcome.failure.clone()),
        last_pass,
        first_fail,
        trials,
    })
}
