"""SciPy's test cases for the discrete-time Riccati and Lyapunov equations,
the generalised (e, s) Riccati equations and the Sylvester equation, as data.

Source: scipy/linalg/tests/test_solvers.py (SciPy at commit 3dbf660a, 2026-08),
``TestSolveDiscreteAre.cases`` / ``min_decimal`` / ``max_tol``,
``TestSolveLyapunov.cases``, ``TestSolveSylvester.cases``,
``test_solve_generalized_continuous_are``, ``test_solve_generalized_discrete_are``,
``TestSolveCommonAre.test_with_skipped_array_argument_gh23336`` and
``TestSolveContinuousAre.test_infeasible``. SciPy is distributed under the BSD
3-Clause licence, Copyright (c) 2001-2002 Enthought, Inc. 2003, SciPy Developers.
The DAREX cases are from P. Benner, A. J. Laub, V. Mehrmann, "A Collection of
Benchmark Examples for the Numerical Solution of Algebraic Riccati Equations II:
Discrete-Time Case", TU Chemnitz-Zwickau SPC 95_23, 1995.

The arrays are SciPy's, unchanged, except that the two Lyapunov cases SciPy
writes with ``scipy.sparse._sputils.matrix`` are plain arrays here (the same
values). Each DARE entry is SciPy's ``(a, b, q, r, knownfailure)``; the
tolerances are SciPy's, including its two relaxations. The generalised data
file ``gendare_20170120_data.npz`` is read from the installed SciPy by the
tests. The convention translation to cooparm lives in ``conventions.py``.
"""

import numpy as np

