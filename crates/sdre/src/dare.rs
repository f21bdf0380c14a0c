//! The discrete-time algebraic Riccati equation (DARE), with the descriptor
//! matrix `E` and the cross term `S`:
//!
//! ```text
//! A' X A - E' X E - (A' X B + S)(R + B' X B)^-1 (B' X A + S') + Q = 0,
//! K = (R + B' X B)^-1 (B' X A + S'),    u = -K x,
//! ```
//!
//! SciPy's `solve_discrete_are(a, b, q, r, e, s)` and python-control's
//! `dare(A, B, Q, R, S, E)` (the same equation; python-control's `G` is
//! `K`). The stabilising solution makes every generalised eigenvalue of
//! `(A - B K, E)` lie inside the unit circle.
//!
//! # Reductions (exact)
//! * `E`: with `Y = E' X E`, `A~ = E^-1 A`, `B~ = E^-1 B` the equation is the
//!   DARE of `(A~, B~, Q, R, S)` in `Y` (`A' X A = A~' Y A~`, `A' X B =
//!   A~' Y B~`, `B' X B = B~' Y B~`); `X = E^-T Y E^-1`. `E` must be well
//!   conditioned (`descriptor.rs`).
//! * `S`, when `R > 0`: with `F = A~ - B~ R^-1 S'`, `G = B~ R^-1 B~'`,
//!   `H = Q - S R^-1 S'` the equation is the standard symplectic form
//!   `Y = F' Y (I + G Y)^-1 F + H`.
//! * A shift, when `R` is not positive definite: `Z = Y - p I` solves the
//!   DARE of `(A~, B~, Q + p (A~'A~ - I), R + p B~'B~, S + p A~'B~)` (expand
//!   `Y = Z + p I`), whose `R` is positive definite when `B~` has full
//!   column rank; `p = ||Q||_F` (1 for `Q = 0`), the scale of `Y`. SciPy's
//!   DAREX cases with `R = 0` and a singular `R` are solved this way.
//!
//! # Methods
//! * **SDA** (`sda.rs`; Chu, Fan, Lin, Wang 2004): the doubling of the
//!   standard symplectic form, started at `(F, G, H)` with no Cayley step
//!   (the continuous SDA's Cayley transform is exactly what turns a CARE
//!   into this form). Quadratic, `log2(37 / (1 - rho^2))` steps for a
//!   closed-loop spectral radius `rho`; it needs `R > 0` (or the shift)
//!   and converges to the maximal solution.
//! * **Symplectic Schur** (`symplectic_schur.rs`): the extended pencil,
//!   compressed and Cayley-transformed to one matrix, its ordered real
//!   Schur form. Used when the SDA does not apply (neither `R` nor the
//!   shifted `R` positive definite) or its answer fails the checks (an
//!   indefinite `H`, a maximal but not stabilising solution).
//! * Either answer is refined by Newton's method (Hewer 1971, `hewer.rs`)
//!   when its residual is above `Settings::newton_tol`.
//!
//! # Verification ([`DareReport`])
//! * The relative residual of the equation as given (with `E` and `S`):
//!   `||res||_F / (||Q|| + ||A'XA|| + ||E'XE|| + ||(A'XB + S) K||)`, at most
//!   `Settings::residual_tol`.
//! * Symmetry of `X` before the final symmetrisation.
//! * Schur stability of `A~ - B~ K` (`= E^-1 (A - B K)`) with a margin
//!   ([`DiscreteStability`]): first Stein's theorem (Cholesky factorisations
//!   of `Y` and of `Y - A_cl' Y A_cl - (1 - (1 - delta)^2) Y`, where
//!   `Y - A_cl' Y A_cl = Q + K'RK - S K - K'S' - res` needs no product
//!   with `A_cl`), else the eigenvalues of `A_cl`.

#![allow(non_snake_case)]

use crate::blas1::{fro, symmetrize};
use crate::care_descriptor::symmetrised;
use crate::checks::{asymmetry, check_finite, check_shape, check_symmetric, diagnose_discrete};
use crate::cholesky::cholesky_in_place;
use crate::decoupling::Blocks;
use crate::descriptor::invert_descriptor;
use crate::dims::{InputAlloc, Mat, StateAlloc, StateDim};
use crate::error::{Result, SdreError};
use crate::gemm::{is_dynamic, mat_ref, product_into};
use crate::hewer::{dare_residual_into, hewer, mul_bk, DareData, DareTerms, HewerWork};
use crate::lu::{lu_factor, lu_solve};
use crate::sda::{doubling, start_discrete, SdaWork};
use crate::settings::Settings;
use crate::symplectic_schur::{dare_schur, SymplecticWork};
use nalgebra::{Cholesky, DMatrix, DefaultAllocator, Dim, Dyn, OMatrix};

/// The standard symplectic form `(F, G, H)` of a DARE, for `Y - shift I`
/// (module docs).
#[derive(Clone, Debug)]
struct Standard<D: StateDim>
where
    DefaultAllocator: StateAlloc<D>,
{
    F: Mat<D>,
    G: Mat<D>,
    H: Mat<D>,
    shift: f64,
}

