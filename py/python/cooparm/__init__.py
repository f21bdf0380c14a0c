"""cooparm: optimal sliding mode control (OSMC-SDRE) of cooperative robot arms.

The same solvers, robot model and simulator as the Rust crates, on numpy
float64 arrays. Every function accepts any array-like of the right shape.
Units are SI, angles radians.

Solvers (crate ``sdre``)
    :func:`care`, :func:`dare`, :func:`lqr`, :func:`dlqr`, :func:`lyap`,
    :func:`dlyap`, :func:`sylvester`, :func:`expm`, :func:`discretise_zoh`,
    :func:`finite_horizon_gain`, :func:`psa_series`, :func:`psa_general`.
    Arrays of any real dtype (integer, float32, ...) are converted to
    float64; results are float64 (SciPy keeps float32; cooparm does not).
    Empty (0 x 0) problems give empty answers.
Model (crate ``scout-dyn``)
    :class:`Robot` (``Robot.scout()``, ``Robot.from_urdf(...)``), :data:`SCOUT_URDF`.
Scenario (crate ``dlcc``)
    :func:`simulate`, :func:`dlcc`, :func:`physical_limit`,
    :func:`default_config`, :func:`config_to_toml`, :func:`read_mcap`.
Controllers (crate ``osmc``), stepped by an outside plant
    :class:`Osmc`, :class:`Sdre` (``step(t, q, qd) -> tau``, ``last``:
    :class:`StepResult`), :class:`Payload`, :class:`LoadDistribution`,
    :class:`TrialMonitor` (the DLCC trial predicate, for any plant),
    :class:`PayloadSearch` (the DLCC search's payloads and their order).
    A second plant, MuJoCo: ``import cooparm.mujoco`` (optional dependency,
    ``pip install "./py[mujoco]"``).
Errors
    :class:`CooparmError` and its subclasses; input errors also derive from
    :class:`ValueError`, a missing recording from :class:`FileNotFoundError`.
    Warnings: :class:`CooparmWarning` (:class:`NearImaginaryAxisWarning`,
    :class:`NearUnitCircleWarning`).
    A complex array (the solvers are real) raises :class:`DTypeError`, also a
    :class:`TypeError`.
"""

from __future__ import annotations

import json
import math
import os
import warnings
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _core
from ._core import (
    GRAVITY,
    SCOUT_END_EFFECTORS,
    SCOUT_URDF,
    ConfigError,
    CooparmError,
    CooparmWarning,
    DTypeError,
    InvalidInputError,
    ModelError,
    NearImaginaryAxisError,
    NearImaginaryAxisWarning,
    NearUnitCircleError,
    NearUnitCircleWarning,
    NonFiniteError,
    NotDetectableError,
    NotStabilisableError,
    PsaDivergedError,
    PsaGeneral,
    PsaSeries,
    RecordingError,
    RecordingNotFoundError,
    RiccatiError,
    ShapeError,
    SimulationError,
    SolverError,
    __version__,
    care_residual,
    care_settings,
    dare_residual,
    discretise_zoh,
    dlyap,
    expm,
    finite_horizon_gain,
    internal_force,
    lyap,
    psa_general,
    psa_series,
    sylvester,
)
from ._core import LoadDistribution, Payload, Robot, StepResult

__all__ = [
    "GRAVITY", "SCOUT_END_EFFECTORS", "SCOUT_URDF", "__version__",
    "CooparmError", "InvalidInputError", "ShapeError", "NonFiniteError", "ModelError",
    "RiccatiError", "NotStabilisableError", "NotDetectableError", "NearImaginaryAxisError",
    "SolverError", "PsaDivergedError", "ConfigError", "SimulationError", "RecordingError",
    "RecordingNotFoundError", "CooparmWarning", "NearImaginaryAxisWarning", "DTypeError",
    "NearUnitCircleError", "NearUnitCircleWarning",
    "care", "care_settings", "care_residual", "dare", "dare_residual", "lqr", "dlqr", "lyap",
    "dlyap", "sylvester", "expm", "discretise_zoh", "finite_horizon_gain",
    "psa_series", "psa_general", "PsaSeries", "PsaGeneral",
    "Robot", "Osmc", "Sdre", "StepResult", "Payload", "LoadDistribution", "TrialMonitor",
    "PayloadSearch",
    "simulate", "dlcc", "physical_limit", "default_config", "config_to_toml", "internal_force",
    "read_mcap",
]