# TestSolveDiscreteAre.cases: (a, b, q, r, knownfailure).
DARE_CASES = [
    # TEST CASE 0 : Complex a; real b, q, r
    (np.array([[2, 1-2j], [0, -3j]]),
     np.array([[0], [1]]),
     np.array([[1, 0], [0, 2]]),
     np.array([[1]]),
     None),
    # TEST CASE 1 :Real a, q, r; complex b
    (np.array([[2, 1], [0, -1]]),
     np.array([[-2j], [1j]]),
     np.array([[1, 0], [0, 2]]),
     np.array([[1]]),
     None),
    # TEST CASE 2 : Real a, b; complex q, r
    (np.array([[3, 1], [0, -1]]),
     np.array([[1, 2], [1, 3]]),
     np.array([[1, 1+1j], [1-1j, 2]]),
     np.array([[2, -2j], [2j, 3]]),
     None),
    # TEST CASE 3 : User-reported gh-2251 (Trac #1732)
    (np.array([[0.63399379, 0.54906824, 0.76253406],
               [0.5404729, 0.53745766, 0.08731853],
               [0.27524045, 0.84922129, 0.4681622]]),
     np.array([[0.96861695], [0.05532739], [0.78934047]]),
     np.eye(3),
     np.eye(1),
     None),
    # TEST CASE 4 : darex #1
    (np.array([[4, 3], [-4.5, -3.5]]),
     np.array([[1], [-1]]),
     np.array([[9, 6], [6, 4]]),
     np.array([[1]]),
     None),
    # TEST CASE 5 : darex #2
    (np.array([[0.9512, 0], [0, 0.9048]]),
     np.array([[4.877, 4.877], [-1.1895, 3.569]]),
     np.array([[0.005, 0], [0, 0.02]]),
     np.array([[1/3, 0], [0, 3]]),
     None),
    # TEST CASE 6 : darex #3
    (np.array([[2, -1], [1, 0]]),
     np.array([[1], [0]]),
     np.array([[0, 0], [0, 1]]),
     np.array([[0]]),
     None),
    # TEST CASE 7 : darex #4 (skipped the gen. Ric. term S)
    (np.array([[0, 1], [0, -1]]),
     np.array([[1, 0], [2, 1]]),
     np.array([[-4, -4], [-4, 7]]) * (1/11),
     np.array([[9, 3], [3, 1]]),
     None),
    # TEST CASE 8 : darex #5
    (np.array([[0, 1], [0, 0]]),
     np.array([[0], [1]]),
     np.array([[1, 2], [2, 4]]),
     np.array([[1]]),
     None),
    # TEST CASE 9 : darex #6
    (np.array([[0.998, 0.067, 0, 0],
               [-.067, 0.998, 0, 0],
               [0, 0, 0.998, 0.153],
               [0, 0, -.153, 0.998]]),
     np.array([[0.0033, 0.0200],
               [0.1000, -.0007],
               [0.0400, 0.0073],
               [-.0028, 0.1000]]),
     np.array([[1.87, 0, 0, -0.244],
               [0, 0.744, 0.205, 0],
               [0, 0.205, 0.589, 0],
               [-0.244, 0, 0, 1.048]]),
     np.eye(2),
     None),
    # TEST CASE 10 : darex #7
    (np.array([[0.984750, -.079903, 0.0009054, -.0010765],
               [0.041588, 0.998990, -.0358550, 0.0126840],
               [-.546620, 0.044916, -.3299100, 0.1931800],
               [2.662400, -.100450, -.9245500, -.2632500]]),
     np.array([[0.0037112, 0.0007361],
               [-.0870510, 9.3411e-6],
               [-1.198440, -4.1378e-4],
               [-3.192700, 9.2535e-4]]),
     np.eye(4)*1e-2,
     np.eye(2),
     None),
    # TEST CASE 11 : darex #8
    (np.array([[-0.6000000, -2.2000000, -3.6000000, -5.4000180],
               [1.0000000, 0.6000000, 0.8000000, 3.3999820],
               [0.0000000, 1.0000000, 1.8000000, 3.7999820],
               [0.0000000, 0.0000000, 0.0000000, -0.9999820]]),
     np.array([[1.0, -1.0, -1.0, -1.0],
               [0.0, 1.0, -1.0, -1.0],
               [0.0, 0.0, 1.0, -1.0],
               [0.0, 0.0, 0.0, 1.0]]),
     np.array([[2, 1, 3, 6],
               [1, 2, 2, 5],
               [3, 2, 6, 11],
               [6, 5, 11, 22]]),
     np.eye(4),
     None),
    # TEST CASE 12 : darex #9
    (np.array([[95.4070, 1.9643, 0.3597, 0.0673, 0.0190],
               [40.8490, 41.3170, 16.0840, 4.4679, 1.1971],
               [12.2170, 26.3260, 36.1490, 15.9300, 12.3830],
               [4.1118, 12.8580, 27.2090, 21.4420, 40.9760],
               [0.1305, 0.5808, 1.8750, 3.6162, 94.2800]]) * 0.01,
     np.array([[0.0434, -0.0122],
               [2.6606, -1.0453],
               [3.7530, -5.5100],
               [3.6076, -6.6000],
               [0.4617, -0.9148]]) * 0.01,
     np.eye(5),
     np.eye(2),
     None),
    # TEST CASE 13 : darex #10
    (np.kron(np.eye(2), np.diag([1, 1], k=1)),
     np.kron(np.eye(2), np.array([[0], [0], [1]])),
     np.array([[1, 1, 0, 0, 0, 0],
               [1, 1, 0, 0, 0, 0],
               [0, 0, 0, 0, 0, 0],
               [0, 0, 0, 1, -1, 0],
               [0, 0, 0, -1, 1, 0],
               [0, 0, 0, 0, 0, 0]]),
     np.array([[3, 0], [0, 1]]),
     None),
    # TEST CASE 14 : darex #11
    (0.001 * np.array(
     [[870.1, 135.0, 11.59, .5014, -37.22, .3484, 0, 4.242, 7.249],
      [76.55, 897.4, 12.72, 0.5504, -40.16, .3743, 0, 4.53, 7.499],
      [-127.2, 357.5, 817, 1.455, -102.8, .987, 0, 11.85, 18.72],
      [-363.5, 633.9, 74.91, 796.6, -273.5, 2.653, 0, 31.72, 48.82],
      [-960, 1645.9, -128.9, -5.597, 71.42, 7.108, 0, 84.52, 125.9],
      [-664.4, 112.96, -88.89, -3.854, 84.47, 13.6, 0, 144.3, 101.6],
      [-410.2, 693, -54.71, -2.371, 66.49, 12.49, .1063, 99.97, 69.67],
      [-179.9, 301.7, -23.93, -1.035, 60.59, 22.16, 0, 213.9, 35.54],
      [-345.1, 580.4, -45.96, -1.989, 105.6, 19.86, 0, 219.1, 215.2]]),
     np.array([[4.7600, -0.5701, -83.6800],
               [0.8790, -4.7730, -2.7300],
               [1.4820, -13.1200, 8.8760],
               [3.8920, -35.1300, 24.8000],
               [10.3400, -92.7500, 66.8000],
               [7.2030, -61.5900, 38.3400],
               [4.4540, -36.8300, 20.2900],
               [1.9710, -15.5400, 6.9370],
               [3.7730, -30.2800, 14.6900]]) * 0.001,
     np.diag([50, 0, 0, 0, 50, 0, 0, 0, 0]),
     np.eye(3),
     None),
    # TEST CASE 15 : darex #12 - numerically least accurate example
    (np.array([[0, 1e6], [0, 0]]),
     np.array([[0], [1]]),
     np.eye(2),
     np.array([[1]]),
    None),
    # TEST CASE 16 : darex #13
    (np.array([[16, 10, -2],
              [10, 13, -8],
              [-2, -8, 7]]) * (1/9),
     np.eye(3),
     1e6 * np.eye(3),
     1e6 * np.eye(3),
    None),
    # TEST CASE 17 : darex #14
    (np.array([[1 - 1/1e8, 0, 0, 0],
              [1, 0, 0, 0],
              [0, 1, 0, 0],
              [0, 0, 1, 0]]),
     np.array([[1e-08], [0], [0], [0]]),
     np.diag([0, 0, 0, 1]),
     np.array([[0.25]]),
     None),
    # TEST CASE 18 : darex #15
    (np.eye(100, k=1),
     np.flipud(np.eye(100, 1)),
     np.eye(100),
     np.array([[1]]),
     None)
]