/// Validated data of the DARE (module docs), with its reductions.
///
/// Construction checks shapes, finiteness, symmetry of `Q` and `R`
/// (relative asymmetry at most [`crate::checks::SYMMETRY_TOL`]; the stored
/// matrices are symmetrised) and the conditioning of `E`. `Q` may be any
/// symmetric matrix and `R` any symmetric one for which `R + B' X B` is
/// invertible at the solution (SciPy's DAREX cases include `R = 0`).
#[derive(Clone, Debug)]
pub struct DareProblem<D: StateDim, M: Dim>
where
    DefaultAllocator: StateAlloc<D> + InputAlloc<D, M>,
{
    A: Mat<D>,
    B: OMatrix<f64, D, M>,
    Q: Mat<D>,
    R: OMatrix<f64, M, M>,
    S: Option<OMatrix<f64, D, M>>,
    E: Option<Mat<D>>,
    /// `E^-1` and `rcond(E)`.
    Einv: Option<(Mat<D>, f64)>,
    /// `E^-1 A`, `E^-1 B` (`A`, `B` without `E`).
    Ar: Mat<D>,
    Br: OMatrix<f64, D, M>,
    /// The Cholesky factor of `R` when `R > 0` (the standard form's
    /// reduction, refreshed in place by [`Self::set_pair`]).
    chol_r: Option<Cholesky<f64, M>>,
    /// `R^-1 B~'` and `R^-1 S'` (`m x n`) of the last reduction.
    rib: OMatrix<f64, M, D>,
    ris: OMatrix<f64, M, D>,
    /// The standard form (its matrices kept for reuse when it does not apply).
    standard: Standard<D>,
    /// Whether `standard` holds the standard form of the current pair.
    has_standard: bool,
}

impl<D: StateDim, M: Dim> DareProblem<D, M>
where
    DefaultAllocator: StateAlloc<D> + InputAlloc<D, M>,
{
    /// `A' X A - X - A' X B (R + B' X B)^-1 B' X A + Q = 0`.
    pub fn new(
        A: &Mat<D>,
        B: &OMatrix<f64, D, M>,
        Q: &Mat<D>,
        R: &OMatrix<f64, M, M>,
    ) -> Result<Self> {
        Self::general(A, B, Q, R, None, None)
    }

    /// The general equation of the module docs; `E = None` is the identity,
    /// `S = None` zero.
    pub fn general(
        A: &Mat<D>,
        B: &OMatrix<f64, D, M>,
        Q: &Mat<D>,
        R: &OMatrix<f64, M, M>,
        E: Option<&Mat<D>>,
        S: Option<&OMatrix<f64, D, M>>,
    ) -> Result<Self> {
        let n = A.nrows();
        let m = B.ncols();
        check_shape("A", A, n, n)?;
        check_shape("B", B, n, m)?;
        check_shape("Q", Q, n, n)?;
        check_shape("R", R, m, m)?;
        check_finite("A", A)?;
        check_finite("B", B)?;
        check_finite("Q", Q)?;
        check_finite("R", R)?;
        if let Some(S) = S {
            check_shape("S", S, n, m)?;
            check_finite("S", S)?;
        }
        check_symmetric("Q", Q)?;
        check_symmetric("R", R)?;
        let Einv = E.map(|E| invert_descriptor(E, n)).transpose()?;
        let mut Qs = Q.clone();
        symmetrize(&mut Qs);
        let Rs = symmetrised(R);
        let chol_r = Cholesky::new(Rs.clone());
        let rib = B.transpose();
        let mut p = Self {
            A: A.clone(),
            B: B.clone(),
            Q: Qs,
            R: Rs,
            S: S.cloned(),
            E: E.cloned(),
            Einv,
            Ar: A.clone(),
            Br: B.clone(),
            chol_r,
            ris: rib.clone(),
            rib,
            standard: Standard {
                F: A.clone(),
                G: A.clone(),
                H: A.clone(),
                shift: 0.0,
            },
            has_standard: false,
        };
        p.reduce();
        Ok(p)
    }

    /// Replace `A` and `B` (the SDC pair of a discrete-time SDRE loop),
    /// keeping `Q`, `R`, `S`, `E`. Checks shapes and finiteness; on error
    /// the problem is unchanged. With `R > 0` (a control loop's weights)
    /// this allocates nothing: the reductions are written into the
    /// problem's own matrices.
    pub fn set_pair(&mut self, A: &Mat<D>, B: &OMatrix<f64, D, M>) -> Result<()> {
        let (n, m) = (self.n(), self.m());
        check_shape("A", A, n, n)?;
        check_shape("B", B, n, m)?;
        check_finite("A", A)?;
        check_finite("B", B)?;
        self.A.copy_from(A);
        self.B.copy_from(B);
        self.reduce();
        Ok(())
    }

    /// `E^-1 A`, `E^-1 B`, and the standard form when `R > 0`.
    fn reduce(&mut self) {
        match &self.Einv {
            Some((Ei, _)) => {
                Ei.mul_to(&self.A, &mut self.Ar);
                Ei.mul_to(&self.B, &mut self.Br);
            }
            None => {
                self.Ar.copy_from(&self.A);
                self.Br.copy_from(&self.B);
            }
        }
        self.has_standard = match &self.chol_r {
            Some(chol) => standard_form_into(
                chol,
                StandardData {
                    A: &self.Ar,
                    B: &self.Br,
                    Q: &self.Q,
                    S: self.S.as_ref(),
                },
                (&mut self.rib, &mut self.ris),
                &mut self.standard,
            ),
            None => false,
        };
        if self.has_standard {
            self.standard.shift = 0.0;
            return;
        }
        // R not positive definite (or the form not finite): the shifted
        // equation (module docs), rare enough to allocate its matrices.
        let p = fro(self.Q.as_slice());
        let p = if p > 0.0 && p.is_finite() { p } else { 1.0 };
        let Rh = &self.R + self.Br.tr_mul(&self.Br) * p;
        let mut Sh = self.Ar.tr_mul(&self.Br) * p;
        if let Some(S) = &self.S {
            Sh += S;
        }
        let mut Qh = &self.Q + self.Ar.tr_mul(&self.Ar) * p;
        for i in 0..self.Q.nrows() {
            Qh[(i, i)] -= p;
        }
        self.has_standard = match Cholesky::new(symmetrised(&Rh)) {
            Some(chol) => standard_form_into(
                &chol,
                StandardData {
                    A: &self.Ar,
                    B: &self.Br,
                    Q: &Qh,
                    S: Some(&Sh),
                },
                (&mut self.rib, &mut self.ris),
                &mut self.standard,
            ),
            None => false,
        };
        self.standard.shift = p;
    }

    /// The standard form, when it applies.
    fn standard(&self) -> Option<&Standard<D>> {
        self.has_standard.then_some(&self.standard)
    }

    /// The data of the `E`-free equation in `Y = E' X E`.
    fn reduced(&self) -> DareData<'_, D, M> {
        DareData {
            A: &self.Ar,
            B: &self.Br,
            Q: &self.Q,
            R: &self.R,
            S: self.S.as_ref(),
        }
    }

    /// State dimension n.
    pub fn n(&self) -> usize {
        self.A.nrows()
    }
    /// Input dimension m.
    pub fn m(&self) -> usize {
        self.B.ncols()
    }
    /// `A`.
    pub fn a(&self) -> &Mat<D> {
        &self.A
    }
    /// `B`.
    pub fn b(&self) -> &OMatrix<f64, D, M> {
        &self.B
    }
    /// `Q` (symmetrised).
    pub fn q(&self) -> &Mat<D> {
        &self.Q
    }
    /// `R` (symmetrised).
    pub fn r(&self) -> &OMatrix<f64, M, M> {
        &self.R
    }
    /// The cross term `S`, if any.
    pub fn s(&self) -> Option<&OMatrix<f64, D, M>> {
        self.S.as_ref()
    }
    /// The descriptor matrix `E`, if any.
    pub fn e(&self) -> Option<&Mat<D>> {
        self.E.as_ref()
    }
}

