"""python-control's test cases for lyap, dlyap, care, dare, lqr and dlqr, run
against cooparm (data: python_control_cases.py; the convention translation:
conventions.py). Each check is python-control's, with its tolerance
(``assert_array_almost_equal``: 6 decimals); the slycot-only cases (the
generalised Lyapunov equations, the Stein form of dlyap, the slycot/SciPy
comparison) are run too, since cooparm solves them."""

import numpy as np
import pytest
import scipy.linalg
from numpy.linalg import solve
from numpy.testing import assert_array_almost_equal, assert_array_less

import conventions as cv
import cooparm
import python_control_cases as data
from python_control_cases import DECIMAL


@pytest.mark.parametrize("k", range(len(data.LYAP)))
def test_lyap(k):
    A, Q = data.LYAP[k]
    X = cv.lyap(A, Q)
    assert_array_almost_equal(A @ X + X @ A.T + Q, np.zeros((2, 2)), decimal=DECIMAL)


@pytest.mark.parametrize("k", range(len(data.LYAP_SYLVESTER)))
def test_lyap_sylvester(k):
    A, B, C = data.LYAP_SYLVESTER[k]
    X = cv.lyap(A, B, C)
    A2, C2 = np.atleast_2d(A), np.atleast_2d(C)
    assert_array_almost_equal(A2 @ X + X @ B + C2, np.zeros(C2.shape), decimal=DECIMAL)


def test_lyap_g():
    A, Q, E = data.LYAP_G
    X = cv.lyap(A, Q, None, E)
    assert_array_almost_equal(A @ X @ E.T + E @ X @ A.T + Q, np.zeros((2, 2)), decimal=DECIMAL)


@pytest.mark.parametrize("k", range(len(data.DLYAP)))
def test_dlyap(k):
    A, Q = data.DLYAP[k]
    X = cv.dlyap(A, Q)
    assert_array_almost_equal(A @ X @ A.T - X + Q, np.zeros((2, 2)), decimal=DECIMAL)
    # python-control's 'scipy' method is solve_discrete_lyapunov.
    assert_array_almost_equal(X, scipy.linalg.solve_discrete_lyapunov(A, Q), decimal=12)


def test_dlyap_g():
    A, Q, E = data.DLYAP_G
    X = cv.dlyap(A, Q, None, E)
    assert_array_almost_equal(A @ X @ A.T - E @ X @ E.T + Q, np.zeros((2, 2)), decimal=DECIMAL)


@pytest.mark.parametrize("k", range(len(data.DLYAP_SYLVESTER)))
def test_dlyap_sylvester(k):
    A, B, C = data.DLYAP_SYLVESTER[k]
    X = cv.dlyap(A, B, C)
    A2, C2 = np.atleast_2d(A), np.atleast_2d(C)
    assert_array_almost_equal(A2 @ X @ B.T - X + C2, np.zeros(C2.shape), decimal=DECIMAL)


def test_care():
    A, B, Q = data.CARE
    X, L, G = cv.care(A, B, Q)
    M = A.T @ X + X @ A - X @ B @ B.T @ X + Q
    assert_array_almost_equal(M, np.zeros((2, 2)), decimal=DECIMAL)
    assert_array_almost_equal(B.T @ X, G, decimal=DECIMAL)
    assert L.real.max() < 0


def test_care_g():
    A, B, Q, R, S, E = data.CARE_G
    X, L, G = cv.care(A, B, Q, R, S, E)
    Gref = solve(R, B.T @ X @ E + S.T)
    assert_array_almost_equal(Gref, G, decimal=DECIMAL)
    assert_array_almost_equal(A.T @ X @ E + E.T @ X @ A - (E.T @ X @ B + S) @ Gref + Q,
                              np.zeros((2, 2)), decimal=DECIMAL)
    assert_array_almost_equal(X, scipy.linalg.solve_continuous_are(A, B, Q, R, E, S), decimal=10)


def test_care_g2():
    A, B, Q, R, S, E = data.CARE_G2
    X, L, G = cv.care(A, B, Q, R, S, E)
    Gref = 1 / R * (B.T @ X @ E + S.T)
    assert_array_almost_equal(A.T @ X @ E + E.T @ X @ A - (E.T @ X @ B + S) @ Gref + Q,
                              np.zeros((2, 2)), decimal=DECIMAL)
    assert_array_almost_equal(Gref, G, decimal=DECIMAL)


