"""python-control's test cases for lyap, dlyap, care, dare, lqr and dlqr, as data.

Source: control/tests/mateqn_test.py (``TestMatrixEquations``) and
control/tests/statefbk_test.py (``TestStatefbk``) of python-control at commit
e60e5ebc (2026-08). python-control is distributed under the BSD 3-Clause
licence, Copyright (c) 2009-2016 California Institute of Technology,
(c) 2012 Delft University of Technology, (c) 2016-2024 python-control
developers; mateqn_test.py is Copyright (c) 2020, author Bjorn Olofsson, under
the same licence.

python-control checks with ``assert_array_almost_equal`` (6 decimals) unless
noted. Each entry names the python-control test it comes from; the arrays are
python-control's, unchanged (scalars and 1-D arrays included: python-control
promotes them with ``np.array(x, ndmin=2)``, which the shims in
``conventions.py`` do too).
"""

import numpy as np
from numpy import array

DECIMAL = 6

# test_lyap: lyap(A, Q) with A X + X A' + Q = 0.
LYAP = [
    (array([[-1, 1], [-1, 0]]), array([[1, 0], [0, 1]])),
    (array([[1, 2], [-3, -4]]), array([[3, 1], [1, 1]])),
]

# test_lyap_sylvester: lyap(A, B, C) with A X + X B + C = 0.
LYAP_SYLVESTER = [
    (5, array([[4, 3], [4, 3]]), array([2, 1])),
    (array([[2, 1], [1, 2]]), array([[1, 2], [0.5, 0.1]]), array([[1, 0], [0, 1]])),
]

# test_lyap_g (slycot only in python-control): lyap(A, Q, None, E),
# A X E' + E X A' + Q = 0.
LYAP_G = (array([[-1, 2], [-3, -4]]), array([[3, 1], [1, 1]]), array([[1, 2], [2, 1]]))

# test_dlyap: dlyap(A, Q) with A X A' - X + Q = 0.
DLYAP = [
    (array([[-0.6, 0], [-0.1, -0.4]]), array([[1, 0], [0, 1]])),
    (array([[-0.6, 0], [-0.1, -0.4]]), array([[3, 1], [1, 1]])),
]

# test_dlyap_g (slycot only): dlyap(A, Q, None, E), A X A' - E X E' + Q = 0.
DLYAP_G = (array([[-0.6, 0], [-0.1, -0.4]]), array([[3, 1], [1, 1]]), array([[1, 1], [2, 1]]))

# test_dlyap_sylvester (slycot only): dlyap(A, B, C), A X B' - X + C = 0.
DLYAP_SYLVESTER = [
    (5, array([[4, 3], [4, 3]]), array([2, 1])),
    (array([[2, 1], [1, 2]]), array([[1, 2], [0.5, 0.1]]), array([[1, 0], [0, 1]])),
]

# test_care: care(A, B, Q) (R = I), X, L, G with G = B' X.
CARE = (array([[-2, -1], [-1, -1]]), array([[1, 0], [0, 4]]), array([[0, 0], [0, 1]]))

# test_care_g: care(A, B, Q, R, S, E).
CARE_G = (array([[-2, -1], [-1, -1]]), array([[1, 0], [0, 4]]), array([[0, 0], [0, 1]]),
          array([[2, 0], [0, 1]]), array([[0, 0], [0, 0]]), array([[2, 1], [1, 2]]))

# test_care_g2: care(A, B, Q, R, S, E) with scalar R.
CARE_G2 = (array([[-2, -1], [-1, -1]]), array([[1], [0]]), array([[0, 0], [0, 1]]), 1,
           array([[1], [0]]), array([[2, 1], [1, 2]]))

# test_dare: dare(A, B, Q, R); closed loop |eig(A - B G)| < 1.
DARE = [
    (array([[-0.6, 0], [-0.1, -0.4]]), array([[2, 1], [0, 1]]), array([[2, 1], [1, 0]]),
     array([[1, 0], [0, 1]])),
    (array([[1, 0], [-1, 1]]), array([[1], [0]]), array([[0, 1], [1, 1]]), 2),
]

