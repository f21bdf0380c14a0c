//! The CARE solver object: settings, scratch and the warm-start state.
//!
//! Like Pinocchio's `Model`/`Data` split, a [`CareSolver`] is made once per
//! control loop and owns every temporary; for a fixed size (`Const<12>`) a
//! solve then allocates nothing (the only heap buffer, the 2n x 2n
//! Hamiltonian used for the shift estimate, is allocated in `new`).

#![allow(non_snake_case)]

use crate::checks::{
    asymmetry, care_residual_into, certify_hurwitz, diagnose, StabilityCertificate,
};
use crate::dense::symmetrize;
use crate::dims::{InputAlloc, Mat, StateAlloc, StateDim};
use crate::error::{Result, SdreError};
use crate::newton_kleinman::{newton_kleinman, NkWork};
use crate::problem::RiccatiProblem;
use crate::sda::{estimate_gamma, sda, SdaWork};
use nalgebra::{DefaultAllocator, Dim, OMatrix};

/// Tolerances and iteration limits of the CARE solvers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Acceptance: a solution whose relative residual (see [`crate::checks`])
    /// exceeds this is an error. Default 1e-10: about 1e6 times the unit
    /// roundoff, the accuracy the issue requires on well-conditioned problems
    /// while letting moderately ill-conditioned CAREX examples through.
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
        }
    }
}

impl Settings {
    /// Settings for a solve outside a control loop (the one-shot [`care`],
    /// the Python `care`): Newton-Kleinman refinement to the rounding floor
    /// (`newton_tol = 1e-15`, up to 4 steps; the refinement stops when the
    /// residual stops falling), where the loop's default stops at 1e-11.
    pub fn one_shot() -> Settings {
        Settings {
            newton_tol: 1e-15,
            refine_steps: 4,
            ..Settings::default()
        }
    }

    /// Check ranges: tolerances finite and in (0, 1), iteration limits >= 1.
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
        Ok(())
    }
}

/// Which method produced a solution.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CareMethod {
    /// Structure-preserving doubling (cold start), possibly Newton-refined.
    Sda,
    /// Newton-Kleinman from the previous solution (warm start).
    NewtonKleinman,
}

/// What a CARE solve did and how its answer was checked.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CareReport {
    /// Method of the returned solution.
    pub method: CareMethod,
    /// SDA doubling steps, or warm Newton-Kleinman steps.
    pub iterations: usize,
    /// Newton-Kleinman refinement steps after the SDA (0 for warm solves).
    pub refinement_steps: usize,
    /// Relative residual of the returned K (see [`crate::checks`]).
    pub residual: f64,
    /// Relative asymmetry of K before the final symmetrisation.
    pub asymmetry: f64,
    /// How `A - S K` was shown to be Hurwitz.
    pub stability: StabilityCertificate,
    /// True when a warm start failed and the cold solver was used.
    pub fell_back: bool,
    /// The SDA shift used (cold solves).
    pub gamma: Option<f64>,
}

/// A verified stabilising CARE solution.
#[derive(Clone, Debug)]
pub struct CareSolution<D: StateDim>
where
    DefaultAllocator: StateAlloc<D>,
{
    /// The stabilising solution K of eq. (6) (symmetric).
    pub K: Mat<D>,
    /// How it was obtained and checked.
    pub report: CareReport,
}

/// CARE solver with its scratch and warm-start state (eq. 6).
#[derive(Clone, Debug)]
pub struct CareSolver<D: StateDim>
where
    DefaultAllocator: StateAlloc<D>,
{
    settings: Settings,
    n: usize,
    sda: SdaWork<D>,
    pub(crate) nk: NkWork<D>,
    K: Mat<D>,
    warm: bool,
}

