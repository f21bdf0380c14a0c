//! CARE, Lyapunov, Sylvester, expm, the finite-horizon SDDRE gain and the PSA
//! (crate `sdre`, dimension `Dyn`).

use nalgebra::{DMatrix, Dyn};
use numpy::PyArray2;
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sdre::{
    CareMethod, DareMethod, DiscreteStability, FiniteHorizon, PsaGeneral as RsPsaGeneral,
    PsaSeries as RsPsaSeries, PsaSettings, RiccatiProblem, Settings, StabilityCertificate,
};

use crate::convert::{dmat, matrix0, rows, rows0, scalar, shaped0, square, square0, ArrayIn};
use crate::errors::sdre_err;

type Py2<'py> = Bound<'py, PyArray2<f64>>;

/// The matrices of a Riccati equation `(A, B, Q, R)` and its optional
/// `E` (n x n) and `S` (n x m), checked for shape and finiteness. `n = 0`
/// is allowed (the empty problem); with states, `B` needs a column.
struct Riccati {
    A: DMatrix<f64>,
    B: DMatrix<f64>,
    Q: DMatrix<f64>,
    R: DMatrix<f64>,
    E: Option<DMatrix<f64>>,
    S: Option<DMatrix<f64>>,
}

fn riccati(
    A: &ArrayIn<'_>,
    B: &ArrayIn<'_>,
    Q: &ArrayIn<'_>,
    R: &ArrayIn<'_>,
    E: Option<&ArrayIn<'_>>,
    S: Option<&ArrayIn<'_>>,
) -> PyResult<Riccati> {
    let A = square0("A", A, None)?;
    let n = A.nrows();
    let B = rows0("B", B, n)?;
    let m = B.ncols();
    if n > 0 && m == 0 {
        return Err(crate::errors::err(
            crate::errors::Kind::Shape,
            format!("B has shape ({n}, 0): a Riccati equation needs at least one input"),
        ));
    }
    let Q = square0("Q", Q, Some(n))?;
    let R = square0("R", R, Some(m))?;
    let E = E.map(|e| square0("E", e, Some(n))).transpose()?;
    let S = S.map(|s| shaped0("S", s, n, m)).transpose()?;
    Ok(Riccati { A, B, Q, R, E, S })
}

/// `(A, B, Q, R)` checked for shape and finiteness, then as a problem.
fn problem(
    A: &ArrayIn<'_>,
    B: &ArrayIn<'_>,
    Q: &ArrayIn<'_>,
    R: &ArrayIn<'_>,
) -> PyResult<RiccatiProblem<Dyn>> {
    let A = square("A", A, None)?;
    let n = A.nrows();
    let B = rows("B", B, n)?;
    let Q = square("Q", Q, Some(n))?;
    let R = square("R", R, Some(B.ncols()))?;
    RiccatiProblem::new(&A, &B, &Q, &R).map_err(sdre_err)
}

/// The fields of `sdre::Settings`, which are also the keywords of
/// `cooparm.care` (and the keys of its `settings` dict).
pub(crate) const CARE_SETTINGS: [&str; 7] = [
    "residual_tol",
    "newton_tol",
    "sda_tol",
    "max_sda_iterations",
    "refine_steps",
    "max_warm_iterations",
    "axis_margin",
];

/// `Settings` as a dict (keys [`CARE_SETTINGS`]).
fn settings_dict<'py>(py: Python<'py>, s: &Settings) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("residual_tol", s.residual_tol)?;
    d.set_item("newton_tol", s.newton_tol)?;
    d.set_item("sda_tol", s.sda_tol)?;
    d.set_item("max_sda_iterations", s.max_sda_iterations)?;
    d.set_item("refine_steps", s.refine_steps)?;
    d.set_item("max_warm_iterations", s.max_warm_iterations)?;
    d.set_item("axis_margin", s.axis_margin)?;
    Ok(d)
}

