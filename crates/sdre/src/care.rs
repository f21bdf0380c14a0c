//! The CARE solver (eq. 6): [`CareSolver`] with its scratch and warm-start
//! state, cold (SDA, then the ordered Schur method, then a regularised
//! retry) and warm (Newton-Kleinman) solves, the split into independent
//! subsystems, and the one-shot [`care`](fn@care).
//!
//! Like Pinocchio's `Model`/`Data` split, a [`CareSolver`] is made once per
//! control loop and owns every temporary; for a fixed size (`Const<12>`) a
//! solve then allocates nothing (the 2n x 2n Hamiltonian used for the
//! shift estimate is allocated in `new`; the buffers of the ordered Schur
//! method, the fallback, on its first use). Every answer passes the checks
//! of `verify.rs` before it is returned.

#![allow(non_snake_case)]

use crate::blas1::symmetrize;
use crate::checks::{asymmetry, care_residual_into, diagnose, StabilityCertificate};
use crate::decoupling::Blocks;
use crate::dims::{InputAlloc, Mat, StateAlloc, StateDim};
use crate::error::{Result, SdreError};
use crate::hamiltonian_schur::{care_schur, HamiltonianWork};
use crate::newton_kleinman::{newton_kleinman, NkWork};
use crate::problem::RiccatiProblem;
use crate::sda::{estimate_gamma, sda, SdaWork};
use crate::settings::Settings;
use crate::verify::{combine, finish_split, verify};
use nalgebra::{DMatrix, DefaultAllocator, Dim, Dyn, OMatrix};

/// Which method produced a solution.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CareMethod {
    /// Structure-preserving doubling (cold start), possibly Newton-refined.
    Sda,
    /// Newton-Kleinman from the previous solution (warm start).
    NewtonKleinman,
    /// Ordered real Schur form of the Hamiltonian (`hamiltonian_schur.rs`),
    /// possibly Newton-refined: the reference method when the SDA gives no
    /// verified answer.
    Schur,
}

/// What a CARE solve did and how its answer was checked.
///
/// For a problem solved as independent subsystems (`subsystems > 1`, see
/// [`CareSolver`]) `residual` is still the whole problem's (assembled from
/// the subsystems' Frobenius norms, which add in squares); the other
/// figures are the worst over the subsystems: the largest iteration counts,
/// asymmetry and shift, `Sda` if any subsystem was solved cold, `fell_back`
/// if any fell back.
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
    /// Independent subsystems the problem was solved as (1: solved whole).
    pub subsystems: usize,
    /// `||E||, ||Q||, ||A'K||, ||K S K||` (Frobenius) behind `residual`.
    pub(crate) norms: [f64; 4],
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
///
/// # Independent subsystems
/// When `A`, `S` and `Q` are block diagonal after a permutation of the
/// states (the Scout's two arms), each block is solved by its own solver
/// and `K` is assembled from the blocks' solutions: the exact stabilising
/// solution at a quarter of the cost for two equal halves
/// (`decoupling.rs`). The split is found afresh at every call (one pass
/// over the three matrices); the first call that meets subsystems of a
/// size not seen before allocates their solvers, later calls do not.
#[derive(Clone, Debug)]
pub struct CareSolver<D: StateDim>
where
    DefaultAllocator: StateAlloc<D>,
{
    settings: Settings,
    n: usize,
    sda: SdaWork<D>,
    /// The ordered Schur method's buffers, allocated on its first use.
    ham: Option<HamiltonianWork>,
    pub(crate) nk: NkWork<D>,
    pub(crate) K: Mat<D>,
    pub(crate) warm: bool,
    /// Scratch: the iterate, and the refined iterate / certificate matrix.
    kw: Mat<D>,
    kr: Mat<D>,
    /// Solvers of the independent subsystems.
    split: Option<Blocks<Subsystem>>,
    decouple: bool,
}

