//! Tolerances and iteration limits of the CARE solvers ([`crate::CareSolver`],
//! [`crate::FiniteHorizon`], the one-shot [`care`](fn@crate::care)), with the
//! reason for each default.

use crate::error::{Result, SdreError};

/// Tolerances and iteration limits of the CARE solvers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Acceptance: a solution whose relative residual (see [`crate::checks`])
    /// exceeds this is an error. Default 1e-10: about 1e6 times the unit
    /// roundoff, far above what a backward-stable solve leaves on a
    /// well-conditioned problem (about 1e-15), so moderately ill-conditioned
    /// CAREX examples pass while an answer with a tenth of its digits wrong
    /// does not.
    pub residual_tol: f64,
    /// Newton-Kleinman stops once the residual is below this. Default 1e-11,
    /// ten times below the acceptance `residual_tol` (the gain error is then
    /// about 1e-11 times the CARE condition number, far below what a control
    /// law resolves); one more quadratic step to the rounding floor (~1e-15)
    /// costs another Schur factorisation. With 1e-12, one of the 85
    /// well-conditioned seeded random systems needs a fourth warm step after
    /// a 1 % change of A. The iteration also stops when the residual stops
    /// falling or is below the step's rounding floor.
    pub newton_tol: f64,
    /// SDA stops when the relative change of `H_k` is below this. Default 1e-13
    /// (the error of the next iterate is about the square of the change).
    pub sda_tol: f64,
    /// Maximum doubling steps. Default 80: SDA needs about
    /// `log2(37 / (1 - r))` steps, 80 covers `1 - r` down to 1e-20.
    pub max_sda_iterations: usize,
    /// Newton-Kleinman refinement steps after the SDA when its residual is
    /// above `newton_tol`. Default 2.
    pub refine_steps: usize,
    /// Maximum warm-start Newton-Kleinman steps before falling back to the
    /// cold solver. Default 8 (1 % changes need 3).
    pub max_warm_iterations: usize,
    /// Margin of the stability certificate, relative to the spectral radius
    /// `rho` of the closed loop `A - S K` (equal to that of the Hamiltonian):
    /// every closed-loop eigenvalue must have a real part below
    /// `-max(axis_margin * rho, sqrt(eps ||S K||_F rho / 2))` (see
    /// [`StabilityCertificate`](crate::StabilityCertificate); the second term is the rounding level at an
    /// eigenvalue pair on the axis). A solution with an eigenvalue within
    /// the margin is returned with [`StabilityCertificate::NearImaginaryAxis`](crate::StabilityCertificate::NearImaginaryAxis)
    /// (a warning), and the Schur method refuses a Hamiltonian with an
    /// eigenvalue within `axis_margin * rho(H)` of the axis
    /// ([`SdreError::NearImaginaryAxis`]). Default 1e-10: about 5e5 unit
    /// roundoffs, where the sensitivity of `K` to rounding (of order
    /// `eps / (distance to the axis / rho)`) leaves about six correct digits.
    /// 0 disables the margin (only the sign is tested).
    pub axis_margin: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            residual_tol: 1e-10,
            newton_tol: 1e-11,
            sda_tol: 1e-13,
            max_sda_iterations: 80,
            refine_steps: 2,
            max_warm_iterations: 8,
            axis_margin: 1e-10,
        }
    }
}

impl Settings {
    /// Settings for a solve outside a control loop (the one-shot [`care`](fn@crate::care),
    /// the Python `care`): Newton-Kleinman refinement to the rounding floor
    /// (`newton_tol = 1e-16`, up to 4 steps; the refinement stops when the
    /// residual stops falling or is below its own evaluation's rounding,
    /// `sqrt(n) eps`, and a step is kept only when it lowers the
    /// residual), where the loop's default stops at 1e-11.
    pub fn one_shot() -> Settings {
        Settings {
            newton_tol: 1e-16,
            refine_steps: 4,
            ..Settings::default()
        }
    }

    /// Check ranges: tolerances finite and in (0, 1), iteration limits >= 1,
    /// `axis_margin` in [0, 1e-2).
    pub fn validate(&self) -> Result<()> {
        let tol_ok = |x: f64| x.is_finite() && x > 0.0 && x < 1.0;
        if !tol_ok(self.residual_tol) {
            return Err(SdreError::InvalidSetting {
                name: "residual_tol",
                reason: "must be in (0, 1)",
            });
        }
        if !tol_ok(self.newton_tol) {
            return Err(SdreError::InvalidSetting {
                name: "newton_tol",
                reason: "must be in (0, 1)",
            });
        }
        if !tol_ok(self.sda_tol) {
            return Err(SdreError::InvalidSetting {
                name: "sda_tol",
                reason: "must be in (0, 1)",
            });
        }
        if self.max_sda_iterations == 0 {
            return Err(SdreError::InvalidSetting {
                name: "max_sda_iterations",
                reason: "must be at least 1",
            });
        }
        if self.max_warm_iterations == 0 {
            return Err(SdreError::InvalidSetting {
                name: "max_warm_iterations",
                reason: "must be at least 1",
            });
        }
        if !(self.axis_margin.is_finite() && (0.0..1e-2).contains(&self.axis_margin)) {
            return Err(SdreError::InvalidSetting {
                name: "axis_margin",
                reason: "must be in [0, 1e-2)",
            });
        }
        Ok(())
    }
}
