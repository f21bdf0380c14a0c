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

use crate::blas1::symmetrize;
use crate::care::{CareReport, CareSolver, Start};
use crate::checks::StabilityCertificate;
use crate::checks::{check_finite, check_shape, check_symmetric};
use crate::decoupling::Blocks;
use crate::dims::{Mat, StateAlloc, StateDim};
use crate::error::{Result, SdreError};
use crate::expm::Expm;
use crate::gemm::{gemm, Accum, Op};
use crate::lu::invert;
use crate::lyapunov::LyapunovSolver;
use crate::problem::RiccatiProblem;
use crate::settings::Settings;
use crate::smith::smith_lyapunov;
use crate::verify::{combine, finish_split};
use nalgebra::{DMatrix, DefaultAllocator, Dyn, OVector, U1};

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
    /// `K(x, t)` and `K_dot` of the last gain.
    k: Mat<D>,
    kdot: Mat<D>,
    piv: OVector<usize, D>,
    /// Smallest accepted reciprocal condition of the inner matrix (default 1e-12).
    pub min_rcond: f64,
    /// Finite-horizon workspaces of the independent subsystems
    /// (`decoupling.rs`): with `A`, `S`, `Q` and `F` block diagonal after a
    /// permutation, eqs. (8)-(12) hold block by block.
    split: Option<Blocks<Subsystem>>,
    decouple: bool,
}

/// The finite-horizon workspace of one independent subsystem, with its
/// problem, final weight and guess buffers.
#[derive(Clone, Debug)]
struct Subsystem {
    fh: FiniteHorizon<Dyn>,
    p: RiccatiProblem<Dyn>,
    f: DMatrix<f64>,
    guess: DMatrix<f64>,
}

