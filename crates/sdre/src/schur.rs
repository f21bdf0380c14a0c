//! Real Schur decomposition `M = U T U'` (Hessenberg reduction by Householder
//! reflectors, then Francis implicit double-shift QR with deflation and
//! the EISPACK/LAPACK exceptional shifts after 10 and 20 stagnant sweeps).
//!
//! Written here because nalgebra's `Schur` has no exceptional shifts and
//! fails to converge on some stiff closed-loop matrices of the Scout problem
//! (seen in testing); it is also faster at n = 12. `T` is upper
//! quasi-triangular: entries below the first subdiagonal are exact zeros, a
//! non-zero `T[i+1, i]` marks a 2x2 diagonal block (complex pair, or a real
//! pair left unsplit — callers handle both).

use crate::fixed_size::{self, SizedKernel};

/// Householder vector for `x` (length 2 or 3): returns `(u, beta, alpha)` with
/// `(I - beta u u') x = alpha e1`; `beta = 0` when `x = 0`.
#[inline(always)]
fn house(x: &[f64; 3], len: usize) -> ([f64; 3], f64, f64) {
    let norm = x[..len].iter().map(|v| v * v).sum::<f64>().sqrt();
    if norm == 0.0 {
        return ([0.0; 3], 0.0, 0.0);
    }
    let alpha = if x[0] > 0.0 { -norm } else { norm };
    let mut u = *x;
    u[0] -= alpha;
    let uu: f64 = u[..len].iter().map(|v| v * v).sum();
    if uu == 0.0 {
        return ([0.0; 3], 0.0, alpha);
    }
    (u, 2.0 / uu, alpha)
}

#[allow(clippy::too_many_arguments)]
/// Apply `P = I - beta u u'` from the left to rows `r0..r0+len`, columns `c0..c1` of `h` (`n x n`).
#[inline(always)]
fn apply_left(
    h: &mut [f64],
    n: usize,
    u: &[f64; 3],
    beta: f64,
    len: usize,
    r0: usize,
    c0: usize,
    c1: usize,
) {
    let (u0, u1, u2) = (u[0], u[1], u[2]);
    if len == 3 {
        for col in h[c0 * n..c1 * n].chunks_exact_mut(n) {
            let x = &mut col[r0..r0 + 3];
            let s = (x[0] * u0 + x[1] * u1 + x[2] * u2) * beta;
            x[0] -= s * u0;
            x[1] -= s * u1;
            x[2] -= s * u2;
        }
    } else {
        for col in h[c0 * n..c1 * n].chunks_exact_mut(n) {
            let x = &mut col[r0..r0 + 2];
            let s = (x[0] * u0 + x[1] * u1) * beta;
            x[0] -= s * u0;
            x[1] -= s * u1;
        }
    }
}

#[allow(clippy::too_many_arguments)]
/// Apply `P` from the right to columns `c0..c0+len`, rows `r0..r1`.
#[inline(always)]
fn apply_right(
    h: &mut [f64],
    n: usize,
    u: &[f64; 3],
    beta: f64,
    len: usize,
    c0: usize,
    r0: usize,
    r1: usize,
) {
    let (u0, u1, u2) = (u[0], u[1], u[2]);
    let cols = &mut h[c0 * n..(c0 + len) * n];
    let (a, rest) = cols.split_at_mut(n);
    let (b, c) = rest.split_at_mut(n);
    let (a, b) = (&mut a[r0..r1], &mut b[r0..r1]);
    if len == 3 {
        let c = &mut c[r0..r1];
        for ((x, y), z) in a.iter_mut().zip(b.iter_mut()).zip(c.iter_mut()) {
            let s = (*x * u0 + *y * u1 + *z * u2) * beta;
            *x -= s * u0;
            *y -= s * u1;
            *z -= s * u2;
        }
    } else {
        for (x, y) in a.iter_mut().zip(b.iter_mut()) {
            let s = (*x * u0 + *y * u1) * beta;
            *x -= s * u0;
            *y -= s * u1;
        }
    }
}

