//! The Python exception tree and the mapping of every Rust error variant onto
//! it. The classes are made once, at module import, and mirrored in
//! `python/cooparm/_core.pyi`.

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyType};

/// The exception classes, in the order of [`Kind`].
static CLASSES: PyOnceLock<Vec<Py<PyType>>> = PyOnceLock::new();

/// Which Python class an error becomes.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Kind {
    /// Invalid argument value (also `ValueError`).
    InvalidInput = 0,
    /// Wrong shape or size (also `ValueError`).
    Shape = 1,
    /// NaN or infinite input (also `ValueError`).
    NonFinite = 2,
    /// Robot model problem (also `ValueError`).
    Model = 3,
    /// No stabilising Riccati solution.
    Riccati = 4,
    /// `(A, B)` not stabilisable.
    NotStabilisable = 5,
    /// `(Q, A)` not detectable.
    NotDetectable = 6,
    /// Numerical failure of a solver.
    Solver = 7,
    /// Invalid configuration (also `ValueError`).
    Config = 8,
    /// A simulation or DLCC search failed.
    Simulation = 9,
    /// The Hamiltonian has eigenvalues at the imaginary axis (a `RiccatiError`).
    NearImaginaryAxis = 10,
    /// The PSA diverges or is evaluated outside its convergence region (a `SolverError`).
    PsaDiverged = 11,
    /// An array of an unsupported dtype (also `TypeError`).
    DType = 12,
    /// The symplectic pencil of a DARE has eigenvalues at the unit circle (a `RiccatiError`).
    NearUnitCircle = 13,
}

/// Python source of the tree: the docstrings are the reference.
const TREE: &std::ffi::CStr = cr#"
class CooparmError(Exception):
    """Base class of every error raised by cooparm."""
    __module__ = "cooparm"

class InvalidInputError(CooparmError, ValueError):
    """An argument has an invalid value (e.g. a weight that is not symmetric, R not positive definite)."""
    __module__ = "cooparm"

class ShapeError(InvalidInputError):
    """An array has the wrong number of dimensions, is not square, or its size does not match the others."""
    __module__ = "cooparm"

class NonFiniteError(InvalidInputError):
    """An input contains NaN or an infinite value."""
    __module__ = "cooparm"

class ModelError(CooparmError, ValueError):
    """The robot model cannot be built (bad URDF) or evaluated (unknown end effector, unreachable IK target, ...)."""
    __module__ = "cooparm"

class RiccatiError(CooparmError):
    """The Riccati equation has no stabilising solution (or none was found)."""
    __module__ = "cooparm"

class NotStabilisableError(RiccatiError):
    """(A, B) has an uncontrollable eigenvalue in the closed right half plane."""
    __module__ = "cooparm"

class NotDetectableError(RiccatiError):
    """(Q, A) has an unobservable eigenvalue on the imaginary axis."""
    __module__ = "cooparm"

class SolverError(CooparmError):
    """A numerical method failed: no convergence, ill-conditioning, a singular Sylvester equation, a diverging PSA."""
    __module__ = "cooparm"

class ConfigError(CooparmError, ValueError):
    """The configuration is not valid TOML, has unknown or mistyped keys, or an out-of-range value."""
    __module__ = "cooparm"

class SimulationError(CooparmError):
    """A simulation or DLCC search failed: a path the arms cannot follow, a controller failure, divergence."""
    __module__ = "cooparm"

class NearImaginaryAxisError(RiccatiError):
    """The Hamiltonian has an eigenvalue within the certificate's margin of the imaginary axis: no stabilising solution can be separated in double precision."""
    __module__ = "cooparm"

class PsaDivergedError(SolverError):
    """The power series approximation diverges, or is evaluated outside its convergence region."""
    __module__ = "cooparm"

class RecordingError(CooparmError):
    """An MCAP recording cannot be read: truncated, corrupt (CRC), oversized records, or not a cooparm recording."""
    __module__ = "cooparm"

class RecordingNotFoundError(RecordingError, FileNotFoundError):
    """The MCAP recording does not exist."""
    __module__ = "cooparm"

class CooparmWarning(UserWarning):
    """Base class of the warnings issued by cooparm."""
    __module__ = "cooparm"

