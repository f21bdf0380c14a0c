//! Discrete-time Lyapunov (Stein) equations by the Bartels-Stewart method
//! on the real Schur form.
//!
//! ```text
//! dlyap:  A X A' - X + Q = 0     (SciPy solve_discrete_lyapunov(a, q) for real a;
//!                                 python-control dlyap(A, Q))
//! stein:  A X B' - X + C = 0     (python-control dlyap(A, Q, C), its Q is B here)
//! ```
//!
//! With the real Schur forms `A = U S U'`, `B = V T V'` (`S`, `T` upper
//! quasi-triangular), `Y = U' X V` solves `S Y T' - Y = -U' C V`. Block
//! `(i, j)` of that equation involves only the blocks `(k, l)` with
//! `k >= i`, `l >= j`, so the blocks are solved from the bottom right,
//! each a linear system of size 1 to 4:
//!
//! ```text
//! S_ii Y_ij T_jj' - Y_ij = C_ij - S_ii P_ij - sum_{k > i} S_ik (Y T')_kj,
//! P = sum_{l > j} Y_:l T_jl'    (the columns of Y already known)
//! ```
//!
//! `P` and the finished rows of `(Y T')_:j` are accumulated per block
//! column, so the whole solve costs about `n^3` flops (one product). The
//! equation is singular when two eigenvalues have `lambda_i mu_j = 1`
//! ([`SdreError::SingularStein`]); for `dlyap` a Schur-stable `A` (every
//! `|lambda| < 1`) is enough for a unique solution.
//!
//! [`SteinSolver`] keeps the (balanced) factorisation of one matrix, as
//! [`crate::LyapunovSolver`] does, for repeated solves: the Newton steps
//! of the DARE (`hewer.rs`) solve `A_cl' N A_cl - N + R(X) = 0`.

#![allow(non_snake_case)]

use crate::blas1::symmetrize;
use crate::checks::{check_finite, check_shape, schur};
use crate::decoupling::Blocks;
use crate::dims::{Mat, StateAlloc, StateDim};
use crate::error::{Result, SdreError};
use crate::gemm::{gemm, Accum, Op};
use crate::lyapunov::{blocks, LyapunovSolver};
use crate::schur_reorder::block_eigenvalue;
use nalgebra::allocator::Allocator;
use nalgebra::{DMatrix, DefaultAllocator, Dyn, OMatrix, OVector, U1};

/// Solve the `k x k` system `m x = b` (`k = p q <= 4`, `m` row-major) by
/// Gaussian elimination with complete pivoting; `Err(relative pivot)` when a
/// pivot is below `4 eps` of `scale` (the size of the terms that cancel:
/// the largest entry of `T_jj (x) S_ii`, at least 1).
fn small_solve(
    m: &mut [[f64; 4]; 4],
    b: &mut [f64; 4],
    k: usize,
    scale: f64,
) -> std::result::Result<(), f64> {
    let mut perm = [0usize, 1, 2, 3];
    for c in 0..k {
        let (mut pr, mut pc, mut best) = (c, c, -1.0);
        for (i, row) in m.iter().enumerate().take(k).skip(c) {
            for (j, v) in row.iter().enumerate().take(k).skip(c) {
                if v.abs() > best {
                    best = v.abs();
                    pr = i;
                    pc = j;
                }
            }
        }
        if best.is_nan() || best <= 4.0 * f64::EPSILON * scale {
            return Err(best.max(0.0) / scale);
        }
        m.swap(c, pr);
        b.swap(c, pr);
        for row in m.iter_mut().take(k) {
            row.swap(c, pc);
        }
        perm.swap(c, pc);
        for i in c + 1..k {
            let f = m[i][c] / m[c][c];
            if f != 0.0 {
                for j in c..k {
                    m[i][j] -= f * m[c][j];
                }
                b[i] -= f * b[c];
            }
        }
    }
    let mut x = [0.0f64; 4];
    for c in (0..k).rev() {
        let s: f64 = (c + 1..k).map(|j| m[c][j] * x[j]).sum();
        x[c] = (b[c] - s) / m[c][c];
    }
    for c in 0..k {
        b[perm[c]] = x[c];
    }
    Ok(())
}

