//! Power series approximation (PSA) of the SDRE gain, eqs. (32)-(38).
//!
//! With `A(x) = A_0 + eps dA(x)` (eq. 32) and `K_ss = sum_n eps^n K_n`
//! (eq. 33), collecting powers of eps in the CARE (eq. 34) gives
//!
//! ```text
//! A_0'K_0 + K_0 A_0 - K_0 S_0 K_0 + Q = 0                                   (35)
//! A_cl0' K_n + K_n A_cl0 = -( K_{n-1} dA + dA' K_{n-1}
//!                             - sum_{m=1}^{n-1} K_m S_0 K_{n-m}
//!                             - sum_{m=0}^{n-1} K_m dS K_{n-1-m} )          (36, 37)
//! ```
//!
//! with `A_cl0 = A_0 - S_0 K_0`. The last sum is this crate's extension for a
//! varying input matrix, `S(x) = S_0 + eps dS(x)` (a robot's `B(x) = [0; M(q)^-1]`
//! changes with q): the `eps^n` coefficient of `K S K` is
//! `sum_{a+b=n} K_a S_0 K_b + sum_{a+b=n-1} K_a dS K_b`, and moving the `a = 0`
//! and `b = 0` terms of the first sum to the left gives the closed-loop
//! operator. With `dS = 0` it is exactly the paper's recursion (37).
//! Every term is one Lyapunov solve with the same `A_cl0`, whose Schur
//! factorisation is computed once.
//!
//! Two forms:
//! - [`PsaSeries`], the paper's `dA(x) = g(x) dA_0` (and optionally
//!   `dS(x) = g(x) dS_0`): the terms are precomputed offline and
//!   `K_ss(x) = sum_n g^n K_n` (eq. 38) is a Horner evaluation online.
//! - [`PsaGeneral`], `dA(x) = A(x) - A_0` known only at run time (eps = 1):
//!   the recursion runs online, stopping when the newest term is small.
//!
//! Both report the truncation error as the relative CARE residual of the
//! truncated sum against the exact equation, and report divergence.

#![allow(non_snake_case)]

use crate::blas1::{fro, symmetrize};
use crate::care::CareSolver;
use crate::checks::{care_residual_into, check_finite, check_shape, check_symmetric};
use crate::dims::{Mat, StateAlloc, StateDim};
use crate::error::{Result, SdreError};
use crate::gemm::{gemm, Accum, Op};
use crate::lyapunov::LyapunovSolver;
use crate::problem::RiccatiProblem;
use crate::settings::Settings;
use nalgebra::DefaultAllocator;

/// Settings of the PSA.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PsaSettings {
    /// Highest order N of the truncated series. Default 8.
    pub max_order: usize,
    /// Stop when the newest term's norm (times `g_max^n` for [`PsaSeries`])
    /// is below `tol` times the norm of the sum. Default 1e-12.
    pub tol: f64,
    /// Largest |g(x)| expected online ([`PsaSeries`] only); sizes the early stop. Default 1.
    pub g_max: f64,
}

impl Default for PsaSettings {
    fn default() -> Self {
        Self {
            max_order: 8,
            tol: 1e-12,
            g_max: 1.0,
        }
    }
}

impl PsaSettings {
    /// Check ranges.
    pub fn validate(&self) -> Result<()> {
        if self.max_order == 0 || self.max_order > 64 {
            return Err(SdreError::InvalidSetting {
                name: "max_order",
                reason: "must be in 1..=64",
            });
        }
        if !(self.tol.is_finite() && self.tol > 0.0) {
            return Err(SdreError::InvalidSetting {
                name: "tol",
                reason: "must be finite and > 0",
            });
        }
        if !(self.g_max.is_finite() && self.g_max > 0.0) {
            return Err(SdreError::InvalidSetting {
                name: "g_max",
                reason: "must be finite and > 0",
            });
        }
        Ok(())
    }
}

/// Shared state: `K_0`, the factored `A_cl0` and scratch.
#[derive(Clone, Debug)]
struct Core<D: StateDim>
where
    DefaultAllocator: StateAlloc<D>,
{
    p0: RiccatiProblem<D>,
    lyap: LyapunovSolver<D>,
    terms: Vec<Mat<D>>,
    c: Mat<D>,
    t1: Mat<D>,
    t2: Mat<D>,
}

