"""The second plant: cooparm's controllers in MuJoCo (``cooparm.mujoco``).

MuJoCo is a test dependency (py/pyproject.toml, extra ``test``), so these
tests run wherever the suite runs. What they compare against: cooparm's own
model and plant (an independent rigid-body implementation, here the thing
under test is MuJoCo's agreement with it), and physical laws (mass-matrix
scaling under a uniform mass deviation, static equilibrium of the payload).
"""

import importlib.util
import math
import re
from pathlib import Path

import numpy as np
import pytest

import cooparm
import cooparm.mujoco as cm
from real_robots import ROBOTS, urdf_path

ROOT = Path(__file__).resolve().parents[2]
NOMINAL = {"uncertainty": {"mass": 0.0, "inertia": 0.0, "friction": 0.0, "payload": 0.0}}


def scout_states(rng, n):
    robot = cooparm.Robot.scout()
    lo, hi = robot.joint_limits
    for _ in range(n):
        yield rng.uniform(np.maximum(lo, -2.0), np.minimum(hi, 2.0)), rng.uniform(-2.0, 2.0, 6)


def test_open_loop_model_equals_cooparm(rng):
    """Mass matrix, bias forces C qd + G and end-effector positions of
    MuJoCo's import of the Scout URDF against cooparm's model."""
    ctrl = cooparm.Osmc(NOMINAL, payload=0.0)
    plant = cm.Plant(ctrl, 0.0, attachment="none")
    robot = cooparm.Robot.scout()
    for q, qd in scout_states(rng, 20):
        plant.set_joints(q, qd)
        np.testing.assert_allclose(plant.mass_matrix(), robot.mass_matrix(q), rtol=0, atol=1e-12)
        np.testing.assert_allclose(plant.bias(), robot.rnea(q, qd, np.zeros(6)), rtol=0, atol=1e-12)
        for e, ee in enumerate(robot.end_effectors):
            p, _ = robot.forward_kinematics(q, ee)
            np.testing.assert_allclose(plant.ee_positions()[e], p, rtol=0, atol=1e-12)


def _mujoco_import(urdf):
    """MuJoCo's import of a maker's URDF as the plant imports it
    (``_spec_from_urdf``), without its collision meshes (contacts are off)
    and without the inertia of links whose inertia matrix has a negative
    eigenvalue (MuJoCo refuses them; in example-robot-data these are TIAGo's
    two antenna links, welded to its fixed base, so they move with nothing;
    had one moved, M and the bias forces below would disagree)."""
    text = re.sub(r"<collision\b.*?</collision>", "", urdf, flags=re.S)

    def drop_bad_inertia(link):
        m = re.search(r'<inertia\s+([^>]*)/>', link.group(0))
        if not m:
            return link.group(0)
        v = dict(re.findall(r'(\w+)="([^"]*)"', m.group(1)))
        i = np.array([[v["ixx"], v["ixy"], v["ixz"]], [v["ixy"], v["iyy"], v["iyz"]],
                      [v["ixz"], v["iyz"], v["izz"]]], dtype=float)
        if np.linalg.eigvalsh(i).min() >= 0.0:
            return link.group(0)
        return re.sub(r"<inertial\b.*?</inertial>", "", link.group(0), flags=re.S)

    text = re.sub(r"<link\b[^>]*>.*?</link>", drop_bad_inertia, text, flags=re.S)
    return cm._spec_from_urdf(text).compile()


