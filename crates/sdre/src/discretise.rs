//! Exact zero-order-hold discretisation of `x_dot = A x + B u` over one
//! sampling period `dt`: with `u` held constant over the period,
//!
//! ```text
//! x+ = A_d x + B_d u,   A_d = e^{A dt},   B_d = int_0^dt e^{A s} ds B,
//! exp([[A, B], [0, 0]] dt) = [[A_d, B_d], [0, I]]
//! ```
//!
//! (Van Loan 1978), one `(n + m) x (n + m)` exponential ([`crate::Expm`],
//! exact for a singular `A`, where the closed form `A^-1 (A_d - I) B`
//! is not). This is the SDC pair of a discrete-time SDRE design: its DARE
//! gain ([`crate::DareSolver`]) is stable at the loop's rate by
//! construction.

#![allow(non_snake_case)]

use crate::checks::{check_finite, check_shape};
use crate::dims::{InputAlloc, Mat, StateAlloc, StateDim};
use crate::error::{Result, SdreError};
use crate::expm::Expm;
use nalgebra::{DMatrix, DefaultAllocator, Dim, Dyn, OMatrix};

/// Zero-order-hold discretisation workspace for `n` states and `m`
/// inputs: the block matrix and its exponential are allocated once, in
/// [`Self::new`].
#[derive(Clone, Debug)]
pub struct Zoh {
    n: usize,
    m: usize,
    expm: Expm<Dyn>,
    block: DMatrix<f64>,
    out: DMatrix<f64>,
}

impl Zoh {
    /// Workspace for `n` states and `m` inputs.
    pub fn new(n: usize, m: usize) -> Self {
        let k = n + m;
        Self {
            n,
            m,
            expm: Expm::<Dyn>::new(k),
            block: DMatrix::zeros(k, k),
            out: DMatrix::zeros(k, k),
        }
    }

    /// `A_d`, `B_d` of the module docs into `Ad`, `Bd`. `dt` must be finite
    /// and positive (`InvalidSamplePeriod`).
    pub fn discretise<D: StateDim, M: Dim>(
        &mut self,
        A: &Mat<D>,
        B: &OMatrix<f64, D, M>,
        dt: f64,
        Ad: &mut Mat<D>,
        Bd: &mut OMatrix<f64, D, M>,
    ) -> Result<()>
    where
        DefaultAllocator: StateAlloc<D> + InputAlloc<D, M>,
    {
        let (n, m) = (self.n, self.m);
        check_shape("A", A, n, n)?;
        check_shape("B", B, n, m)?;
        check_shape("Ad", Ad, n, n)?;
        check_shape("Bd", Bd, n, m)?;
        check_finite("A", A)?;
        check_finite("B", B)?;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(SdreError::InvalidSamplePeriod { dt });
        }
        self.block.fill(0.0);
        for j in 0..n {
            for i in 0..n {
                self.block[(i, j)] = A[(i, j)];
            }
        }
        for j in 0..m {
            for i in 0..n {
                self.block[(i, n + j)] = B[(i, j)];
            }
        }
        self.expm.compute(&self.block, dt, &mut self.out)?;
        for j in 0..n {
            for i in 0..n {
                Ad[(i, j)] = self.out[(i, j)];
            }
        }
        for j in 0..m {
            for i in 0..n {
                Bd[(i, j)] = self.out[(i, n + j)];
            }
        }
        Ok(())
    }
}

/// One-shot [`Zoh::discretise`]: `(A_d, B_d)`.
pub fn discretise_zoh<D: StateDim, M: Dim>(
    A: &Mat<D>,
    B: &OMatrix<f64, D, M>,
    dt: f64,
) -> Result<(Mat<D>, OMatrix<f64, D, M>)>
where
    DefaultAllocator: StateAlloc<D> + InputAlloc<D, M>,
{
    let (n, m) = (A.nrows(), B.ncols());
    let mut Ad = A.clone();
    let mut Bd = B.clone();
    Zoh::new(n, m).discretise(A, B, dt, &mut Ad, &mut Bd)?;
    Ok((Ad, Bd))
}
