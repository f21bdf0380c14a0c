"""cooparm's dare, dlyap, lqr, dlqr, the E and S forms of care and
discretise_zoh against SciPy on seeded systems; empty problems, dtype rules,
reports, warnings and errors."""

import warnings

import numpy as np
import pytest
import scipy.linalg
import scipy.signal

import cooparm


def random_discrete(n, seed):
    """A seeded stabilisable, detectable discrete-time system (A with
    spectral radius about 1.2, so the gain has work to do)."""
    r = np.random.default_rng(5000 + 31 * n + seed)
    m = max(1, n // 3)
    A = r.standard_normal((n, n)) * 1.2 / np.sqrt(n)
    B = r.standard_normal((n, m))
    G = r.standard_normal((n, n))
    Q = G @ G.T / n + 1e-2 * np.eye(n)
    H = r.standard_normal((m, m))
    R = H @ H.T + np.eye(m)
    return A, B, Q, R


def dare_rel_residual(A, B, Q, R, X):
    xa, xb = X @ A, X @ B
    quad = (A.T @ xb) @ np.linalg.solve(R + B.T @ xb, B.T @ xa)
    terms = [A.T @ xa, X, quad, Q]
    return np.linalg.norm(terms[0] - X - quad + Q) / sum(np.linalg.norm(t) for t in terms)


@pytest.mark.parametrize("n", [1, 2, 3, 5, 8, 12, 20])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_dare_matches_scipy(n, seed):
    A, B, Q, R = random_discrete(n, seed)
    X, rep = cooparm.dare(A, B, Q, R, report=True)
    Xs = scipy.linalg.solve_discrete_are(A, B, Q, R)
    assert dare_rel_residual(A, B, Q, R, X) <= max(10 * dare_rel_residual(A, B, Q, R, Xs), 1e-14)
    assert cooparm.dare_residual(A, B, Q, R, X) == pytest.approx(rep["residual"], abs=1e-15)
    np.testing.assert_allclose(X, Xs, rtol=1e-8, atol=1e-9 * np.linalg.norm(Xs))
    K, S, E = cooparm.dlqr(A, B, Q, R)
    np.testing.assert_array_equal(S, X)
    np.testing.assert_allclose(K, np.linalg.solve(R + B.T @ X @ B, B.T @ X @ A), rtol=1e-10,
                               atol=1e-12 * np.abs(K).max())
    np.testing.assert_allclose(np.sort_complex(E), np.sort_complex(np.linalg.eigvals(A - B @ K)),
                               atol=1e-10)
    assert np.abs(E).max() < 1.0


@pytest.mark.parametrize("n", [2, 6, 12, 30])
def test_dlyap_and_stein_match_scipy(n, rng):
    A = rng.standard_normal((n, n)) * 0.9 / np.sqrt(n)
    G = rng.standard_normal((n, n))
    Q = G @ G.T
    X = cooparm.dlyap(A, Q)
    np.testing.assert_allclose(X, scipy.linalg.solve_discrete_lyapunov(A, Q), rtol=1e-9,
                               atol=1e-10 * np.linalg.norm(X))
    np.testing.assert_array_equal(X, X.T)
    # Stein form A X B' - X + C = 0 against the Kronecker system.
    m = max(1, n // 2)
    Bm = rng.standard_normal((m, m)) * 0.5 / np.sqrt(m)
    C = rng.standard_normal((n, m))
    Y = cooparm.dlyap(A, Bm, C)
    vec = np.linalg.solve(np.eye(n * m) - np.kron(Bm, A), C.flatten(order="F"))
    np.testing.assert_allclose(Y, vec.reshape((n, m), order="F"), rtol=1e-9, atol=1e-11)


def test_care_with_e_and_s_matches_scipy(rng):
    n, m = 5, 2
    A = rng.standard_normal((n, n))
    B = rng.standard_normal((n, m))
    Q, R = np.eye(n), np.eye(m)
    E = rng.standard_normal((n, n)) + 3 * np.eye(n)
    S = 0.1 * rng.standard_normal((n, m))
    X, rep = cooparm.care(A, B, Q, R, E=E, S=S, report=True)
    Xs = scipy.linalg.solve_continuous_are(A, B, Q, R, e=E, s=S)
    np.testing.assert_allclose(X, Xs, rtol=1e-8, atol=1e-9 * np.linalg.norm(Xs))
    assert rep["e_rcond"] is not None and 0 < rep["e_rcond"] <= 1
    assert rep["residual"] == pytest.approx(cooparm.care_residual(A, B, Q, R, X, E=E, S=S),
                                            abs=1e-15)
    K, Xl, poles = cooparm.lqr(A, B, Q, R, S)
    np.testing.assert_allclose(Xl, scipy.linalg.solve_continuous_are(A, B, Q, R, s=S),
                               rtol=1e-8, atol=1e-9)
    assert poles.dtype == np.complex128 and poles.real.max() < 0
    X, rep = cooparm.dare(A * 0.3, B, Q, R, E=E, S=S, report=True)
    np.testing.assert_allclose(X, scipy.linalg.solve_discrete_are(A * 0.3, B, Q, R, e=E, s=S),
                               rtol=1e-8, atol=1e-9 * np.linalg.norm(X))


def test_discretise_zoh_matches_scipy_signal(rng):
    A = rng.standard_normal((4, 4))
    B = rng.standard_normal((4, 2))
    Ad, Bd = cooparm.discretise_zoh(A, B, 0.01)
    Ads, Bds, *_ = scipy.signal.cont2discrete((A, B, np.eye(4), np.zeros((4, 2))), 0.01,
                                              method="zoh")
    np.testing.assert_allclose(Ad, Ads, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(Bd, Bds, rtol=1e-12, atol=1e-14)
    with pytest.raises(cooparm.InvalidInputError):
        cooparm.discretise_zoh(A, B, 0.0)


def test_empty_problems():
    e = np.zeros((0, 0))
    for m in (0, 2):
        b, r = np.zeros((0, m)), np.eye(m)
        X, rep = cooparm.care(e, b, e, r, report=True)
        assert X.shape == (0, 0) and rep["residual"] == 0.0
        X, rep = cooparm.care(e, b, e, r, E=e, S=np.zeros((0, m)), report=True)
        assert X.shape == (0, 0)
        X, rep = cooparm.dare(e, b, e, r, report=True)
        assert X.shape == (0, 0) and rep["stability"] == "stein"
        for f in (cooparm.lqr, cooparm.dlqr):
            K, S, E, rep = f(e, b, e, r, report=True)
            assert K.shape == (m, 0) and S.shape == (0, 0) and E.shape == (0,)
    for f in (cooparm.lyap, cooparm.dlyap):
        assert f(e, e).shape == (0, 0)
        assert f(e, e, None, e).shape == (0, 0)
        assert f(e, np.eye(2), np.zeros((0, 2))).shape == (0, 2)
    assert cooparm.sylvester(np.eye(2), e, np.zeros((2, 0))).shape == (2, 0)
    assert cooparm.expm(e).shape == (0, 0)
    assert cooparm.expm(e).dtype == np.float64


@pytest.mark.parametrize("dtype", [np.int32, np.int64, np.float32, bool])
def test_real_dtypes_become_float64(dtype):
    A = np.array([[1, 0], [1, 1]]).astype(dtype)
    B = np.array([[1], [0]]).astype(dtype)
    Q = np.eye(2).astype(dtype)
    R = np.eye(1).astype(dtype)
    X = cooparm.dare(A, B, Q, R)
    assert X.dtype == np.float64
    Xf = cooparm.dare(A.astype(float), B.astype(float), Q.astype(float), R.astype(float))
    np.testing.assert_array_equal(X, Xf)
    for out in (cooparm.dlyap(0.5 * A.astype(float), Q), cooparm.lqr(A, B, Q, R)[0],
                cooparm.dlqr(A, B, Q, R)[1], cooparm.discretise_zoh(A, B, 0.1)[0]):
        assert out.dtype == np.float64


def test_complex_arguments_are_dtype_errors():
    A, B, I2, R = np.eye(2) * 0.5, np.array([[1.0], [0.5]]), np.eye(2), np.eye(1)
    c = lambda m: m.astype(complex)  # noqa: E731
    calls = [
        lambda: cooparm.dare(c(A), B, I2, R), lambda: cooparm.dare(A, B, I2, R, E=c(I2)),
        lambda: cooparm.dare(A, B, I2, R, S=c(B)), lambda: cooparm.care(A, B, I2, R, S=c(B)),
        lambda: cooparm.care(A, B, I2, R, E=c(I2)), lambda: cooparm.lqr(A, B, I2, R, c(B)),
        lambda: cooparm.dlqr(A, c(B), I2, R), lambda: cooparm.dlyap(c(A), I2),
        lambda: cooparm.dlyap(A, I2, c(I2)), lambda: cooparm.lyap(A, I2, None, c(I2)),
        lambda: cooparm.discretise_zoh(A, c(B), 0.1),
        lambda: cooparm.dare_residual(A, B, I2, R, c(I2)),
    ]
    for call in calls:
        with pytest.raises(cooparm.DTypeError):
            call()


def test_errors_and_warnings():
    assert issubclass(cooparm.NearUnitCircleError, cooparm.RiccatiError)
    assert issubclass(cooparm.NearUnitCircleWarning, cooparm.CooparmWarning)
    assert issubclass(cooparm.NearUnitCircleWarning, RuntimeWarning)
    one = np.eye(1)
    # A closed loop 1 - 1e-12 from the circle: flagged (or refused).
    try:
        with pytest.warns(cooparm.NearUnitCircleWarning):
            X, rep = cooparm.dare(one, one, 1e-24 * one, one, report=True)
        assert rep["stability"] == "near_unit_circle"
        assert rep["near_circle"]["modulus"] >= 1 - rep["near_circle"]["margin"]
    except cooparm.NearUnitCircleError:
        pass
    # Certified at 1e-6, flagged when the margin asks for more.
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        _, rep = cooparm.dare(one, one, 1e-6 * one, one, report=True)
    assert rep["near_circle"] is None
    with pytest.warns(cooparm.NearUnitCircleWarning):
        cooparm.dare(one, one, 1e-6 * one, one, axis_margin=5e-3)
    # Not stabilisable, with the mode named.
    with pytest.raises(cooparm.NotStabilisableError):
        cooparm.dare(np.diag([2.0, 0.5]), np.array([[0.0], [1.0]]), np.eye(2), one)
    # A singular E, a singular Stein equation, C and E together, bad settings.
    with pytest.raises(cooparm.InvalidInputError, match="E is singular"):
        cooparm.dare(np.eye(2), np.ones((2, 1)), np.eye(2), one, E=np.ones((2, 2)))
    with pytest.raises(cooparm.SolverError, match="singular"):
        cooparm.dlyap(np.diag([2.0, 0.5]), np.eye(2))
    with pytest.raises(cooparm.InvalidInputError):
        cooparm.dlyap(np.eye(2), np.eye(2), np.eye(2), np.eye(2))
    with pytest.raises(cooparm.InvalidInputError, match="residual_tol"):
        cooparm.dare(0.5 * one, one, one, one, residual_tol=2.0)
    with pytest.raises(cooparm.ShapeError):
        cooparm.dare(np.eye(2), np.ones((2, 1)), np.eye(2), one, S=np.ones((2, 2)))


def test_dare_report_and_singular_r():
    # DAREX 3 (R = 0): the exact X = I.
    A = np.array([[2.0, -1.0], [1.0, 0.0]])
    B = np.array([[1.0], [0.0]])
    Q = np.diag([0.0, 1.0])
    X, rep = cooparm.dare(A, B, Q, np.zeros((1, 1)), report=True)
    np.testing.assert_array_equal(X, np.eye(2))
    assert set(rep) == {"method", "iterations", "refinement_steps", "residual", "asymmetry",
                        "stability", "spectral_radius", "near_circle", "e_rcond"}
    assert rep["method"] in ("sda", "schur")
