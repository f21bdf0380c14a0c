//! `expm` on the hard cases of the matrix-exponential literature, against
//! closed forms and high-precision references.
//!
//! The matrices of John Burkardt's test_matrix_exponential collection and
//! SciPy's `test_triangularity_perturbation` (as carried in SciPy's
//! scipy/sparse/linalg/tests/test_matfuncs.py, BSD-3-Clause licence) are in
//! `tests/data/expm_reference.json` with mpmath's `expm` of them at 80
//! digits (`scripts/make_expm_reference.py`); where a closed form exists it
//! is checked too.
#![allow(non_snake_case)]
#![allow(clippy::unwrap_used)]

use nalgebra::{DMatrix, Dyn, Matrix2, Matrix3};
use sdre::{expm, Expm, SdreError};

fn mat(rows: &[&[f64]]) -> DMatrix<f64> {
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

/// Largest `|x - e| / (|e| + floor max|e|)` over the entries: relative
/// where an entry matters, absolute (relative to the largest entry) where
/// it is negligible.
fn rel_err(x: &DMatrix<f64>, e: &DMatrix<f64>, floor: f64) -> f64 {
    let big = e.amax();
    x.iter()
        .zip(e.iter())
        .map(|(x, e)| (x - e).abs() / (e.abs() + floor * big))
        .fold(0.0, f64::max)
}

fn check(name: &str, A: &DMatrix<f64>, exact: &DMatrix<f64>, tol: f64) {
    let X = expm(A).unwrap();
    let err = rel_err(&X, exact, 1e-12);
    assert!(err < tol, "{name}: relative error {err:e} (tol {tol:e})");
}

fn json_mat(v: &serde_json::Value) -> DMatrix<f64> {
    let rows = v.as_array().unwrap();
    DMatrix::from_fn(rows.len(), rows.len(), |i, j| {
        rows[i].as_array().unwrap()[j].as_f64().unwrap()
    })
}

fn reference_data() -> serde_json::Value {
    serde_json::from_str(include_str!("data/expm_reference.json")).unwrap()
}

/// `(A, exp(A))` of a case of the reference file.
fn reference(name: &str) -> (DMatrix<f64>, DMatrix<f64>) {
    let data = reference_data();
    let case = data["cases"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == name)
        .unwrap();
    (json_mat(&case["A"]), json_mat(&case["expm"]))
}

#[test]
fn reference_cases_match_high_precision_exponentials() {
    // Entry-wise relative error (entries below 1e-12 of the largest are
    // compared absolutely); measured at most 5e-14 except where noted.
    let tol = |name: &str| match name {
        // Norm 3e14, a relative condition number of the same order:
        // SciPy's worst entry is off by 1.4e-6, this crate's by 2.2e-7.
        "triangular_logm" => 1e-6,
        // 3e-13: the small entries of e^A are 1e-9 of the large ones.
        "moler" => 1e-12,
        // Relative condition number 1.5e4 (scipy.linalg.expm_cond), so
        // cond * u = 1.7e-12; with 3 to 8 squarings the computed error moves
        // between 2e-14 and 7e-13 (SciPy's worst entry: 9.1e-14, this
        // crate's: 3.2e-13).
        "burkardt_12" => 1e-12,
        _ => 1e-13,
    };
    let data = reference_data();
    let cases = data["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 18);
    for case in cases {
        let name = case["name"].as_str().unwrap();
        check(
            name,
            &json_mat(&case["A"]),
            &json_mat(&case["expm"]),
            tol(name),
        );
    }
}

#[test]
fn moler_example_needs_few_squarings() {
    // ||A||_1 = 2e10 would ask for 33 squarings; ||A^k||^(1/k) is about
    // 1e4 for k >= 4, and so is the number of squarings it needs (12 here).
    let (A, E) = reference("moler");
    let mut w = Expm::<Dyn>::new(3);
    let mut X = A.clone();
    w.compute(&A, 1.0, &mut X).unwrap();
    assert!(w.last_squarings <= 20, "{} squarings", w.last_squarings);
    // e^A 1-norm of order 1e7 (SciPy: entries 5.7e6 and 0.447), not 3e25.
    assert!((X[(1, 0)] / E[(1, 0)] - 1.0).abs() < 1e-12);
}

#[test]
fn triangular_input_has_exact_diagonal_and_superdiagonal() {
    // SciPy's test_triangularity_perturbation matrix (norm 3e14): the
    // diagonal of exp(T) is exp(t_ii), the superdiagonal the divided
    // difference t_12 (e^t22 - e^t11) / (t22 - t11).
    let (T, _) = reference("triangular_logm");
    for (M, lower) in [(T.clone(), false), (T.transpose(), true)] {
        let X = expm(&M).unwrap();
        for i in 0..4 {
            assert_eq!(X[(i, i)], M[(i, i)].exp(), "diagonal {i}");
        }
        for k in 0..3 {
            let (l1, l2) = (M[(k, k)], M[(k + 1, k + 1)]);
            let (i, j) = if lower { (k + 1, k) } else { (k, k + 1) };
            let want = M[(i, j)] * (l2.exp() - l1.exp()) / (l2 - l1);
            assert!(
                (X[(i, j)] / want - 1.0).abs() < 1e-10,
                "superdiagonal {k}: {} vs {want}",
                X[(i, j)]
            );
        }
        // The other triangle stays exactly zero.
        for j in 0..4 {
            for i in 0..4 {
                if (lower && j > i) || (!lower && i > j) {
                    assert_eq!(X[(i, j)], 0.0);
                }
            }
        }
    }
    // SciPy's check of the same matrix: exp(A_logm) = A to 1e-4.
    let A = mat(&[
        &[3.2346e-1, 3e4, 3e4, 3e4],
        &[0.0, 3.0089e-1, 3e4, 3e4],
        &[0.0, 0.0, 3.221e-1, 3e4],
        &[0.0, 0.0, 0.0, 3.0744e-1],
    ]);
    let X = expm(&T).unwrap();
    for j in 0..4 {
        for i in 0..=j {
            assert!((X[(i, j)] - A[(i, j)]).abs() <= 1e-4 * A[(i, j)].abs());
        }
    }
}

#[test]
fn burkardt_closed_forms() {
    let (e1, e2) = (1f64.exp(), 2f64.exp());
    // 1: diagonal.
    check(
        "burkardt_1",
        &reference("burkardt_1").0,
        &mat(&[&[e1, 0.0], &[0.0, e2]]),
        4.0 * f64::EPSILON,
    );
    // 2: symmetric; 2x2 closed form e^mu (cosh d I + sinh d / d (A - mu I)).
    let A = reference("burkardt_2").0;
    let (mu, d) = (1.5f64, (0.25f64 + 9.0).sqrt());
    let c = mu.exp() * d.cosh();
    let s = mu.exp() * d.sinh() / d;
    check(
        "burkardt_2",
        &A,
        &mat(&[&[c - 0.5 * s, 3.0 * s], &[3.0 * s, c + 0.5 * s]]),
        1e-14,
    );
    // 3: Laub, eigenvalues -1 and -39.
    let e39 = 39f64.exp();
    check(
        "burkardt_3",
        &reference("burkardt_3").0,
        &mat(&[
            &[
                39.0 / (38.0 * e1) - 1.0 / (38.0 * e39),
                -(-38f64).exp_m1() / (38.0 * e1),
            ],
            &[
                39.0 * (-38f64).exp_m1() / (38.0 * e1),
                -1.0 / (38.0 * e1) + 39.0 / (38.0 * e39),
            ],
        ]),
        1e-13,
    );
    // 4: Moler and Van Loan, A = U diag(-17, -1) V with V = U^-1.
    let U = mat(&[&[3.0, 1.0], &[4.0, 2.0]]);
    let V = mat(&[&[1.0, -0.5], &[-2.0, 1.5]]);
    let D = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![
        (-17f64).exp(),
        (-1f64).exp(),
    ]));
    check(
        "burkardt_4",
        &reference("burkardt_4").0,
        &(&U * D * &V),
        1e-13,
    );
    // 5: nilpotent, I + A + A^2/2 + A^3/6.
    check(
        "burkardt_5",
        &reference("burkardt_5").0,
        &mat(&[
            &[1.0, 6.0, 18.0, 36.0],
            &[0.0, 1.0, 6.0, 18.0],
            &[0.0, 0.0, 1.0, 6.0],
            &[0.0, 0.0, 0.0, 1.0],
        ]),
        4.0 * f64::EPSILON,
    );
    // 6: a Jordan block.
    check(
        "burkardt_6",
        &reference("burkardt_6").0,
        &mat(&[&[e1, e1], &[0.0, e1]]),
        4.0 * f64::EPSILON,
    );
    // 7: a Jordan block perturbed by eps on the diagonal.
    check(
        "burkardt_7",
        &reference("burkardt_7").0,
        &mat(&[&[e1, e1], &[0.0, e1]]),
        8.0 * f64::EPSILON,
    );
    // 8: eigenvalues 4, 16, 16 (Wikipedia).
    let (e4, e16) = (4f64.exp(), 16f64.exp());
    check(
        "burkardt_8",
        &reference("burkardt_8").0,
        &(mat(&[
            &[13.0 * e16 - e4, 13.0 * e16 - 5.0 * e4, 2.0 * e16 - 2.0 * e4],
            &[
                -9.0 * e16 + e4,
                -9.0 * e16 + 5.0 * e4,
                -2.0 * e16 + 2.0 * e4,
            ],
            &[16.0 * e16, 16.0 * e16, 4.0 * e16],
        ]) * 0.25),
        1e-13,
    );
    // 10: Ward 1, eigenvalues 3, 3, 6 (defective): the Hermite interpolant
    // e^3 I + e^3 (A - 3I) + (e^6 - 4 e^3) / 9 (A - 3I)^2 (integer powers, exact).
    let A = reference("burkardt_10").0;
    let N = &A - DMatrix::identity(3, 3) * 3.0;
    let (e3, e6) = (3f64.exp(), 6f64.exp());
    let exact = DMatrix::identity(3, 3) * e3 + &N * e3 + (&N * &N) * ((e6 - 4.0 * e3) / 9.0);
    check("burkardt_10", &A, &exact, 1e-14);
    // 13: Forsythe matrices (Ward 4): the Taylor series, whose terms are
    // non-negative (no cancellation), summed as SciPy's test sums it.
    for n in [2usize, 3, 4, 10] {
        let A = reference(&format!("burkardt_13_n{n}")).0;
        let mut exact = DMatrix::identity(n, n);
        let mut term = DMatrix::identity(n, n);
        for p in 1..n * 16usize.div_ceil(n) {
            term = &term * &A / p as f64;
            exact += &term;
        }
        check("burkardt_13", &A, &exact, 1e-14);
    }
}

