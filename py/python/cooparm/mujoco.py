"""cooparm.mujoco: a second, independent plant for cooparm's controllers.

MuJoCo (PyPI ``mujoco``; ``pip install "./py[mujoco]"``) runs the closed loop
in place of cooparm's own rigid-body plant. The model is built from the
robot's URDF and the configuration:

* the arms from the URDF as MuJoCo imports it (its own mass matrix, bias
  forces and kinematics), with the configured plant deviations of
  ``[uncertainty]`` applied as cooparm's plant applies them: every link's
  mass times ``1 + mass``, rotational inertia times ``1 + inertia`` (centres
  of mass unchanged), friction coefficients times ``1 + friction``, the
  payload mass times ``1 + payload``;
* friction of eq (41) as MuJoCo joints have it (``friction="native"``):
  ``damping`` = the viscous coefficient (exact) and ``frictionloss`` = the
  dynamic (Coulomb) level, a dry-friction constraint that sticks below that
  torque. MuJoCo has no Stribeck term: the excess ``(b_s - b_d)
  exp(-|q_dot| / eps)`` of the breakaway level is missing (0.006 N m on the
  Scout, 0.6 % of stall torque), and cooparm's plant smooths the sign
  (``tanh(q_dot / 0.01)``) where MuJoCo sticks. ``friction="eq41"`` leaves
  ``frictionloss`` out and applies the non-linear part of eq (41) with
  cooparm's plant smoothing as a joint force each MuJoCo step, the law of
  cooparm's plant exactly (held over the step);
* the payload as a free body with the configured mass and inertia (a point
  load gets the inertia of a uniform sphere of radius
  :data:`POINT_LOAD_RADIUS`, since a free body needs one; no torque acts on
  its rotation, so it changes nothing else), held by the grippers:
  ``attachment="rigid"`` or ``"closed_chain"`` (the same MuJoCo model: in
  MuJoCo a held payload always closes the chain, where cooparm's ``rigid``
  plant imposes the distribution's forces on free arms and its
  ``closed_chain`` plant holds them as MuJoCo does): one MuJoCo ``connect`` equality per gripper at its
  grip offset (the weld constraint without its orientation part: a 3-DOF arm
  cannot hold an orientation, and two full welds would leave the 6 joints
  and the payload's 6 degrees of freedom with 12 constraints, no motion);
  ``attachment="ropes"``: the paper's basket, a body that translates and
  does not rotate (as cooparm's rope plant), a spatial tendon from each
  gripper to its tie point on the payload (``payload.rope_attachments``,
  offsets from the point the gripper would hold) with an upper length limit
  (``payload.rope_length``), the payload hanging at rest below the grippers;
  the
  controller is then fed the rope forces at the grippers at each control
  instant (``feed_grip_forces``), since its modelled split of eqs (40)-(46)
  describes a rigid grasp, not a hanging load;
  ``attachment="none"``: no payload body (the arms alone). The attachment
  and the ropes default to the configuration's ``[payload]`` keys;
  ``"halved"`` is a split the arms' plant imposes, which a payload body
  cannot, so it is refused here;
* one torque actuator per joint, its command clipped to the eq-52 envelope
  at the joint speed of each MuJoCo step (the URDF's fixed ``effort`` range,
  which MuJoCo would apply as ``actuatorfrcrange``, and its joint limits are
  removed: cooparm's plant has neither);
* contacts disabled (cooparm's plant has none); MuJoCo's ``implicitfast``
  integrator (``integrator=``: also ``"rk4"``, cooparm's own plant
  integrator, about 3 times slower) at ``simulation.plant_step`` unless
  told otherwise (``timestep=``).

The controller (:class:`cooparm.Osmc` or :class:`cooparm.Sdre`) runs at
``simulation.control_rate`` with a zero-order hold; :func:`dlcc` judges its
trials with :class:`cooparm.TrialMonitor`, the predicate of cooparm's own
search (``dlcc.error_tolerance`` on E(t) of eq (59) at every control
instant, and ``dlcc.torque_criterion``).
"""

from __future__ import annotations

import json
import math
import re
import time
from typing import Any, Dict, List, Optional, Sequence

import numpy as np

try:
    import mujoco as _mj
except ImportError as e:  # pragma: no cover - exercised without the extra
    raise ImportError(
        'cooparm.mujoco needs the MuJoCo Python package: pip install "./py[mujoco]" '
        "(or pip install mujoco)"
    ) from e

from . import (ConfigLike, InvalidInputError, Osmc, PayloadSearch, Sdre, SimulationError,
               TrialMonitor, _core)

__all__ = [
    "ATTACHMENTS", "FRICTION_MODELS", "INTEGRATORS", "POINT_LOAD_RADIUS",
    "Plant", "simulate", "dlcc",
]