/// A non-negative integer setting (a clear error, not an OverflowError, for -1).
fn count(name: &str, v: &Bound<'_, PyAny>) -> PyResult<usize> {
    let i: i64 = v.extract().map_err(|_| {
        crate::errors::err(
            crate::errors::Kind::InvalidInput,
            format!("{name} must be an integer, got {v}"),
        )
    })?;
    nonneg(name, i)
}

/// `i` as a count, or an `InvalidInputError` naming `name`.
fn nonneg(name: &str, i: i64) -> PyResult<usize> {
    usize::try_from(i).map_err(|_| {
        crate::errors::err(
            crate::errors::Kind::InvalidInput,
            format!("{name} must be a non-negative integer, got {i}"),
        )
    })
}

/// [`Settings::one_shot`] with the entries of `overrides` (keys [`CARE_SETTINGS`]), validated.
fn care_settings_from(overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Settings> {
    let mut s = Settings::one_shot();
    if let Some(d) = overrides {
        for (k, v) in d.iter() {
            let key: String = k.extract().map_err(|_| {
                crate::errors::err(
                    crate::errors::Kind::InvalidInput,
                    format!("setting names are strings, got {k}"),
                )
            })?;
            let float = |v: &Bound<'_, PyAny>| -> PyResult<f64> {
                v.extract::<f64>().map_err(|_| {
                    crate::errors::err(
                        crate::errors::Kind::InvalidInput,
                        format!("{key} must be a number, got {v}"),
                    )
                })
            };
            match key.as_str() {
                "residual_tol" => s.residual_tol = float(&v)?,
                "newton_tol" => s.newton_tol = float(&v)?,
                "sda_tol" => s.sda_tol = float(&v)?,
                "axis_margin" => s.axis_margin = float(&v)?,
                "max_sda_iterations" => s.max_sda_iterations = count(&key, &v)?,
                "refine_steps" => s.refine_steps = count(&key, &v)?,
                "max_warm_iterations" => s.max_warm_iterations = count(&key, &v)?,
                _ => {
                    return Err(crate::errors::err(
                        crate::errors::Kind::InvalidInput,
                        format!("unknown CARE setting {key:?}; the settings are {CARE_SETTINGS:?}"),
                    ))
                }
            }
        }
    }
    s.validate().map_err(sdre_err)?;
    Ok(s)
}

/// The settings of `cooparm.care` when no keyword is given.
#[pyfunction]
pub(crate) fn care_settings(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    settings_dict(py, &Settings::one_shot())
}

fn report_dict<'py>(py: Python<'py>, r: &sdre::CareReport) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item(
        "method",
        match r.method {
            CareMethod::Sda => "sda",
            CareMethod::NewtonKleinman => "newton_kleinman",
            CareMethod::Schur => "schur",
        },
    )?;
    d.set_item("iterations", r.iterations)?;
    d.set_item("refinement_steps", r.refinement_steps)?;
    d.set_item("residual", r.residual)?;
    d.set_item("asymmetry", r.asymmetry)?;
    d.set_item(
        "stability",
        match r.stability {
            StabilityCertificate::Lyapunov => "lyapunov",
            StabilityCertificate::Eigenvalues { .. } => "eigenvalues",
            StabilityCertificate::NearImaginaryAxis { .. } => "near_imaginary_axis",
        },
    )?;
    match r.stability {
        StabilityCertificate::Eigenvalues { max_real_part } => {
            d.set_item("max_real_part", max_real_part)?;
            d.set_item("near_axis", py.None())?;
        }
        StabilityCertificate::NearImaginaryAxis { re, im, margin } => {
            d.set_item("max_real_part", re)?;
            let n = PyDict::new(py);
            n.set_item("re", re)?;
            n.set_item("im", im)?;
            n.set_item("margin", margin)?;
            d.set_item("near_axis", n)?;
        }
        StabilityCertificate::Lyapunov => {
            d.set_item("max_real_part", py.None())?;
            d.set_item("near_axis", py.None())?;
        }
    }
    d.set_item("gamma", r.gamma)?;
    d.set_item("subsystems", r.subsystems)?;
    Ok(d)
}

