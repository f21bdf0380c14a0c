"""Real robots' URDFs from the PyPI package example-robot-data, loaded as a
user would (the installed files, meshes and all), against Pinocchio's
reduced model (``buildReducedModel``) with the joints cooparm locked, at the
values it reports; plus the lock rule itself and the refusals."""

import math

import numpy as np
import pytest

import cooparm
from real_robots import ROBOTS, erd_robots, urdf_path

pin = pytest.importorskip("pinocchio")

TOL = 1e-12


def reduced(path, robot):
    """Pinocchio's reduced model with cooparm's locked joints at cooparm's values."""
    full = pin.buildModelFromUrdf(str(path))
    q = pin.neutral(full)
    ids = []
    for joint, kind, value, _ in robot.locked_joints:
        jid = full.getJointId(joint)
        ids.append(jid)
        jm = full.joints[jid]
        if kind == "continuous":
            q[jm.idx_q], q[jm.idx_q + 1] = math.cos(value), math.sin(value)
        elif kind in ("revolute", "prismatic"):
            q[jm.idx_q] = value
    model = pin.buildReducedModel(full, sorted(ids), q)
    model.gravity.linear = np.array([0.0, 0.0, -9.81])
    return model


@pytest.mark.parametrize("name", list(ROBOTS))
def test_real_robot_matches_pinocchio(name):
    path = urdf_path(name)
    _, ees, locks = ROBOTS[name]
    robot = cooparm.Robot.from_urdf(path, ees, locked=locks)
    model = reduced(path, robot)
    data = model.createData()
    assert robot.dof == model.nv
    jids = [model.getJointId(n) for n in robot.joint_names]
    vidx = np.array([model.joints[j].idx_v for j in jids])
    assert sorted(vidx) == list(range(model.nv))
    lo, hi = robot.joint_limits
    lo, hi = np.maximum(lo, -math.pi), np.minimum(hi, math.pi)
    r = np.random.default_rng(len(name))
    for _ in range(5):
        q, qd, qdd = r.uniform(lo, hi), r.uniform(-1, 1, robot.dof), r.uniform(-3, 3, robot.dof)
        qp = pin.neutral(model)
        for k, j in enumerate(jids):
            jm = model.joints[j]
            if jm.nq == 2:
                qp[jm.idx_q], qp[jm.idx_q + 1] = math.cos(q[k]), math.sin(q[k])
            else:
                qp[jm.idx_q] = q[k]
        vp, ap = np.zeros(model.nv), np.zeros(model.nv)
        vp[vidx], ap[vidx] = qd, qdd

        def close(ours, theirs):
            np.testing.assert_allclose(ours, theirs, rtol=0, atol=TOL * max(1.0, np.abs(theirs).max()))

        M = pin.crba(model, data, qp)
        M = np.triu(M) + np.triu(M, 1).T
        close(robot.mass_matrix(q), M[np.ix_(vidx, vidx)])
        close(robot.coriolis_matrix(q, qd), pin.computeCoriolisMatrix(model, data, qp, vp)[np.ix_(vidx, vidx)])
        close(robot.gravity(q), pin.computeGeneralizedGravity(model, data, qp)[vidx])
        close(robot.rnea(q, qd, qdd), pin.rnea(model, data, qp, vp, ap)[vidx])
        pin.forwardKinematics(model, data, qp, vp, np.zeros(model.nv))
        pin.computeJointJacobians(model, data, qp)
        pin.updateFramePlacements(model, data)
        for ee in ees:
            fid = model.getFrameId(ee)
            p, R = robot.forward_kinematics(q, ee)
            close(p, data.oMf[fid].translation)
            close(R, data.oMf[fid].rotation)
            close(robot.jacobian(q, ee), pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[:, vidx])
            acc = pin.getFrameClassicalAcceleration(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
            close(robot.jacobian_dot_qd(q, qd, ee), np.concatenate([acc.linear, acc.angular]))


def test_locked_joints_and_supports():
    panda = cooparm.Robot.from_urdf(urdf_path("panda"), ["panda_hand"])
    assert panda.dof == 7
    assert panda.locked_joints == [
        ("panda_finger_joint1", "prismatic", 0.0, "off_chains"),
        ("panda_finger_joint2", "prismatic", 0.0, "mimic"),
    ]
    baxter = cooparm.Robot.from_urdf(urdf_path("baxter"), ["left_gripper", "right_gripper"])
    assert "head_pan" in [l[0] for l in baxter.locked_joints]
    assert baxter.chain_joints == [list(range(7)), list(range(7, 14))]
    tiago = cooparm.Robot.from_urdf(urdf_path("tiago_dual"), ["arm_left_tool_link", "arm_right_tool_link"])
    left, right = tiago.chain_joints
    assert set(left) & set(right) == {tiago.joint_names.index("torso_lift_joint")}
    # A named lock at a value takes that joint out of q.
    held = cooparm.Robot.from_urdf(urdf_path("tiago_dual"), ["arm_left_tool_link", "arm_right_tool_link"],
                                   locked={"torso_lift_joint": 0.1})
    assert held.dof == tiago.dof - 1
    assert ("torso_lift_joint", "prismatic", 0.1, "named") in held.locked_joints


def test_refusals_name_the_joint_or_link():
    torso = urdf_path("torso_tree")
    with pytest.raises(cooparm.ModelError, match="'base_float'.*lock it"):
        cooparm.Robot.from_urdf(torso, ["l_tool", "r_tool"])
    with pytest.raises(cooparm.ModelError, match="'nope'"):
        cooparm.Robot.from_urdf(torso, ["l_tool"], locked={"base_float": None, "nope": None})
    with pytest.raises(cooparm.ModelError, match="'waist'.*outside its limits"):
        cooparm.Robot.from_urdf(torso, ["l_tool"], locked={"base_float": None, "waist": 9.0})
    # PR2's sensor mount (on the head, locked into the torso) has no rigid body's inertia.
    pr2 = erd_robots() / "pr2_description/urdf/pr2.urdf"
    with pytest.raises(cooparm.ModelError, match="'sensor_mount_link'.*triangle inequality"):
        cooparm.Robot.from_urdf(pr2, ["l_gripper_tool_frame", "r_gripper_tool_frame"])