/// The matrices a standard form is computed from (`R` by its Cholesky factor).
struct StandardData<'a, D: StateDim, M: Dim>
where
    DefaultAllocator: StateAlloc<D> + InputAlloc<D, M>,
{
    A: &'a Mat<D>,
    B: &'a OMatrix<f64, D, M>,
    Q: &'a Mat<D>,
    S: Option<&'a OMatrix<f64, D, M>>,
}

/// The standard symplectic form of the DARE of `(A, B, Q, R, S)` with
/// `R = L L'` (`chol`) into `out` (`F`, `G`, `H`; the shift is the
/// caller's): `G = B R^-1 B'`, `F = A - B R^-1 S'`, `H = Q - S R^-1 S'`.
/// `rib`, `ris` (`m x n`) receive `R^-1 B'` and `R^-1 S'`. No allocation.
/// False when a matrix of the form is not finite.
fn standard_form_into<D: StateDim, M: Dim>(
    chol: &Cholesky<f64, M>,
    d: StandardData<'_, D, M>,
    (rib, ris): (&mut OMatrix<f64, M, D>, &mut OMatrix<f64, M, D>),
    out: &mut Standard<D>,
) -> bool
where
    DefaultAllocator: StateAlloc<D> + InputAlloc<D, M>,
{
    d.B.transpose_to(rib);
    chol.solve_mut(rib);
    mul_bk(d.B, rib, &mut out.G);
    symmetrize(&mut out.G);
    match d.S {
        Some(S) => {
            S.transpose_to(ris);
            chol.solve_mut(ris);
            mul_bk(d.B, ris, &mut out.F);
            for (f, a) in out.F.as_mut_slice().iter_mut().zip(d.A.as_slice()) {
                *f = a - *f;
            }
            mul_bk(S, ris, &mut out.H);
            for (h, q) in out.H.as_mut_slice().iter_mut().zip(d.Q.as_slice()) {
                *h = q - *h;
            }
            symmetrize(&mut out.H);
        }
        None => {
            out.F.copy_from(d.A);
            out.H.copy_from(d.Q);
        }
    }
    [&out.F, &out.G, &out.H]
        .iter()
        .all(|m| m.iter().all(|x| x.is_finite()))
}

/// Which method produced a DARE solution.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DareMethod {
    /// Structure-preserving doubling, possibly Newton-refined.
    Sda,
    /// Ordered Schur form of the Cayley-transformed symplectic pencil,
    /// possibly Newton-refined.
    Schur,
    /// Newton (Hewer) steps from a given start ([`DareSolver::solve_from`],
    /// the previous control step's solution).
    Newton,
}

