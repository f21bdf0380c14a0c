"""SciPy's own test cases for solve_discrete_are, the generalised (e, s)
Riccati equations, solve_continuous_lyapunov, solve_discrete_lyapunov and
solve_sylvester, run against cooparm (data: scipy_discrete_cases.py; the
convention translation: conventions.py). Each case is checked with SciPy's
residual formula and tolerance; the Riccati answers also against SciPy's own
solution and for closed-loop stability."""

import os

import numpy as np
import pytest
import scipy.linalg
from numpy.linalg import solve
from numpy.testing import assert_allclose, assert_array_almost_equal

import conventions as cv
import cooparm
import scipy_discrete_cases as data


def is_complex(*arrays):
    return any(np.iscomplexobj(np.asarray(a)) for a in arrays if a is not None)


def dare_residual(x, a, b, q, r, e=None, s=None):
    """SciPy's check ``A'XA - E'XE - (A'XB + S)(R + B'XB)^-1 (B'XA + S') + Q``."""
    e = np.eye(a.shape[0]) if e is None else e
    s = np.zeros_like(b, dtype=float) if s is None else s
    res = a.T @ x @ a - e.T @ x @ e + q
    return res - (a.T @ x @ b + s) @ solve(r + b.T @ x @ b, b.T @ x @ a + s.T)


@pytest.mark.parametrize("j", range(len(data.DARE_CASES)))
def test_solve_discrete_are(j):
    a, b, q, r, knownfailure = data.DARE_CASES[j]
    assert knownfailure is None  # SciPy marks none of these
    if is_complex(a, b, q, r):
        # cooparm's solvers are real: a typed refusal naming the dtype.
        with pytest.raises(cooparm.DTypeError, match="complex"):
            cv.solve_discrete_are(a, b, q, r)
        return
    a, b, q, r = (np.atleast_2d(np.asarray(m, dtype=float)) for m in (a, b, q, r))
    x = cv.solve_discrete_are(a, b, q, r)
    assert_allclose(dare_residual(x, a, b, q, r), 0.0, atol=data.DARE_MAX_TOL[j])
    np.testing.assert_array_equal(x, x.T)
    g = solve(r + b.T @ x @ b, b.T @ x @ a)
    assert np.abs(np.linalg.eigvals(a - b @ g)).max() < 1.0
    # The same stabilising solution as SciPy's (the equation's conditioning
    # bounds the agreement; DAREX 12-14 are the ill-conditioned ones).
    xs = scipy.linalg.solve_discrete_are(a, b, q, r)
    rtol = 1e-5 if j in (15, 16, 17) else 1e-8
    assert np.linalg.norm(x - xs) <= rtol * max(np.linalg.norm(xs), 1e-300), j


@pytest.mark.parametrize("k", range(len(data.LYAPUNOV_CASES)))
def test_lyapunov_cases(k):
    a, q = data.LYAPUNOV_CASES[k]
    if is_complex(a, q):
        with pytest.raises(cooparm.DTypeError):
            cv.solve_continuous_lyapunov(a, q)
        with pytest.raises(cooparm.DTypeError):
            cv.solve_discrete_lyapunov(a, q)
        return
    a, q = np.asarray(a, dtype=float), np.asarray(q, dtype=float)
    x = cv.solve_continuous_lyapunov(a, q)
    assert x.shape == q.shape
    assert_array_almost_equal(a @ x + x @ a.T, q)
    x = cv.solve_discrete_lyapunov(a, q)
    assert_array_almost_equal(a @ x @ a.T - x, -q)
    if a.size:
        assert_allclose(x, scipy.linalg.solve_discrete_lyapunov(a, q), rtol=1e-9,
                        atol=1e-10 * np.abs(x).max())


def test_lyapunov_squareness_and_shape():
    nsq, sq = np.ones((3, 2)), np.eye(3)
    for f in (cv.solve_continuous_lyapunov, cv.solve_discrete_lyapunov):
        for args in ((nsq, sq), (sq, nsq), (sq, np.eye(2))):
            with pytest.raises(ValueError):
                f(*args)


DTYPES = [int, float, np.float32, complex, np.complex64]


@pytest.mark.parametrize("dtype_a", DTYPES)
@pytest.mark.parametrize("dtype_q", DTYPES)
def test_lyapunov_size_0(dtype_a, dtype_q):
    """SciPy's test_size_0: a 0 x 0 answer. cooparm answers in float64 for
    every real dtype (SciPy keeps float32) and refuses complex ones."""
    a = np.zeros((0, 0), dtype=dtype_a)
    q = np.zeros((0, 0), dtype=dtype_q)
    for f in (cv.solve_continuous_lyapunov, cv.solve_discrete_lyapunov):
        if is_complex(a, q):
            with pytest.raises(cooparm.DTypeError):
                f(a, q)
        else:
            x = f(a, q)
            assert x.shape == (0, 0) and x.dtype == np.float64


@pytest.mark.parametrize("k", range(len(data.SYLVESTER_CASES)))
def test_sylvester_cases(k):
    a, b, c = data.SYLVESTER_CASES[k]
    if is_complex(a, b, c):
        with pytest.raises(cooparm.DTypeError):
            cv.solve_sylvester(a, b, c)
        return
    x = cv.solve_sylvester(a, b, c)
    assert x.shape == np.shape(c)
    assert_array_almost_equal(np.dot(a, x) + np.dot(x, b), c)