#[test]
fn nilpotent_pascal_matrices_are_binomials() {
    // L with subdiagonal 1, 2, .., n-1: e^(sL)[i, j] = C(i, j) s^(i-j)
    // (the lower Pascal matrix), a finite series; and its transpose.
    let n = 12;
    for s in [1e-3, 1.0, 7.0, 1e3] {
        // For s = 1e-3 the corner entries are 1e-19 and below: accurate
        // relative to the norm (as SciPy's), not entry by entry.
        let floor = if s < 1.0 { 1e-3 } else { 1e-12 };
        let L = DMatrix::from_fn(n, n, |i, j| if i == j + 1 { s * i as f64 } else { 0.0 });
        let mut P = DMatrix::zeros(n, n);
        for i in 0..n {
            let mut c = 1.0;
            for j in (0..=i).rev() {
                P[(i, j)] = c;
                // C(i, j - 1) s^(i-j+1) = C(i, j) s^(i-j) * s j / (i - j + 1)
                c *= s * j as f64 / (i - j + 1) as f64;
            }
        }
        for (A, E) in [(L.clone(), P.clone()), (L.transpose(), P.transpose())] {
            let err = rel_err(&expm(&A).unwrap(), &E, floor);
            assert!(err < 1e-13, "pascal s={s}: {err:e}");
        }
    }
    // A full (not triangular) nilpotent matrix: Q N Q' with Q a permutation.
    let N = DMatrix::from_fn(5, 5, |i, j| if j > i { (i + 2 * j) as f64 } else { 0.0 });
    let perm = [3usize, 0, 4, 1, 2];
    let pn = DMatrix::from_fn(5, 5, |i, j| N[(perm[i], perm[j])]);
    let mut exact = DMatrix::identity(5, 5);
    let mut term = DMatrix::identity(5, 5);
    for k in 1..5 {
        term = &term * &N / k as f64;
        exact += &term;
    }
    let pexact = DMatrix::from_fn(5, 5, |i, j| exact[(perm[i], perm[j])]);
    // Norm-wise (like SciPy's, whose entry-wise error here is 3e-6 on the
    // smallest entries).
    let X = expm(&pn).unwrap();
    let err = (&X - &pexact).amax() / pexact.amax();
    assert!(err < 4.0 * f64::EPSILON, "permuted nilpotent: {err:e}");
}