ConfigLike = Union[None, Mapping[str, Any], str, "os.PathLike[str]"]


def _merged_settings(settings: Optional[Mapping[str, Any]], **keywords: Any) -> Dict[str, Any]:
    """The settings dict of a Riccati solve: ``settings``, then every keyword
    that is not None (a keyword wins over the dict)."""
    merged: Dict[str, Any] = dict(settings) if settings is not None else {}
    merged.update({k: v for k, v in keywords.items() if v is not None})
    return merged


def _warn_near_axis(rep: Dict[str, Any]) -> None:
    near = rep.get("near_axis")
    if near is not None:
        warnings.warn(
            f"the closed loop has the eigenvalue {near['re']:.3e} + {near['im']:.3e}i within "
            f"{near['margin']:.3e} of the imaginary axis: the solution's stability and accuracy "
            "are not certified (the Hamiltonian has eigenvalues at the axis to double precision)",
            NearImaginaryAxisWarning, stacklevel=3)


def _warn_near_circle(rep: Dict[str, Any]) -> None:
    near = rep.get("near_circle")
    if near is not None:
        warnings.warn(
            f"the closed loop has the eigenvalue {near['re']:.3e} + {near['im']:.3e}i of modulus "
            f"{near['modulus']:.12f}, within {near['margin']:.3e} of the unit circle: the "
            "solution's stability and accuracy are not certified (the symplectic pencil has "
            "eigenvalues at the circle to double precision)",
            NearUnitCircleWarning, stacklevel=3)


def care(A, B, Q, R, *, E=None, S=None, report: bool = False,
         settings: Optional[Mapping[str, Any]] = None,
         residual_tol: Optional[float] = None, newton_tol: Optional[float] = None,
         sda_tol: Optional[float] = None, max_sda_iterations: Optional[int] = None,
         refine_steps: Optional[int] = None, max_warm_iterations: Optional[int] = None,
         axis_margin: Optional[float] = None):
    """Stabilising solution ``X`` of the CARE (paper eq. 6 when ``E = I``, ``S = 0``)::

        A' X E + E' X A - (E' X B + S) R^-1 (B' X E + S') + Q = 0

    ``A`` (n, n), ``B`` (n, m), ``Q`` (n, n) symmetric (indefinite too),
    ``R`` (m, m) symmetric positive definite; keyword-only ``E`` (n, n,
    well conditioned: reciprocal condition at least 1e-10, else
    :class:`InvalidInputError`) and ``S`` (n, m). The same equation and
    answer as ``scipy.linalg.solve_continuous_are(A, B, Q, R, e=E, s=S)``
    and python-control's ``care(A, B, Q, R, S, E)[0]`` (whose positional
    order of ``S`` and ``E`` differs from SciPy's: pass them by name
    here). The gain is ``K = R^-1 (B' X E + S')`` (:func:`lqr` returns it).
    The answer is verified (residual of this equation, symmetry, the
    closed loop ``E^-1 (A - B K)`` Hurwitz with a margin) before it is
    returned. Arrays of any real dtype are converted to float64; 0 x 0
    input gives a 0 x 0 answer.

    Settings (keywords, or the same names as keys of the dict ``settings``;
    a keyword wins over the dict; defaults from :func:`care_settings`):
    ``residual_tol`` (acceptance: largest relative residual, see
    :func:`care_residual`), ``newton_tol`` (Newton-Kleinman refinement stops
    below it), ``sda_tol`` (SDA stopping change), ``max_sda_iterations``,
    ``refine_steps`` (Newton steps after the cold solve),
    ``max_warm_iterations`` (warm starts; unused by this one-shot call),
    ``axis_margin`` (margin of the stability certificate relative to the
    closed loop's spectral radius; 0 disables it).

    With ``report=True`` returns ``(X, report)``, ``report`` a dict with
    ``method`` (``"sda"``, ``"schur"`` or ``"newton_kleinman"``),
    ``iterations``, ``refinement_steps``, ``residual`` (relative, of the
    equation as given), ``reduced_residual`` (of the standard CARE that
    ``E`` and ``S`` reduce to), ``e_rcond`` (None without ``E``),
    ``asymmetry``, ``stability`` (``"lyapunov"``, ``"eigenvalues"`` or
    ``"near_imaginary_axis"``), ``max_real_part`` (None for a Lyapunov
    certificate), ``near_axis`` (None, or ``{"re", "im", "margin"}``),
    ``gamma`` and ``subsystems``: a problem whose ``A``, ``B R^-1 B'`` and
    ``Q`` are block diagonal after a permutation of the states
    (independent subsystems, such as the Scout's two arms) is solved block
    by block, and ``subsystems`` says into how many blocks (1: solved whole).

    A solution whose closed loop has an eigenvalue within the certificate's
    margin of the imaginary axis is returned with a
    :class:`NearImaginaryAxisWarning`: its stability and accuracy are not
    certified (``report["near_axis"]`` names the eigenvalue).

    Raises :class:`NotStabilisableError` / :class:`NotDetectableError` /
    :class:`NearImaginaryAxisError` (all :class:`RiccatiError`) when no
    stabilising solution exists or can be separated,
    :class:`ShapeError` / :class:`NonFiniteError` / :class:`InvalidInputError`
    (``ValueError``) for bad input and bad settings, :class:`DTypeError`
    (``TypeError``) for complex input, :class:`SolverError` on numerical
    failure (its message names the keyword that would change the outcome).
    """
    merged = _merged_settings(
        settings, residual_tol=residual_tol, newton_tol=newton_tol, sda_tol=sda_tol,
        max_sda_iterations=max_sda_iterations, refine_steps=refine_steps,
        max_warm_iterations=max_warm_iterations, axis_margin=axis_margin)
    X, rep = _core.care(A, B, Q, R, E=E, S=S, report=True, settings=merged)
    _warn_near_axis(rep)
    return (X, rep) if report else X


