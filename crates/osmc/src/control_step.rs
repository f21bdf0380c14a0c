//! The start and the end of a control step, shared by both controllers:
//! input checks, the state error (eq 3), the nominal model and the Riccati
//! gain, and the torque clipped to the motor envelope (eq 52).

use scout_dyn::Robot;

use crate::controller::{Joints, Reference, State, StepOutput, DOF, STATES};
use crate::error::ControlError;
use crate::gain::Gains;
use crate::nominal::{NominalModel, NominalStep};

/// Refuses NaN or infinite inputs.
pub fn check_inputs(t: f64, state: &State, reference: &Reference) -> Result<(), ControlError> {
    if !t.is_finite() {
        return Err(ControlError::NonFinite { name: "time" });
    }
    let finite = |v: &Joints| v.iter().all(|x| x.is_finite());
    if !finite(&state.q) || !finite(&state.qd) {
        return Err(ControlError::NonFinite { name: "state" });
    }
    if !finite(&reference.q)
        || !finite(&reference.qd)
        || !finite(&reference.qdd)
        || !reference.object_acceleration.iter().all(|x| x.is_finite())
        || !reference.object_position.iter().all(|x| x.is_finite())
        || reference
            .grip_forces
            .is_some_and(|f| !f.iter().flatten().all(|x| x.is_finite()))
    {
        return Err(ControlError::NonFinite { name: "reference" });
    }
    Ok(())
}

/// `x_tilde = x - x_des` (eq 3).
pub fn state_error(state: &State, reference: &Reference) -> nalgebra::SVector<f64, STATES> {
    let mut e = nalgebra::SVector::<f64, STATES>::zeros();
    for k in 0..DOF {
        e[k] = state.q[k] - reference.q[k];
        e[DOF + k] = state.qd[k] - reference.qd[k];
    }
    e
}

/// `x_des_dot = [q_dot_des; q_ddot_des]`.
pub fn reference_rate(reference: &Reference) -> nalgebra::SVector<f64, STATES> {
    let mut e = nalgebra::SVector::<f64, STATES>::zeros();
    for k in 0..DOF {
        e[k] = reference.qd[k];
        e[DOF + k] = reference.qdd[k];
    }
    e
}

/// Fills the torque fields of `out`: `u` clipped to eq (52) at the measured speeds.
pub fn finish(
    robot: &Robot,
    state: &State,
    u: &Joints,
    nominal: &NominalStep,
    out: &mut StepOutput,
) -> Result<(), ControlError> {
    if !u.iter().all(|x| x.is_finite()) {
        return Err(ControlError::NonFinite {
            name: "computed torque",
        });
    }
    out.torque_unclipped = *u;
    out.torque = *u;
    let mask = robot.clip_torques(out.torque.as_mut_slice(), state.qd.as_slice())?;
    out.clipped = (mask & 0x3f) as u8;
    for e in 0..nominal.shares.len() {
        out.load_share[e] = nominal.shares[e].percent;
        out.load_force[e] = nominal.shares[e].force;
    }
    Ok(())
}

/// The start of every control step of both controllers: input checks, the
/// nominal model at `state`, and the Riccati gain (kept from the last step
/// when `hold` and one exists).
pub fn prepare(
    nominal: &mut NominalModel,
    gains: &mut Gains,
    t: f64,
    state: &State,
    reference: &Reference,
    hold: bool,
) -> Result<(), ControlError> {
    check_inputs(t, state, reference)?;
    nominal.evaluate(state, reference)?;
    if !hold || !gains.has_gain() {
        let n = &nominal.step;
        gains.update(t, &n.A, &n.B, &n.S)?;
    }
    Ok(())
}