/// CARE `A'X E + E'X A - (E'X B + S) R^-1 (B'X E + S') + Q = 0` (eq. 6
/// when `E = I`, `S = 0`), the stabilising `X`; `settings`: entries of
/// `sdre::Settings` by field name over `Settings::one_shot()`.
#[pyfunction]
#[pyo3(signature = (A, B, Q, R, *, E = None, S = None, report = false, settings = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn care<'py>(
    py: Python<'py>,
    A: ArrayIn<'py>,
    B: ArrayIn<'py>,
    Q: ArrayIn<'py>,
    R: ArrayIn<'py>,
    E: Option<ArrayIn<'py>>,
    S: Option<ArrayIn<'py>>,
    report: bool,
    settings: Option<Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let settings = care_settings_from(settings.as_ref())?;
    let m = riccati(&A, &B, &Q, &R, E.as_ref(), S.as_ref())?;
    let sol = sdre::care_general(&m.A, &m.B, &m.Q, &m.R, m.E.as_ref(), m.S.as_ref(), settings)
        .map_err(sdre_err)?;
    let X = dmat(py, &sol.X);
    if report {
        Ok((X, general_report_dict(py, &sol.report)?)
            .into_pyobject(py)?
            .into_any())
    } else {
        Ok(X.into_any())
    }
}

/// The report of a general CARE: [`report_dict`] of the reduced equation,
/// with `residual` that of the equation as given, `reduced_residual` and
/// `e_rcond`.
fn general_report_dict<'py>(
    py: Python<'py>,
    r: &sdre::DescriptorCareReport,
) -> PyResult<Bound<'py, PyDict>> {
    let d = report_dict(py, &r.care)?;
    d.set_item("reduced_residual", r.care.residual)?;
    d.set_item("residual", r.residual)?;
    d.set_item("e_rcond", r.e_rcond)?;
    Ok(d)
}

fn dare_report_dict<'py>(py: Python<'py>, r: &sdre::DareReport) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item(
        "method",
        match r.method {
            DareMethod::Sda => "sda",
            DareMethod::Schur => "schur",
            DareMethod::Newton => "newton",
        },
    )?;
    d.set_item("iterations", r.iterations)?;
    d.set_item("refinement_steps", r.refinement_steps)?;
    d.set_item("residual", r.residual)?;
    d.set_item("asymmetry", r.asymmetry)?;
    match r.stability {
        DiscreteStability::Stein => {
            d.set_item("stability", "stein")?;
            d.set_item("spectral_radius", py.None())?;
            d.set_item("near_circle", py.None())?;
        }
        DiscreteStability::Eigenvalues { spectral_radius } => {
            d.set_item("stability", "eigenvalues")?;
            d.set_item("spectral_radius", spectral_radius)?;
            d.set_item("near_circle", py.None())?;
        }
        DiscreteStability::NearUnitCircle {
            re,
            im,
            modulus,
            margin,
        } => {
            d.set_item("stability", "near_unit_circle")?;
            d.set_item("spectral_radius", modulus)?;
            let n = PyDict::new(py);
            n.set_item("re", re)?;
            n.set_item("im", im)?;
            n.set_item("modulus", modulus)?;
            n.set_item("margin", margin)?;
            d.set_item("near_circle", n)?;
        }
    }
    d.set_item("e_rcond", r.e_rcond)?;
    Ok(d)
}

