//! Upper bounds on the work one configuration may ask for.
//!
//! Every value that drives a size (durations, steps, rates, the search grid)
//! is checked against these before anything is allocated or simulated, so a
//! typo such as `duration = 1e9` or `plant_step = 1e-12` is an error naming
//! the key instead of a multi-terabyte allocation or a run that never ends.
//! Each bound is far above what the paper's scenario needs and is stated in
//! the README.

/// Largest configuration file read (bytes). The full commented default
/// configuration is about a hundredth of it.
pub const MAX_CONFIG_BYTES: u64 = 1 << 20;

/// Largest number of plant integration steps in one run (path duration plus
/// `simulation.extra_time`, divided by the plant step). The default run has
/// 24 000; 1e7 is 40 minutes of simulated time at the default 0.25 ms step,
/// several minutes of computation.
pub const MAX_PLANT_STEPS: f64 = 1e7;

/// Largest number of recorded samples in one run (run time times
/// `output.record_rate`). A recorded step takes about 1 KiB in memory and in
/// the MCAP file; the default run records 6001.
pub const MAX_RECORDED_SAMPLES: f64 = 1e6;

/// Largest number of trials of one DLCC search (one controller, one timing
/// model): the coarse steps from `dlcc.start_payload` to `dlcc.max_payload`
/// plus the bisection down to `dlcc.refinement`. The default search needs
/// at most 38.
pub const MAX_TRIALS: f64 = 1000.0;

/// Largest number of samples of the path survey (path duration divided by
/// the survey step), which checks a path for singularities and joint limits
/// before any run.
pub const MAX_SURVEY_SAMPLES: f64 = 1e7;

/// How many plant steps a run integrates between two checks of its cancel
/// flag (Ctrl-C), whatever the control period: about a millisecond of
/// computation.
pub const CANCEL_CHECK_STEPS: usize = 64;

/// True if `x` is above `max` or is NaN (which no bound admits).
#[allow(clippy::neg_cmp_op_on_partial_ord)]
pub(crate) fn exceeds(x: f64, max: f64) -> bool {
    !(x <= max)
}