/// If the converged 2x2 block at rows/columns `m, m+1` has real eigenvalues,
/// rotate it to upper triangular form (a Givens rotation whose first column
/// is an eigenvector), updating `h` and `z`.
#[inline(always)]
fn split_real_pair(h: &mut [f64], z: &mut [f64], n: usize, m: usize) {
    let at = |h: &[f64], i: usize, j: usize| h[j * n + i];
    let (a, b, c, d) = (
        at(h, m, m),
        at(h, m, m + 1),
        at(h, m + 1, m),
        at(h, m + 1, m + 1),
    );
    if c == 0.0 {
        return;
    }
    let p = 0.5 * (a - d);
    let disc = p * p + b * c;
    if disc < 0.0 {
        return;
    }
    let r = disc.sqrt();
    let lambda = 0.5 * (a + d) + if p >= 0.0 { r } else { -r };
    // Eigenvector of [[a, b], [c, d]] for lambda: two candidate forms.
    let (x0, x1) = if (lambda - d).abs() + c.abs() >= b.abs() + (lambda - a).abs() {
        (lambda - d, c)
    } else {
        (b, lambda - a)
    };
    let nrm = x0.hypot(x1);
    if nrm == 0.0 || !nrm.is_finite() {
        return;
    }
    let (cs, sn) = (x0 / nrm, x1 / nrm);
    // Q = [[cs, -sn], [sn, cs]]; rows m, m+1 <- Q' rows (columns m..n)
    for j in m..n {
        let (u, v) = (h[j * n + m], h[j * n + m + 1]);
        h[j * n + m] = cs * u + sn * v;
        h[j * n + m + 1] = -sn * u + cs * v;
    }
    // columns m, m+1 <- columns Q (rows 0..=m+1)
    for i in 0..=m + 1 {
        let (u, v) = (h[m * n + i], h[(m + 1) * n + i]);
        h[m * n + i] = cs * u + sn * v;
        h[(m + 1) * n + i] = -sn * u + cs * v;
    }
    for i in 0..n {
        let (u, v) = (z[m * n + i], z[(m + 1) * n + i]);
        z[m * n + i] = cs * u + sn * v;
        z[(m + 1) * n + i] = -sn * u + cs * v;
    }
    h[m * n + m + 1] = 0.0;
}

/// In-place real Schur form of the column-major `n x n` matrix in `h`;
/// `z` receives the orthogonal `U` (`M = U T U'`). Returns `false` when the
/// QR iteration does not converge (100 sweeps per eigenvalue).
pub(crate) fn real_schur(h: &mut [f64], z: &mut [f64], n: usize) -> bool {
    real_schur_sweeps(h, z, n).is_some()
}

/// [`real_schur`] returning the number of QR sweeps, `None` on failure.
///
/// The control loop's sizes run copies of the algorithm with `n` a
/// compile-time constant (`fixed_size.rs`; about twice as fast at n = 12).
pub(crate) fn real_schur_sweeps(h: &mut [f64], z: &mut [f64], n: usize) -> Option<usize> {
    fixed_size::run(RealSchur { h, z, n })
}

/// The operands of one [`real_schur_sweeps`].
struct RealSchur<'a> {
    h: &'a mut [f64],
    z: &'a mut [f64],
    n: usize,
}

impl SizedKernel for RealSchur<'_> {
    type Output = Option<usize>;

    fn order(&self) -> Option<usize> {
        Some(self.n)
    }

    #[inline(always)]
    fn fixed<const N: usize, const NN: usize>(self) -> Option<usize> {
        schur_kernel(&mut self.h[..NN], &mut self.z[..NN], N)
    }

    #[inline(always)]
    fn general(self) -> Option<usize> {
        schur_kernel(self.h, self.z, self.n)
    }
}