/// Kernel: solve `S Y T' - Y = C` in place (`C`, `p x q` column-major,
/// becomes `Y`), with `S` (`p x p`) and `T` (`q x q`) upper
/// quasi-triangular, column-major. Scratch: `pj`, `vj` of length at least
/// `2 p` (`p` when `q = 1`), `b1`, `b2` of lengths at least `p`, `q`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn quasi_triangular_stein(
    s: &[f64],
    p: usize,
    t: &[f64],
    q: usize,
    c: &mut [f64],
    pj: &mut [f64],
    vj: &mut [f64],
    b1: &mut [(usize, usize)],
    b2: &mut [(usize, usize)],
) -> Result<()> {
    let nb1 = blocks(s, p, b1);
    let nb2 = blocks(t, q, b2);
    for jb in (0..nb2).rev() {
        let (j0, qj) = b2[jb];
        // P = Y[:, l > j] T[j, l > j]' (p x qj).
        for cc in 0..qj {
            let col = &mut pj[cc * p..(cc + 1) * p];
            col.iter_mut().for_each(|x| *x = 0.0);
            for l in j0 + qj..q {
                let f = t[l * q + j0 + cc];
                if f != 0.0 {
                    for (x, y) in col.iter_mut().zip(&c[l * p..(l + 1) * p]) {
                        *x += y * f;
                    }
                }
            }
        }
        for ib in (0..nb1).rev() {
            let (i0, pi) = b1[ib];
            // rhs = C_ij - S_ii P_ij - sum_{k > i} S_ik V_kj
            let mut r = [0.0f64; 4];
            for cc in 0..qj {
                for rr in 0..pi {
                    let row = i0 + rr;
                    let mut acc = c[(j0 + cc) * p + row];
                    for k in i0..i0 + pi {
                        acc -= s[k * p + row] * pj[cc * p + k];
                    }
                    for k in i0 + pi..p {
                        acc -= s[k * p + row] * vj[cc * p + k];
                    }
                    r[rr + cc * pi] = acc;
                }
            }
            // (T_jj (x) S_ii - I) vec Y_ij = vec rhs
            let dim = pi * qj;
            let mut m = [[0.0f64; 4]; 4];
            let mut scale = 1.0f64;
            for cc in 0..qj {
                for rr in 0..pi {
                    let row = rr + cc * pi;
                    for b in 0..qj {
                        for a in 0..pi {
                            let col = a + b * pi;
                            m[row][col] = s[(i0 + a) * p + i0 + rr] * t[(j0 + b) * q + j0 + cc];
                            scale = scale.max(m[row][col].abs());
                        }
                    }
                    m[row][row] -= 1.0;
                }
            }
            small_solve(&mut m, &mut r, dim, scale)
                .map_err(|pivot| SdreError::SingularStein { pivot })?;
            for cc in 0..qj {
                for rr in 0..pi {
                    c[(j0 + cc) * p + i0 + rr] = r[rr + cc * pi];
                }
            }
            // V_ij = P_ij + Y_ij T_jj'
            for cc in 0..qj {
                for rr in 0..pi {
                    let row = i0 + rr;
                    let mut acc = pj[cc * p + row];
                    for l in 0..qj {
                        acc += c[(j0 + l) * p + row] * t[(j0 + l) * q + j0 + cc];
                    }
                    vj[cc * p + row] = acc;
                }
            }
        }
    }
    Ok(())
}

/// Largest eigenvalue modulus of a real Schur form `t` (`n x n`).
pub(crate) fn spectral_radius_schur(t: &[f64], n: usize) -> f64 {
    let mut rho = 0.0f64;
    let mut i = 0;
    while i < n {
        let size = if i + 1 < n && t[i * n + i + 1] != 0.0 {
            2
        } else {
            1
        };
        let (re, im) = block_eigenvalue(t, n, i, size);
        let m = if size == 2 && im == 0.0 {
            // A real pair left in a 2x2 block: the larger modulus of the two.
            let tr = t[i * n + i] + t[(i + 1) * n + i + 1];
            re.abs().max((tr - re).abs())
        } else {
            re.hypot(im)
        };
        rho = if m.is_nan() { f64::NAN } else { rho.max(m) };
        i += size;
    }
    rho
}