/// DARE `A'X A - E'X E - (A'X B + S)(R + B'X B)^-1 (B'X A + S') + Q = 0`,
/// the stabilising `X`; `settings` as for [`care`].
#[pyfunction]
#[pyo3(signature = (A, B, Q, R, *, E = None, S = None, report = false, settings = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn dare<'py>(
    py: Python<'py>,
    A: ArrayIn<'py>,
    B: ArrayIn<'py>,
    Q: ArrayIn<'py>,
    R: ArrayIn<'py>,
    E: Option<ArrayIn<'py>>,
    S: Option<ArrayIn<'py>>,
    report: bool,
    settings: Option<Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let settings = care_settings_from(settings.as_ref())?;
    let sol = solve_dare(&A, &B, &Q, &R, E.as_ref(), S.as_ref(), settings)?;
    let X = dmat(py, &sol.X);
    if report {
        Ok((X, dare_report_dict(py, &sol.report)?)
            .into_pyobject(py)?
            .into_any())
    } else {
        Ok(X.into_any())
    }
}

#[allow(clippy::too_many_arguments)]
fn solve_dare(
    A: &ArrayIn<'_>,
    B: &ArrayIn<'_>,
    Q: &ArrayIn<'_>,
    R: &ArrayIn<'_>,
    E: Option<&ArrayIn<'_>>,
    S: Option<&ArrayIn<'_>>,
    settings: Settings,
) -> PyResult<sdre::DareSolution<Dyn, Dyn>> {
    let m = riccati(A, B, Q, R, E, S)?;
    let p = sdre::DareProblem::general(&m.A, &m.B, &m.Q, &m.R, m.E.as_ref(), m.S.as_ref())
        .map_err(sdre_err)?;
    sdre::DareSolver::<Dyn, Dyn>::new(p.n(), p.m(), settings)
        .and_then(|mut s| s.solve(&p))
        .map_err(sdre_err)
}

/// Relative residual of `X` in the DARE (the measure the solver checks).
#[pyfunction]
#[pyo3(signature = (A, B, Q, R, X, *, E = None, S = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn dare_residual<'py>(
    A: ArrayIn<'py>,
    B: ArrayIn<'py>,
    Q: ArrayIn<'py>,
    R: ArrayIn<'py>,
    X: ArrayIn<'py>,
    E: Option<ArrayIn<'py>>,
    S: Option<ArrayIn<'py>>,
) -> PyResult<f64> {
    let m = riccati(&A, &B, &Q, &R, E.as_ref(), S.as_ref())?;
    let X = square0("X", &X, Some(m.A.nrows()))?;
    let p = sdre::DareProblem::general(&m.A, &m.B, &m.Q, &m.R, m.E.as_ref(), m.S.as_ref())
        .map_err(sdre_err)?;
    sdre::dare_residual(&p, &X).map_err(sdre_err)
}

/// Eigenvalues as a complex numpy array.
fn poles<'py>(
    py: Python<'py>,
    p: &[nalgebra::Complex<f64>],
) -> Bound<'py, PyArray1<numpy::Complex64>> {
    p.iter()
        .map(|z| numpy::Complex64::new(z.re, z.im))
        .collect::<Vec<_>>()
        .into_pyarray(py)
}

/// python-control's `lqr(A, B, Q, R[, N])`: `(K, S, E)`.
#[pyfunction]
#[pyo3(signature = (A, B, Q, R, N = None, *, report = false))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn lqr<'py>(
    py: Python<'py>,
    A: ArrayIn<'py>,
    B: ArrayIn<'py>,
    Q: ArrayIn<'py>,
    R: ArrayIn<'py>,
    N: Option<ArrayIn<'py>>,
    report: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let m = riccati(&A, &B, &Q, &R, None, N.as_ref())?;
    let l = sdre::lqr(&m.A, &m.B, &m.Q, &m.R, m.S.as_ref()).map_err(sdre_err)?;
    let (K, X, E) = (dmat(py, &l.K), dmat(py, &l.X), poles(py, &l.poles));
    if report {
        let r = general_report_dict(py, &l.report)?;
        Ok((K, X, E, r).into_pyobject(py)?.into_any())
    } else {
        Ok((K, X, E).into_pyobject(py)?.into_any())
    }
}

