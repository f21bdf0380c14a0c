//! The validated Riccati data `(A, S, Q)` of eq. (6), with `S = B R^-1 B'`
//! positive semidefinite and `Q` symmetric.

#![allow(non_snake_case)]

use crate::blas1::symmetrize;
use crate::checks::{check_finite, check_shape, check_symmetric, is_psd, is_psd_symmetrised};
use crate::dims::{InputAlloc, Mat, StateAlloc, StateDim};
use crate::error::{Result, SdreError};
use nalgebra::{Cholesky, DefaultAllocator, Dim, OMatrix};

/// Validated data of the CARE `A'K + KA - K S K + Q = 0` (eq. 6) with
/// `S = B R^-1 B'` (the `B R^-1 B'` of eqs. 5-11).
///
/// Construction checks, in this order: shapes, finiteness, symmetry of Q and
/// R (relative asymmetry at most [`crate::checks::SYMMETRY_TOL`]; the stored
/// matrices are then symmetrised), R positive definite (Cholesky). Q may be
/// any symmetric matrix (indefinite too): the solvers look for the
/// stabilising solution, which exists for an indefinite Q as long as the
/// Hamiltonian has no eigenvalue on the imaginary axis; the controllers of
/// eq. (4) check their own Q for positive semidefiniteness. Stabilisability and detectability are not pre-checked (an
/// eigenvalue computation per step would cost more than the solve); a solve
/// that fails names them as the reason when a PBH test confirms it.
#[derive(Clone, Debug)]
pub struct RiccatiProblem<D: StateDim>
where
    DefaultAllocator: StateAlloc<D>,
{
    pub(crate) A: Mat<D>,
    pub(crate) S: Mat<D>,
    pub(crate) Q: Mat<D>,
    /// Scratch of the PSD test of [`Self::set_pair`] for the sizes whose
    /// copy does not fit on the stack (empty otherwise).
    pub(crate) psd_work: Vec<f64>,
}

/// The scratch of the PSD test for `n` states.
pub(crate) fn psd_work(n: usize) -> Vec<f64> {
    if n * n > crate::fixed_size::LARGEST_FIXED_LEN {
        vec![0.0; n * n]
    } else {
        Vec::new()
    }
}

impl<D: StateDim> RiccatiProblem<D>
where
    DefaultAllocator: StateAlloc<D>,
{
    /// From `A (n x n)`, `B (n x m)`, `Q (n x n)`, `R (m x m)` (eqs. 2, 4).
    pub fn new<M: Dim>(
        A: &Mat<D>,
        B: &OMatrix<f64, D, M>,
        Q: &Mat<D>,
        R: &OMatrix<f64, M, M>,
    ) -> Result<Self>
    where
        DefaultAllocator: InputAlloc<D, M>,
    {
        let n = A.nrows();
        check_shape("A", A, n, n)?;
        let m = B.ncols();
        check_shape("B", B, n, m)?;
        check_shape("Q", Q, n, n)?;
        check_shape("R", R, m, m)?;
        check_finite("A", A)?;
        check_finite("B", B)?;
        check_finite("Q", Q)?;
        check_finite("R", R)?;
        check_symmetric("Q", Q)?;
        check_symmetric("R", R)?;
        let mut Rs = R.clone();
        for j in 0..m {
            for i in 0..j {
                let v = 0.5 * (Rs[(i, j)] + Rs[(j, i)]);
                Rs[(i, j)] = v;
                Rs[(j, i)] = v;
            }
        }
        let chol = Cholesky::new(Rs).ok_or(SdreError::RNotPositiveDefinite)?;
        // S = B R^-1 B' = (L^-1 B')' (L^-1 B')
        let mut LiBt = B.transpose();
        chol.l_dirty().solve_lower_triangular_mut(&mut LiBt);
        if !LiBt.iter().all(|x| x.is_finite()) {
            return Err(SdreError::RNotPositiveDefinite);
        }
        let mut S = LiBt.tr_mul(&LiBt);
        symmetrize(&mut S);
        let mut Qs = Q.clone();
        symmetrize(&mut Qs);
        Ok(Self {
            psd_work: psd_work(A.nrows()),
            A: A.clone(),
            S,
            Q: Qs,
        })
    }

    /// From `A`, `S = B R^-1 B'` (symmetric positive semidefinite) and `Q`
    /// (symmetric).
    pub fn from_s(A: &Mat<D>, S: &Mat<D>, Q: &Mat<D>) -> Result<Self> {
        let n = A.nrows();
        check_shape("A", A, n, n)?;
        check_shape("S", S, n, n)?;
        check_shape("Q", Q, n, n)?;
        check_finite("A", A)?;
        check_finite("S", S)?;
        check_finite("Q", Q)?;
        check_symmetric("S", S)?;
        check_symmetric("Q", Q)?;
        let mut Ss = S.clone();
        symmetrize(&mut Ss);
        let mut Qs = Q.clone();
        symmetrize(&mut Qs);
        if !is_psd(&Ss) {
            return Err(SdreError::SNotPositiveSemidefinite);
        }
        Ok(Self {
            psd_work: psd_work(A.nrows()),
            A: A.clone(),
            S: Ss,
            Q: Qs,
        })
    }

    /// Replace `A` (the state-dependent part in an SDRE loop), keeping S and Q.
    /// Checks shape and finiteness only.
    pub fn set_a(&mut self, A: &Mat<D>) -> Result<()> {
        let n = self.A.nrows();
        check_shape("A", A, n, n)?;
        check_finite("A", A)?;
        self.A.copy_from(A);
        Ok(())
    }

    /// Replace `A` and `S = B R^-1 B'` in place, keeping Q: the cheap update
    /// of an SDRE control loop, where a new SDC pair arrives every step.
    ///
    /// Checks shapes, finiteness and symmetry of S (the stored S is then
    /// symmetrised), and positive semidefiniteness of S by one shifted
    /// Cholesky (the same test as [`Self::from_s`]; about 0.2 us at n = 12).
    /// No eigenvalues are computed. For `S = B R^-1 B'` with `R > 0` the PSD
    /// property holds by construction, so the test only catches a caller's
    /// mistake. On error the problem is left unchanged.
    pub fn set_pair(&mut self, A: &Mat<D>, S: &Mat<D>) -> Result<()> {
        let n = self.A.nrows();
        check_shape("A", A, n, n)?;
        check_shape("S", S, n, n)?;
        check_finite("A", A)?;
        check_finite("S", S)?;
        check_symmetric("S", S)?;
        if !is_psd_symmetrised(S, &mut self.psd_work) {
            return Err(SdreError::SNotPositiveSemidefinite);
        }
        self.A.copy_from(A);
        self.S.copy_from(S);
        symmetrize(&mut self.S);
        Ok(())
    }

    /// State dimension n.
    pub fn n(&self) -> usize {
        self.A.nrows()
    }
    /// The system matrix A.
    pub fn a(&self) -> &Mat<D> {
        &self.A
    }
    /// `S = B R^-1 B'` (symmetrised).
    pub fn s(&self) -> &Mat<D> {
        &self.S
    }
    /// The state weight Q (symmetrised).
    pub fn q(&self) -> &Mat<D> {
        &self.Q
    }
}