impl<D: StateDim> Core<D>
where
    DefaultAllocator: StateAlloc<D>,
{
    fn new(p0: &RiccatiProblem<D>, max_order: usize) -> Result<Self> {
        let n = p0.n();
        let sol = CareSolver::<D>::new(n, Settings::default())?.solve_cold(p0)?;
        let mut acl = p0.A.clone();
        gemm(&mut acl, Accum::Add, &p0.S, Op::N, &sol.K, Op::N, -1.0);
        let lyap = LyapunovSolver::new(&acl)?;
        let mut terms = vec![sol.K.clone(); max_order + 1];
        for t in terms.iter_mut().skip(1) {
            t.fill(0.0);
        }
        Ok(Self {
            p0: p0.clone(),
            lyap,
            terms,
            c: sol.K.clone(),
            t1: sol.K.clone(),
            t2: sol.K,
        })
    }

    /// Term `K_order` from the lower ones (eq. 37, plus the dS sum). Returns its Frobenius norm.
    fn next_term(&mut self, order: usize, dA: &Mat<D>, dS: Option<&Mat<D>>) -> Result<f64> {
        let n = self.p0.n();
        let (lower, upper) = self.terms.split_at_mut(order);
        let prev = &lower[order - 1];
        // c = -(K_{n-1} dA + dA' K_{n-1})
        gemm(&mut self.t1, Accum::Replace, prev, Op::N, dA, Op::N, 1.0);
        for j in 0..n {
            for i in 0..n {
                self.c[(i, j)] = -(self.t1[(i, j)] + self.t1[(j, i)]);
            }
        }
        // + sum_{m=1}^{n-1} K_m S0 K_{n-m}
        for m in 1..order {
            gemm(
                &mut self.t2,
                Accum::Replace,
                &self.p0.S,
                Op::N,
                &lower[order - m],
                Op::N,
                1.0,
            );
            gemm(
                &mut self.c,
                Accum::Add,
                &lower[m],
                Op::N,
                &self.t2,
                Op::N,
                1.0,
            );
        }
        // + sum_{m=0}^{n-1} K_m dS K_{n-1-m}
        if let Some(dS) = dS {
            for m in 0..order {
                gemm(
                    &mut self.t2,
                    Accum::Replace,
                    dS,
                    Op::N,
                    &lower[order - 1 - m],
                    Op::N,
                    1.0,
                );
                gemm(
                    &mut self.c,
                    Accum::Add,
                    &lower[m],
                    Op::N,
                    &self.t2,
                    Op::N,
                    1.0,
                );
            }
        }
        symmetrize(&mut self.c);
        let out = &mut upper[0];
        self.lyap.solve_into(&self.c, out)?;
        Ok(fro(out.as_slice()))
    }
}

fn check_perturbation<D: StateDim>(
    name: &'static str,
    M: &Mat<D>,
    n: usize,
    symmetric: bool,
) -> Result<()>
where
    DefaultAllocator: StateAlloc<D>,
{
    check_shape(name, M, n, n)?;
    check_finite(name, M)?;
    if symmetric {
        check_symmetric(name, M)?;
    }
    Ok(())
}

/// The paper's PSA (eqs. 35-38) for `A(x) = A_0 + g(x) dA_0` (and optionally
/// `S(x) = S_0 + g(x) dS_0`), with all terms computed offline.
#[derive(Clone, Debug)]
pub struct PsaSeries<D: StateDim>
where
    DefaultAllocator: StateAlloc<D>,
{
    core: Core<D>,
    dA0: Mat<D>,
    dS0: Option<Mat<D>>,
    norms: Vec<f64>,
    order: usize,
    res: Mat<D>,
}

/// Convergence information of a [`PsaSeries`] at a given `g`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PsaStatus {
    /// Order N of the stored series.
    pub order: usize,
    /// `|g|^N ||K_N|| / ||sum||`: size of the last term kept.
    pub last_term_rel: f64,
    /// `|g| ||K_N|| / ||K_{N-1}||`: below 1 means the terms shrink.
    pub ratio: f64,
    /// Relative CARE residual of the truncated sum against the exact equation.
    pub truncation_residual: f64,
    /// `ratio < 1` and `last_term_rel` small (below 1e-6).
    pub converging: bool,
}