@pytest.mark.parametrize("k", range(len(data.DARE)))
def test_dare(k):
    A, B, Q, R = data.DARE[k]
    X, L, G = cv.dare(A, B, Q, R)
    R2 = np.atleast_2d(R)
    Gref = solve(B.T @ X @ B + R2, B.T @ X @ A)
    assert_array_almost_equal(Gref, G, decimal=DECIMAL)
    assert_array_almost_equal(X, A.T @ X @ A - A.T @ X @ B @ Gref + Q, decimal=DECIMAL)
    assert_array_less(abs(scipy.linalg.eigvals(A - B @ G)), 1.0)


def test_dare_compare():
    """python-control compares dare(A, B, Q, R) with the generalised call
    with S = 0, E = I (assert_almost_equal, 7 decimals)."""
    A, B, Q, R = data.DARE_COMPARE
    S, E = np.zeros((A.shape[0], B.shape[1])), np.eye(A.shape[0])
    X1, L1, G1 = cv.dare(A, B, Q, R)
    X2, L2, G2 = cv.dare(A, B, Q, R, S, E)
    np.testing.assert_almost_equal(X1, X2)
    np.testing.assert_almost_equal(np.sort_complex(L1), np.sort_complex(L2))
    np.testing.assert_almost_equal(G1, G2)


def test_dare_g():
    A, B, Q, R, S, E = data.DARE_G
    X, L, G = cv.dare(A, B, Q, R, S, E)
    Gref = solve(B.T @ X @ B + R, B.T @ X @ A + S.T)
    assert_array_almost_equal(Gref, G, decimal=DECIMAL)
    assert_array_almost_equal(E.T @ X @ E, A.T @ X @ A - (A.T @ X @ B + S) @ Gref + Q,
                              decimal=DECIMAL)
    assert_array_less(abs(scipy.linalg.eigvals(A - B @ G, E)), 1.0)


def test_dare_g2():
    A, B, Q, R, S, E = data.DARE_G2
    X, L, G = cv.dare(A, B, Q, R, S, E)
    AtXA, AtXB, BtXA, BtXB, EtXE = A.T @ X @ A, A.T @ X @ B, B.T @ X @ A, B.T @ X @ B, E.T @ X @ E
    assert_array_almost_equal(EtXE, AtXA - (AtXB + S) @ solve(BtXB + R, BtXA + S.T) + Q,
                              decimal=DECIMAL)
    assert_array_almost_equal((BtXA + S.T) / (BtXB + R), G, decimal=DECIMAL)
    assert_array_less(abs(scipy.linalg.eigvals(A - B @ G, E)), 1.0)


def test_raise():
    """python-control's test_raise: shape errors (ControlDimension there,
    ShapeError here) and non-symmetric weights (ControlArgument there,
    InvalidInputError here); both are ValueError in cooparm."""
    d = data.RAISE
    A, Q, C, E = d["A"], d["Q"], d["C"], d["E"]
    for f in (cv.lyap, cv.dlyap):
        for args in ((d["Afq"], Q), (A, d["Qfq"]), (d["Afq"], Q, C), (A, d["Qfq"], C),
                     (A, Q, d["Cfd"]), (A, d["Qfq"], None, E), (A, Q, None, d["Efq"])):
            with pytest.raises(cooparm.ShapeError):
                f(*args)
        # Both C and E: an invalid set of arguments there and here.
        with pytest.raises(cooparm.InvalidInputError):
            f(A, Q, C, E)
        # python-control refuses a non-symmetric Q in lyap/dlyap before
        # solving; cooparm's Lyapunov solvers take any Q, and here refuse
        # the equation itself: A has the eigenvalues 1 and -1, so both
        # lambda_1 + lambda_2 = 0 and lambda_1 lambda_2 = -1, lambda^2 = 1.
        with pytest.raises(cooparm.SolverError, match="singular"):
            f(A, d["Qfs"])
        # With E the eigenvalues (those of E^-1 A, 0.77 and -0.43) make both
        # equations solvable: cooparm solves them.
        Qfs = d["Qfs"]
        X = f(A, Qfs, None, E)
        if f is cv.lyap:
            res = A @ X @ E.T + E @ X @ A.T + Qfs
        else:
            res = A @ X @ A.T - E @ X @ E.T + Qfs
        assert np.abs(res).max() < 1e-12
    B, Bf, R = d["B"], d["Bf"], Q
    S, Sf, Ef = d["S"], d["Sf"], d["Ef"]
    for args in ((d["Afq"], B, Q), (A, B, d["Qfq"]), (A, Bf, Q), (1, B, 1)):
        with pytest.raises(cooparm.ShapeError):
            cv.care(*args)
    with pytest.raises(cooparm.InvalidInputError):
        cv.care(A, B, d["Qfs"])
    with pytest.raises(cooparm.InvalidInputError):
        cv.dare(A, B, Q, d["Qfs"])
    for f in (cv.care, cv.dare):
        for args in ((d["Afq"], B, Q, R, S, E), (A, B, d["Qfq"], R, S, E), (A, Bf, Q, R, S, E),
                     (A, B, Q, R, S, Ef), (A, B, Q, d["Qfq"], S, E), (A, B, Q, R, Sf, E)):
            with pytest.raises(cooparm.ShapeError):
                f(*args)
        for args in ((A, B, d["Qfs"], R, S, E), (A, B, Q, d["Qfs"], S, E)):
            with pytest.raises(cooparm.InvalidInputError):
                f(*args)


