"""Type stubs of the Rust extension ``cooparm._core`` (pyo3).

Arrays are numpy float64; every argument typed ``ArrayLike`` accepts any
array-like (lists, tuples, arrays of other real dtypes: integer, float32, ...,
converted to float64) of the shape given in the docstring; a complex array raises
``DTypeError``. The solvers take empty (0 x 0) problems. Units are SI, angles radians.
"""

from os import PathLike
from typing import Any, Dict, List, Literal, Mapping, Optional, Sequence, Tuple, Union, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

F64 = NDArray[np.float64]
EndEffector = Union[int, str]

SCOUT_URDF: str
"""The embedded Scout URDF (two 3-DOF arms, Tables I-III of the paper)."""
SCOUT_END_EFFECTORS: List[str]
GRAVITY: float
PLANT_SIGN_SMOOTHING: float
"""Speed (rad/s) of the ``tanh`` that replaces ``sgn`` in the simulated plant's friction."""
__version__: str

# --- exceptions (one tree; the ValueError ones are bad input) ---------------
class CooparmError(Exception):
    """Base class of every error raised by cooparm."""
class InvalidInputError(CooparmError, ValueError):
    """An argument has an invalid value (non-symmetric weight, R not PD, negative time...)."""
class ShapeError(InvalidInputError):
    """Wrong number of dimensions, not square, or sizes that do not match."""
class NonFiniteError(InvalidInputError):
    """NaN or infinite input."""
class ModelError(CooparmError, ValueError):
    """Bad URDF, unknown end effector, unreachable IK target, ..."""
class RiccatiError(CooparmError):
    """No stabilising Riccati solution (or none found)."""
class NotStabilisableError(RiccatiError):
    """(A, B) has an uncontrollable eigenvalue in the closed right half plane."""
class NotDetectableError(RiccatiError):
    """(Q, A) has an unobservable eigenvalue on the imaginary axis."""
class SolverError(CooparmError):
    """No convergence, ill-conditioning, singular Sylvester equation, diverging PSA."""
class ConfigError(CooparmError, ValueError):
    """Invalid TOML, unknown or mistyped keys, out-of-range values."""
class SimulationError(CooparmError):
    """A simulation or DLCC search failed (unreachable path, controller failure, divergence)."""
class NearImaginaryAxisError(RiccatiError):
    """The Hamiltonian has an eigenvalue within the certificate's margin of the imaginary axis."""
class PsaDivergedError(SolverError):
    """The PSA diverges, or is evaluated outside its convergence region."""
class RecordingError(CooparmError):
    """An MCAP recording cannot be read (truncated, corrupt, oversized records, not cooparm's)."""
class RecordingNotFoundError(RecordingError, FileNotFoundError):
    """The MCAP recording does not exist."""
class CooparmWarning(UserWarning):
    """Base class of cooparm's warnings."""
class NearImaginaryAxisWarning(CooparmWarning, RuntimeWarning):
    """A CARE solution's closed loop has an eigenvalue within the certificate's margin of the axis."""
class DTypeError(CooparmError, TypeError):
    """An array has a dtype cooparm does not take (complex: the solvers are real)."""
class NearUnitCircleError(RiccatiError):
    """The DARE's symplectic pencil has an eigenvalue within the certificate's margin of the unit circle."""
class NearUnitCircleWarning(CooparmWarning, RuntimeWarning):
    """A DARE solution's closed loop has an eigenvalue within the certificate's margin of the unit circle."""

# --- solvers ------------------------------------------------------------------
def care(A: ArrayLike, B: ArrayLike, Q: ArrayLike, R: ArrayLike, *, E: Optional[ArrayLike] = None,
         S: Optional[ArrayLike] = None, report: bool = False,
         settings: Optional[Dict[str, Any]] = None) -> Any:
    """The extension's CARE ``A'XE + E'XA - (E'XB + S) R^-1 (B'XE + S') + Q = 0``:
    ``settings`` keys are the fields of :func:`care_settings` (the wrapper ``cooparm.care``
    takes them as keywords)."""