/// How the Schur stability of the closed loop `A_cl = E^-1 (A - B K)` was
/// shown. The margin `delta = max(Settings::axis_margin, sqrt(eps
/// ||B~ K||_F / 2))` is on the modulus (the unit circle is the scale of
/// discrete time); the second term is the rounding level of an
/// eigenvalue pair of the symplectic pencil on the circle, as in the
/// continuous certificate ([`crate::StabilityCertificate`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DiscreteStability {
    /// `Y > 0` and `Y - A_cl' Y A_cl - (1 - (1 - delta)^2) Y > 0`
    /// (Cholesky): Stein's theorem for `A_cl / (1 - delta)`, so every
    /// closed-loop eigenvalue has modulus below `1 - delta`.
    Stein,
    /// Eigenvalues of `A_cl` from its real Schur form: the spectral
    /// radius, below `1 - delta`.
    Eigenvalues {
        /// Largest closed-loop eigenvalue modulus (< 1 - margin).
        spectral_radius: f64,
    },
    /// The closed-loop eigenvalue `re + im i` has modulus in
    /// `[1 - margin, 1)`: a warning, the solution is returned but its
    /// stability and accuracy are not certified. A modulus `>= 1` is an
    /// error.
    NearUnitCircle {
        /// Real part of the eigenvalue nearest the circle.
        re: f64,
        /// Its imaginary part (>= 0).
        im: f64,
        /// Its modulus.
        modulus: f64,
        /// The margin `delta`.
        margin: f64,
    },
}

/// What a DARE solve did and how its answer was checked.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DareReport {
    /// Method of the returned solution.
    pub method: DareMethod,
    /// SDA doubling steps (0 for the Schur method).
    pub iterations: usize,
    /// Newton steps after the SDA or Schur method.
    pub refinement_steps: usize,
    /// Relative residual of the equation as given (module docs).
    pub residual: f64,
    /// Relative asymmetry of X before the final symmetrisation.
    pub asymmetry: f64,
    /// How `E^-1 (A - B K)` was shown to be Schur stable.
    pub stability: DiscreteStability,
    /// Reciprocal 1-norm condition number of `E` (`None`: no `E`).
    pub e_rcond: Option<f64>,
}

/// A verified stabilising DARE solution.
#[derive(Clone, Debug)]
pub struct DareSolution<D: StateDim, M: Dim>
where
    DefaultAllocator: StateAlloc<D> + InputAlloc<D, M>,
{
    /// The stabilising solution X (symmetric).
    pub X: Mat<D>,
    /// The gain `K = (R + B' X B)^-1 (B' X A + S')` (m x n), `u = -K x`.
    pub K: OMatrix<f64, M, D>,
    /// How it was obtained and checked.
    pub report: DareReport,
}

/// DARE solver with its scratch (the DARE counterpart of
/// [`crate::CareSolver`]). For fixed sizes a solve by the SDA allocates
/// nothing; the symplectic Schur method's buffers are allocated in `new`.
#[derive(Clone, Debug)]
pub struct DareSolver<D: StateDim, M: Dim>
where
    DefaultAllocator: StateAlloc<D> + InputAlloc<D, M>,
{
    settings: Settings,
    n: usize,
    m: usize,
    sda: SdaWork<D>,
    hewer: HewerWork<D>,
    sym: SymplecticWork,
    /// The candidate, the best answer so far, and the SDA's answer while
    /// the Schur method is tried.
    Y: Mat<D>,
    best: Mat<D>,
    kept: Mat<D>,
    scratch: Mat<D>,
    /// `B~ K` and `X = E^-T Y E^-1` (scratch of the certificate before).
    bk: Mat<D>,
    X: Mat<D>,
    /// `R K` (`m x n`) of the certificate.
    rk: OMatrix<f64, M, D>,
    terms: DareTerms<D, M>,
    /// The doubling of independent subsystems (`decoupling.rs`).
    split: Blocks<SubSda>,
    /// LU pivots of `R + B'XB` for the residual with E.
    piv: Vec<usize>,
}

/// The doubling of one independent subsystem of the standard form.
#[derive(Clone, Debug)]
struct SubSda {
    sda: SdaWork<Dyn>,
    f: DMatrix<f64>,
    g: DMatrix<f64>,
    h: DMatrix<f64>,
    y: DMatrix<f64>,
}

impl SubSda {
    fn new(k: usize) -> Self {
        let z = DMatrix::zeros(k, k);
        Self {
            sda: SdaWork::new(k),
            f: z.clone(),
            g: z.clone(),
            h: z.clone(),
            y: z,
        }
    }
}

