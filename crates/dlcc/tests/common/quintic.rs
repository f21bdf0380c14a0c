//! A joint-space quintic reference for the tests on robots other than the
//! Scout (the object's motion from forward kinematics).

use dlcc::ReferenceSource;
use nalgebra::{SMatrix, Vector3, Vector6};
use osmc::DynReference;
use scout_dyn::{Data, Robot};

/// A joint-space quintic rest-to-rest from `q0` to `q0 + dq` over `T` s; the
/// object held at the mean of the hands (the hand itself for one arm); the
/// targets are the hands' positions at the reference posture. `N` joints.
pub struct Quintic<const N: usize> {
    robot: Robot,
    q0: [f64; N],
    dq: [f64; N],
    duration: f64,
}

impl<const N: usize> Quintic<N> {
    pub fn new(robot: Robot, q0: &[f64], dq: &[f64], duration: f64) -> Self {
        assert_eq!(robot.dof(), N);
        Quintic {
            robot,
            q0: q0.try_into().unwrap(),
            dq: dq.try_into().unwrap(),
            duration,
        }
    }

    /// `(s, s_dot, s_ddot)` of the quintic time law at `t`.
    fn law(&self, t: f64) -> (f64, f64, f64) {
        let big_t = self.duration;
        let u = (t / big_t).clamp(0.0, 1.0);
        let s = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
        let sd = 30.0 * u * u * (1.0 - u) * (1.0 - u) / big_t;
        let sdd = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (big_t * big_t);
        (s, sd, sdd)
    }
}

impl<const N: usize> ReferenceSource for Quintic<N> {
    fn robot(&self) -> &Robot {
        &self.robot
    }

    fn duration(&self) -> f64 {
        self.duration
    }

    fn reference_into(&self, t: f64, data: &mut Data, out: &mut DynReference) -> dlcc::Result<()> {
        let (s, sd, sdd) = self.law(t);
        for k in 0..N {
            out.q[k] = self.q0[k] + self.dq[k] * s;
            out.qd[k] = self.dq[k] * sd;
            out.qdd[k] = self.dq[k] * sdd;
        }
        self.robot
            .update(data, out.q.as_slice(), out.qd.as_slice())?;
        let arms = self.robot.chains.len();
        let (mut p, mut a) = (Vector3::zeros(), Vector3::zeros());
        let mut jac = SMatrix::<f64, 6, N>::zeros();
        let mut jdqd = Vector6::zeros();
        for e in 0..arms {
            p += self.robot.ee_pose(data, e)?.translation;
            self.robot.jacobian_into(data, e, &mut jac)?;
            self.robot.jacobian_dot_qd_into(data, e, &mut jdqd)?;
            for r in 0..3 {
                a[r] += jdqd[r] + (0..N).map(|k| jac[(r, k)] * out.qdd[k]).sum::<f64>();
            }
        }
        out.object_position = p / arms as f64;
        out.object_acceleration = a / arms as f64;
        Ok(())
    }

    fn targets_into(&self, t: f64, data: &mut Data, out: &mut [Vector3<f64>]) -> dlcc::Result<()> {
        let (s, _, _) = self.law(t);
        let q: [f64; N] = std::array::from_fn(|k| self.q0[k] + self.dq[k] * s);
        self.robot.update(data, &q, &[0.0; N])?;
        for (e, o) in out.iter_mut().enumerate() {
            *o = self.robot.ee_pose(data, e)?.translation;
        }
        Ok(())
    }
}