def dare(A, B, Q, R, *, E=None, S=None, report: bool = False,
         settings: Optional[Mapping[str, Any]] = None,
         residual_tol: Optional[float] = None, newton_tol: Optional[float] = None,
         sda_tol: Optional[float] = None, max_sda_iterations: Optional[int] = None,
         refine_steps: Optional[int] = None, axis_margin: Optional[float] = None):
    """Stabilising solution ``X`` of the discrete-time Riccati equation::

        A' X A - E' X E - (A' X B + S) (R + B' X B)^-1 (B' X A + S') + Q = 0

    ``A`` (n, n), ``B`` (n, m), ``Q`` (n, n) symmetric (indefinite too),
    ``R`` (m, m) symmetric (singular or indefinite too, as long as
    ``R + B' X B`` is invertible at the solution); keyword-only ``E``
    (n, n, well conditioned) and ``S`` (n, m). The same equation and answer
    as ``scipy.linalg.solve_discrete_are(A, B, Q, R, e=E, s=S)`` and
    python-control's ``dare(A, B, Q, R, S, E)[0]`` (pass ``S`` and ``E`` by
    name here). The gain is ``K = (R + B' X B)^-1 (B' X A + S')``
    (:func:`dlqr` returns it). Verified before it is returned: relative
    residual of this equation (:func:`dare_residual`), symmetry, and the
    closed loop ``E^-1 (A - B K)`` Schur stable with a margin (spectral
    radius below ``1 - margin``, ``margin = max(axis_margin,
    sqrt(eps ||B K|| / 2))``). Arrays of any real dtype are converted to
    float64; 0 x 0 input gives a 0 x 0 answer.

    Method: structure-preserving doubling when ``R > 0``, else (or when its
    answer fails the checks) the ordered Schur form of the Cayley-transformed
    symplectic pencil; both Newton-refined. Settings: those of :func:`care`
    (``max_warm_iterations`` does not apply).

    With ``report=True`` returns ``(X, report)``, ``report`` a dict with
    ``method`` (``"sda"`` or ``"schur"``), ``iterations``,
    ``refinement_steps``, ``residual``, ``asymmetry``, ``stability``
    (``"stein"``: Stein's theorem, no eigenvalues computed;
    ``"eigenvalues"``; ``"near_unit_circle"``), ``spectral_radius`` (None
    for a Stein certificate), ``near_circle`` (None, or ``{"re", "im",
    "modulus", "margin"}``) and ``e_rcond`` (None without ``E``). A solution
    within the margin of the unit circle comes with a
    :class:`NearUnitCircleWarning`.

    Raises :class:`NotStabilisableError` / :class:`NotDetectableError` /
    :class:`NearUnitCircleError` / :class:`RiccatiError` when no stabilising
    solution exists or can be separated, :class:`ShapeError` /
    :class:`NonFiniteError` / :class:`InvalidInputError` for bad input,
    :class:`DTypeError` for complex input, :class:`SolverError` on
    numerical failure.
    """
    merged = _merged_settings(
        settings, residual_tol=residual_tol, newton_tol=newton_tol, sda_tol=sda_tol,
        max_sda_iterations=max_sda_iterations, refine_steps=refine_steps,
        axis_margin=axis_margin)
    X, rep = _core.dare(A, B, Q, R, E=E, S=S, report=True, settings=merged)
    _warn_near_circle(rep)
    return (X, rep) if report else X


