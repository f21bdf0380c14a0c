"""The CAREX cases of SciPy's test suite, as data.

Source: scipy/linalg/tests/test_solvers.py, ``TestSolveContinuousAre.cases``
and ``min_decimal`` (the 15 cases given inline; the five loaded from
``carex_*_data.npz`` files are read from the installed SciPy by the tests,
when it ships them). SciPy is distributed under the BSD 3-Clause licence,
Copyright (c) 2001-2002 Enthought, Inc. 2003, SciPy Developers. The cases
are the CAREX examples of P. Benner, A. J. Laub, V. Mehrmann, "A Collection
of Benchmark Examples for the Numerical Solution of Algebraic Riccati
Equations I: Continuous-Time Case", TU Chemnitz-Zwickau SPC 95_23, 1995.

Each entry: (SciPy's test index, CAREX number, a, b, q, r, SciPy's
``min_decimal`` for that index (None where SciPy gives none), SciPy's
known-failure reason or None). The arrays are SciPy's, unchanged; the
convention translation to cooparm lives in ``conventions.py``.
"""

import numpy as np
from scipy.linalg import block_diag

CASES = [
    (0, 1, np.diag([1.], 1), np.array([[0], [1]]), block_diag(1., 2.), 1, 14, None),
    (1, 2, np.array([[4, 3], [-4.5, -3.5]]), np.array([[1], [-1]]),
     np.array([[9, 6], [6, 4.]]), 1, 12, None),
    (2, 3, np.array([[0, 1, 0, 0],
                     [0, -1.89, 0.39, -5.53],
                     [0, -0.034, -2.98, 2.43],
                     [0.034, -0.0011, -0.99, -0.21]]),
     np.array([[0, 0], [0.36, -1.6], [-0.95, -0.032], [0.03, 0]]),
     np.array([[2.313, 2.727, 0.688, 0.023],
               [2.727, 4.271, 1.148, 0.323],
               [0.688, 1.148, 0.313, 0.102],
               [0.023, 0.323, 0.102, 0.083]]),
     np.eye(2), 13, None),
    (3, 4, np.array([[-0.991, 0.529, 0, 0, 0, 0, 0, 0],
                     [0.522, -1.051, 0.596, 0, 0, 0, 0, 0],
                     [0, 0.522, -1.118, 0.596, 0, 0, 0, 0],
                     [0, 0, 0.522, -1.548, 0.718, 0, 0, 0],
                     [0, 0, 0, 0.922, -1.64, 0.799, 0, 0],
                     [0, 0, 0, 0, 0.922, -1.721, 0.901, 0],
                     [0, 0, 0, 0, 0, 0.922, -1.823, 1.021],
                     [0, 0, 0, 0, 0, 0, 0.922, -1.943]]),
     np.array([[3.84, 4.00, 37.60, 3.08, 2.36, 2.88, 3.08, 3.00],
               [-2.88, -3.04, -2.80, -2.32, -3.32, -3.82, -4.12, -3.96]]).T * 0.001,
     np.array([[1.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.1],
               [0.0, 1.0, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0],
               [0.0, 0.0, 1.0, 0.0, 0.0, 0.5, 0.0, 0.0],
               [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
               [0.5, 0.1, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0],
               [0.0, 0.0, 0.5, 0.0, 0.0, 0.1, 0.0, 0.0],
               [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1, 0.0],
               [0.1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1]]),
     np.eye(2), 14, None),
    (4, 5, np.array(
        [[-4.019, 5.120, 0., 0., -2.082, 0., 0., 0., 0.870],
         [-0.346, 0.986, 0., 0., -2.340, 0., 0., 0., 0.970],
         [-7.909, 15.407, -4.069, 0., -6.450, 0., 0., 0., 2.680],
         [-21.816, 35.606, -0.339, -3.870, -17.800, 0., 0., 0., 7.390],
         [-60.196, 98.188, -7.907, 0.340, -53.008, 0., 0., 0., 20.400],
         [0, 0, 0, 0, 94.000, -147.200, 0., 53.200, 0.],
         [0, 0, 0, 0, 0, 94.000, -147.200, 0, 0],
         [0, 0, 0, 0, 0, 12.800, 0.000, -31.600, 0],
         [0, 0, 0, 0, 12.800, 0.000, 0.000, 18.800, -31.600]]),
     np.array([[0.010, -0.011, -0.151],
               [0.003, -0.021, 0.000],
               [0.009, -0.059, 0.000],
               [0.024, -0.162, 0.000],
               [0.068, -0.445, 0.000],
               [0.000, 0.000, 0.000],
               [0.000, 0.000, 0.000],
               [0.000, 0.000, 0.000],
               [0.000, 0.000, 0.000]]),
     np.eye(9), np.eye(3), 11, None),
    (6, 7, np.array([[1, 0], [0, -2.]]), np.array([[1e-6], [0]]), np.ones((2, 2)), 1.,
     None, 'Bad residual accuracy'),
    (7, 8, block_diag(-0.1, -0.02), np.array([[0.100, 0.000], [0.001, 0.010]]),
     np.array([[100, 1000], [1000, 10000]]), np.ones((2, 2)) + block_diag(1e-6, 0), 5, None),
    (8, 9, np.array([[0, 1e6], [0, 0]]), np.array([[0], [1.]]), np.eye(2), 1., 7, None),
    (9, 10, np.array([[1.0000001, 1], [1., 1.0000001]]), np.eye(2), np.eye(2), np.eye(2),
     14, None),
    (10, 11, np.array([[3, 1.], [4, 2]]), np.array([[1], [1]]),
     np.array([[-11, -5], [-5, -2.]]), 1., 14, None),
    (11, 12, np.array([[7000000., 2000000., -0.],
                       [2000000., 6000000., -2000000.],
                       [0., -2000000., 5000000.]]) / 3,
     np.eye(3),
     np.array([[1., -2., -2.], [-2., 1., -2.], [-2., -2., 1.]]).dot(
         np.diag([1e-6, 1, 1e6])).dot(
         np.array([[1., -2., -2.], [-2., 1., -2.], [-2., -2., 1.]])) / 9,
     np.eye(3) * 1e6, None, 'Bad Residual Accuracy'),
    (12, 13, np.array([[0, 0.4, 0, 0],
                       [0, 0, 0.345, 0],
                       [0, -0.524e6, -0.465e6, 0.262e6],
                       [0, 0, 0, -1e6]]),
     np.array([[0, 0, 0, 1e6]]).T, np.diag([1, 0, 1, 0]), 1., 9, None),
    (13, 14, np.array([[-1e-6, 1, 0, 0],
                       [-1, -1e-6, 0, 0],
                       [0, 0, 1e-6, 1],
                       [0, 0, -1, 1e-6]]),
     np.ones((4, 1)), np.ones((4, 4)), 1., 14, None),
    (15, 16, np.eye(64, 64, k=-1) + np.eye(64, 64) * (-2.) + np.rot90(
        block_diag(1, np.zeros((62, 62)), 1)) + np.eye(64, 64, k=1),
     np.eye(64), np.eye(64), np.eye(64), 14, None),
    (16, 17, np.diag(np.ones((20, )), 1), np.flipud(np.eye(21, 1)),
     np.eye(21, 1) * np.eye(21, 1).T, 1, None, 'Bad Residual Accuracy'),
]

# SciPy's test index, CAREX number, data file, min_decimal, known failure
# of the cases SciPy loads from its npz files.
NPZ_CASES = [
    (5, 6, "carex_6_data.npz", 6, None),
    (14, 15, "carex_15_data.npz", 13, None),
    (17, 18, "carex_18_data.npz", 12, None),
    (18, 19, "carex_19_data.npz", None, 'Bad Residual Accuracy'),
    (19, 20, "carex_20_data.npz", None, 'Bad Residual Accuracy'),
]
