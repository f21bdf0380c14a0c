//! The optimal sliding mode controller: eqs (3), (14)-(17), (23), (31).

use nalgebra::{DefaultAllocator, Dim, Dyn, OMatrix, OVector, U1};
use scout_dyn::Robot;
use sdre::{Mat, StateDim};

use crate::control_step::{finish, prepare, reference_rate, state_error};
use crate::controller::{Controller, Output, ReferenceOf, ScoutJoints, ScoutStates, StateOf};
use crate::correction_gain::{correction_gain, CorrectionGainOf, CorrectionWork};
use crate::dims::LawAlloc;
use crate::error::ControlError;
use crate::gain::{law_parts, Gains};
use crate::nominal::{NominalModelOf, NominalStepOf};
use crate::settings::{
    DynSettings, LoadWeights, Settings, SettingsOf, Switching, UncertaintyBoundsOf,
};
use crate::spd_inverse::SpdInverse;

/// Internal quantities of the latest OSMC step (for tests, logs, analysis).
#[allow(non_snake_case)]
#[derive(Debug, Clone, PartialEq)]
pub struct OsmcDiagnosticsOf<J: Dim>
where
    DefaultAllocator: nalgebra::allocator::Allocator<J>,
{
    /// The sliding variable `s = B^T K x_tilde` (eq 3).
    pub s: OVector<f64, J>,
    /// The equivalent control `u_n` (eq 14 with eq 17's `K_dot`).
    pub u_n: OVector<f64, J>,
    /// The correction `u_corr` (eq 15).
    pub u_corr: OVector<f64, J>,
    /// Correction gain and bounds (eqs 18-24, 31).
    pub correction: CorrectionGainOf<J>,
}

/// The Scout's OSMC diagnostics.
pub type OsmcDiagnostics = OsmcDiagnosticsOf<ScoutJoints>;
impl Copy for OsmcDiagnostics {}

/// Preallocated vectors and matrices of one OSMC step.
#[allow(non_snake_case)]
#[derive(Debug, Clone)]
struct Work<J: Dim, X: StateDim>
where
    DefaultAllocator: LawAlloc<J, X>,
{
    x_tilde: OVector<f64, X>,
    drift: OVector<f64, X>,
    kx_vel: OVector<f64, J>,
    r: OVector<f64, J>,
    a: OVector<f64, J>,
    b: OVector<f64, J>,
    qdd_n: OVector<f64, J>,
    magnitudes: OVector<f64, J>,
    friction_abs: OVector<f64, J>,
    u: OVector<f64, J>,
    clipped: OVector<f64, J>,
    K22: OMatrix<f64, J, J>,
    K22_inv: OMatrix<f64, J, J>,
    correction: CorrectionWork<J>,
}

impl<J: Dim, X: StateDim> Work<J, X>
where
    DefaultAllocator: LawAlloc<J, X>,
{
    fn new(n: usize, blocks: &[Vec<usize>]) -> Self {
        let (j, x) = (J::from_usize(n), X::from_usize(2 * n));
        let jv = || OVector::<f64, J>::zeros_generic(j, U1);
        Work {
            x_tilde: OVector::zeros_generic(x, U1),
            drift: OVector::zeros_generic(x, U1),
            kx_vel: jv(),
            r: jv(),
            a: jv(),
            b: jv(),
            qdd_n: jv(),
            magnitudes: jv(),
            friction_abs: jv(),
            u: jv(),
            clipped: jv(),
            K22: OMatrix::zeros_generic(j, j),
            K22_inv: OMatrix::zeros_generic(j, j),
            correction: CorrectionWork::new(n, blocks),
        }
    }
}

