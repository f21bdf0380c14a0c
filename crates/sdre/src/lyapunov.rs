//! Continuous Lyapunov and Sylvester equations by the Bartels-Stewart method
//! on the real Schur form.
//!
//! With `A = U T U'` (real Schur, `T` upper quasi-triangular with 1x1 and 2x2
//! diagonal blocks), `A'X + XA = C` becomes `T'Y + YT = U'CU`, `X = U Y U'`,
//! solved block by block (each block a 1x1 .. 4x4 linear system). The other
//! orientation `A X + X A' = C` (eq. 11) is reduced to the same kernel by
//! reversing the order of the Schur basis: with `P` the reversal permutation,
//! `P T' P` is again upper quasi-triangular and
//! `P (T Y + Y T') P = (P T' P)' (P Y P) + (P Y P)(P T' P)`.
//!
//! [`LyapunovSolver`] keeps the Schur factorisation so repeated solves with the
//! same matrix (the PSA of eqs. 36-37 and eq. 11) cost only the O(n^3)
//! triangular solve and four products.

#![allow(non_snake_case)]

use crate::balance::balance;
use crate::blas1::symmetrize;
use crate::checks::{check_finite, check_shape, max_real_part_schur, schur};
use crate::decoupling::Blocks;
use crate::dims::{Mat, StateAlloc, StateDim};
use crate::error::{Result, SdreError};
use crate::fixed_size::{self, SizedKernel};
use crate::gemm::{gemm, Accum, Op};
use nalgebra::allocator::Allocator;
use nalgebra::{DMatrix, DefaultAllocator, Dyn, OMatrix, OVector, U1};

/// Diagonal block starts and sizes of an upper quasi-triangular `p x p` slice.
pub(crate) fn blocks(t: &[f64], p: usize, out: &mut [(usize, usize)]) -> usize {
    let mut i = 0;
    let mut k = 0;
    while i < p {
        if i + 1 < p && t[i * p + i + 1] != 0.0 {
            out[k] = (i, 2);
            i += 2;
        } else {
            out[k] = (i, 1);
            i += 1;
        }
        k += 1;
    }
    k
}

/// Solve `a Z + Z b = r` for `Z` (`pi x qj`, `pi, qj <= 2`), `a` and `b` given
/// row-major as `[[f64; 2]; 2]`. Gaussian elimination with complete pivoting.
fn small_sylvester(
    a: &[[f64; 2]; 2],
    pi: usize,
    b: &[[f64; 2]; 2],
    qj: usize,
    r: &mut [f64; 4],
) -> std::result::Result<(), f64> {
    let dim = pi * qj;
    let mut m = [[0.0f64; 4]; 4];
    // vec(Z) index r + c*pi; (I kron a + b' kron I)
    for c in 0..qj {
        for rr in 0..pi {
            let row = rr + c * pi;
            for c2 in 0..qj {
                for r2 in 0..pi {
                    let col = r2 + c2 * pi;
                    let mut v = 0.0;
                    if c == c2 {
                        v += a[rr][r2];
                    }
                    if rr == r2 {
                        v += b[c2][c];
                    }
                    m[row][col] = v;
                }
            }
        }
    }
    let scale = m.iter().flatten().fold(0.0f64, |s, x| s.max(x.abs()));
    let mut perm = [0usize, 1, 2, 3];
    let mut minpiv = f64::INFINITY;
    for k in 0..dim {
        // complete pivoting
        let (mut pr, mut pc, mut best) = (k, k, -1.0);
        for (i, row) in m.iter().enumerate().take(dim).skip(k) {
            for (j, v) in row.iter().enumerate().take(dim).skip(k) {
                if v.abs() > best {
                    best = v.abs();
                    pr = i;
                    pc = j;
                }
            }
        }
        m.swap(k, pr);
        r.swap(k, pr);
        for row in m.iter_mut().take(dim) {
            row.swap(k, pc);
        }
        perm.swap(k, pc);
        minpiv = minpiv.min(best);
        if best <= f64::EPSILON * scale.max(f64::MIN_POSITIVE) * 4.0 || best == 0.0 {
            return Err(best / scale.max(f64::MIN_POSITIVE));
        }
        for i in k + 1..dim {
            let f = m[i][k] / m[k][k];
            if f != 0.0 {
                for j in k..dim {
                    m[i][j] -= f * m[k][j];
                }
                r[i] -= f * r[k];
            }
        }
    }
    let mut x = [0.0f64; 4];
    for k in (0..dim).rev() {
        let s: f64 = (k + 1..dim).map(|j| m[k][j] * x[j]).sum();
        x[k] = (r[k] - s) / m[k][k];
    }
    for k in 0..dim {
        r[perm[k]] = x[k];
    }
    Ok(())
}

