//! Independent subsystems: the connected components of a problem's coupling
//! graph.
//!
//! Two states `i`, `j` are coupled when any of the given matrices has a
//! non-zero `(i, j)` or `(j, i)` entry. When the graph falls apart into
//! components (the Scout's two arms are dynamically independent, so its SDC
//! matrices `A`, `S = B R^-1 B'` and `Q` of eqs. 48-50 are block diagonal in a
//! permuted state order), every equation of this crate splits exactly:
//!
//! * CARE (eq. 6): `K = diag(K_1, .., K_k)` in that order, `K_c` the
//!   stabilising solution of component `c`'s own CARE (the block-diagonal
//!   `K` solves the whole equation, and `A - S K` is Hurwitz iff every block
//!   is, so by uniqueness it is the stabilising solution);
//! * Lyapunov/Sylvester (eqs. 11, 36-37): the real Schur form of a block
//!   diagonal matrix is the block diagonal of the components' Schur forms,
//!   and a right-hand side with the same block structure gives a solution
//!   with it.
//!
//! Solving `k` components of size `n_c` costs `sum n_c^3` instead of
//! `(sum n_c)^3`: a quarter for the Scout's 6 + 6 states. Zero means exactly
//! zero here; an entry of 1e-300 couples. Finding the components costs one
//! pass over the matrices and a union-find, and allocates nothing after
//! [`Partition::new`].

use crate::fixed_size::{self, SizedKernel};

/// A partition of `0..n` into the components of a coupling graph, states of
/// each component in increasing order, components ordered by their first
/// state.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Partition {
    n: usize,
    /// Union-find parents, then the new labels, during [`Self::update`].
    parent: Vec<usize>,
    /// Scratch labels of the union-find path.
    label: Vec<usize>,
    /// Component of each state.
    comp: Vec<usize>,
    /// States grouped by component.
    order: Vec<usize>,
    /// `order[starts[c]..starts[c + 1]]` are the states of component `c`.
    starts: Vec<usize>,
}

impl Partition {
    /// The trivial partition (one component) of `0..n`.
    pub(crate) fn new(n: usize) -> Self {
        let mut p = Self {
            n,
            parent: (0..n).collect(),
            label: vec![0; n],
            comp: vec![0; n],
            order: (0..n).collect(),
            starts: Vec::with_capacity(n + 1),
        };
        p.starts.push(0);
        p.starts.push(n);
        p
    }

    /// Number of components.
    pub(crate) fn count(&self) -> usize {
        self.starts.len() - 1
    }

    /// States of component `c`, increasing.
    pub(crate) fn states(&self, c: usize) -> &[usize] {
        &self.order[self.starts[c]..self.starts[c + 1]]
    }

    /// Recompute from the non-zero pattern of the column-major `n x n`
    /// matrices in `mats`. Returns `true` when the partition changed.
    pub(crate) fn update(&mut self, mats: &[&[f64]]) -> bool {
        let n = self.n;
        if n <= 64 {
            self.label_by_bitsets(mats);
        } else {
            self.label_by_union_find(mats);
        }
        if self.parent == self.comp {
            return false;
        }
        self.comp.copy_from_slice(&self.parent);
        let count = self.comp.iter().max().map_or(0, |c| c + 1);
        // Counting sort of the states by component.
        self.starts.clear();
        self.starts.resize(count + 1, 0);
        for &c in &self.comp {
            self.starts[c + 1] += 1;
        }
        for c in 0..count {
            self.starts[c + 1] += self.starts[c];
        }
        // `parent` as the insertion cursors.
        self.parent[..count].copy_from_slice(&self.starts[..count]);
        for i in 0..n {
            let c = self.comp[i];
            self.order[self.parent[c]] = i;
            self.parent[c] += 1;
        }
        true
    }