impl<D: StateDim> PsaSeries<D>
where
    DefaultAllocator: StateAlloc<D>,
{
    /// Offline: `K_0` from the CARE of `(A_0, S_0, Q)` (eq. 35), then `K_1 .. K_N`
    /// (eqs. 36-37), stopping early once `g_max^n ||K_n|| <= tol ||K_0||`.
    pub fn new(
        p0: &RiccatiProblem<D>,
        dA0: &Mat<D>,
        dS0: Option<&Mat<D>>,
        settings: PsaSettings,
    ) -> Result<Self> {
        settings.validate()?;
        let n = p0.n();
        check_perturbation("dA0", dA0, n, false)?;
        if let Some(d) = dS0 {
            check_perturbation("dS0", d, n, true)?;
        }
        let mut core = Core::new(p0, settings.max_order)?;
        let mut norms = vec![0.0; settings.max_order + 1];
        norms[0] = fro(core.terms[0].as_slice());
        let mut order = settings.max_order;
        for k in 1..=settings.max_order {
            norms[k] = core.next_term(k, dA0, dS0)?;
            if settings.g_max.powi(k as i32) * norms[k] <= settings.tol * norms[0] {
                order = k;
                break;
            }
        }
        let res = core.c.clone();
        Ok(Self {
            core,
            dA0: dA0.clone(),
            dS0: dS0.cloned(),
            norms,
            order,
            res,
        })
    }

    /// Order N kept.
    pub fn order(&self) -> usize {
        self.order
    }

    /// The terms `K_0 .. K_N`.
    pub fn terms(&self) -> &[Mat<D>] {
        &self.core.terms[..=self.order]
    }

    /// Online, eq. (38): `K = sum_{n=0}^N g^n K_n` by Horner's rule into `K`.
    /// No allocation; checks only the shape of `K` and that `g` is finite
    /// (call [`Self::status`] to monitor convergence).
    pub fn eval_into(&self, g: f64, K: &mut Mat<D>) -> Result<()> {
        let n = self.core.p0.n();
        check_shape("K", K, n, n)?;
        if !g.is_finite() {
            return Err(SdreError::NonFinite { name: "g" });
        }
        let terms = &self.core.terms[..=self.order];
        let out = K.as_mut_slice();
        out.copy_from_slice(terms[self.order].as_slice());
        for t in terms[..self.order].iter().rev() {
            for (o, x) in out.iter_mut().zip(t.as_slice()) {
                *o = *o * g + x;
            }
        }
        Ok(())
    }

    /// Allocating form of [`Self::eval_into`].
    pub fn eval(&self, g: f64) -> Result<Mat<D>> {
        let mut K = self.core.terms[0].clone();
        self.eval_into(g, &mut K)?;
        Ok(K)
    }

    /// Truncation error and convergence indicators at `g` (costs a CARE residual).
    pub fn status(&mut self, g: f64) -> Result<PsaStatus> {
        let N = self.order;
        let K = self.eval(g)?;
        let mut A = self.core.p0.A.clone();
        A += &self.dA0 * g;
        let mut S = self.core.p0.S.clone();
        if let Some(d) = &self.dS0 {
            S += d * g;
        }
        let (truncation_residual, _) = care_residual_into(
            &A,
            &S,
            &self.core.p0.Q,
            &K,
            &mut self.res,
            &mut self.core.t1,
            &mut self.core.t2,
        );
        let kn = fro(K.as_slice()).max(f64::MIN_POSITIVE);
        let last_term_rel = g.abs().powi(N as i32) * self.norms[N] / kn;
        let ratio = if N >= 1 && self.norms[N - 1] > 0.0 {
            g.abs() * self.norms[N] / self.norms[N - 1]
        } else {
            0.0
        };
        Ok(PsaStatus {
            order: N,
            last_term_rel,
            ratio,
            truncation_residual,
            converging: ratio < 1.0 && last_term_rel < 1e-6,
        })
    }
}

/// Result of a [`PsaGeneral`] evaluation.
#[derive(Clone, Debug)]
pub struct PsaResult<D: StateDim>
where
    DefaultAllocator: StateAlloc<D>,
{
    /// `K_ss(x) ~ sum_{n=0}^N K_n` (eq. 38 with eps = 1).
    pub K: Mat<D>,
    /// Order N used.
    pub order: usize,
    /// `||K_N|| / ||sum||` of the last term.
    pub last_term_rel: f64,
    /// True when the early stop (`last_term_rel <= tol`) was reached.
    pub converged: bool,
    /// Relative CARE residual of `K` against the exact equation for `(A, S, Q)`.
    pub truncation_residual: f64,
}