/// python-control's `dlqr(A, B, Q, R[, N])`: `(K, S, E)`.
#[pyfunction]
#[pyo3(signature = (A, B, Q, R, N = None, *, report = false))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn dlqr<'py>(
    py: Python<'py>,
    A: ArrayIn<'py>,
    B: ArrayIn<'py>,
    Q: ArrayIn<'py>,
    R: ArrayIn<'py>,
    N: Option<ArrayIn<'py>>,
    report: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let m = riccati(&A, &B, &Q, &R, None, N.as_ref())?;
    let l = sdre::dlqr(&m.A, &m.B, &m.Q, &m.R, m.S.as_ref()).map_err(sdre_err)?;
    let (K, X, E) = (dmat(py, &l.K), dmat(py, &l.X), poles(py, &l.poles));
    if report {
        let r = dare_report_dict(py, &l.report)?;
        Ok((K, X, E, r).into_pyobject(py)?.into_any())
    } else {
        Ok((K, X, E).into_pyobject(py)?.into_any())
    }
}

/// Exact zero-order-hold discretisation `(A_d, B_d)` over `dt` > 0 s:
/// `expm([[A, B], [0, 0]] dt) = [[A_d, B_d], [0, I]]`
/// (`scipy.signal.cont2discrete(..., method="zoh")`). Any real dtype is
/// converted to float64; a complex array raises `DTypeError`.
#[pyfunction]
#[pyo3(signature = (A, B, dt))]
pub(crate) fn discretise_zoh<'py>(
    py: Python<'py>,
    A: ArrayIn<'py>,
    B: ArrayIn<'py>,
    dt: f64,
) -> PyResult<(Py2<'py>, Py2<'py>)> {
    let A = square0("A", &A, None)?;
    let B = rows0("B", &B, A.nrows())?;
    let (Ad, Bd) = sdre::discretise_zoh(&A, &B, dt).map_err(sdre_err)?;
    Ok((dmat(py, &Ad), dmat(py, &Bd)))
}

/// The optional `C` and `E` of python-control's `lyap` / `dlyap`.
type LyapExtras = (Option<DMatrix<f64>>, Option<DMatrix<f64>>);

/// `C` and `E` of python-control's `lyap` / `dlyap` (one at most).
fn lyap_extras(
    n: usize,
    m: usize,
    C: Option<&ArrayIn<'_>>,
    E: Option<&ArrayIn<'_>>,
    name: &str,
) -> PyResult<LyapExtras> {
    if C.is_some() && E.is_some() {
        return Err(crate::errors::err(
            crate::errors::Kind::InvalidInput,
            format!("{name}: pass C (Sylvester/Stein form) or E (generalised form), not both"),
        ));
    }
    let C = C.map(|c| shaped0("C", c, n, m)).transpose()?;
    let E = E.map(|e| square0("E", e, Some(n))).transpose()?;
    Ok((C, E))
}

/// python-control's `lyap(A, Q, C=None, E=None)`: `A X + X A' + Q = 0`
/// (SciPy's `solve_continuous_lyapunov(A, -Q)`), with `C` (n, m) the
/// Sylvester equation `A X + X Q + C = 0` (`Q` (m, m)), with `E` (n, n,
/// reciprocal condition >= 1e-10) `A X E' + E X A' + Q = 0`; not both.
/// Any real dtype is converted to float64 (the result is float64); a
/// complex array raises `DTypeError`; 0 x 0 input gives 0 x 0.
#[pyfunction]
#[pyo3(signature = (A, Q, C = None, E = None))]
pub(crate) fn lyap<'py>(
    py: Python<'py>,
    A: ArrayIn<'py>,
    Q: ArrayIn<'py>,
    C: Option<ArrayIn<'py>>,
    E: Option<ArrayIn<'py>>,
) -> PyResult<Py2<'py>> {
    let A = square0("A", &A, None)?;
    let n = A.nrows();
    let Q = if C.is_some() {
        square0("Q", &Q, None)?
    } else {
        square0("Q", &Q, Some(n))?
    };
    let (C, E) = lyap_extras(n, Q.nrows(), C.as_ref(), E.as_ref(), "lyap")?;
    let X = match (C, E) {
        (Some(C), _) => sdre::sylvester(&A, &Q, &(-C)),
        (None, Some(E)) => sdre::lyap_descriptor(&A, &Q, &E),
        // sdre::lyapunov solves A1' X + X A1 = C; A1 = A', C = -Q.
        (None, None) => sdre::lyapunov(&A.transpose(), &(-Q)),
    }
    .map_err(sdre_err)?;
    Ok(dmat(py, &X))
}