def lqr(A, B, Q, R, N=None, *, report: bool = False):
    """python-control's ``K, S, E = lqr(A, B, Q, R[, N])``: the gain ``K``
    (m, n) of ``u = -K x`` minimising ``int x'Qx + u'Ru + 2 x'Nu dt``, the
    Riccati solution ``S`` (n, n; :func:`care` with ``S=N``) and the
    closed-loop eigenvalues ``E`` (complex, of ``A - B K``). The
    state-space-object form of python-control is not offered. With
    ``report=True`` a fourth element, :func:`care`'s report. Arrays of any
    real dtype are converted to float64; 0 x 0 input gives empty answers.
    Warnings and errors as :func:`care`.
    """
    K, X, E, rep = _core.lqr(A, B, Q, R, N, report=True)
    _warn_near_axis(rep)
    return (K, X, E, rep) if report else (K, X, E)


def dlqr(A, B, Q, R, N=None, *, report: bool = False):
    """python-control's ``K, S, E = dlqr(A, B, Q, R[, N])``: the gain ``K``
    (m, n) of ``u[k] = -K x[k]`` minimising ``sum x'Qx + u'Ru + 2 x'Nu``,
    the Riccati solution ``S`` (:func:`dare` with ``S=N``) and the
    closed-loop eigenvalues ``E`` (complex, of ``A - B K``). With
    ``report=True`` a fourth element, :func:`dare`'s report. Arrays of any
    real dtype are converted to float64; 0 x 0 input gives empty answers.
    Warnings and errors as :func:`dare`.
    """
    K, X, E, rep = _core.dlqr(A, B, Q, R, N, report=True)
    _warn_near_circle(rep)
    return (K, X, E, rep) if report else (K, X, E)


def _to_jsonable(value: Any, key: str = "") -> Any:
    """JSON-ready copy of a config value; a NaN or infinite number is a
    :class:`ConfigError` naming its key (TOML and the config have no NaN)."""
    if isinstance(value, Mapping):
        return {str(k): _to_jsonable(v, f"{key}.{k}" if key else str(k)) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_to_jsonable(v, f"{key}[{i}]") for i, v in enumerate(value)]
    if isinstance(value, np.ndarray):
        return _to_jsonable(value.tolist(), key)
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        raise ConfigError(f"{key or 'config'} = {value}: configuration values must be finite")
    return value


def _config_args(config: ConfigLike) -> Dict[str, Any]:
    """Keyword arguments of the ``_core`` calls for a config argument: a
    dict, TOML text (a string with a newline or an ``=``), or a file path."""
    if config is None:
        return {}
    if isinstance(config, Mapping):
        return {"json": json.dumps(_to_jsonable(config), allow_nan=False)}
    if isinstance(config, str) and ("\n" in config or "=" in config):
        return {"toml": config}
    if isinstance(config, (str, os.PathLike)):
        return {"path": os.fspath(config)}
    raise ConfigError(
        f"config must be None, a dict, TOML text or a TOML file path, not {type(config).__name__}"
    )


