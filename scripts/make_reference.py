#!/usr/bin/env python3
"""Independent reference data for the `scout-dyn` crate, computed with Pinocchio.

What it computes
----------------
For each test model

  * ``single_arm``      crates/scout-dyn/tests/data/scout_single_arm.urdf, ee ["r_ee"]
  * ``scout``           crates/scout-dyn/urdf/scout.urdf,                  ee ["r_ee", "l_ee"]
  * ``rotated_inertia`` crates/scout-dyn/tests/data/rotated_inertia.urdf,  ee ["tool"]

and 12 seeded samples (q, qd, qdd) per model, it evaluates with Pinocchio

  * ``M``       joint-space inertia matrix (``crba``, symmetrised from the upper
                triangle, which is the part Pinocchio fills),
  * ``C_qd``    Coriolis/centrifugal torque  ``rnea(q, qd, 0) - G(q)``,
  * ``C``       Coriolis matrix (``computeCoriolisMatrix``; the Christoffel-consistent
                one, so ``Mdot - 2C`` is skew-symmetric and ``C @ qd == C_qd``),
  * ``G``       generalised gravity (``computeGeneralizedGravity``),
  * ``tau``     inverse dynamics ``rnea(q, qd, qdd) = M qdd + C_qd + G``,

and for each end-effector frame

  * ``position``  origin of the frame in the world (``oMf.translation``),
  * ``rotation``  world-from-frame rotation ``oMf.rotation``, 3x3, list of rows,
  * ``J``         6 x n frame Jacobian in LOCAL_WORLD_ALIGNED (``computeJointJacobians``
                  + ``updateFramePlacements`` + ``getFrameJacobian``): rows 0-2 map qd to
                  the linear velocity of the frame origin in world axes, rows 3-5 to the
                  angular velocity in world axes,
  * ``Jdot_qd``   ``dJ/dt qd``: the classical acceleration of the frame in
                  LOCAL_WORLD_ALIGNED with qdd = 0 (``forwardKinematics(q, qd, 0)`` then
                  ``getFrameClassicalAcceleration``), linear first then angular.

Conventions
-----------
* Gravity is [0, 0, -9.81] m/s^2 in the world (base) frame.
* Joint order ("our" order, used for every vector and for the rows and columns of
  every matrix in the JSON): the serial chain from the base to each end-effector
  frame, base to tip, in the order the ee frames are listed; a joint already taken
  by an earlier chain is not repeated. For the Scout that is
  [r_joint1, r_joint2, r_joint3, l_joint1, l_joint2, l_joint3], although Pinocchio
  itself orders the l_* joints first. The mapping is made by joint NAME
  (``model.getJointId``) and checked against a walk of the URDF tree done here with
  ElementTree, independently of Pinocchio. ``joint_names`` stores the order.
* Every joint has one velocity coordinate and one position coordinate in the JSON.
  A URDF ``continuous`` joint is a Pinocchio "unbounded revolute" joint with nq = 2
  (cos theta, sin theta) and nv = 1; the JSON stores the angle theta, and the script
  feeds Pinocchio [cos theta, sin theta]. Finite differences in q are taken in theta.
* URDF joint axes are directions: Pinocchio normalises them (checked below), so a
  loader must too (rotated_inertia.urdf uses non-normalised axes on purpose).
* Fixed joints are not degrees of freedom: Pinocchio merges the inertia of a link
  hanging on a fixed joint into the body of the nearest moving joint above it (or
  into the fixed world when there is none).
* Sampling, per sample, with ``rng = numpy.random.default_rng(seed)`` and in our joint
  order: ``q = rng.uniform(lower, upper)`` (continuous joints: [-pi, pi]), then
  ``qd = rng.uniform(-velocity, velocity)`` (URDF velocity limits), then
  ``qdd = rng.uniform(-5, 5, n)``. The seeds are listed in SEEDS below.
* Units: SI (m, rad, kg, s, N, N m). Matrices are lists of rows.

Self-checks (assertions, every sample): M symmetric positive definite and equal,
column by column, to rnea(q, 0, e_k) - G; tau == M qdd + C_qd + G and C_qd == C @ qd
to 1e-12; Mdot - 2C skew-symmetric with Mdot from central finite differences of M
along qd (1e-6); J and Jdot_qd against central finite differences of the frame pose
and of J qd (1e-6); unit-norm joint axes; joint limits equal to the URDF's.

Real robots (second output)
---------------------------
``pinocchio_robots.json`` holds the same quantities, at 20 seeded samples each, for
URDFs of real robots from the PyPI package ``example-robot-data`` (see ROBOTS below:
Panda with its fingers locked, UR5, Baxter with both grippers and its head and
fingers locked, TIAGo dual, whose arms share the torso lift joint) and for
crates/scout-dyn/tests/data/torso_tree.urdf (a small tree with a floating root held
fixed, a head locked by name at a value, fingers locked by default and by mimic).
The reference is Pinocchio's ``buildReducedModel`` of the full model with the
locked joints held at their values, chosen here by the loader's documented rule,
written independently of it: a one-DOF joint on no path from the root to an end
effector, or named, is locked at the named value or else 0 clamped into its limits;
a ``<mimic>`` joint at ``multiplier * leader + offset``; a floating joint (named) at
its origin. ``locked`` in the JSON lists them, for the Rust test to compare.
The URDFs are copied into crates/scout-dyn/tests/data/example-robot-data/ (visual and
collision elements stripped from the large ones, so the Rust suite needs neither the
package nor its meshes), with each robot's licence file and the package version;
the reference is computed on the copies, and checked against the installed
original at one state.

Regenerate
----------
From the repository root::

    python3 scripts/make_reference.py

(needs numpy, Pinocchio (PyPI package ``pin``) and ``example-robot-data``). The
outputs, crates/scout-dyn/tests/data/pinocchio_reference.json and
pinocchio_robots.json with the URDF copies, are deterministic for a given
Pinocchio / numpy version; commit it together with any change of the URDFs above.
"""

