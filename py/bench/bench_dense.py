"""Dense solvers beyond the Scout: cooparm against SLICOT and SciPy in one process.

    python py/bench/bench_dense.py [--sizes 12 24 48 96] [--reps 15]

Needs ``slycot`` (SLICOT's Python wrapper; ``pip install slycot``) besides
numpy and scipy. For each state count n, a coupled problem of the Scout's
shape (every joint coupled to every other through a dense inverse inertia):

    A = [[0, I], [0, W]],  B = [[0], [M^-1]],  W = -M^-1 D,
    M^-1 = V diag(0.5 .. 5) V (V the orthogonal discrete sine transform:
    dense, SPD),  D = diag(0.5 .. 2),  Q = 100 I,  R = 0.01 I

(n / 2 joints, one input each). Three problems are solved:

* CARE: ``cooparm.care(A, B, Q, R)`` against SLICOT ``sb02md`` (given
  ``G = B R^-1 B'``) and ``scipy.linalg.solve_continuous_are``.
* Lyapunov ``A_cl X + X A_cl' + C = 0`` with the closed loop
  ``A_cl = A - G K`` and ``C = Q + K G K``: ``cooparm.lyap`` against
  ``sb03md`` (``sb03md57``, ``trana='T'``) and
  ``scipy.linalg.solve_continuous_lyapunov``.
* expm: ``exp(0.01 A)`` (one 10 ms step of the open loop) and
  ``exp(A_cl)`` (stiff: the closed loop's fast poles need many squarings),
  ``cooparm.expm`` against ``scipy.linalg.expm``.

Every library runs single-threaded (the BLAS under NumPy, SciPy and
SLICOT is limited to one thread below). Timing: each repeat times a loop of calls of every contender in turn
(interleaved, so that a slow phase of a shared machine hits all of them);
the figure is the median over the repeats of the time per call. Residuals
are computed here, the same way for every contender: relative CARE
residual ``||A'X + XA - XGX + Q||_F / (||Q|| + 2 ||A'X|| + ||XGX||)``,
relative Lyapunov residual ``||A X + X A' + C||_F / (2 ||A X|| + ||C||)``,
and for expm the relative error against an exponential computed in
extended precision (numpy ``longdouble``: Taylor series of degree 30 with
scaling and squaring; on these matrices within 1e-15 of a 200-bit
exponential, so the errors of 1e-14 it measures are the contenders').
"""

import argparse
import os
import statistics
import time

# One thread for the BLAS under NumPy, SciPy and SLICOT, as cooparm runs
# (set before NumPy loads it; an explicit setting in the environment wins).
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402
from scipy import linalg  # noqa: E402

import cooparm  # noqa: E402

try:
    import slycot
except ImportError as e:  # pragma: no cover - a bench, not a test
    raise SystemExit("bench_dense.py needs slycot: pip install slycot") from e


def scout_shaped(n):
    """The coupled problem of the module docstring at ``n`` states (the
    matrices of Rust's ``test_support::coupled::scout_shaped``)."""
    k = n // 2
    i = np.arange(1, k + 1)
    V = np.sqrt(2.0 / (k + 1)) * np.sin(np.pi * np.outer(i, i) / (k + 1))
    Minv = V @ np.diag(np.linspace(0.5, 5.0, k)) @ V
    Minv = 0.5 * (Minv + Minv.T)
    D = np.diag(np.linspace(0.5, 2.0, k))
    A = np.zeros((n, n))
    A[:k, k:] = np.eye(k)
    A[k:, k:] = -Minv @ D
    B = np.zeros((n, k))
    B[k:, :] = Minv
    return A, B, 100.0 * np.eye(n), 0.01 * np.eye(k)


def care_residual(A, G, Q, X):
    AX = A.T @ X
    XGX = X @ G @ X
    E = AX + AX.T - XGX + Q
    return np.linalg.norm(E) / (np.linalg.norm(Q) + 2 * np.linalg.norm(AX) + np.linalg.norm(XGX))


def lyap_residual(A, C, X):
    AX = A @ X
    E = AX + AX.T + C
    return np.linalg.norm(E) / (2 * np.linalg.norm(AX) + np.linalg.norm(C))