/// Bartels-Stewart Stein solver with a stored (balanced) real Schur
/// factorisation of a fixed matrix `A`: `A' X A - X = C`
/// ([`Self::solve_into`]) and `A X A' - X = C`
/// ([`Self::solve_transposed_into`]). The factorisation (balancing, Schur
/// form) is [`LyapunovSolver`]'s.
///
/// # Independent subsystems
/// When `A` is block diagonal after a permutation of the states (the
/// Scout's two arms, `decoupling.rs`), each block is factored by its own
/// solver, and a right-hand side with the same blocks is solved block by
/// block (the solution has the blocks' structure); any other right-hand
/// side is solved with the whole matrix's factorisation, made when first
/// needed. A block size met for the first time allocates its solver.
#[derive(Clone, Debug)]
pub struct SteinSolver<D: StateDim>
where
    DefaultAllocator: StateAlloc<D>,
{
    fact: LyapunovSolver<D>,
    /// `fact` holds the factorisation of `a` (else only the blocks do).
    fact_valid: bool,
    a: Mat<D>,
    /// `P T' P` (the reversed Schur form, upper quasi-triangular again).
    Tr: Mat<D>,
    tr_valid: bool,
    tmp: Mat<D>,
    pj: Mat<D>,
    vj: Mat<D>,
    b1: OVector<(usize, usize), D>,
    b2: OVector<(usize, usize), D>,
    /// Solvers of the independent subsystems of `a`, when it has several.
    split: Option<Blocks<Sub>>,
    several: bool,
    /// Smallest `|lambda mu - 1| / max(|lambda mu|, 1)` over eigenvalues
    /// `lambda`, `mu` of different subsystems (the pivots a whole-matrix
    /// solve would meet between them).
    cross_pivot: f64,
}

/// [`SteinSolver::cross_pivot`] of the blocks' eigenvalues.
fn cross_pivot(split: &Blocks<Sub>) -> f64 {
    let mut best = f64::INFINITY;
    for c1 in 0..split.count() {
        for c2 in 0..split.count() {
            if c1 == c2 {
                continue;
            }
            for &(a, b) in &split.block(c1).eig {
                for &(c, d) in &split.block(c2).eig {
                    let (re, im) = (a * c - b * d, a * d + b * c);
                    let piv = (re - 1.0).hypot(im) / re.hypot(im).max(1.0);
                    best = if piv.is_nan() { 0.0 } else { best.min(piv) };
                }
            }
        }
    }
    best
}

#[derive(Clone, Debug)]
struct Sub {
    solver: SteinSolver<Dyn>,
    c: DMatrix<f64>,
    x: DMatrix<f64>,
    /// The block's eigenvalues (each of a complex pair).
    eig: Vec<(f64, f64)>,
}

/// Every eigenvalue of the real Schur form `t` (`n x n`) into `out`.
fn eigenvalues_into(t: &[f64], n: usize, out: &mut Vec<(f64, f64)>) {
    out.clear();
    let mut i = 0;
    while i < n {
        if i + 1 < n && t[i * n + i + 1] != 0.0 {
            let (re, im) = block_eigenvalue(t, n, i, 2);
            if im == 0.0 {
                out.push((re, 0.0));
                out.push((t[i * n + i] + t[(i + 1) * n + i + 1] - re, 0.0));
            } else {
                out.push((re, im));
                out.push((re, -im));
            }
            i += 2;
        } else {
            out.push((t[i * n + i], 0.0));
            i += 1;
        }
    }
}