# SciPy's min_decimal and max_tol of these cases (assert_allclose(res, 0, atol)).
DARE_MIN_DECIMAL = (12, 14, 13, 14, 13, 16, 18, 14, 14, 13,
                    14, 13, 13, 14, 12, 2, 4, 6, 10)
DARE_MAX_TOL = [1.5 * 10**-ind for ind in DARE_MIN_DECIMAL]
DARE_MAX_TOL[11] = 2.5e-13   # relaxed in SciPy gh-18012
DARE_MAX_TOL[15] = 2.0e-2    # relaxed in SciPy gh-20335
DARE_MAX_TOL[16] = 2.0e-4    # relaxed in SciPy gh-20335

# TestSolveLyapunov.cases: (a, q); SciPy checks with assert_array_almost_equal
# (6 decimals) both solve_continuous_lyapunov and solve_discrete_lyapunov.
LYAPUNOV_CASES = [
    # empty case
    (np.empty((0, 0)),
     np.empty((0, 0))),
    (np.array([[1, 2], [3, 4]]),
     np.array([[9, 10], [11, 12]])),
    # a, q all complex.
    (np.array([[1.0+1j, 2.0], [3.0-4.0j, 5.0]]),
     np.array([[2.0-2j, 2.0+2j], [-1.0-1j, 2.0]])),
    # a real; q complex.
    (np.array([[1.0, 2.0], [3.0, 5.0]]),
     np.array([[2.0-2j, 2.0+2j], [-1.0-1j, 2.0]])),
    # a complex; q real.
    (np.array([[1.0+1j, 2.0], [3.0-4.0j, 5.0]]),
     np.array([[2.0, 2.0], [-1.0, 2.0]])),
    # An example from Kitagawa, 1977
    (np.array([[3, 9, 5, 1, 4], [1, 2, 3, 8, 4], [4, 6, 6, 6, 3],
               [1, 5, 2, 0, 7], [5, 3, 3, 1, 5]]),
     np.array([[2, 4, 1, 0, 1], [4, 1, 0, 2, 0], [1, 0, 3, 0, 3],
               [0, 2, 0, 1, 0], [1, 0, 3, 0, 4]])),
    # Companion matrix example. a complex; q real; a.shape[0] = 11
    (np.array([[0.100+0.j, 0.091+0.j, 0.082+0.j, 0.073+0.j, 0.064+0.j,
                0.055+0.j, 0.046+0.j, 0.037+0.j, 0.028+0.j, 0.019+0.j,
                0.010+0.j],
               [1.000+0.j, 0.000+0.j, 0.000+0.j, 0.000+0.j, 0.000+0.j,
                0.000+0.j, 0.000+0.j, 0.000+0.j, 0.000+0.j, 0.000+0.j,
                0.000+0.j],
               [0.000+0.j, 1.000+0.j, 0.000+0.j, 0.000+0.j, 0.000+0.j,
                0.000+0.j, 0.000+0.j, 0.000+0.j, 0.000+0.j, 0.000+0.j,
                0.000+0.j],
               [0.000+0.j, 0.000+0.j, 1.000+0.j, 0.000+0.j, 0.000+0.j,
                0.000+0.j, 0.000+0.j, 0.000+0.j, 0.000+0.j, 0.000+0.j,
                0.000+0.j],
               [0.000+0.j, 0.000+0.j, 0.000+0.j, 1.000+0.j, 0.000+0.j,
                0.000+0.j, 0.000+0.j, 0.000+0.j, 0.000+0.j, 0.000+0.j,
                0.000+0.j],
               [0.000+0.j, 0.000+0.j, 0.000+0.j, 0.000+0.j, 1.000+0.j,
                0.000+0.j, 0.000+0.j, 0.000+0.j, 0.000+0.j, 0.000+0.j,
                0.000+0.j],
               [0.000+0.j, 0.000+0.j, 0.000+0.j, 0.000+0.j, 0.000+0.j,
                1.000+0.j, 0.000+0.j, 0.000+0.j, 0.000+0.j, 0.000+0.j,
                0.000+0.j],
               [0.000+0.j, 0.000+0.j, 0.000+0.j, 0.000+0.j, 0.000+0.j,
                0.000+0.j, 1.000+0.j, 0.000+0.j, 0.000+0.j, 0.000+0.j,
                0.000+0.j],
               [0.000+0.j, 0.000+0.j, 0.000+0.j, 0.000+0.j, 0.000+0.j,
                0.000+0.j, 0.000+0.j, 1.000+0.j, 0.000+0.j, 0.000+0.j,
                0.000+0.j],
               [0.000+0.j, 0.000+0.j, 0.000+0.j, 0.000+0.j, 0.000+0.j,
                0.000+0.j, 0.000+0.j, 0.000+0.j, 1.000+0.j, 0.000+0.j,
                0.000+0.j],
               [0.000+0.j, 0.000+0.j, 0.000+0.j, 0.000+0.j, 0.000+0.j,
                0.000+0.j, 0.000+0.j, 0.000+0.j, 0.000+0.j, 1.000+0.j,
                0.000+0.j]]),
     np.eye(11)),
    # https://github.com/scipy/scipy/issues/4176
    (np.array([[0, 1], [-1/2, -1]]),
     (np.array([[0, 3]]).T @ np.array([[0, 3]]))),
    # https://github.com/scipy/scipy/issues/4176
    (np.array([[0, 1], [-1/2, -1]]),
     (np.array(np.array([[0, 3]]).T @ np.array([[0, 3]])))),
]