import json
import math
import re
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin

REPO = Path(__file__).resolve().parents[1]
OUT = REPO / "crates/scout-dyn/tests/data/pinocchio_reference.json"
OUT_ROBOTS = REPO / "crates/scout-dyn/tests/data/pinocchio_robots.json"
ERD_COPY = "crates/scout-dyn/tests/data/example-robot-data"
N_ROBOT_SAMPLES = 20
GRAVITY = [0.0, 0.0, -9.81]
QDD_MAX = 5.0
N_SAMPLES = 12

MODELS = [
    {
        "name": "single_arm",
        "urdf": "crates/scout-dyn/tests/data/scout_single_arm.urdf",
        "ee_frames": ["r_ee"],
    },
    {
        "name": "scout",
        "urdf": "crates/scout-dyn/urdf/scout.urdf",
        "ee_frames": ["r_ee", "l_ee"],
    },
    {
        "name": "rotated_inertia",
        "urdf": "crates/scout-dyn/tests/data/rotated_inertia.urdf",
        "ee_frames": ["tool"],
    },
]

# One seed per sample, fixed.
SEEDS = {
    "single_arm": [1001, 1002, 1003, 1004, 1005, 1006, 1007, 1008, 1009, 1010, 1011, 1012],
    "scout": [2001, 2002, 2003, 2004, 2005, 2006, 2007, 2008, 2009, 2010, 2011, 2012],
    "rotated_inertia": [3001, 3002, 3003, 3004, 3005, 3006, 3007, 3008, 3009, 3010, 3011, 3012],
}

# Expected orders, written out so a change in the ordering rule is caught.
EXPECTED_JOINTS = {
    "single_arm": ["r_joint1", "r_joint2", "r_joint3"],
    "scout": ["r_joint1", "r_joint2", "r_joint3", "l_joint1", "l_joint2", "l_joint3"],
    "rotated_inertia": ["j1", "j2", "j3", "j4"],
}

TOL_IDENTITY = 1e-12  # tau = M qdd + C_qd + G, C_qd = C qd
TOL_FD = 1e-6  # finite-difference checks
FD_STEP = 1e-6


# ---------------------------------------------------------------------------
# URDF walk, independent of Pinocchio
# ---------------------------------------------------------------------------


