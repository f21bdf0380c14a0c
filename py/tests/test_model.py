"""The Scout model against Pinocchio (`pin`) at seeded states, 1e-12 absolute."""

import numpy as np
import pytest

import cooparm

pin = pytest.importorskip("pinocchio")

TOL = 1e-12


@pytest.fixture(scope="module")
def models():
    robot = cooparm.Robot.scout()
    model = pin.buildModelFromXML(cooparm.SCOUT_URDF)
    data = model.createData()
    # Pinocchio orders the joints l_* before r_*: map ours to its q indices by name.
    perm = np.array([model.joints[model.getJointId(n)].idx_q for n in robot.joint_names])
    return robot, model, data, perm


def states(robot, count=10, seed=7):
    r = np.random.default_rng(seed)
    lo, hi = robot.joint_limits
    for _ in range(count):
        yield r.uniform(np.maximum(lo, -3), np.minimum(hi, 3)), r.uniform(-2, 2, 6), r.uniform(-5, 5, 6)


def to_pin(perm, v):
    out = np.zeros(len(v))
    out[perm] = v
    return out


def test_joint_order_and_dof(models):
    robot, model, _, perm = models
    assert robot.dof == model.nv == 6
    assert robot.joint_names[:3] == ["r_joint1", "r_joint2", "r_joint3"]
    assert sorted(perm) == list(range(6))


def test_mass_coriolis_gravity(models):
    robot, model, data, perm = models
    for q, qd, qdd in states(robot):
        qp, vp = to_pin(perm, q), to_pin(perm, qd)
        M = pin.crba(model, data, qp)
        M = np.triu(M) + np.triu(M, 1).T
        np.testing.assert_allclose(robot.mass_matrix(q), M[np.ix_(perm, perm)], rtol=0, atol=TOL)
        C = pin.computeCoriolisMatrix(model, data, qp, vp)
        np.testing.assert_allclose(robot.coriolis_matrix(q, qd) @ qd, (C @ vp)[perm], rtol=0, atol=TOL)
        G = pin.computeGeneralizedGravity(model, data, qp)
        np.testing.assert_allclose(robot.gravity(q), G[perm], rtol=0, atol=TOL)
        tau = pin.rnea(model, data, qp, vp, to_pin(perm, qdd))
        np.testing.assert_allclose(robot.rnea(q, qd, qdd), tau[perm], rtol=0, atol=TOL)
        Mo, Co, Go = robot.terms(q, qd)
        np.testing.assert_allclose(Mo, M[np.ix_(perm, perm)], rtol=0, atol=TOL)
        np.testing.assert_allclose(Co @ qd, (C @ vp)[perm], rtol=0, atol=TOL)
        np.testing.assert_allclose(Go, G[perm], rtol=0, atol=TOL)


def test_kinematics_and_jacobians(models):
    robot, model, data, perm = models
    for q, qd, _ in states(robot, seed=11):
        qp, vp = to_pin(perm, q), to_pin(perm, qd)
        pin.forwardKinematics(model, data, qp, vp, np.zeros(6))
        pin.computeJointJacobians(model, data, qp)
        pin.updateFramePlacements(model, data)
        for ee in robot.end_effectors:
            fid = model.getFrameId(ee)
            p, R = robot.forward_kinematics(q, ee)
            np.testing.assert_allclose(p, data.oMf[fid].translation, rtol=0, atol=TOL)
            np.testing.assert_allclose(R, data.oMf[fid].rotation, rtol=0, atol=TOL)
            J = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[:, perm]
            np.testing.assert_allclose(robot.jacobian(q, ee), J, rtol=0, atol=TOL)
            np.testing.assert_allclose(robot.position_jacobian(q, ee), J[:3], rtol=0, atol=TOL)


def test_jacobian_dot_qd_against_finite_differences(models):
    robot = models[0]
    for q, qd, _ in states(robot, count=3, seed=5):
        h = 1e-6
        Jp = robot.jacobian(q + h * qd, 0)
        Jm = robot.jacobian(q - h * qd, 0)
        np.testing.assert_allclose(robot.jacobian_dot_qd(q, qd, 0), (Jp - Jm) / (2 * h) @ qd, atol=1e-7)


def test_sdc_matches_dynamics(models):
    robot = models[0]
    q, qd, _ = next(states(robot, seed=3))
    A, B = robot.sdc(q, qd)
    M = robot.mass_matrix(q)
    assert A.shape == (12, 12) and B.shape == (12, 6)
    np.testing.assert_allclose(A[:6, 6:], np.eye(6))
    np.testing.assert_allclose(B[6:], np.linalg.inv(M), atol=1e-9)


def test_ik_round_trip(models):
    robot = models[0]
    q0 = np.zeros(6)
    q0[[1, 2, 4, 5]] = [-0.5, 1.0, -0.5, 1.0]
    for ee, sl in (("r_ee", slice(0, 3)), ("l_ee", slice(3, 6))):
        target, _ = robot.forward_kinematics(q0, ee)
        for elbow in ("up", "down"):
            try:
                qa = robot.inverse_kinematics(ee, target, elbow=elbow)
            except cooparm.ModelError:
                continue  # this branch is outside the joint limits
            q = q0.copy()
            q[sl] = qa
            np.testing.assert_allclose(robot.forward_kinematics(q, ee)[0], target, atol=1e-10)


def test_friction_and_clipping(models):
    robot = models[0]
    qd = np.linspace(-1, 1, 6)
    b = robot.friction(qd)
    assert np.all(np.sign(b[qd != 0]) == np.sign(qd[qd != 0]))
    tau, mask = robot.clip_torques(np.full(6, 1e3), np.zeros(6))
    assert mask == 0b111111 and np.all(tau < 1e3)


def test_user_urdf_text_and_path(tmp_path):
    path = tmp_path / "scout.urdf"
    path.write_text(cooparm.SCOUT_URDF)
    a = cooparm.Robot.from_urdf(cooparm.SCOUT_URDF, ["r_ee", "l_ee"])
    b = cooparm.Robot.from_urdf(path, ["r_ee", "l_ee"])
    c = cooparm.Robot.from_urdf(str(path))  # every leaf link
    q = np.arange(6) * 0.1
    np.testing.assert_array_equal(a.mass_matrix(q), b.mass_matrix(q))
    assert c.dof == 6 and sorted(c.end_effectors) == ["l_ee", "r_ee"]
    # One arm: the other arm's joints are on no chain and locked.
    left = cooparm.Robot.from_urdf(str(path), ["l_ee"])
    assert left.joint_names == ["l_joint1", "l_joint2", "l_joint3"]
    assert [j[0] for j in left.locked_joints] == ["r_joint1", "r_joint2", "r_joint3"]
    assert all(j[3] == "off_chains" for j in left.locked_joints)