/// Rows of the largest matrix whose Hessenberg reduction keeps its
/// scratch vector on the stack (2 KiB).
const STACK_ROWS: usize = 256;

#[inline(always)]
fn schur_kernel(h: &mut [f64], z: &mut [f64], n: usize) -> Option<usize> {
    z[..n * n].iter_mut().for_each(|v| *v = 0.0);
    for i in 0..n {
        z[i * n + i] = 1.0;
    }
    if n <= 1 {
        return Some(0);
    }
    // Hessenberg reduction, column by column (reflectors of any length).
    // The product of a reflector with the matrix, on the stack up to
    // `STACK_ROWS` rows (one allocation per call above).
    let mut wbuf = [0.0f64; STACK_ROWS];
    let mut wheap = Vec::new();
    let w: &mut [f64] = if n <= STACK_ROWS {
        &mut wbuf[..n]
    } else {
        wheap.resize(n, 0.0);
        &mut wheap[..]
    };
    for k in 0..n.saturating_sub(2) {
        let len = n - k - 1;
        let x = &h[k * n + k + 1..k * n + n];
        let norm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm == 0.0 {
            continue;
        }
        let alpha = if x[0] > 0.0 { -norm } else { norm };
        // u lives in column k below the diagonal while it is applied.
        let mut uu = 0.0;
        for i in 0..len {
            let v = h[k * n + k + 1 + i] - if i == 0 { alpha } else { 0.0 };
            uu += v * v;
        }
        if uu == 0.0 {
            continue;
        }
        let beta = 2.0 / uu;
        // Store u in column k rows k+1.. temporarily.
        h[k * n + k + 1] -= alpha;
        // left: rows k+1..n, columns k+1..n
        for j in k + 1..n {
            let mut s = 0.0;
            for i in 0..len {
                s += h[k * n + k + 1 + i] * h[j * n + k + 1 + i];
            }
            s *= beta;
            for i in 0..len {
                let ui = h[k * n + k + 1 + i];
                h[j * n + k + 1 + i] -= s * ui;
            }
        }
        // right: all rows, columns k+1..n; then z = z P. Column-axpy form:
        // w = M u (contiguous columns), M[:, c] -= beta w u_c.
        w.iter_mut().for_each(|x| *x = 0.0);
        for c in 0..len {
            let uc = h[k * n + k + 1 + c];
            let col = &h[(k + 1 + c) * n..(k + 2 + c) * n];
            for (wi, hi) in w.iter_mut().zip(col) {
                *wi += hi * uc;
            }
        }
        for c in 0..len {
            let f = beta * h[k * n + k + 1 + c];
            let (_, right) = h.split_at_mut((k + 1 + c) * n);
            for (hi, wi) in right[..n].iter_mut().zip(w.iter()) {
                *hi -= f * wi;
            }
        }
        w.iter_mut().for_each(|x| *x = 0.0);
        for c in 0..len {
            let uc = h[k * n + k + 1 + c];
            let col = &z[(k + 1 + c) * n..(k + 2 + c) * n];
            for (wi, zi) in w.iter_mut().zip(col) {
                *wi += zi * uc;
            }
        }
        for c in 0..len {
            let f = beta * h[k * n + k + 1 + c];
            let col = &mut z[(k + 1 + c) * n..(k + 2 + c) * n];
            for (zi, wi) in col.iter_mut().zip(w.iter()) {
                *zi -= f * wi;
            }
        }
        h[k * n + k + 1] = alpha;
        for i in k + 2..n {
            h[k * n + i] = 0.0;
        }
    }
    let norm: f64 = h[..n * n].iter().map(|v| v.abs()).fold(0.0, f64::max);
    if norm == 0.0 {
        return Some(0);
    }
    let norm_fro = h[..n * n].iter().map(|v| v * v).sum::<f64>().sqrt();
    let eps = f64::EPSILON;
    let mut hi = n - 1;
    let mut its = 0usize;
    let mut total = 0usize;
    let at = |h: &[f64], i: usize, j: usize| h[j * n + i];
    loop {
        // Find l: start of the unreduced block ending at hi.
        // Deflation tests: the local test of EISPACK refined by the
        // Ahues-Tisseur test of LAPACK's dlahqr, and, after 4 sweeps without
        // deflation, the normwise test |h| <= n eps ||H||_F (within the QR
        // algorithm's own backward error bound; needed for clustered or
        // derogatory spectra such as the Scout's six-fold slow pole, where
        // rounding leaves subdiagonals at a few eps ||H|| that no shift reduces).
        let mut l = hi;
        while l > 0 {
            let sub = at(h, l, l - 1).abs();
            let (hkk, hk1) = (at(h, l, l), at(h, l - 1, l - 1));
            let mut s = hk1.abs() + hkk.abs();
            if s == 0.0 {
                s = norm;
            }
            let mut small = sub <= f64::MIN_POSITIVE;
            if !small && sub <= eps * s {
                // Ahues-Tisseur refinement (stricter, as in dlahqr).
                let sup = at(h, l - 1, l).abs();
                let ab = sub.max(sup);
                let ba = sub.min(sup);
                let aa = hkk.abs().max((hk1 - hkk).abs());
                let bb = hkk.abs().min((hk1 - hkk).abs());
                let s2 = aa + ab;
                small = ba * (ab / s2) <= (eps * (bb * (aa / s2))).max(f64::MIN_POSITIVE);
            }
            if !small && its >= 4 {
                small = sub <= n as f64 * eps * norm_fro;
            }
            if small {
                h[(l - 1) * n + l] = 0.0;
                break;
            }
            l -= 1;
        }
        if l == hi {
            if hi == 0 {
                return Some(total);
            }
            hi -= 1;
            its = 0;
            continue;
        }
        if l + 1 == hi {
            split_real_pair(h, z, n, hi - 1);
            if hi < 2 {
                return Some(total);
            }
            hi -= 2;
            its = 0;
            continue;
        }
        its += 1;
        total += 1;
        // 100 sweeps per eigenvalue in total: a triple eigenvalue beside ones
        // 1e5 times larger (the Scout's slow poles, tests/scout_path_schur.rs)
        // deflates only linearly and needed more than LAPACK's 30.
        if total > 100 * n {
            return None;
        }
        // Shifts: the eigenvalues of the trailing 2x2 block (or of the
        // EISPACK/LAPACK exceptional block after 10 and 20 stagnant sweeps).
        let (a, b, c, d) = if its % 20 == 10 {
            let e = at(h, l + 1, l).abs() + at(h, l + 2, l + 1).abs();
            let a = 0.75 * e + at(h, l, l);
            (a, -0.4375 * e, e, a)
        } else if its % 20 == 0 {
            let e = at(h, hi, hi - 1).abs() + at(h, hi - 1, hi - 2).abs();
            let a = 0.75 * e + at(h, hi, hi);
            (a, -0.4375 * e, e, a)
        } else {
            (
                at(h, hi - 1, hi - 1),
                at(h, hi - 1, hi),
                at(h, hi, hi - 1),
                at(h, hi, hi),
            )
        };
        let shifts = shift_pair(a, b, c, d);
        // Start the sweep at the lowest row m where two consecutive small
        // subdiagonals make the bulge negligible above it (dlahqr). The first
        // column of (H - s1)(H - s2) is formed from the differences
        // h_mm - s_i: the expanded form h_mm^2 - (s1 + s2) h_mm + s1 s2
        // cancels catastrophically at a cluster (the Scout's triple slow pole
        // sits at -1 beside poles at -1e5: 1e-9 differences from O(1) terms
        // left the bulge pure rounding and the sweeps stalled).
        let mut m = hi - 2;
        let x = loop {
            let v = first_column(h, n, m, shifts);
            if m == l {
                break v;
            }
            let above = at(h, m, m - 1).abs() * (v[1].abs() + v[2].abs());
            let scale = v[0].abs()
                * (at(h, m - 1, m - 1).abs() + at(h, m, m).abs() + at(h, m + 1, m + 1).abs());
            if above <= eps * scale {
                break v;
            }
            m -= 1;
        };
        let mut x = x;
        for k in m..hi {
            let len = if k + 2 <= hi { 3 } else { 2 };
            let (u, beta, alpha) = house(&x, len);
            if beta != 0.0 {
                if k > m {
                    apply_left(h, n, &u, beta, len, k, k - 1, n);
                } else {
                    apply_left(h, n, &u, beta, len, k, k, n);
                    if m > l {
                        // The reflector's action on the (tiny) h[m, m-1];
                        // the fill below it is below the deflation test's
                        // threshold by the choice of m and is dropped.
                        h[(k - 1) * n + k] *= 1.0 - beta * u[0] * u[0];
                    }
                }
                let r1 = (k + 4).min(hi + 1);
                apply_right(h, n, &u, beta, len, k, 0, r1);
                apply_right(z, n, &u, beta, len, k, 0, n);
                if k > m {
                    h[(k - 1) * n + k] = alpha;
                    h[(k - 1) * n + k + 1] = 0.0;
                    if len == 3 {
                        h[(k - 1) * n + k + 2] = 0.0;
                    }
                }
            }
            if k + 1 < hi {
                x[0] = at(h, k + 1, k);
                x[1] = at(h, k + 2, k);
                x[2] = if k + 3 <= hi { at(h, k + 3, k) } else { 0.0 };
            }
        }
    }
}

