//! Accuracy of the whole-matrix kernels on the coupled problems of the
//! Scout's shape (`test_support::coupled`, the matrices of
//! `py/bench/bench_dense.py`), against references computed here in
//! double-double arithmetic (about 106 bits): the exponential of the stiff
//! closed loop (Taylor series with scaling and squaring) and the residuals
//! of the one-shot Lyapunov and CARE solves.
//!
//! The bounds are the peers' accuracy on the same problems (bench_dense.py:
//! `scipy.linalg.expm`'s relative error 1.1e-14 at n = 12 and 1.0e-14 at
//! 24; SLICOT `sb03md`'s relative Lyapunov residual 6.7e-14 and 1.4e-13)
//! with a margin of at most 2.
#![allow(clippy::unwrap_used)]
#![allow(non_snake_case)]

use nalgebra::DMatrix;
use sdre::{expm, lyapunov, LyapunovSolver};
use test_support::coupled::scout_shaped;

/// A double-double number `hi + lo`, `|lo| <= ulp(hi) / 2`.
#[derive(Clone, Copy, Debug)]
struct Dd(f64, f64);

impl Dd {
    const ZERO: Dd = Dd(0.0, 0.0);

    fn from(x: f64) -> Dd {
        Dd(x, 0.0)
    }

    fn add(self, y: Dd) -> Dd {
        let s = self.0 + y.0;
        let bb = s - self.0;
        let e = (self.0 - (s - bb)) + (y.0 - bb) + self.1 + y.1;
        let hi = s + e;
        Dd(hi, e - (hi - s))
    }

    fn mul(self, y: Dd) -> Dd {
        let p = self.0 * y.0;
        let e = self.0.mul_add(y.0, -p) + self.0 * y.1 + self.1 * y.0;
        let hi = p + e;
        Dd(hi, e - (hi - p))
    }

    fn scale(self, f: f64) -> Dd {
        self.mul(Dd::from(f))
    }

    /// `self / k`: the quotient of the high parts and one correction from
    /// the remainder.
    fn div(self, k: f64) -> Dd {
        let q1 = self.0 / k;
        let r = self.add(Dd::from(q1).mul(Dd::from(k)).scale(-1.0));
        let q2 = r.0 / k;
        let hi = q1 + q2;
        Dd(hi, q2 - (hi - q1))
    }
}

/// Column-major `n x n` matrix of double-doubles.
#[derive(Clone)]
struct DdMat {
    n: usize,
    a: Vec<Dd>,
}

impl DdMat {
    fn from(m: &DMatrix<f64>) -> DdMat {
        DdMat {
            n: m.nrows(),
            a: m.iter().map(|&x| Dd::from(x)).collect(),
        }
    }

    fn identity(n: usize) -> DdMat {
        let mut a = vec![Dd::ZERO; n * n];
        for i in 0..n {
            a[i * n + i] = Dd::from(1.0);
        }
        DdMat { n, a }
    }

    fn mul(&self, b: &DdMat) -> DdMat {
        let n = self.n;
        let mut c = vec![Dd::ZERO; n * n];
        for j in 0..n {
            for k in 0..n {
                let bkj = b.a[j * n + k];
                for i in 0..n {
                    c[j * n + i] = c[j * n + i].add(self.a[k * n + i].mul(bkj));
                }
            }
        }
        DdMat { n, a: c }
    }

    fn add(&self, b: &DdMat) -> DdMat {
        DdMat {
            n: self.n,
            a: self.a.iter().zip(&b.a).map(|(x, y)| x.add(*y)).collect(),
        }
    }

    fn scale(&self, f: f64) -> DdMat {
        DdMat {
            n: self.n,
            a: self.a.iter().map(|x| x.scale(f)).collect(),
        }
    }

    fn div(&self, k: f64) -> DdMat {
        DdMat {
            n: self.n,
            a: self.a.iter().map(|x| x.div(k)).collect(),
        }
    }

    fn transpose(&self) -> DdMat {
        let n = self.n;
        let mut a = vec![Dd::ZERO; n * n];
        for j in 0..n {
            for i in 0..n {
                a[i * n + j] = self.a[j * n + i];
            }
        }
        DdMat { n, a }
    }

    fn fro(&self) -> f64 {
        self.a.iter().map(|x| x.0 * x.0).sum::<f64>().sqrt()
    }
}

