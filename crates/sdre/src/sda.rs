//! Cold-start CARE solver: the structure-preserving doubling algorithm (SDA)
//! of Chu, Fan, Lin (Linear Algebra Appl. 396, 2005; see also Huang, Li, Lin,
//! "Structure-Preserving Doubling Algorithms for Nonlinear Matrix Equations",
//! SIAM 2018), for `A'K + KA - K S K + Q = 0` (eq. 6).
//!
//! A Cayley transform with shift `gamma > 0` maps the stable eigenvalues
//! `lambda` of the Hamiltonian `[[A, -S], [-Q, -A']]` to
//! `mu = (lambda + gamma) / (lambda - gamma)` inside the unit disc, and turns
//! the CARE into a discrete-time one in standard symplectic form:
//!
//! ```text
//! A_g = A - gamma I,  W_g = A_g' + Q A_g^-1 S,
//! A_0 = I + 2 gamma W_g^-T,  G_0 = 2 gamma A_g^-1 S W_g^-1,  H_0 = 2 gamma W_g^-1 Q A_g^-1
//! ```
//!
//! then doubles: with `W_k = I + G_k H_k`,
//!
//! ```text
//! A_{k+1} = A_k W_k^-1 A_k,   G_{k+1} = G_k + A_k W_k^-1 G_k A_k',
//! H_{k+1} = H_k + A_k' H_k W_k^-1 A_k   ->  K  (quadratically).
//! ```
//!
//! After k steps the error is of order `r^(2^k)`, `r = max |mu|`. So the
//! iteration count grows only with `log2(1/(1 - r))`: for the Scout's
//! closed-loop spectrum (|lambda| from about 1 to 1.2e5) and `gamma` near the
//! geometric mean of the |lambda|, `r` is about 0.994 and 13-14 doublings suffice.
//! The shift is taken as `|det H|^(1/2n)` — exactly the geometric mean of
//! the Hamiltonian's eigenvalue moduli — from one LU of the 2n x 2n Hamiltonian
//! (into a buffer owned by the workspace).
//!
//! The doubling itself ([`doubling`]) is the discrete-time algorithm: the
//! DARE in standard form starts it at `(A, G, H)` directly
//! ([`start_discrete`], `dare.rs`).
//!
//! Why SDA rather than a Hamiltonian Schur method or the sign function: it
//! works on n x n blocks only (the sign function iterates on 2n x 2n), needs
//! no eigenvalue reordering (which neither nalgebra nor faer provides), and
//! every step is an LU and five products, which the small kernels in
//! `lu.rs` and `gemm.rs` do fast at n = 12. `I + G_k H_k` is always invertible because
//! `G_k, H_k >= 0` (their product has non-negative eigenvalues).

#![allow(non_snake_case)]

use crate::blas1::{fro, mirror_lower, symmetrize};
use crate::dims::{Mat, StateAlloc, StateDim};
use crate::error::{Result, SdreError};
use crate::gemm::{gemm, gemm_lower, Accum, Op};
use crate::lu::{invert, ln_abs_det, lu_factor, lu_inverse, lu_solve};
use nalgebra::{DefaultAllocator, OVector, U1};

/// Scratch of the SDA (owned by [`crate::CareSolver`]).
#[derive(Clone, Debug)]
pub(crate) struct SdaWork<D: StateDim>
where
    DefaultAllocator: StateAlloc<D>,
{
    ak: Mat<D>,
    gk: Mat<D>,
    hk: Mat<D>,
    w: Mat<D>,
    x1: Mat<D>,
    x2: Mat<D>,
    t1: Mat<D>,
    t2: Mat<D>,
    piv: OVector<usize, D>,
    ham: Vec<f64>,
    ham_piv: Vec<usize>,
}

impl<D: StateDim> SdaWork<D>
where
    DefaultAllocator: StateAlloc<D>,
{
    pub(crate) fn new(n: usize) -> Self {
        let d = D::from_usize(n);
        let z = Mat::<D>::zeros_generic(d, d);
        Self {
            ak: z.clone(),
            gk: z.clone(),
            hk: z.clone(),
            w: z.clone(),
            x1: z.clone(),
            x2: z.clone(),
            t1: z.clone(),
            t2: z,
            piv: OVector::from_element_generic(d, U1, 0),
            ham: vec![0.0; 4 * n * n],
            ham_piv: vec![0; 2 * n],
        }
    }
}

