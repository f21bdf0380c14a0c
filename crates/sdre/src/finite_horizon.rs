//! Finite-horizon SDDRE gain `K(x, t)` of eqs. (8)-(12) and its time
//! derivative (eq. 5).
//!
//! With `K_ss` the stabilising CARE solution (eq. 6), `A_cl = A - S K_ss`
//! (eq. 8), `E` from `A_cl E + E A_cl' = S` (eq. 11), `tau = t_f - t >= 0`
//! and `Y = expm(A_cl tau)`, eq. (10) reads
//! `P = E + Y^-1 (P_f - E) Y^-T` with `P_f = (F - K_ss)^-1`, because
//! `expm(A_cl (t - t_f)) = Y^-1`. Evaluated literally this overflows: `Y^-1`
//! grows like `exp(|lambda_max| tau)` (1e5 rad/s times 6 s on the Scout). The
//! rearrangement used here needs only the decaying `Y`:
//!
//! ```text
//! P^-1 = Y' (Y E Y' + P_f - E)^-1 Y
//!      = Y' (I + Delta W)^-1 Delta Y,      Delta = F - K_ss,  W = Y E Y' - E
//! K    = K_ss + P^-1                                            (eq. 12)
//! ```
//!
//! (multiply `Y E Y' - E + Delta^-1 = Delta^-1 (I + Delta W)`), so `Delta` is
//! never inverted: `F = K_ss` gives `K = K_ss` exactly and `F = 0` works.
//! `W = int_0^tau e^{A_cl s} S e^{A_cl' s} ds >= 0` is a finite-horizon
//! controllability Gramian, so for `F >= 0` the inner matrix `I + Delta W`
//! is invertible (no finite escape); a singular one is reported as
//! [`SdreError::FiniteEscape`]. `K(t_f) = F` because `Y = I`, `W = 0`.
//!
//! One real Schur factorisation of `A_cl` serves both `E` (Bartels-Stewart)
//! and `Y` (scaling and squaring on the quasi-triangular factor,
//! `Expm::compute_schur`), so no full-matrix exponential is formed.
//!
//! `K_dot = -(A'K + KA - K S K + Q)` (eq. 5) is exact for the frozen `A`,
//! `B` — the quantity eq. (17) needs.

#![allow(non_snake_case)]

use crate::checks::{check_finite, check_shape, check_symmetric};
use crate::dense::{gemm, invert, symmetrize, Op};
use crate::dims::{Mat, StateAlloc, StateDim};
use crate::error::{Result, SdreError};
use crate::expm::Expm;
use crate::lyapunov::LyapunovSolver;
use crate::problem::RiccatiProblem;
use crate::smith::smith_lyapunov;
use crate::workspace::{CareReport, CareSolver, Settings};
use nalgebra::{DefaultAllocator, OVector, U1};

/// Finite-horizon gain at one `(x, t)`: eqs. (5), (8)-(12).
#[derive(Clone, Debug)]
pub struct FiniteHorizonGain<D: StateDim>
where
    DefaultAllocator: StateAlloc<D>,
{
    /// `K(x, t)` of eq. (12).
    pub K: Mat<D>,
    /// `dK/dt` from eq. (5).
    pub K_dot: Mat<D>,
    /// Steady-state gain `K_ss` (eq. 6).
    pub K_ss: Mat<D>,
    /// Reciprocal 1-norm condition number of `I + (F - K_ss) W`.
    pub inner_rcond: f64,
    /// Report of the CARE solve for `K_ss`.
    pub care: CareReport,
}

/// Workspace for the finite-horizon gain (owns a warm-started CARE solver).
#[derive(Clone, Debug)]
pub struct FiniteHorizon<D: StateDim>
where
    DefaultAllocator: StateAlloc<D>,
{
    care: CareSolver<D>,
    lyap: LyapunovSolver<D>,
    expm: Expm<D>,
    acl: Mat<D>,
    e: Mat<D>,
    y: Mat<D>,
    w: Mat<D>,
    t1: Mat<D>,
    t2: Mat<D>,
    piv: OVector<usize, D>,
    /// Smallest accepted reciprocal condition of the inner matrix (default 1e-12).
    pub min_rcond: f64,
}