/// `exp(A)` in double-double: `A / 2^s` of 1-norm at most 1/2, its Taylor
/// series to degree 40 (truncation below 2^-200), `s` squarings.
fn expm_dd(A: &DMatrix<f64>) -> DdMat {
    let n = A.nrows();
    let norm = (0..n)
        .map(|j| A.column(j).iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let s = (norm.log2().ceil() as i32 + 1).max(0);
    let m = DdMat::from(A).scale(0.5f64.powi(s));
    let mut sum = DdMat::identity(n);
    let mut term = DdMat::identity(n);
    for k in 1..=40 {
        term = term.mul(&m).div(k as f64);
        sum = sum.add(&term);
    }
    for _ in 0..s {
        sum = sum.mul(&sum);
    }
    sum
}

/// The closed loop `A - S K` of the coupled problem at `n` states and the
/// Lyapunov right-hand side `C = Q + K S K` of `bench_dense.py`.
fn closed_loop(n: usize) -> (DMatrix<f64>, DMatrix<f64>) {
    let c = scout_shaped(n);
    let K = sdre::care(&c.A, &c.B, &c.Q, &c.R).unwrap().K;
    let acl = &c.A - &c.S * &K;
    let rhs = &c.Q + &K * &c.S * &K;
    let rhs = (&rhs + rhs.transpose()) * 0.5;
    (acl, rhs)
}

#[test]
fn stiff_closed_loop_exponential_as_accurate_as_scipy() {
    for (n, scipy) in [(12, 1.1e-14), (24, 1.0e-14)] {
        let (acl, _) = closed_loop(n);
        let reference = expm_dd(&acl);
        let ours = expm(&acl).unwrap();
        let err = DdMat::from(&ours).add(&reference.scale(-1.0)).fro() / reference.fro();
        assert!(err < 2.0 * scipy, "n = {n}: relative error {err:e}");
    }
}

/// `||A X + X A' + C||_F / (2 ||A X||_F + ||C||_F)` evaluated in
/// double-double (no rounding of its own at this level).
fn lyapunov_residual(A: &DMatrix<f64>, C: &DMatrix<f64>, X: &DMatrix<f64>) -> f64 {
    let ax = DdMat::from(A).mul(&DdMat::from(X));
    let r = ax.add(&ax.transpose()).add(&DdMat::from(C));
    r.fro() / (2.0 * ax.fro() + C.norm())
}

#[test]
fn lyapunov_residual_at_slicot_level() {
    for (n, slicot) in [(12, 6.7e-14), (24, 1.4e-13)] {
        let (acl, c) = closed_loop(n);
        // A_cl X + X A_cl' + C = 0 is lyapunov(A_cl', -C).
        let X = lyapunov(&acl.transpose(), &(-&c)).unwrap();
        let res = lyapunov_residual(&acl, &c, &X);
        assert!(res < 2.0 * slicot, "n = {n}: residual {res:e}");
        // The balanced factorisation (the control loop's) solves the same
        // equation (its residual is larger by up to the balancing's spread).
        let mut balanced = LyapunovSolver::new(&acl.transpose()).unwrap();
        let Xb = balanced.solve(&(-&c)).unwrap();
        let res_b = lyapunov_residual(&acl, &c, &Xb);
        assert!(res_b < 1e-11, "n = {n}: balanced residual {res_b:e}");
    }
}

/// `||A'K + KA - KSK + Q||_F / (||Q|| + 2 ||A'K|| + ||KSK||)` in
/// double-double.
fn care_residual(A: &DMatrix<f64>, S: &DMatrix<f64>, Q: &DMatrix<f64>, K: &DMatrix<f64>) -> f64 {
    let k = DdMat::from(K);
    let atk = DdMat::from(A).transpose().mul(&k);
    let ksk = k.mul(&DdMat::from(S)).mul(&k);
    let r = atk
        .add(&atk.transpose())
        .add(&ksk.scale(-1.0))
        .add(&DdMat::from(Q));
    r.fro() / (Q.norm() + 2.0 * atk.fro() + ksk.fro())
}

/// The one-shot CARE refines the doubling's answer with one Newton step to
/// the rounding floor (a second step could not lower a residual at the
/// level of its own evaluation); SLICOT `sb02md`'s residual on these
/// problems is 6e-13 (bench_dense.py).
#[test]
fn one_shot_care_refines_once_to_the_rounding_floor() {
    for n in [24, 48] {
        let c = scout_shaped(n);
        let sol = sdre::care(&c.A, &c.B, &c.Q, &c.R).unwrap();
        assert_eq!(sol.report.refinement_steps, 1, "n = {n}: {:?}", sol.report);
        let res = care_residual(&c.A, &c.S, &c.Q, &sol.K);
        assert!(res < 1e-15, "n = {n}: residual {res:e}");
    }
}