/// What a [`PsaGeneral::eval_into`] did (the fields of [`PsaResult`]
/// without the gain).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PsaReport {
    /// Order N used.
    pub order: usize,
    /// `||K_N|| / ||sum||` of the last term.
    pub last_term_rel: f64,
    /// True when the early stop (`last_term_rel <= tol`) was reached.
    pub converged: bool,
    /// Relative CARE residual of `K` against the exact equation for `(A, S, Q)`.
    pub truncation_residual: f64,
}

/// The general PSA: `dA(x) = A(x) - A_0` (and `dS = S(x) - S_0`) known only
/// at run time, eps = 1; each term is one Lyapunov solve with the stored
/// Schur form of `A_cl0`.
#[derive(Clone, Debug)]
pub struct PsaGeneral<D: StateDim>
where
    DefaultAllocator: StateAlloc<D>,
{
    core: Core<D>,
    settings: PsaSettings,
    dA: Mat<D>,
    dS: Mat<D>,
    res: Mat<D>,
}

impl<D: StateDim> PsaGeneral<D>
where
    DefaultAllocator: StateAlloc<D>,
{
    /// Offline: `K_0` and the Schur form of `A_cl0` for the nominal problem.
    pub fn new(p0: &RiccatiProblem<D>, settings: PsaSettings) -> Result<Self> {
        settings.validate()?;
        let core = Core::new(p0, settings.max_order)?;
        let z = core.c.clone();
        Ok(Self {
            core,
            settings,
            dA: z.clone(),
            dS: z.clone(),
            res: z,
        })
    }

    /// Online: the series for `A` (and `S`, if given; else `S_0`). Errors with
    /// [`SdreError::PsaDiverged`] when two consecutive terms grow (from order 2 on).
    /// Allocating form of [`Self::eval_into`].
    pub fn eval(&mut self, A: &Mat<D>, S: Option<&Mat<D>>) -> Result<PsaResult<D>> {
        let mut K = self.core.terms[0].clone();
        let r = self.eval_into(A, S, &mut K)?;
        Ok(PsaResult {
            K,
            order: r.order,
            last_term_rel: r.last_term_rel,
            converged: r.converged,
            truncation_residual: r.truncation_residual,
        })
    }

    /// As [`Self::eval`], with the sum written into `K` (`n x n`, checked):
    /// allocates nothing for any dimension.
    pub fn eval_into(
        &mut self,
        A: &Mat<D>,
        S: Option<&Mat<D>>,
        K: &mut Mat<D>,
    ) -> Result<PsaReport> {
        let n = self.core.p0.n();
        check_shape("K", K, n, n)?;
        check_perturbation("A", A, n, false)?;
        self.dA.copy_from(A);
        self.dA -= &self.core.p0.A;
        let has_ds = if let Some(S) = S {
            check_perturbation("S", S, n, true)?;
            self.dS.copy_from(S);
            self.dS -= &self.core.p0.S;
            true
        } else {
            false
        };
        K.copy_from(&self.core.terms[0]);
        let mut prev_norm = fro(K.as_slice());
        let mut grew = false;
        let mut order = self.settings.max_order;
        let mut last_term_rel = f64::INFINITY;
        let mut converged = false;
        for k in 1..=self.settings.max_order {
            let dS = if has_ds { Some(&self.dS) } else { None };
            let nk = self.core.next_term(k, &self.dA, dS)?;
            *K += &self.core.terms[k];
            let ratio = nk / prev_norm.max(f64::MIN_POSITIVE);
            if k >= 2 && ratio > 1.0 {
                if grew {
                    return Err(SdreError::PsaDiverged { order: k, ratio });
                }
                grew = true;
            } else {
                grew = false;
            }
            prev_norm = nk;
            last_term_rel = nk / fro(K.as_slice()).max(f64::MIN_POSITIVE);
            if !last_term_rel.is_finite() {
                return Err(SdreError::PsaDiverged { order: k, ratio });
            }
            if last_term_rel <= self.settings.tol {
                order = k;
                converged = true;
                break;
            }
        }
        // S(x) = S_0 + dS into dS (dS is not needed after the terms).
        if has_ds {
            self.dS += &self.core.p0.S;
        } else {
            self.dS.copy_from(&self.core.p0.S);
        }
        let (truncation_residual, _) = care_residual_into(
            A,
            &self.dS,
            &self.core.p0.Q,
            K,
            &mut self.res,
            &mut self.core.t1,
            &mut self.core.t2,
        );
        Ok(PsaReport {
            order,
            last_term_rel,
            converged,
            truncation_residual,
        })
    }
}