@pytest.mark.parametrize("name", [n for n in ROBOTS if n != "torso_tree"])
def test_open_loop_real_robots_equal_cooparm(name):
    """The makers' URDFs (example-robot-data): MuJoCo's mass matrix, bias
    forces and end-effector positions on the moving joints, with cooparm's
    locked joints held at cooparm's values, equal cooparm's to 1e-12 of their
    size at random states."""
    import mujoco

    path = urdf_path(name)
    _, ees, locks = ROBOTS[name]
    robot = cooparm.Robot.from_urdf(path, ees, locked=locks)
    model = _mujoco_import(path.read_text())
    data = mujoco.MjData(model)
    dof = np.array([model.jnt_dofadr[model.joint(n).id] for n in robot.joint_names])
    qadr = np.array([model.jnt_qposadr[model.joint(n).id] for n in robot.joint_names])
    lo, hi = robot.joint_limits
    lo, hi = np.maximum(lo, -math.pi), np.minimum(hi, math.pi)
    r = np.random.default_rng(len(name))

    def close(ours, theirs):
        np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-12 * max(1.0, np.abs(theirs).max()))

    for _ in range(10):
        q, qd = r.uniform(lo, hi), r.uniform(-1, 1, robot.dof)
        data.qpos[:] = 0.0
        data.qvel[:] = 0.0
        for joint, _, value, _ in robot.locked_joints:
            data.qpos[model.jnt_qposadr[model.joint(joint).id]] = value
        data.qpos[qadr], data.qvel[dof] = q, qd
        mujoco.mj_forward(model, data)
        full = np.zeros((model.nv, model.nv))
        mujoco.mj_fullM(model, data, full)
        close(robot.mass_matrix(q), full[np.ix_(dof, dof)])
        close(robot.rnea(q, qd, np.zeros(robot.dof)), data.qfrc_bias[dof])
        for ee in ees:
            close(robot.forward_kinematics(q, ee)[0], data.xpos[model.body(ee).id])


def test_plant_deviations_scale_the_dynamics(rng):
    """+10 % on every link's mass and rotational inertia (centres of mass
    fixed) scales M and C qd + G by exactly 1.1, since both are linear in
    the inertial parameters; friction coefficients scale by 1.2."""
    ctrl = cooparm.Osmc(None, payload=0.0)
    cfg = cooparm.default_config()["uncertainty"]
    assert cfg["mass"] == cfg["inertia"] == 0.1 and cfg["friction"] == 0.2
    plant = cm.Plant(ctrl, 0.0, attachment="none")
    robot = cooparm.Robot.scout()
    for q, qd in scout_states(rng, 5):
        plant.set_joints(q, qd)
        np.testing.assert_allclose(plant.mass_matrix(), 1.1 * robot.mass_matrix(q), rtol=1e-12,
                                   atol=1e-15)
        np.testing.assert_allclose(plant.bias(), 1.1 * robot.rnea(q, qd, np.zeros(6)),
                                   rtol=1e-12, atol=1e-14)
    bv, bd, _, _ = robot.friction_parameters
    np.testing.assert_allclose(plant.model.dof_damping[plant.dadr], 1.2 * bv, rtol=1e-15)
    np.testing.assert_allclose(plant.model.dof_frictionloss[plant.dadr], 1.2 * bd, rtol=1e-15)
    # Nothing limits the joints or the actuator force but eq (52).
    assert not plant.model.jnt_limited.any()
    assert not plant.model.jnt_actfrclimited.any()


def test_actuators_are_clipped_to_the_motor_envelope(rng):
    ctrl = cooparm.Osmc(None, payload=0.0)
    plant = cm.Plant(ctrl, 0.0, attachment="none")
    robot = cooparm.Robot.scout()
    for q, qd in scout_states(rng, 10):
        plant.set_joints(q, qd)
        tau = rng.uniform(-3.0, 3.0, 6)
        plant.apply(tau)
        clipped, _ = robot.clip_torques(tau, qd)
        np.testing.assert_allclose(plant.data.ctrl[plant.actuator_ids], clipped, rtol=0,
                                   atol=1e-15)


def test_payload_body_has_the_configured_mass_and_inertia():
    inertia = [[2e-3, 0, 0], [0, 3e-3, 0], [0, 0, 4e-3]]
    cfg = {"payload": {"inertia": inertia}, "uncertainty": {"payload": 0.1}}
    ctrl = cooparm.Osmc(cfg, payload=0.5)
    plant = cm.Plant(ctrl, 0.5, attachment="rigid")
    b = plant.model.body("payload")
    assert b.mass[0] == pytest.approx(0.55, rel=1e-15)
    np.testing.assert_allclose(np.sort(b.inertia), [2e-3, 3e-3, 4e-3], rtol=1e-12)
    assert "<freejoint" in plant.mjcf or 'type="free"' in plant.mjcf