/// The shifts of a double-shift sweep: the eigenvalues `(re1, im1, re2, im2)`
/// of `[[a, b], [c, d]]`, computed on the scaled, trace-centred block; a real
/// pair is replaced by twice the eigenvalue nearer `d` (as in LAPACK's
/// dlahqr: two equal real shifts converge faster than two different ones).
#[inline(always)]
fn shift_pair(a: f64, b: f64, c: f64, d: f64) -> [f64; 4] {
    let s = a.abs() + b.abs() + c.abs() + d.abs();
    if s == 0.0 {
        return [0.0; 4];
    }
    let (a, b, c, d) = (a / s, b / s, c / s, d / s);
    let tr = 0.5 * (a + d);
    let det = (a - tr) * (d - tr) - b * c;
    let root = det.abs().sqrt();
    if det >= 0.0 {
        [tr * s, root * s, tr * s, -root * s]
    } else {
        let (r1, r2) = (tr + root, tr - root);
        let r = if (r1 - d).abs() <= (r2 - d).abs() {
            r1
        } else {
            r2
        };
        [r * s, 0.0, r * s, 0.0]
    }
}

/// First column of `(H - s1)(H - s2)` at row `m` (scaled), from differences.
#[inline(always)]
fn first_column(h: &[f64], n: usize, m: usize, [r1, i1, r2, i2]: [f64; 4]) -> [f64; 3] {
    let at = |i: usize, j: usize| h[j * n + i];
    let h21 = at(m + 1, m);
    let s = (at(m, m) - r2).abs() + i2.abs() + h21.abs();
    if s == 0.0 {
        return [0.0; 3];
    }
    let h21 = h21 / s;
    let v = [
        h21 * at(m, m + 1) + (at(m, m) - r1) * ((at(m, m) - r2) / s) - i1 * (i2 / s),
        h21 * (at(m, m) + at(m + 1, m + 1) - r1 - r2),
        h21 * at(m + 2, m + 1),
    ];
    let t = v[0].abs() + v[1].abs() + v[2].abs();
    if t == 0.0 {
        v
    } else {
        [v[0] / t, v[1] / t, v[2] / t]
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn check(m: &[f64], n: usize) {
        let mut h = m.to_vec();
        let mut z = vec![0.0; n * n];
        assert!(real_schur(&mut h, &mut z, n));
        // quasi-triangular
        for j in 0..n {
            for i in j + 2..n {
                assert_eq!(h[j * n + i], 0.0);
            }
        }
        for i in 0..n.saturating_sub(2) {
            assert!(
                h[i * n + i + 1] == 0.0 || h[(i + 1) * n + i + 2] == 0.0,
                "two consecutive subdiagonals"
            );
        }
        // U T U' = M and U'U = I
        let scale = m.iter().map(|v| v.abs()).fold(0.0, f64::max).max(1e-300);
        for i in 0..n {
            for j in 0..n {
                let mut s = 0.0;
                let mut o = 0.0;
                for p in 0..n {
                    for q in 0..n {
                        s += z[p * n + i] * h[q * n + p] * z[q * n + j];
                    }
                    o += z[i * n + p] * z[j * n + p];
                }
                assert!(
                    (s - m[j * n + i]).abs() < 1e-13 * scale * n as f64,
                    "{s} {}",
                    m[j * n + i]
                );
                assert!((o - if i == j { 1.0 } else { 0.0 }).abs() < 1e-13 * n as f64);
            }
        }
    }

    /// A balanced Scout closed-loop matrix on which the QR stalls without
    /// the normwise deflation test (six-fold slow eigenvalue -1.005: every
    /// joint's slow pole is near -sqrt(q_p / q_v) whatever its inertia).
    const SCOUT_CLUSTER: [f64; 144] = [
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        -68.48999826857285,
        -5.506382599269398e-32,
        1.0878126613414554e-31,
        -3.767774841991822e-41,
        4.173054633658541e-37,
        -8.24629506218548e-37,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        4.3981414341592245e-35,
        -282.5565796864539,
        542.9662402645918,
        4.9051138728487904e-14,
        4.1214377413584754e-13,
        -8.211936550469837e-13,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        -8.563815466186214e-35,
        542.9850772914942,
        -1080.5183219535684,
        5.029375330933599e-15,
        3.308257201451135e-13,
        -6.853052230250026e-13,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        3.76779330450903e-41,
        2.0009823597093163e-12,
        -3.195539973494377e-12,
        -68.48999826857286,
        1.289071081098599e-10,
        -2.5763397045224877e-10,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        -3.210159719716481e-40,
        7.655035488039533e-13,
        -1.5262957346345668e-12,
        -6.066336692911417e-14,
        -282.55657968647574,
        542.9662402646354,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        6.554600588108812e-40,
        3.9951857135196294e-13,
        -8.071775409691676e-13,
        -3.1380103616567874e-13,
        542.9850772915015,
        -1080.5183219535757,
        128.64,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        -8767.724722499057,
        7.134521651631099e-32,
        -1.3963331425113594e-31,
        1.7206100797967713e-47,
        -7.067683793842493e-39,
        1.7869454782308693e-38,
        0.0,
        1029.12,
        0.0,
        0.0,
        0.0,
        0.0,
        6.563359326356218e-34,
        -289338.9421945587,
        555997.4293494821,
        5.464871930859159e-15,
        3.023242178290613e-14,
        -6.211932473331559e-14,
        0.0,
        0.0,
        1029.12,
        0.0,
        0.0,
        0.0,
        3.2518983277957803e-34,
        556016.7194970511,
        -1106451.767297566,
        2.7513334766149693e-15,
        1.4976585113460797e-14,
        -3.0816146440682075e-14,
        0.0,
        0.0,
        0.0,
        128.64,
        0.0,
        0.0,
        1.7206100797967713e-47,
        1.5282286663291563e-13,
        -2.9087157707194814e-13,
        -8767.724722499057,
        2.1124355584257894e-12,
        -4.218359834938328e-12,
        0.0,
        0.0,
        0.0,
        0.0,
        1029.12,
        0.0,
        1.9270031683299704e-39,
        8.717603922828259e-14,
        -1.7462815220656303e-13,
        -2.2019402161301965e-14,
        -289338.94219455123,
        555997.4293494672,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        1029.12,
        9.762016236959188e-40,
        4.38030016333707e-14,
        -8.775976388605854e-14,
        -1.1356019559560491e-14,
        556016.7194970511,
        -1106451.7672975585,
    ];

    #[test]
    fn schur_of_clustered_scout_matrix() {
        check(&SCOUT_CLUSTER, 12);
    }

    /// One arm's Scout closed loop on the Z path, balanced (the matrix of
    /// tests/scout_path_schur.rs): a triple pole at -1 beside poles at
    /// -8.2e4, -2.6e4 and -2.0e4 rad/s.
    const SCOUT_ARM_CLOSED_LOOP: [f64; 36] = include!("../tests/data/scout_arm_closed_loop.in");

    /// With the shifts' first column formed from expanded products
    /// (`h^2 - (s1 + s2) h + s1 s2`, O(1) terms cancelling to 1e-18) the
    /// bottom 3 x 3 cluster of this matrix took 380 sweeps; from
    /// differences (dlahqr) the whole form takes a handful.
    #[test]
    fn clustered_slow_poles_converge_in_few_sweeps() {
        let n = 6;
        let m = nalgebra::SMatrix::<f64, 6, 6>::from_column_slice(&SCOUT_ARM_CLOSED_LOOP);
        let mut balanced = m;
        let mut d = nalgebra::SVector::<f64, 6>::zeros();
        crate::balance::balance(&mut balanced, &mut d);
        for matrix in [m, balanced] {
            let mut h = matrix.as_slice().to_vec();
            let mut z = vec![0.0; n * n];
            let sweeps = real_schur_sweeps(&mut h, &mut z, n).unwrap();
            assert!(sweeps <= 2 * n, "{sweeps} sweeps");
            check(matrix.as_slice(), n);
        }
    }

    #[test]
    fn schur_of_derogatory_matrices() {
        // Q' diag(B, B, B) Q with B 4x4 and Q orthogonal: every eigenvalue
        // three-fold, the structure of identical arms.
        for seed in 0..5usize {
            let b = nalgebra::DMatrix::from_fn(4, 4, |i, j| {
                (((i * 7 + j * 3 + seed * 5) % 11) as f64 - 5.0) / 3.0
            });
            let mut m = nalgebra::DMatrix::zeros(12, 12);
            for k in 0..3 {
                m.view_mut((4 * k, 4 * k), (4, 4)).copy_from(&b);
            }
            let r = nalgebra::DMatrix::from_fn(12, 12, |i, j| {
                (((i * 13 + j * 17 + seed) % 19) as f64 - 9.0) / 9.0
            });
            let q = r.qr().q();
            let a = q.transpose() * m * &q;
            check(a.as_slice(), 12);
        }
    }

    #[test]
    fn schur_of_assorted_matrices() {
        for n in [2usize, 3, 5, 8, 13] {
            let m: Vec<f64> = (0..n * n)
                .map(|i| (((i * 7919) % 23) as f64 - 11.0) / 7.0)
                .collect();
            check(&m, n);
        }
        // rotation-like (complex pairs), Jordan-like, and a stiff diagonal-dominant one
        check(&[0.0, -1.0, 1.0, 0.0], 2);
        check(&[1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 1.0], 3);
        let n = 6;
        let m: Vec<f64> = (0..n * n)
            .map(|i| {
                if i % (n + 1) == 0 {
                    -(10f64.powi((i / n) as i32))
                } else {
                    ((i % 5) as f64) - 2.0
                }
            })
            .collect();
        check(&m, n);
    }
}
