//! Answer checks: the CARE residual, symmetry, and the Hurwitz certificate of
//! the closed loop, plus the input pre-checks and the PBH diagnosis used to
//! name the reason of a failure.
//!
//! # Residual scaling
//! The relative residual of a candidate `K` is
//!
//! ```text
//!            || A'K + K A - K S K + Q ||_F
//! rho(K) = -------------------------------------------
//!          ||Q||_F + 2 ||A'K||_F + ||K S K||_F   (or 1e-300)
//! ```
//!
//! i.e. the residual relative to the size of the terms that are summed. This
//! is the scaling SLICOT and Higham use for a backward-error-like measure:
//! a backward-stable method produces `rho` of the order of the unit roundoff
//! times a small constant, whatever the scaling of the problem. Dividing by
//! `||Q||` alone would call the Scout solution inaccurate only because
//! `K S K` and `A'K` are five orders larger than `Q`.
//!
//! # Hurwitz certificate
//! With `E = A'K + KA - KSK + Q` (the residual matrix) and `A_cl = A - S K`,
//! `A_cl' K + K A_cl = -(Q + K S K - E)`. If `K > 0` and
//! `Q + K S K - E > 0` (both shown by a Cholesky factorisation), Lyapunov's
//! theorem proves `A_cl` Hurwitz without any eigenvalue computation. When the
//! certificate is inconclusive (e.g. `Q` singular, so `K` may be only
//! semidefinite) the eigenvalues of `A_cl` are computed from its real Schur form.

#![allow(non_snake_case)]

use crate::blas1::fro;
use crate::cholesky::cholesky_in_place;
use crate::dims::{Mat, StateAlloc, StateDim};
use crate::error::{Result, SdreError};
use crate::fixed_size::LARGEST_FIXED_LEN;
use crate::gemm::{gemm, Accum, Op};
use nalgebra::{Complex, DMatrix, DefaultAllocator, Dim, Matrix, Storage};

/// Relative tolerance for the symmetry pre-check of Q, R, S and F:
/// `max |M - M'| <= SYMMETRY_TOL * max |M|`. Rounding in a product such as
/// `C' C` leaves asymmetries near 1e-16; a mis-assembled weight is far above.
pub const SYMMETRY_TOL: f64 = 1e-10;

/// How the stability of `A - S K` was shown.
///
/// Every certificate has a margin relative to the problem's scale: the
/// closed-loop eigenvalues must have real parts below `-margin`, where
/// `margin = max(Settings::axis_margin * rho, sqrt(eps ||S K||_F rho / 2))`
/// and `rho` is the spectral radius of `A - S K` (the largest eigenvalue
/// modulus of the Hamiltonian), a scale unchanged by a scaling of time.
/// The second term is condition-aware: it is the real part that rounding
/// alone can produce at an eigenvalue pair of the Hamiltonian on the axis
/// (see `certificate_margin`). A solution whose
/// closed loop has a (computed) eigenvalue with real part in
/// `[-margin, 0)` is returned with [`Self::NearImaginaryAxis`]: its
/// Hamiltonian has eigenvalues that double precision cannot place on one
/// side of the axis, so neither its stability nor its accuracy is
/// certified.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StabilityCertificate {
    /// `K > 0` and `Q + K S K - E - 2 alpha K > 0` (Cholesky), with
    /// `alpha` the margin evaluated with `||A - S K||_F >= rho`: Lyapunov's theorem
    /// for `A - S K + alpha I`, so every closed-loop eigenvalue has real
    /// part below `-alpha`.
    Lyapunov,
    /// Eigenvalues of `A - S K` from the real Schur form; the largest real
    /// part, below `-margin`.
    Eigenvalues {
        /// Largest real part of the closed-loop eigenvalues (< -margin).
        max_real_part: f64,
    },
    /// The closed-loop eigenvalue `re + im i` has `-margin <= re < 0`: a
    /// warning, the solution is returned but its stability and accuracy are
    /// not certified (see the type's docs). A real part `>= 0` is an error.
    NearImaginaryAxis {
        /// Real part of the eigenvalue nearest the axis.
        re: f64,
        /// Imaginary part of that eigenvalue (>= 0).
        im: f64,
        /// `axis_margin * rho` (see the type's docs).
        margin: f64,
    },
}