def urdf_joints(path):
    """name -> dict(type, parent, child, lower, upper, velocity, effort) from the URDF."""
    root = ET.parse(path).getroot()
    joints = {}
    for j in root.findall("joint"):
        lim = j.find("limit")
        get = (lambda k: float(lim.get(k))) if lim is not None else (lambda k: None)
        joints[j.get("name")] = {
            "type": j.get("type"),
            "parent": j.find("parent").get("link"),
            "child": j.find("child").get("link"),
            "lower": get("lower") if lim is not None and lim.get("lower") else None,
            "upper": get("upper") if lim is not None and lim.get("upper") else None,
            "velocity": get("velocity") if lim is not None else None,
            "effort": get("effort") if lim is not None else None,
        }
    return joints


def urdf_chain(joints, tip_link):
    """Moving joints from the root to tip_link, base to tip, by walking the URDF tree."""
    by_child = {j["child"]: name for name, j in joints.items()}
    chain = []
    link = tip_link
    while link in by_child:
        name = by_child[link]
        if joints[name]["type"] != "fixed":
            chain.append(name)
        link = joints[name]["parent"]
    return chain[::-1]


# ---------------------------------------------------------------------------
# Joint ordering and coordinate conversion
# ---------------------------------------------------------------------------


class Ordering:
    """Maps between our joint order (one angle/displacement per joint) and Pinocchio's q, v."""

    def __init__(self, model, names):
        self.model = model
        self.names = names
        self.jids = [model.getJointId(n) for n in names]
        for n, jid in zip(names, self.jids):
            assert jid < model.njoints and model.names[jid] == n, f"joint {n} not in model"
        self.vidx = np.array([model.joints[j].idx_v for j in self.jids])
        self.unbounded = []
        for jid in self.jids:
            jm = model.joints[jid]
            assert jm.nv == 1, f"{model.names[jid]}: nv={jm.nv}, expected 1"
            if jm.nq == 2:
                assert "Unbounded" in jm.shortname() or "RUB" in jm.shortname(), jm.shortname()
                self.unbounded.append(True)
            else:
                assert jm.nq == 1, f"{model.names[jid]}: nq={jm.nq}"
                self.unbounded.append(False)
        assert sorted(self.vidx.tolist()) == list(range(model.nv)), "order must cover every dof"

    def q_pin(self, q):
        out = pin.neutral(self.model)
        for k, jid in enumerate(self.jids):
            iq = self.model.joints[jid].idx_q
            if self.unbounded[k]:
                out[iq], out[iq + 1] = math.cos(q[k]), math.sin(q[k])
            else:
                out[iq] = q[k]
        return out

    def v_pin(self, v):
        out = np.zeros(self.model.nv)
        out[self.vidx] = v
        return out

    def vec(self, x_pin):
        return np.asarray(x_pin)[self.vidx].copy()

    def mat(self, a_pin):
        return np.asarray(a_pin)[np.ix_(self.vidx, self.vidx)].copy()

    def cols(self, a_pin):
        return np.asarray(a_pin)[:, self.vidx].copy()


# ---------------------------------------------------------------------------
# Pinocchio evaluations, all in our order
# ---------------------------------------------------------------------------


def mass_matrix(model, data, order, q):
    upper = np.triu(pin.crba(model, data, order.q_pin(q)))
    return order.mat(upper + np.triu(upper, 1).T)


def frame_pose(model, data, order, q, fid):
    pin.framesForwardKinematics(model, data, order.q_pin(q))
    return data.oMf[fid].translation.copy(), data.oMf[fid].rotation.copy()


def frame_jacobian(model, data, order, q, fid):
    pin.computeJointJacobians(model, data, order.q_pin(q))
    pin.updateFramePlacements(model, data)
    return order.cols(pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED))