    /// Component labels into `parent` (components numbered by their first
    /// state), for `n <= 64`: the adjacency of each state as a bit set, the
    /// components by repeated neighbourhood unions. Branch-free scan.
    fn label_by_bitsets(&mut self, mats: &[&[f64]]) {
        let n = self.n;
        let mut adj = [0u64; 64];
        for m in mats {
            fixed_size::run(Pattern {
                m,
                n,
                adj: &mut adj,
            });
        }
        // Symmetrise: column j's rows couple to j, and j to them.
        let mut sym = adj;
        for (j, a) in adj.iter().enumerate().take(n) {
            let mut b = *a;
            while b != 0 {
                let i = b.trailing_zeros() as usize;
                sym[i] |= 1 << j;
                b &= b - 1;
            }
        }
        let all = if n == 64 { u64::MAX } else { (1u64 << n) - 1 };
        let mut seen = 0u64;
        let mut label = 0;
        while seen != all {
            let first = (!seen & all).trailing_zeros() as usize;
            let mut comp = 1u64 << first;
            loop {
                let mut grown = comp;
                let mut b = comp;
                while b != 0 {
                    grown |= sym[b.trailing_zeros() as usize];
                    b &= b - 1;
                }
                grown &= all;
                if grown == comp {
                    break;
                }
                comp = grown;
            }
            let mut b = comp;
            while b != 0 {
                self.parent[b.trailing_zeros() as usize] = label;
                b &= b - 1;
            }
            seen |= comp;
            label += 1;
        }
    }

    /// Component labels into `parent` for any `n`: union-find, roots kept
    /// at the smallest state, labels in order of the roots.
    fn label_by_union_find(&mut self, mats: &[&[f64]]) {
        let n = self.n;
        for (i, p) in self.parent.iter_mut().enumerate() {
            *p = i;
        }
        for m in mats {
            for j in 0..n {
                for i in 0..n {
                    if m[j * n + i] != 0.0 && i != j {
                        self.union(i, j);
                    }
                }
            }
        }
        // A root is its component's smallest state, so it is met (and
        // labelled, in `order`) before the other states of its component.
        let mut count = 0;
        for i in 0..n {
            let r = self.find(i);
            if r == i {
                self.order[i] = count;
                count += 1;
            }
        }
        // Roots change only by `find`'s path halving, which keeps them.
        for i in 0..n {
            let r = self.find(i);
            self.label[i] = self.order[r];
        }
        self.parent.copy_from_slice(&self.label);
    }

    fn find(&mut self, mut i: usize) -> usize {
        while self.parent[i] != i {
            self.parent[i] = self.parent[self.parent[i]];
            i = self.parent[i];
        }
        i
    }

    /// Union keeping the smaller index as the root, so every root is its
    /// component's smallest state.
    fn union(&mut self, a: usize, b: usize) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra < rb {
            self.parent[rb] = ra;
        } else if rb < ra {
            self.parent[ra] = rb;
        }
    }

    /// True when the column-major `n x n` matrix `m` couples no two
    /// components (every non-zero entry lies in a diagonal block).
    pub(crate) fn is_block_diagonal(&self, m: &[f64]) -> bool {
        let n = self.n;
        (0..n).all(|j| {
            m[j * n..(j + 1) * n]
                .iter()
                .enumerate()
                .all(|(i, v)| *v == 0.0 || self.comp[i] == self.comp[j])
        })
    }

    /// Copy component `c`'s diagonal block of the `n x n` matrix `m` into
    /// the column-major `k x k` slice `out` (`k` the component's size).
    pub(crate) fn gather(&self, c: usize, m: &[f64], out: &mut [f64]) {
        let n = self.n;
        let s = self.states(c);
        let k = s.len();
        for (jj, &j) in s.iter().enumerate() {
            for (ii, &i) in s.iter().enumerate() {
                out[jj * k + ii] = m[j * n + i];
            }
        }
    }

    /// Write the column-major `k x k` block `sub` into component `c`'s
    /// diagonal block of the `n x n` matrix `m` (other entries untouched).
    pub(crate) fn scatter(&self, c: usize, sub: &[f64], m: &mut [f64]) {
        let n = self.n;
        let s = self.states(c);
        let k = s.len();
        for (jj, &j) in s.iter().enumerate() {
            for (ii, &i) in s.iter().enumerate() {
                m[j * n + i] = sub[jj * k + ii];
            }
        }
    }
}

