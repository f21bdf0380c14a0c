//! Helpers shared by this crate's physical-law tests.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use scout_dyn::Robot;

/// A random state within the joint limits (continuous joints in [-pi, pi]).
pub fn random_state(robot: &Robot, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
    let q = robot
        .bodies
        .iter()
        .map(|b| {
            let (lo, hi) = if b.lower.is_finite() {
                (b.lower, b.upper)
            } else {
                (-3.1, 3.1)
            };
            rng.random_range(lo..hi)
        })
        .collect();
    let qd = robot
        .actuators
        .iter()
        .map(|a| rng.random_range(-a.no_load_speed..a.no_load_speed))
        .collect();
    (q, qd)
}