def test_bad_arguments_are_value_errors():
    ctrl = cooparm.Osmc(None, payload=0.1)
    with pytest.raises(cooparm.InvalidInputError, match="attachment"):
        cm.Plant(ctrl, 0.1, attachment="glue")
    with pytest.raises(cooparm.InvalidInputError, match="friction"):
        cm.Plant(ctrl, 0.1, friction="magic")
    v_ropes = cooparm.Osmc({"payload": {"rope_attachments": [[0, 0.15, 0], [0, -0.15, 0]]}},
                           payload=0.1)
    with pytest.raises(cooparm.InvalidInputError, match="rope_length"):
        cm.Plant(v_ropes, 0.1, attachment="ropes", rope_length=0.1)
    with pytest.raises(cooparm.InvalidInputError, match="attachment"):
        cm.Plant(cooparm.Osmc({"payload": {"attachment": "halved"}}), 0.1)
    with pytest.raises(cooparm.InvalidInputError, match="payload"):
        cm.Plant(ctrl, -1.0)
    with pytest.raises(ValueError, match="controller"):
        cm.simulate(controller="pid")
    with pytest.raises(cooparm.InvalidInputError, match="control_rate"):
        cm.simulate(None, payload=0.0, attachment="none", timestep=3e-4)


def hold_at_start(plant, ctrl, seconds):
    """The controller holding the path's start (its reference at t = 0: at
    rest) for ``seconds``, at the control rate."""
    rate = plant.config["simulation"]["control_rate"]
    sub = int(round(1.0 / (rate * plant.model.opt.timestep)))
    r0 = ctrl.reference(0.0)
    plant.reset(r0["q"], r0["qd"])
    for _ in range(int(seconds * rate)):
        tau = ctrl.step(0.0, plant.q, plant.qd)
        plant.hold(tau, sub)
    import mujoco
    mujoco.mj_forward(plant.model, plant.data)


def test_rigid_at_rest_the_grippers_carry_the_payload_weight():
    """Static equilibrium with the controller holding the start: the forces
    the payload puts on the grippers add up to its weight, within 1 %."""
    m = 0.5
    ctrl = cooparm.Osmc(None, payload=m)
    plant = cm.Plant(ctrl, m, attachment="rigid")
    hold_at_start(plant, ctrl, 1.0)
    weight = plant.payload_mass * cooparm.GRAVITY
    f = plant.grip_forces()
    total = f.sum(axis=0)
    assert abs(-total[2] - weight) <= 0.01 * weight, (total, weight)
    assert np.all(np.abs(total[:2]) <= 0.01 * weight), total
    # Both grippers carry a share: the grasp is closed on both sides.
    assert np.all(-f[:, 2] > 0.3 * weight), f


def test_ropes_at_rest_carry_the_payload_weight():
    """The basket hanging from grippers held still (the arms' joints given
    an armature of 1e3 kg m^2, so no torque moves them): the two rope
    tensions' vertical parts add up to the weight within 1 %, their
    horizontal parts cancel, and the payload hangs at rest."""
    import mujoco

    m = 0.5
    ctrl = cooparm.Osmc(None, payload=m)
    plant = cm.Plant(ctrl, m, attachment="ropes")
    plant.model.dof_armature[plant.dadr] = 1e3
    r0 = ctrl.reference(0.0)
    plant.reset(r0["q"], r0["qd"])
    plant.hold(np.zeros(6), 2000)
    mujoco.mj_forward(plant.model, plant.data)
    weight = plant.payload_mass * cooparm.GRAVITY
    tension = plant.rope_tensions()
    ee = plant.ee_positions()
    ties = np.array([plant.data.site_xpos[plant.model.site(f"tie_{a}").id]
                     for a in ("right", "left")])
    vertical = tension * (ee[:, 2] - ties[:, 2]) / np.linalg.norm(ee - ties, axis=1)
    assert abs(vertical.sum() - weight) <= 0.01 * weight, (tension, weight)
    total = plant.grip_forces().sum(axis=0)
    assert np.all(np.abs(total[:2]) <= 0.01 * weight), total
    assert np.all(tension > 0.3 * weight)
    assert np.linalg.norm(plant.data.qvel) < 1e-3


def run_both(config, payload, attachment):
    ours = cooparm.simulate(config, controller="osmc", payload=payload, timing="sampled")
    theirs = cm.simulate(config, controller="osmc", payload=payload, attachment=attachment)
    return ours, theirs