/// Shift estimate `|det H|^(1/2n)` (geometric mean of |lambda(H)|), with a
/// fallback from the trace identity `sum lambda_i^2 = tr(A^2) + tr(S Q)` when
/// the Hamiltonian is singular.
pub(crate) fn estimate_gamma<D: StateDim>(
    A: &Mat<D>,
    S: &Mat<D>,
    Q: &Mat<D>,
    w: &mut SdaWork<D>,
) -> f64
where
    DefaultAllocator: StateAlloc<D>,
{
    let n = A.nrows();
    let nn = 2 * n;
    for j in 0..n {
        for i in 0..n {
            w.ham[j * nn + i] = A[(i, j)];
            w.ham[(n + j) * nn + i] = -S[(i, j)];
            w.ham[j * nn + n + i] = -Q[(i, j)];
            w.ham[(n + j) * nn + n + i] = -A[(j, i)];
        }
    }
    let ld = ln_abs_det(&mut w.ham, &mut w.ham_piv, nn);
    let g = (ld / nn as f64).exp();
    if g.is_finite() && g > 0.0 {
        return g;
    }
    let mut tr = 0.0;
    for i in 0..n {
        for k in 0..n {
            tr += A[(i, k)] * A[(k, i)] + S[(i, k)] * Q[(k, i)];
        }
    }
    let g = (tr.abs() / n.max(1) as f64).sqrt();
    if g.is_finite() && g > 0.0 {
        g
    } else {
        1.0
    }
}

#[allow(clippy::too_many_arguments)]
/// Run the SDA; on success `K` holds the (symmetrised) solution and the
/// number of doubling steps is returned.
pub(crate) fn sda<D: StateDim>(
    A: &Mat<D>,
    S: &Mat<D>,
    Q: &Mat<D>,
    gamma0: f64,
    max_iter: usize,
    tol: f64,
    w: &mut SdaWork<D>,
    K: &mut Mat<D>,
) -> Result<(usize, f64)>
where
    DefaultAllocator: StateAlloc<D>,
{
    let n = A.nrows();
    let piv = w.piv.as_mut_slice();
    // Initial Cayley step; retry with another shift if A - gamma I or W_g is
    // badly conditioned (gamma close to an eigenvalue).
    let mut gamma = gamma0;
    let mut ok = false;
    let mut worst = 0.0f64;
    for attempt in 0..4 {
        if attempt > 0 {
            gamma *= if attempt % 2 == 1 { 2.7 } else { 0.13 };
        }
        // t1 = A_g, x1 = A_g^-1
        w.t1.copy_from(A);
        for i in 0..n {
            w.t1[(i, i)] -= gamma;
        }
        let rc1 = invert(w.t1.as_mut_slice(), piv, w.x1.as_mut_slice(), n);
        if rc1 < 1e-14 {
            worst = rc1;
            continue;
        }
        // x2 = A_g^-1 S ; w = A_g' + Q x2
        gemm(&mut w.x2, Accum::Replace, &w.x1, Op::N, S, Op::N, 1.0);
        for j in 0..n {
            for i in 0..n {
                w.w[(i, j)] = A[(j, i)] - if i == j { gamma } else { 0.0 };
            }
        }
        gemm(&mut w.w, Accum::Add, Q, Op::N, &w.x2, Op::N, 1.0);
        // t2 = W_g^-1
        let rc2 = invert(w.w.as_mut_slice(), piv, w.t2.as_mut_slice(), n);
        if rc2 < 1e-14 {
            worst = rc2;
            continue;
        }
        // A_0 = I + 2g W^-T
        for j in 0..n {
            for i in 0..n {
                w.ak[(i, j)] = 2.0 * gamma * w.t2[(j, i)] + if i == j { 1.0 } else { 0.0 };
            }
        }
        // G_0 = 2g x2 W^-1
        gemm(
            &mut w.gk,
            Accum::Replace,
            &w.x2,
            Op::N,
            &w.t2,
            Op::N,
            2.0 * gamma,
        );
        // H_0 = 2g W^-1 (Q A_g^-1)
        gemm(&mut w.w, Accum::Replace, Q, Op::N, &w.x1, Op::N, 1.0);
        gemm(
            &mut w.hk,
            Accum::Replace,
            &w.t2,
            Op::N,
            &w.w,
            Op::N,
            2.0 * gamma,
        );
        symmetrize(&mut w.gk);
        symmetrize(&mut w.hk);
        ok = true;
        break;
    }
    if !ok {
        return Err(SdreError::IllConditioned {
            what: "Cayley transform (A - gamma I or W_gamma) of the SDA",
            rcond: worst,
        });
    }
    doubling(max_iter, tol, w, K)
}

/// Set the doubling's start to `A_0 = A`, `G_0 = G`, `H_0 = H` (symmetric,
/// `G, H >= 0` for the convergence theory): the standard symplectic form
/// `X = A' X (I + G X)^-1 A + H` of a discrete-time Riccati equation,
/// which needs no Cayley step (`dare.rs`).
pub(crate) fn start_discrete<D: StateDim>(A: &Mat<D>, G: &Mat<D>, H: &Mat<D>, w: &mut SdaWork<D>)
where
    DefaultAllocator: StateAlloc<D>,
{
    w.ak.copy_from(A);
    w.gk.copy_from(G);
    w.hk.copy_from(H);
    symmetrize(&mut w.gk);
    symmetrize(&mut w.hk);
}