/// Shape check for a matrix that must be `r x c`.
pub(crate) fn check_shape<R: Dim, C: Dim, S: Storage<f64, R, C>>(
    name: &'static str,
    m: &Matrix<f64, R, C, S>,
    r: usize,
    c: usize,
) -> Result<()> {
    if m.shape() != (r, c) {
        return Err(SdreError::DimensionMismatch {
            name,
            expected: (r, c),
            found: m.shape(),
        });
    }
    Ok(())
}

/// Finiteness check.
pub(crate) fn check_finite<R: Dim, C: Dim, S: Storage<f64, R, C>>(
    name: &'static str,
    m: &Matrix<f64, R, C, S>,
) -> Result<()> {
    // Branch-free `&` of the tests (vectorises; an early exit does not pay
    // at these sizes).
    if m.iter().fold(true, |ok, x| ok & x.is_finite()) {
        Ok(())
    } else {
        Err(SdreError::NonFinite { name })
    }
}

/// Relative asymmetry `max |M - M'| / max |M|` (0 for the zero matrix,
/// infinite for a non-square one).
pub fn asymmetry<R: Dim, S: Storage<f64, R, R>>(m: &Matrix<f64, R, R, S>) -> f64 {
    let n = m.nrows();
    if m.ncols() != n {
        return f64::INFINITY;
    }
    let mut amax = 0.0f64;
    let mut dmax = 0.0f64;
    for j in 0..n {
        for i in 0..n {
            amax = amax.max(m[(i, j)].abs());
            if i < j {
                dmax = dmax.max((m[(i, j)] - m[(j, i)]).abs());
            }
        }
    }
    if amax == 0.0 {
        0.0
    } else {
        dmax / amax
    }
}

/// True when `m` equals its transpose exactly (stops at the first
/// mismatch; the cheap test behind the symmetric fast paths).
pub(crate) fn is_exactly_symmetric<R: Dim, S: Storage<f64, R, R>>(
    m: &Matrix<f64, R, R, S>,
) -> bool {
    let n = m.nrows();
    m.ncols() == n && (0..n).all(|j| (0..j).all(|i| m[(i, j)] == m[(j, i)]))
}

/// Symmetry check against [`SYMMETRY_TOL`].
pub(crate) fn check_symmetric<R: Dim, S: Storage<f64, R, R>>(
    name: &'static str,
    m: &Matrix<f64, R, R, S>,
) -> Result<()> {
    if is_exactly_symmetric(m) {
        return Ok(());
    }
    let a = asymmetry(m);
    if a > SYMMETRY_TOL {
        return Err(SdreError::NotSymmetric { name, asymmetry: a });
    }
    Ok(())
}

/// Positive semidefiniteness test of a symmetric matrix: Cholesky of
/// `M + delta I` with `delta = 1e-12 n max|M|` succeeds (so eigenvalues
/// below `-delta` are refused, rounding-level negatives are accepted).
pub(crate) fn is_psd<D: StateDim>(m: &Mat<D>) -> bool
where
    DefaultAllocator: StateAlloc<D>,
{
    let n = m.nrows();
    let mut heap = Vec::new();
    if n * n > LARGEST_FIXED_LEN {
        heap.resize(n * n, 0.0);
    }
    psd_test(m.as_slice(), n, false, &mut heap)
}

