//! The SDRE baseline controller.

use scout_dyn::Robot;

use crate::control_step::{finish, prepare, state_error};
use crate::controller::{Controller, Joints, Reference, State, StepOutput, DOF};
use crate::error::ControlError;
use crate::gain::{prepare_psa, Gains};
use crate::nominal::NominalModel;
use crate::settings::{Horizon, SdreBaseline, Settings};

/// The SDRE tracking controller the paper compares OSMC against:
///
/// `u = u_ff - R^-1 B^T K x_tilde + u_add`,
/// `u_ff = M(q) q_ddot_des + (C(q, q_dot) + B_v) q_dot_des`,
///
/// with `K` the SDRE solution (eq 6) for the SDC pair at the measured state
/// (or the PSA / frozen gain) and `u_add = G + b_nl - J^T f_e` (eq 51). `u_ff`
/// is exactly the input that makes `x_des` an equilibrium of the nominal error
/// dynamics: with `x_dot = A(x) x + B(x) u` and `A(x) x - A(x) x_des = A(x)
/// x_tilde`, the error obeys `x_tilde_dot = (A - B R^-1 B^T K) x_tilde` when
/// `B u_ff = x_des_dot - A(x) x_des`, whose velocity rows give `u_ff` above
/// (the position rows hold identically).
///
/// With the discrete-time design ([`crate::Design::Discrete`]) the feedback
/// is the DARE gain of the pair discretised over the control period,
/// `u = u_ff - K_d x_tilde + u_add`.
/// With [`SdreBaseline::Regulator`] `u_ff` is left out: `u = u_add - R^-1
/// B^T K x_tilde`, the SDRE regulator on the tracking error.
#[derive(Debug, Clone)]
pub struct Sdre {
    nominal: NominalModel,
    gains: Gains,
    baseline: SdreBaseline,
}

impl Sdre {
    /// The controller for the nominal `robot` (two 3-DOF arms).
    pub fn new(robot: Robot, settings: &Settings) -> Result<Sdre, ControlError> {
        settings.validate()?;
        let mut nominal = NominalModel::new(
            robot,
            &settings.R,
            &settings.load_weights,
            settings.payload_mass,
        )?;
        nominal.set_load_split(settings.load_split);
        let mut gains = Gains::new(
            settings.gain,
            Horizon::Steady,
            settings.design,
            &settings.Q,
            &settings.R,
        )?;
        prepare_psa(settings, &mut nominal, &mut gains)?;
        Ok(Sdre {
            nominal,
            gains,
            baseline: settings.sdre_baseline,
        })
    }

    /// The gain of the latest step.
    #[allow(non_snake_case)]
    pub fn K(&self) -> &crate::nominal::StateMatrix {
        &self.gains.K
    }

    /// The discrete design's state feedback `K_d` of the latest step
    /// (`u = u_ff - K_d x_tilde + u_add`); zero for the continuous design.
    pub fn feedback(&self) -> &nalgebra::SMatrix<f64, DOF, { crate::controller::STATES }> {
        &self.gains.feedback
    }

    /// The nominal model terms of the latest step.
    pub fn nominal(&self) -> &crate::nominal::NominalStep {
        &self.nominal.step
    }
}

impl Controller for Sdre {
    fn name(&self) -> &'static str {
        "sdre"
    }

    fn step(
        &mut self,
        t: f64,
        state: &State,
        reference: &Reference,
        out: &mut StepOutput,
    ) -> Result<(), ControlError> {
        self.compute(t, state, reference, out, false)
    }

    fn step_holding_gain(
        &mut self,
        t: f64,
        state: &State,
        reference: &Reference,
        out: &mut StepOutput,
    ) -> Result<(), ControlError> {
        self.compute(t, state, reference, out, true)
    }

    fn reset(&mut self) {
        self.gains.reset();
    }
}

impl Sdre {
    fn compute(
        &mut self,
        t: f64,
        state: &State,
        reference: &Reference,
        out: &mut StepOutput,
        hold: bool,
    ) -> Result<(), ControlError> {
        prepare(
            &mut self.nominal,
            &mut self.gains,
            t,
            state,
            reference,
            hold,
        )?;
        let n = &self.nominal.step;
        let x_tilde = state_error(state, reference);
        let kx_vel: Joints = self.gains.K.fixed_rows::<DOF>(DOF) * x_tilde;
        // B^T K x_tilde = M^-1 (K x_tilde)_vel: also the sliding variable of eq (3).
        let btkx = n.M_inv * kx_vel;
        let u_ff = match self.baseline {
            SdreBaseline::Full => n.M * reference.qdd + n.C_v * reference.qd,
            SdreBaseline::Regulator => Joints::zeros(),
        };
        let u = if self.gains.is_discrete() {
            u_ff - self.gains.feedback * x_tilde + n.u_add
        } else {
            u_ff - self.nominal.R_inv() * btkx + n.u_add
        };
        out.s = btkx;
        finish(self.nominal.robot(), state, &u, n, out)
    }
}
