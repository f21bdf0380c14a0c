//! The start and the end of a control step, shared by both controllers:
//! input checks, the state error (eq 3), the nominal model and the Riccati
//! gain, and the torque clipped to the motor envelope (eq 52).

use nalgebra::{DefaultAllocator, Dim, OVector};
use scout_dyn::Robot;
use sdre::StateDim;

use crate::controller::{Output, ReferenceOf, StateOf};
use crate::dims::LawAlloc;
use crate::error::ControlError;
use crate::gain::Gains;
use crate::nominal::{NominalModelOf, NominalStepOf};

fn check_len(name: &'static str, n: usize, found: usize) -> Result<(), ControlError> {
    if n == found {
        Ok(())
    } else {
        Err(ControlError::Dimension {
            name,
            expected: n,
            found,
        })
    }
}

/// Refuses inputs of the wrong length for `n` joints and NaN or infinite
/// inputs.
pub fn check_inputs<J: Dim>(
    n: usize,
    t: f64,
    state: &StateOf<J>,
    reference: &ReferenceOf<J>,
) -> Result<(), ControlError>
where
    DefaultAllocator: nalgebra::allocator::Allocator<J>,
{
    check_len("state.q", n, state.q.len())?;
    check_len("state.qd", n, state.qd.len())?;
    check_len("reference.q", n, reference.q.len())?;
    check_len("reference.qd", n, reference.qd.len())?;
    check_len("reference.qdd", n, reference.qdd.len())?;
    if !t.is_finite() {
        return Err(ControlError::NonFinite { name: "time" });
    }
    let finite = |v: &OVector<f64, J>| v.iter().all(|x| x.is_finite());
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

/// `x_tilde = x - x_des` (eq 3) into `e`.
pub fn state_error<J: Dim, X: StateDim>(
    state: &StateOf<J>,
    reference: &ReferenceOf<J>,
    e: &mut OVector<f64, X>,
) where
    DefaultAllocator: LawAlloc<J, X>,
{
    let n = state.q.len();
    for k in 0..n {
        e[k] = state.q[k] - reference.q[k];
        e[n + k] = state.qd[k] - reference.qd[k];
    }
}

/// `x_des_dot = [q_dot_des; q_ddot_des]` into `e`.
pub fn reference_rate<J: Dim, X: StateDim>(reference: &ReferenceOf<J>, e: &mut OVector<f64, X>)
where
    DefaultAllocator: LawAlloc<J, X>,
{
    let n = reference.q.len();
    for k in 0..n {
        e[k] = reference.qd[k];
        e[n + k] = reference.qdd[k];
    }
}

/// Clips `u` to eq (52) at the measured speeds (into `clipped`) and writes
/// the step's result into `out`.
pub fn finish<J: Dim, X: StateDim, O: Output<J>>(
    robot: &Robot,
    state: &StateOf<J>,
    u: &OVector<f64, J>,
    s: &OVector<f64, J>,
    nominal: &NominalStepOf<J, X>,
    clipped: &mut OVector<f64, J>,
    out: &mut O,
) -> Result<(), ControlError>
where
    DefaultAllocator: LawAlloc<J, X>,
{
    if !u.iter().all(|x| x.is_finite()) {
        return Err(ControlError::NonFinite {
            name: "computed torque",
        });
    }
    clipped.copy_from(u);
    let mask = robot.clip_torques(clipped.as_mut_slice(), state.qd.as_slice())?;
    out.write(clipped, u, mask, s, &nominal.shares)
}

/// The start of every control step of both controllers: input checks, the
/// nominal model at `state`, and the Riccati gain (kept from the last step
/// when `hold` and one exists).
pub fn prepare<J: Dim, X: StateDim>(
    nominal: &mut NominalModelOf<J, X>,
    gains: &mut Gains<J, X>,
    t: f64,
    state: &StateOf<J>,
    reference: &ReferenceOf<J>,
    hold: bool,
) -> Result<(), ControlError>
where
    DefaultAllocator: LawAlloc<J, X>,
{
    check_inputs(nominal.layout().inputs(), t, state, reference)?;
    nominal.evaluate(state, reference)?;
    if !hold || !gains.has_gain() {
        let n = &nominal.step;
        gains.update(t, &n.A, &n.B, &n.S)?;
    }
    Ok(())
}
