//! The optimal sliding mode controller: eqs (3), (14)-(17), (23), (31).

use scout_dyn::Robot;

use crate::control_step::{finish, prepare, reference_rate, state_error};
use crate::controller::{Controller, Joints, Reference, State, StepOutput, DOF};
use crate::correction_gain::{correction_gain, CorrectionGain};
use crate::error::ControlError;
use crate::gain::{prepare_psa, Gains};
use crate::nominal::{invert_spd_by_arm, JointMatrix, NominalModel, NominalStep, StateMatrix};
use crate::settings::{Settings, Switching, UncertaintyBounds};

/// Internal quantities of the latest OSMC step (for tests, logs, analysis).
#[allow(non_snake_case)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OsmcDiagnostics {
    /// The sliding variable `s = B^T K x_tilde` (eq 3).
    pub s: Joints,
    /// The equivalent control `u_n` (eq 14 with eq 17's `K_dot`).
    pub u_n: Joints,
    /// The correction `u_corr` (eq 15).
    pub u_corr: Joints,
    /// Correction gain and bounds (eqs 18-24, 31).
    pub correction: CorrectionGain,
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
pub struct Osmc {
    nominal: NominalModel,
    gains: Gains,
    switching: Switching,
    eta: Joints,
    bounds: UncertaintyBounds,
    diagnostics: OsmcDiagnostics,
}

impl Osmc {
    /// The controller for the nominal `robot` (two 3-DOF arms).
    pub fn new(robot: Robot, settings: &Settings) -> Result<Osmc, ControlError> {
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
            settings.horizon,
            settings.design,
            &settings.Q,
            &settings.R,
        )?;
        prepare_psa(settings, &mut nominal, &mut gains)?;
        Ok(Osmc {
            nominal,
            gains,
            switching: settings.switching,
            eta: settings.eta,
            bounds: settings.uncertainty,
            diagnostics: OsmcDiagnostics {
                s: Joints::zeros(),
                u_n: Joints::zeros(),
                u_corr: Joints::zeros(),
                correction: CorrectionGain::default(),
            },
        })
    }

    /// Internal quantities of the latest step.
    pub fn diagnostics(&self) -> &OsmcDiagnostics {
        &self.diagnostics
    }

    /// The Riccati gain `K` of the latest step and its time derivative
    /// `K_dot` (zero unless the exact finite-horizon gain is used).
    #[allow(non_snake_case)]
    pub fn gain(&self) -> (&StateMatrix, &StateMatrix) {
        (&self.gains.K, &self.gains.K_dot)
    }

    /// The nominal model terms of the latest step.
    pub fn nominal(&self) -> &NominalStep {
        &self.nominal.step
    }

    /// The switching function `sw(s)` of eq (15) for a joint whose
    /// correction gain is `k_corr`.
    fn switch(&self, s: f64, k_corr: f64) -> f64 {
        match self.switching {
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
}

impl Controller for Osmc {
    fn name(&self) -> &'static str {
        "osmc"
    }

    #[allow(non_snake_case)]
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

impl Osmc {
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
        let (K, K_dot) = (&self.gains.K, &self.gains.K_dot);
        let x_tilde = state_error(state, reference);
        // Only the velocity rows of K v are needed (B = [0; M^-1]), and
        // A x = [q_dot; A_22 q_dot] (eqs 48-50).
        let K_vel = K.fixed_rows::<DOF>(DOF);
        let kx_vel: Joints = K_vel * x_tilde;
        let K22: JointMatrix = K.fixed_view::<DOF, DOF>(DOF, DOF).into_owned();
        let K22_inv = invert_spd_by_arm(&K22).ok_or(ControlError::SingularSurface { t })?;
        let s = n.M_inv * kx_vel;
        // Equivalent control, eq (14).
        let mut drift = reference_rate(reference);
        let a22_qd = n.A.fixed_view::<DOF, DOF>(DOF, DOF) * state.qd;
        for k in 0..DOF {
            drift[k] -= state.qd[k];
            drift[DOF + k] -= a22_qd[k];
        }
        let r: Joints = K_vel * drift - K_dot.fixed_rows::<DOF>(DOF) * x_tilde + n.M_dot * s;
        let u_n = n.M * (K22_inv * r);
        // Bounds and correction gain, eqs (18)-(24), (31), at the nominal
        // acceleration under u_add + u_n.
        let qdd_n = n.M_inv * (u_n - n.C_v * state.qd);
        let mut magnitudes = Joints::zeros();
        self.nominal.body_magnitudes(&qdd_n, &mut magnitudes)?;
        let n = &self.nominal.step;
        let robot = self.nominal.robot();
        let friction_abs = n.friction.abs();
        let correction =
            correction_gain(n, &K22, &magnitudes, &friction_abs, &self.bounds, &self.eta);
        let sw =
            Joints::from_fn(|j, _| correction.k_corr[j] * self.switch(s[j], correction.k_corr[j]));
        // Eq (15): u_corr = -(B^T K B)^-1 K_corr sw(s) = -M K22^-1 M K_corr sw(s).
        let u_corr = -(n.M * (K22_inv * (n.M * sw)));
        let u = u_n + u_corr + n.u_add;
        self.diagnostics = OsmcDiagnostics {
            s,
            u_n,
            u_corr,
            correction,
        };
        out.s = s;
        finish(robot, state, &u, n, out)
    }
}
