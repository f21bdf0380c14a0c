"""Pinocchio's M + C + G + end-effector Jacobians on the Panda and Baxter URDFs,
to set beside cooparm's criterion bench ``robots/panda_mcgj`` and
``robots/baxter_mcgj`` (benches/dynamics.rs) run on the same machine one right after
the other:

    cargo bench --bench dynamics -- robots/
    python py/bench/bench_robots.py

It reads the URDF copies the Rust bench reads
(crates/scout-dyn/tests/data/example-robot-data/), builds Pinocchio's reduced
model with the joints cooparm locks (the fingers; Baxter's head too), at the
state the Rust bench uses, and times

    crba + computeCoriolisMatrix + computeGeneralizedGravity
    + computeJointJacobians + updateFramePlacements + getFrameJacobian per end effector

in a timed loop (median of 7 repeats). Each Pinocchio call goes through its Python
binding (some 0.2-0.5 us each); the figure without that overhead, one Python call of
a loop of the same C++ work, needs the C++ API and is not measured here.
cooparm's figure from Python (``Robot`` methods, one call each) is printed beside it.
"""

import math
import statistics
import timeit
from pathlib import Path

import numpy as np
import pinocchio as pin

import cooparm

REPO = Path(__file__).resolve().parents[2]
DATA = REPO / "crates/scout-dyn/tests/data/example-robot-data"
ROBOTS = [("panda", "panda.urdf", ["panda_hand"]), ("baxter", "baxter.urdf", ["left_gripper", "right_gripper"])]


def per_call(stmt, number=2000, repeat=7):
    return statistics.median(timeit.repeat(stmt, number=number, repeat=repeat)) / number


def state(lower, upper):
    """The state of benches/dynamics.rs: midpoint +- a quarter of the range, 0.3 rad/s."""
    q = []
    for k, (lo, hi) in enumerate(zip(lower, upper)):
        if not math.isfinite(lo):
            lo, hi = -1.0, 1.0
        q.append(0.5 * (lo + hi) + (1 if k % 2 == 0 else -1) * 0.25 * (hi - lo))
    return np.array(q), np.full(len(q), 0.3)


def main():
    print(f"{'robot':<8} {'pinocchio us':>13} {'cooparm (python) us':>20}")
    for name, file, ees in ROBOTS:
        path = DATA / file
        robot = cooparm.Robot.from_urdf(path, ees)
        full = pin.buildModelFromUrdf(str(path))
        qref = pin.neutral(full)
        ids = []
        for joint, kind, value, _ in robot.locked_joints:
            jid = full.getJointId(joint)
            ids.append(jid)
            qref[full.joints[jid].idx_q] = value
        model = pin.buildReducedModel(full, sorted(ids), qref)
        model.gravity.linear = np.array([0.0, 0.0, -9.81])
        data = model.createData()
        q, qd = state(*robot.joint_limits)
        vidx = [model.joints[model.getJointId(n)].idx_v for n in robot.joint_names]
        qp, vp = np.zeros(model.nq), np.zeros(model.nv)
        qp[vidx], vp[vidx] = q, qd
        fids = [model.getFrameId(e) for e in ees]

        def pin_mcgj():
            pin.crba(model, data, qp)
            pin.computeCoriolisMatrix(model, data, qp, vp)
            pin.computeGeneralizedGravity(model, data, qp)
            pin.computeJointJacobians(model, data, qp)
            pin.updateFramePlacements(model, data)
            for f in fids:
                pin.getFrameJacobian(model, data, f, pin.LOCAL_WORLD_ALIGNED)

        def ours_mcgj():
            robot.terms(q, qd)
            for e in ees:
                robot.jacobian(q, e)

        M = pin.crba(model, data, qp)
        M = np.triu(M) + np.triu(M, 1).T
        np.testing.assert_allclose(robot.mass_matrix(q), M[np.ix_(vidx, vidx)], rtol=0, atol=1e-12)
        print(f"{name:<8} {per_call(pin_mcgj) * 1e6:>13.2f} {per_call(ours_mcgj) * 1e6:>20.2f}")


if __name__ == "__main__":
    main()