class Osmc(_core.Osmc):
    """Optimal sliding mode control (eqs 3, 13-31) of the configured
    scenario, stepped by an outside plant.

    ``Osmc(config=None, payload=None)``: ``config`` as for :func:`simulate`
    (``None``, a dict with the CLI's TOML keys, TOML text or a file path);
    ``payload``: the mass the controller assumes (kg, default
    ``payload.mass``). It is the Scout's fixed-size controller: a
    configuration of another robot raises :class:`ConfigError` naming its
    layout (:func:`simulate` and :func:`dlcc` run any robot). The
    controller follows the configured path:

    * ``step(t, q, qd, out=None, grip_forces=None) -> tau``: torques (6,) clipped to eq (52)
      at time ``t`` (s) for the measured joints (6,); the Riccati gain is
      recomputed (a control instant). ``out``: a float64 array (6,) to write
      into instead of a new one. ``grip_forces``: the forces the payload
      exerts on the grippers as measured (2, 3; N, world, right arm then
      left), which the load feed-forward (eq 51) then compensates instead
      of the modelled split of eqs (40)-(46) (a payload on ropes, a wrist
      force sensor). The Rust step allocates nothing and runs with the GIL
      released.
    * ``last``: :class:`StepResult` of the latest step (``None`` before).
    * ``reset()``: forget warm starts and the gain history.
    * ``reference(t)``: the desired motion at ``t``.
    * ``robot``, ``urdf``, ``config_json``, ``payload``, ``duration``,
      ``joint_names``, ``name``.

    Raises :class:`ConfigError` for a bad configuration,
    :class:`ShapeError` / :class:`NonFiniteError` / :class:`DTypeError` for
    bad arrays, :class:`SimulationError` when the control law fails.
    """

    def __new__(cls, config: ConfigLike = None, payload: Optional[float] = None):
        return super().__new__(cls, payload=payload, **_config_args(config))


class Sdre(_core.Sdre):
    """The SDRE baseline controller of the configured scenario; the same
    construction and methods as :class:`Osmc`."""

    def __new__(cls, config: ConfigLike = None, payload: Optional[float] = None):
        return super().__new__(cls, payload=payload, **_config_args(config))


class TrialMonitor(_core.TrialMonitor):
    """The trial predicate of the DLCC search (Fig. 8), the one cooparm's
    own search applies, for a plant outside it.

    ``TrialMonitor(config=None)``: ``config`` as for :func:`simulate`; the
    rule is ``dlcc.error_tolerance`` on E(t) of eq (59) of each arm and
    ``dlcc.torque_criterion`` (``"clip"``: torques are clipped and only the
    error decides, a failure while clipped bound by the torque;
    ``"envelope"``: any clipping fails; ``"saturation_time"``: more than
    ``dlcc.max_saturation_time`` clipped in total), each control instant's
    command held for ``1 / simulation.control_rate``.

    * ``observe(ee_error_norm, step) -> failure or None``: one control
      instant, ``ee_error_norm`` (2,) m and the controller's
      :class:`StepResult` (``Osmc.last``); the monitor keeps the clipped
      time. A failure is a dict ``binding`` (``"error_tolerance"`` or
      ``"torque"``), ``t``, ``place`` (the end effector or joint),
      ``message``, as :func:`simulate`'s ``failure``.
    * ``judge(t, ee_error_norm, clipped, torque_unclipped, torque_min,
      torque_max) -> failure or None``: a whole trace (the arrays of
      :func:`simulate`'s result) from a fresh start, the failure with its
      row ``index``. Runs without the GIL.
    * ``reset()``, ``saturated_time``, ``error_tolerance``,
      ``torque_criterion``, ``period``.

    Raises :class:`ConfigError` for a bad configuration,
    :class:`ShapeError` / :class:`NonFiniteError` for bad arrays.
    """

    def __new__(cls, config: ConfigLike = None):
        return super().__new__(cls, **_config_args(config))


