//! The SDRE baseline controller.

use nalgebra::{DefaultAllocator, Dim, Dyn, OMatrix, OVector, U1};
use scout_dyn::Robot;
use sdre::{Mat, StateDim};

use crate::control_step::{finish, prepare, state_error};
use crate::controller::{Controller, Output, ReferenceOf, ScoutJoints, ScoutStates, StateOf};
use crate::dims::LawAlloc;
use crate::error::ControlError;
use crate::gain::{law_parts, Gains};
use crate::nominal::{NominalModelOf, NominalStepOf};
use crate::settings::{DynSettings, Horizon, LoadWeights, SdreBaseline, Settings, SettingsOf};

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
pub struct SdreOf<J: Dim, X: StateDim>
where
    DefaultAllocator: LawAlloc<J, X>,
{
    nominal: NominalModelOf<J, X>,
    gains: Gains<J, X>,
    baseline: SdreBaseline,
    x_tilde: OVector<f64, X>,
    kx_vel: OVector<f64, J>,
    btkx: OVector<f64, J>,
    a: OVector<f64, J>,
    u: OVector<f64, J>,
    clipped: OVector<f64, J>,
}

/// The SDRE baseline for the Scout (fixed sizes).
pub type Sdre = SdreOf<ScoutJoints, ScoutStates>;
/// The SDRE baseline for any layout (dynamic sizes).
pub type DynSdre = SdreOf<Dyn, Dyn>;

impl Sdre {
    /// The controller for the nominal `robot` (the Scout's shape).
    pub fn new(robot: Robot, settings: &Settings) -> Result<Sdre, ControlError> {
        Self::with_settings(robot, settings)
    }
}

impl DynSdre {
    /// The controller for the nominal `robot`, any layout.
    pub fn new(robot: Robot, settings: &DynSettings) -> Result<DynSdre, ControlError> {
        Self::with_settings(robot, settings)
    }
}

impl<J: Dim, X: StateDim> SdreOf<J, X>
where
    DefaultAllocator: LawAlloc<J, X>,
{
    /// The controller for the nominal `robot` with `settings` sized for its
    /// layout.
    pub fn with_settings<W: LoadWeights>(
        robot: Robot,
        settings: &SettingsOf<J, X, W>,
    ) -> Result<Self, ControlError> {
        let (layout, nominal, gains) = law_parts(robot, settings, Horizon::Steady)?;
        let n = layout.inputs();
        let (j, x) = (J::from_usize(n), X::from_usize(2 * n));
        let jv = || OVector::<f64, J>::zeros_generic(j, U1);
        Ok(SdreOf {
            nominal,
            gains,
            baseline: settings.sdre_baseline,
            x_tilde: OVector::zeros_generic(x, U1),
            kx_vel: jv(),
            btkx: jv(),
            a: jv(),
            u: jv(),
            clipped: jv(),
        })
    }

    /// The gain of the latest step.
    #[allow(non_snake_case)]
    pub fn K(&self) -> &Mat<X> {
        &self.gains.K
    }

    /// The discrete design's state feedback `K_d` of the latest step
    /// (`u = u_ff - K_d x_tilde + u_add`); zero for the continuous design.
    pub fn feedback(&self) -> &OMatrix<f64, J, X> {
        &self.gains.feedback
    }

    /// The independent subsystems sdre split the latest exact Riccati
    /// problem into (1: solved coupled).
    pub fn riccati_subsystems(&self) -> usize {
        self.gains.subsystems()
    }

    /// The nominal model terms of the latest step.
    pub fn nominal(&self) -> &NominalStepOf<J, X> {
        &self.nominal.step
    }
}

impl<J: Dim, X: StateDim, O: Output<J>> Controller<J, O> for SdreOf<J, X>
where
    DefaultAllocator: LawAlloc<J, X>,
    Self: Send,
{
    fn name(&self) -> &'static str {
        "sdre"
    }

    fn step(
        &mut self,
        t: f64,
        state: &StateOf<J>,
        reference: &ReferenceOf<J>,
        out: &mut O,
    ) -> Result<(), ControlError> {
        self.compute(t, state, reference, out, false)
    }

    fn step_holding_gain(
        &mut self,
        t: f64,
        state: &StateOf<J>,
        reference: &ReferenceOf<J>,
        out: &mut O,
    ) -> Result<(), ControlError> {
        self.compute(t, state, reference, out, true)
    }

    fn reset(&mut self) {
        self.gains.reset();
    }
}

impl<J: Dim, X: StateDim> SdreOf<J, X>
where
    DefaultAllocator: LawAlloc<J, X>,
{
    fn compute<O: Output<J>>(
        &mut self,
        t: f64,
        state: &StateOf<J>,
        reference: &ReferenceOf<J>,
        out: &mut O,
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
        let dof = state.q.len();
        let (j, x) = (J::from_usize(dof), X::from_usize(2 * dof));
        let n = &self.nominal.step;
        state_error(state, reference, &mut self.x_tilde);
        self.kx_vel.gemv(
            1.0,
            &self.gains.K.generic_view((dof, 0), (j, x)),
            &self.x_tilde,
            0.0,
        );
        // B^T K x_tilde = M^-1 (K x_tilde)_vel: also the sliding variable of eq (3).
        self.btkx.gemv(1.0, &n.M_inv, &self.kx_vel, 0.0);
        match self.baseline {
            SdreBaseline::Full => {
                self.u.gemv(1.0, &n.M, &reference.qdd, 0.0);
                self.a.gemv(1.0, &n.C_v, &reference.qd, 0.0);
                self.u += &self.a;
            }
            SdreBaseline::Regulator => self.u.fill(0.0),
        }
        if self.gains.is_discrete() {
            self.a.gemv(1.0, &self.gains.feedback, &self.x_tilde, 0.0);
        } else {
            self.a.gemv(1.0, self.nominal.R_inv(), &self.btkx, 0.0);
        }
        let n = &self.nominal.step;
        self.u -= &self.a;
        self.u += &n.u_add;
        finish(
            self.nominal.robot(),
            state,
            &self.u,
            &self.btkx,
            n,
            &mut self.clipped,
            out,
        )
    }
}
