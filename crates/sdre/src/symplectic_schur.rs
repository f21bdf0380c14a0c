//! The stabilising DARE solution from the extended symplectic pencil: the
//! reference method of [`crate::DareSolver`] when the SDA does not apply
//! (`R` singular or indefinite) or gives no verified answer.
//!
//! For `A' X A - X - (A' X B + S)(R + B' X B)^-1 (B' X A + S') + Q = 0`
//! (standard form, `E` removed in `dare.rs`), the `(2n + m)`-dimensional
//! pencil of Van Dooren (1981)
//!
//! ```text
//!     [ A   0   B ]        [ I   0   0 ]
//! H = [-Q   I  -S ],   J = [ 0   A'  0 ]
//!     [ S'  0   R ]        [ 0  -B'  0 ]
//! ```
//!
//! needs no inverse of `R`. A QR factorisation of its last `m` columns
//! compresses it to the `2n x 2n` pencil `M - lambda L` (the rows of
//! `Q_r' [H, J]` below the first `m`), whose `n` eigenvalues inside the
//! unit circle span the deflating subspace `[I; X]`. Instead of the QZ
//! algorithm, the Cayley transform
//!
//! ```text
//! N = (M + L)^-1 (M - L),    mu = (lambda - 1) / (lambda + 1)
//! ```
//!
//! maps the pencil to one matrix whose eigenvalues `mu` are in the left
//! half plane exactly when `|lambda| < 1` (an infinite `lambda` goes to
//! `mu = 1`), so the ordered real Schur form of `schur.rs` and
//! `schur_reorder.rs` gives the subspace: `[U11; U21] = U[:, 0..n]`,
//! `X = U21 U11^-1`. `M + L` is singular only when `-1` is an eigenvalue
//! of the pencil, on the unit circle, where no stabilising solution
//! exists. The answer is Newton-refined on the DARE itself (`hewer.rs`) and
//! verified by the caller.
//!
//! Every buffer is allocated when the solver is built (or when the input
//! dimension changes).

#![allow(non_snake_case)]

use crate::dims::{InputAlloc, Mat, StateAlloc, StateDim};
use crate::error::{Result, SdreError};
use crate::hewer::DareData;
use crate::lu::{lu_factor, lu_solve};
use crate::schur::real_schur;
use crate::schur_reorder::{block_eigenvalue, reorder_schur};
use nalgebra::{DefaultAllocator, Dim};

/// Scratch of the symplectic Schur method (owned by [`crate::DareSolver`]).
#[derive(Clone, Debug)]
pub(crate) struct SymplecticWork {
    n: usize,
    m: usize,
    h: Vec<f64>,
    j: Vec<f64>,
    v: Vec<f64>,
    p: Vec<f64>,
    t: Vec<f64>,
    u: Vec<f64>,
    piv: Vec<usize>,
    lu: Vec<f64>,
    rhs: Vec<f64>,
}

impl SymplecticWork {
    pub(crate) fn new(n: usize, m: usize) -> Self {
        let big = 2 * n + m;
        Self {
            n,
            m,
            h: vec![0.0; big * big],
            j: vec![0.0; big * big],
            v: vec![0.0; big],
            p: vec![0.0; 4 * n * n],
            t: vec![0.0; 4 * n * n],
            u: vec![0.0; 4 * n * n],
            piv: vec![0; 2 * n],
            lu: vec![0.0; n * n],
            rhs: vec![0.0; n * n],
        }
    }
}

/// Apply the Householder reflector `I - beta v v'` (`v` of length
/// `len`, acting on rows `r0..r0 + len`) to column `c` of the
/// column-major `a` with `ld` rows.
fn reflect(a: &mut [f64], ld: usize, c: usize, r0: usize, v: &[f64], beta: f64) {
    let col = &mut a[c * ld + r0..c * ld + r0 + v.len()];
    let s: f64 = col.iter().zip(v).map(|(x, y)| x * y).sum::<f64>() * beta;
    if s != 0.0 {
        for (x, y) in col.iter_mut().zip(v) {
            *x -= s * y;
        }
    }
}