def care_settings() -> Dict[str, Any]:
    """The default CARE settings of ``cooparm.care``: ``residual_tol``, ``newton_tol``,
    ``sda_tol``, ``max_sda_iterations``, ``refine_steps``, ``max_warm_iterations``,
    ``axis_margin`` (the fields of Rust's ``sdre::Settings::one_shot()``; ``cooparm.dare``
    uses the same)."""
def care_residual(A: ArrayLike, B: ArrayLike, Q: ArrayLike, R: ArrayLike, K: ArrayLike, *,
                  E: Optional[ArrayLike] = None, S: Optional[ArrayLike] = None) -> float:
    """Relative residual of ``A'KE + E'KA - (E'KB + S) R^-1 (B'KE + S') + Q`` (the solver's
    own check; ``E = I``, ``S = 0`` when not given)."""
def dare(A: ArrayLike, B: ArrayLike, Q: ArrayLike, R: ArrayLike, *, E: Optional[ArrayLike] = None,
         S: Optional[ArrayLike] = None, report: bool = False,
         settings: Optional[Dict[str, Any]] = None) -> Any:
    """The extension's DARE ``A'XA - E'XE - (A'XB + S)(R + B'XB)^-1 (B'XA + S') + Q = 0``
    (the wrapper ``cooparm.dare`` takes the settings as keywords and issues the warnings)."""
def dare_residual(A: ArrayLike, B: ArrayLike, Q: ArrayLike, R: ArrayLike, X: ArrayLike, *,
                  E: Optional[ArrayLike] = None, S: Optional[ArrayLike] = None) -> float:
    """Relative residual of ``X`` in the DARE (the solver's own check):
    ``||res|| / (||Q|| + ||A'XA|| + ||E'XE|| + ||(A'XB + S) K||)``, Frobenius."""
def lqr(A: ArrayLike, B: ArrayLike, Q: ArrayLike, R: ArrayLike, N: Optional[ArrayLike] = None, *,
        report: bool = False) -> Any:
    """``(K, S, E)`` (and the report with ``report=True``) of python-control's ``lqr``."""
def dlqr(A: ArrayLike, B: ArrayLike, Q: ArrayLike, R: ArrayLike, N: Optional[ArrayLike] = None, *,
         report: bool = False) -> Any:
    """``(K, S, E)`` (and the report with ``report=True``) of python-control's ``dlqr``."""
def lyap(A: ArrayLike, Q: ArrayLike, C: Optional[ArrayLike] = None,
         E: Optional[ArrayLike] = None) -> F64:
    """python-control's ``lyap``: ``X`` with ``A X + X A' + Q = 0`` (SciPy's
    ``solve_continuous_lyapunov(A, -Q)``); with ``C`` (n, m) the Sylvester equation
    ``A X + X Q + C = 0`` (``Q`` (m, m)); with ``E`` (n, n, well conditioned) the generalised
    ``A X E' + E X A' + Q = 0``. ``C`` and ``E`` together raise :class:`InvalidInputError`."""
def dlyap(A: ArrayLike, Q: ArrayLike, C: Optional[ArrayLike] = None,
          E: Optional[ArrayLike] = None) -> F64:
    """python-control's ``dlyap``: ``X`` with ``A X A' - X + Q = 0`` (SciPy's
    ``solve_discrete_lyapunov(A, Q)``); with ``C`` (n, m) the Stein equation
    ``A X Q' - X + C = 0`` (``Q`` (m, m)); with ``E`` (n, n, well conditioned) the generalised
    ``A X A' - E X E' + Q = 0``. Singular (``SolverError``) when two eigenvalues have
    ``lambda_i mu_j = 1``."""
def sylvester(A: ArrayLike, B: ArrayLike, C: ArrayLike) -> F64:
    """``X`` (n, m) with ``A X + X B = C`` (SciPy's ``solve_sylvester``). ``A`` (n, n), ``B`` (m, m);
    n or m may be 0."""