class PayloadSearch(_core.PayloadSearch):
    """Which payloads the DLCC search (Fig. 8) tries and in what order, the
    walk cooparm's own search makes, for a plant outside it: raised by
    ``dlcc.step`` from ``dlcc.start_payload`` until a trial fails (or
    ``dlcc.max_payload`` passes), then the interval between the last pass and
    the first failure narrowed to ``dlcc.refinement``, in whole grams.

    ``PayloadSearch(config=None, width=1)``: ``config`` as for
    :func:`simulate`; ``width`` payloads a round (a k-section; the answer does
    not depend on it, since verdicts past a round's first failure are
    discarded).

    * ``round() -> list of kg``: the payloads to try next, ascending; empty
      when ``done``.
    * ``report(passed) -> int``: the round's verdicts in its order (``True``:
      passed); returns how many count.
    * ``done``, ``last_pass`` (kg: the DLCC once done, ``None`` if nothing
      passed), ``first_fail`` (kg, ``None`` if everything passed).

    Raises :class:`ConfigError` for a bad configuration or width,
    :class:`ShapeError` for a verdict list of the wrong length.
    """

    def __new__(cls, config: ConfigLike = None, width: int = 1):
        return super().__new__(cls, width=width, **_config_args(config))


def default_config() -> Dict[str, Any]:
    """The default configuration (the paper's scenario) as a dict with exactly
    the keys of the CLI's TOML file (``cooparm config --print``)."""
    return json.loads(_core.default_config_json())


def config_to_toml(config: ConfigLike = None) -> str:
    """Validate a configuration (dict, TOML path or ``None``) and write it as
    the CLI's commented TOML. Raises :class:`ConfigError`."""
    return _core.config_toml(**_config_args(config))


def simulate(config: ConfigLike = None, controller: str = "osmc",
             payload: Optional[float] = None, timing: Optional[str] = None) -> Dict[str, Any]:
    """One closed-loop run of the paper's task, as ``cooparm simulate``.

    ``config``: ``None`` (default scenario), a dict with the CLI's TOML keys
    (only those that change; unknown keys raise :class:`ConfigError`) or a
    TOML file path. ``controller``: ``"osmc"`` or ``"sdre"``. ``payload``:
    kg (default ``payload.mass``). ``timing``: ``"continuous"`` or
    ``"sampled"`` (default: the configuration's first).

    Any robot the configuration describes runs (the Scout, or e.g.
    ``examples/two_pandas/config.toml``). Returns a dict of numpy arrays
    sampled at ``output.record_rate`` (N samples, n joints in the order of
    ``joint_names``, m end effectors in the order of ``end_effectors``; the
    Scout: 6 joints, 2 arms right then left): ``t`` (N,) s; ``q``, ``qd``,
    ``q_des``, ``qd_des`` (N, n) rad, rad/s; ``torque`` (applied, clipped),
    ``torque_unclipped``, ``torque_min``, ``torque_max`` (N, n) N m;
    ``clipped`` (N, n) bool; ``s`` (N, n) sliding variables;
    ``ee_position``, ``ee_desired``, ``ee_error``, ``load_force`` (N, m, 3)
    m, N; ``ee_error_norm`` (N, m) m (E(t), eq 59); ``load_share`` (N, m) %;
    ``internal_force`` (N,) N (see :func:`internal_force`);
    and the summary ``failure`` (None or dict), ``max_error``, ``rms_error``,
    ``peak_torque``, ``peak_command``, ``saturated_time``, ``first_clip``,
    ``mean_load_share``, ``simulated_time``, ``controller``, ``timing``,
    ``design`` (the configuration's ``controller.design``, ``"continuous"``
    or ``"discrete"``), ``payload``, ``joint_names``, ``end_effectors``.

    Releases the GIL: several runs can go in parallel threads.
    """
    return _core.simulate(controller=controller, payload=payload, timing_name=timing,
                          **_config_args(config))


def dlcc(config: ConfigLike = None, record: bool = False) -> List[Dict[str, Any]]:
    """The DLCC search (Fig. 8) for every configured controller and timing.

    Returns one dict per (controller, timing): ``controller``, ``timing``,
    ``design`` (``controller.design``), ``dlcc`` (kg, or None), ``reached_max``, ``failure`` (what bound the first
    failing trial), ``trials`` (list of dicts: ``payload``, ``passed``,
    ``binding``, ``time``, ``joint``, ``max_error``, ...), and with
    ``record=True`` ``last_pass`` / ``first_fail``: the time series of those
    trials (as :func:`simulate`). Releases the GIL.
    """
    out = _core.dlcc(record=record, **_config_args(config))
    for r in out:
        r["trials"] = json.loads(r.pop("trials_json"))
    return out