impl<D: StateDim, M: Dim> DareSolver<D, M>
where
    DefaultAllocator: StateAlloc<D> + InputAlloc<D, M>,
{
    /// Solver for n states and m inputs (they must equal `D`, `M` when fixed).
    pub fn new(n: usize, m: usize, settings: Settings) -> Result<Self> {
        settings.validate()?;
        for (name, fixed, v) in [
            ("DareSolver states", D::try_to_usize(), n),
            ("DareSolver inputs", M::try_to_usize(), m),
        ] {
            if let Some(f) = fixed {
                if f != v {
                    return Err(SdreError::DimensionMismatch {
                        name,
                        expected: (f, f),
                        found: (v, v),
                    });
                }
            }
        }
        let d = D::from_usize(n);
        let z = Mat::<D>::zeros_generic(d, d);
        Ok(Self {
            settings,
            n,
            m,
            sda: SdaWork::new(n),
            hewer: HewerWork::new(n)?,
            sym: SymplecticWork::new(n, m),
            Y: z.clone(),
            best: z.clone(),
            kept: z.clone(),
            scratch: z.clone(),
            bk: z.clone(),
            X: z,
            rk: OMatrix::<f64, M, D>::zeros_generic(M::from_usize(m), d),
            terms: DareTerms::new(n, m),
            split: Blocks::new(n),
            piv: vec![0; m],
        })
    }

    /// The settings in force.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// Solve (cold): SDA when `R > 0`, else (or when the SDA's answer fails
    /// the checks) the symplectic Schur method; Newton-refined and verified.
    pub fn solve(&mut self, p: &DareProblem<D, M>) -> Result<DareSolution<D, M>> {
        let report = self.solve_cold_inner(p)?;
        Ok(self.solution(report))
    }

    /// As [`Self::solve`], with `X` and the gain `K` written into the given
    /// matrices (`n x n`, `m x n`, checked); without `E` this allocates
    /// nothing after the first solve for any dimension.
    pub fn solve_into(
        &mut self,
        p: &DareProblem<D, M>,
        X: &mut Mat<D>,
        K: &mut OMatrix<f64, M, D>,
    ) -> Result<DareReport> {
        self.check_outputs(X, K)?;
        let report = self.solve_cold_inner(p)?;
        X.copy_from(&self.X);
        K.copy_from(&self.terms.K);
        Ok(report)
    }

    /// Solve warm from `X0`, the solution of a nearby problem (the last
    /// control step's): Newton (Hewer) steps from `X0`, verified like a cold
    /// answer. When `X0`'s gain does not stabilise the new pair, the steps
    /// fail, or the answer fails the checks or lies near the unit circle,
    /// the cold [`Self::solve`] answers instead. Without `E` this allocates
    /// nothing for fixed sizes (a problem with `E` is solved cold).
    pub fn solve_from(&mut self, p: &DareProblem<D, M>, X0: &Mat<D>) -> Result<DareSolution<D, M>> {
        check_shape("X0", X0, self.n, self.n)?;
        check_finite("X0", X0)?;
        self.Y.copy_from(X0);
        let report = self.solve_warm_inner(p)?;
        Ok(self.solution(report))
    }

    /// As [`Self::solve_from`] with the warm start in `X` on entry and the
    /// solution in `X` on return, its gain in `K` (`n x n`, `m x n`,
    /// checked): the call of a control loop that keeps its last solution.
    /// Without `E` this allocates nothing after the first solve for any
    /// dimension.
    pub fn solve_warm_into(
        &mut self,
        p: &DareProblem<D, M>,
        X: &mut Mat<D>,
        K: &mut OMatrix<f64, M, D>,
    ) -> Result<DareReport> {
        self.check_outputs(X, K)?;
        check_finite("X0", X)?;
        self.Y.copy_from(X);
        let report = self.solve_warm_inner(p)?;
        X.copy_from(&self.X);
        K.copy_from(&self.terms.K);
        Ok(report)
    }

    fn check_outputs(&self, X: &Mat<D>, K: &OMatrix<f64, M, D>) -> Result<()> {
        check_shape("X", X, self.n, self.n)?;
        check_shape("K", K, self.m, self.n)
    }

    fn check_problem(&self, p: &DareProblem<D, M>) -> Result<()> {
        if p.n() != self.n || p.m() != self.m {
            return Err(SdreError::DimensionMismatch {
                name: "DARE problem",
                expected: (self.n, self.m),
                found: (p.n(), p.m()),
            });
        }
        Ok(())
    }

    /// The latest answer (`self.X`, `self.terms.K`) as an owned solution.
    fn solution(&self, report: DareReport) -> DareSolution<D, M> {
        DareSolution {
            X: self.X.clone(),
            K: self.terms.K.clone(),
            report,
        }
    }

    /// The cold solve into `self.X` and `self.terms.K`.
    fn solve_cold_inner(&mut self, p: &DareProblem<D, M>) -> Result<DareReport> {
        self.check_problem(p)?;
        let report = self.run(p)?;
        // X = E^-T Y E^-1 (Y itself without E); K from the reduced terms.
        match &p.Einv {
            Some((Ei, _)) => {
                self.X = Ei.transpose() * &self.best * Ei;
                symmetrize(&mut self.X);
            }
            None => self.X.copy_from(&self.best),
        }
        Ok(report)
    }

    /// The warm solve from the start in `self.Y` into `self.X` and
    /// `self.terms.K` (the cold solve when the warm one fails).
    fn solve_warm_inner(&mut self, p: &DareProblem<D, M>) -> Result<DareReport> {
        self.check_problem(p)?;
        if self.n == 0 || p.Einv.is_some() {
            return self.solve_cold_inner(p);
        }
        symmetrize(&mut self.Y);
        let d = p.reduced();
        match self.refine_and_verify(p, &d, 0.0, DareMethod::Newton, 0) {
            Ok(report) if !matches!(report.stability, DiscreteStability::NearUnitCircle { .. }) => {
                self.X.copy_from(&self.best);
                Ok(report)
            }
            _ => self.solve_cold_inner(p),
        }
    }

    fn run(&mut self, p: &DareProblem<D, M>) -> Result<DareReport> {
        let e_rcond = p.Einv.as_ref().map(|(_, r)| *r);
        if self.n == 0 {
            return Ok(DareReport {
                method: DareMethod::Sda,
                iterations: 0,
                refinement_steps: 0,
                residual: 0.0,
                asymmetry: 0.0,
                stability: DiscreteStability::Stein,
                e_rcond,
            });
        }
        let st = self.settings;
        let d = p.reduced();
        // SDA on the standard form.
        let mut sda_result: Option<Result<DareReport>> = None;
        if let Some(std) = p.standard() {
            let r = self.double(std).and_then(|iters| {
                let asym = asymmetry(&self.Y);
                symmetrize(&mut self.Y);
                for i in 0..self.n {
                    self.Y[(i, i)] += std.shift;
                }
                self.refine_and_verify(p, &d, asym, DareMethod::Sda, iters)
            });
            match r {
                Ok(rep) if !matches!(rep.stability, DiscreteStability::NearUnitCircle { .. }) => {
                    return Ok(rep)
                }
                other => sda_result = Some(other),
            }
        }
        // Symplectic Schur method; near the circle the lower residual wins.
        let sda_ok = matches!(sda_result, Some(Ok(_)));
        if sda_ok {
            self.kept.copy_from(&self.best);
        }
        let schur = dare_schur(&d, st.axis_margin, &mut self.sym, &mut self.Y)
            .and_then(|()| self.refine_and_verify(p, &d, 0.0, DareMethod::Schur, 0));
        match (sda_result, schur) {
            (Some(Ok(a)), Ok(b)) if a.residual <= b.residual => {
                self.restore(&d)?;
                Ok(a)
            }
            (Some(Ok(a)), Err(_)) => {
                self.restore(&d)?;
                Ok(a)
            }
            (_, Ok(b)) => Ok(b),
            (sda, Err(schur_err)) => {
                // The pair whose modes decide (the shifted form's H is not Q's).
                let (A, S, Q) = match p.standard() {
                    Some(std) if std.shift == 0.0 => (&std.F, &std.G, &std.H),
                    _ => {
                        self.scratch = &p.Br * p.Br.transpose();
                        (&p.Ar, &self.scratch, &p.Q)
                    }
                };
                if let Some(reason) = diagnose_discrete(A, S, Q) {
                    return Err(reason);
                }
                match sda {
                    Some(Err(e @ SdreError::ResidualTooLarge { residual: a, .. })) if matches!(schur_err, SdreError::ResidualTooLarge { residual: b, .. } if a < b) => {
                        Err(e)
                    }
                    _ => Err(schur_err),
                }
            }
        }
    }

    /// The SDA on the standard form into `Y` (for `Y - shift I`); the
    /// doubling steps (the most over independent subsystems). When `F`,
    /// `G` and `H` are block diagonal after a permutation of the states
    /// (the Scout's two arms), each block doubles on its own: the same
    /// iterates at a quarter of the cost for two equal halves.
    fn double(&mut self, std: &Standard<D>) -> Result<usize> {
        let st = self.settings;
        if self.n > 1 {
            let mats = [std.F.as_slice(), std.G.as_slice(), std.H.as_slice()];
            let several = self.split.split(
                &mats,
                |s: &SubSda| s.y.nrows(),
                |k| Ok::<_, SdreError>(SubSda::new(k)),
            )?;
            if several {
                let mut iters = 0;
                for c in 0..self.split.count() {
                    let (part, sub) = self.split.block_mut(c);
                    part.gather(c, mats[0], sub.f.as_mut_slice());
                    part.gather(c, mats[1], sub.g.as_mut_slice());
                    part.gather(c, mats[2], sub.h.as_mut_slice());
                    start_discrete::<Dyn>(&sub.f, &sub.g, &sub.h, &mut sub.sda);
                    let (k, _) = doubling::<Dyn>(
                        st.max_sda_iterations,
                        st.sda_tol,
                        &mut sub.sda,
                        &mut sub.y,
                    )?;
                    iters = iters.max(k);
                }
                for x in self.Y.iter_mut() {
                    *x = 0.0;
                }
                for c in 0..self.split.count() {
                    self.split.part.scatter(
                        c,
                        self.split.block(c).y.as_slice(),
                        self.Y.as_mut_slice(),
                    );
                }
                return Ok(iters);
            }
        }
        start_discrete(&std.F, &std.G, &std.H, &mut self.sda);
        let (iters, _) = doubling(
            st.max_sda_iterations,
            st.sda_tol,
            &mut self.sda,
            &mut self.Y,
        )?;
        Ok(iters)
    }

    /// Put the SDA's answer (in `kept`) back as the best, with its terms.
    fn restore(&mut self, d: &DareData<'_, D, M>) -> Result<()> {
        self.best.copy_from(&self.kept);
        dare_residual_into(d, &self.best, &mut self.terms)?;
        Ok(())
    }

    /// Newton refinement of the candidate `Y` (when its residual is above
    /// `newton_tol`), then the checks; the result becomes `best` (and its
    /// gain `terms.K`).
    fn refine_and_verify(
        &mut self,
        p: &DareProblem<D, M>,
        d: &DareData<'_, D, M>,
        asym: f64,
        method: DareMethod,
        iterations: usize,
    ) -> Result<DareReport> {
        let st = self.settings;
        let mut steps = 0;
        let (r0, s0) = dare_residual_into(d, &self.Y, &mut self.terms)?;
        let mut known = (r0, s0);
        // The Schur method's answer (through a Cayley transform, which
        // costs digits that QZ would keep) is always polished: at least
        // one Newton step, kept when it lowers the residual.
        let tol = match method {
            DareMethod::Sda | DareMethod::Newton => st.newton_tol,
            DareMethod::Schur => 0.0,
        };
        if r0 > tol && st.refine_steps > 0 {
            let out = hewer(
                d,
                &mut self.Y,
                r0,
                s0,
                &mut self.terms,
                st.refine_steps,
                tol,
                &mut self.hewer,
            );
            match out {
                Ok(out) => {
                    steps = out.iterations;
                    known = (out.residual, out.scale);
                }
                // Y unchanged; its terms again.
                Err(_) => known = dare_residual_into(d, &self.Y, &mut self.terms)?,
            }
        }
        let report = self.verify(p, d, known, asym, (method, iterations, steps))?;
        self.best.copy_from(&self.Y);
        Ok(report)
    }

    /// Residual of the equation as given, symmetry, certificate of `Y`,
    /// whose terms are in `self.terms` with the reduced residual and its
    /// scale `known`. `how`: method, doubling steps, Newton steps.
    fn verify(
        &mut self,
        p: &DareProblem<D, M>,
        d: &DareData<'_, D, M>,
        known: (f64, f64),
        asym: f64,
        how: (DareMethod, usize, usize),
    ) -> Result<DareReport> {
        let st = self.settings;
        let (method, iterations, refinement_steps) = how;
        let (reduced, scale) = known;
        let residual = match &p.Einv {
            None => reduced,
            Some((Ei, _)) => {
                self.X = Ei.transpose() * &self.Y * Ei;
                general_residual(p, &self.X, &mut self.piv)
            }
        };
        if residual.is_nan() || residual > st.residual_tol {
            return Err(SdreError::ResidualTooLarge {
                residual,
                tol: st.residual_tol,
            });
        }
        if asym > 1e-8 {
            return Err(SdreError::NotSymmetric {
                name: "X (solver output)",
                asymmetry: asym,
            });
        }
        let stability = self.certify(d, scale)?;
        Ok(DareReport {
            method,
            iterations,
            refinement_steps,
            residual,
            asymmetry: asym,
            stability,
            e_rcond: p.Einv.as_ref().map(|(_, r)| *r),
        })
    }

    /// Schur stability of `A_cl = A~ - B~ K` with the margin (see
    /// [`DiscreteStability`]); `terms` hold `Y`'s residual and gain.
    fn certify(&mut self, d: &DareData<'_, D, M>, scale: f64) -> Result<DiscreteStability> {
        let n = self.n;
        let K = &self.terms.K;
        mul_bk(d.B, K, &mut self.bk);
        let margin = circle_margin(self.settings.axis_margin, fro(self.bk.as_slice()));
        // W = Q + K'RK - S K - K'S' - res, in `X` (scratch), from K.
        if is_dynamic::<D>() {
            product_into(&mut self.rk, mat_ref(d.R), mat_ref(K));
            product_into(&mut self.X, mat_ref(K).transpose(), mat_ref(&self.rk));
        } else {
            d.R.mul_to(K, &mut self.rk);
            K.tr_mul_to(&self.rk, &mut self.X);
        }
        if let Some(S) = d.S {
            mul_bk(S, K, &mut self.scratch);
            for j in 0..n {
                for i in 0..n {
                    self.X[(i, j)] = self.X[(i, j)] - self.scratch[(i, j)] - self.scratch[(j, i)];
                }
            }
        }
        self.X += d.Q;
        self.X -= &self.terms.res;
        let W = &self.X;
        self.scratch.copy_from(&self.Y);
        if cholesky_in_place(self.scratch.as_mut_slice(), n) {
            let shrink = 1.0 - (1.0 - margin) * (1.0 - margin);
            let rounding = 64.0 * f64::EPSILON * scale;
            for j in 0..n {
                for i in 0..n {
                    self.scratch[(i, j)] = W[(i, j)] - shrink * self.Y[(i, j)];
                }
                self.scratch[(j, j)] -= rounding;
            }
            symmetrize(&mut self.scratch);
            if cholesky_in_place(self.scratch.as_mut_slice(), n) {
                return Ok(DiscreteStability::Stein);
            }
        }
        for (a, (x, b)) in self
            .scratch
            .as_mut_slice()
            .iter_mut()
            .zip(d.A.as_slice().iter().zip(self.bk.as_slice()))
        {
            *a = x - b;
        }
        certify_eigenvalues(&self.scratch, margin)
    }
}