#: How the grippers hold the payload.
ATTACHMENTS = ("rigid", "closed_chain", "ropes", "none")
#: How eq (41) is put into MuJoCo (see the module docstring).
FRICTION_MODELS = ("native", "eq41")
#: Radius (m) of the uniform sphere whose inertia a point load gets.
POINT_LOAD_RADIUS = 0.01
# The mass (kg) of the rigidly held payload body at a payload of 0 kg.
MASSLESS_PAYLOAD = 1e-6

_ARM_NAMES = ("right", "left")
#: MuJoCo's integrators by name.
INTEGRATORS = ("implicitfast", "rk4", "euler", "implicit")
# Constraint types as ints (comparing an array with MuJoCo's enum objects
# falls back to slow element-wise Python comparisons).
_EQUALITY = int(_mj.mjtConstraint.mjCNSTR_EQUALITY)
_TENDON_LIMIT = int(_mj.mjtConstraint.mjCNSTR_LIMIT_TENDON)


def _controller(kind: str, config: ConfigLike, payload: Optional[float]):
    if kind == "osmc":
        return Osmc(config, payload=payload)
    if kind == "sdre":
        return Sdre(config, payload=payload)
    raise InvalidInputError(f"unknown controller '{kind}': pass 'osmc' or 'sdre'")


def _choice(name: str, value: str, allowed: Sequence[str]) -> str:
    if value not in allowed:
        raise InvalidInputError(
            f"unknown {name} '{value}': pass one of {', '.join(repr(a) for a in allowed)}")
    return value


def _spec_from_urdf(urdf: str) -> "_mj.MjSpec":
    """The URDF as an MjSpec, keeping every link as a body (the end effectors
    are massless links on fixed joints, which MuJoCo would otherwise fuse)."""
    extension = ('<mujoco><compiler fusestatic="false" discardvisual="true" '
                 'balanceinertia="false"/></mujoco>')
    text, n = re.subn(r"(<robot\b[^>]*>)", lambda m: m.group(1) + extension, urdf, count=1)
    if n != 1:
        raise InvalidInputError("the URDF has no <robot> element")
    return _mj.MjSpec.from_string(text)


def _hanging_offset(reach: np.ndarray, length: float, gravity: np.ndarray) -> np.ndarray:
    """Where a payload hangs at rest on two inextensible ropes of ``length``,
    as an offset from the centre the grippers hold: rope ``i`` runs from its
    gripper to a tie point ``reach[i]`` away from it (``grip offset - tie
    point``, both from the payload's centre), so the payload's centre lies at
    ``length`` from ``centre + reach[i]`` for both ropes, at the lowest such
    point along gravity."""
    down = gravity / np.linalg.norm(gravity)
    d = reach[1] - reach[0]
    dist = float(np.linalg.norm(d))
    if dist <= 1e-12 * length:
        return reach[0] + down * length
    e = d / dist
    x = 0.5 * dist
    h2 = length ** 2 - x ** 2
    side = down - e * float(e @ down)
    if not (math.isfinite(length) and h2 > 0.0) or np.linalg.norm(side) <= 1e-9:
        raise InvalidInputError(
            f"rope_length must be longer than half the distance between the ropes' ends "
            f"({x:.4f} m), got {length}")
    return reach[0] + e * x + side / np.linalg.norm(side) * math.sqrt(h2)