/// python-control's `dlyap(A, Q, C=None, E=None)`: `A X A' - X + Q = 0`
/// (SciPy's `solve_discrete_lyapunov(A, Q)`), with `C` (n, m) the Stein
/// equation `A X Q' - X + C = 0` (`Q` (m, m)), with `E` (n, n, reciprocal
/// condition >= 1e-10) `A X A' - E X E' + Q = 0`; not both. Singular
/// (`SolverError`) when two eigenvalues have `lambda_i mu_j = 1`. Any real
/// dtype is converted to float64; a complex array raises `DTypeError`;
/// 0 x 0 input gives 0 x 0.
#[pyfunction]
#[pyo3(signature = (A, Q, C = None, E = None))]
pub(crate) fn dlyap<'py>(
    py: Python<'py>,
    A: ArrayIn<'py>,
    Q: ArrayIn<'py>,
    C: Option<ArrayIn<'py>>,
    E: Option<ArrayIn<'py>>,
) -> PyResult<Py2<'py>> {
    let A = square0("A", &A, None)?;
    let n = A.nrows();
    let Q = if C.is_some() {
        square0("Q", &Q, None)?
    } else {
        square0("Q", &Q, Some(n))?
    };
    let (C, E) = lyap_extras(n, Q.nrows(), C.as_ref(), E.as_ref(), "dlyap")?;
    let X = match (C, E) {
        (Some(C), _) => sdre::stein(&A, &Q, &C),
        (None, Some(E)) => sdre::dlyap_descriptor(&A, &Q, &E),
        (None, None) => sdre::dlyap(&A, &Q),
    }
    .map_err(sdre_err)?;
    Ok(dmat(py, &X))
}

/// SciPy's `solve_sylvester(A, B, C)`: `A X + X B = C` (n or m may be
/// 0). Any real dtype is converted to float64; a complex array raises
/// `DTypeError`.
#[pyfunction]
#[pyo3(signature = (A, B, C))]
pub(crate) fn sylvester<'py>(
    py: Python<'py>,
    A: ArrayIn<'py>,
    B: ArrayIn<'py>,
    C: ArrayIn<'py>,
) -> PyResult<Py2<'py>> {
    let A = square0("A", &A, None)?;
    let B = square0("B", &B, None)?;
    let C = matrix0("C", &C)?;
    if C.shape() != (A.nrows(), B.nrows()) {
        return Err(crate::errors::err(
            crate::errors::Kind::Shape,
            format!(
                "C must be {} x {} (rows of A x rows of B), got {:?}",
                A.nrows(),
                B.nrows(),
                C.shape()
            ),
        ));
    }
    let X = sdre::sylvester(&A, &B, &C).map_err(sdre_err)?;
    Ok(dmat(py, &X))
}

/// Matrix exponential `e^A` (Al-Mohy and Higham 2009 scaling and squaring;
/// exact diagonal of a triangular `A`). Real `A` only: a complex array
/// raises `DTypeError`; other real dtypes are converted to float64; 0 x 0
/// gives 0 x 0.
#[pyfunction]
#[pyo3(signature = (A))]
pub(crate) fn expm<'py>(py: Python<'py>, A: ArrayIn<'py>) -> PyResult<Py2<'py>> {
    let A = square0("A", &A, None)?;
    Ok(dmat(py, &sdre::expm(&A).map_err(sdre_err)?))
}