/// The margin `delta` of [`DiscreteStability`] for `||B~ K||_F = bk`
/// (0 when `axis_margin` is 0).
pub(crate) fn circle_margin(axis_margin: f64, bk: f64) -> f64 {
    if axis_margin == 0.0 {
        return 0.0;
    }
    axis_margin.max((0.5 * f64::EPSILON * bk).sqrt())
}

/// Certificate of `acl` from its eigenvalues with the margin `delta`.
fn certify_eigenvalues<D: StateDim>(acl: &Mat<D>, margin: f64) -> Result<DiscreteStability>
where
    DefaultAllocator: StateAlloc<D>,
{
    let n = acl.nrows();
    let (_, T) = crate::checks::schur(acl.clone(), "A - B K")?;
    let t = T.as_slice();
    let (mut rho, mut at) = (f64::NEG_INFINITY, (0.0, 0.0));
    let mut i = 0;
    while i < n {
        let size = if i + 1 < n && t[i * n + i + 1] != 0.0 {
            2
        } else {
            1
        };
        let (re, im) = crate::schur_reorder::block_eigenvalue(t, n, i, size);
        let (re, im, modulus) = if size == 2 && im == 0.0 {
            let other = t[i * n + i] + t[(i + 1) * n + i + 1] - re;
            if other.abs() > re.abs() {
                (other, 0.0, other.abs())
            } else {
                (re, 0.0, re.abs())
            }
        } else {
            (re, im, re.hypot(im))
        };
        if modulus > rho || modulus.is_nan() {
            rho = modulus;
            at = (re, im);
        }
        i += size;
    }
    if rho < 1.0 - margin {
        Ok(DiscreteStability::Eigenvalues {
            spectral_radius: rho,
        })
    } else if rho < 1.0 {
        Ok(DiscreteStability::NearUnitCircle {
            re: at.0,
            im: at.1,
            modulus: rho,
            margin,
        })
    } else {
        Err(SdreError::ClosedLoopNotSchurStable {
            spectral_radius: rho,
        })
    }
}