/// How a solve starts.
#[derive(Clone, Copy)]
pub(crate) enum Start<'a, D: StateDim>
where
    DefaultAllocator: StateAlloc<D>,
{
    /// SDA, no guess.
    Cold,
    /// Newton-Kleinman from the last solution, cold if there is none.
    Last,
    /// Newton-Kleinman from a given stabilising guess, cold on failure.
    From(&'a Mat<D>),
    /// From a predicted guess, then from the last solution, then cold.
    Predicted(&'a Mat<D>),
}

/// The solver of one independent subsystem, with its problem and guess
/// buffers (the blocks gathered from the whole problem).
#[derive(Clone, Debug)]
struct Subsystem {
    solver: CareSolver<Dyn>,
    p: RiccatiProblem<Dyn>,
    k0: DMatrix<f64>,
}

impl Subsystem {
    /// The solver of a `k`-state subsystem (which does not split again).
    fn new(k: usize, settings: Settings) -> Result<Self> {
        let mut solver = CareSolver::<Dyn>::new(k, settings)?;
        solver.no_decoupling();
        let z = DMatrix::zeros(k, k);
        Ok(Subsystem {
            solver,
            p: RiccatiProblem {
                psd_work: crate::problem::psd_work(k),
                A: z.clone(),
                S: z.clone(),
                Q: z.clone(),
            },
            k0: z,
        })
    }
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
            ham: None,
            nk: NkWork::new(n)?,
            K: Mat::<D>::zeros_generic(d, d),
            warm: false,
            kw: Mat::<D>::zeros_generic(d, d),
            kr: Mat::<D>::zeros_generic(d, d),
            split: Some(Blocks::new(n)),
            decouple: true,
        })
    }

    /// Solve every problem whole (for the solvers of subsystems, which
    /// form one component by construction).
    pub(crate) fn no_decoupling(&mut self) {
        self.decouple = false;
        self.split = None;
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

    fn solution(&self, report: CareReport) -> CareSolution<D> {
        CareSolution {
            K: self.K.clone(),
            report,
        }
    }

    /// Cold solve by SDA (+ Newton refinement), verified (residual, symmetry,
    /// Hurwitz). The result becomes the warm-start point.
    pub fn solve_cold(&mut self, p: &RiccatiProblem<D>) -> Result<CareSolution<D>> {
        self.check_size(p)?;
        let report = self.run(p, Start::Cold)?;
        Ok(self.solution(report))
    }

    /// Solve: warm (Newton-Kleinman from the last accepted solution) when one
    /// exists, else cold. A warm start that is not stabilising or does not
    /// converge within `max_warm_iterations` falls back to the cold solver
    /// (`report.fell_back`).
    pub fn solve(&mut self, p: &RiccatiProblem<D>) -> Result<CareSolution<D>> {
        self.check_size(p)?;
        let report = self.run(p, Start::Last)?;
        Ok(self.solution(report))
    }

    /// Warm solve from a given stabilising guess `K0` (falls back to cold).
    pub fn solve_from(&mut self, p: &RiccatiProblem<D>, K0: &Mat<D>) -> Result<CareSolution<D>> {
        self.check_size(p)?;
        crate::checks::check_shape("K0", K0, self.n, self.n)?;
        crate::checks::check_finite("K0", K0)?;
        let report = self.run(p, Start::From(K0))?;
        Ok(self.solution(report))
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
        let report = self.run(p, Start::Predicted(guess))?;
        Ok(self.solution(report))
    }

    /// As [`Self::solve_predicted`] (or [`Self::solve`] when `guess` is
    /// `None`), with the solution copied into `K` instead of returned: a
    /// control loop's call that allocates nothing for any dimension.
    pub fn solve_predicted_into(
        &mut self,
        p: &RiccatiProblem<D>,
        guess: Option<&Mat<D>>,
        K: &mut Mat<D>,
    ) -> Result<CareReport> {
        self.check_size(p)?;
        crate::checks::check_shape("K", K, self.n, self.n)?;
        let report = match guess {
            Some(g) => {
                crate::checks::check_shape("guess", g, self.n, self.n)?;
                self.run(p, Start::Predicted(g))?
            }
            None => self.run(p, Start::Last)?,
        };
        K.copy_from(&self.K);
        Ok(report)
    }

    /// The solve behind every public entry point: split into independent
    /// subsystems when the problem has them, else whole. The solution is
    /// left in `self.K`.
    pub(crate) fn run(&mut self, p: &RiccatiProblem<D>, start: Start<'_, D>) -> Result<CareReport> {
        if self.n == 0 {
            // No states: the empty K, vacuously verified.
            self.warm = true;
            return Ok(CareReport {
                method: CareMethod::Sda,
                iterations: 0,
                refinement_steps: 0,
                residual: 0.0,
                asymmetry: 0.0,
                stability: StabilityCertificate::Lyapunov,
                fell_back: false,
                gamma: None,
                subsystems: 1,
                norms: [0.0; 4],
            });
        }
        if self.decouple && self.n > 1 {
            let settings = self.settings;
            let split = self.split.get_or_insert_with(|| Blocks::new(p.n()));
            let several = split.split(
                &[p.A.as_slice(), p.S.as_slice(), p.Q.as_slice()],
                |sub: &Subsystem| sub.k0.nrows(),
                |k| Subsystem::new(k, settings),
            )?;
            if several {
                return self.run_split(p, start);
            }
        }
        match start {
            Start::Cold => self.cold(p),
            Start::Last if !self.warm => self.cold(p),
            Start::Last => self.warm_or_cold(p, None),
            Start::From(K0) => self.warm_or_cold(p, Some(K0)),
            Start::Predicted(_) if !self.warm => self.cold(p),
            Start::Predicted(g) => {
                if g.iter().all(|x| x.is_finite()) {
                    if let Some(r) = self.try_warm(p, Some(g)) {
                        return Ok(r);
                    }
                }
                self.warm_or_cold(p, None)
            }
        }
    }

    /// Each subsystem by its own solver, which starts from the matching
    /// block of this solver's warm state and guess; `K` assembled.
    fn run_split(&mut self, p: &RiccatiProblem<D>, start: Start<'_, D>) -> Result<CareReport> {
        let Some(split) = self.split.as_mut() else {
            return Err(SdreError::InvalidSetting {
                name: "decoupling",
                reason: "internal: no split state",
            });
        };
        if matches!(start, Start::Cold) {
            self.warm = false;
        }
        let count = split.count();
        let mut all: Option<CareReport> = None;
        let mut lyapunov = 0;
        for c in 0..count {
            let (part, sub) = split.block_mut(c);
            part.gather(c, p.A.as_slice(), sub.p.A.as_mut_slice());
            part.gather(c, p.S.as_slice(), sub.p.S.as_mut_slice());
            part.gather(c, p.Q.as_slice(), sub.p.Q.as_mut_slice());
            sub.solver.warm = self.warm;
            if self.warm {
                part.gather(c, self.K.as_slice(), sub.solver.K.as_mut_slice());
            }
            let sub_start: Start<'_, Dyn> = match start {
                Start::Cold => Start::<Dyn>::Cold,
                Start::Last => Start::<Dyn>::Last,
                Start::From(k) => {
                    part.gather(c, k.as_slice(), sub.k0.as_mut_slice());
                    Start::<Dyn>::From(&sub.k0)
                }
                Start::Predicted(g) => {
                    part.gather(c, g.as_slice(), sub.k0.as_mut_slice());
                    Start::<Dyn>::Predicted(&sub.k0)
                }
            };
            let r = sub.solver.run(&sub.p, sub_start)?;
            if r.stability == StabilityCertificate::Lyapunov {
                lyapunov += 1;
            }
            all = Some(combine(all, r));
        }
        let Some(report) = all else {
            return Err(SdreError::InvalidSetting {
                name: "decoupling",
                reason: "internal: no subsystem",
            });
        };
        for x in self.K.iter_mut() {
            *x = 0.0;
        }
        for c in 0..count {
            split
                .part
                .scatter(c, split.block(c).solver.K.as_slice(), self.K.as_mut_slice());
        }
        self.warm = true;
        finish_split(report, count, lyapunov, p, &self.K)
    }

    /// Cold solve: SDA (Newton-refined); when that gives no verified
    /// answer, the ordered Schur method of the Hamiltonian (Newton-refined);
    /// then the PBH diagnosis and the regularised retry.
    fn cold(&mut self, p: &RiccatiProblem<D>) -> Result<CareReport> {
        self.warm = false;
        let sda_err = match self.cold_inner(p) {
            Ok(r) if !matches!(r.stability, StabilityCertificate::NearImaginaryAxis { .. }) => {
                return Ok(r)
            }
            Ok(r) => return Ok(self.better_near_axis(p, r)),
            Err(e) => e,
        };
        let schur_err = match self.schur_cold(p) {
            Ok(s) => return Ok(s),
            Err(e) => e,
        };
        if let Some(reason) = diagnose(&p.A, &p.S, &p.Q) {
            return Err(reason);
        }
        // The reference method's reason, unless the SDA came closer.
        let first = match (&sda_err, &schur_err) {
            (
                SdreError::ResidualTooLarge { residual: a, .. },
                SdreError::ResidualTooLarge { residual: b, .. },
            ) if a < b => sda_err,
            _ => schur_err,
        };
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

    fn regularised_cold(&mut self, p: &RiccatiProblem<D>) -> Result<CareReport> {
        let st = self.settings;
        let n = self.n;
        let qn = p.Q.norm();
        let an = p.A.norm();
        let sn = p.S.norm().max(1e-300);
        let delta = 1e-3 * qn.max(an * an / sn).max(1e-12);
        // kr holds the regularised Q.
        self.kr.copy_from(&p.Q);
        for i in 0..n {
            self.kr[(i, i)] += delta;
        }
        let gamma = estimate_gamma(&p.A, &p.S, &self.kr, &mut self.sda);
        let (iters, _) = sda(
            &p.A,
            &p.S,
            &self.kr,
            gamma,
            st.max_sda_iterations,
            st.sda_tol,
            &mut self.sda,
            &mut self.kw,
        )?;
        symmetrize(&mut self.kw);
        let out = newton_kleinman(
            &p.A,
            &p.S,
            &p.Q,
            &mut self.kw,
            60,
            st.newton_tol,
            st.residual_tol,
            &mut self.nk,
        )?;
        let report = verify(
            &st,
            &mut self.nk,
            &mut self.kr,
            p,
            &self.kw,
            None,
            0.0,
            (CareMethod::Sda, iters, out.iterations, Some(gamma)),
        )?;
        self.K.copy_from(&self.kw);
        self.warm = true;
        Ok(report)
    }

    /// The SDA's answer `sda` (in `self.K`) was flagged near the imaginary
    /// axis, where the doubling converges slowly: the Schur method's answer
    /// instead when its residual is lower.
    fn better_near_axis(&mut self, p: &RiccatiProblem<D>, sda: CareReport) -> CareReport {
        let k_sda = self.K.clone();
        match self.schur_cold(p) {
            Ok(r) if r.residual < sda.residual => r,
            _ => {
                self.K.copy_from(&k_sda);
                self.warm = true;
                sda
            }
        }
    }

    /// The ordered Schur method, Newton-refined like the SDA's answer, verified.
    fn schur_cold(&mut self, p: &RiccatiProblem<D>) -> Result<CareReport> {
        let st = self.settings;
        let n = self.n;
        let ham = self.ham.get_or_insert_with(|| HamiltonianWork::new(n));
        care_schur(&p.A, &p.S, &p.Q, st.axis_margin, ham, &mut self.kw)?;
        self.refine_and_verify(p, 0.0, (CareMethod::Schur, 0, None))
    }

    fn cold_inner(&mut self, p: &RiccatiProblem<D>) -> Result<CareReport> {
        let st = self.settings;
        let gamma = estimate_gamma(&p.A, &p.S, &p.Q, &mut self.sda);
        let (iters, _) = sda(
            &p.A,
            &p.S,
            &p.Q,
            gamma,
            st.max_sda_iterations,
            st.sda_tol,
            &mut self.sda,
            &mut self.kw,
        )?;
        let asym = asymmetry(&self.kw);
        symmetrize(&mut self.kw);
        self.refine_and_verify(p, asym, (CareMethod::Sda, iters, Some(gamma)))
    }

    /// Newton-Kleinman refinement of the cold iterate in `kw` (kept only
    /// when it lowers the residual), verification, and the result as the
    /// warm-start point. `how`: method, iterations, shift.
    fn refine_and_verify(
        &mut self,
        p: &RiccatiProblem<D>,
        asym: f64,
        how: (CareMethod, usize, Option<f64>),
    ) -> Result<CareReport> {
        let st = self.settings;
        let (r, scale) = care_residual_into(
            &p.A,
            &p.S,
            &p.Q,
            &self.kw,
            &mut self.nk.res,
            &mut self.nk.t1,
            &mut self.nk.t2,
        );
        // The residual (and `nk.res`, `nk.t1`) of the K to verify.
        let mut known = Some((r, scale));
        let mut refine = 0;
        if r > st.newton_tol && st.refine_steps > 0 {
            self.kr.copy_from(&self.kw);
            let out = newton_kleinman(
                &p.A,
                &p.S,
                &p.Q,
                &mut self.kr,
                st.refine_steps,
                st.newton_tol,
                f64::INFINITY,
                &mut self.nk,
            );
            // The refinement overwrote nk's matrices, whatever its outcome.
            known = None;
            if let Ok(out) = out {
                if out.residual < r {
                    std::mem::swap(&mut self.kw, &mut self.kr);
                    known = out.current.map(|scale| (out.residual, scale));
                    refine = out.iterations;
                }
            }
        }
        let (method, iters, gamma) = how;
        let report = verify(
            &st,
            &mut self.nk,
            &mut self.kr,
            p,
            &self.kw,
            known,
            asym,
            (method, iters, refine, gamma),
        )?;
        self.K.copy_from(&self.kw);
        self.warm = true;
        Ok(report)
    }

    /// Warm from `K0` (the last solution when `None`), else cold.
    fn warm_or_cold(&mut self, p: &RiccatiProblem<D>, K0: Option<&Mat<D>>) -> Result<CareReport> {
        if let Some(r) = self.try_warm(p, K0) {
            return Ok(r);
        }
        let mut r = self.cold(p)?;
        r.fell_back = true;
        Ok(r)
    }

    /// Newton-Kleinman from `K0` (the last solution when `None`), verified;
    /// `None` when it fails.
    fn try_warm(&mut self, p: &RiccatiProblem<D>, K0: Option<&Mat<D>>) -> Option<CareReport> {
        let st = self.settings;
        match K0 {
            Some(k) => self.kw.copy_from(k),
            None => self.kw.copy_from(&self.K),
        }
        symmetrize(&mut self.kw);
        let out = newton_kleinman(
            &p.A,
            &p.S,
            &p.Q,
            &mut self.kw,
            st.max_warm_iterations,
            st.newton_tol,
            st.residual_tol,
            &mut self.nk,
        )
        .ok()?;
        let report = verify(
            &st,
            &mut self.nk,
            &mut self.kr,
            p,
            &self.kw,
            out.current.map(|scale| (out.residual, scale)),
            0.0,
            (CareMethod::NewtonKleinman, out.iterations, 0, None),
        )
        .ok()?;
        self.K.copy_from(&self.kw);
        self.warm = true;
        Some(report)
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