impl<D: StateDim> SteinSolver<D>
where
    DefaultAllocator: StateAlloc<D>,
{
    /// Factor `A` (balancing and real Schur form).
    pub fn new(A: &Mat<D>) -> Result<Self> {
        let n = A.nrows();
        check_shape("A", A, n, n)?;
        let mut s = Self::with(LyapunovSolver::new(A)?, A, true);
        s.refactor(A)?;
        Ok(s)
    }

    /// A solver holding the factorisation of `-I` (`n x n`), to be
    /// re-factored: the workspace form (`hewer.rs`).
    pub(crate) fn placeholder(n: usize) -> Result<Self> {
        let fact = LyapunovSolver::placeholder(n)?;
        let d = D::from_usize(n);
        let mut z = Mat::<D>::zeros_generic(d, d);
        for i in 0..n {
            z[(i, i)] = -1.0;
        }
        Ok(Self::with(fact, &z, true))
    }

    fn with(fact: LyapunovSolver<D>, A: &Mat<D>, decouple: bool) -> Self {
        let g = A.shape_generic().0;
        let n = A.nrows();
        Self {
            fact,
            fact_valid: true,
            a: A.clone(),
            Tr: A.clone(),
            tr_valid: false,
            tmp: A.clone(),
            pj: A.clone(),
            vj: A.clone(),
            b1: OVector::from_element_generic(g, U1, (0, 0)),
            b2: OVector::from_element_generic(g, U1, (0, 0)),
            split: (decouple && n > 1).then(|| Blocks::new(n)),
            several: false,
            cross_pivot: f64::INFINITY,
        }
    }

    /// Re-factor for a new matrix of the same size, reusing the storage.
    pub fn refactor(&mut self, A: &Mat<D>) -> Result<()> {
        let n = self.a.nrows();
        check_shape("A", A, n, n)?;
        check_finite("A", A)?;
        self.tr_valid = false;
        self.a.copy_from(A);
        self.several = false;
        if let Some(split) = self.split.as_mut() {
            self.several = split.split(
                &[A.as_slice()],
                |sub: &Sub| sub.c.nrows(),
                |k| {
                    let z = DMatrix::<f64>::zeros(k, k);
                    let mut stable = z.clone();
                    stable.fill_diagonal(-1.0);
                    Ok::<_, SdreError>(Sub {
                        solver: SteinSolver::<Dyn>::with(
                            LyapunovSolver::<Dyn>::new(&stable)?,
                            &stable,
                            false,
                        ),
                        c: z.clone(),
                        x: z,
                        eig: Vec::with_capacity(k),
                    })
                },
            )?;
            if self.several {
                for c in 0..split.count() {
                    let (part, sub) = split.block_mut(c);
                    part.gather(c, A.as_slice(), sub.c.as_mut_slice());
                    sub.solver.refactor(&sub.c)?;
                    let k = sub.c.nrows();
                    let (_, t) = sub.solver.fact.schur();
                    eigenvalues_into(t.as_slice(), k, &mut sub.eig);
                }
                self.cross_pivot = cross_pivot(split);
                self.fact_valid = false;
                return Ok(());
            }
        }
        self.fact_valid = true;
        self.fact.refactor(A)
    }

    /// Largest eigenvalue modulus of the factored matrix (from the Schur form).
    pub fn spectral_radius(&mut self) -> f64 {
        if let (true, Some(split)) = (self.several, self.split.as_mut()) {
            return (0..split.count())
                .map(|c| split.block_mut(c).1.solver.spectral_radius())
                .fold(0.0f64, |r, x| if x.is_nan() { f64::NAN } else { r.max(x) });
        }
        let n = self.tmp.nrows();
        let (_, T) = self.fact.schur();
        spectral_radius_schur(T.as_slice(), n)
    }

    /// Solve `A' X A - X = C` into `X` (the orientation of the DARE's
    /// Newton step). For symmetric `C` the symmetric solution is returned.
    pub fn solve_into(&mut self, C: &Mat<D>, X: &mut Mat<D>) -> Result<()> {
        self.solve_impl(C, X, false)
    }

    /// Solve `A X A' - X = C` into `X` (the orientation of `dlyap`).
    pub fn solve_transposed_into(&mut self, C: &Mat<D>, X: &mut Mat<D>) -> Result<()> {
        self.solve_impl(C, X, true)
    }

    /// Allocating form of [`Self::solve_into`].
    pub fn solve(&mut self, C: &Mat<D>) -> Result<Mat<D>> {
        let mut X = C.clone();
        self.solve_into(C, &mut X)?;
        Ok(X)
    }

    /// Allocating form of [`Self::solve_transposed_into`].
    pub fn solve_transposed(&mut self, C: &Mat<D>) -> Result<Mat<D>> {
        let mut X = C.clone();
        self.solve_transposed_into(C, &mut X)?;
        Ok(X)
    }

    fn solve_impl(&mut self, C: &Mat<D>, X: &mut Mat<D>, transposed: bool) -> Result<()> {
        let n = self.tmp.nrows();
        check_shape("C", C, n, n)?;
        check_shape("X", X, n, n)?;
        check_finite("C", C)?;
        if n == 0 {
            return Ok(());
        }
        if let (true, Some(split)) = (self.several, self.split.as_mut()) {
            if split.part.is_block_diagonal(C.as_slice()) {
                // The blocks between subsystems are zero only when their
                // equations are not singular.
                if self.cross_pivot <= 4.0 * f64::EPSILON {
                    return Err(SdreError::SingularStein {
                        pivot: self.cross_pivot,
                    });
                }
                X.iter_mut().for_each(|x| *x = 0.0);
                for c in 0..split.count() {
                    let (part, sub) = split.block_mut(c);
                    part.gather(c, C.as_slice(), sub.c.as_mut_slice());
                    sub.solver.solve_impl(&sub.c, &mut sub.x, transposed)?;
                    part.scatter(c, sub.x.as_slice(), X.as_mut_slice());
                }
                return Ok(());
            }
        }
        if !self.fact_valid {
            self.fact.refactor(&self.a)?;
            self.fact_valid = true;
        }
        let sym = crate::checks::is_exactly_symmetric(C);
        let (U, T, d, dinv) = self.fact.balanced_schur();
        if !transposed && !self.tr_valid {
            for j in 0..n {
                for i in 0..n {
                    self.Tr[(i, j)] = T[(n - 1 - j, n - 1 - i)];
                }
            }
            self.tr_valid = true;
        }
        // A = D Ab D^-1. A X A' - X = C: Xb = D^-1 X D^-1, Cb = D^-1 C D^-1.
        // A' X A - X = C: Xb = D X D, Cb = D C D.
        let (pre, post) = if transposed {
            (dinv.as_slice(), d.as_slice())
        } else {
            (d.as_slice(), dinv.as_slice())
        };
        for ((xj, cj), &fj) in X
            .as_mut_slice()
            .chunks_exact_mut(n)
            .zip(C.as_slice().chunks_exact(n))
            .zip(pre)
        {
            for ((x, c), &fi) in xj.iter_mut().zip(cj).zip(pre) {
                *x = c * (fi * fj);
            }
        }
        // Y = U' Cb U; T Y T' - Y = Y (transposed) or, reversed,
        // Tr (P Y P) Tr' - P Y P = P U' Cb U P.
        gemm(&mut self.tmp, Accum::Replace, U, Op::T, X, Op::N, 1.0);
        gemm(X, Accum::Replace, &self.tmp, Op::N, U, Op::N, 1.0);
        let t = if transposed {
            T
        } else {
            X.as_mut_slice().reverse();
            &self.Tr
        };
        quasi_triangular_stein(
            t.as_slice(),
            n,
            t.as_slice(),
            n,
            X.as_mut_slice(),
            self.pj.as_mut_slice(),
            self.vj.as_mut_slice(),
            self.b1.as_mut_slice(),
            self.b2.as_mut_slice(),
        )?;
        if !transposed {
            X.as_mut_slice().reverse();
        }
        // X = D U Y U' D (transposed) or D^-1 U Y U' D^-1.
        gemm(&mut self.tmp, Accum::Replace, U, Op::N, X, Op::N, 1.0);
        gemm(X, Accum::Replace, &self.tmp, Op::N, U, Op::T, 1.0);
        for (xj, &fj) in X.as_mut_slice().chunks_exact_mut(n).zip(post) {
            for (x, &fi) in xj.iter_mut().zip(post) {
                *x *= fi * fj;
            }
        }
        if sym {
            symmetrize(X);
        }
        if !X.iter().all(|x| x.is_finite()) {
            return Err(SdreError::SingularStein { pivot: 0.0 });
        }
        Ok(())
    }
}