/// Relative residual of `X` in the equation as given (with `E` and `S`;
/// module docs), or infinity when `R + B' X B` is singular.
fn general_residual<D: StateDim, M: Dim>(
    p: &DareProblem<D, M>,
    X: &Mat<D>,
    piv: &mut [usize],
) -> f64
where
    DefaultAllocator: StateAlloc<D> + InputAlloc<D, M>,
{
    let (A, B) = (&p.A, &p.B);
    let xa = X * A;
    let axa = A.tr_mul(&xa);
    let exe = match &p.E {
        Some(E) => E.tr_mul(&(X * E)),
        None => X.clone(),
    };
    let mut nm = B.tr_mul(&xa);
    if let Some(S) = &p.S {
        nm += S.transpose();
    }
    let mut gm = &p.R + B.tr_mul(&(X * B));
    let (m, n) = (p.m(), p.n());
    let (umin, _) = lu_factor(gm.as_mut_slice(), piv, m);
    if umin.is_nan() || umin <= 0.0 {
        return f64::INFINITY;
    }
    let mut k = nm.clone();
    lu_solve(gm.as_slice(), piv, k.as_mut_slice(), m, n);
    let quad = nm.tr_mul(&k);
    let res = &axa - &exe - &quad + &p.Q;
    let scale = (p.Q.norm() + axa.norm() + exe.norm() + quad.norm()).max(1e-300);
    let r = res.norm() / scale;
    if r.is_nan() {
        f64::INFINITY
    } else {
        r
    }
}