# TestSolveSylvester.cases: (a, b, c); checked to 6 decimals.
SYLVESTER_CASES = [
    # empty cases
    (np.empty((0, 0)),
     np.empty((0, 0)),
     np.empty((0, 0))),
     (np.empty((0, 0)),
     np.empty((2, 2)),
     np.empty((0, 2))),
     (np.empty((2, 2)),
     np.empty((0, 0)),
     np.empty((2, 0))),
    # a, b, c all real.
    (np.array([[1, 2], [0, 4]]),
     np.array([[5, 6], [0, 8]]),
     np.array([[9, 10], [11, 12]])),
    # a, b, c all real, 4x4. a and b have non-trivial 2x2 blocks in their
    # quasi-triangular form.
    (np.array([[1.0, 0, 0, 0],
               [0, 1.0, 2.0, 0.0],
               [0, 0, 3.0, -4],
               [0, 0, 2, 5]]),
     np.array([[2.0, 0, 0, 1.0],
               [0, 1.0, 0.0, 0.0],
               [0, 0, 1.0, -1],
               [0, 0, 1, 1]]),
     np.array([[1.0, 0, 0, 0],
               [0, 1.0, 0, 0],
               [0, 0, 1.0, 0],
               [0, 0, 0, 1.0]])),
    # a, b, c all complex.
    (np.array([[1.0+1j, 2.0], [3.0-4.0j, 5.0]]),
     np.array([[-1.0, 2j], [3.0, 4.0]]),
     np.array([[2.0-2j, 2.0+2j], [-1.0-1j, 2.0]])),
    # a and b real; c complex.
    (np.array([[1.0, 2.0], [3.0, 5.0]]),
     np.array([[-1.0, 0], [3.0, 4.0]]),
     np.array([[2.0-2j, 2.0+2j], [-1.0-1j, 2.0]])),
    # a and c complex; b real.
    (np.array([[1.0+1j, 2.0], [3.0-4.0j, 5.0]]),
     np.array([[-1.0, 0], [3.0, 4.0]]),
     np.array([[2.0-2j, 2.0+2j], [-1.0-1j, 2.0]])),
    # a complex; b and c real.
    (np.array([[1.0+1j, 2.0], [3.0-4.0j, 5.0]]),
     np.array([[-1.0, 0], [3.0, 4.0]]),
     np.array([[2.0, 2.0], [-1.0, 2.0]])),
    # not square matrices, real
    (np.array([[8, 1, 6], [3, 5, 7], [4, 9, 2]]),
     np.array([[2, 3], [4, 5]]),
     np.array([[1, 2], [3, 4], [5, 6]])),
    # not square matrices, complex
    (np.array([[8, 1j, 6+2j], [3, 5, 7], [4, 9, 2]]),
     np.array([[2, 3], [4, 5-1j]]),
     np.array([[1, 2j], [3, 4j], [5j, 6+7j]])),
]