class NearImaginaryAxisWarning(CooparmWarning, RuntimeWarning):
    """A CARE solution was returned whose closed loop has an eigenvalue within the certificate's margin of the imaginary axis: its stability and accuracy are not certified."""
    __module__ = "cooparm"

class DTypeError(CooparmError, TypeError):
    """An array has a dtype cooparm does not take (complex: the solvers are real)."""
    __module__ = "cooparm"

class NearUnitCircleError(RiccatiError):
    """The symplectic pencil of a DARE has an eigenvalue within the certificate's margin of the unit circle: no stabilising solution can be separated in double precision."""
    __module__ = "cooparm"

class NearUnitCircleWarning(CooparmWarning, RuntimeWarning):
    """A DARE solution was returned whose closed loop has an eigenvalue within the certificate's margin of the unit circle: its stability and accuracy are not certified."""
    __module__ = "cooparm"
"#;

/// Names in the order of [`Kind`].
const NAMES: [&str; 14] = [
    "InvalidInputError",
    "ShapeError",
    "NonFiniteError",
    "ModelError",
    "RiccatiError",
    "NotStabilisableError",
    "NotDetectableError",
    "SolverError",
    "ConfigError",
    "SimulationError",
    "NearImaginaryAxisError",
    "PsaDivergedError",
    "DTypeError",
    "NearUnitCircleError",
];

/// Further classes of the tree, raised or issued by the Python layer
/// (`python/cooparm/__init__.py`): the MCAP reader's errors, the warnings.
const EXTRA: [&str; 5] = [
    "RecordingError",
    "RecordingNotFoundError",
    "CooparmWarning",
    "NearImaginaryAxisWarning",
    "NearUnitCircleWarning",
];

/// Creates the classes and adds them (and `CooparmError`) to the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    let ns = PyDict::new(py);
    py.run(TREE, Some(&ns), None)?;
    let get = |name: &str| -> PyResult<Bound<'_, PyType>> {
        let obj = ns
            .get_item(name)?
            .ok_or_else(|| PyRuntimeError::new_err(format!("{name} missing from the tree")))?;
        Ok(obj.cast_into::<PyType>()?)
    };
    m.add("CooparmError", get("CooparmError")?)?;
    for name in EXTRA {
        m.add(name, get(name)?)?;
    }
    let mut classes = Vec::with_capacity(NAMES.len());
    for name in NAMES {
        let ty = get(name)?;
        m.add(name, ty.clone())?;
        classes.push(ty.unbind());
    }
    let _ = CLASSES.set(py, classes);
    Ok(())
}

/// A Python exception of class `kind` with `message`.
pub(crate) fn err(kind: Kind, message: impl Into<String>) -> PyErr {
    let message = message.into();
    Python::attach(
        |py| match CLASSES.get(py).and_then(|c| c.get(kind as usize)) {
            Some(ty) => PyErr::from_type(ty.bind(py).clone(), message),
            None => PyRuntimeError::new_err(message),
        },
    )
}

/// Maps a solver error.
pub(crate) fn sdre_err(e: sdre::SdreError) -> PyErr {
    use sdre::SdreError as E;
    let kind = match &e {
        E::DimensionMismatch { .. } => Kind::Shape,
        E::NonFinite { .. } => Kind::NonFinite,
        E::NotSymmetric { .. }
        | E::RNotPositiveDefinite
        | E::NotPositiveSemidefinite { .. }
        | E::SNotPositiveSemidefinite
        | E::InvalidTimeToGo { .. }
        | E::InvalidSamplePeriod { .. }
        | E::SingularDescriptor { .. }
        | E::InvalidSetting { .. } => Kind::InvalidInput,
        E::NotStabilisable { .. } => Kind::NotStabilisable,
        E::NotDetectable { .. } => Kind::NotDetectable,
        E::ClosedLoopNotHurwitz { .. }
        | E::ClosedLoopNotSchurStable { .. }
        | E::SingularGainMatrix { .. }
        | E::FiniteEscape { .. } => Kind::Riccati,
        E::NearImaginaryAxis { .. } => Kind::NearImaginaryAxis,
        E::NearUnitCircle { .. } => Kind::NearUnitCircle,
        E::PsaDiverged { .. } => Kind::PsaDiverged,
        E::NoConvergence { .. }
        | E::IllConditioned { .. }
        | E::ResidualTooLarge { .. }
        | E::SingularSylvester { .. }
        | E::SingularStein { .. }
        | E::SchurFailed { .. } => Kind::Solver,
    };
    err(kind, python_message(&e))
}