def expm(A: ArrayLike) -> F64:
    """Matrix exponential ``e^A`` (Al-Mohy and Higham 2009 scaling and squaring, Padé 3..13;
    exact diagonal of a triangular ``A``). ``A`` (n, n), real: a complex array raises
    :class:`DTypeError` (as does every array argument of cooparm)."""
def discretise_zoh(A: ArrayLike, B: ArrayLike, dt: float) -> Tuple[F64, F64]:
    """Exact zero-order-hold discretisation over ``dt > 0`` s: ``(A_d, B_d)`` from
    ``expm([[A, B], [0, 0]] dt)`` (``scipy.signal.cont2discrete(..., method="zoh")``)."""
def finite_horizon_gain(A: ArrayLike, B: ArrayLike, Q: ArrayLike, R: ArrayLike, F: ArrayLike,
                        tau: float) -> Tuple[F64, F64, F64]:
    """Finite-horizon SDDRE gain (eqs 5, 8-12): ``(K, K_dot, K_ss)`` at time to go
    ``tau = t_f - t >= 0`` s with final weight ``F`` (n, n) symmetric PSD (else
    :class:`InvalidInputError`)."""

class PsaSeries:
    """Power series approximation ``K(g) = sum_n g^n K_n`` for ``A = A0 + g dA0`` (eqs 35-38)."""
    @property
    def terms(self) -> List[F64]:
        """``K_0 .. K_N``, each (n, n)."""
    @property
    def order(self) -> int:
        """The order N kept."""
    def eval(self, g: float, *, check: bool = True) -> F64:
        """``K(g)`` (n, n), eq (38). Raises :class:`PsaDivergedError` when ``g`` is outside
        the convergence region (``status(g)["converging"]`` false) unless ``check=False``."""
    def status(self, g: float) -> Dict[str, Any]:
        """``order``, ``last_term_rel``, ``ratio``, ``truncation_residual``, ``converging``."""

class PsaGeneral:
    """PSA about ``(A0, S0)`` for ``dA = A - A0`` known only online (eps = 1)."""
    def eval(self, A: ArrayLike, S: Optional[ArrayLike] = None) -> Dict[str, Any]:
        """``K`` (n, n), ``order``, ``last_term_rel``, ``converged``, ``truncation_residual``."""

def psa_series(A0: ArrayLike, B0: ArrayLike, Q: ArrayLike, R: ArrayLike, dA0: ArrayLike,
               dS0: Optional[ArrayLike] = None, order: int = 8, tol: float = 1e-12,
               g_max: float = 1.0) -> PsaSeries:
    """Offline PSA terms (eqs 35-37); stops early once ``g_max^n ||K_n|| <= tol ||K_0||``."""
def psa_general(A0: ArrayLike, B0: ArrayLike, Q: ArrayLike, R: ArrayLike, order: int = 8,
                tol: float = 1e-12) -> PsaGeneral:
    """The general PSA workspace about ``(A0, B0, Q, R)``."""

