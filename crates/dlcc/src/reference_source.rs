//! What the closed loop ([`crate::simulate`]) asks of a desired motion, for
//! any layout: the joint reference `x_des` with the payload's motion at a
//! time, and the end-effector targets `R_ed` of eq (59). The Scout's
//! [`JointReference`] (closed-form IK along the task-space path) is one, any
//! robot's [`DynJointReference`] (resolved rate along the path) another; a
//! test or another path model can supply its own.

use nalgebra::Vector3;
use osmc::DynReference;
use scout_dyn::{Data, Robot};

use crate::error::Result;
use crate::path::JointReference;
use crate::resolved_rate::DynJointReference;

/// A desired motion of the robot over `[0, duration]`.
pub trait ReferenceSource: Sync {
    /// The robot the reference is for (its joints and end effectors size the
    /// reference).
    fn robot(&self) -> &Robot;

    /// Length of the motion (s).
    fn duration(&self) -> f64;

    /// The reference at `t` in `[0, duration]` into `out` (sized for the
    /// robot; `grip_forces` left as it is), `data` (made by
    /// `robot().data()`) as workspace.
    fn reference_into(&self, t: f64, data: &mut Data, out: &mut DynReference) -> Result<()>;

    /// The end-effector targets `R_ed` (world, m) at `t` in `[0, duration]`,
    /// one per end effector, `data` (made by `robot().data()`) as
    /// workspace.
    fn targets_into(&self, t: f64, data: &mut Data, out: &mut [Vector3<f64>]) -> Result<()>;

    /// The reference at any `t >= 0`: after the end, its last point with zero
    /// speed and acceleration (the hold of `simulation.extra_time`).
    fn reference_or_hold(&self, t: f64, data: &mut Data, out: &mut DynReference) -> Result<()> {
        let end = self.duration();
        self.reference_into(t.min(end), data, out)?;
        if t > end {
            out.qd.fill(0.0);
            out.qdd.fill(0.0);
            out.object_acceleration = Vector3::zeros();
        }
        Ok(())
    }
}

impl ReferenceSource for JointReference {
    fn robot(&self) -> &Robot {
        JointReference::robot(self)
    }

    fn duration(&self) -> f64 {
        self.path().duration()
    }

    fn reference_into(&self, t: f64, data: &mut Data, out: &mut DynReference) -> Result<()> {
        let r = self.at_with(t, data)?;
        let n = r.q.len();
        if out.q.len() != n || out.qd.len() != n || out.qdd.len() != n {
            return Err(crate::error::invalid(
                "reference",
                format!("sized for {n} joints"),
                out.q.len(),
            ));
        }
        out.q.copy_from(&r.q);
        out.qd.copy_from(&r.qd);
        out.qdd.copy_from(&r.qdd);
        out.object_acceleration = r.object_acceleration;
        out.object_position = r.object_position;
        Ok(())
    }

    fn targets_into(&self, t: f64, _data: &mut Data, out: &mut [Vector3<f64>]) -> Result<()> {
        for (o, p) in out.iter_mut().zip(self.end_effector_targets(t)) {
            *o = p.p;
        }
        Ok(())
    }
}

impl ReferenceSource for DynJointReference {
    fn robot(&self) -> &Robot {
        DynJointReference::robot(self)
    }

    fn duration(&self) -> f64 {
        self.path().duration()
    }

    fn reference_into(&self, t: f64, _data: &mut Data, out: &mut DynReference) -> Result<()> {
        let grip_forces = out.grip_forces;
        self.at_into(t, out)?;
        out.grip_forces = grip_forces;
        Ok(())
    }

    fn targets_into(&self, t: f64, _data: &mut Data, out: &mut [Vector3<f64>]) -> Result<()> {
        let c = self.path().sample(t).p;
        for (o, g) in out.iter_mut().zip(self.grips()) {
            *o = c + g;
        }
        Ok(())
    }
}