def expm_reference(A):
    """``exp(A)`` in numpy longdouble (64-bit significand on x86)."""
    M = A.astype(np.longdouble)
    norm = float(np.max(np.sum(np.abs(A), axis=0)))
    s = max(0, int(np.ceil(np.log2(norm))) + 4) if norm > 0 else 0
    M = M / np.longdouble(2.0) ** s
    E = np.eye(A.shape[0], dtype=np.longdouble)
    term = np.eye(A.shape[0], dtype=np.longdouble)
    for j in range(1, 31):
        term = term @ M / np.longdouble(j)
        E = E + term
    for _ in range(s):
        E = E @ E
    return E


def rel_err(X, ref):
    ref64 = ref.astype(np.float64)
    return float(np.linalg.norm((X.astype(np.longdouble) - ref).astype(np.float64)) / np.linalg.norm(ref64))


def time_interleaved(calls, reps, budget=0.02):
    """Median seconds per call of each callable in ``calls``, interleaved."""
    numbers = []
    for f in calls:
        f()
        t0 = time.perf_counter()
        f()
        dt = max(time.perf_counter() - t0, 1e-7)
        numbers.append(max(1, int(budget / dt)))
    samples = [[] for _ in calls]
    for _ in range(reps):
        for i, (f, num) in enumerate(zip(calls, numbers)):
            t0 = time.perf_counter()
            for _ in range(num):
                f()
            samples[i].append((time.perf_counter() - t0) / num)
    return [statistics.median(s) for s in samples]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[12, 24, 48, 96])
    ap.add_argument("--reps", type=int, default=15)
    args = ap.parse_args()

    rows = []
    for n in args.sizes:
        A, B, Q, R = scout_shaped(n)
        G = B @ np.linalg.solve(R, B.T)
        G = 0.5 * (G + G.T)

        def ours_care():
            return cooparm.care(A, B, Q, R)

        def sb02md():
            return slycot.sb02md(n, A, G, Q, "C")[0]

        def scipy_care():
            return linalg.solve_continuous_are(A, B, Q, R)

        t = time_interleaved([ours_care, sb02md, scipy_care], args.reps)
        X = [f() for f in (ours_care, sb02md, scipy_care)]
        res = [care_residual(A, G, Q, x) for x in X]
        rows.append(("CARE", n, t, res))
        K = X[0]

        Acl = A - G @ K
        C = Q + K @ G @ K
        C = 0.5 * (C + C.T)

        def ours_lyap():
            return cooparm.lyap(Acl, C)

        def sb03md():
            _, _, x, scale, _, _, _ = slycot.sb03md57(Acl, C=-C, dico="C", job="X", fact="N",
                                                       trana="T")
            return x / scale

        def scipy_lyap():
            return linalg.solve_continuous_lyapunov(Acl, -C)

        t = time_interleaved([ours_lyap, sb03md, scipy_lyap], args.reps)
        res = [lyap_residual(Acl, C, f()) for f in (ours_lyap, sb03md, scipy_lyap)]
        rows.append(("Lyapunov", n, t, res))

        for label, M in (("expm 0.01 A", 0.01 * A), ("expm A_cl", Acl)):
            ref = expm_reference(M)

            def ours_expm(M=M):
                return cooparm.expm(M)

            def scipy_expm(M=M):
                return linalg.expm(M)

            t = time_interleaved([ours_expm, scipy_expm], args.reps)
            res = [rel_err(f(), ref) for f in (ours_expm, scipy_expm)]
            rows.append((label, n, t + [float("nan")], res + [float("nan")]))

    print(f"{'problem':<12} {'n':>3}  {'cooparm us':>10}  {'SLICOT us':>10}  {'SciPy us':>10}"
          f"  {'peer/ours':>9}  {'res cooparm':>11}  {'res SLICOT':>10}  {'res SciPy':>10}")
    for name, n, t, res in rows:
        # The peer: SLICOT where it has the routine, else SciPy.
        peer = t[1] if name in ("CARE", "Lyapunov") else t[1]
        slicot_t = f"{t[1] * 1e6:10.1f}" if name in ("CARE", "Lyapunov") else f"{'-':>10}"
        scipy_t = t[2] if name in ("CARE", "Lyapunov") else t[1]
        slicot_r = f"{res[1]:10.1e}" if name in ("CARE", "Lyapunov") else f"{'-':>10}"
        scipy_r = res[2] if name in ("CARE", "Lyapunov") else res[1]
        print(f"{name:<12} {n:>3}  {t[0] * 1e6:10.1f}  {slicot_t}  {scipy_t * 1e6:10.1f}"
              f"  {peer / t[0]:8.2f}x  {res[0]:11.1e}  {slicot_r}  {scipy_r:10.1e}")


if __name__ == "__main__":
    main()