# test_solve_generalized_continuous_are: (a, b, q, r, e, s, knownfailure),
# checked with assert_array_almost_equal to GENERALISED_CARE_DECIMAL.
GENERALISED_CARE_CASES = [
        # Two random examples differ by s term
        # in the absence of any literature for demanding examples.
        (np.array([[2.769230e-01, 8.234578e-01, 9.502220e-01],
                   [4.617139e-02, 6.948286e-01, 3.444608e-02],
                   [9.713178e-02, 3.170995e-01, 4.387444e-01]]),
         np.array([[3.815585e-01, 1.868726e-01],
                   [7.655168e-01, 4.897644e-01],
                   [7.951999e-01, 4.455862e-01]]),
         np.eye(3),
         np.eye(2),
         np.array([[6.463130e-01, 2.760251e-01, 1.626117e-01],
                   [7.093648e-01, 6.797027e-01, 1.189977e-01],
                   [7.546867e-01, 6.550980e-01, 4.983641e-01]]),
         np.zeros((3, 2)),
         None),
        (np.array([[2.769230e-01, 8.234578e-01, 9.502220e-01],
                   [4.617139e-02, 6.948286e-01, 3.444608e-02],
                   [9.713178e-02, 3.170995e-01, 4.387444e-01]]),
         np.array([[3.815585e-01, 1.868726e-01],
                   [7.655168e-01, 4.897644e-01],
                   [7.951999e-01, 4.455862e-01]]),
         np.eye(3),
         np.eye(2),
         np.array([[6.463130e-01, 2.760251e-01, 1.626117e-01],
                   [7.093648e-01, 6.797027e-01, 1.189977e-01],
                   [7.546867e-01, 6.550980e-01, 4.983641e-01]]),
         np.ones((3, 2)),
         None)
]
GENERALISED_CARE_DECIMAL = (10, 10)

