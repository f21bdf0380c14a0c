//! The stabilising CARE solution (eq. 6) from the ordered real Schur form of
//! the Hamiltonian (Laub, IEEE TAC 24(6), 1979): the reference method of
//! [`crate::CareSolver`], used when the SDA does not give a verified answer
//! (an indefinite `Q`, a maximal solution that is not the stabilising one,
//! no convergence).
//!
//! ```text
//! H = [[A, -S], [-Q, -A']] = U T U',   T quasi-triangular, reordered so
//! that its n stable eigenvalues lead;  [U11; U21] = U[:, 0..n],
//! K = U21 U11^-1.
//! ```
//!
//! The columns `[U11; U21]` span the stable invariant subspace of `H`; it is
//! the graph of the stabilising solution whenever one exists (`H` has no
//! eigenvalue on the imaginary axis and `(A, S)` is stabilisable), for any
//! symmetric `Q`. Before the Schur form, `H` is scaled by the symplectic
//! diagonal similarity `diag(D, D^-1)` (the state scaling `x = D x~`), which
//! keeps the Hamiltonian structure and balances badly scaled problems; the
//! solution is scaled back, `K = D^-1 K~ D^-1`. The Schur form comes from
//! `schur.rs`, the reordering from `schur_reorder.rs`. The caller refines
//! the answer by Newton-Kleinman and verifies it.
//!
//! Every buffer (2n x 2n) is allocated when the solver is built.

#![allow(non_snake_case)]

use crate::dims::{Mat, StateAlloc, StateDim};
use crate::error::{Result, SdreError};
use crate::lu::{lu_factor, lu_solve};
use crate::schur::real_schur;
use crate::schur_reorder::{block_eigenvalue, reorder_schur};
use nalgebra::DefaultAllocator;

/// Scratch of the Hamiltonian Schur method (owned by [`crate::CareSolver`]).
#[derive(Clone, Debug)]
pub(crate) struct HamiltonianWork {
    h: Vec<f64>,
    u: Vec<f64>,
    lu: Vec<f64>,
    rhs: Vec<f64>,
    piv: Vec<usize>,
    d: Vec<f64>,
}

impl HamiltonianWork {
    pub(crate) fn new(n: usize) -> Self {
        Self {
            h: vec![0.0; 4 * n * n],
            u: vec![0.0; 4 * n * n],
            lu: vec![0.0; n * n],
            rhs: vec![0.0; n * n],
            piv: vec![0; n],
            d: vec![1.0; n],
        }
    }
}