/// Kernel: solve `T1' Y + Y T2 = C` in place (`C` becomes `Y`), with `T1`
/// (`p x p`) and `T2` (`q x q`) upper quasi-triangular, `C` `p x q`, all
/// column-major. `b1`, `b2` are scratch of lengths at least `p`, `q`; `yt`
/// (length `p q`) receives `Y'` so both inner products run over contiguous
/// memory. With `symmetric` (only valid for `T1 = T2` and symmetric `C`) the
/// blocks above the diagonal are copied from below, halving the work.
/// The control loop's sizes (with `p = q`) run copies with the size a
/// compile-time constant (`fixed_size.rs`).
#[allow(clippy::too_many_arguments)]
pub(crate) fn quasi_triangular_sylvester(
    t1: &[f64],
    p: usize,
    t2: &[f64],
    q: usize,
    c: &mut [f64],
    yt: &mut [f64],
    b1: &mut [(usize, usize)],
    b2: &mut [(usize, usize)],
    symmetric: bool,
) -> Result<()> {
    fixed_size::run(QuasiTriangularSylvester {
        t1,
        p,
        t2,
        q,
        c,
        yt,
        b1,
        b2,
        symmetric,
    })
}

/// The operands of one [`quasi_triangular_sylvester`].
struct QuasiTriangularSylvester<'a> {
    t1: &'a [f64],
    p: usize,
    t2: &'a [f64],
    q: usize,
    c: &'a mut [f64],
    yt: &'a mut [f64],
    b1: &'a mut [(usize, usize)],
    b2: &'a mut [(usize, usize)],
    symmetric: bool,
}

impl SizedKernel for QuasiTriangularSylvester<'_> {
    type Output = Result<()>;

    fn order(&self) -> Option<usize> {
        (self.p == self.q).then_some(self.p)
    }

    #[inline(always)]
    fn fixed<const N: usize, const NN: usize>(self) -> Result<()> {
        let s = self;
        sylvester_kernel(
            &s.t1[..NN],
            N,
            &s.t2[..NN],
            N,
            &mut s.c[..NN],
            &mut s.yt[..NN],
            s.b1,
            s.b2,
            s.symmetric,
        )
    }

    #[inline(always)]
    fn general(self) -> Result<()> {
        let s = self;
        sylvester_kernel(s.t1, s.p, s.t2, s.q, s.c, s.yt, s.b1, s.b2, s.symmetric)
    }
}