class Plant:
    """The MuJoCo model of a controller's robot carrying ``payload`` kg.

    ``controller``: a :class:`cooparm.Osmc` or :class:`cooparm.Sdre` (its
    configuration gives the robot, the deviations, the payload's inertia, the
    grip offsets and the plant step). Attributes: ``model``, ``data``
    (MuJoCo's), ``mjcf`` (the model as MJCF text), ``payload_mass`` (kg, the
    deviation applied), ``attachment``.
    """

    def __init__(self, controller, payload: float, attachment: Optional[str] = None,
                 rope_length: Optional[float] = None, friction: str = "native",
                 timestep: Optional[float] = None, deviations: bool = True,
                 integrator: str = "implicitfast"):
        cfg = json.loads(controller.config_json)
        if attachment is None:
            attachment = cfg["payload"]["attachment"]
        self.attachment = _choice("attachment", attachment, ATTACHMENTS)
        if rope_length is None:
            rope_length = cfg["payload"]["rope_length"]
        _choice("integrator", integrator, INTEGRATORS)
        self.friction = _choice("friction", friction, FRICTION_MODELS)
        if not (math.isfinite(payload) and payload >= 0.0):
            raise InvalidInputError(f"payload must be a mass in kg >= 0 (got {payload})")
        robot = controller.robot
        self.robot = robot
        self.config = cfg
        dev = cfg["uncertainty"] if deviations else {k: 0.0 for k in cfg["uncertainty"]}
        self.payload_mass = payload * (1.0 + dev["payload"])
        h = cfg["simulation"]["plant_step"] if timestep is None else float(timestep)
        if not (math.isfinite(h) and h > 0.0):
            raise InvalidInputError(f"timestep must be > 0 s (got {h})")
        spec = _spec_from_urdf(controller.urdf)
        spec.modelname = "cooparm_mujoco_plant"
        spec.option.timestep = h
        spec.option.integrator = getattr(_mj.mjtIntegrator, "mjINT_" + integrator.upper())
        spec.option.gravity = np.asarray(robot.gravity_vector, dtype=float)
        spec.option.disableflags |= int(_mj.mjtDisableBit.mjDSBL_CONTACT)
        # Plant deviations of the links (cooparm's PerturbedPlant).
        for body in spec.bodies:
            if body.name in ("world", "payload"):
                continue
            body.mass = body.mass * (1.0 + dev["mass"])
            if body.explicitinertial:
                full = np.asarray(body.fullinertia, dtype=float)
                if np.all(np.isfinite(full)):
                    body.fullinertia = full * (1.0 + dev["inertia"])
                else:
                    body.inertia = np.asarray(body.inertia, dtype=float) * (1.0 + dev["inertia"])
        # Friction of eq (41) and the motors of eq (52).
        bv, bd, bs, eps = (np.asarray(a, dtype=float) for a in robot.friction_parameters)
        scale = 1.0 + dev["friction"]
        self._friction = (bv * scale, bd * scale, bs * scale, eps)
        names = list(robot.joint_names)
        for k, name in enumerate(names):
            j = spec.joint(name)
            if j is None:
                raise InvalidInputError(f"joint {name} of the model is not in MuJoCo's import")
            j.damping = [float(bv[k] * scale), 0.0, 0.0]  # linear coefficient only
            j.frictionloss = float(bd[k] * scale) if self.friction == "native" else 0.0
            j.limited = _mj.mjtLimited.mjLIMITED_FALSE
            j.actfrclimited = _mj.mjtLimited.mjLIMITED_FALSE
            a = spec.add_actuator(name=f"{name}_motor", target=name,
                                  trntype=_mj.mjtTrn.mjTRN_JOINT)
            a.set_to_motor()
            a.ctrllimited = _mj.mjtLimited.mjLIMITED_FALSE
            a.forcelimited = _mj.mjtLimited.mjLIMITED_FALSE
        stall, no_load = (np.asarray(a, dtype=float) for a in robot.motor_envelope)
        self._stall = stall
        self._slope = stall / no_load
        # The payload.
        ees = list(robot.end_effectors)
        grips = np.asarray(cfg["path"]["grip_offsets"], dtype=float)
        ref0 = controller.reference(0.0)
        self.reference0 = ref0
        self._grips = grips
        self.rope_length = float(rope_length)
        self._payload_start = np.asarray(ref0["object_position"], dtype=float).copy()
        # A rigid grasp closes the chain even with nothing to carry: cooparm's
        # rigid plant transmits the commanded internal force at 0 kg too, so
        # the payload body stays, with a mass too small to matter.
        self._held = self.attachment in ("rigid", "closed_chain")
        self._has_payload = self._held or (
            self.attachment == "ropes" and self.payload_mass > 0.0)
        if self._has_payload:
            m = max(self.payload_mass, MASSLESS_PAYLOAD)
            inertia = np.asarray(cfg["payload"]["inertia"], dtype=float)
            if not np.any(inertia):
                inertia = np.eye(3) * 0.4 * m * POINT_LOAD_RADIUS ** 2
            ties = grips + np.asarray(cfg["payload"]["rope_attachments"], dtype=float)
            if self.attachment == "ropes":
                self._payload_start = self._payload_start + _hanging_offset(
                    grips - ties, float(rope_length), np.asarray(robot.gravity_vector, float))
            body = spec.worldbody.add_body(name="payload", pos=self._payload_start)
            if self._held:
                body.add_freejoint(name="payload_free")
            else:
                # The ropes' payload translates and does not rotate, as
                # cooparm's rope plant (three slides from its rest point).
                for k, axis in enumerate(np.eye(3)):
                    body.add_joint(name=f"payload_slide_{'xyz'[k]}",
                                   type=_mj.mjtJoint.mjJNT_SLIDE, axis=axis)
            body.explicitinertial = True
            body.mass = m
            body.fullinertia = [inertia[0, 0], inertia[1, 1], inertia[2, 2],
                                inertia[0, 1], inertia[0, 2], inertia[1, 2]]
            body.ipos = [0.0, 0.0, 0.0]
            body.iquat = [1.0, 0.0, 0.0, 0.0]
            body.add_site(name="payload_centre", pos=[0.0, 0.0, 0.0])
            stiff = [2.0 * h, 1.0]
            hard = [0.99, 0.999, 0.001, 0.5, 2.0]
            for e, ee in enumerate(ees):
                site = spec.body(ee).add_site(name=f"grip_{_ARM_NAMES[e]}")
                if self._held:
                    # The grip point on the payload (its offset from the
                    # centre) held at the gripper's point: site to site, so no
                    # anchor is computed from the model's reference pose.
                    body.add_site(name=f"payload_{_ARM_NAMES[e]}", pos=grips[e])
                    eq = spec.add_equality(name=f"grip_{_ARM_NAMES[e]}",
                                           type=_mj.mjtEq.mjEQ_CONNECT,
                                           objtype=_mj.mjtObj.mjOBJ_SITE,
                                           name1=f"payload_{_ARM_NAMES[e]}", name2=site.name)
                    eq.solref = stiff
                    eq.solimp = hard
                else:
                    t = spec.add_tendon(name=f"rope_{_ARM_NAMES[e]}",
                                        limited=_mj.mjtLimited.mjLIMITED_TRUE,
                                        range=[0.0, rope_length])
                    t.solref_limit = stiff
                    t.solimp_limit = hard
                    body.add_site(name=f"tie_{_ARM_NAMES[e]}", pos=ties[e])
                    t.wrap_site(site.name)
                    t.wrap_site(f"tie_{_ARM_NAMES[e]}")
        self.spec = spec
        self.model = spec.compile()
        self.data = _mj.MjData(self.model)
        self.mjcf = spec.to_xml()
        m = self.model
        self.qadr = np.array([m.jnt_qposadr[m.joint(n).id] for n in names])
        self.dadr = np.array([m.jnt_dofadr[m.joint(n).id] for n in names])
        self.ee_ids = np.array([m.body(n).id for n in ees])
        self.actuator_ids = np.array([m.actuator(f"{n}_motor").id for n in names])
        self._payload_id = m.body("payload").id if self._has_payload else -1
        self._constraint_ids = []
        if self._has_payload and self._held:
            self._constraint_ids = [m.equality(f"grip_{a}").id for a in _ARM_NAMES[:len(ees)]]
        elif self._has_payload:
            self._constraint_ids = [m.tendon(f"rope_{a}").id for a in _ARM_NAMES[:len(ees)]]
            self._tie_ids = [m.site(f"tie_{a}").id for a in _ARM_NAMES[:len(ees)]]
            self._grip_site_ids = [m.site(f"grip_{a}").id for a in _ARM_NAMES[:len(ees)]]
        self._sign_smoothing = _core.PLANT_SIGN_SMOOTHING
        # Views of the joints' entries (slices when contiguous, as on the
        # Scout: a view costs less per step than an index array).
        self._dofs = _index(self.dadr)
        self._actuators = _index(self.actuator_ids)
        self._neg_stall = -self._stall
        self._lo = np.empty(len(names))
        self._hi = np.empty(len(names))

    # -- state -------------------------------------------------------------
    def reset(self, q, qd) -> None:
        """Puts the arms at ``(q, qd)`` and the payload at its start, at rest."""
        m, d = self.model, self.data
        _mj.mj_resetData(m, d)
        d.qpos[self.qadr] = q
        d.qvel[self.dadr] = qd
        if self._has_payload and self._held:
            adr = m.jnt_qposadr[m.body_jntadr[self._payload_id]]
            d.qpos[adr:adr + 3] = self._payload_start
            d.qpos[adr + 3:adr + 7] = [1.0, 0.0, 0.0, 0.0]
        _mj.mj_forward(m, d)

    def set_joints(self, q, qd) -> None:
        """Sets the joint state and evaluates the model there (``mj_forward``)."""
        self.data.qpos[self.qadr] = q
        self.data.qvel[self.dadr] = qd
        _mj.mj_forward(self.model, self.data)

    @property
    def q(self) -> np.ndarray:
        return self.data.qpos[self.qadr]

    @property
    def qd(self) -> np.ndarray:
        return self.data.qvel[self.dadr]

    def mass_matrix(self) -> np.ndarray:
        """The joints' block of MuJoCo's mass matrix at the current state."""
        full = np.zeros((self.model.nv, self.model.nv))
        _mj.mj_fullM(self.model, self.data, full)
        return full[np.ix_(self.dadr, self.dadr)]

    def bias(self) -> np.ndarray:
        """MuJoCo's bias forces ``C(q, qd) qd + G(q)`` on the joints."""
        return self.data.qfrc_bias[self.dadr].copy()

    def ee_positions(self) -> np.ndarray:
        """End-effector positions (arms, 3), world frame."""
        return self.data.xpos[self.ee_ids].copy()

    def payload_pose(self) -> np.ndarray:
        """The payload's position (3,) and orientation quaternion (4,, w first)
        as one (7,) array; NaN without a payload."""
        if not self._has_payload:
            return np.full(7, np.nan)
        return np.concatenate([self.data.xpos[self._payload_id],
                               self.data.xquat[self._payload_id]])

    def grip_forces(self) -> np.ndarray:
        """Force the payload exerts on each gripper (arms, 3) N, world axes,
        from MuJoCo's constraint forces of the latest evaluation."""
        m, d = self.model, self.data
        out = np.zeros((len(self.ee_ids), 3))
        if not self._has_payload:
            return out
        nefc = d.nefc
        types, ids, force = d.efc_type[:nefc], d.efc_id[:nefc], d.efc_force[:nefc]
        if self._held:
            for e, eq in enumerate(self._constraint_ids):
                rows = np.flatnonzero((types == _EQUALITY) & (ids == eq))
                # connect(payload, gripper): the row force acts on the payload
                # (body 1) and its opposite on the gripper (body 2).
                out[e] = -force[rows[:3]]
        else:
            for e, ten in enumerate(self._constraint_ids):
                rows = np.flatnonzero((types == _TENDON_LIMIT) & (ids == ten))
                tension = float(force[rows].sum()) if rows.size else 0.0
                arm = d.site_xpos[self._tie_ids[e]] - d.site_xpos[self._grip_site_ids[e]]
                out[e] = tension * arm / np.linalg.norm(arm)
        return out

    def rope_tensions(self) -> np.ndarray:
        """Tension of each rope (N) of ``attachment="ropes"``."""
        if self.attachment != "ropes" or not self._has_payload:
            raise InvalidInputError("rope_tensions needs attachment='ropes' and a payload")
        return np.linalg.norm(self.grip_forces(), axis=1)

    # -- actuation ---------------------------------------------------------
    def envelope(self, qd) -> tuple:
        """The eq-52 limits ``(tau_min, tau_max)`` at joint speeds ``qd``."""
        return -self._stall - self._slope * qd, self._stall - self._slope * qd

    def apply(self, tau) -> None:
        """Sets the actuators to ``tau`` clipped to eq (52) at the current
        speeds, and the eq-41 joint force of ``friction="eq41"``."""
        d = self.data
        qd = d.qvel[self._dofs]
        sq = self._slope * qd
        np.subtract(self._stall, sq, out=self._hi)
        np.subtract(self._neg_stall, sq, out=self._lo)
        d.ctrl[self._actuators] = np.minimum(np.maximum(tau, self._lo), self._hi)
        if self.friction == "eq41":
            _bv, bd, bs, eps = self._friction
            level = bd + (bs - bd) * np.exp(-np.abs(qd) / eps)
            d.qfrc_applied[self._dofs] = -np.tanh(qd / self._sign_smoothing) * level

    def hold(self, tau, steps: int) -> None:
        """``steps`` MuJoCo steps under the held command ``tau``."""
        m, d = self.model, self.data
        for _ in range(steps):
            self.apply(tau)
            _mj.mj_step(m, d)