/// Relative residual of `X` in the DARE as given (module docs): the
/// measure [`DareSolver`] checks. Checks shapes and finiteness of `X`.
pub fn dare_residual<D: StateDim, M: Dim>(p: &DareProblem<D, M>, X: &Mat<D>) -> Result<f64>
where
    DefaultAllocator: StateAlloc<D> + InputAlloc<D, M>,
{
    let n = p.n();
    check_shape("X", X, n, n)?;
    check_finite("X", X)?;
    if n == 0 {
        return Ok(0.0);
    }
    Ok(general_residual(p, X, &mut vec![0; p.m()]))
}

/// One-shot DARE `A' X A - X - A' X B (R + B' X B)^-1 B' X A + Q = 0`:
/// the stabilising solution, verified, with [`Settings::one_shot`].
pub fn dare<D: StateDim, M: Dim>(
    A: &Mat<D>,
    B: &OMatrix<f64, D, M>,
    Q: &Mat<D>,
    R: &OMatrix<f64, M, M>,
) -> Result<DareSolution<D, M>>
where
    DefaultAllocator: StateAlloc<D> + InputAlloc<D, M>,
{
    dare_general(A, B, Q, R, None, None)
}

/// One-shot general DARE (module docs) with the descriptor `E` and the
/// cross term `S`, with [`Settings::one_shot`].
pub fn dare_general<D: StateDim, M: Dim>(
    A: &Mat<D>,
    B: &OMatrix<f64, D, M>,
    Q: &Mat<D>,
    R: &OMatrix<f64, M, M>,
    E: Option<&Mat<D>>,
    S: Option<&OMatrix<f64, D, M>>,
) -> Result<DareSolution<D, M>>
where
    DefaultAllocator: StateAlloc<D> + InputAlloc<D, M>,
{
    let p = DareProblem::general(A, B, Q, R, E, S)?;
    DareSolver::new(p.n(), p.m(), Settings::one_shot())?.solve(&p)
}