/// Finite-horizon gain `(K, K_dot, K_ss)` at time to go `tau` (eqs. 5, 8-12).
#[pyfunction]
#[pyo3(signature = (A, B, Q, R, F, tau))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
pub(crate) fn finite_horizon_gain<'py>(
    py: Python<'py>,
    A: ArrayIn<'py>,
    B: ArrayIn<'py>,
    Q: ArrayIn<'py>,
    R: ArrayIn<'py>,
    F: ArrayIn<'py>,
    tau: f64,
) -> PyResult<(Py2<'py>, Py2<'py>, Py2<'py>)> {
    let p = problem(&A, &B, &Q, &R)?;
    let F = square("F", &F, Some(p.n()))?;
    sdre::check_psd("F", &F).map_err(sdre_err)?;
    let tau = scalar("tau", tau)?;
    let g = FiniteHorizon::<Dyn>::new(p.n(), Settings::default())
        .and_then(|mut w| w.gain(&p, &F, tau))
        .map_err(sdre_err)?;
    Ok((dmat(py, &g.K), dmat(py, &g.K_dot), dmat(py, &g.K_ss)))
}

fn psa_settings(order: usize, tol: f64, g_max: f64) -> PsaSettings {
    PsaSettings {
        max_order: order,
        tol,
        g_max,
    }
}

/// The PSA of eqs. (35)-(38) for `A(x) = A0 + g dA0`, terms computed offline.
#[pyclass(module = "cooparm._core", name = "PsaSeries")]
pub(crate) struct PsaSeries {
    inner: RsPsaSeries<Dyn>,
}

#[pymethods]
impl PsaSeries {
    /// `K(g) = sum_n g^n K_n` (eq. 38). With `check` (default), raises
    /// `PsaDivergedError` when `g` is outside the series' convergence
    /// region (the `converging` indicator of `status(g)` is false).
    #[pyo3(signature = (g, *, check = true))]
    fn eval<'py>(&mut self, py: Python<'py>, g: f64, check: bool) -> PyResult<Py2<'py>> {
        let g = scalar("g", g)?;
        if check {
            let s = self.inner.status(g).map_err(sdre_err)?;
            if !s.converging {
                return Err(crate::errors::err(
                    crate::errors::Kind::PsaDiverged,
                    format!(
                        "g = {g} is outside the convergence region of the order-{} series: the \
                         last term is {:.3e} of the sum and {:.3e} times the one before (both \
                         must be small: below 1e-6 and 1); solve the CARE directly, or pass \
                         check=False to evaluate the truncated sum anyway",
                        s.order, s.last_term_rel, s.ratio
                    ),
                ));
            }
        }
        Ok(dmat(py, &self.inner.eval(g).map_err(sdre_err)?))
    }

    /// The terms `K_0 .. K_N`.
    #[getter]
    fn terms<'py>(&self, py: Python<'py>) -> Vec<Py2<'py>> {
        self.inner.terms().iter().map(|t| dmat(py, t)).collect()
    }

    /// The order N kept.
    #[getter]
    fn order(&self) -> usize {
        self.inner.order()
    }

    /// Convergence indicators at `g`.
    fn status<'py>(&mut self, py: Python<'py>, g: f64) -> PyResult<Bound<'py, PyDict>> {
        let s = self.inner.status(g).map_err(sdre_err)?;
        let d = PyDict::new(py);
        d.set_item("order", s.order)?;
        d.set_item("last_term_rel", s.last_term_rel)?;
        d.set_item("ratio", s.ratio)?;
        d.set_item("truncation_residual", s.truncation_residual)?;
        d.set_item("converging", s.converging)?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!(
            "PsaSeries(n={}, order={})",
            self.inner.terms()[0].nrows(),
            self.inner.order()
        )
    }
}

