"""cooparm.care on SciPy's CAREX test cases (data: scipy_carex_cases.py)."""

import os
import warnings

import numpy as np
import pytest

import cooparm
from conventions import to_cooparm
from scipy_carex_cases import CASES, NPZ_CASES


def scipy_residual(X, a, b, q, r):
    """SciPy's own check: ``X a + a' X + q - X b r^-1 b' X``."""
    res = X @ a + a.T @ X + q
    xb = X @ b
    return res - xb @ np.linalg.solve(r, xb.T)


def solve(a, b, q, r):
    """``(K, report, warnings)`` or the raised error."""
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        K, rep = cooparm.care(a, b, q, r, report=True)
    return K, rep, [x.category for x in w]


def check_case(a, b, q, r, dec, known_failure):
    a, b, q, r = to_cooparm(a, b, q, r)
    if known_failure:
        # SciPy itself fails: cooparm solves to a backward error of 1e-12
        # (its relative residual) or refuses with a typed error.
        try:
            K, rep, _ = solve(a, b, q, r)
        except cooparm.CooparmError as e:
            assert type(e) is not cooparm.CooparmError, "the error must be a subclass"
            return "refused", e
        assert cooparm.care_residual(a, b, q, r, K) <= 1e-12
        return "solved", rep
    K, rep, warned = solve(a, b, q, r)
    np.testing.assert_array_almost_equal(scipy_residual(K, a, b, q, r), 0.0, decimal=dec)
    assert np.allclose(K, K.T, rtol=0, atol=1e-12 * np.abs(K).max())
    # Closed-loop stability from numpy's eigenvalues.
    acl = a - b @ np.linalg.solve(r, b.T) @ K
    re = np.linalg.eigvals(acl).real.max()
    if rep["near_axis"] is None:
        assert re < 0.0, re
        assert cooparm.NearImaginaryAxisWarning not in warned
    else:
        assert cooparm.NearImaginaryAxisWarning in warned
        assert rep["stability"] == "near_imaginary_axis"
        assert abs(re) <= 10 * rep["near_axis"]["margin"], (re, rep["near_axis"])
    return "solved", rep


@pytest.mark.parametrize("case", CASES, ids=[f"scipy{c[0]}-carex{c[1]}" for c in CASES])
def test_scipy_carex(case):
    _, _, a, b, q, r, dec, known_failure = case
    check_case(a, b, q, r, dec, known_failure)


def _scipy_data_dir():
    try:
        import scipy.linalg
    except ImportError:
        return None
    d = os.path.join(os.path.dirname(scipy.linalg.__file__), "tests", "data")
    return d if os.path.isdir(d) else None


@pytest.mark.parametrize("case", NPZ_CASES, ids=[f"scipy{c[0]}-carex{c[1]}" for c in NPZ_CASES])
def test_scipy_carex_data_files(case):
    _, _, fname, dec, known_failure = case
    d = _scipy_data_dir()
    path = os.path.join(d, fname) if d else None
    if path is None or not os.path.exists(path):
        pytest.skip(f"the installed SciPy ships no {fname}")
    with np.load(path) as f:
        a, b, q, r = f["A"], f["B"], f["Q"], f["R"]
    outcome, detail = check_case(a, b, q, r, dec, known_failure)
    if outcome == "refused":
        # No uncontrollable-mode claim about a stable mode.
        assert not isinstance(detail, cooparm.NotStabilisableError) or "e+" not in str(detail) \
            or float(str(detail).split("eigenvalue ")[1].split(" ")[0]) >= 0.0, str(detail)


def test_indefinite_q_agrees_with_scipy():
    """The three published cases with an indefinite Q give SciPy's X."""
    from scipy.linalg import solve_continuous_are
    for idx in (2, 3):
        _, _, a, b, q, r, _, _ = CASES[[c[0] for c in CASES].index(idx)]
        assert np.linalg.eigvalsh(q).min() < 0.0
        A, B, Q, R = to_cooparm(a, b, q, r)
        K = cooparm.care(A, B, Q, R)
        X = solve_continuous_are(a, b, q, r)
        assert np.linalg.norm(K - X) <= 1e-10 * np.linalg.norm(X), idx


def test_carex_11_exact_and_flagged():
    """CAREX 11 (SciPy's case 10): exact X = [[2, 1], [1, 1]], whose closed
    loop has its eigenvalues at +-i: solved to 8 digits, flagged."""
    a, b, q, r = to_cooparm([[3, 1.], [4, 2]], [[1], [1]], [[-11, -5], [-5, -2.]], 1.)
    with pytest.warns(cooparm.NearImaginaryAxisWarning):
        K = cooparm.care(a, b, q, r)
    assert np.abs(K - [[2, 1], [1, 1]]).max() < 1e-7


def test_near_axis_case_is_flagged_and_margin_is_a_setting():
    """CAREX 14 with d = 1e-6 (SciPy's case 13): closed-loop real parts about
    -5e-13 at |lambda| = 1."""
    _, _, a, b, q, r, _, _ = CASES[[c[0] for c in CASES].index(13)]
    A, B, Q, R = to_cooparm(a, b, q, r)
    with pytest.warns(cooparm.NearImaginaryAxisWarning):
        _, rep = cooparm.care(A, B, Q, R, report=True)
    assert rep["stability"] == "near_imaginary_axis"
    assert rep["near_axis"]["margin"] >= 1e-10
    assert abs(abs(rep["near_axis"]["im"]) - 1.0) < 1e-3
    # The same problem at d = 1e-2 is certified without a warning.
    d = 1e-2
    A2 = np.array([[-d, 1, 0, 0], [-1, -d, 0, 0], [0, 0, d, 1], [0, 0, -1, d]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        _, rep = cooparm.care(A2, B, Q, R, report=True)
    assert rep["near_axis"] is None
    # ... and flagged once the margin asks for more than its real parts.
    with pytest.warns(cooparm.NearImaginaryAxisWarning):
        cooparm.care(A2, B, Q, R, axis_margin=5e-3)