#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn sylvester_kernel(
    t1: &[f64],
    p: usize,
    t2: &[f64],
    q: usize,
    c: &mut [f64],
    yt: &mut [f64],
    b1: &mut [(usize, usize)],
    b2: &mut [(usize, usize)],
    symmetric: bool,
) -> Result<()> {
    let nb1 = blocks(t1, p, b1);
    let nb2 = blocks(t2, q, b2);
    for (jb, &(j0, qj)) in b2.iter().take(nb2).enumerate() {
        for (ib, &(i0, pi)) in b1.iter().take(nb1).enumerate() {
            if symmetric && ib < jb {
                for cc in 0..qj {
                    for rr in 0..pi {
                        let v = c[(i0 + rr) * p + j0 + cc];
                        c[(j0 + cc) * p + i0 + rr] = v;
                        yt[(i0 + rr) * q + j0 + cc] = v;
                    }
                }
                continue;
            }
            let mut r = [0.0f64; 4];
            for cc in 0..qj {
                for rr in 0..pi {
                    let (i, j) = (i0 + rr, j0 + cc);
                    // C[i, j] - sum_{k < i0} T1[k, i] Y[k, j] - sum_{l < j0} Y[i, l] T2[l, j]
                    let t1i = &t1[i * p..i * p + i0];
                    let yj = &c[j * p..j * p + i0];
                    let s1 = crate::blas1::dot(t1i, yj);
                    let t2j = &t2[j * q..j * q + j0];
                    let yi = &yt[i * q..i * q + j0];
                    let s2 = crate::blas1::dot(t2j, yi);
                    r[rr + cc * pi] = c[j * p + i] - s1 - s2;
                }
            }
            if pi == 1 && qj == 1 {
                let d = t1[i0 * p + i0] + t2[j0 * q + j0];
                let scale = t1[i0 * p + i0]
                    .abs()
                    .max(t2[j0 * q + j0].abs())
                    .max(f64::MIN_POSITIVE);
                if d.abs() <= 4.0 * f64::EPSILON * scale {
                    return Err(SdreError::SingularSylvester {
                        pivot: d.abs() / scale,
                    });
                }
                r[0] /= d;
            } else {
                let mut a = [[0.0f64; 2]; 2];
                for (rr, row) in a.iter_mut().enumerate().take(pi) {
                    for (r2, v) in row.iter_mut().enumerate().take(pi) {
                        // a = T1[block,block]'  => a[rr][r2] = T1[i0+r2, i0+rr]
                        *v = t1[(i0 + rr) * p + i0 + r2];
                    }
                }
                let mut b = [[0.0f64; 2]; 2];
                for (cc, row) in b.iter_mut().enumerate().take(qj) {
                    for (c2, v) in row.iter_mut().enumerate().take(qj) {
                        *v = t2[(j0 + c2) * q + j0 + cc];
                    }
                }
                small_sylvester(&a, pi, &b, qj, &mut r)
                    .map_err(|pivot| SdreError::SingularSylvester { pivot })?;
            }
            for cc in 0..qj {
                for rr in 0..pi {
                    let v = r[rr + cc * pi];
                    c[(j0 + cc) * p + i0 + rr] = v;
                    yt[(i0 + rr) * q + j0 + cc] = v;
                }
            }
        }
    }
    Ok(())
}

/// Bartels-Stewart Lyapunov solver with a stored real Schur factorisation of
/// a fixed matrix `A` (`A = U T U'`).
///
/// Used for the Newton-Kleinman steps (`A_cl'X + X A_cl = -(Q + K S K)`), for
/// `E` of eq. (11) (`A_cl E + E A_cl' = S`) and for all PSA terms (eqs. 36-37),
/// which share one closed-loop matrix.
#[derive(Clone, Debug)]
pub struct LyapunovSolver<D: StateDim>
where
    DefaultAllocator: StateAlloc<D>,
{
    U: Mat<D>,
    T: Mat<D>,
    /// `P T' P`: Schur form for the transposed orientation.
    Tr: Mat<D>,
    tmp: Mat<D>,
    yt: Mat<D>,
    /// Diagonal balancing `A = D Ab D^-1` (powers of 2), stored as the diagonal of D.
    d: OVector<f64, D>,
    /// `1 / d` (exact: powers of 2).
    dinv: OVector<f64, D>,
    b1: OVector<(usize, usize), D>,
    b2: OVector<(usize, usize), D>,
    /// Independent subsystems of `A` (`decoupling.rs`), when it has more
    /// than one and `decouple` is set.
    split: Option<Blocks<Subsystem>>,
    decouple: bool,
    /// Balance `A` before the Schur form (else `d = dinv = 1`).
    balancing: bool,
    /// `U`, `T`, `d`, `dinv` hold the whole factorisation (assembled lazily
    /// from the components' after a split factorisation).
    assembled: bool,
    /// `Tr` matches `T`.
    tr_valid: bool,
}