def test_sylvester_trivial():
    x = cv.solve_sylvester(np.eye(2), np.array([[1.0]]), np.array([[2.0], [2.0]]))
    assert_array_almost_equal(x, np.array([[1.0], [1.0]]))


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("m,n", [(0, 0), (0, 3), (3, 0)])
def test_sylvester_size_0(m, n, dtype):
    a, b, q = (np.zeros(s, dtype=dtype) for s in ((m, m), (n, n), (m, n)))
    if is_complex(a):
        with pytest.raises(cooparm.DTypeError):
            cv.solve_sylvester(a, b, q)
        return
    x = cv.solve_sylvester(a, b, q)
    assert x.shape == (m, n) and x.dtype == np.float64


@pytest.mark.parametrize("k", range(len(data.GENERALISED_CARE_CASES)))
def test_solve_generalised_continuous_are(k):
    a, b, q, r, e, s, knownfailure = data.GENERALISED_CARE_CASES[k]
    assert knownfailure is None
    x = cv.solve_continuous_are(a, b, q, r, e, s)
    res = a.T @ x @ e + e.T @ x @ a + q
    out_fact = e.T @ x @ b + s
    res -= out_fact @ solve(np.atleast_2d(r), out_fact.T)
    assert_array_almost_equal(res, np.zeros_like(res), decimal=data.GENERALISED_CARE_DECIMAL[k])
    xs = scipy.linalg.solve_continuous_are(a, b, q, r, e, s)
    assert np.linalg.norm(x - xs) <= 1e-9 * np.linalg.norm(xs)
    g = solve(r, b.T @ x @ e + s.T)
    assert scipy.linalg.eigvals(a - b @ g, e).real.max() < 0


def _gendare_cases():
    cases = [(c[:6], data.GENERALISED_DARE_ATOL[i]) for i, c in enumerate(data.GENERALISED_DARE_CASES)]
    d = os.path.join(os.path.dirname(scipy.linalg.__file__), "tests", "data", data.GENDARE_FILE)
    if os.path.exists(d):
        with np.load(d) as f:
            cases.append(((f["A"], f["B"], f["Q"], f["R"], None, f["S"]),
                          data.GENERALISED_DARE_ATOL[2]))
    return cases


GENDARE = _gendare_cases()


@pytest.mark.parametrize("case", GENDARE,
                         ids=["random-s0", "random-s1", "gendare_20170120"][:len(GENDARE)])
def test_solve_generalised_discrete_are(case):
    (a, b, q, r, e, s), atol = case
    x = cv.solve_discrete_are(a, b, q, r, e, s)
    assert_allclose(dare_residual(x, a, b, q, r, e, s), 0.0, atol=atol)
    xs = scipy.linalg.solve_discrete_are(a, b, q, r, e, s)
    assert np.linalg.norm(x - xs) <= 1e-8 * np.linalg.norm(xs)
    e1 = np.eye(a.shape[0]) if e is None else e
    g = solve(r + b.T @ x @ b, b.T @ x @ a + s.T)
    assert np.abs(scipy.linalg.eigvals(a - b @ g, e1)).max() < 1.0


@pytest.mark.parametrize("solver", [cv.solve_continuous_are, cv.solve_discrete_are])
def test_with_skipped_e_argument_gh23336(solver):
    A, B, Q, R, E, S = data.GH23336
    assert_allclose(solver(A, B, Q, R, s=S), solver(A, B, Q, R, E, S))


def test_infeasible_care_is_refused():
    """SciPy raises LinAlgError; cooparm refuses the indefinite R first."""
    with pytest.raises(cooparm.InvalidInputError, match="R is not positive definite"):
        cv.solve_continuous_are(*data.infeasible())


def test_are_validate_args():
    """SciPy's test_are_validate_args: every bad argument is a ValueError."""
    nsq, sq3, sq4 = np.ones((3, 2)), np.eye(3), np.eye(4)
    nsym = np.arange(9).reshape(3, 3)
    sing = np.full((3, 3), 1e12)
    sing[2, 2] -= 1
    nm, sq2 = np.full((2, 2), np.nan), np.eye(2)
    for x in (cv.solve_continuous_are, cv.solve_discrete_are):
        bad = [
            (nsq, 1, 1, 1), (sq3, sq3, nsq, 1), (sq3, sq3, sq3, nsq), (sq3, sq3, sq3, sq3, nsq),
            (sq4, nsq, 1, 1), (sq4, sq4, sq4, sq4, sq4, nsq), (sq4, sq4, np.eye(3), sq4),
            (sq4, sq4, sq4, np.eye(3)), (sq4, sq4, sq4, sq4, np.eye(3)),
            (sq3, sq3, nsym, sq3), (sq3, sq3, sq3, nsym),
            (sq3, sq3, sq3, sq3, sing),
            (nm, sq2, sq2, sq2), (sq2, nm, sq2, sq2), (sq2, sq2, nm, sq2), (sq2, sq2, sq2, nm),
            (sq2, sq2, sq2, sq2, nm), (sq2, sq2, sq2, sq2, sq2, nm),
        ]
        for args in bad:
            with pytest.raises(ValueError):
                x(*args)
    with pytest.raises(ValueError):
        cv.solve_continuous_are(sq3, sq3, sq3, sing)