/// The Rust message, with the setting it names given as the Python
/// keyword of `cooparm.care` (the Rust text names the `sdre::Settings` field).
fn python_message(e: &sdre::SdreError) -> String {
    use sdre::SdreError as E;
    match e {
        E::ResidualTooLarge { residual, tol } => format!(
            "the computed solution has relative residual {residual:.3e} above the tolerance \
             {tol:.3e}: the equation is too ill-conditioned for this tolerance (pass \
             residual_tol={:.1e} or larger to cooparm.care / cooparm.dare only if that \
             accuracy is acceptable)",
            residual * 1.01
        ),
        E::NearImaginaryAxis { re, im, margin } => format!(
            "the Hamiltonian has the eigenvalue {re:.3e} + {im:.3e}i within {margin:.3e} of the \
             imaginary axis: no stabilising solution can be separated in double precision \
             (check stabilisability of (A, B) and detectability of (Q, A) at that frequency; \
             a smaller axis_margin= of cooparm.care accepts closer eigenvalues with fewer \
             correct digits)"
        ),
        E::NearUnitCircle {
            re,
            im,
            modulus,
            margin,
        } => format!(
            "the symplectic pencil has the eigenvalue {re:.3e} + {im:.3e}i (modulus \
             {modulus:.12}) within {margin:.3e} of the unit circle: no stabilising solution can \
             be separated in double precision (check stabilisability of (A, B) and \
             detectability of (Q, A) at that frequency; a smaller axis_margin= of cooparm.dare \
             accepts closer eigenvalues with fewer correct digits)"
        ),
        E::NoConvergence {
            method,
            iterations,
            residual,
        } => {
            let keyword = match *method {
                "SDA" => " (keyword max_sda_iterations= of cooparm.care)",
                "Newton-Kleinman" => {
                    " (keywords refine_steps= / max_warm_iterations= of cooparm.care)"
                }
                _ => "",
            };
            format!(
                "{method} did not converge in {iterations} iterations (last relative residual \
                 or change {residual:.3e}): the problem is ill-conditioned or near the \
                 stabilisability/detectability boundary; raise the iteration limit{keyword} \
                 only if the residual was still falling"
            )
        }
        E::InvalidSetting { name, reason } if crate::solvers::CARE_SETTINGS.contains(name) => {
            format!("setting {name} (keyword {name}= of cooparm.care) is invalid: {reason}")
        }
        _ => e.to_string(),
    }
}

/// Maps a robot-model error.
pub(crate) fn model_err(e: scout_dyn::ModelError) -> PyErr {
    use scout_dyn::ModelError as E;
    let kind = match &e {
        E::DimensionMismatch { .. } => Kind::Shape,
        E::NonFinite { .. } => Kind::NonFinite,
        _ => Kind::Model,
    };
    err(kind, e.to_string())
}

/// Maps a simulation / configuration error.
pub(crate) fn dlcc_err(e: ::dlcc::DlccError) -> PyErr {
    use ::dlcc::DlccError as E;
    match e {
        E::Model(m) => model_err(*m),
        E::ConfigRead { .. }
        | E::ConfigParse { .. }
        | E::ConfigValue { .. }
        | E::InvalidParameter { .. }
        | E::RobotShape { .. }
        | E::UnsupportedGrippers { .. }
        | E::ScoutOnly { .. } => err(Kind::Config, e.to_string()),
        E::Unreachable { .. }
        | E::JointLimit { .. }
        | E::SingularJacobian { .. }
        | E::BranchJump { .. }
        | E::Control(_)
        | E::Diverged { .. }
        | E::ClosedChainSingular { .. }
        | E::Cancelled { .. }
        | E::Recording { .. }
        | E::OutputRefused { .. } => err(Kind::Simulation, e.to_string()),
    }
}
