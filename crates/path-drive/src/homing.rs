//! The homing move: from the first measured posture to the path's start,
//! before the path begins.
//!
//! A quintic joint-space move of [`HOMING_TIME`] seconds,
//! `q(t) = q_from + (q_start - q_from) s(t / HOMING_TIME)` with
//! `s(u) = 10 u^3 - 15 u^4 + 6 u^5`: at rest (zero speed and acceleration)
//! at both ends, so the path starts from rest at its start posture as in
//! the simulator.

use osmc::Joints;

/// Seconds to move from wherever the robot is to the path's start posture
/// (a quintic joint-space move, at rest at both ends) before the path begins.
pub const HOMING_TIME: f64 = 2.0;

/// `s(u)`, `s'(u)` and `s''(u)` of the quintic time law, `u` clamped to
/// `[0, 1]`.
fn quintic(u: f64) -> (f64, f64, f64) {
    let u = u.clamp(0.0, 1.0);
    (
        10.0 * u.powi(3) - 15.0 * u.powi(4) + 6.0 * u.powi(5),
        30.0 * u.powi(2) - 60.0 * u.powi(3) + 30.0 * u.powi(4),
        60.0 * u - 180.0 * u.powi(2) + 120.0 * u.powi(3),
    )
}

/// The homing move at loop time `t` from `from` to `to`: posture (rad),
/// speed (rad/s) and acceleration (rad/s^2). Past [`HOMING_TIME`] it rests
/// at `to`.
pub fn homing_move(t: f64, from: &Joints, to: &Joints) -> (Joints, Joints, Joints) {
    let (s, ds, dds) = quintic(t / HOMING_TIME);
    let d = to - from;
    (
        from + d * s,
        d * (ds / HOMING_TIME),
        d * (dds / (HOMING_TIME * HOMING_TIME)),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// At rest at both ends, and the speed and acceleration are the
    /// derivatives of the posture (central differences).
    #[test]
    fn the_move_starts_and_ends_at_rest_and_its_derivatives_agree() {
        let from = Joints::from_fn(|j, _| 0.1 * j as f64 - 0.2);
        let to = Joints::from_fn(|j, _| -0.05 * j as f64 + 0.3);
        let (q0, qd0, qdd0) = homing_move(0.0, &from, &to);
        let (q1, qd1, qdd1) = homing_move(HOMING_TIME, &from, &to);
        assert_eq!(q0, from);
        assert!((q1 - to).norm() < 1e-15);
        for v in [qd0, qdd0, qd1, qdd1] {
            assert!(v.norm() < 1e-15, "{v}");
        }
        let h = 1e-5;
        for t in [0.3, 1.0, 1.7] {
            let (qm, qdm, _) = homing_move(t - h, &from, &to);
            let (qp, qdp, _) = homing_move(t + h, &from, &to);
            let (_, qd, qdd) = homing_move(t, &from, &to);
            assert!(((qp - qm) / (2.0 * h) - qd).norm() < 1e-8);
            assert!(((qdp - qdm) / (2.0 * h) - qdd).norm() < 1e-6);
        }
        // Halfway by symmetry of the time law.
        let (qh, _, _) = homing_move(HOMING_TIME / 2.0, &from, &to);
        assert!((qh - (from + to) / 2.0).norm() < 1e-15);
    }
}