# test_dare_compare (slycot only): dare(A, B, Q, R) against dare(A, B, Q, R, S=0, E=I),
# checked with assert_almost_equal (7 decimals).
DARE_COMPARE = (np.array([[-0.6, 0], [-0.1, -0.4]]), np.array([[2, 1], [0, 1]]),
                np.array([[2, 1], [1, 0]]), np.array([[1, 0], [0, 1]]))

# test_dare_g: dare(A, B, Q, R, S, E); |eig(A - B G, E)| < 1.
DARE_G = (array([[-0.6, 0], [-0.1, -0.4]]), array([[1, 5], [2, 4]]), array([[2, 1], [1, 3]]),
          array([[1, 0], [0, 1]]), array([[1, 0], [2, 0]]), array([[2, 1], [1, 2]]))

# test_dare_g2: dare(A, B, Q, R, S, E) with scalar R.
DARE_G2 = (array([[-0.6, 0], [-0.1, -0.4]]), array([[1], [2]]), array([[2, 1], [1, 3]]), 1,
           array([[1], [2]]), array([[2, 1], [1, 2]]))

# test_raise: (the good matrices, the bad ones); each call must raise
# ControlDimension (shape) or ControlArgument (non-symmetric weight).
RAISE = dict(
    A=array([[1, 0], [-1, -1]]), Q=array([[2, 1], [1, 2]]), C=array([[1, 0], [0, 1]]),
    E=array([[2, 1], [1, 2]]), Afq=array([[1, 0, 0], [-1, -1, 0]]),
    Qfq=array([[2, 1, 0], [1, 2, 0]]), Qfs=array([[2, 1], [-1, 2]]),
    Cfd=array([[1, 0, 0], [0, 1, 0]]), Efq=array([[2, 1, 0], [1, 2, 0]]),
    B=array([[1, 0], [0, 1]]), Bf=array([[1, 0], [0, 1], [1, 1]]),
    S=array([[0, 0], [0, 0]]), Sf=array([[0, 0, 0], [0, 0, 0]]),
    Ef=array([[2, 1], [1, 2], [1, 2]]),
)

# statefbk_test.py, TestStatefbk.test_LQR_integrator: lqr(A, B, Q, R) for the
# integrator, S = sqrt(Q R), K = S / R, poles = -K.
LQR_INTEGRATOR = (np.array([[0.]]), np.array([[1.]]), np.array([[10.]]), np.array([[2.]]))

# TestStatefbk.test_DLQR_4args: dlqr(A, B, Q, R) with A = 0: S = Q, K = 0, poles 0.
DLQR_4ARGS = (np.array([[0.]]), np.array([[1.]]), np.array([[10.]]), np.array([[2.]]))

# TestStatefbk.testLQR_warning / testDLQR_warning, marked xfail ("warning not
# implemented") by python-control: [Q N; N' R] is not positive semidefinite.
LQR_INDEFINITE = (np.array([[-2, 3, 1], [-1, 0, 0], [0, 1, 0]]), np.array([[-1, 0, 0]]).T,
                  np.eye(3), np.eye(1), np.array([[1, 1, 2]]).T)

# TestStatefbk.test_care: stabilising feedback, care(A, B, Q, R, S, E), Re(L) < 0.
CARE_STABILIZING = (np.diag([1, -1]), np.identity(2), np.identity(2), np.identity(2),
                    np.zeros((2, 2)), np.identity(2))

# TestStatefbk.test_dare (stabilizing=True): dare(A, B, Q, R, S, E), |L| < 1.
DARE_STABILIZING = (np.diag([0.5, 2]), np.identity(2), np.identity(2), np.identity(2),
                    np.zeros((2, 2)), np.identity(2))