/// [`is_psd`] of the symmetrised `(m + m') / 2` (the entries as
/// `blas1::symmetrize` forms them), with `heap` (at least `n^2` long when
/// `n^2` exceeds the stack buffer) as the scratch: allocation-free.
pub(crate) fn is_psd_symmetrised<D: StateDim>(m: &Mat<D>, heap: &mut [f64]) -> bool
where
    DefaultAllocator: StateAlloc<D>,
{
    psd_test(m.as_slice(), m.nrows(), true, heap)
}

/// The shifted Cholesky test of [`is_psd`] on the column-major `n x n`
/// `m`, symmetrised first when `symmetrise`.
fn psd_test(m: &[f64], n: usize, symmetrise: bool, heap: &mut [f64]) -> bool {
    // On the stack for the control loop's sizes (this check runs whenever
    // a problem's S or Q is set); in the caller's buffer otherwise.
    let mut stack = [0.0f64; LARGEST_FIXED_LEN];
    let shifted: &mut [f64] = if n * n <= stack.len() {
        &mut stack[..n * n]
    } else if heap.len() >= n * n {
        &mut heap[..n * n]
    } else {
        return false;
    };
    shifted.copy_from_slice(&m[..n * n]);
    if symmetrise {
        for j in 0..n {
            for i in 0..j {
                let v = 0.5 * (shifted[j * n + i] + shifted[i * n + j]);
                shifted[j * n + i] = v;
                shifted[i * n + j] = v;
            }
        }
    }
    let amax = shifted.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    if amax == 0.0 {
        return true;
    }
    let delta = 1e-12 * (n as f64) * amax;
    for i in 0..n {
        shifted[i * n + i] += delta;
    }
    cholesky_in_place(shifted, n)
}