/// The solvers of the independent blocks of one problem: the partition and
/// a pool of per-block solvers `T`, reused when the partition changes (a
/// solver is created only for a block size not met before).
#[derive(Clone, Debug)]
pub(crate) struct Blocks<T> {
    pub(crate) part: Partition,
    pool: Vec<T>,
    /// Pool index of each block.
    active: Vec<usize>,
}

impl<T> Blocks<T> {
    pub(crate) fn new(n: usize) -> Self {
        Self {
            part: Partition::new(n),
            pool: Vec::new(),
            active: Vec::with_capacity(n),
        }
    }

    /// Find the blocks of the column-major `n x n` matrices `mats`; `true`
    /// when there are several, each then with a pool solver of its size
    /// (`size` of a solver, `make` one for a size).
    pub(crate) fn split<E>(
        &mut self,
        mats: &[&[f64]],
        size: impl Fn(&T) -> usize,
        mut make: impl FnMut(usize) -> Result<T, E>,
    ) -> Result<bool, E> {
        let changed = self.part.update(mats);
        if self.part.count() < 2 {
            return Ok(false);
        }
        if changed || self.active.is_empty() {
            self.active.clear();
            for c in 0..self.part.count() {
                let k = self.part.states(c).len();
                let free = (0..self.pool.len())
                    .find(|i| size(&self.pool[*i]) == k && !self.active.contains(i));
                let i = match free {
                    Some(i) => i,
                    None => {
                        self.pool.push(make(k)?);
                        self.pool.len() - 1
                    }
                };
                self.active.push(i);
            }
        }
        Ok(true)
    }

    /// Number of blocks of the last [`Self::split`].
    pub(crate) fn count(&self) -> usize {
        self.part.count()
    }

    /// The partition and block `c`'s solver.
    pub(crate) fn block_mut(&mut self, c: usize) -> (&Partition, &mut T) {
        (&self.part, &mut self.pool[self.active[c]])
    }

    /// Block `c`'s solver.
    pub(crate) fn block(&self, c: usize) -> &T {
        &self.pool[self.active[c]]
    }
}

/// The operands of one [`pattern`] scan.
struct Pattern<'a> {
    m: &'a [f64],
    n: usize,
    adj: &'a mut [u64; 64],
}

impl SizedKernel for Pattern<'_> {
    type Output = ();

    fn order(&self) -> Option<usize> {
        Some(self.n)
    }

    #[inline(always)]
    fn fixed<const N: usize, const NN: usize>(self) {
        pattern(&self.m[..NN], N, self.adj)
    }

    #[inline(always)]
    fn general(self) {
        pattern(self.m, self.n, self.adj)
    }
}