def _index(index: np.ndarray):
    """``index`` as a slice when its entries are consecutive (a slice reads a
    view, cheaper per step than an index array), else as it is."""
    if len(index) and np.array_equal(index, np.arange(index[0], index[0] + len(index))):
        return slice(int(index[0]), int(index[0]) + len(index))
    return index


def _failure(binding: str, t: float, place: str, message: str) -> Dict[str, Any]:
    return {"binding": binding, "t": t, "place": place, "message": message}


def _feeds(plant: Plant, feed_grip_forces: Optional[bool]) -> bool:
    """Whether the controller gets the measured grip forces: by default on
    ropes (the controllers' model split cannot describe a hanging load;
    without a payload body the measured forces are zero)."""
    if feed_grip_forces is None:
        return plant.attachment == "ropes"
    return bool(feed_grip_forces)


def _run(plant: Plant, ctrl, record: bool, monitor: Optional[TrialMonitor],
         feed: bool = False) -> Dict[str, Any]:
    """The closed loop with a zero-order hold and the bookkeeping of
    cooparm's simulator; with a ``monitor`` (the DLCC trial predicate) the
    run ends at the trial's first failure. ``feed``: the controller gets
    the forces MuJoCo's grasp puts on the grippers at each control instant
    (as a wrist force sensor would read them, the held command applied)."""
    cfg = plant.config
    sim = cfg["simulation"]
    rate = sim["control_rate"]
    h = plant.model.opt.timestep
    period = 1.0 / rate
    per = period / h
    if abs(per - round(per)) > 1e-6 or round(per) < 1:
        raise InvalidInputError(
            f"simulation.control_rate = {rate} Hz needs a whole number of MuJoCo steps "
            f"({h} s) per period")
    sub = int(round(per))
    duration = ctrl.duration + sim["extra_time"]
    periods = int(round(duration / period))
    record_rate = cfg["output"]["record_rate"]
    names = list(plant.robot.joint_names)
    ees = list(plant.robot.end_effectors)
    arms = len(ees)

    ctrl.reset()
    if monitor is not None:
        monitor.reset()
    r0 = plant.reference0
    plant.reset(r0["q"], r0["qd"])
    rows: Dict[str, List[Any]] = {k: [] for k in (
        "t", "q", "qd", "q_des", "qd_des", "torque", "torque_unclipped", "torque_min",
        "torque_max", "clipped", "s", "ee_position", "ee_desired", "ee_error",
        "ee_error_norm", "load_share", "load_force", "grip_force", "payload_pose")}
    max_error = np.zeros(arms)
    max_error_time = 0.0
    sq_error = np.zeros(arms)
    share_sum = np.zeros(arms)
    peak_torque = np.zeros(len(names))
    peak_command = np.zeros(len(names))
    saturated_time = 0.0
    first_clip = None
    simulated_time = 0.0
    samples = 0
    next_record = 0.0
    failure = None
    t_ctrl = 0.0
    t_mj = 0.0
    mujoco_steps = 0
    wall0 = time.perf_counter()
    m, d = plant.model, plant.data
    for k in range(periods + 1):
        t = k * period
        q = plant.q.copy()
        qd = plant.qd.copy()
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(qd))):
            failure = _failure("numerical", t, "", f"the MuJoCo state diverged at t = {t:.3f} s")
            break
        grip = None
        if feed:
            c0 = time.perf_counter()
            _mj.mj_forward(m, d)
            grip = plant.grip_forces()
            t_mj += time.perf_counter() - c0
        c0 = time.perf_counter()
        try:
            tau = ctrl.step(t, q, qd, grip_forces=grip)
        except SimulationError as e:
            if monitor is None:
                raise
            failure = _failure("numerical", float("nan"), "", str(e))
            break
        c1 = time.perf_counter()
        t_ctrl += c1 - c0
        last = ctrl.last
        plant.apply(tau)
        _mj.mj_forward(m, d)
        t_mj += time.perf_counter() - c1
        ee = plant.ee_positions()
        desired = last.ee_desired
        err = ee - desired
        enorm = np.linalg.norm(err, axis=1)
        samples += 1
        shares = last.load_share
        for e in range(arms):
            if enorm[e] > max_error[e]:
                max_error[e] = enorm[e]
                if enorm[e] >= max_error[1 - e]:
                    max_error_time = t
        sq_error += enorm ** 2
        share_sum += shares
        applied = last.torque
        unclipped = last.torque_unclipped
        peak_torque = np.maximum(peak_torque, np.abs(applied))
        peak_command = np.maximum(peak_command, np.abs(unclipped))
        mask = last.clipped_mask
        if mask:
            saturated_time += period
            if first_clip is None:
                first_clip = (t, (mask & -mask).bit_length() - 1)
        simulated_time = t
        if record and t + 1e-12 >= next_record:
            next_record += 1.0 / record_rate
            for key, value in (
                    ("t", t), ("q", q), ("qd", qd), ("q_des", last.q_des),
                    ("qd_des", last.qd_des), ("torque", applied),
                    ("torque_unclipped", unclipped), ("torque_min", last.torque_min),
                    ("torque_max", last.torque_max), ("clipped", last.clipped),
                    ("s", last.s), ("ee_position", ee), ("ee_desired", desired),
                    ("ee_error", err), ("ee_error_norm", enorm), ("load_share", shares),
                    ("load_force", last.load_force), ("grip_force", plant.grip_forces()),
                    ("payload_pose", plant.payload_pose())):
                rows[key].append(value)
        if monitor is not None:
            failure = monitor.observe(enorm, last)
            if failure is not None:
                break
        if k == periods:
            break
        c2 = time.perf_counter()
        plant.hold(tau, sub)
        mujoco_steps += sub
        t_mj += time.perf_counter() - c2
    wall = time.perf_counter() - wall0
    n = max(samples, 1)
    out: Dict[str, Any] = {}
    shapes = {"t": (0,), "ee_position": (0, arms, 3), "ee_desired": (0, arms, 3),
              "ee_error": (0, arms, 3), "load_force": (0, arms, 3), "grip_force": (0, arms, 3),
              "ee_error_norm": (0, arms), "load_share": (0, arms), "payload_pose": (0, 7)}
    for key, values in rows.items():
        if values:
            out[key] = np.asarray(values, dtype=bool if key == "clipped" else float)
        else:
            out[key] = np.zeros(shapes.get(key, (0, len(names))),
                                dtype=bool if key == "clipped" else float)
    out["payload_position"] = out["payload_pose"][:, :3]
    out["payload_quat"] = out.pop("payload_pose")[:, 3:]
    out["internal_force"] = _core.internal_force(out["grip_force"], out["ee_position"])
    out.update({
        "failure": failure,
        "max_error": max_error.tolist(),
        "max_error_time": max_error_time,
        "rms_error": np.sqrt(sq_error / n).tolist(),
        "peak_torque": peak_torque.tolist(),
        "peak_command": peak_command.tolist(),
        "saturated_time": saturated_time,
        "first_clip": first_clip,
        "mean_load_share": (share_sum / n).tolist(),
        "simulated_time": simulated_time,
        "controller": ctrl.name,
        "timing": "sampled",
        "joint_names": names,
        "end_effectors": ees,
        "plant": "mujoco",
        "attachment": plant.attachment,
        "friction": plant.friction,
        "feed_grip_forces": feed,
        "cost": {
            "wall_s": wall,
            "controller_s": t_ctrl,
            "mujoco_s": t_mj,
            "control_steps": samples,
            "mujoco_steps": mujoco_steps,
            "controller_us_per_step": 1e6 * t_ctrl / n,
            "mujoco_us_per_control_period": 1e6 * t_mj / n,
            "mujoco_us_per_step": 1e6 * t_mj / max(mujoco_steps, 1),
        },
    })
    return out