/// OSMC with the algebraic sliding surface `s = B^T K x_tilde` (eq 3):
///
/// `u = u_n + u_corr + u_add`,
/// `u_n = (B^T K B)^-1 [B^T K x_des_dot - B_dot^T K x_tilde - B^T K_dot x_tilde - B^T K f_hat]` (eq 14),
/// `u_corr = -(B^T K B)^-1 K_corr sw(s)` (eq 15),
///
/// with the nominal drift `f_hat = A(x) x` (eqs 48-50; gravity, the
/// non-linear friction and the load are compensated by `u_add` of eq 51),
/// `K_dot` from eq (5) as eq (17) substitutes it (or zero for steady,
/// PSA and frozen gains), `B_dot = [0; -M^-1 M_dot M^-1]` with
/// `M_dot = C + C^T`, and `sw` the sign or the boundary-layer saturation.
/// For `B = [0; M^-1]`: `B^T K v = M^-1 (K v)_vel`, `B^T K B = M^-1 K_22 M^-1`,
/// so `u_n = M K_22^-1 [(K (x_des_dot - A x) - K_dot x_tilde)_vel + M_dot M^-1 (K x_tilde)_vel]`.
///
/// With the discrete-time design ([`crate::Design::Discrete`]) `K` is the
/// DARE solution `P` of the pair discretised over the control period and
/// `K_dot = 0`; the law is otherwise the same.
#[derive(Debug, Clone)]
pub struct OsmcOf<J: Dim, X: StateDim>
where
    DefaultAllocator: LawAlloc<J, X>,
{
    nominal: NominalModelOf<J, X>,
    gains: Gains<J, X>,
    switching: Switching,
    eta: OVector<f64, J>,
    bounds: UncertaintyBoundsOf<J>,
    k22_inverse: SpdInverse,
    work: Work<J, X>,
    diagnostics: OsmcDiagnosticsOf<J>,
}

/// OSMC for the Scout (fixed sizes).
pub type Osmc = OsmcOf<ScoutJoints, ScoutStates>;
/// OSMC for any layout (dynamic sizes).
pub type DynOsmc = OsmcOf<Dyn, Dyn>;

impl Osmc {
    /// The controller for the nominal `robot` (the Scout's shape).
    pub fn new(robot: Robot, settings: &Settings) -> Result<Osmc, ControlError> {
        Self::with_settings(robot, settings)
    }
}

impl DynOsmc {
    /// The controller for the nominal `robot`, any layout.
    pub fn new(robot: Robot, settings: &DynSettings) -> Result<DynOsmc, ControlError> {
        Self::with_settings(robot, settings)
    }
}