def frame_jacobian_dot_qd(model, data, order, q, qd, fid):
    pin.forwardKinematics(model, data, order.q_pin(q), order.v_pin(qd), np.zeros(model.nv))
    pin.updateFramePlacements(model, data)
    acc = pin.getFrameClassicalAcceleration(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
    return np.concatenate([acc.linear, acc.angular])


def sample(model, data, order, ee_ids, seed, limits):
    lo, hi, vmax = limits
    n = len(order.names)
    rng = np.random.default_rng(seed)
    q = rng.uniform(lo, hi)
    qd = rng.uniform(-vmax, vmax)
    qdd = rng.uniform(-QDD_MAX, QDD_MAX, n)

    qp, vp, ap = order.q_pin(q), order.v_pin(qd), order.v_pin(qdd)
    zero = np.zeros(model.nv)

    M = mass_matrix(model, data, order, q)
    G = order.vec(pin.computeGeneralizedGravity(model, data, qp))
    C_qd = order.vec(pin.rnea(model, data, qp, vp, zero)) - G
    C = order.mat(pin.computeCoriolisMatrix(model, data, qp, vp))
    tau = order.vec(pin.rnea(model, data, qp, vp, ap))

    # --- self-checks on the dynamics -------------------------------------
    assert np.array_equal(M, M.T)
    assert np.linalg.eigvalsh(M).min() > 0, "M not positive definite"
    for k in range(n):  # M column k = rnea(q, 0, e_k) - G
        e = np.zeros(n)
        e[k] = 1.0
        col = order.vec(pin.rnea(model, data, qp, zero, order.v_pin(e))) - G
        assert np.abs(col - M[:, k]).max() < TOL_IDENTITY, "crba vs rnea column"
    assert np.abs(tau - (M @ qdd + C_qd + G)).max() < TOL_IDENTITY, "tau != M qdd + C qd + G"
    assert np.abs(C_qd - C @ qd).max() < TOL_IDENTITY, "C_qd != C @ qd"
    h = FD_STEP
    Mdot = (mass_matrix(model, data, order, q + h * qd) - mass_matrix(model, data, order, q - h * qd)) / (2 * h)
    S = Mdot - 2 * C
    assert np.abs(S + S.T).max() < TOL_FD, f"Mdot - 2C not skew: {np.abs(S + S.T).max()}"

    # --- frames ------------------------------------------------------------
    frames = []
    for name, fid in ee_ids:
        pos, rot = frame_pose(model, data, order, q, fid)
        J = frame_jacobian(model, data, order, q, fid)
        jdqd = frame_jacobian_dot_qd(model, data, order, q, qd, fid)

        # J against finite differences of the pose, column by column.
        for k in range(n):
            dq = np.zeros(n)
            dq[k] = h
            p1, r1 = frame_pose(model, data, order, q + dq, fid)
            p0, r0 = frame_pose(model, data, order, q - dq, fid)
            lin = (p1 - p0) / (2 * h)
            ang = pin.log3(r1 @ r0.T) / (2 * h)  # world-frame angular increment
            assert np.abs(lin - J[:3, k]).max() < TOL_FD, "J linear vs FD"
            assert np.abs(ang - J[3:, k]).max() < TOL_FD, "J angular vs FD"
        # Jdot qd against d/dt (J qd) along q(t) = q + t qd.
        fd = (frame_jacobian(model, data, order, q + h * qd, fid) - frame_jacobian(model, data, order, q - h * qd, fid)) @ qd / (2 * h)
        assert np.abs(fd - jdqd).max() < TOL_FD, f"Jdot_qd vs FD: {np.abs(fd - jdqd).max()}"

        frames.append(
            {
                "frame": name,
                "position": pos.tolist(),
                "rotation": rot.tolist(),
                "J": J.tolist(),
                "Jdot_qd": jdqd.tolist(),
            }
        )

    return {
        "seed": seed,
        "q": q.tolist(),
        "qd": qd.tolist(),
        "qdd": qdd.tolist(),
        "M": M.tolist(),
        "C_qd": C_qd.tolist(),
        "C": C.tolist(),
        "G": G.tolist(),
        "tau": tau.tolist(),
        "frames": frames,
    }


def build(spec):
    path = REPO / spec["urdf"]
    model = pin.buildModelFromUrdf(str(path))
    model.gravity.linear = np.array(GRAVITY)
    data = model.createData()

    # Our order: chains to each ee frame, base to tip, from the URDF tree.
    xml = urdf_joints(path)
    names = []
    for ee in spec["ee_frames"]:
        for j in urdf_chain(xml, ee):
            if j not in names:
                names.append(j)
    assert names == EXPECTED_JOINTS[spec["name"]], names
    order = Ordering(model, names)

    # Pinocchio's own chain to each frame must be the same joints.
    ee_ids = []
    for ee in spec["ee_frames"]:
        assert model.existFrame(ee), f"frame {ee} missing"
        fid = model.getFrameId(ee)
        chain, jid = [], model.frames[fid].parentJoint
        while jid != 0:
            chain.append(model.names[jid])
            jid = model.parents[jid]
        assert chain[::-1] == urdf_chain(xml, ee), (ee, chain)
        ee_ids.append((ee, fid))

    # Limits: URDF values, cross-checked against Pinocchio's.
    lo, hi, vmax, types = [], [], [], []
    for k, (n, jid) in enumerate(zip(names, order.jids)):
        u = xml[n]
        jm = model.joints[jid]
        types.append(u["type"])
        assert (u["type"] == "continuous") == order.unbounded[k], n
        assert abs(model.velocityLimit[jm.idx_v] - u["velocity"]) < 1e-15, n
        assert abs(model.effortLimit[jm.idx_v] - u["effort"]) < 1e-15, n
        if u["type"] == "continuous":
            lo.append(-math.pi)
            hi.append(math.pi)
        else:
            assert abs(model.lowerPositionLimit[jm.idx_q] - u["lower"]) < 1e-15, n
            assert abs(model.upperPositionLimit[jm.idx_q] - u["upper"]) < 1e-15, n
            lo.append(u["lower"])
            hi.append(u["upper"])
        vmax.append(u["velocity"])
    limits = (np.array(lo), np.array(hi), np.array(vmax))

    # Unit joint axes: one unit of qd moves the joint's own frame by one unit.
    pin.computeJointJacobians(model, data, pin.neutral(model))
    for k, jid in enumerate(order.jids):
        col = pin.getJointJacobian(model, data, jid, pin.LOCAL)[:, model.joints[jid].idx_v]
        part = col[:3] if types[k] == "prismatic" else col[3:]
        assert abs(np.linalg.norm(part) - 1.0) < 1e-14, (names[k], col)

    seeds = SEEDS[spec["name"]]
    assert len(seeds) == N_SAMPLES
    samples = [sample(model, data, order, ee_ids, s, limits) for s in seeds]
    return {
        "name": spec["name"],
        "urdf": spec["urdf"],
        "ee_frames": spec["ee_frames"],
        "joint_names": names,
        "joint_types": types,
        "samples": samples,
    }


# ---------------------------------------------------------------------------
# Real robots: reduced models with locked joints
# ---------------------------------------------------------------------------

# source: a path inside example-robot-data's robots/ directory, or a repository
# path; strip: drop <visual> and <collision> from the copy; locked: joints named
# to be held (value None: the default rule).
ROBOTS = [
    {"name": "panda", "source": "panda_description/urdf/panda.urdf", "licence": "panda_description/LICENSE",
     "strip": False, "ee_frames": ["panda_hand"], "locked": {}},
    {"name": "ur5", "source": "ur_description/urdf/ur5_robot.urdf", "licence": "ur_description/README.md",
     "strip": False, "ee_frames": ["tool0"], "locked": {}},
    {"name": "baxter", "source": "baxter_description/urdf/baxter.urdf", "licence": "baxter_description/LICENSE",
     "strip": True, "ee_frames": ["left_gripper", "right_gripper"], "locked": {}},
    {"name": "tiago_dual", "source": "tiago_description/robots/tiago_dual.urdf",
     "licence": "tiago_description/README.md", "strip": True,
     "ee_frames": ["arm_left_tool_link", "arm_right_tool_link"], "locked": {}},
    {"name": "torso_tree", "urdf": "crates/scout-dyn/tests/data/torso_tree.urdf",
     "ee_frames": ["l_tool", "r_tool"], "locked": {"base_float": None, "head_pan": 0.4}},
]

ROBOT_SEED_BASE = {"panda": 4000, "ur5": 5000, "baxter": 6000, "tiago_dual": 7000, "torso_tree": 8000}


def erd_robots_dir():
    """The robots/ directory of the installed example-robot-data package, and its version."""
    from importlib.metadata import distribution

    dist = distribution("example-robot-data")
    path = Path(dist.locate_file("cmeel.prefix/share/example-robot-data/robots"))
    assert path.is_dir(), f"example-robot-data robots directory not found at {path}"
    return path, dist.version


def strip_geometry(text):
    """The URDF without <visual> and <collision> elements (meshes are not dynamics)."""
    text = re.sub(r"<visual\b.*?</visual>\s*", "", text, flags=re.S)
    return re.sub(r"<collision\b.*?</collision>\s*", "", text, flags=re.S)


def copy_robots():
    """Copies the example-robot-data URDFs the Rust tests read; returns the package version."""
    robots, version = erd_robots_dir()
    dest = REPO / ERD_COPY
    dest.mkdir(parents=True, exist_ok=True)
    lines = [
        "# URDFs from example-robot-data",
        "",
        f"Copied by scripts/make_reference.py from the PyPI package example-robot-data {version}",
        "(https://github.com/Gepetto/example-robot-data, BSD-3-Clause; each robot keeps its own",
        "licence, in the LICENSE-* file beside it). Files marked stripped lost their <visual>",
        "and <collision> elements (meshes), which the dynamics do not use.",
        "",
    ]
    for spec in ROBOTS:
        if "source" not in spec:
            continue
        text = (robots / spec["source"]).read_text()
        if spec["strip"]:
            text = strip_geometry(text)
        (dest / f"{spec['name']}.urdf").write_text(text)
        (dest / f"LICENSE-{spec['name']}").write_text((robots / spec["licence"]).read_text())
        lines.append(f"- {spec['name']}.urdf: robots/{spec['source']}" + (" (stripped)" if spec["strip"] else ""))
    (dest / "README.md").write_text("\n".join(lines) + "\n")
    return version


def robot_urdf(spec):
    return spec.get("urdf", f"{ERD_COPY}/{spec['name']}.urdf")


def mimic_of(path):
    """joint name -> (leader, multiplier, offset) for the URDF's <mimic> joints."""
    out = {}
    for j in ET.parse(path).getroot().findall("joint"):
        m = j.find("mimic")
        if m is not None:
            out[j.get("name")] = (m.get("joint"), float(m.get("multiplier", 1.0)), float(m.get("offset", 0.0)))
    return out


def lock_rule(xml, mimic, ee_frames, named):
    """The locked joints and values: the loader's rule, written independently of it."""
    on_path = set()
    for ee in ee_frames:
        by_child = {j["child"]: n for n, j in xml.items()}
        link = ee
        while link in by_child:
            on_path.add(by_child[link])
            link = xml[by_child[link]]["parent"]

    def default(n):
        u = xml[n]
        if u["type"] == "continuous":
            return 0.0
        return min(max(0.0, u["lower"]), u["upper"])

    locked = {}
    for n, u in xml.items():
        if u["type"] == "fixed":
            continue
        if n in named:
            reason = "named"
            value = 0.0 if u["type"] in ("floating", "planar") else (named[n] if named[n] is not None else default(n))
        elif n in mimic:
            continue
        elif n not in on_path:
            reason, value = "off_chains", default(n)
        else:
            continue
        locked[n] = (value, reason)
    for n, (leader, mult, off) in mimic.items():
        if n not in named:
            assert leader in locked, f"{n} mimics moving {leader}"
            locked[n] = (mult * locked[leader][0] + off, "mimic")
    # URDF order.
    return {n: locked[n] for n in xml if n in locked}


def reduced_model(path, xml, locked):
    full = pin.buildModelFromUrdf(str(path))
    q = pin.neutral(full)
    ids = []
    for n, (value, _) in locked.items():
        jid = full.getJointId(n)
        jm = full.joints[jid]
        ids.append(jid)
        if xml[n]["type"] == "continuous":
            q[jm.idx_q], q[jm.idx_q + 1] = math.cos(value), math.sin(value)
        elif xml[n]["type"] in ("revolute", "prismatic"):
            q[jm.idx_q] = value
        # floating: neutral (identity pose)
    model = pin.buildReducedModel(full, sorted(ids), q)
    model.gravity.linear = np.array(GRAVITY)
    return model


def build_robot(spec, original=None):
    path = REPO / robot_urdf(spec)
    xml = urdf_joints(path)
    mimic = mimic_of(path)
    locked = lock_rule(xml, mimic, spec["ee_frames"], spec["locked"])
    model = reduced_model(path, xml, locked)
    data = model.createData()
    if original is not None:
        # The copy has the dynamics of the installed original.
        ref = reduced_model(original, urdf_joints(original), locked)
        qn = pin.neutral(model)
        assert np.abs(pin.crba(model, data, qn) - pin.crba(ref, ref.createData(), qn)).max() == 0.0
        assert np.abs(pin.computeGeneralizedGravity(model, data, qn)
                      - pin.computeGeneralizedGravity(ref, ref.createData(), qn)).max() == 0.0

    names = []
    for ee in spec["ee_frames"]:
        for j in urdf_chain(xml, ee):
            if j not in names and j not in locked:
                names.append(j)
    order = Ordering(model, names)
    ee_ids = []
    for ee in spec["ee_frames"]:
        fid = model.getFrameId(ee)
        assert fid < model.nframes, f"frame {ee} missing"
        chain, jid = [], model.frames[fid].parentJoint
        while jid != 0:
            chain.append(model.names[jid])
            jid = model.parents[jid]
        assert chain[::-1] == [j for j in urdf_chain(xml, ee) if j not in locked], (ee, chain)
        ee_ids.append((ee, fid))
    lo, hi, vmax, types = [], [], [], []
    for k, (n, jid) in enumerate(zip(names, order.jids)):
        u = xml[n]
        types.append(u["type"])
        assert (u["type"] == "continuous") == order.unbounded[k], n
        if u["type"] == "continuous":
            lo.append(-math.pi)
            hi.append(math.pi)
        else:
            lo.append(u["lower"])
            hi.append(u["upper"])
        vmax.append(u["velocity"])
    limits = (np.array(lo), np.array(hi), np.array(vmax))
    seeds = [ROBOT_SEED_BASE[spec["name"]] + k for k in range(1, N_ROBOT_SAMPLES + 1)]
    samples = [sample(model, data, order, ee_ids, s, limits) for s in seeds]
    return {
        "name": spec["name"],
        "urdf": robot_urdf(spec),
        "ee_frames": spec["ee_frames"],
        "named_locks": [{"joint": n, "value": v} for n, v in spec["locked"].items()],
        "locked": [{"joint": n, "value": v, "reason": r} for n, (v, r) in locked.items()],
        "joint_names": names,
        "joint_types": types,
        "samples": samples,
    }


def main_robots():
    version = copy_robots()
    robots, _ = erd_robots_dir()
    models = []
    for spec in ROBOTS:
        original = robots / spec["source"] if "source" in spec else None
        models.append(build_robot(spec, original))
    out = {
        "generator": "scripts/make_reference.py",
        "pinocchio_version": pin.__version__,
        "numpy_version": np.__version__,
        "example_robot_data_version": version,
        "gravity": GRAVITY,
        "models": models,
    }
    OUT_ROBOTS.write_text(json.dumps(out, indent=None, separators=(",", ":")) + "\n")
    n = sum(len(m["samples"]) for m in models)
    print(f"wrote {OUT_ROBOTS.relative_to(REPO)}: {len(models)} models, {n} samples, "
          f"{OUT_ROBOTS.stat().st_size} bytes", file=sys.stderr)


def main():
    out = {
        "generator": "scripts/make_reference.py",
        "pinocchio_version": pin.__version__,
        "numpy_version": np.__version__,
        "gravity": GRAVITY,
        "models": [build(spec) for spec in MODELS],
    }
    OUT.write_text(json.dumps(out, indent=1) + "\n")
    n = sum(len(m["samples"]) for m in out["models"])
    print(f"wrote {OUT.relative_to(REPO)}: {len(out['models'])} models, {n} samples, "
          f"{OUT.stat().st_size} bytes, pinocchio {pin.__version__}", file=sys.stderr)


if __name__ == "__main__":
    main()
    main_robots()