impl Subsystem {
    /// The workspace of a `k`-state subsystem, which does not split again
    /// (its A, S, Q, F form one component).
    fn new(k: usize, settings: Settings) -> Result<Self> {
        let mut fh = FiniteHorizon::<Dyn>::new(k, settings)?;
        fh.decouple = false;
        fh.split = None;
        fh.care.no_decoupling();
        let z = DMatrix::zeros(k, k);
        Ok(Subsystem {
            fh,
            p: RiccatiProblem::from_s(&z, &z, &z)?,
            f: z.clone(),
            guess: z,
        })
    }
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
        Ok(Self {
            care,
            lyap: LyapunovSolver::placeholder(n)?,
            expm: Expm::new(n),
            acl: z.clone(),
            e: z.clone(),
            y: z.clone(),
            w: z.clone(),
            t1: z.clone(),
            t2: z.clone(),
            k: z.clone(),
            kdot: z,
            piv: OVector::from_element_generic(d, U1, 0),
            min_rcond: 1e-12,
            split: Some(Blocks::new(n)),
            decouple: true,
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
    ///
    /// A problem whose `A`, `S`, `Q` and `F` split into independent
    /// subsystems is solved per subsystem (as [`CareSolver`] does); then
    /// `inner_rcond` is the smallest of the subsystems'.
    pub fn gain_predicted(
        &mut self,
        p: &RiccatiProblem<D>,
        F: &Mat<D>,
        tau: f64,
        guess: Option<&Mat<D>>,
    ) -> Result<FiniteHorizonGain<D>> {
        let (inner_rcond, care) = self.run(p, F, tau, guess)?;
        Ok(FiniteHorizonGain {
            K: self.k.clone(),
            K_dot: self.kdot.clone(),
            K_ss: self.care.K.clone(),
            inner_rcond,
            care,
        })
    }

    /// As [`Self::gain_predicted`], with `K` and `K_dot` copied into the
    /// given matrices (`K_ss` stays in [`Self::care_solver`]'s last
    /// solution): allocates nothing for any dimension. Returns the CARE
    /// report.
    pub fn gain_into(
        &mut self,
        p: &RiccatiProblem<D>,
        F: &Mat<D>,
        tau: f64,
        guess: Option<&Mat<D>>,
        K: &mut Mat<D>,
        K_dot: &mut Mat<D>,
    ) -> Result<CareReport> {
        let n = p.n();
        check_shape("K", K, n, n)?;
        check_shape("K_dot", K_dot, n, n)?;
        let (_, care) = self.run(p, F, tau, guess)?;
        K.copy_from(&self.k);
        K_dot.copy_from(&self.kdot);
        Ok(care)
    }

    /// The gain into `self.k`, `self.kdot` (and `K_ss` into the CARE
    /// solver's warm state): the inner rcond and the CARE report.
    fn run(
        &mut self,
        p: &RiccatiProblem<D>,
        F: &Mat<D>,
        tau: f64,
        guess: Option<&Mat<D>>,
    ) -> Result<(f64, CareReport)> {
        let n = p.n();
        check_shape("F", F, n, n)?;
        check_finite("F", F)?;
        check_symmetric("F", F)?;
        if !(tau.is_finite() && tau >= 0.0) {
            return Err(SdreError::InvalidTimeToGo { tau });
        }
        if let Some(g) = guess {
            check_shape("guess", g, n, n)?;
        }
        if self.decouple && n > 1 {
            let settings = *self.care.settings();
            let split = self.split.get_or_insert_with(|| Blocks::new(n));
            let several = split.split(
                &[p.A.as_slice(), p.S.as_slice(), p.Q.as_slice(), F.as_slice()],
                |sub: &Subsystem| sub.f.nrows(),
                |k| Subsystem::new(k, settings),
            )?;
            if several {
                return self.run_split(p, F, tau, guess);
            }
        }
        let report = match guess {
            Some(g) => self.care.run(p, Start::Predicted(g))?,
            None => self.care.run(p, Start::Last)?,
        };
        let rcond = self.dense(p, F, tau)?;
        Ok((rcond, report))
    }

    /// Each subsystem by its own workspace, from the matching blocks of the
    /// CARE solver's warm state and of the guess; the results assembled.
    fn run_split(
        &mut self,
        p: &RiccatiProblem<D>,
        F: &Mat<D>,
        tau: f64,
        guess: Option<&Mat<D>>,
    ) -> Result<(f64, CareReport)> {
        let Some(split) = self.split.as_mut() else {
            return Err(SdreError::InvalidSetting {
                name: "decoupling",
                reason: "internal: no split state",
            });
        };
        let count = split.count();
        let (mut all, mut lyapunov, mut rcond) = (None, 0, f64::INFINITY);
        for c in 0..count {
            let (part, sub) = split.block_mut(c);
            sub.fh.min_rcond = self.min_rcond;
            part.gather(c, p.A.as_slice(), sub.p.A.as_mut_slice());
            part.gather(c, p.S.as_slice(), sub.p.S.as_mut_slice());
            part.gather(c, p.Q.as_slice(), sub.p.Q.as_mut_slice());
            part.gather(c, F.as_slice(), sub.f.as_mut_slice());
            sub.fh.care.warm = self.care.warm;
            if self.care.warm {
                part.gather(c, self.care.K.as_slice(), sub.fh.care.K.as_mut_slice());
            }
            if let Some(g) = guess {
                part.gather(c, g.as_slice(), sub.guess.as_mut_slice());
            }
            let g = guess.map(|_| &sub.guess);
            let (rc, r) = sub.fh.run(&sub.p, &sub.f, tau, g)?;
            rcond = rcond.min(rc);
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
        for ((k, kd), ks) in self
            .k
            .iter_mut()
            .zip(self.kdot.iter_mut())
            .zip(self.care.K.iter_mut())
        {
            *k = 0.0;
            *kd = 0.0;
            *ks = 0.0;
        }
        for c in 0..count {
            let fh = &split.block(c).fh;
            let part = &split.part;
            part.scatter(c, fh.k.as_slice(), self.k.as_mut_slice());
            part.scatter(c, fh.kdot.as_slice(), self.kdot.as_mut_slice());
            part.scatter(c, fh.care.K.as_slice(), self.care.K.as_mut_slice());
        }
        self.care.warm = true;
        let report = finish_split(report, count, lyapunov, p, &self.care.K)?;
        Ok((rcond, report))
    }

    /// Eqs. (8)-(12) and (5) for the whole problem, from `K_ss` in the CARE
    /// solver: `K` into `self.k`, `K_dot` into `self.kdot`; the inner rcond.
    fn dense(&mut self, p: &RiccatiProblem<D>, F: &Mat<D>, tau: f64) -> Result<f64> {
        let n = p.n();
        let K_ss = &self.care.K;
        // A_cl = A - S K_ss (eq. 8)
        self.acl.copy_from(&p.A);
        gemm(&mut self.acl, Accum::Add, &p.S, Op::N, K_ss, Op::N, -1.0);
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
            &mut self.t1,
            Accum::Replace,
            &self.y,
            Op::N,
            &self.e,
            Op::N,
            1.0,
        );
        gemm(
            &mut self.w,
            Accum::Replace,
            &self.t1,
            Op::N,
            &self.y,
            Op::T,
            1.0,
        );
        self.w -= &self.e;
        symmetrize(&mut self.w);
        // Delta = F - K_ss (into t2); inner = I + Delta W (into t1)
        self.t2.copy_from(F);
        self.t2 -= K_ss;
        symmetrize(&mut self.t2);
        gemm(
            &mut self.t1,
            Accum::Replace,
            &self.t2,
            Op::N,
            &self.w,
            Op::N,
            1.0,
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
            &mut self.t1,
            Accum::Replace,
            &self.t2,
            Op::N,
            &self.y,
            Op::N,
            1.0,
        );
        gemm(
            &mut self.e,
            Accum::Replace,
            &self.w,
            Op::N,
            &self.t1,
            Op::N,
            1.0,
        );
        gemm(
            &mut self.t1,
            Accum::Replace,
            &self.y,
            Op::T,
            &self.e,
            Op::N,
            1.0,
        );
        let K_ss = &self.care.K;
        self.k.copy_from(K_ss);
        self.k += &self.t1;
        symmetrize(&mut self.k);
        let K = &self.k;
        // K_dot = -(A'K + K A - K S K + Q) (eq. 5)
        gemm(&mut self.t2, Accum::Replace, &p.A, Op::T, K, Op::N, 1.0);
        gemm(&mut self.e, Accum::Replace, &p.S, Op::N, K, Op::N, 1.0);
        gemm(&mut self.t1, Accum::Replace, K, Op::N, &self.e, Op::N, 1.0);
        for j in 0..n {
            for i in 0..n {
                self.kdot[(i, j)] =
                    -(self.t2[(i, j)] + self.t2[(j, i)] - self.t1[(i, j)] + p.Q[(i, j)]);
            }
        }
        symmetrize(&mut self.kdot);
        if !self.k.iter().all(|x| x.is_finite()) || !self.kdot.iter().all(|x| x.is_finite()) {
            return Err(SdreError::NonFinite { name: "K(x, t)" });
        }
        Ok(rcond)
    }
}
