"""The controller objects (``cooparm.Osmc``, ``cooparm.Sdre``), ``Payload``
and ``LoadDistribution`` against closed forms: at rest on the path's start
with no error, either law reduces to the static torques
``G(q) - sum_i J_i^T f_i`` (gravity and the payload's weight split between
the arms, eqs 40-46), which ``Robot`` and numpy give independently."""

import numpy as np
import pytest

import cooparm


def static_torque(robot, q, forces):
    tau = robot.gravity(q).copy()
    for e, f in enumerate(forces):
        tau -= robot.position_jacobian(q, e).T @ f
    return tau


@pytest.mark.parametrize("cls", [cooparm.Osmc, cooparm.Sdre])
@pytest.mark.parametrize("mass", [0.0, 0.4])
def test_at_rest_on_the_path_the_law_holds_the_static_torques(cls, mass):
    ctrl = cls(None, payload=mass)
    assert ctrl.last is None
    r = ctrl.reference(0.0)
    np.testing.assert_array_equal(r["qd"], np.zeros(6))
    tau = ctrl.step(0.0, r["q"], r["qd"])
    robot = ctrl.robot
    last = ctrl.last
    f = last.load_force
    # The split carries the whole weight: eq (40) at rest, shares add to 100 %.
    np.testing.assert_allclose(f.sum(axis=0), [0.0, 0.0, -mass * cooparm.GRAVITY], atol=1e-12)
    assert last.load_share.sum() == pytest.approx(100.0 if mass > 0 else 0.0, abs=1e-9)
    np.testing.assert_allclose(tau, static_torque(robot, r["q"], f), rtol=0, atol=1e-9)
    np.testing.assert_array_equal(last.s, np.zeros(6))
    assert not last.clipped.any() and last.clipped_mask == 0
    lo, hi = last.torque_min, last.torque_max
    stall, _ = robot.motor_envelope
    np.testing.assert_allclose(hi, stall)
    np.testing.assert_allclose(lo, -stall)
    assert last.gain_source == "exact"
    assert last.horizon == ("finite" if cls is cooparm.Osmc else "steady")


def test_load_distribution_and_payload_give_the_controllers_split():
    ctrl = cooparm.Osmc(None, payload=0.4)
    r = ctrl.reference(0.0)
    ctrl.step(0.0, r["q"], r["qd"])
    payload = cooparm.Payload(0.4)
    w = payload.wrench_on_arms(np.zeros(3))
    np.testing.assert_allclose(w, [0, 0, -0.4 * cooparm.GRAVITY, 0, 0, 0], atol=1e-15)
    split = cooparm.LoadDistribution(ctrl.robot).distribute(
        r["q"], r["qd"], np.zeros(6), w, r["object_position"])
    np.testing.assert_allclose(split["force"], ctrl.last.load_force, rtol=0, atol=1e-12)
    # The Scout's start posture is mirror-symmetric: 50 % each.
    np.testing.assert_allclose(split["percent"], [50.0, 50.0], atol=1e-9)


def test_steps_follow_the_configured_path_and_out_is_filled():
    ctrl = cooparm.Osmc({"controller": {"gain": "frozen"}}, payload=0.1)
    t = np.linspace(0.0, 1.0, 11)
    refs = [ctrl.reference(ti) for ti in t]
    q = np.array([r["q"] for r in refs]) + 1e-3
    qd = np.array([r["qd"] for r in refs])
    batch = ctrl.step_many(t, q, qd)
    ctrl.reset()
    assert ctrl.last is None
    out = np.zeros(6)
    for i, ti in enumerate(t):
        got = ctrl.step(ti, q[i], qd[i], out=out)
        assert got is out
        np.testing.assert_array_equal(out, batch[i])
    assert ctrl.last.gain_source == "frozen"
    # An error pushes back: s = B^T K x_tilde is non-zero and the law reacts.
    assert np.linalg.norm(ctrl.last.s) > 0


def test_toml_text_and_dict_give_the_same_controller():
    text = "[controller]\ngain = \"frozen\"\n[payload]\nmass = 0.2\n"
    a = cooparm.Sdre(text)
    b = cooparm.Sdre({"controller": {"gain": "frozen"}, "payload": {"mass": 0.2}})
    assert a.payload == b.payload == 0.2
    r = a.reference(0.5)
    np.testing.assert_array_equal(a.step(0.5, r["q"], r["qd"]), b.step(0.5, r["q"], r["qd"]))


def test_horizon_ends_at_the_final_time():
    ctrl = cooparm.Osmc({"controller": {"final_time": 1.0}}, payload=0.0)
    r = ctrl.reference(2.0)
    ctrl.step(2.0, r["q"], r["qd"])
    assert ctrl.last.horizon == "steady"


def test_bad_input_raises_the_cooparm_errors():
    ctrl = cooparm.Osmc(None, payload=0.1)
    q = ctrl.reference(0.0)["q"]
    with pytest.raises(cooparm.ShapeError, match="q must be a 1-D array of length 6"):
        ctrl.step(0.0, np.zeros(5), q)
    with pytest.raises(cooparm.NonFiniteError):
        ctrl.step(0.0, q, np.full(6, np.nan))
    with pytest.raises(cooparm.NonFiniteError):
        ctrl.step(float("inf"), q, q)
    with pytest.raises(cooparm.DTypeError):
        ctrl.step(0.0, q + 0j, q)
    with pytest.raises(TypeError):
        ctrl.step(0.0, q + 0j, q)
    with pytest.raises(cooparm.ShapeError, match="out must be a C-contiguous, writeable float64"):
        ctrl.step(0.0, q, q, out=np.zeros(3))
    with pytest.raises(cooparm.ShapeError, match="C-contiguous"):
        ctrl.step(0.0, q, q, out=np.zeros(12)[::2])
    frozen = np.zeros(6)
    frozen.flags.writeable = False
    with pytest.raises(cooparm.ShapeError, match="writeable"):
        ctrl.step(0.0, q, q, out=frozen)
    assert ctrl.last is None  # nothing was stepped
    with pytest.raises(cooparm.ShapeError):
        ctrl.step_many([0.0, 0.1], np.zeros((3, 6)), np.zeros((3, 6)))
    with pytest.raises(cooparm.ConfigError, match="gian"):
        cooparm.Osmc({"controller": {"gian": "exact"}})
    with pytest.raises(cooparm.InvalidInputError, match="payload"):
        cooparm.Sdre(None, payload=-1.0)
    with pytest.raises(cooparm.ModelError):
        cooparm.Payload(-1.0)
    with pytest.raises(cooparm.ModelError):
        # Violates I1 + I2 >= I3: no rigid body has these principal moments.
        cooparm.Payload(1.0, np.diag([1.0, 1.0, 3.0]))
    with pytest.raises(cooparm.ShapeError):
        cooparm.Payload(1.0, np.eye(2))
    with pytest.raises(cooparm.InvalidInputError, match="balance"):
        cooparm.LoadDistribution(ctrl.robot).distribute(q, 0 * q, 0 * q, np.zeros(6),
                                                        np.zeros(3), balance="torque")
    with pytest.raises(cooparm.ModelError):
        cooparm.LoadDistribution(ctrl.robot, [np.eye(3), -np.eye(3)])