/// Positive semidefiniteness check of a symmetric weight (the test of
/// [`is_psd`]): `NotPositiveSemidefinite { name }` when it fails. Checks
/// shape (square) and finiteness first.
pub fn check_psd<D: StateDim>(name: &'static str, m: &Mat<D>) -> Result<()>
where
    DefaultAllocator: StateAlloc<D>,
{
    let n = m.nrows();
    check_shape(name, m, n, n)?;
    check_finite(name, m)?;
    check_symmetric(name, m)?;
    let mut s = m.clone();
    crate::blas1::symmetrize(&mut s);
    if is_psd(&s) {
        Ok(())
    } else {
        Err(SdreError::NotPositiveSemidefinite { name })
    }
}

/// Relative CARE residual (see the module docs) of `K`; the residual matrix
/// `E = A'K + KA - KSK + Q` is left in `res`, `t1`, `t2` are scratch.
/// Also returns the scale `||Q|| + 2||A'K|| + ||KSK||` as second value.
pub(crate) fn care_residual_into<D: StateDim>(
    A: &Mat<D>,
    S: &Mat<D>,
    Q: &Mat<D>,
    K: &Mat<D>,
    res: &mut Mat<D>,
    t1: &mut Mat<D>,
    t2: &mut Mat<D>,
) -> (f64, f64)
where
    DefaultAllocator: StateAlloc<D>,
{
    let n = A.nrows();
    // t1 = A'K
    gemm(t1, Accum::Replace, A, Op::T, K, Op::N, 1.0);
    let nak = fro(t1.as_slice());
    // res = A'K + (A'K)' + Q
    for j in 0..n {
        for i in 0..n {
            res[(i, j)] = t1[(i, j)] + t1[(j, i)] + Q[(i, j)];
        }
    }
    // t2 = S K, t1 = K t2 = K S K
    gemm(t2, Accum::Replace, S, Op::N, K, Op::N, 1.0);
    gemm(t1, Accum::Replace, K, Op::N, t2, Op::N, 1.0);
    let nksk = fro(t1.as_slice());
    *res -= &*t1;
    let scale = (fro(Q.as_slice()) + 2.0 * nak + nksk).max(1e-300);
    (fro(res.as_slice()) / scale, scale)
}

/// Relative CARE residual of `K` for `A'K + KA - KSK + Q = 0` (eq. 6).
/// See the module docs for the scaling. Checks shapes and finiteness.
pub fn care_residual<D: StateDim>(A: &Mat<D>, S: &Mat<D>, Q: &Mat<D>, K: &Mat<D>) -> Result<f64>
where
    DefaultAllocator: StateAlloc<D>,
{
    let n = A.nrows();
    for (name, m) in [("A", A), ("S", S), ("Q", Q), ("K", K)] {
        check_shape(name, m, n, n)?;
        check_finite(name, m)?;
    }
    let mut res = K.clone();
    let mut t1 = K.clone();
    let mut t2 = K.clone();
    Ok(care_residual_into(A, S, Q, K, &mut res, &mut t1, &mut t2).0)
}

/// Real Schur form `M = U T U'` (`schur.rs`; nalgebra's `Schur` as a second
/// attempt if that does not converge).
pub(crate) fn schur<D: StateDim>(m: Mat<D>, what: &'static str) -> Result<(Mat<D>, Mat<D>)>
where
    DefaultAllocator: StateAlloc<D>,
{
    let n = m.nrows();
    check_shape(what, &m, n, n)?;
    if !m.iter().all(|x| x.is_finite()) {
        return Err(SdreError::NonFinite { name: what });
    }
    let mut t = m.clone();
    let mut u = m.clone();
    if crate::schur::real_schur(t.as_mut_slice(), u.as_mut_slice(), n) {
        return Ok((u, t));
    }
    // Whether the QR iteration stalls can hinge on rounding (a triple slow
    // pole of the Scout's closed loop beside poles 1e5 times faster did it):
    // retry on an orthogonally similar matrix `P M P` (P a Householder
    // reflector, exact similarity), whose iteration takes another path;
    // then `M = (P U') T (P U')'`.
    if n > 1 {
        let mut v = m.column(0).clone_owned();
        for i in 0..n {
            v[i] = 1.0 + 0.37 * i as f64;
        }
        let vv = v.norm_squared();
        let mut p = Mat::<D>::identity_generic(m.shape_generic().0, m.shape_generic().1);
        for i in 0..n {
            for j in 0..n {
                p[(i, j)] -= 2.0 * v[i] * v[j] / vv;
            }
        }
        let mut t2 = &p * &m * &p;
        let mut u2 = t2.clone();
        if crate::schur::real_schur(t2.as_mut_slice(), u2.as_mut_slice(), n) {
            return Ok((&p * u2, t2));
        }
    }
    let s = nalgebra::Schur::try_new(m, f64::EPSILON, 100 * n + 100)
        .ok_or(SdreError::SchurFailed { what })?;
    let (u, mut t) = s.unpack();
    // nalgebra leaves rounding-level entries below the subdiagonal; the
    // kernels read a quasi-triangular matrix.
    for j in 0..n {
        for i in j + 2..n {
            t[(i, j)] = 0.0;
        }
    }
    Ok((u, t))
}

/// Largest real part of the eigenvalues of a matrix in real Schur form `T`
/// (1x1 and 2x2 diagonal blocks; a 2x2 block is solved exactly).
pub(crate) fn max_real_part_schur<D: StateDim>(T: &Mat<D>) -> f64
where
    DefaultAllocator: StateAlloc<D>,
{
    let n = T.nrows();
    let mut best = f64::NEG_INFINITY;
    let mut i = 0;
    while i < n {
        if i + 1 < n && T[(i + 1, i)] != 0.0 {
            let (a, b, c, d) = (T[(i, i)], T[(i, i + 1)], T[(i + 1, i)], T[(i + 1, i + 1)]);
            let half_tr = 0.5 * (a + d);
            let h = 0.5 * (a - d);
            let disc = h * h + b * c;
            let re = if disc >= 0.0 {
                half_tr + disc.sqrt()
            } else {
                half_tr
            };
            best = best.max(re);
            i += 2;
        } else {
            best = best.max(T[(i, i)]);
            i += 1;
        }
    }
    best
}

/// Eigenvalues of a matrix in real Schur form.
pub(crate) fn eigenvalues_schur<D: StateDim>(T: &Mat<D>) -> Vec<Complex<f64>>
where
    DefaultAllocator: StateAlloc<D>,
{
    let n = T.nrows();
    let mut out = Vec::with_capacity(n);
    let mut i = 0;
    while i < n {
        if i + 1 < n && T[(i + 1, i)] != 0.0 {
            let (a, b, c, d) = (T[(i, i)], T[(i, i + 1)], T[(i + 1, i)], T[(i + 1, i + 1)]);
            let half_tr = 0.5 * (a + d);
            let h = 0.5 * (a - d);
            let disc = h * h + b * c;
            if disc >= 0.0 {
                out.push(Complex::new(half_tr + disc.sqrt(), 0.0));
                out.push(Complex::new(half_tr - disc.sqrt(), 0.0));
            } else {
                out.push(Complex::new(half_tr, (-disc).sqrt()));
                out.push(Complex::new(half_tr, -(-disc).sqrt()));
            }
            i += 2;
        } else {
            out.push(Complex::new(T[(i, i)], 0.0));
            i += 1;
        }
    }
    out
}

/// Largest real part of the eigenvalues of `M`.
pub fn max_real_eigenvalue<D: StateDim>(M: &Mat<D>) -> Result<f64>
where
    DefaultAllocator: StateAlloc<D>,
{
    let n = M.nrows();
    check_shape("M", M, n, n)?;
    let (_, T) = schur(M.clone(), "M")?;
    Ok(max_real_part_schur(&T))
}

/// Largest real part of the eigenvalues of the real Schur form `T`, the
/// imaginary part of that eigenvalue (>= 0), and the spectral radius.
fn extremes_schur<D: StateDim>(T: &Mat<D>) -> (f64, f64, f64)
where
    DefaultAllocator: StateAlloc<D>,
{
    let n = T.nrows();
    let (mut re_max, mut im_at, mut rho) = (f64::NEG_INFINITY, 0.0, 0.0f64);
    let mut i = 0;
    while i < n {
        let size = if i + 1 < n && T[(i + 1, i)] != 0.0 {
            2
        } else {
            1
        };
        let (re, im) = crate::schur_reorder::block_eigenvalue(T.as_slice(), n, i, size);
        rho = rho.max(re.hypot(im));
        if re > re_max || re.is_nan() {
            re_max = re;
            im_at = im;
        }
        i += size;
    }
    (re_max, im_at, rho)
}

/// The margin of the stability certificate for a closed loop of spectral
/// radius (or an upper bound of it) `rho` and `||S K||_F = sk`:
/// `max(axis_margin * rho, sqrt(eps * sk * rho / 2))`. The second term is
/// the real part that rounding alone can fake: near the axis the
/// Hamiltonian's eigenvalue pair `-d + iw`, `d + iw` is separated by `2 d`,
/// so the computed `K` carries an error of about `eps rho ||K|| / (2 d)`,
/// which moves the closed-loop eigenvalues by about `||S|| ||dK||`; a real
/// part `d` below that size is not resolved (an eigenvalue pair at the
/// axis splits by `sqrt(eps)` under rounding). With `axis_margin = 0`
/// the margin is 0.
pub(crate) fn certificate_margin(axis_margin: f64, rho: f64, sk: f64) -> f64 {
    if axis_margin == 0.0 {
        return 0.0;
    }
    (axis_margin * rho).max((0.5 * f64::EPSILON * sk * rho).sqrt())
}

/// Certificate of `A_cl = A - S K` from its eigenvalues, with the margin
/// [`certificate_margin`] (see [`StabilityCertificate`]): `Eigenvalues`
/// below `-margin`, `NearImaginaryAxis` in `[-margin, 0)`, else
/// `ClosedLoopNotHurwitz`.
pub(crate) fn certify_eigenvalues<D: StateDim>(
    acl: &Mat<D>,
    sk: &Mat<D>,
    axis_margin: f64,
) -> Result<StabilityCertificate>
where
    DefaultAllocator: StateAlloc<D>,
{
    let (_, T) = schur(acl.clone(), "A - S K")?;
    let (re, im, rho) = extremes_schur(&T);
    let margin = certificate_margin(axis_margin, rho, fro(sk.as_slice()));
    if re < -margin {
        Ok(StabilityCertificate::Eigenvalues { max_real_part: re })
    } else if re < 0.0 {
        Ok(StabilityCertificate::NearImaginaryAxis { re, im, margin })
    } else {
        Err(SdreError::ClosedLoopNotHurwitz { max_real_part: re })
    }
}

/// Prove `A_cl = A - S K` Hurwitz with a margin: first by the shifted
/// Lyapunov certificate (module docs; `alpha` the margin with
/// `||A_cl||_F >= rho(A_cl)`), with the residual matrix
/// `res`; else from eigenvalues ([`certify_eigenvalues`]). `ksk` must hold
/// `K S K` and `sk` `S K`. `scale` is the residual scale (to size the
/// rounding allowance). The Lyapunov path costs two Cholesky
/// factorisations and no product.
#[allow(clippy::too_many_arguments)]
pub(crate) fn certify_hurwitz<D: StateDim>(
    A: &Mat<D>,
    Q: &Mat<D>,
    K: &Mat<D>,
    ksk: &Mat<D>,
    sk: &Mat<D>,
    res: &Mat<D>,
    scale: f64,
    axis_margin: f64,
    scratch: &mut Mat<D>,
) -> Result<StabilityCertificate>
where
    DefaultAllocator: StateAlloc<D>,
{
    let n = A.nrows();
    scratch.copy_from(K);
    if cholesky_in_place(scratch.as_mut_slice(), n) {
        // alpha bounds the margin at rho(A - S K) from above.
        let acl2: f64 = A
            .as_slice()
            .iter()
            .zip(sk.as_slice())
            .map(|(a, b)| (a - b) * (a - b))
            .sum();
        let alpha = certificate_margin(axis_margin, acl2.sqrt(), fro(sk.as_slice()));
        // Rounding allowance for the computed residual matrix.
        let rounding = 64.0 * f64::EPSILON * scale;
        for j in 0..n {
            for i in 0..n {
                scratch[(i, j)] = Q[(i, j)] + ksk[(i, j)] - res[(i, j)] - 2.0 * alpha * K[(i, j)];
            }
            scratch[(j, j)] -= rounding;
        }
        if cholesky_in_place(scratch.as_mut_slice(), n) {
            return Ok(StabilityCertificate::Lyapunov);
        }
    }
    let mut acl = A.clone();
    acl -= sk;
    certify_eigenvalues(&acl, sk, axis_margin)
}

/// Smallest singular value of `[(M1 - lambda I) / s1, M2 / s2]` (PBH test
/// matrix, each block normalised by its own norm, since (un)controllability
/// does not depend on the scale of either block), in complex arithmetic.
fn pbh_sigma<D: StateDim>(M1: &Mat<D>, M2: &Mat<D>, lambda: Complex<f64>, rows: bool) -> f64
where
    DefaultAllocator: StateAlloc<D>,
{
    let n = M1.nrows();
    let s1 = (M1.norm() + lambda.norm()).max(f64::MIN_POSITIVE);
    let s2 = M2.norm().max(f64::MIN_POSITIVE);
    let (r, c) = if rows { (2 * n, n) } else { (n, 2 * n) };
    let mut m = DMatrix::<Complex<f64>>::zeros(r, c);
    for j in 0..n {
        for i in 0..n {
            let d = if i == j {
                lambda
            } else {
                Complex::new(0.0, 0.0)
            };
            m[(i, j)] = (Complex::new(M1[(i, j)], 0.0) - d) / s1;
            if rows {
                m[(n + i, j)] = Complex::new(M2[(i, j)] / s2, 0.0);
            } else {
                m[(i, n + j)] = Complex::new(M2[(i, j)] / s2, 0.0);
            }
        }
    }
    let sv = m.svd(false, false).singular_values;
    sv.iter().cloned().fold(f64::INFINITY, f64::min)
}

/// Relative PBH threshold below which a mode is called uncontrollable or unobservable.
pub(crate) const PBH_TOL: f64 = 1e-8;

/// An eigenvalue of `A` with `Re >= -AXIS_TOL * rho(A)` counts as lying in
/// the closed right half plane (on the axis when `|Re|` is below it) for
/// the PBH diagnosis.
pub(crate) const AXIS_TOL: f64 = 1e-8;

/// Diagonal balancing of `A` (Osborne's iteration, powers of 2, as
/// LAPACK's `gebal` without the permutation): `d` with the row and column
/// norms of `D^-1 A D` comparable.
fn balancing<D: StateDim>(A: &Mat<D>) -> Vec<f64>
where
    DefaultAllocator: StateAlloc<D>,
{
    let n = A.nrows();
    let mut d = vec![1.0f64; n];
    for _ in 0..100 {
        let mut converged = true;
        for i in 0..n {
            let (mut c, mut r) = (0.0f64, 0.0f64);
            for j in 0..n {
                if j != i {
                    c += (A[(j, i)] * d[i] / d[j]).abs();
                    r += (A[(i, j)] * d[j] / d[i]).abs();
                }
            }
            if c == 0.0 || r == 0.0 || !(c.is_finite() && r.is_finite()) {
                continue;
            }
            let (mut f, s) = (1.0f64, c + r);
            let (mut c2, mut r2) = (c, r);
            while c2 < r2 / 2.0 && f < 1e100 {
                c2 *= 2.0;
                r2 /= 2.0;
                f *= 2.0;
            }
            while c2 >= r2 * 2.0 && f > 1e-100 {
                c2 /= 2.0;
                r2 *= 2.0;
                f /= 2.0;
            }
            if c2 + r2 < 0.95 * s {
                converged = false;
                d[i] *= f;
            }
        }
        if converged {
            break;
        }
    }
    d
}

/// After a failed solve: look for the structural reason (PBH tests on the
/// eigenvalues of A). Returns `NotStabilisable` for an uncontrollable mode with
/// `Re >= 0`, `NotDetectable` for an unobservable mode on the imaginary axis,
/// or `None` when neither explains the failure.
pub(crate) fn diagnose<D: StateDim>(A: &Mat<D>, S: &Mat<D>, Q: &Mat<D>) -> Option<SdreError>
where
    DefaultAllocator: StateAlloc<D>,
{
    diagnose_at(A, S, Q, false)
}

/// [`diagnose`] for the DARE: an uncontrollable mode with `|lambda| >= 1`
/// is `NotStabilisable`, an unobservable mode on the unit circle
/// `NotDetectable`. `S` is any positive semidefinite matrix with the range
/// of `B` (e.g. `B B'`).
pub(crate) fn diagnose_discrete<D: StateDim>(
    A: &Mat<D>,
    S: &Mat<D>,
    Q: &Mat<D>,
) -> Option<SdreError>
where
    DefaultAllocator: StateAlloc<D>,
{
    diagnose_at(A, S, Q, true)
}

/// The PBH diagnosis with the stability boundary of continuous time
/// (`Re lambda = 0`) or of discrete time (`|lambda| = 1`).
fn diagnose_at<D: StateDim>(A: &Mat<D>, S: &Mat<D>, Q: &Mat<D>, discrete: bool) -> Option<SdreError>
where
    DefaultAllocator: StateAlloc<D>,
{
    // Balanced (a diagonal similarity D^-1 A D, with S -> D^-1 S D^-1 and
    // Q -> D Q D): neither the eigenvalues nor (un)controllability and
    // (un)observability change, but a badly scaled A has its eigenvalues
    // computed far more accurately, and the PBH test is not fooled by the
    // scaling.
    let d = balancing(A);
    let mut A = A.clone();
    let mut S = S.clone();
    let mut Q = Q.clone();
    for j in 0..A.ncols() {
        for i in 0..A.nrows() {
            A[(i, j)] *= d[j] / d[i];
            S[(i, j)] /= d[i] * d[j];
            Q[(i, j)] *= d[i] * d[j];
        }
    }
    let (A, S, Q) = (&A, &S, &Q);
    let (_, T) = schur(A.clone(), "A").ok()?;
    let eig = eigenvalues_schur(&T);
    // "On the axis" relative to the spectral radius of A (eigenvalue
    // errors scale with it after balancing, not with ||A||_F, which a
    // badly scaled state basis inflates without moving any eigenvalue).
    let rho = eig.iter().fold(0.0f64, |r, l| r.max(l.norm()));
    let tol_axis = AXIS_TOL * rho.max(f64::MIN_POSITIVE);
    // Signed distance to the boundary, positive on the unstable side.
    let (beyond, tol): (fn(&Complex<f64>) -> f64, f64) = if discrete {
        (|l| l.norm() - 1.0, AXIS_TOL)
    } else {
        (|l| l.re, tol_axis)
    };
    for lambda in eig.iter() {
        if beyond(lambda) >= -tol {
            let sigma = pbh_sigma(A, S, *lambda, false);
            if sigma <= PBH_TOL {
                return Some(SdreError::NotStabilisable {
                    re: lambda.re,
                    im: lambda.im,
                    sigma,
                });
            }
        }
        if beyond(lambda).abs() <= tol {
            let sigma = pbh_sigma(A, Q, *lambda, true);
            if sigma <= PBH_TOL {
                return Some(SdreError::NotDetectable {
                    re: lambda.re,
                    im: lambda.im,
                    sigma,
                });
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use nalgebra::DMatrix;

    /// A stable uncontrollable mode `-145 +- 5.77e5 i` beside a coupling
    /// of 1e11 (so `||A||_F` is about 1e11, the eigenvalues unchanged) is
    /// no reason for "not stabilisable"; the unstable mode without input is.
    #[test]
    fn pbh_axis_test_is_relative_to_the_spectral_radius() {
        let w = 5.77e5;
        let mut A = DMatrix::zeros(3, 3);
        A[(0, 0)] = -145.0;
        A[(0, 1)] = w;
        A[(1, 0)] = -w;
        A[(1, 1)] = -145.0;
        A[(2, 2)] = 1.0;
        A[(2, 0)] = 1e11;
        // S reaches only state 2, which carries the unstable mode; the
        // oscillator drives state 2 but no input reaches the oscillator.
        let mut S = DMatrix::zeros(3, 3);
        S[(2, 2)] = 1.0;
        let Q = DMatrix::identity(3, 3);
        assert_eq!(diagnose(&A, &S, &Q), None);
        let S = DMatrix::zeros(3, 3);
        match diagnose(&A, &S, &Q) {
            Some(SdreError::NotStabilisable { re, .. }) => assert!((re - 1.0).abs() < 1e-4, "{re}"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn margin_terms() {
        assert_eq!(certificate_margin(0.0, 1.0, 1.0), 0.0);
        assert_eq!(certificate_margin(1e-10, 1e6, 0.0), 1e-4);
        let m = certificate_margin(1e-10, 1.0, 2.0);
        assert!((m - f64::EPSILON.sqrt()).abs() < 1e-20);
    }
}
