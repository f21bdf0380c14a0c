//! How closely a run followed its reference: the homing move, then the
//! path, with the end-effector error `E` of eq (59) on the path.

use dlcc::path::JointReference;
use osmc::Joints;

use crate::error::Result;
use crate::homing::{homing_move, HOMING_TIME};

/// How closely a run followed its reference.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Tracking {
    /// Largest end-effector position error on the path (after the homing
    /// move), either arm, m: `E` of eq (59).
    pub max_ee_error: f64,
    /// RMS end-effector error on the path, both arms, m.
    pub rms_ee_error: f64,
    /// Largest joint-angle error against the reference over the whole run
    /// (homing and path), rad.
    pub max_joint_error: f64,
    /// Samples on the path.
    pub samples: usize,
}

/// The tracking error of the angles `q` sampled at loop times `t` against
/// the homing move from `from` and then `reference` (the reference at `t`
/// is the one the adaptor aimed at, without its one-period look-ahead).
pub fn tracking(
    reference: &JointReference,
    from: &Joints,
    samples: impl IntoIterator<Item = (f64, [f64; 6])>,
) -> Result<Tracking> {
    let robot = reference.robot();
    let mut data = robot.data();
    let start = reference.at(0.0)?.q;
    let (mut max_ee, mut sum2, mut n, mut max_j) = (0.0f64, 0.0f64, 0usize, 0.0f64);
    for (t, q) in samples {
        let q_ref = if t < HOMING_TIME {
            homing_move(t, from, &start).0
        } else {
            let tp = (t - HOMING_TIME).min(reference.path().duration());
            reference.at_with(tp, &mut data)?.q
        };
        for j in 0..6 {
            max_j = max_j.max((q[j] - q_ref[j]).abs());
        }
        if t >= HOMING_TIME {
            let tp = (t - HOMING_TIME).min(reference.path().duration());
            robot.update(&mut data, &q, &[0.0; 6])?;
            let targets = reference.end_effector_targets(tp);
            for (arm, target) in targets.iter().enumerate() {
                let p = robot.ee_pose(&data, arm)?.translation;
                let e = (p - target.p).norm();
                max_ee = max_ee.max(e);
                sum2 += e * e;
                n += 1;
            }
        }
    }
    Ok(Tracking {
        max_ee_error: max_ee,
        rms_ee_error: if n > 0 { (sum2 / n as f64).sqrt() } else { 0.0 },
        max_joint_error: max_j,
        samples: n / 2,
    })
}