/// Symplectic balancing: `d_i` (powers of 2) such that row and column `i`
/// and `n + i` of the scaled `H` have comparable norms (a few sweeps of
/// Osborne's iteration restricted to `diag(D, D^-1)`).
fn balance<D: StateDim>(A: &Mat<D>, S: &Mat<D>, Q: &Mat<D>, d: &mut [f64])
where
    DefaultAllocator: StateAlloc<D>,
{
    let n = A.nrows();
    d.iter_mut().for_each(|x| *x = 1.0);
    for _sweep in 0..10 {
        let mut changed = false;
        for i in 0..n {
            // Scaled entries: A~ = D^-1 A D, S~ = D^-1 S D^-1, Q~ = D Q D.
            // Off-diagonal mass of row/column i of H~ that scales with d_i^2
            // (Q, A' columns) against the mass that scales with d_i^-2 (S, A).
            let mut grow = 0.0; // terms multiplied by d_i when d_i grows
            let mut shrink = 0.0;
            for j in 0..n {
                if j != i {
                    let a_ij = (A[(i, j)] * d[j] / d[i]).abs();
                    let a_ji = (A[(j, i)] * d[i] / d[j]).abs();
                    shrink += a_ij; // row i of A~ ~ 1/d_i
                    grow += a_ji; // column i of A~ ~ d_i
                }
                grow += (Q[(i, j)] * d[i] * d[j]).abs();
                shrink += (S[(i, j)] / (d[i] * d[j])).abs();
            }
            if grow == 0.0 || shrink == 0.0 || !(grow.is_finite() && shrink.is_finite()) {
                continue;
            }
            // Choose f = 2^k with grow f ~ shrink / f.
            let mut f = 1.0;
            let ratio = shrink / grow;
            while ratio > 4.0 * f * f && f < 1e150 {
                f *= 2.0;
            }
            while ratio < 0.25 * f * f && f > 1e-150 {
                f *= 0.5;
            }
            if f != 1.0 {
                d[i] *= f;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
}

/// The stabilising solution into `K` (symmetrised) by the ordered Schur
/// method. Errors: `SchurFailed`, `NearImaginaryAxis` (not `n` computed
/// eigenvalues of `H` with negative real part: the Hamiltonian has
/// eigenvalues at the imaginary axis; the error names the one nearest it,
/// with `axis_margin * rho(H)`), `IllConditioned` (`U11` singular). An
/// eigenvalue near the axis that still falls on its side is no error here:
/// the caller's certificate flags the answer.
pub(crate) fn care_schur<D: StateDim>(
    A: &Mat<D>,
    S: &Mat<D>,
    Q: &Mat<D>,
    axis_margin: f64,
    w: &mut HamiltonianWork,
    K: &mut Mat<D>,
) -> Result<()>
where
    DefaultAllocator: StateAlloc<D>,
{
    let n = A.nrows();
    let nn = 2 * n;
    balance(A, S, Q, &mut w.d);
    let d = &w.d;
    for j in 0..n {
        for i in 0..n {
            w.h[j * nn + i] = A[(i, j)] * d[j] / d[i];
            w.h[(n + j) * nn + i] = -S[(i, j)] / (d[i] * d[j]);
            w.h[j * nn + n + i] = -Q[(i, j)] * d[i] * d[j];
            w.h[(n + j) * nn + n + i] = -A[(j, i)] * d[i] / d[j];
        }
    }
    if !w.h.iter().all(|x| x.is_finite()) {
        return Err(SdreError::NonFinite {
            name: "Hamiltonian",
        });
    }
    if !real_schur(&mut w.h, &mut w.u, nn) {
        return Err(SdreError::SchurFailed {
            what: "the Hamiltonian",
        });
    }
    // The eigenvalue nearest the axis, relative to the spectral radius.
    let mut rho = 0.0f64;
    let mut nearest = (f64::INFINITY, 0.0);
    let mut i = 0;
    while i < nn {
        let size = if i + 1 < nn && w.h[i * nn + i + 1] != 0.0 {
            2
        } else {
            1
        };
        let (re, im) = block_eigenvalue(&w.h, nn, i, size);
        rho = rho.max(re.hypot(im));
        if re.abs() < nearest.0.abs() {
            nearest = (re, im);
        }
        i += size;
    }
    let margin = axis_margin * rho;
    let stable =
        reorder_schur(&mut w.h, &mut w.u, nn, |re, _| re < 0.0).ok_or(SdreError::SchurFailed {
            what: "the reordering of the Hamiltonian's Schur form",
        })?;
    if stable != n {
        return Err(SdreError::NearImaginaryAxis {
            re: nearest.0,
            im: nearest.1,
            margin,
        });
    }
    // K~ U11 = U21  <=>  U11' K~ = U21' (K~ symmetric).
    for j in 0..n {
        for i in 0..n {
            w.lu[j * n + i] = w.u[i * nn + j]; // U11'
            w.rhs[j * n + i] = w.u[i * nn + n + j]; // U21'
        }
    }
    let (umin, umax) = lu_factor(&mut w.lu, &mut w.piv, n);
    let rcond = if umax > 0.0 { umin / umax } else { 0.0 };
    if rcond.is_nan() || rcond < 1e3 * f64::EPSILON {
        return Err(SdreError::IllConditioned {
            what: "U11 (stable Schur vectors of the Hamiltonian)",
            rcond,
        });
    }
    lu_solve(&w.lu, &w.piv, &mut w.rhs, n, n);
    for j in 0..n {
        for i in 0..n {
            let v = 0.5 * (w.rhs[j * n + i] + w.rhs[i * n + j]) / (d[i] * d[j]);
            K[(i, j)] = v;
        }
    }
    if !K.iter().all(|x| x.is_finite()) {
        return Err(SdreError::IllConditioned {
            what: "U11 (stable Schur vectors of the Hamiltonian)",
            rcond,
        });
    }
    Ok(())
}
