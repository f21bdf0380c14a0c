//! A coupled problem of the Scout's shape at any even state count: every
//! joint coupled to every other through a dense inverse inertia, so that
//! nothing splits and the whole-matrix kernels run (the dense benches, and
//! `py/bench/bench_dense.py`, which builds the same matrices).
//!
//! With `k = n / 2` joints and one input each:
//!
//! ```text
//! A = [[0, I], [0, W]],  B = [[0], [M^-1]],  W = -M^-1 D,
//! M^-1 = V diag(0.5 .. 5) V,  V_ij = sqrt(2 / (k + 1)) sin(pi (i + 1)(j + 1) / (k + 1)),
//! D = diag(0.5 .. 2),  Q = 100 I,  R = 0.01 I
//! ```
//!
//! `V` is the (symmetric, orthogonal) discrete sine transform, so `M^-1` is
//! dense and symmetric positive definite with eigenvalues evenly spaced
//! from 0.5 to 5 (the spread of the Scout's inverse inertia), without a
//! random generator.

#![allow(non_snake_case)]

use nalgebra::DMatrix;

/// The coupled problem at `n` states (`n` even, at least 2).
pub struct Coupled {
    /// State matrix.
    pub A: DMatrix<f64>,
    /// Input matrix (`n x n/2`).
    pub B: DMatrix<f64>,
    /// `S = B R^-1 B'`.
    pub S: DMatrix<f64>,
    /// State weight.
    pub Q: DMatrix<f64>,
    /// Input weight.
    pub R: DMatrix<f64>,
}

/// Evenly spaced values from `lo` to `hi` (`count` of them; `lo` alone for one).
fn linspace(lo: f64, hi: f64, count: usize) -> impl Fn(usize) -> f64 {
    move |i| {
        if count > 1 {
            lo + (hi - lo) * i as f64 / (count - 1) as f64
        } else {
            lo
        }
    }
}

/// The problem of the module documentation at `n` states.
pub fn scout_shaped(n: usize) -> Coupled {
    let k = n / 2;
    let v = |i: usize, j: usize| {
        (2.0 / (k + 1) as f64).sqrt()
            * (std::f64::consts::PI * ((i + 1) * (j + 1)) as f64 / (k + 1) as f64).sin()
    };
    let eig = linspace(0.5, 5.0, k);
    let damping = linspace(0.5, 2.0, k);
    let minv = DMatrix::from_fn(k, k, |i, j| {
        (0..k).map(|p| v(i, p) * eig(p) * v(p, j)).sum()
    });
    let minv = (&minv + minv.transpose()) * 0.5;
    let mut A = DMatrix::zeros(n, n);
    let mut B = DMatrix::zeros(n, k);
    for i in 0..k {
        A[(i, k + i)] = 1.0;
        for j in 0..k {
            A[(k + i, k + j)] = -minv[(i, j)] * damping(j);
            B[(k + i, j)] = minv[(i, j)];
        }
    }
    let R = DMatrix::identity(k, k) * 0.01;
    let S = &B * (&B.transpose() * 100.0);
    let S = (&S + S.transpose()) * 0.5;
    Coupled {
        A,
        B,
        S,
        Q: DMatrix::identity(n, n) * 100.0,
        R,
    }
}