def test_closed_loop_without_payload_tracks_like_cooparms_plant():
    """OSMC at 1 kHz on the Z path: the largest end-effector error in MuJoCo
    within 10 % (or 0.1 mm) of cooparm's sampled plant. Nothing is held: the
    split of a zero wrench is the halved one (no internal force), since the
    eq-46 optimum commands an internal force even on a massless rigid
    payload, which MuJoCo's free grippers would take as a disturbance."""
    ours, theirs = run_both({"payload": {"distribution": "halved"}}, 0.0, "none")
    assert theirs["failure"] is None
    assert len(theirs["t"]) == len(ours["t"])
    a, b = max(ours["max_error"]), max(theirs["max_error"])
    assert abs(a - b) <= max(0.1 * a, 1e-4), (a, b)
    assert theirs["cost"]["wall_s"] < 60.0


def test_rigid_half_kilo_error_traces_agree():
    """0.5 kg held rigidly. The largest E(t) of both plants within 20 %, and
    the vertical error traces (the direction of the payload's weight, loaded
    alike in both) within 20 % of cooparm's largest. The horizontal ones
    differ by construction: MuJoCo's payload closes the kinematic chain and
    holds the grippers its width apart, where cooparm's plant imposes the
    load-distribution forces on two free arms (docs/reproduction.md)."""
    ours, theirs = run_both(None, 0.5, "rigid")
    assert ours["ee_error_norm"].shape == theirs["ee_error_norm"].shape
    a, b = max(ours["max_error"]), max(theirs["max_error"])
    assert abs(a - b) <= 0.2 * a, (a, b)
    z_ours, z_theirs = ours["ee_error"][:, :, 2], theirs["ee_error"][:, :, 2]
    scale = np.abs(z_ours).max()
    assert np.abs(z_ours - z_theirs).max() <= 0.2 * scale, (np.abs(z_ours - z_theirs).max(), scale)
    # The closed chain: the grippers stay the payload's width apart in
    # MuJoCo (to the constraint's compliance), not in cooparm's plant.
    width = np.linalg.norm(np.subtract(*cooparm.default_config()["path"]["grip_offsets"]))

    def gap(run):
        return np.linalg.norm(run["ee_position"][:, 1] - run["ee_position"][:, 0], axis=1)

    assert np.abs(gap(theirs) - width).max() < 1e-5
    assert np.abs(gap(ours) - width).max() > 1e-4
    # MuJoCo's constraint forces carry the weight along the path.
    weight = 0.5 * cooparm.GRAVITY
    mean_z = -theirs["grip_force"][:, :, 2].sum(axis=1).mean()
    assert abs(mean_z - weight) < 0.1 * weight


def test_rigid_half_kilo_halved_split_error_traces_agree():
    """0.5 kg held rigidly, the payload's wrench halved between the arms
    (no internal force commanded or imposed): E(t) of both plants agree
    within 20 % of cooparm's largest at every control instant. With the
    eq-46 split they do not (docs/reproduction.md): cooparm's plant imposes
    its internal force, computed on the heavier plant, on two free arms,
    which MuJoCo's closed chain absorbs."""
    ours, theirs = run_both({"payload": {"distribution": "halved"}}, 0.5, "rigid")
    assert theirs["failure"] is None
    scale = max(ours["max_error"])
    diff = np.abs(ours["ee_error_norm"] - theirs["ee_error_norm"]).max()
    assert diff <= 0.2 * scale, (diff, scale)


def test_closed_chain_half_kilo_error_traces_agree():
    """0.5 kg held rigidly with the default eq-46 split, both plants closing
    the chain (cooparm's ``closed_chain`` plant, MuJoCo's connect
    equalities): E(t) agree within 20 % of cooparm's largest at every
    control instant, both hold the grippers the payload's width apart, and
    their grip forces carry the weight alike."""
    cfg = {"payload": {"attachment": "closed_chain"}}
    ours, theirs = run_both(cfg, 0.5, None)
    assert theirs["failure"] is None and ours["failure"] is None
    scale = max(ours["max_error"])
    diff = np.abs(ours["ee_error_norm"] - theirs["ee_error_norm"]).max()
    assert diff <= 0.2 * scale, (diff, scale)
    width = np.linalg.norm(np.subtract(*cooparm.default_config()["path"]["grip_offsets"]))
    for run in (ours, theirs):
        gap = np.linalg.norm(run["ee_position"][:, 1] - run["ee_position"][:, 0], axis=1)
        assert np.abs(gap - width).max() < 1e-5
    weight = 0.5 * cooparm.GRAVITY
    for forces in (ours["load_force"], theirs["grip_force"]):
        assert abs(-forces[:, :, 2].sum(axis=1).mean() - weight) < 0.05 * weight