/// `adj[j] |= ` the bit set of the non-zero rows of column `j` (`n <= 64`).
#[inline(always)]
fn pattern(m: &[f64], n: usize, adj: &mut [u64; 64]) {
    for (j, col) in m[..n * n].chunks_exact(n).enumerate() {
        let mut bits = 0u64;
        for (i, v) in col.iter().enumerate() {
            bits |= ((*v != 0.0) as u64) << i;
        }
        adj[j] |= bits;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dense(n: usize, nz: &[(usize, usize)]) -> Vec<f64> {
        let mut m = vec![0.0; n * n];
        for i in 0..n {
            m[i * n + i] = 1.0;
        }
        for &(i, j) in nz {
            m[j * n + i] = 2.0;
        }
        m
    }

    #[test]
    fn scout_like_pattern_splits_into_two_arms() {
        // States [q1..q6, qd1..qd6]; arm 1 = {0,1,2,6,7,8}, arm 2 = the rest.
        let n = 12;
        let mut nz = vec![];
        for i in 0..6 {
            nz.push((i, 6 + i));
        }
        for a in [0usize, 3] {
            for i in 0..3 {
                for j in 0..3 {
                    nz.push((6 + a + i, a + j));
                    nz.push((6 + a + i, 6 + a + j));
                }
            }
        }
        let m = dense(n, &nz);
        let mut p = Partition::new(n);
        assert!(p.update(&[&m]));
        assert_eq!(p.count(), 2);
        assert_eq!(p.states(0), &[0, 1, 2, 6, 7, 8]);
        assert_eq!(p.states(1), &[3, 4, 5, 9, 10, 11]);
        assert!(!p.update(&[&m]), "same pattern, no change");
        assert!(p.is_block_diagonal(&m));
        let mut c = m.clone();
        c[4 * n] = 1e-300; // (0, 4): couples the arms
        assert!(!p.is_block_diagonal(&c));
        assert!(p.update(&[&m, &c]));
        assert_eq!(p.count(), 1);
        assert_eq!(p.states(0), (0..12).collect::<Vec<_>>().as_slice());
    }

    #[test]
    fn chains_and_isolated_states() {
        // 0-3 via (3, 0); 3-5 via (3, 5) only in the second matrix; 1, 2, 4 isolated.
        let n = 6;
        let a = dense(n, &[(3, 0)]);
        let b = dense(n, &[(3, 5)]);
        let mut p = Partition::new(n);
        p.update(&[&a, &b]);
        assert_eq!(p.count(), 4);
        assert_eq!(p.states(0), &[0, 3, 5]);
        assert_eq!(p.states(1), &[1]);
        assert_eq!(p.states(2), &[2]);
        assert_eq!(p.states(3), &[4]);
        // gather / scatter round trip of component 0
        let m: Vec<f64> = (0..36).map(|x| x as f64).collect();
        let mut sub = [0.0; 9];
        p.gather(0, &m, &mut sub);
        // (row 3, col 5) of m is m[5 * 6 + 3] = 33: sub (1, 2) = sub[2 * 3 + 1]
        assert_eq!(sub[7], 33.0);
        let mut back = vec![0.0; 36];
        p.scatter(0, &sub, &mut back);
        for &j in p.states(0) {
            for &i in p.states(0) {
                assert_eq!(back[j * 6 + i], m[j * 6 + i]);
            }
        }
        assert_eq!(back.iter().filter(|v| **v != 0.0).count(), 8); // (0,0) is 0
    }

    #[test]
    fn union_order_does_not_matter() {
        // A chain 5-4-3-2-1-0 entered from the high end.
        let n = 6;
        let a = dense(n, &[(5, 4), (4, 3), (3, 2), (2, 1), (1, 0)]);
        let mut p = Partition::new(n);
        p.update(&[&a]);
        assert_eq!(p.count(), 1);
        let b = dense(n, &[(5, 1), (4, 0)]);
        p.update(&[&b]);
        assert_eq!(p.count(), 4);
        assert_eq!(p.states(0), &[0, 4]);
        assert_eq!(p.states(1), &[1, 5]);
        assert_eq!(p.states(2), &[2]);
        assert_eq!(p.states(3), &[3]);
    }
    #[test]
    fn bitsets_and_union_find_agree() {
        // Pseudo-random sparse patterns at n = 40 (both paths apply).
        let n = 40;
        let mut seed = 12345u64;
        for _ in 0..50 {
            let mut m = vec![0.0; n * n];
            for _ in 0..30 {
                seed = seed
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let i = (seed >> 33) as usize % n;
                let j = (seed >> 13) as usize % n;
                m[j * n + i] = 1.0;
            }
            let mut a = Partition::new(n);
            let mut b = Partition::new(n);
            a.label_by_bitsets(&[&m]);
            b.label_by_union_find(&[&m]);
            assert_eq!(a.parent, b.parent);
        }
    }
}