/// The stabilising solution into `X` (symmetrised). Errors:
/// `NearUnitCircle` (`M + L` singular, or not `n` eigenvalues inside the
/// unit circle: the error names the one nearest it, with
/// `axis_margin`), `SchurFailed`, `IllConditioned` (`U11` singular).
pub(crate) fn dare_schur<D: StateDim, M: Dim>(
    d: &DareData<'_, D, M>,
    axis_margin: f64,
    w: &mut SymplecticWork,
    X: &mut Mat<D>,
) -> Result<()>
where
    DefaultAllocator: StateAlloc<D> + InputAlloc<D, M>,
{
    let n = d.A.nrows();
    let m = d.B.ncols();
    if w.n != n || w.m != m {
        *w = SymplecticWork::new(n, m);
    }
    let nn = 2 * n;
    let big = nn + m;
    w.h.iter_mut().for_each(|x| *x = 0.0);
    w.j.iter_mut().for_each(|x| *x = 0.0);
    {
        let (h, j) = (&mut w.h, &mut w.j);
        let mut seth = |r: usize, c: usize, v: f64| h[c * big + r] = v;
        for c in 0..n {
            for r in 0..n {
                seth(r, c, d.A[(r, c)]);
                seth(n + r, c, -d.Q[(r, c)]);
            }
            seth(n + c, n + c, 1.0);
        }
        for c in 0..m {
            for r in 0..n {
                seth(r, nn + c, d.B[(r, c)]);
                if let Some(S) = d.S {
                    seth(n + r, nn + c, -S[(r, c)]);
                    seth(nn + c, r, S[(r, c)]);
                }
            }
            for r in 0..m {
                seth(nn + r, nn + c, d.R[(r, c)]);
            }
        }
        for c in 0..n {
            j[c * big + c] = 1.0;
            for r in 0..n {
                j[(n + c) * big + n + r] = d.A[(c, r)];
            }
            for r in 0..m {
                j[(n + c) * big + nn + r] = -d.B[(c, r)];
            }
        }
    }
    if !w.h.iter().chain(w.j.iter()).all(|x| x.is_finite()) {
        return Err(SdreError::NonFinite {
            name: "symplectic pencil",
        });
    }
    // QR of the last m columns of H: reflector k zeroes column nn + k
    // below row k; applied to every column of H and J that is kept.
    for k in 0..m {
        let c = nn + k;
        let len = big - k;
        let x = &w.h[c * big + k..c * big + big];
        let norm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm == 0.0 {
            continue;
        }
        let alpha = if x[0] > 0.0 { -norm } else { norm };
        let v = &mut w.v[..len];
        v.copy_from_slice(x);
        v[0] -= alpha;
        let vv: f64 = v.iter().map(|y| y * y).sum();
        if vv == 0.0 {
            continue;
        }
        let beta = 2.0 / vv;
        let v = &w.v[..len];
        for cc in (c..big).chain(0..nn) {
            reflect(&mut w.h, big, cc, k, v, beta);
        }
        for cc in 0..nn {
            reflect(&mut w.j, big, cc, k, v, beta);
        }
    }
    // p = M + L, t = M - L (the rows m.. of the first nn columns).
    for c in 0..nn {
        for r in 0..nn {
            let (hm, jl) = (w.h[c * big + m + r], w.j[c * big + m + r]);
            w.p[c * nn + r] = hm + jl;
            w.t[c * nn + r] = hm - jl;
        }
    }
    let (umin, umax) = lu_factor(&mut w.p, &mut w.piv, nn);
    let rcond = if umax > 0.0 { umin / umax } else { 0.0 };
    if rcond.is_nan() || rcond < 1e3 * f64::EPSILON {
        // -1 is (numerically) an eigenvalue of the pencil.
        return Err(SdreError::NearUnitCircle {
            re: -1.0,
            im: 0.0,
            modulus: 1.0,
            margin: axis_margin,
        });
    }
    lu_solve(&w.p, &w.piv, &mut w.t, nn, nn);
    if !w.t.iter().all(|x| x.is_finite()) {
        return Err(SdreError::NonFinite {
            name: "Cayley transform of the symplectic pencil",
        });
    }
    if !real_schur(&mut w.t, &mut w.u, nn) {
        return Err(SdreError::SchurFailed {
            what: "the Cayley transform of the symplectic pencil",
        });
    }
    // The eigenvalue nearest the unit circle, lambda = (1 + mu) / (1 - mu).
    let mut nearest = (f64::INFINITY, 0.0, 0.0, 0.0);
    let mut i = 0;
    while i < nn {
        let size = if i + 1 < nn && w.t[i * nn + i + 1] != 0.0 {
            2
        } else {
            1
        };
        let (re, im) = block_eigenvalue(&w.t, nn, i, size);
        let (dr, di) = (1.0 - re, -im);
        let den = dr * dr + di * di;
        let (lr, li) = (
            ((1.0 + re) * dr + im * di) / den,
            (im * dr - (1.0 + re) * di) / den,
        );
        let modulus = lr.hypot(li);
        if (modulus - 1.0).abs() < nearest.0 {
            nearest = ((modulus - 1.0).abs(), lr, li.abs(), modulus);
        }
        i += size;
    }
    let inside =
        reorder_schur(&mut w.t, &mut w.u, nn, |re, _| re < 0.0).ok_or(SdreError::SchurFailed {
            what: "the reordering of the symplectic pencil's Schur form",
        })?;
    if inside != n {
        return Err(SdreError::NearUnitCircle {
            re: nearest.1,
            im: nearest.2,
            modulus: nearest.3,
            margin: axis_margin,
        });
    }
    // X U11 = U21  <=>  U11' X = U21' (X symmetric).
    for j in 0..n {
        for i in 0..n {
            w.lu[j * n + i] = w.u[i * nn + j];
            w.rhs[j * n + i] = w.u[i * nn + n + j];
        }
    }
    let (umin, umax) = lu_factor(&mut w.lu, &mut w.piv, n);
    let rcond = if umax > 0.0 { umin / umax } else { 0.0 };
    if rcond.is_nan() || rcond < 1e3 * f64::EPSILON {
        return Err(SdreError::IllConditioned {
            what: "U11 (stable deflating subspace of the symplectic pencil)",
            rcond,
        });
    }
    lu_solve(&w.lu, &w.piv, &mut w.rhs, n, n);
    for j in 0..n {
        for i in 0..n {
            X[(i, j)] = 0.5 * (w.rhs[j * n + i] + w.rhs[i * n + j]);
        }
    }
    if !X.iter().all(|x| x.is_finite()) {
        return Err(SdreError::IllConditioned {
            what: "U11 (stable deflating subspace of the symplectic pencil)",
            rcond,
        });
    }
    Ok(())
}