#[test]
fn rotation_generators_give_rotations() {
    for t in [1e-8, 0.5, 3.0, 100.0, 1e4] {
        let A = Matrix2::new(0.0, -t, t, 0.0);
        let X = expm(&A).unwrap();
        let R = Matrix2::new(t.cos(), -t.sin(), t.sin(), t.cos());
        // Scaling and squaring of a rotation by t: error of order t eps.
        assert!((X - R).amax() < 4.0 * f64::EPSILON * (1.0 + t), "t={t}");
    }
    // so(3), including a large angle: Rodrigues' formula.
    for w in [
        [1e-9f64, 2e-9, -1e-9],
        [0.3, -0.2, 0.9],
        [30.0, 40.0, -120.0],
    ] {
        let W = Matrix3::new(0.0, -w[2], w[1], w[2], 0.0, -w[0], -w[1], w[0], 0.0);
        let th = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
        let R = Matrix3::identity() + W * (th.sin() / th) + W * W * ((1.0 - th.cos()) / (th * th));
        let X = expm(&W).unwrap();
        assert!((X - R).amax() < 8.0 * f64::EPSILON * (1.0 + th), "w={w:?}");
    }
    // Two planes rotating at 1 and 1e3 rad/s, mixed by a permutation.
    let mut A = DMatrix::zeros(4, 4);
    let mut R = DMatrix::zeros(4, 4);
    for (k, f) in [(0usize, 1.0f64), (2, 1e3)] {
        A[(k, k + 1)] = -f;
        A[(k + 1, k)] = f;
        R[(k, k)] = f.cos();
        R[(k + 1, k + 1)] = f.cos();
        R[(k, k + 1)] = -f.sin();
        R[(k + 1, k)] = f.sin();
    }
    let perm = [2usize, 0, 3, 1];
    let pa = DMatrix::from_fn(4, 4, |i, j| A[(perm[i], perm[j])]);
    let pr = DMatrix::from_fn(4, 4, |i, j| R[(perm[i], perm[j])]);
    let X = expm(&pa).unwrap();
    assert!((X - pr).amax() < 1e-12);
}