def physical_limit(config: ConfigLike = None) -> Dict[str, Any]:
    """The largest payload the motors can hold on the path at all (kg), with
    the time, joint and torque that bind: ``payload``, ``t``, ``joint``,
    ``torque``, for any robot the configuration describes."""
    return _core.physical_limit(**_config_args(config))


def _flatten(value: Any, prefix: str, out: Dict[str, Any]) -> None:
    if isinstance(value, dict):
        if set(value) == {"x", "y", "z"}:
            out[prefix] = [value["x"], value["y"], value["z"]]
        elif set(value) == {"sec", "nsec"}:
            out[prefix] = value["sec"] + 1e-9 * value["nsec"]
        else:
            for k, v in value.items():
                _flatten(v, f"{prefix}.{k}" if prefix else k, out)
    elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
        keys = list(value[0])
        for k in keys:
            out[f"{prefix}.{k}" if prefix else k] = [v.get(k) for v in value]
    else:
        out[prefix] = value


def _as_array(values: List[Any]) -> np.ndarray:
    try:
        return np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError):
        return np.asarray(values, dtype=object)


def read_mcap(path: Union[str, "os.PathLike[str]"]) -> Dict[str, Dict[str, np.ndarray]]:
    """Load a cooparm MCAP recording into arrays (CRCs validated).

    Returns ``{topic: {field: array}}``: per topic ``log_time`` (int64 ns)
    and ``t`` (s), then every field of the JSON messages, nested keys joined
    with ``.`` (e.g. ``right.position`` (N, 3) on ``/end_effector``,
    ``applied`` (N, 6) on ``/torque``, ``joints.position`` (N, 6) on
    ``/joint_states``). Needs the ``mcap`` package.

    Raises :class:`RecordingNotFoundError` (also :class:`FileNotFoundError`)
    for a missing file and :class:`RecordingError` for one that cannot be
    read, is truncated or corrupt (mcap's own errors, CRC mismatches,
    invalid JSON).
    """
    from mcap.exceptions import McapError
    from mcap.reader import make_reader

    name = os.fspath(path)
    rows: Dict[str, List[Dict[str, Any]]] = {}
    times: Dict[str, List[int]] = {}
    try:
        with open(path, "rb") as f:
            reader = make_reader(f, validate_crcs=True)
            for _schema, channel, message in reader.iter_messages(log_time_order=True):
                if channel.message_encoding != "json":
                    raise RecordingError(
                        f"{name}: channel {channel.topic} has encoding "
                        f"{channel.message_encoding!r}, expected json"
                    )
                flat: Dict[str, Any] = {}
                try:
                    _flatten(json.loads(message.data), "", flat)
                except ValueError as e:
                    raise RecordingError(
                        f"{name}: a message on {channel.topic} is not valid JSON ({e})"
                    ) from e
                rows.setdefault(channel.topic, []).append(flat)
                times.setdefault(channel.topic, []).append(message.log_time)
    except FileNotFoundError as e:
        raise RecordingNotFoundError(e.errno, f"no MCAP recording at {name}", name) from e
    except McapError as e:
        raise RecordingError(
            f"{name} is not a complete MCAP recording ({type(e).__name__}: {e}); "
            "a run that was killed leaves a truncated file"
        ) from e
    except (OSError, EOFError) as e:
        if isinstance(e, CooparmError):
            raise
        raise RecordingError(f"{name} cannot be read: {e}") from e
    out: Dict[str, Dict[str, np.ndarray]] = {}
    for topic, msgs in rows.items():
        log_time = np.asarray(times[topic], dtype=np.int64)
        d: Dict[str, np.ndarray] = {"log_time": log_time, "t": log_time * 1e-9}
        keys: List[str] = []
        for m in msgs:
            keys.extend(k for k in m if k not in keys)
        for k in keys:
            d[k] = _as_array([m.get(k) for m in msgs])
        out[topic] = d
    return out