/// The discrete Lyapunov equation `A X A' - X + Q = 0` (SciPy's
/// `solve_discrete_lyapunov(a, q)` for real `a`, python-control's
/// `dlyap(A, Q)`), by Bartels-Stewart. A unique solution exists when no
/// two eigenvalues of `A` have `lambda_i lambda_j = 1`; it is symmetric
/// for symmetric `Q`. `n = 0` gives the empty matrix.
pub fn dlyap<D: StateDim>(A: &Mat<D>, Q: &Mat<D>) -> Result<Mat<D>>
where
    DefaultAllocator: StateAlloc<D>,
{
    let n = A.nrows();
    check_shape("A", A, n, n)?;
    check_shape("Q", Q, n, n)?;
    check_finite("A", A)?;
    check_finite("Q", Q)?;
    if n == 0 {
        return Ok(Q.clone());
    }
    SteinSolver::new(A)?.solve_transposed(&(-Q))
}

/// The Stein (discrete Sylvester) equation `A X B' - X + C = 0` (`A`
/// n x n, `B` m x m, `C` n x m): python-control's `dlyap(A, Q, C)` with
/// its `Q` as `B`. Bartels-Stewart on the Schur forms `A = U S U'`,
/// `B = V T V'`. Singular when `lambda_i(A) mu_j(B) = 1` for some pair.
pub fn stein<N: StateDim, M: StateDim>(
    A: &Mat<N>,
    B: &Mat<M>,
    C: &OMatrix<f64, N, M>,
) -> Result<OMatrix<f64, N, M>>
where
    DefaultAllocator: StateAlloc<N> + StateAlloc<M> + Allocator<N, M> + Allocator<M, N>,
{
    let n = A.nrows();
    let m = B.nrows();
    check_shape("A", A, n, n)?;
    check_shape("B", B, m, m)?;
    check_shape("C", C, n, m)?;
    check_finite("A", A)?;
    check_finite("B", B)?;
    check_finite("C", C)?;
    if n == 0 || m == 0 {
        return Ok(C.clone());
    }
    let (U, Sa) = schur(A.clone(), "A (Stein)")?;
    let (V, Tb) = schur(B.clone(), "B (Stein)")?;
    let mut Y = -(U.tr_mul(C) * &V);
    let mut pj = vec![0.0; 2 * n];
    let mut vj = vec![0.0; 2 * n];
    let mut b1 = vec![(0usize, 0usize); n];
    let mut b2 = vec![(0usize, 0usize); m];
    quasi_triangular_stein(
        Sa.as_slice(),
        n,
        Tb.as_slice(),
        m,
        Y.as_mut_slice(),
        &mut pj,
        &mut vj,
        &mut b1,
        &mut b2,
    )?;
    let X = &U * Y * V.transpose();
    if !X.iter().all(|x| x.is_finite()) {
        return Err(SdreError::SingularStein { pivot: 0.0 });
    }
    Ok(X)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    #[test]
    fn kernel_on_triangular_blocks() {
        // S with a 2x2 block, T with a 2x2 block, against the Kronecker form.
        let s = DMatrix::from_row_slice(3, 3, &[0.5, 0.3, -0.2, -0.4, 0.5, 0.1, 0.0, 0.0, -0.7]);
        let t = DMatrix::from_row_slice(3, 3, &[0.2, 0.4, 0.3, 0.0, -0.6, 0.5, 0.0, -0.3, -0.6]);
        let c = DMatrix::from_fn(3, 3, |i, j| (i * 3 + j) as f64 - 4.0);
        let mut y = c.clone();
        let (mut pj, mut vj) = (vec![0.0; 6], vec![0.0; 6]);
        let (mut b1, mut b2) = (vec![(0, 0); 3], vec![(0, 0); 3]);
        quasi_triangular_stein(
            s.as_slice(),
            3,
            t.as_slice(),
            3,
            y.as_mut_slice(),
            &mut pj,
            &mut vj,
            &mut b1,
            &mut b2,
        )
        .unwrap();
        let r = &s * &y * t.transpose() - &y - &c;
        assert!(r.norm() < 1e-14 * c.norm(), "{}", r.norm());
    }
}