impl<D: StateDim> FiniteHorizon<D>
where
    DefaultAllocator: StateAlloc<D>,
{
    /// Workspace for n states.
    pub fn new(n: usize, settings: Settings) -> Result<Self> {
        let care = CareSolver::new(n, settings)?;
        let d = D::from_usize(n);
        let z = Mat::<D>::zeros_generic(d, d);
        let mut stable = z.clone();
        for i in 0..n {
            stable[(i, i)] = -1.0;
        }
        Ok(Self {
            care,
            lyap: LyapunovSolver::new(&stable)?,
            expm: Expm::new(n),
            acl: z.clone(),
            e: z.clone(),
            y: z.clone(),
            w: z.clone(),
            t1: z.clone(),
            t2: z,
            piv: OVector::from_element_generic(d, U1, 0),
            min_rcond: 1e-12,
        })
    }

    /// The CARE solver inside (for its warm state or a reset).
    pub fn care_solver(&mut self) -> &mut CareSolver<D> {
        &mut self.care
    }

    /// `K(x, t)` and `K_dot` for time to go `tau = t_f - t >= 0` and final
    /// weight `F` (symmetric). `K_ss` comes from the warm-started CARE solver.
    pub fn gain(
        &mut self,
        p: &RiccatiProblem<D>,
        F: &Mat<D>,
        tau: f64,
    ) -> Result<FiniteHorizonGain<D>> {
        self.gain_predicted(p, F, tau, None)
    }

    /// As [`Self::gain`], with `K_ss` warm-started from a predicted CARE
    /// solution (see [`CareSolver::solve_predicted`]) when one is given.
    pub fn gain_predicted(
        &mut self,
        p: &RiccatiProblem<D>,
        F: &Mat<D>,
        tau: f64,
        guess: Option<&Mat<D>>,
    ) -> Result<FiniteHorizonGain<D>> {
        let n = p.n();
        check_shape("F", F, n, n)?;
        check_finite("F", F)?;
        check_symmetric("F", F)?;
        if !(tau.is_finite() && tau >= 0.0) {
            return Err(SdreError::InvalidTimeToGo { tau });
        }
        let sol = match guess {
            Some(g) => self.care.solve_predicted(p, g)?,
            None => self.care.solve(p)?,
        };
        let K_ss = sol.K;
        // A_cl = A - S K_ss (eq. 8)
        self.acl.copy_from(&p.A);
        gemm(
            self.acl.as_mut_slice(),
            1.0,
            -1.0,
            p.S.as_slice(),
            Op::N,
            K_ss.as_slice(),
            Op::N,
            n,
        );
        // E: A_cl E + E A_cl' = S (eq. 11)
        match self.lyap.refactor(&self.acl) {
            Ok(()) => {
                self.lyap.solve_transposed_into(&p.S, &mut self.e)?;
                // Y = expm(A_cl tau), from the Schur form of A_cl just computed
                // for E (scaling and squaring on the quasi-triangular factor).
                let (U, T, d, dinv) = self.lyap.balanced_schur();
                self.expm.compute_schur(U, T, d, dinv, tau, &mut self.y)?;
            }
            Err(SdreError::SchurFailed { .. }) => {
                // The Schur iteration can stall on a cluster of equal slow
                // poles beside very fast ones (tests/scout_path_schur.rs): E
                // by the squared Smith iteration instead (no eigenvalues),
                // checked here, and Y by the full-matrix exponential.
                self.e = smith_lyapunov(&self.acl, &p.S)?;
                let r = &self.acl * &self.e + &self.e * self.acl.transpose() - &p.S;
                let scale = 2.0 * self.acl.norm() * self.e.norm() + p.S.norm();
                let residual = r.norm() / scale.max(f64::MIN_POSITIVE);
                if residual.is_nan() || residual > 1e-10 {
                    return Err(SdreError::ResidualTooLarge {
                        residual,
                        tol: 1e-10,
                    });
                }
                self.expm.compute(&self.acl, tau, &mut self.y)?;
            }
            Err(e) => return Err(e),
        }
        // W = Y E Y' - E
        gemm(
            self.t1.as_mut_slice(),
            0.0,
            1.0,
            self.y.as_slice(),
            Op::N,
            self.e.as_slice(),
            Op::N,
            n,
        );
        gemm(
            self.w.as_mut_slice(),
            0.0,
            1.0,
            self.t1.as_slice(),
            Op::N,
            self.y.as_slice(),
            Op::T,
            n,
        );
        self.w -= &self.e;
        symmetrize(&mut self.w);
        // Delta = F - K_ss (into t2); inner = I + Delta W (into t1)
        self.t2.copy_from(F);
        self.t2 -= &K_ss;
        symmetrize(&mut self.t2);
        gemm(
            self.t1.as_mut_slice(),
            0.0,
            1.0,
            self.t2.as_slice(),
            Op::N,
            self.w.as_slice(),
            Op::N,
            n,
        );
        for i in 0..n {
            self.t1[(i, i)] += 1.0;
        }
        // w <- inner^-1
        let rcond = invert(
            self.t1.as_mut_slice(),
            self.piv.as_mut_slice(),
            self.w.as_mut_slice(),
            n,
        );
        if rcond.is_nan() || rcond < self.min_rcond {
            return Err(SdreError::FiniteEscape { rcond });
        }
        // t1 = Delta Y ; e <- inner^-1 (Delta Y) ; t1 <- Y' e = P^-1
        gemm(
            self.t1.as_mut_slice(),
            0.0,
            1.0,
            self.t2.as_slice(),
            Op::N,
            self.y.as_slice(),
            Op::N,
            n,
        );
        gemm(
            self.e.as_mut_slice(),
            0.0,
            1.0,
            self.w.as_slice(),
            Op::N,
            self.t1.as_slice(),
            Op::N,
            n,
        );
        gemm(
            self.t1.as_mut_slice(),
            0.0,
            1.0,
            self.y.as_slice(),
            Op::T,
            self.e.as_slice(),
            Op::N,
            n,
        );
        let mut K = K_ss.clone();
        K += &self.t1;
        symmetrize(&mut K);
        // K_dot = -(A'K + K A - K S K + Q) (eq. 5)
        let mut K_dot = K.clone();
        gemm(
            self.t2.as_mut_slice(),
            0.0,
            1.0,
            p.A.as_slice(),
            Op::T,
            K.as_slice(),
            Op::N,
            n,
        );
        gemm(
            self.e.as_mut_slice(),
            0.0,
            1.0,
            p.S.as_slice(),
            Op::N,
            K.as_slice(),
            Op::N,
            n,
        );
        gemm(
            self.t1.as_mut_slice(),
            0.0,
            1.0,
            K.as_slice(),
            Op::N,
            self.e.as_slice(),
            Op::N,
            n,
        );
        for j in 0..n {
            for i in 0..n {
                K_dot[(i, j)] =
                    -(self.t2[(i, j)] + self.t2[(j, i)] - self.t1[(i, j)] + p.Q[(i, j)]);
            }
        }
        symmetrize(&mut K_dot);
        if !K.iter().all(|x| x.is_finite()) || !K_dot.iter().all(|x| x.is_finite()) {
            return Err(SdreError::NonFinite { name: "K(x, t)" });
        }
        Ok(FiniteHorizonGain {
            K,
            K_dot,
            K_ss,
            inner_rcond: rcond,
            care: sol.report,
        })
    }
}
