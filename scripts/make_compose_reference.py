#!/usr/bin/env python3
"""Pinocchio's values for two Pandas composed of the single-arm URDF, written to
``crates/scout-dyn/tests/data/pinocchio_compose.json`` for
``crates/scout-dyn/tests/compose.rs``.

The composition is Pinocchio's own: each arm is the Panda of
``crates/scout-dyn/tests/data/example-robot-data/panda.urdf`` (from the PyPI
package example-robot-data) reduced with both finger joints locked at 0
(``buildReducedModel``), its joint and frame names prefixed, then added to an
empty model at its mount placement by ``appendModel``. At seeded random
states the file holds the mass matrix (CRBA), the Coriolis matrix, the
gravity torques and each hand's pose (``panda_hand`` frames).

Run with a Python that has ``pin`` (Pinocchio >= 3) and numpy, e.g. the test
venv of scripts/test-python.sh: ``target/py-venv/bin/python
scripts/make_compose_reference.py``. The output is deterministic.
"""

import json
from pathlib import Path

import numpy as np
import pinocchio as pin

REPO = Path(__file__).resolve().parents[1]
PANDA = REPO / "crates/scout-dyn/tests/data/example-robot-data/panda.urdf"
OUT = REPO / "crates/scout-dyn/tests/data/pinocchio_compose.json"
FINGERS = ["panda_finger_joint1", "panda_finger_joint2"]
# prefix: (mount xyz, mount rpy)
ARMS = {
    "l_": ([0.0, 0.5, 0.0], [0.0, 0.0, -0.3]),
    "r_": ([0.1, -0.5, 0.05], [0.2, -0.1, 2.9]),
}
SAMPLES = 10


def arm(prefix):
    full = pin.buildModelFromUrdf(str(PANDA))
    ids = sorted(full.getJointId(n) for n in FINGERS)
    model = pin.buildReducedModel(full, ids, pin.neutral(full))
    for i in range(1, model.njoints):
        model.names[i] = prefix + model.names[i]
    for frame in model.frames:
        frame.name = prefix + frame.name
    return model


def composed():
    model = pin.Model()
    for prefix, (xyz, rpy) in ARMS.items():
        placement = pin.SE3(pin.rpy.rpyToMatrix(*rpy), np.array(xyz))
        model = pin.appendModel(model, arm(prefix), 0, placement)
    model.gravity.linear = np.array([0.0, 0.0, -9.81])
    return model


def main():
    model = composed()
    data = model.createData()
    rng = np.random.default_rng(15)
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit
    samples = []
    for _ in range(SAMPLES):
        q = rng.uniform(lo, hi)
        qd = rng.uniform(-1.0, 1.0, model.nv)
        m = pin.crba(model, data, q)
        m = np.triu(m) + np.triu(m, 1).T
        c = pin.computeCoriolisMatrix(model, data, q, qd)
        g = pin.computeGeneralizedGravity(model, data, q)
        pin.framesForwardKinematics(model, data, q)
        hands = []
        for prefix in ARMS:
            pose = data.oMf[model.getFrameId(prefix + "panda_hand")]
            hands.append({"translation": pose.translation.tolist(), "rotation": pose.rotation.tolist()})
        samples.append({"q": q.tolist(), "qd": qd.tolist(), "M": m.tolist(), "C": c.tolist(),
                        "G": g.tolist(), "hands": hands})
    out = {
        "source": "scripts/make_compose_reference.py (Pinocchio appendModel of two reduced Pandas)",
        "pinocchio": pin.__version__,
        "arms": [{"prefix": p, "xyz": xyz, "rpy": rpy} for p, (xyz, rpy) in ARMS.items()],
        "joint_names": list(model.names)[1:],
        "samples": samples,
    }
    OUT.write_text(json.dumps(out) + "\n")
    print(f"wrote {OUT.relative_to(REPO)}: {SAMPLES} samples, {model.nv} joints")


if __name__ == "__main__":
    main()