/// The solver of one independent subsystem, with its right-hand side and
/// solution buffers.
#[derive(Clone, Debug)]
struct Subsystem {
    solver: LyapunovSolver<Dyn>,
    c: DMatrix<f64>,
    x: DMatrix<f64>,
}

impl<D: StateDim> LyapunovSolver<D>
where
    DefaultAllocator: StateAlloc<D>,
{
    /// Factor `A` (real Schur form).
    pub fn new(A: &Mat<D>) -> Result<Self> {
        Self::with_decoupling(A, true, true)
    }

    /// Factor `A` (real Schur form) without balancing: `A = U T U'` with
    /// `U` orthogonal, so the solve is backward stable for the equation as
    /// given (the one-shot [`lyapunov`]). The balanced factorisation of
    /// [`Self::new`] (`A = (D U) T (D U)^-1`) is what the exponential on
    /// the Schur form needs (`balanced_schur`, the finite-horizon gain);
    /// its solve is backward stable for the balanced equation, and the
    /// residual of the given one is larger by up to the spread of `D`
    /// (on the coupled closed loops of `py/bench/bench_dense.py` 2 to 4
    /// times).
    pub fn without_balancing(A: &Mat<D>) -> Result<Self> {
        Self::with_decoupling(A, true, false)
    }

    /// A solver holding the factorisation of `-I` (`n x n`) that splits the
    /// matrices it is later re-factored for: the workspace form.
    pub(crate) fn placeholder(n: usize) -> Result<Self> {
        // The factorisation of -I written out (U = I, T = -I, no balancing
        // scale): what `refactor` computes for it, without its O(n^3) passes.
        let d = D::from_usize(n);
        let g = d;
        let mut T = Mat::<D>::zeros_generic(d, d);
        let mut U = T.clone();
        for i in 0..n {
            T[(i, i)] = -1.0;
            U[(i, i)] = 1.0;
        }
        Ok(Self {
            U,
            Tr: T.clone(),
            tmp: T.clone(),
            yt: T.clone(),
            T,
            dinv: OVector::from_element_generic(g, U1, 1.0),
            d: OVector::from_element_generic(g, U1, 1.0),
            b1: OVector::from_element_generic(g, U1, (0, 0)),
            b2: OVector::from_element_generic(g, U1, (0, 0)),
            split: Some(Blocks::new(n)),
            decouple: true,
            balancing: true,
            assembled: true,
            tr_valid: false,
        })
    }

    fn with_decoupling(A: &Mat<D>, decouple: bool, balancing: bool) -> Result<Self> {
        let n = A.nrows();
        check_shape("A", A, n, n)?;
        let g = A.shape_generic().0;
        let mut s = Self {
            U: A.clone(),
            T: A.clone(),
            Tr: A.clone(),
            tmp: A.clone(),
            yt: A.clone(),
            dinv: OVector::from_element_generic(g, U1, 1.0),
            d: OVector::from_element_generic(g, U1, 1.0),
            b1: OVector::from_element_generic(g, U1, (0, 0)),
            b2: OVector::from_element_generic(g, U1, (0, 0)),
            split: None,
            decouple,
            balancing,
            assembled: false,
            tr_valid: false,
        };
        if decouple {
            s.split = Some(Blocks::new(n));
        }
        s.refactor(A)?;
        Ok(s)
    }

    /// Re-factor for a new matrix of the same size, reusing the storage
    /// (allocation-free, except the first time `A` splits into components
    /// of sizes not met before).
    ///
    /// When `A` is block diagonal after a permutation of the states
    /// (independent subsystems, `decoupling.rs`), each block is factored on
    /// its own and the Schur form is assembled from the blocks'.
    pub fn refactor(&mut self, A: &Mat<D>) -> Result<()> {
        let n = self.U.nrows();
        check_shape("A", A, n, n)?;
        check_finite("A", A)?;
        if self.decouple && n > 1 {
            let split = self.split.get_or_insert_with(|| Blocks::new(n));
            let balancing = self.balancing;
            let several = split.split(
                &[A.as_slice()],
                |sub: &Subsystem| sub.c.nrows(),
                |k| {
                    let mut stable = DMatrix::zeros(k, k);
                    stable.fill_diagonal(-1.0);
                    Ok::<_, SdreError>(Subsystem {
                        solver: LyapunovSolver::<Dyn>::with_decoupling(&stable, false, balancing)?,
                        c: stable.clone(),
                        x: stable,
                    })
                },
            )?;
            if several {
                return self.refactor_split(A);
            }
        }
        self.tmp.copy_from(A);
        if self.balancing {
            balance(&mut self.tmp, &mut self.d);
        } else {
            self.d.fill(1.0);
        }
        for (v, d) in self.dinv.iter_mut().zip(self.d.iter()) {
            *v = 1.0 / d;
        }
        self.T.copy_from(&self.tmp);
        self.assembled = false;
        self.tr_valid = false;
        if !crate::schur::real_schur(self.T.as_mut_slice(), self.U.as_mut_slice(), n) {
            // Rare: the retries of `checks::schur` (allocating).
            let (U, T) = schur(self.tmp.clone(), "A (Lyapunov)")?;
            self.U = U;
            self.T = T;
        }
        self.assembled = true;
        Ok(())
    }

    /// Factor each component of `A`; the whole factorisation is assembled
    /// only when asked for ([`Self::assemble`]).
    fn refactor_split(&mut self, A: &Mat<D>) -> Result<()> {
        let Some(split) = self.split.as_mut() else {
            return Ok(());
        };
        self.assembled = false;
        self.tr_valid = false;
        for c in 0..split.count() {
            let (part, sub) = split.block_mut(c);
            part.gather(c, A.as_slice(), sub.c.as_mut_slice());
            sub.solver.refactor(&sub.c)?;
        }
        Ok(())
    }

    /// Assemble `U = P' diag(U_c)`, `T = diag(T_c)` and the balancing from
    /// the components' factorisations (`A = (D U) T (D U)^-1` holds for the
    /// whole matrix because it holds for every block).
    fn assemble(&mut self) {
        if self.assembled {
            return;
        }
        self.assembled = true;
        let Some(split) = self.split.as_ref() else {
            return;
        };
        // (Assignment loops: nalgebra's `fill` is slow on fixed sizes.)
        for (u, t) in self.U.iter_mut().zip(self.T.iter_mut()) {
            *u = 0.0;
            *t = 0.0;
        }
        let mut off = 0;
        for c in 0..split.count() {
            let sub = split.block(c);
            let states = split.part.states(c);
            let k = states.len();
            let (u, t) = (&sub.solver.U, &sub.solver.T);
            for j in 0..k {
                for (i, &si) in states.iter().enumerate() {
                    self.U[(si, off + j)] = u[(i, j)];
                    self.T[(off + i, off + j)] = t[(i, j)];
                }
            }
            for (i, &si) in states.iter().enumerate() {
                self.d[si] = sub.solver.d[i];
                self.dinv[si] = sub.solver.dinv[i];
            }
            off += k;
        }
    }

    fn fill_reversed(&mut self) {
        self.tr_valid = true;
        let n = self.T.nrows();
        for j in 0..n {
            for i in 0..n {
                self.Tr[(i, j)] = self.T[(n - 1 - j, n - 1 - i)];
            }
        }
    }

    /// Largest real part of the eigenvalues of the factored matrix (free from the Schur form).
    pub fn max_real_part(&self) -> f64 {
        match self.split.as_ref() {
            Some(split) if !self.assembled && split.count() > 1 => (0..split.count())
                .map(|c| split.block(c).solver.max_real_part())
                .fold(f64::NEG_INFINITY, f64::max),
            _ => max_real_part_schur(&self.T),
        }
    }

    /// The Schur vectors `U` and quasi-triangular `T` with `Ab = U T U'`,
    /// `Ab = D^-1 A D` the balanced matrix (assembled from the components'
    /// factorisations after a split one).
    pub fn schur(&mut self) -> (&Mat<D>, &Mat<D>) {
        self.assemble();
        (&self.U, &self.T)
    }

    /// The balanced factorisation `A = (D U) T (D U)^-1`: `U`, `T` and the
    /// diagonals of `D` and `D^-1` (powers of 2).
    #[allow(clippy::type_complexity)]
    pub(crate) fn balanced_schur(
        &mut self,
    ) -> (&Mat<D>, &Mat<D>, &OVector<f64, D>, &OVector<f64, D>) {
        self.assemble();
        (&self.U, &self.T, &self.d, &self.dinv)
    }

    /// Solve `A'X + X A = C` (the Newton-Kleinman and PSA form, eqs. 36-37)
    /// into `X`. For symmetric `C` the symmetric solution is returned.
    pub fn solve_into(&mut self, C: &Mat<D>, X: &mut Mat<D>) -> Result<()> {
        self.solve_impl(C, X, false)
    }

    /// Solve `A X + X A' = C` (the orientation of eq. 11) into `X`.
    pub fn solve_transposed_into(&mut self, C: &Mat<D>, X: &mut Mat<D>) -> Result<()> {
        self.solve_impl(C, X, true)
    }

    /// Allocating convenience form of [`Self::solve_into`].
    pub fn solve(&mut self, C: &Mat<D>) -> Result<Mat<D>> {
        let mut X = C.clone();
        self.solve_into(C, &mut X)?;
        Ok(X)
    }

    /// Allocating convenience form of [`Self::solve_transposed_into`].
    pub fn solve_transposed(&mut self, C: &Mat<D>) -> Result<Mat<D>> {
        let mut X = C.clone();
        self.solve_transposed_into(C, &mut X)?;
        Ok(X)
    }

    fn solve_impl(&mut self, C: &Mat<D>, X: &mut Mat<D>, transposed: bool) -> Result<()> {
        let n = self.U.nrows();
        check_shape("C", C, n, n)?;
        check_shape("X", X, n, n)?;
        check_finite("C", C)?;
        if n == 0 {
            return Ok(());
        }
        // Decoupled A and a right-hand side with the same blocks: solve
        // block by block (the solution has the blocks' structure).
        if let Some(split) = self.split.as_mut() {
            if split.count() > 1 && split.part.is_block_diagonal(C.as_slice()) {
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
        self.assemble();
        if transposed && !self.tr_valid {
            self.fill_reversed();
        }
        let sym = crate::checks::is_exactly_symmetric(C);
        // Balanced right-hand side: D C D (A'X + XA = C) or D^-1 C D^-1 (A X + X A' = C).
        let (pre, post) = if transposed {
            (self.dinv.as_slice(), self.d.as_slice())
        } else {
            (self.d.as_slice(), self.dinv.as_slice())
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
        // X = U' C U
        gemm(&mut self.tmp, Accum::Replace, &self.U, Op::T, X, Op::N, 1.0);
        gemm(X, Accum::Replace, &self.tmp, Op::N, &self.U, Op::N, 1.0);
        let t = if transposed {
            X.as_mut_slice().reverse();
            &self.Tr
        } else {
            &self.T
        };
        quasi_triangular_sylvester(
            t.as_slice(),
            n,
            t.as_slice(),
            n,
            X.as_mut_slice(),
            self.yt.as_mut_slice(),
            self.b1.as_mut_slice(),
            self.b2.as_mut_slice(),
            sym,
        )?;
        if transposed {
            X.as_mut_slice().reverse();
        }
        // X = U Y U'
        gemm(&mut self.tmp, Accum::Replace, &self.U, Op::N, X, Op::N, 1.0);
        gemm(X, Accum::Replace, &self.tmp, Op::N, &self.U, Op::T, 1.0);
        for (xj, &fj) in X.as_mut_slice().chunks_exact_mut(n).zip(post) {
            for (x, &fi) in xj.iter_mut().zip(post) {
                *x *= fi * fj;
            }
        }
        if sym {
            symmetrize(X);
        }
        if !X.iter().all(|x| x.is_finite()) {
            return Err(SdreError::SingularSylvester { pivot: 0.0 });
        }
        Ok(())
    }
}

/// Solve the continuous Lyapunov equation `A'X + X A = C` (Bartels-Stewart on
/// the unbalanced Schur form: [`LyapunovSolver::without_balancing`]).
pub fn lyapunov<D: StateDim>(A: &Mat<D>, C: &Mat<D>) -> Result<Mat<D>>
where
    DefaultAllocator: StateAlloc<D>,
{
    LyapunovSolver::without_balancing(A)?.solve(C)
}

/// Solve the Sylvester equation `A X + X B = C` (`A` n x n, `B` m x m, `C` n x m)
/// by Bartels-Stewart: Schur forms `A' = V S V'` and `B = W T W'` give
/// `S' Y + Y T = V'CW`, `X = V Y W'`.
pub fn sylvester<N: StateDim, M: StateDim>(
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
    let (V, Sa) = schur(A.transpose(), "A' (Sylvester)")?;
    let (W, Tb) = schur(B.clone(), "B (Sylvester)")?;
    let mut Y = V.tr_mul(C) * &W;
    let mut b1 = vec![(0usize, 0usize); n];
    let mut b2 = vec![(0usize, 0usize); m];
    let mut yt = vec![0.0; n * m];
    quasi_triangular_sylvester(
        Sa.as_slice(),
        n,
        Tb.as_slice(),
        m,
        Y.as_mut_slice(),
        &mut yt,
        &mut b1,
        &mut b2,
        false,
    )?;
    let X = &V * Y * W.transpose();
    if !X.iter().all(|x| x.is_finite()) {
        return Err(SdreError::SingularSylvester { pivot: 0.0 });
    }
    Ok(X)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, Matrix3};

    #[test]
    fn scalar_lyapunov() {
        let a = Matrix3::from_diagonal(&nalgebra::Vector3::new(-1.0, -2.0, -4.0));
        let c = Matrix3::identity() * -1.0;
        let x = lyapunov(&a, &c).unwrap();
        for (i, d) in [1.0, 2.0, 4.0].iter().enumerate() {
            assert!((x[(i, i)] - 1.0 / (2.0 * d)).abs() < 1e-15);
        }
    }

    #[test]
    fn transposed_orientation() {
        let a = DMatrix::from_row_slice(3, 3, &[-1.0, 2.0, 0.5, -3.0, -1.0, 0.2, 0.0, 0.3, -2.0]);
        let c = DMatrix::from_row_slice(3, 3, &[1.0, 0.2, 0.1, 0.2, 2.0, 0.3, 0.1, 0.3, 3.0]);
        let mut s = LyapunovSolver::new(&a).unwrap();
        let x = s.solve_transposed(&c).unwrap();
        let r = &a * &x + &x * a.transpose() - &c;
        assert!(r.norm() < 1e-13 * c.norm(), "{}", r.norm());
        let y = s.solve(&c).unwrap();
        let r = a.transpose() * &y + &y * &a - &c;
        assert!(r.norm() < 1e-13 * c.norm(), "{}", r.norm());
    }
}