impl<D: StateDim> CareSolver<D>
where
    DefaultAllocator: StateAlloc<D>,
{
    /// Solver for n states (`n` must equal `D` for a fixed `D`).
    pub fn new(n: usize, settings: Settings) -> Result<Self> {
        settings.validate()?;
        if let Some(v) = D::try_to_usize() {
            if v != n {
                return Err(SdreError::DimensionMismatch {
                    name: "CareSolver size",
                    expected: (v, v),
                    found: (n, n),
                });
            }
        }
        let d = D::from_usize(n);
        Ok(Self {
            settings,
            n,
            sda: SdaWork::new(n),
            nk: NkWork::new(n)?,
            K: Mat::<D>::zeros_generic(d, d),
            warm: false,
        })
    }

    /// The settings in force.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// Forget the warm-start state (the next [`Self::solve`] is cold).
    pub fn reset(&mut self) {
        self.warm = false;
    }

    /// The last accepted solution, if any (the warm-start point).
    pub fn last_solution(&self) -> Option<&Mat<D>> {
        if self.warm {
            Some(&self.K)
        } else {
            None
        }
    }

    fn check_size(&self, p: &RiccatiProblem<D>) -> Result<()> {
        if p.n() != self.n {
            return Err(SdreError::DimensionMismatch {
                name: "A",
                expected: (self.n, self.n),
                found: (p.n(), p.n()),
            });
        }
        Ok(())
    }

    /// Cold solve by SDA (+ Newton refinement), verified (residual, symmetry,
    /// Hurwitz). The result becomes the warm-start point.
    pub fn solve_cold(&mut self, p: &RiccatiProblem<D>) -> Result<CareSolution<D>> {
        self.check_size(p)?;
        self.warm = false;
        let first = match self.cold_inner(p) {
            Ok(s) => return Ok(s),
            Err(e) => e,
        };
        if let Some(reason) = diagnose(&p.A, &p.S, &p.Q) {
            return Err(reason);
        }
        // SDA converges to the maximal solution, which is not the stabilising
        // one when (Q, A) has unobservable unstable modes (e.g. Q = 0 with A
        // unstable). Regularise Q, solve, and Newton-refine on the true
        // problem: Newton-Kleinman from any stabilising gain converges to the
        // stabilising solution.
        match self.regularised_cold(p) {
            Ok(s) => Ok(s),
            Err(_) => Err(first),
        }
    }

    fn regularised_cold(&mut self, p: &RiccatiProblem<D>) -> Result<CareSolution<D>> {
        let st = self.settings;
        let n = self.n;
        let qn = p.Q.norm();
        let an = p.A.norm();
        let sn = p.S.norm().max(1e-300);
        let delta = 1e-3 * qn.max(an * an / sn).max(1e-12);
        let mut Qr = p.Q.clone();
        for i in 0..n {
            Qr[(i, i)] += delta;
        }
        let gamma = estimate_gamma(&p.A, &p.S, &Qr, &mut self.sda);
        let mut K = self.K.clone();
        let (iters, _) = sda(
            &p.A,
            &p.S,
            &Qr,
            gamma,
            st.max_sda_iterations,
            st.sda_tol,
            &mut self.sda,
            &mut K,
        )?;
        symmetrize(&mut K);
        let out = newton_kleinman(
            &p.A,
            &p.S,
            &p.Q,
            &mut K,
            60,
            st.newton_tol,
            st.residual_tol,
            &mut self.nk,
        )?;
        let report = self.verify(
            p,
            &K,
            None,
            0.0,
            CareMethod::Sda,
            iters,
            out.iterations,
            Some(gamma),
        )?;
        self.K.copy_from(&K);
        self.warm = true;
        Ok(CareSolution { K, report })
    }

    fn cold_inner(&mut self, p: &RiccatiProblem<D>) -> Result<CareSolution<D>> {
        let st = self.settings;
        let gamma = estimate_gamma(&p.A, &p.S, &p.Q, &mut self.sda);
        let mut K = self.K.clone();
        let (iters, _) = sda(
            &p.A,
            &p.S,
            &p.Q,
            gamma,
            st.max_sda_iterations,
            st.sda_tol,
            &mut self.sda,
            &mut K,
        )?;
        let asym = asymmetry(&K);
        symmetrize(&mut K);
        let (r, scale) = care_residual_into(
            &p.A,
            &p.S,
            &p.Q,
            &K,
            &mut self.nk.res,
            &mut self.nk.t1,
            &mut self.nk.t2,
        );
        // The residual (and `nk.res`, `nk.t1`) of the K to verify.
        let mut known = Some((r, scale));
        let mut refine = 0;
        if r > st.newton_tol && st.refine_steps > 0 {
            let mut Kr = K.clone();
            let out = newton_kleinman(
                &p.A,
                &p.S,
                &p.Q,
                &mut Kr,
                st.refine_steps,
                st.newton_tol,
                f64::INFINITY,
                &mut self.nk,
            );
            // The refinement overwrote nk's matrices, whatever its outcome.
            known = None;
            if let Ok(out) = out {
                if out.residual < r {
                    K = Kr;
                    known = out.current.map(|scale| (out.residual, scale));
                    refine = out.iterations;
                }
            }
        }
        let report = self.verify(
            p,
            &K,
            known,
            asym,
            CareMethod::Sda,
            iters,
            refine,
            Some(gamma),
        )?;
        self.K.copy_from(&K);
        self.warm = true;
        Ok(CareSolution { K, report })
    }

    /// Checks `K`: residual, symmetry, Hurwitz certificate. `known` is the
    /// `(residual, scale)` of `K` when `nk.res` and `nk.t1` already hold its
    /// residual matrix and `K S K` (the last Newton-Kleinman step computed
    /// them), else they are computed here.
    #[allow(clippy::too_many_arguments)]
    fn verify(
        &mut self,
        p: &RiccatiProblem<D>,
        K: &Mat<D>,
        known: Option<(f64, f64)>,
        asym: f64,
        method: CareMethod,
        iterations: usize,
        refinement_steps: usize,
        gamma: Option<f64>,
    ) -> Result<CareReport> {
        let (residual, scale) = match known {
            Some(k) => k,
            None => care_residual_into(
                &p.A,
                &p.S,
                &p.Q,
                K,
                &mut self.nk.res,
                &mut self.nk.t1,
                &mut self.nk.t2,
            ),
        };
        if residual.is_nan() || residual > self.settings.residual_tol {
            return Err(SdreError::ResidualTooLarge {
                residual,
                tol: self.settings.residual_tol,
            });
        }
        if asym > 1e-8 {
            return Err(SdreError::NotSymmetric {
                name: "K (solver output)",
                asymmetry: asym,
            });
        }
        // nk.t1 holds K S K after care_residual_into.
        let stability = certify_hurwitz(&p.A, &p.S, &p.Q, K, &self.nk.t1, &self.nk.res, scale)?;
        Ok(CareReport {
            method,
            iterations,
            refinement_steps,
            residual,
            asymmetry: asym,
            stability,
            fell_back: false,
            gamma,
        })
    }

    /// Solve: warm (Newton-Kleinman from the last accepted solution) when one
    /// exists, else cold. A warm start that is not stabilising or does not
    /// converge within `max_warm_iterations` falls back to the cold solver
    /// (`report.fell_back`).
    pub fn solve(&mut self, p: &RiccatiProblem<D>) -> Result<CareSolution<D>> {
        self.check_size(p)?;
        if !self.warm {
            return self.solve_cold(p);
        }
        let K0 = self.K.clone();
        self.solve_from(p, &K0)
    }

    /// Warm solve from a given stabilising guess `K0` (falls back to cold).
    pub fn solve_from(&mut self, p: &RiccatiProblem<D>, K0: &Mat<D>) -> Result<CareSolution<D>> {
        self.check_size(p)?;
        crate::checks::check_shape("K0", K0, self.n, self.n)?;
        crate::checks::check_finite("K0", K0)?;
        if let Some(s) = self.try_warm(p, K0) {
            return Ok(s);
        }
        let mut s = self.solve_cold(p)?;
        s.report.fell_back = true;
        Ok(s)
    }

    /// Warm solve from a predicted solution `guess` (for example the linear
    /// extrapolation of the last two solutions of a control loop, which
    /// saves about one Newton step); if that fails, from the last accepted
    /// solution, then cold. Cold when there is no last solution.
    pub fn solve_predicted(
        &mut self,
        p: &RiccatiProblem<D>,
        guess: &Mat<D>,
    ) -> Result<CareSolution<D>> {
        self.check_size(p)?;
        crate::checks::check_shape("guess", guess, self.n, self.n)?;
        if !self.warm {
            return self.solve_cold(p);
        }
        if guess.iter().all(|x| x.is_finite()) {
            if let Some(s) = self.try_warm(p, guess) {
                return Ok(s);
            }
        }
        self.solve(p)
    }

    /// Newton-Kleinman from `K0`, verified; `None` when it fails.
    fn try_warm(&mut self, p: &RiccatiProblem<D>, K0: &Mat<D>) -> Option<CareSolution<D>> {
        let st = self.settings;
        let mut K = K0.clone();
        symmetrize(&mut K);
        let out = newton_kleinman(
            &p.A,
            &p.S,
            &p.Q,
            &mut K,
            st.max_warm_iterations,
            st.newton_tol,
            st.residual_tol,
            &mut self.nk,
        )
        .ok()?;
        let report = self
            .verify(
                p,
                &K,
                out.current.map(|scale| (out.residual, scale)),
                0.0,
                CareMethod::NewtonKleinman,
                out.iterations,
                0,
                None,
            )
            .ok()?;
        self.K.copy_from(&K);
        self.warm = true;
        Some(CareSolution { K, report })
    }
}

/// One-shot CARE: the stabilising solution of `A'K + KA - K B R^-1 B' K + Q = 0`
/// (eq. 6), cold-started and verified, refined with [`Settings::one_shot`].
pub fn care<D: StateDim, M: Dim>(
    A: &Mat<D>,
    B: &OMatrix<f64, D, M>,
    Q: &Mat<D>,
    R: &OMatrix<f64, M, M>,
) -> Result<CareSolution<D>>
where
    DefaultAllocator: StateAlloc<D> + InputAlloc<D, M>,
{
    let p = RiccatiProblem::new(A, B, Q, R)?;
    CareSolver::<D>::new(p.n(), Settings::one_shot())?.solve_cold(&p)
}
