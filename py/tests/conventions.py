"""The one place where SciPy's and python-control's solver conventions are
translated to cooparm's. Each shim has the peer's name and signature and calls
cooparm; the tests run the peers' cases through them.

=============================================  =====================================
SciPy (scipy.linalg)                           cooparm
=============================================  =====================================
solve_continuous_are(a, b, q, r, e, s)         care(a, b, q, r, E=e, S=s)
solve_discrete_are(a, b, q, r, e, s)           dare(a, b, q, r, E=e, S=s)
solve_continuous_lyapunov(a, q):               lyap(a, -q)   (A X + X A' + Q = 0)
  a x + x a^H = q
solve_discrete_lyapunov(a, q):                 dlyap(a, q)   (A X A' - X + Q = 0)
  a x a^H - x + q = 0
solve_sylvester(a, b, q): a x + x b = q        sylvester(a, b, q)
=============================================  =====================================

=============================================  =====================================
python-control (control)                       cooparm
=============================================  =====================================
lyap(A, Q, C=None, E=None)                     lyap(A, Q, C, E)      (same equations)
dlyap(A, Q, C=None, E=None)                    dlyap(A, Q, C, E)     (same equations)
care(A, B, Q, R=None, S=None, E=None)          care(A, B, Q, R, E=E, S=S) -> X, and
  -> X, L, G                                   G = R^-1 (B'XE + S'), L = eig(A - B G, E)
dare(A, B, Q, R, S=None, E=None) -> X, L, G    dare(A, B, Q, R, E=E, S=S) -> X, and
                                               G = (R + B'XB)^-1 (B'XA + S'),
                                               L = eig(A - B G, E)
lqr(A, B, Q, R[, N]) -> K, S, E                lqr(A, B, Q, R[, N])  (same return)
dlqr(A, B, Q, R[, N]) -> K, S, E               dlqr(A, B, Q, R[, N]) (same return)
=============================================  =====================================

Both peers promote scalars and 1-D arrays to 2-D (``np.atleast_2d``,
``np.array(x, ndmin=2)``), and python-control's ``care`` defaults ``R`` to the
identity; the shims do the same. cooparm takes E and S by keyword only (SciPy
orders them ``e, s``, python-control ``S, E``). The peers' gain ``G`` and
closed-loop eigenvalues ``L`` of ``care``/``dare`` are formed here from
cooparm's ``X`` exactly as python-control forms them from SciPy's.
cooparm returns float64 for every real input dtype and raises
``cooparm.DTypeError`` for complex input.
"""

import numpy as np
import scipy.linalg

import cooparm


def _2d(x):
    return None if x is None else np.atleast_2d(np.asarray(x))


def to_cooparm(*arrays):
    """SciPy's arrays (integer arrays, a scalar ``r``) as the 2-D float64
    arrays of the same equation for cooparm (SciPy's
    ``solve_continuous_are(a, b, q, r)`` and cooparm's ``care(A, B, Q, R)``
    take the same argument order)."""
    return tuple(np.atleast_2d(np.asarray(m, dtype=np.float64)) for m in arrays)


# --- SciPy ---------------------------------------------------------------------

def solve_continuous_are(a, b, q, r, e=None, s=None):
    return cooparm.care(_2d(a), _2d(b), _2d(q), _2d(r), E=_2d(e), S=_2d(s))


def solve_discrete_are(a, b, q, r, e=None, s=None):
    return cooparm.dare(_2d(a), _2d(b), _2d(q), _2d(r), E=_2d(e), S=_2d(s))


def solve_continuous_lyapunov(a, q):
    return cooparm.lyap(_2d(a), -_2d(q))


def solve_discrete_lyapunov(a, q):
    return cooparm.dlyap(_2d(a), _2d(q))


def solve_sylvester(a, b, q):
    return cooparm.sylvester(a, b, q)


# --- python-control ------------------------------------------------------------

def lyap(A, Q, C=None, E=None):
    return cooparm.lyap(_2d(A), _2d(Q), _2d(C), _2d(E))


def dlyap(A, Q, C=None, E=None):
    return cooparm.dlyap(_2d(A), _2d(Q), _2d(C), _2d(E))


def care(A, B, Q, R=None, S=None, E=None):
    A, B, Q, S, E = _2d(A), _2d(B), _2d(Q), _2d(S), _2d(E)
    R = np.eye(B.shape[1]) if R is None else _2d(R)
    X = cooparm.care(A, B, Q, R, E=E, S=S)
    XE = X if E is None else X @ E
    G = np.linalg.solve(R, B.T @ XE + (0 if S is None else S.T))
    L = scipy.linalg.eigvals(A - B @ G, E)
    return X, L, G


def dare(A, B, Q, R, S=None, E=None):
    A, B, Q, R, S, E = _2d(A), _2d(B), _2d(Q), _2d(R), _2d(S), _2d(E)
    X = cooparm.dare(A, B, Q, R, E=E, S=S)
    G = np.linalg.solve(B.T @ X @ B + R, B.T @ X @ A + (0 if S is None else S.T))
    L = scipy.linalg.eigvals(A - B @ G, E)
    return X, L, G


def lqr(A, B, Q, R, N=None):
    return cooparm.lqr(_2d(A), _2d(B), _2d(Q), _2d(R), _2d(N))


def dlqr(A, B, Q, R, N=None):
    return cooparm.dlqr(_2d(A), _2d(B), _2d(Q), _2d(R), _2d(N))