# --- robot model --------------------------------------------------------------
class Robot:
    """A kinematic tree of moving joints on a fixed base, one chain per end effector, the
    other joints locked; ``q`` in the order met walking to each end effector in turn (Scout:
    right arm then left arm, eq 53). End effectors by index or link name."""
    @staticmethod
    def scout() -> Robot:
        """The embedded Scout (6 DOF)."""
    @staticmethod
    def from_urdf(text_or_path: Union[str, PathLike[str]], end_effectors: Optional[Sequence[str]] = None,
                  locked: Optional[Mapping[str, Optional[float]]] = None) -> Robot:
        """URDF text (starting with ``<``) or a file path; ``None`` end effectors: every leaf link.
        ``locked``: joint name -> position to hold it at (``None``: 0 clamped into its limits;
        floating and planar joints take ``None`` and are held at their origin); joints on no
        chain to an end effector are locked anyway, mimic joints follow their locked leader.
        Raises :class:`ModelError` naming the link or joint at fault."""
    @staticmethod
    def from_urdf_str(text: str, end_effectors: Sequence[str] = ...,
                      locked: Optional[Mapping[str, Optional[float]]] = None) -> Robot: ...
    @staticmethod
    def from_urdf_file(path: Union[str, PathLike[str]], end_effectors: Sequence[str] = ...,
                       locked: Optional[Mapping[str, Optional[float]]] = None) -> Robot: ...
    @property
    def locked_joints(self) -> List[Tuple[str, str, float, Literal["off_chains", "named", "mimic"]]]:
        """``(name, URDF type, value, reason)`` of every locked joint, in URDF order."""
    @property
    def chain_joints(self) -> List[List[int]]:
        """Per end effector, the indices in ``q`` of the joints it depends on (shared ones in both)."""
    @property
    def inertia_notes(self) -> List[Tuple[str, Tuple[float, float, float]]]:
        """Links whose inertia was accepted within the rounding tolerance, with their principal moments."""
    @property
    def dof(self) -> int: ...
    @property
    def name(self) -> str: ...
    @property
    def joint_names(self) -> List[str]: ...
    @property
    def end_effectors(self) -> List[str]: ...
    @property
    def total_mass(self) -> float:
        """kg."""
    @property
    def gravity_vector(self) -> F64:
        """(3,) m/s^2, base frame."""
    @property
    def joint_limits(self) -> Tuple[F64, F64]:
        """``(lower, upper)``, each (n,)."""
    def mass_matrix(self, q: ArrayLike) -> F64:
        """``M(q)`` (n, n), kg m^2."""
    def coriolis_matrix(self, q: ArrayLike, qd: ArrayLike) -> F64:
        """``C(q, qd)`` (n, n) with ``M_dot - 2C`` skew-symmetric."""
    def gravity(self, q: ArrayLike) -> F64:
        """``G(q)`` (n,), N m."""
    def rnea(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> F64:
        """Inverse dynamics ``M qdd + C qd + G`` (n,)."""
    def terms(self, q: ArrayLike, qd: ArrayLike) -> Tuple[F64, F64, F64]:
        """``(M, C, G)`` from one kinematics pass."""
    def forward_kinematics(self, q: ArrayLike, ee: EndEffector) -> Tuple[F64, F64]:
        """World position (3,) m and rotation (3, 3) of an end effector."""
    def jacobian(self, q: ArrayLike, ee: EndEffector) -> F64:
        """Geometric Jacobian (6, n), linear rows first, world axes."""
    def position_jacobian(self, q: ArrayLike, ee: EndEffector) -> F64:
        """(3, n), the linear rows of :meth:`jacobian`."""
    def jacobian_dot_qd(self, q: ArrayLike, qd: ArrayLike, ee: EndEffector) -> F64:
        """``J_dot qd`` (6,), linear first."""
    def friction(self, qd: ArrayLike) -> F64:
        """Friction torque ``b(qd)`` of eq (41) (n,)."""
    def sdc(self, q: ArrayLike, qd: ArrayLike) -> Tuple[F64, F64]:
        """SDC matrices ``A`` (2n, 2n), ``B`` (2n, n) of eqs (48)-(50)."""
    def clip_torques(self, tau: ArrayLike, qd: ArrayLike) -> Tuple[F64, int]:
        """Torques clipped to the envelope of eq (52), and the bit mask of clipped joints."""
    @property
    def friction_parameters(self) -> Tuple[F64, F64, F64, F64]:
        """Eq (41) per joint: ``(viscous, dynamic, static, stribeck_velocity)``, each (n,)."""
    @property
    def motor_envelope(self) -> Tuple[F64, F64]:
        """Eq (52) per joint: ``(stall_torque, no_load_speed)``, each (n,)."""
    def inverse_kinematics(self, ee: EndEffector, target: ArrayLike,
                           elbow: Literal["up", "down"] = "down",
                           seed: Optional[ArrayLike] = None) -> F64:
        """Joint angles of that arm's chain reaching ``target`` (3,) m. Raises :class:`ModelError`."""

# --- scenario (the functions of cooparm wrap these) ---------------------------
def default_config_json() -> str: ...
def config_toml(toml: Optional[str] = None, json: Optional[str] = None, path: Optional[str] = None) -> str: ...
def config_json(toml: Optional[str] = None, json: Optional[str] = None, path: Optional[str] = None) -> str: ...
def simulate(toml: Optional[str] = None, json: Optional[str] = None, path: Optional[str] = None,
             controller: str = "osmc", payload: Optional[float] = None,
             timing_name: Optional[str] = None) -> Dict[str, Any]: ...
def dlcc(toml: Optional[str] = None, json: Optional[str] = None, path: Optional[str] = None,
         record: bool = False) -> List[Dict[str, Any]]: ...
def physical_limit(toml: Optional[str] = None, json: Optional[str] = None,
                   path: Optional[str] = None) -> Dict[str, Any]: ...

# --- controllers stepped by an outside plant ----------------------------------
class StepResult:
    """One controller step's output (all arrays new copies)."""
    @property
    def t(self) -> float: ...
    @property
    def torque(self) -> F64:
        """Applied torques (6,), clipped to eq (52), N m."""
    @property
    def torque_unclipped(self) -> F64:
        """Commanded torques before clipping (6,)."""
    @property
    def torque_min(self) -> F64:
        """Eq-52 lower limit at the measured speeds (6,)."""
    @property
    def torque_max(self) -> F64:
        """Eq-52 upper limit at the measured speeds (6,)."""
    @property
    def clipped(self) -> NDArray[np.bool_]:
        """Which joints were clipped (6,)."""
    @property
    def clipped_mask(self) -> int:
        """Bit j set: joint j clipped."""
    @property
    def s(self) -> F64:
        """Sliding variable ``s = B^T K x_tilde`` (6,), eq 3."""
    @property
    def load_share(self) -> F64:
        """Each arm's share of the payload, percent (2,)."""
    @property
    def load_force(self) -> F64:
        """Force the payload exerts on each end effector as the controller models it (2, 3), N."""
    @property
    def q_des(self) -> F64: ...
    @property
    def qd_des(self) -> F64: ...
    @property
    def ee_desired(self) -> F64:
        """Desired end-effector positions (2, 3), m."""
    @property
    def gain_source(self) -> Literal["exact", "psa", "frozen"]: ...
    @property
    def horizon(self) -> Literal["finite", "steady"]:
        """``"finite"`` while OSMC's finite horizon runs, else ``"steady"``."""

class Osmc:
    """OSMC of the configured scenario (``cooparm.Osmc`` takes ``config=``)."""
    def __new__(cls, toml: Optional[str] = None, json: Optional[str] = None,
                path: Optional[str] = None, payload: Optional[float] = None) -> Osmc: ...
    def step(self, t: float, q: ArrayLike, qd: ArrayLike, out: Optional[F64] = None,
             grip_forces: Optional[ArrayLike] = None) -> F64:
        """Torques (6,) at ``t`` for the measured ``q``, ``qd`` (6,); into ``out`` when given;
        ``grip_forces`` (2, 3): measured forces on the grippers, fed forward instead of the model split."""
    def step_many(self, t: ArrayLike, q: ArrayLike, qd: ArrayLike) -> F64:
        """Torques (N, 6) for the rows of ``t`` (N,), ``q``, ``qd`` (N, 6), in one call."""
    @property
    def last(self) -> Optional[StepResult]: ...
    def reset(self) -> None: ...
    def reference(self, t: float) -> Dict[str, F64]:
        """``q``, ``qd``, ``qdd``, ``object_position``, ``object_acceleration``, ``ee_desired`` (2, 3)."""
    @property
    def payload(self) -> float: ...
    @property
    def name(self) -> str: ...
    @property
    def duration(self) -> float: ...
    @property
    def joint_names(self) -> List[str]: ...
    @property
    def robot(self) -> Robot: ...
    @property
    def urdf(self) -> str: ...
    @property
    def config_json(self) -> str: ...

class Sdre(Osmc):
    """The SDRE baseline; the same interface as :class:`Osmc`."""
    def __new__(cls, toml: Optional[str] = None, json: Optional[str] = None,
                path: Optional[str] = None, payload: Optional[float] = None) -> Sdre: ...

class TrialMonitor:
    """The DLCC trial predicate (``cooparm.TrialMonitor`` takes ``config=``)."""
    def __new__(cls, toml: Optional[str] = None, json: Optional[str] = None,
                path: Optional[str] = None) -> TrialMonitor: ...
    def observe(self, ee_error_norm: ArrayLike, step: StepResult) -> Optional[Dict[str, Any]]:
        """One control instant: E(t) of each arm (2,) under ``step``; the failure or ``None``."""
    def judge(self, t: ArrayLike, ee_error_norm: ArrayLike, clipped: ArrayLike,
              torque_unclipped: ArrayLike, torque_min: ArrayLike,
              torque_max: ArrayLike) -> Optional[Dict[str, Any]]:
        """A whole trace from a fresh start: the first failure (with ``index``) or ``None``."""
    def reset(self) -> None: ...
    @property
    def saturated_time(self) -> float: ...
    @property
    def error_tolerance(self) -> float: ...
    @property
    def torque_criterion(self) -> Literal["clip", "envelope", "saturation_time"]: ...
    @property
    def period(self) -> float: ...

class PayloadSearch:
    """The DLCC search's payloads and their order (``cooparm.PayloadSearch`` takes ``config=``)."""
    def __new__(cls, toml: Optional[str] = None, json: Optional[str] = None,
                path: Optional[str] = None, width: int = 1) -> PayloadSearch: ...
    def round(self) -> List[float]:
        """The payloads (kg, ascending) of the next round; empty when done."""
    def report(self, passed: Sequence[bool]) -> int:
        """The round's verdicts in its order; how many count (up to the first failure)."""
    @property
    def done(self) -> bool: ...
    @property
    def last_pass(self) -> Optional[float]: ...
    @property
    def first_fail(self) -> Optional[float]: ...

class Payload:
    """A rigid payload (eq 40): mass (kg), inertia about its centre (3, 3), world axes."""
    def __init__(self, mass: float, inertia: Optional[ArrayLike] = None) -> None: ...
    @property
    def mass(self) -> float: ...
    @property
    def inertia(self) -> F64: ...
    def wrench_on_arms(self, a: ArrayLike, w: Optional[ArrayLike] = None,
                       w_dot: Optional[ArrayLike] = None,
                       gravity: Optional[ArrayLike] = None) -> F64:
        """Eq (40): ``[force; moment]`` (6,) the object exerts on the arms."""

class LoadDistribution:
    """The optimal split of eqs (39)-(46) between the N grippers (chains sharing a joint solved
    as one problem, the shared joint weighted by every chain on it); one weight ``Qbar_i`` per
    chain (identity if None)."""
    def __init__(self, robot: Robot, weights: Optional[Sequence[ArrayLike]] = None) -> None: ...
    def distribute(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, wrench: ArrayLike,
                   object_position: ArrayLike,
                   balance: Literal["force", "force_and_moment"] = "force") -> Dict[str, F64]:
        """``force`` (arms, 3) N on each end effector, ``percent`` (arms,), ``u`` (dof,)."""

def internal_force(load_force: ArrayLike, ee_position: ArrayLike) -> F64:
    """The internal force of a two-gripper grasp at each sample (N,) N: half
    the difference of the forces the payload exerts on the grippers
    (``load_force`` (N, 2, 3)) along the unit vector from the right to the
    left gripper (``ee_position`` (N, 2, 3)); > 0 when the arms pull the
    payload apart (the ``load_share`` channel's ``internal_force``)."""

def write_recording(path: str, result: Dict[str, Any], urdf: str, config_toml: str,
                    extra: Sequence[Tuple[str, str, str, Sequence[str]]],
                    metadata: Dict[str, str]) -> str: ...