def test_recording_has_cooparms_channels_and_the_plants(tmp_path):
    spec = importlib.util.spec_from_file_location("check_mcap", ROOT / "scripts" / "check_mcap.py")
    checker = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(checker)
    out = tmp_path / "mujoco.mcap"
    cfg = {"path": {"z": {"duration": 0.5}}}
    run = cm.simulate(cfg, payload=0.3, attachment="rigid", out=str(out))
    topics = ["/joint_states", "/joints", "/end_effector", "/torque", "/sliding_surface",
              "/load_share", "/payload", "/grip_force"]
    assert checker.check(out, topics, ROOT / "docs" / "foxglove-layout.json") == []
    rec = cooparm.read_mcap(out)
    np.testing.assert_allclose(rec["/joints"]["q"], run["q"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(rec["/grip_force"]["right.force"], run["grip_force"][:, 0],
                               rtol=0, atol=1e-9)
    np.testing.assert_allclose(rec["/payload"]["position"], run["payload_position"], rtol=0,
                               atol=1e-12)


def test_dlcc_coarse_bracket_matches_cooparm():
    """The DLCC search in MuJoCo on a coarse grid (CI budget): the same
    answer as cooparm's sampled search on that grid, within 5 % or one
    refinement step; the SDRE with Table IV's weights fails at once in both
    (unstable at 1 kHz)."""
    cfg = {"dlcc": {"step": 0.5, "refinement": 0.1, "max_payload": 1.5},
           "simulation": {"control": "sampled"}}
    ours = {r["controller"]: r for r in cooparm.dlcc(cfg)}
    theirs = {r["controller"]: r for r in cm.dlcc(cfg, attachment="rigid")}
    a, b = ours["osmc"]["dlcc"], theirs["osmc"]["dlcc"]
    assert a is not None and b is not None
    assert abs(a - b) <= max(0.05 * a, 0.1 + 1e-9), (a, b)
    assert ours["sdre"]["dlcc"] is None and theirs["sdre"]["dlcc"] is None
    assert theirs["sdre"]["trials"][0]["binding"] in ("torque", "error_tolerance", "numerical")


#: Both ropes tied at the payload's centre: a V from the grippers.
V_ROPES = {"payload": {"rope_attachments": [[0.0, 0.15, 0.0], [0.0, -0.15, 0.0]]}}


def test_ropes_closed_loop_runs_away_and_stop_ends_the_run():
    """The basket on a V of ropes with OSMC fed forward the modelled split
    (not the measured forces): it does not describe the ropes' inward pull and the
    base joints run away (docs/reproduction.md). ``stop=True`` ends the run
    at the DLCC rules' first failure, the records up to it; without it the
    run goes on to the path's end, the arms far off it."""
    run = cm.simulate(V_ROPES, controller="osmc", payload=0.5, attachment="ropes", stop=True,
                      feed_grip_forces=False)
    f = run["failure"]
    assert f is not None and f["binding"] in ("error_tolerance", "torque", "numerical"), f
    assert run["simulated_time"] < 2.0
    assert len(run["t"]) == int(round(run["simulated_time"] * 1000)) + 1
    assert run["ee_error_norm"][-1].max() > 0.01
    base = [0, 3]
    assert np.abs(run["q"][-1, base] - run["q_des"][-1, base]).max() > 0.02
    full = cm.simulate(V_ROPES, controller="osmc", payload=0.5, attachment="ropes",
                       feed_grip_forces=False)
    assert full["simulated_time"] == pytest.approx(
        cooparm.default_config()["path"]["z"]["duration"])
    assert full["ee_error_norm"].max() > 10 * run["ee_error_norm"][-1].max()


def test_ropes_closed_loop_tracks_with_measured_grip_forces():
    """The basket (0.5 kg on 0.2 m ropes) with OSMC fed the rope forces
    MuJoCo puts on the grippers at each control instant: the Z path is
    tracked within the DLCC error tolerance, the trial passes, and the
    ropes carry the weight on average."""
    run = cm.simulate(None, controller="osmc", payload=0.5, attachment="ropes", stop=True)
    assert run["feed_grip_forces"]
    tol = cooparm.default_config()["dlcc"]["error_tolerance"]
    assert run["failure"] is None, run["failure"]
    assert max(run["max_error"]) <= tol
    weight = 0.5 * cooparm.GRAVITY
    mean_z = -run["grip_force"][:, :, 2].sum(axis=1).mean()
    assert abs(mean_z - weight) < 0.1 * weight, (mean_z, weight)
    # The controller's feed-forward is the measured force (read before the
    # step's command, recorded after it), not eq (46).
    diff = run["load_force"] - run["grip_force"]
    assert np.sqrt((diff ** 2).mean()) < 0.01 * weight


def test_measured_grip_forces_bad_shape():
    ctrl = cooparm.Osmc(None, payload=0.1)
    r0 = ctrl.reference(0.0)
    with pytest.raises(cooparm.ShapeError, match="grip_forces"):
        ctrl.step(0.0, r0["q"], r0["qd"], grip_forces=np.zeros(3))
    with pytest.raises(cooparm.NonFiniteError, match="grip_forces"):
        ctrl.step(0.0, r0["q"], r0["qd"], grip_forces=np.full((2, 3), np.nan))


def trace(errors, masks):
    """A hand-made trace at 1 kHz: E(t) per arm (N, 2), the clipping masks
    (N,) as (N, 6) booleans, torques 2 + j N m commanded against the
    envelope [-1, 1] N m."""
    n = len(errors)
    clipped = np.array([[bool(m & (1 << j)) for j in range(6)] for m in masks])
    return dict(t=np.arange(n) * 1e-3, ee_error_norm=np.asarray(errors, dtype=float),
                clipped=clipped, torque_unclipped=np.tile(2.0 + np.arange(6.0), (n, 1)),
                torque_min=-np.ones((n, 6)), torque_max=np.ones((n, 6)))


def monitor(criterion, max_saturation_time=0.05):
    return cooparm.TrialMonitor({"dlcc": {"error_tolerance": 0.01, "torque_criterion": criterion,
                                          "max_saturation_time": max_saturation_time}})


def test_trial_monitor_fails_each_criterion_where_it_should():
    """Hand-made traces that each fail exactly one rule, the expected row
    worked out by hand: E(t) above 1 cm (at exactly 1 cm it passes), the
    same while clipped (bound by the torque), any clipping under
    ``envelope``, more than 2.5 ms clipped under ``saturation_time``."""
    names = cooparm.Robot.scout().joint_names
    ees = cooparm.Robot.scout().end_effectors
    error = trace([[0, 0.005], [0, 0.01], [0.001, 0.009], [0.002, 0.0101]], [0, 0, 0, 0])
    for criterion in ("clip", "envelope", "saturation_time"):
        f = monitor(criterion).judge(**error)
        assert (f["index"], f["binding"], f["place"]) == (3, "error_tolerance", ees[1]), f
        assert f["t"] == pytest.approx(3e-3)
        assert f["message"].startswith("E = 10.10 mm > 10.00 mm"), f
    clipped = trace([[0, 0], [0, 0], [0.02, 0]], [0b10, 0, 0b100])
    f = monitor("clip").judge(**clipped)
    assert (f["index"], f["binding"], f["place"]) == (2, "torque", ees[0]), f
    assert f["message"].endswith(f"while {names[2]} clipped"), f
    torque = trace([[0, 0]] * 5, [0, 0b1000, 0b1000, 0, 0b100])
    assert monitor("clip").judge(**torque) is None
    f = monitor("envelope").judge(**torque)
    assert (f["index"], f["binding"], f["place"]) == (1, "torque", names[3]), f
    assert "commanded torque 5.000 N m" in f["message"], f
    f = monitor("saturation_time", 2.5e-3).judge(**torque)
    assert (f["index"], f["place"]) == (4, names[2]), f
    assert monitor("saturation_time", 3.5e-3).judge(**torque) is None


def test_trial_monitor_bad_arguments():
    m = monitor("clip")
    good = trace([[0, 0]] * 3, [0, 0, 0])
    with pytest.raises(cooparm.ShapeError, match="ee_error_norm"):
        m.judge(**{**good, "ee_error_norm": np.zeros((3, 3))})
    with pytest.raises(cooparm.ShapeError, match="clipped"):
        m.judge(**{**good, "clipped": np.zeros((2, 6))})
    with pytest.raises(cooparm.InvalidInputError, match="clipped"):
        m.judge(**{**good, "clipped": np.full((3, 6), 0.5)})
    with pytest.raises(cooparm.NonFiniteError, match="t"):
        m.judge(**{**good, "t": [0.0, np.nan, 2e-3]})
    with pytest.raises(ValueError, match="max_saturation_time"):
        monitor("saturation_time", 0.0)
    with pytest.raises(cooparm.ConfigError):
        cooparm.TrialMonitor({"dlcc": {"torque_criterion": "never"}})
    ctrl = cooparm.Osmc(None, payload=0.1)
    r0 = ctrl.reference(0.0)
    ctrl.step(0.0, r0["q"], r0["qd"])
    with pytest.raises(cooparm.ShapeError, match="ee_error_norm"):
        m.observe(np.zeros(3), ctrl.last)


def judged(m, run):
    keys = ("t", "ee_error_norm", "clipped", "torque_unclipped", "torque_min", "torque_max")
    return m.judge(**{k: run[k] for k in keys})


def test_both_searches_judge_trials_with_one_predicate():
    """The failing trial of cooparm's own search (its recorded trace, every
    control instant) and a MuJoCo trial stopped by ``cooparm.mujoco``: the
    binding's predicate over each trace finds each run's own failure, at
    its last row (the SDRE at Table IV's weights, which fails at once at
    1 kHz)."""
    cfg = {"controller": {"which": "sdre"}, "simulation": {"control": "sampled"},
           "dlcc": {"max_payload": 0.1}}
    m = cooparm.TrialMonitor(cfg)
    assert m.period == pytest.approx(1e-3)
    rust = cooparm.dlcc(cfg, record=True)[0]
    ff = rust["first_fail"]
    assert rust["failure"] is not None
    f = judged(m, ff)
    assert f["index"] == len(ff["t"]) - 1
    assert {k: f[k] for k in ("binding", "t", "place", "message")} == ff["failure"] == rust["failure"]
    run = cm.simulate(cfg, "sdre", 0.1, attachment="rigid", stop=True)
    f = judged(m, run)
    assert run["failure"] is not None and f["index"] == len(run["t"]) - 1
    assert {k: f[k] for k in ("binding", "t", "place", "message")} == run["failure"]


@pytest.mark.parametrize("ties", ["vertical", "V"])
def test_ropes_both_plants_agree(ties):
    """The basket (0.5 kg on 0.2 m ropes, tied below each gripper or both at
    the centre) in cooparm's rope plant and in MuJoCo's tendons, both with
    the controller fed the rope forces at the grippers: the largest E(t)
    within 10 %, the traces within 20 % of the largest, and the ropes carry
    the weight on average in both."""
    config = {"payload": {"attachment": "ropes"}}
    if ties == "V":
        config["payload"].update(V_ROPES["payload"])
    ours = cooparm.simulate(config, controller="osmc", payload=0.5, timing="sampled")
    theirs = cm.simulate(config, controller="osmc", payload=0.5)
    a = ours["ee_error_norm"].max()
    b = theirs["ee_error_norm"].max()
    assert abs(a - b) <= 0.10 * a, (a, b)
    ours_trace = np.interp(theirs["t"], ours["t"], ours["ee_error_norm"].max(axis=1))
    trace = np.abs(ours_trace - theirs["ee_error_norm"].max(axis=1)).max()
    assert trace <= 0.20 * a, (trace, a)
    weight = 0.5 * cooparm.GRAVITY
    for z in (ours["load_force"][:, :, 2], theirs["grip_force"][:, :, 2]):
        assert abs(-z.sum(axis=1).mean() - weight) < 0.02 * weight