def simulate(config: ConfigLike = None, controller: str = "osmc",
             payload: Optional[float] = None, attachment: Optional[str] = None,
             rope_length: Optional[float] = None, friction: str = "native",
             timestep: Optional[float] = None, out: Optional[str] = None,
             integrator: str = "implicitfast", stop: bool = False,
             feed_grip_forces: Optional[bool] = None) -> Dict[str, Any]:
    """One closed-loop run of the configured task in MuJoCo (sampled timing:
    the controller at ``simulation.control_rate`` with a zero-order hold).

    Same arguments and result fields as :func:`cooparm.simulate` (``timing``
    is always ``"sampled"``), plus ``attachment`` (``"rigid"``, ``"closed_chain"``, ``"ropes"``,
    ``"none"``; default ``payload.attachment``), ``rope_length`` (m; default
    ``payload.rope_length``), ``friction`` (``"native"``,
    ``"eq41"``), ``timestep`` (MuJoCo's step, s; default
    ``simulation.plant_step``), ``integrator`` (see :data:`INTEGRATORS`)
    and ``out`` (an MCAP file to write: the channels of ``cooparm
    simulate`` plus ``/payload`` and ``/grip_force``). ``stop=True`` ends
    the run at the first failure of the DLCC trial predicate, as a trial of
    :func:`dlcc` (``failure`` says why; a failing control law is such a
    failure instead of a :class:`cooparm.SimulationError`).
    ``feed_grip_forces``: the controller gets the forces MuJoCo's grasp
    puts on the grippers at each control instant (``step(...,
    grip_forces=)``: its load feed-forward compensates them instead of the
    modelled split); default: on ropes only.
    Extra fields: ``grip_force`` (N, 2, 3) the force MuJoCo's constraints
    put on each gripper, ``internal_force`` (N,), ``payload_position`` (N,
    3), ``payload_quat`` (N, 4), ``mjcf`` (the model), ``cost`` (wall time
    split between the controller and MuJoCo).
    """
    ctrl = _controller(controller, config, payload)
    plant = Plant(ctrl, ctrl.payload, attachment, rope_length, friction, timestep,
                  integrator=integrator)
    result = _run(plant, ctrl, record=True, monitor=TrialMonitor(config) if stop else None,
                  feed=_feeds(plant, feed_grip_forces))
    result["payload"] = ctrl.payload
    result["mjcf"] = plant.mjcf
    if out is not None:
        write_mcap(out, result, ctrl, plant)
    return result


