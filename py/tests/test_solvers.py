"""Solvers against SciPy (seeded, stabilisable systems n = 2..30; the Scout SDC problem)."""

import numpy as np
import pytest
from scipy import linalg

import cooparm
from conftest import scout_sdc


def random_system(n, seed):
    """A seeded stabilisable (controllable almost surely) and detectable system."""
    r = np.random.default_rng(1000 + n + 97 * seed)
    m = max(1, n // 3)
    A = r.standard_normal((n, n))
    B = r.standard_normal((n, m))
    G = r.standard_normal((n, n))
    Q = G @ G.T / n + 1e-2 * np.eye(n)
    H = r.standard_normal((m, m))
    R = H @ H.T + np.eye(m)
    return A, B, Q, R


def care_residual(A, B, Q, R, K):
    """Relative residual ||A'K + KA - K B R^-1 B' K + Q||_F / (sum of term norms)."""
    S = B @ np.linalg.solve(R, B.T)
    terms = [A.T @ K, K @ A, K @ S @ K, Q]
    res = terms[0] + terms[1] - terms[2] + terms[3]
    return np.linalg.norm(res) / sum(np.linalg.norm(t) for t in terms)


def cond_care(A, B, R, K):
    """Rough conditioning indicator: closed-loop stability margin and size of K."""
    S = B @ np.linalg.solve(R, B.T)
    margin = -np.max(np.linalg.eigvals(A - S @ K).real)
    return np.linalg.norm(K) * np.linalg.norm(A) / max(margin, 1e-300)




@pytest.mark.parametrize("n", list(range(2, 31)))
@pytest.mark.parametrize("seed", [0, 1])
def test_care_matches_scipy(n, seed):
    A, B, Q, R = random_system(n, seed)
    K = cooparm.care(A, B, Q, R)
    Ks = linalg.solve_continuous_are(A, B, Q, R)
    ours, theirs = care_residual(A, B, Q, R, K), care_residual(A, B, Q, R, Ks)
    # Residual no worse than SciPy's (below 1e-15 n both are at the rounding
    # floor and not compared).
    assert ours <= max(theirs, 1e-15 * n), (ours, theirs)
    np.testing.assert_array_equal(K, K.T)
    S = B @ np.linalg.solve(R, B.T)
    assert np.max(np.linalg.eigvals(A - S @ K).real) < 0
    if cond_care(A, B, R, Ks) < 1e4:
        np.testing.assert_allclose(K, Ks, rtol=1e-9, atol=1e-9 * np.linalg.norm(Ks))
    else:  # ill-conditioned: agreement to the conditioning
        np.testing.assert_allclose(K, Ks, rtol=1e-6, atol=1e-6 * np.linalg.norm(Ks))


@pytest.mark.parametrize("seed", range(5))
def test_care_scout_sdc_matches_scipy(seed):
    A, B, Q, R = scout_sdc(seed)
    K, report = cooparm.care(A, B, Q, R, report=True)
    Ks = linalg.solve_continuous_are(A, B, Q, R)
    assert care_residual(A, B, Q, R, K) <= max(care_residual(A, B, Q, R, Ks), 1e-14)
    np.testing.assert_allclose(K, Ks, rtol=1e-9, atol=1e-9 * np.linalg.norm(Ks))
    assert report["residual"] < 1e-12
    assert cooparm.care_residual(A, B, Q, R, K) == pytest.approx(report["residual"], abs=1e-15)


def test_care_of_independent_subsystems_matches_scipy():
    # Two random systems with their states interleaved: solved block by
    # block, the same K as SciPy's whole-matrix Schur method.
    rng = np.random.default_rng(4)
    blocks = [(rng.standard_normal((k, k)) * 0.5, rng.standard_normal((k, 2))) for k in (3, 4)]
    n = 7
    perm = rng.permutation(n)
    A, B = np.zeros((n, n)), np.zeros((n, 4))
    off = 0
    for b, (a_blk, b_blk) in enumerate(blocks):
        k = a_blk.shape[0]
        idx = perm[off:off + k]
        A[np.ix_(idx, idx)] = a_blk
        B[np.ix_(idx, [2 * b, 2 * b + 1])] = b_blk
        off += k
    Q, R = np.eye(n), np.eye(4)
    K, report = cooparm.care(A, B, Q, R, report=True)
    assert report["subsystems"] == 2
    Ks = linalg.solve_continuous_are(A, B, Q, R)
    np.testing.assert_allclose(K, Ks, rtol=1e-10, atol=1e-10 * np.linalg.norm(Ks))


def test_care_double_integrator_closed_form():
    K = cooparm.care([[0, 1], [0, 0]], [[0], [1]], np.eye(2), [[1]])
    np.testing.assert_allclose(K, [[3 ** 0.5, 1], [1, 3 ** 0.5]], rtol=1e-14)
    assert K.dtype == np.float64


def test_not_stabilisable_is_a_riccati_error():
    with pytest.raises(cooparm.NotStabilisableError) as e:
        cooparm.care(np.eye(2), [[1.0], [0.0]], np.eye(2), [[1.0]])
    assert isinstance(e.value, cooparm.RiccatiError)
    assert isinstance(e.value, cooparm.CooparmError)


def test_not_detectable_is_a_riccati_error():
    # Undamped oscillator (eigenvalues +-i) with Q = 0: unobserved on the axis.
    A = [[0.0, 1.0], [-1.0, 0.0]]
    with pytest.raises(cooparm.RiccatiError):
        cooparm.care(A, [[0.0], [1.0]], np.zeros((2, 2)), [[1.0]])


@pytest.mark.parametrize("n", [2, 5, 12, 30])
def test_lyap_matches_scipy(n, rng):
    A = rng.standard_normal((n, n)) - 2 * n ** 0.5 * np.eye(n)
    G = rng.standard_normal((n, n))
    Q = G @ G.T
    X = cooparm.lyap(A, Q)  # A X + X A' + Q = 0 (python-control)
    Xs = linalg.solve_continuous_lyapunov(A, -Q)  # SciPy: A X + X A^H = Q
    res = np.linalg.norm(A @ X + X @ A.T + Q) / np.linalg.norm(Q)
    res_s = np.linalg.norm(A @ Xs + Xs @ A.T + Q) / np.linalg.norm(Q)
    assert res <= max(10 * res_s, 1e-14 * n)
    np.testing.assert_allclose(X, Xs, rtol=1e-9, atol=1e-10 * np.linalg.norm(Xs))
    # A non-symmetric right-hand side.
    C = rng.standard_normal((n, n))
    np.testing.assert_allclose(cooparm.lyap(A, C), linalg.solve_continuous_lyapunov(A, -C),
                               rtol=1e-9, atol=1e-10 * np.linalg.norm(C))


@pytest.mark.parametrize("n,m", [(2, 2), (3, 7), (12, 12), (30, 4)])
def test_sylvester_matches_scipy(n, m, rng):
    A = rng.standard_normal((n, n)) + 3 * np.eye(n)
    B = rng.standard_normal((m, m)) + 3 * np.eye(m)
    C = rng.standard_normal((n, m))
    X = cooparm.sylvester(A, B, C)  # A X + X B = C
    Xs = linalg.solve_sylvester(A, B, C)
    res = np.linalg.norm(A @ X + X @ B - C)
    res_s = np.linalg.norm(A @ Xs + Xs @ B - C)
    assert res <= max(10 * res_s, 1e-13 * np.linalg.norm(C))
    np.testing.assert_allclose(X, Xs, rtol=1e-9, atol=1e-10 * np.linalg.norm(Xs))


@pytest.mark.parametrize("n", [1, 2, 6, 12, 30])
@pytest.mark.parametrize("scale", [1e-3, 1.0, 20.0])
def test_expm_matches_scipy(n, scale, rng):
    A = scale * rng.standard_normal((n, n)) / n ** 0.5
    E, Es = cooparm.expm(A), linalg.expm(A)
    np.testing.assert_allclose(E, Es, rtol=1e-11 * max(1.0, scale), atol=1e-13 * np.linalg.norm(Es))


def test_expm_scout_closed_loop():
    A, B, Q, R = scout_sdc(3)
    K = cooparm.care(A, B, Q, R)
    Acl = (A - B @ np.linalg.solve(R, B.T) @ K) * 0.1
    E = linalg.expm(Acl)
    np.testing.assert_allclose(cooparm.expm(Acl), E, rtol=1e-10, atol=1e-11 * np.linalg.norm(E))


def test_finite_horizon_gain_limits_and_riccati_ode():
    A, B, Q, R = scout_sdc(1)
    F = np.zeros_like(Q)
    S = B @ np.linalg.solve(R, B.T)
    K0, Kd0, Kss = cooparm.finite_horizon_gain(A, B, Q, R, F, 0.0)
    np.testing.assert_allclose(K0, F, atol=1e-9 * np.linalg.norm(Kss))  # K(t_f) = F
    Kinf, _, _ = cooparm.finite_horizon_gain(A, B, Q, R, F, 50.0)
    np.testing.assert_allclose(Kinf, Kss, rtol=1e-8, atol=1e-8 * np.linalg.norm(Kss))
    np.testing.assert_allclose(Kss, linalg.solve_continuous_are(A, B, Q, R), rtol=1e-9,
                               atol=1e-9 * np.linalg.norm(Kss))
    K, Kd, _ = cooparm.finite_horizon_gain(A, B, Q, R, F, 0.3)
    # eq (5): -dK/dt = A'K + KA - K S K + Q
    rhs = -(A.T @ K + K @ A - K @ S @ K + Q)
    np.testing.assert_allclose(Kd, rhs, rtol=1e-8, atol=1e-8 * np.linalg.norm(rhs))


def test_psa_series_converges_to_care():
    A0, B0, Q, R = scout_sdc(2)
    A1, _, _, _ = scout_sdc(4)
    dA = A1 - A0
    series = cooparm.psa_series(A0, B0, Q, R, dA, order=12)
    assert series.order >= 1 and len(series.terms) == series.order + 1
    np.testing.assert_allclose(series.terms[0], cooparm.care(A0, B0, Q, R), rtol=1e-12, atol=1e-12)
    g = 0.05
    Kg = series.eval(g)
    Kx = linalg.solve_continuous_are(A0 + g * dA, B0, Q, R)
    assert np.linalg.norm(Kg - Kx) / np.linalg.norm(Kx) < 1e-6
    assert series.status(g)["truncation_residual"] < 1e-6
    general = cooparm.psa_general(A0, B0, Q, R, order=12)
    out = general.eval(A0 + g * dA)
    np.testing.assert_allclose(out["K"], Kg, rtol=1e-8, atol=1e-8 * np.linalg.norm(Kx))