/// The doubling steps from the start in `w` (`A_0, G_0, H_0`) until the
/// relative change of `H_k` is below `tol`; `K` receives `H_k` and the
/// step count and last change are returned.
pub(crate) fn doubling<D: StateDim>(
    max_iter: usize,
    tol: f64,
    w: &mut SdaWork<D>,
    K: &mut Mat<D>,
) -> Result<(usize, f64)>
where
    DefaultAllocator: StateAlloc<D>,
{
    let n = K.nrows();
    let piv = w.piv.as_mut_slice();
    let mut last_change = f64::INFINITY;
    let mut stalled = 0;
    for k in 1..=max_iter {
        // w = I + G H
        gemm(&mut w.w, Accum::Replace, &w.gk, Op::N, &w.hk, Op::N, 1.0);
        for i in 0..n {
            w.w[(i, i)] += 1.0;
        }
        let (umin, umax) = lu_factor(w.w.as_mut_slice(), piv, n);
        if umin == 0.0 || umin.is_nan() || umin / umax <= 1e-15 {
            return Err(SdreError::IllConditioned {
                what: "I + G_k H_k in the SDA",
                rcond: umin / umax,
            });
        }
        // x1 = W^-1 A_k, x2 = W^-1 G_k. At the sizes of the fixed-size
        // kernels, when W is well conditioned (pivot ratio above 1e-6): one
        // solve for W^-1 (into t2), then two products (a product runs
        // several times faster than a triangular solve with n right-hand
        // sides there). Otherwise two solves: the explicit inverse costs
        // accuracy on ill-conditioned problems (CAREX 10 with eps = 1e-7
        // lost two digits), and from `lu::BLOCKED_FROM` states faer's
        // blocked solves cost less than the inverse and its two products.
        let blocked = n >= crate::lu::BLOCKED_FROM;
        if !blocked && umin / umax > 1e-6 {
            lu_inverse(w.w.as_slice(), piv, w.t2.as_mut_slice(), n);
            gemm(&mut w.x1, Accum::Replace, &w.t2, Op::N, &w.ak, Op::N, 1.0);
            gemm(&mut w.x2, Accum::Replace, &w.t2, Op::N, &w.gk, Op::N, 1.0);
        } else {
            w.x1.copy_from(&w.ak);
            lu_solve(w.w.as_slice(), piv, w.x1.as_mut_slice(), n, n);
            w.x2.copy_from(&w.gk);
            lu_solve(w.w.as_slice(), piv, w.x2.as_mut_slice(), n, n);
        }
        // H += A' (H x1), G += (A x2) A': both updates are symmetric, so
        // the blocked sizes compute their lower triangles only.
        gemm(&mut w.t1, Accum::Replace, &w.hk, Op::N, &w.x1, Op::N, 1.0);
        if blocked {
            gemm_lower(&mut w.w, Accum::Replace, &w.ak, Op::T, &w.t1, Op::N, 1.0);
            mirror_lower(&mut w.w);
        } else {
            gemm(&mut w.w, Accum::Replace, &w.ak, Op::T, &w.t1, Op::N, 1.0);
        }
        let dh = fro(w.w.as_slice());
        w.hk += &w.w;
        gemm(&mut w.t1, Accum::Replace, &w.ak, Op::N, &w.x2, Op::N, 1.0);
        if blocked {
            gemm_lower(&mut w.gk, Accum::Add, &w.t1, Op::N, &w.ak, Op::T, 1.0);
            mirror_lower(&mut w.gk);
        } else {
            gemm(&mut w.gk, Accum::Add, &w.t1, Op::N, &w.ak, Op::T, 1.0);
        }
        // A = A x1
        gemm(&mut w.t1, Accum::Replace, &w.ak, Op::N, &w.x1, Op::N, 1.0);
        std::mem::swap(&mut w.ak, &mut w.t1);
        symmetrize(&mut w.gk);
        symmetrize(&mut w.hk);
        let hn = fro(w.hk.as_slice());
        if !hn.is_finite() {
            return Err(SdreError::NoConvergence {
                method: "SDA (iterates overflowed)",
                iterations: k,
                residual: f64::INFINITY,
            });
        }
        let change = if hn > 0.0 { dh / hn } else { dh };
        if change <= tol {
            K.copy_from(&w.hk);
            return Ok((k, change));
        }
        // Rounding floor: once the change is small and stops falling, the
        // iterate is as good as it gets (Newton refinement and the residual
        // check decide the rest).
        if change < 1e-8 && change >= 0.5 * last_change {
            stalled += 1;
            if stalled >= 2 {
                K.copy_from(&w.hk);
                return Ok((k, change));
            }
        } else {
            stalled = 0;
        }
        last_change = change;
    }
    Err(SdreError::NoConvergence {
        method: "SDA",
        iterations: max_iter,
        residual: last_change,
    })
}