impl<J: Dim, X: StateDim> OsmcOf<J, X>
where
    DefaultAllocator: LawAlloc<J, X>,
{
    /// The controller for the nominal `robot` with `settings` sized for its
    /// layout.
    pub fn with_settings<W: LoadWeights>(
        robot: Robot,
        settings: &SettingsOf<J, X, W>,
    ) -> Result<Self, ControlError> {
        let (layout, nominal, gains) = law_parts(robot, settings, settings.horizon)?;
        let n = layout.inputs();
        let z = OVector::<f64, J>::zeros_generic(J::from_usize(n), U1);
        let blocks = layout.joint_blocks();
        Ok(OsmcOf {
            work: Work::new(n, &blocks),
            k22_inverse: SpdInverse::new(blocks),
            nominal,
            gains,
            switching: settings.switching,
            eta: settings.eta.clone(),
            bounds: settings.uncertainty.clone(),
            diagnostics: OsmcDiagnosticsOf {
                s: z.clone(),
                u_n: z.clone(),
                u_corr: z,
                correction: CorrectionGainOf::zeros(n),
            },
        })
    }

    /// Internal quantities of the latest step.
    pub fn diagnostics(&self) -> &OsmcDiagnosticsOf<J> {
        &self.diagnostics
    }

    /// The Riccati gain `K` of the latest step and its time derivative
    /// `K_dot` (zero unless the exact finite-horizon gain is used).
    #[allow(non_snake_case)]
    pub fn gain(&self) -> (&Mat<X>, &Mat<X>) {
        (&self.gains.K, &self.gains.K_dot)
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

/// `sw(s)` of eq (15) for a joint whose correction gain is `k_corr`.
fn switch(switching: Switching, s: f64, k_corr: f64) -> f64 {
    match switching {
        Switching::Sign => {
            if s > 0.0 {
                1.0
            } else if s < 0.0 {
                -1.0
            } else {
                0.0
            }
        }
        Switching::Saturation { phi } => (s / phi).clamp(-1.0, 1.0),
        Switching::BoundaryLayer { lambda } => {
            if k_corr > 0.0 {
                (s * lambda / k_corr).clamp(-1.0, 1.0)
            } else {
                0.0
            }
        }
    }
}

impl<J: Dim, X: StateDim, O: Output<J>> Controller<J, O> for OsmcOf<J, X>
where
    DefaultAllocator: LawAlloc<J, X>,
    Self: Send,
{
    fn name(&self) -> &'static str {
        "osmc"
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

impl<J: Dim, X: StateDim> OsmcOf<J, X>
where
    DefaultAllocator: LawAlloc<J, X>,
{
    #[allow(non_snake_case)]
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
        let j = J::from_usize(dof);
        let w = &mut self.work;
        let d = &mut self.diagnostics;
        let n = &self.nominal.step;
        let (K, K_dot) = (&self.gains.K, &self.gains.K_dot);
        state_error(state, reference, &mut w.x_tilde);
        // Only the velocity rows of K v are needed (B = [0; M^-1]), and
        // A x = [q_dot; A_22 q_dot] (eqs 48-50).
        let x = X::from_usize(2 * dof);
        let K_vel = K.generic_view((dof, 0), (j, x));
        w.kx_vel.gemv(1.0, &K_vel, &w.x_tilde, 0.0);
        w.K22.copy_from(&K.generic_view((dof, dof), (j, j)));
        if !self
            .k22_inverse
            .invert(w.K22.as_slice(), dof, w.K22_inv.as_mut_slice())
        {
            return Err(ControlError::SingularSurface { t });
        }
        d.s.gemv(1.0, &n.M_inv, &w.kx_vel, 0.0);
        // Equivalent control, eq (14).
        reference_rate(reference, &mut w.drift);
        w.a.gemv(1.0, &n.A.generic_view((dof, dof), (j, j)), &state.qd, 0.0);
        for k in 0..dof {
            w.drift[k] -= state.qd[k];
            w.drift[dof + k] -= w.a[k];
        }
        w.r.gemv(1.0, &K_vel, &w.drift, 0.0);
        w.a.gemv(1.0, &K_dot.generic_view((dof, 0), (j, x)), &w.x_tilde, 0.0);
        w.r -= &w.a;
        w.a.gemv(1.0, &n.M_dot, &d.s, 0.0);
        w.r += &w.a;
        w.a.gemv(1.0, &w.K22_inv, &w.r, 0.0);
        d.u_n.gemv(1.0, &n.M, &w.a, 0.0);
        // Bounds and correction gain, eqs (18)-(24), (31), at the nominal
        // acceleration under u_add + u_n.
        w.a.gemv(1.0, &n.C_v, &state.qd, 0.0);
        w.b.copy_from(&d.u_n);
        w.b -= &w.a;
        w.qdd_n.gemv(1.0, &n.M_inv, &w.b, 0.0);
        self.nominal.body_magnitudes(&w.qdd_n, &mut w.magnitudes)?;
        let n = &self.nominal.step;
        for k in 0..dof {
            w.friction_abs[k] = n.friction[k].abs();
        }
        correction_gain(
            n,
            &w.K22,
            &w.magnitudes,
            &w.friction_abs,
            &self.bounds,
            &self.eta,
            &mut w.correction,
            &mut d.correction,
        );
        let k_corr = &d.correction.k_corr;
        for k in 0..dof {
            w.a[k] = k_corr[k] * switch(self.switching, d.s[k], k_corr[k]);
        }
        // Eq (15): u_corr = -(B^T K B)^-1 K_corr sw(s) = -M K22^-1 M K_corr sw(s).
        w.b.gemv(1.0, &n.M, &w.a, 0.0);
        w.a.gemv(1.0, &w.K22_inv, &w.b, 0.0);
        d.u_corr.gemv(1.0, &n.M, &w.a, 0.0);
        d.u_corr.neg_mut();
        w.u.copy_from(&d.u_n);
        w.u += &d.u_corr;
        w.u += &n.u_add;
        finish(
            self.nominal.robot(),
            state,
            &w.u,
            &d.s,
            n,
            &mut w.clipped,
            out,
        )
    }
}