# test_solve_generalized_discrete_are: the two inline cases, then (as
# GENDARE_FILE) the user-reported case read from the installed SciPy; atol.
GENERALISED_DARE_CASES = [
        # Two random examples differ by s term
        # in the absence of any literature for demanding examples.
        (np.array([[2.769230e-01, 8.234578e-01, 9.502220e-01],
                   [4.617139e-02, 6.948286e-01, 3.444608e-02],
                   [9.713178e-02, 3.170995e-01, 4.387444e-01]]),
         np.array([[3.815585e-01, 1.868726e-01],
                   [7.655168e-01, 4.897644e-01],
                   [7.951999e-01, 4.455862e-01]]),
         np.eye(3),
         np.eye(2),
         np.array([[6.463130e-01, 2.760251e-01, 1.626117e-01],
                   [7.093648e-01, 6.797027e-01, 1.189977e-01],
                   [7.546867e-01, 6.550980e-01, 4.983641e-01]]),
         np.zeros((3, 2)),
         None),
        (np.array([[2.769230e-01, 8.234578e-01, 9.502220e-01],
                   [4.617139e-02, 6.948286e-01, 3.444608e-02],
                   [9.713178e-02, 3.170995e-01, 4.387444e-01]]),
         np.array([[3.815585e-01, 1.868726e-01],
                   [7.655168e-01, 4.897644e-01],
                   [7.951999e-01, 4.455862e-01]]),
         np.eye(3),
         np.eye(2),
         np.array([[6.463130e-01, 2.760251e-01, 1.626117e-01],
                   [7.093648e-01, 6.797027e-01, 1.189977e-01],
                   [7.546867e-01, 6.550980e-01, 4.983641e-01]]),
         np.ones((3, 2)),
         None),
]
GENDARE_FILE = "gendare_20170120_data.npz"
GENERALISED_DARE_ATOL = (1.5e-11, 1.5e-11, 3.5e-16)

# TestSolveCommonAre.test_with_skipped_array_argument_gh23336: (A, B, Q, R, E, S).
GH23336 = (np.array([[-0.9, 0.25], [0, -1.1]]), np.array([[0.23], [0.45]]), np.eye(2),
           np.atleast_2d(0.45), np.eye(2), np.array([[0.1], [0.2]]))


def infeasible():
    """TestSolveContinuousAre.test_infeasible (arXiv 1505.04861v1): SciPy raises."""
    A = np.triu(np.ones((3, 3)))
    A[0, 1] = -1
    B = np.array([[1, 1, 0], [0, 0, 1]]).T
    Q = np.full_like(A, -2) + np.diag([8, -1, -1.9])
    R = np.diag([-10, 0.1])
    return A, B, Q, R