/// Build a [`PsaSeries`].
#[pyfunction]
#[pyo3(signature = (A0, B0, Q, R, dA0, dS0 = None, order = 8, tol = 1e-12, g_max = 1.0))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn psa_series<'py>(
    A0: ArrayIn<'py>,
    B0: ArrayIn<'py>,
    Q: ArrayIn<'py>,
    R: ArrayIn<'py>,
    dA0: ArrayIn<'py>,
    dS0: Option<ArrayIn<'py>>,
    order: i64,
    tol: f64,
    g_max: f64,
) -> PyResult<PsaSeries> {
    let order = nonneg("order", order)?;
    let p = problem(&A0, &B0, &Q, &R)?;
    let dA0 = square("dA0", &dA0, Some(p.n()))?;
    let dS0 = dS0.map(|d| square("dS0", &d, Some(p.n()))).transpose()?;
    let inner = RsPsaSeries::new(&p, &dA0, dS0.as_ref(), psa_settings(order, tol, g_max))
        .map_err(sdre_err)?;
    Ok(PsaSeries { inner })
}

/// The general PSA: `dA = A(x) - A0` known only online.
#[pyclass(module = "cooparm._core", name = "PsaGeneral")]
pub(crate) struct PsaGeneral {
    inner: RsPsaGeneral<Dyn>,
    n: usize,
}

#[pymethods]
impl PsaGeneral {
    /// The series for `A` (and `S = B R^-1 B'`, if given; else `S0`).
    #[pyo3(signature = (A, S = None))]
    fn eval<'py>(
        &mut self,
        py: Python<'py>,
        A: ArrayIn<'py>,
        S: Option<ArrayIn<'py>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let A = square("A", &A, Some(self.n))?;
        let S: Option<DMatrix<f64>> = S.map(|s| square("S", &s, Some(self.n))).transpose()?;
        let r = self.inner.eval(&A, S.as_ref()).map_err(sdre_err)?;
        let d = PyDict::new(py);
        d.set_item("K", dmat(py, &r.K))?;
        d.set_item("order", r.order)?;
        d.set_item("last_term_rel", r.last_term_rel)?;
        d.set_item("converged", r.converged)?;
        d.set_item("truncation_residual", r.truncation_residual)?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!("PsaGeneral(n={})", self.n)
    }
}

/// Build a [`PsaGeneral`] about `(A0, B0, Q, R)`.
#[pyfunction]
#[pyo3(signature = (A0, B0, Q, R, order = 8, tol = 1e-12))]
pub(crate) fn psa_general<'py>(
    A0: ArrayIn<'py>,
    B0: ArrayIn<'py>,
    Q: ArrayIn<'py>,
    R: ArrayIn<'py>,
    order: i64,
    tol: f64,
) -> PyResult<PsaGeneral> {
    let order = nonneg("order", order)?;
    let p = problem(&A0, &B0, &Q, &R)?;
    let n = p.n();
    let inner = RsPsaGeneral::new(&p, psa_settings(order, tol, 1.0)).map_err(sdre_err)?;
    Ok(PsaGeneral { inner, n })
}

/// Relative CARE residual of `K` (the measure the solver checks); with `E`
/// or `S`, that of the general equation.
#[pyfunction]
#[pyo3(signature = (A, B, Q, R, K, *, E = None, S = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn care_residual<'py>(
    A: ArrayIn<'py>,
    B: ArrayIn<'py>,
    Q: ArrayIn<'py>,
    R: ArrayIn<'py>,
    K: ArrayIn<'py>,
    E: Option<ArrayIn<'py>>,
    S: Option<ArrayIn<'py>>,
) -> PyResult<f64> {
    if E.is_none() && S.is_none() {
        let p = problem(&A, &B, &Q, &R)?;
        let K = square("K", &K, Some(p.n()))?;
        return sdre::care_residual(p.a(), p.s(), p.q(), &K).map_err(sdre_err);
    }
    let m = riccati(&A, &B, &Q, &R, E.as_ref(), S.as_ref())?;
    let K = square0("K", &K, Some(m.A.nrows()))?;
    sdre::care_general_residual(&m.A, &m.B, &m.Q, &m.R, m.E.as_ref(), m.S.as_ref(), &K)
        .map_err(sdre_err)
}