def _vector_schema(description: str, keys: str = "xyz") -> Dict[str, Any]:
    return {"type": "object", "description": description,
            "properties": {k: {"type": ["number", "null"]} for k in keys},
            "required": list(keys)}


_TIMESTAMP_SCHEMA = {
    "type": "object", "title": "time", "description": "Simulation time",
    "properties": {"sec": {"type": "integer", "minimum": 0},
                   "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999}},
    "required": ["sec", "nsec"],
}

_PAYLOAD_SCHEMA = {
    "title": "cooparm.PayloadPose", "type": "object",
    "description": "The payload body's pose in MuJoCo (null without a payload)",
    "properties": {
        "timestamp": _TIMESTAMP_SCHEMA,
        "position": _vector_schema("centre of mass, world (m)"),
        "orientation": _vector_schema("orientation quaternion, world", "wxyz"),
    },
    "required": ["timestamp", "position", "orientation"],
}


def _grip_schema(arms: int) -> Dict[str, Any]:
    gripper = {"type": "object", "properties": {
        "force": _vector_schema("force the payload exerts on the gripper, world (N)"),
        "magnitude": {"type": "number", "description": "N"}},
        "required": ["force", "magnitude"]}
    props: Dict[str, Any] = {"timestamp": _TIMESTAMP_SCHEMA}
    props.update({name: gripper for name in _ARM_NAMES[:arms]})
    props["internal_force"] = {"type": "number",
                               "description": "squeeze force between the grippers (N)"}
    return {"title": "cooparm.GripForces", "type": "object",
            "description": "Constraint forces of MuJoCo's grasp at each gripper",
            "properties": props, "required": list(props)}


def write_mcap(path: str, result: Dict[str, Any], ctrl, plant: Plant) -> str:
    """Writes ``result`` of :func:`simulate` as cooparm's MCAP recording
    (same channels and schemas as ``cooparm simulate``), plus ``/payload``
    (the payload's pose) and ``/grip_force`` (per gripper: the constraint
    force and, for ropes, the tension). Returns the path."""
    n = len(result["t"])
    payload_msgs = []
    grip_msgs = []
    for i in range(n):
        p = result["payload_position"][i]
        qw = result["payload_quat"][i]
        payload_msgs.append(json.dumps({
            "position": {"x": p[0], "y": p[1], "z": p[2]},
            "orientation": {"w": qw[0], "x": qw[1], "y": qw[2], "z": qw[3]},
        }, allow_nan=True).replace("NaN", "null"))
        g = result["grip_force"][i]
        msg = {name: {"force": {"x": g[e][0], "y": g[e][1], "z": g[e][2]},
                      "magnitude": float(np.linalg.norm(g[e]))}
               for e, name in enumerate(_ARM_NAMES[:g.shape[0]])}
        msg["internal_force"] = float(result["internal_force"][i])
        grip_msgs.append(json.dumps(msg))
    cfg_args = {"json": ctrl.config_json}
    return _core.write_recording(
        path, result, ctrl.urdf, _core.config_toml(**cfg_args),
        [("/payload", "cooparm.PayloadPose", json.dumps(_PAYLOAD_SCHEMA), payload_msgs),
         ("/grip_force", "cooparm.GripForces", json.dumps(_grip_schema(len(plant.ee_ids))),
          grip_msgs)],
        {"plant": "mujoco", "attachment": plant.attachment, "friction": plant.friction,
         "controller": result["controller"], "payload": repr(result["payload"])})


def dlcc(config: ConfigLike = None, controllers: Optional[Sequence[str]] = None,
         attachment: Optional[str] = None, rope_length: Optional[float] = None,
         friction: str = "native", timestep: Optional[float] = None,
         integrator: str = "implicitfast",
         feed_grip_forces: Optional[bool] = None) -> List[Dict[str, Any]]:
    """The DLCC search of Fig. 8 in MuJoCo (sampled timing), one per
    controller (default ``controller.which``): the payload raised by
    ``dlcc.step`` from ``dlcc.start_payload`` until a trial fails, then
    bisected to ``dlcc.refinement`` (cooparm's own walk of the grid,
    :class:`cooparm.PayloadSearch`), each trial judged by cooparm's predicate
    (``dlcc.error_tolerance``, ``dlcc.torque_criterion``). Returns dicts with
    the keys of :func:`cooparm.dlcc` (``timing`` is ``"sampled"``).
    ``feed_grip_forces`` as for :func:`simulate` (default: on ropes).
    """
    ctrl0 = _controller("osmc", config, 0.0)
    cfg = json.loads(ctrl0.config_json)
    which = cfg["controller"]["which"]
    kinds = list(controllers) if controllers is not None else (
        ["osmc", "sdre"] if which == "both" else [which])
    monitor = TrialMonitor(config)
    results = []
    for kind in kinds:
        _choice("controller", kind, ("osmc", "sdre"))
        trials: List[Dict[str, Any]] = []

        def run(mass: float) -> Dict[str, Any]:
            ctrl = _controller(kind, config, mass)
            plant = Plant(ctrl, mass, attachment, rope_length, friction, timestep,
                          integrator=integrator)
            o = _run(plant, ctrl, record=False, monitor=monitor,
                     feed=_feeds(plant, feed_grip_forces))
            f = o["failure"]
            trials.append({
                "index": len(trials), "controller": kind, "timing": "sampled",
                "payload": mass, "passed": f is None,
                "binding": f["binding"] if f else None,
                "time": f["t"] if f and math.isfinite(f["t"]) else None,
                "joint": f["place"] if f else None,
                "max_error": max(o["max_error"]), "saturated_time": o["saturated_time"],
                "message": f["message"] if f else "",
                "wall_s": o["cost"]["wall_s"],
            })
            return o

        # cooparm's own walk of the payload grid, one trial a round.
        walk = PayloadSearch(config)
        first_fail = None
        while not walk.done:
            (mass,) = walk.round()
            o = run(mass)
            walk.report([o["failure"] is None])
            if o["failure"] is not None:
                first_fail = o
        results.append({
            "controller": kind, "timing": "sampled", "plant": "mujoco",
            "attachment": attachment,
            "dlcc": walk.last_pass,
            "reached_max": first_fail is None,
            "failure": first_fail["failure"] if first_fail else None,
            "trials": trials,
        })
    return results