def test_lqr_integrator():
    """statefbk_test test_LQR_integrator / check_LQR."""
    A, B, Q, R = data.LQR_INTEGRATOR
    K, S, poles = cv.lqr(A, B, Q, R)
    S_expected = np.sqrt(Q @ R)
    K_expected = S_expected / R
    np.testing.assert_array_almost_equal(S, S_expected)
    np.testing.assert_array_almost_equal(K, K_expected)
    np.testing.assert_array_almost_equal(poles, -np.squeeze(np.asarray(K_expected)))


def test_dlqr_4args():
    """statefbk_test test_DLQR_4args / check_DLQR."""
    A, B, Q, R = data.DLQR_4ARGS
    K, S, poles = cv.dlqr(A, B, Q, R)
    np.testing.assert_array_almost_equal(S, Q)
    np.testing.assert_array_almost_equal(K, 0)
    np.testing.assert_array_almost_equal(poles, 0)


@pytest.mark.parametrize("f", [cv.lqr, cv.dlqr])
def test_lqr_call_format(f):
    """statefbk_test test_lqr_call_format, on a seeded system (python-control
    draws one with rss): N = 0 gives the same answer as no N; inconsistent
    dimensions are refused."""
    rng = np.random.default_rng(7)
    A = rng.standard_normal((2, 2)) * 0.5
    B = rng.standard_normal((2, 2))
    C = rng.standard_normal((3, 2))
    Q, R, N = np.eye(2), np.eye(2), np.zeros((2, 2))
    Kref, Sref, Eref = f(A, B, Q, R)
    K, S, E = f(A, B, Q, R, N)
    np.testing.assert_array_almost_equal(Kref, K)
    np.testing.assert_array_almost_equal(Sref, S)
    np.testing.assert_array_almost_equal(np.sort_complex(Eref), np.sort_complex(E))
    with pytest.raises(cooparm.ShapeError):
        f(A, C, Q, R)
    with pytest.raises(cooparm.ShapeError):
        f(A, B, C, R, Q)
    with pytest.raises(TypeError):
        f(A, B)


@pytest.mark.parametrize("f", [cv.lqr, cv.dlqr])
def test_lqr_indefinite_cross_weight(f):
    """testLQR_warning / testDLQR_warning, marked xfail by python-control
    ("warning not implemented"): [Q N; N' R] is indefinite. cooparm solves
    to a backward error of 1e-12 or refuses with a typed error."""
    A, B, Q, R, N = data.LQR_INDEFINITE
    assert np.linalg.eigvalsh(np.block([[Q, N], [N.T, R]])).min() < 0
    try:
        K, S, E, rep = (cooparm.lqr if f is cv.lqr else cooparm.dlqr)(A, B, Q, R, N, report=True)
    except cooparm.CooparmError as e:
        assert type(e) is not cooparm.CooparmError
        return
    if f is cv.lqr:
        assert cooparm.care_residual(A, B, Q, R, S, S=N) <= 1e-12
        assert E.real.max() < 0
    else:
        assert cooparm.dare_residual(A, B, Q, R, S, S=N) <= 1e-12
        assert np.abs(E).max() < 1
    assert rep["residual"] <= 1e-12


def test_care_stabilizing():
    """statefbk_test test_care (stabilizing=True): Re(L) < 0."""
    X, L, G = cv.care(*data.CARE_STABILIZING)
    assert np.all(np.real(L) < 0)


def test_dare_stabilizing():
    """statefbk_test test_dare (stabilizing=True): |L| < 1."""
    X, L, G = cv.dare(*data.DARE_STABILIZING)
    assert np.all(np.abs(L) - 1 < 0)