#[test]
fn large_norm_matrices() {
    // Stiff upper triangular, norm up to 1e9: closed form.
    for (l1, l2, c) in [
        (-1.0f64, -1e5f64, 3e4f64),
        (-0.5, -2e8, 1e9),
        (2.0, 1.0, 1e12),
    ] {
        let A = mat(&[&[l1, c], &[0.0, l2]]);
        let (e1, e2) = (l1.exp(), l2.exp());
        let exact = mat(&[&[e1, c * (e1 - e2) / (l1 - l2)], &[0.0, e2]]);
        check("stiff triangular", &A, &exact, 1e-13);
    }
    // The same stiff matrix in a rotated basis (a general matrix, norm 1e5):
    // Q exp(T) Q' with Q orthogonal.
    let T = mat(&[&[-1.0, 3e4], &[0.0, -1e5]]);
    let (c, s) = (0.6f64, 0.8f64);
    let Q = mat(&[&[c, -s], &[s, c]]);
    let e = T[(0, 1)] * ((-1f64).exp() - (-1e5f64).exp()) / (1e5 - 1.0);
    let expT = mat(&[&[(-1f64).exp(), e], &[0.0, 0.0]]);
    let A = &Q * &T * Q.transpose();
    let X = expm(&A).unwrap();
    let exact = &Q * expT * Q.transpose();
    // Conditioning of this non-normal problem: about ||A|| eps relative.
    let err = (&X - &exact).amax() / exact.amax();
    assert!(err < 1e-10, "rotated stiff: {err:e}");
    // Symmetric negative definite with norm 1e8: decays to (almost) zero,
    // finite, exactly symmetric in pattern.
    let A = mat(&[&[-1e8, 1e7], &[1e7, -2e8]]);
    let X = expm(&A).unwrap();
    assert!(X.iter().all(|x| x.is_finite() && x.abs() < 1e-300));
    // Norm 1e200 (above the overflow-free limit of the powers): nilpotent,
    // exp = I + A exactly.
    let A = mat(&[&[0.0, 1e200], &[0.0, 0.0]]);
    check(
        "nilpotent 1e200",
        &A,
        &mat(&[&[1.0, 1e200], &[0.0, 1.0]]),
        4.0 * f64::EPSILON,
    );
    // A general matrix of norm 1e40 with a moderate exponential:
    // P diag(-1e40, -1) P^-1 with P = [[1, 1], [0, 1]].
    let A = mat(&[&[-1e40, 1e40 - 1.0], &[0.0, -1.0]]);
    let em1 = (-1f64).exp();
    check("norm 1e40", &A, &mat(&[&[0.0, em1], &[0.0, em1]]), 1e-13);
    // A growing exponential that overflows is an error, not inf; so is a
    // scale that overflows the matrix.
    let A = mat(&[&[800.0, 1.0], &[0.0, 1.0]]);
    assert!(matches!(expm(&A), Err(SdreError::NonFinite { .. })));
    let A = mat(&[&[1e300, 1.0], &[-1.0, 0.0]]);
    let mut w = Expm::<Dyn>::new(2);
    let mut X = A.clone();
    assert!(matches!(
        w.compute(&A, 1e10, &mut X),
        Err(SdreError::NonFinite { .. })
    ));
}

#[test]
fn zero_diagonal_and_scalar_inputs() {
    let Z = DMatrix::<f64>::zeros(4, 4);
    assert_eq!(expm(&Z).unwrap(), DMatrix::identity(4, 4));
    let D = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![-700.0, 0.5, 700.0]));
    let X = expm(&D).unwrap();
    for i in 0..3 {
        assert_eq!(X[(i, i)], D[(i, i)].exp());
    }
    assert_eq!(X.iter().filter(|x| **x != 0.0).count(), 3);
    assert_eq!(expm(&mat(&[&[-3.5]])).unwrap()[(0, 0)], (-3.5f64).exp());
}
