"""The two-Panda example (``examples/two_pandas``: 2 x 7 joints carrying a
box) from Python: ``cooparm.simulate`` and ``cooparm.dlcc`` run it as the
CLI does, sized by the robot, and so does the physical limit; what only
the Scout runs (its fixed-size controller objects) raises an error naming
the robot's layout."""

from pathlib import Path
import tomllib

import numpy as np
import pytest

import cooparm

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "two_pandas" / "config.toml"


def pandas_config(tmp_path, controller="", extra=""):
    """The example as a file outside its directory (its relative URDF paths
    made absolute), with `controller` keys added to its `[controller]` and
    `extra` TOML appended."""
    text = EXAMPLE.read_text().replace('"../../crates/', f'"{ROOT}/crates/')
    assert text.count("\n[controller]\n") == 1
    text = text.replace("\n[controller]\n", f"\n[controller]\n{controller}\n")
    f = tmp_path / "two_pandas.toml"
    f.write_text(text + "\n" + extra)
    return str(f)


def test_simulate_runs_the_two_pandas_at_their_sizes():
    r = cooparm.simulate(str(EXAMPLE), controller="osmc", payload=0.0, timing="sampled")
    n = len(r["t"])
    assert n > 1000
    for k in ("q", "qd", "q_des", "torque", "s"):
        assert r[k].shape == (n, 14), k
    assert r["ee_position"].shape == (n, 2, 3)
    assert r["joint_names"][0] == "right_panda_joint1"
    assert r["joint_names"][13] == "left_panda_joint7"
    assert r["end_effectors"] == ["right_panda_hand", "left_panda_hand"]
    np.testing.assert_allclose(
        r["ee_error_norm"], np.linalg.norm(r["ee_position"] - r["ee_desired"], axis=2),
        atol=1e-12)
    assert r["failure"] is None
    assert np.max(r["ee_error_norm"]) < 0.01
    # The hands hold the box 0.3 m apart (the example's grip offsets).
    gap = np.linalg.norm(r["ee_desired"][:, 1] - r["ee_desired"][:, 0], axis=1)
    np.testing.assert_allclose(gap, 0.3, atol=1e-12)


def test_dlcc_of_the_two_pandas_names_the_binding_joint(tmp_path):
    config = pandas_config(
        tmp_path, controller='which = "osmc"', extra='[simulation]\ncontrol = "sampled"\n')
    (r,) = cooparm.dlcc(config)
    assert (r["controller"], r["timing"]) == ("osmc", "sampled")
    assert r["dlcc"] is not None and 1.0 < r["dlcc"] < 40.0 and not r["reached_max"]
    f = r["failure"]
    assert f["t"] > 0.0
    assert "panda_joint" in f["message"], f["message"]
    passed = [t["payload"] for t in r["trials"] if t["passed"]]
    failed = [t["payload"] for t in r["trials"] if not t["passed"]]
    assert max(passed) == pytest.approx(r["dlcc"]) and min(failed) > r["dlcc"]


def test_physical_limit_of_the_two_pandas_binds_a_panda_joint_on_its_envelope():
    limit = cooparm.physical_limit(str(EXAMPLE))
    assert 1.0 < limit["payload"] < 100.0
    assert limit["joint"].startswith(("right_panda_joint", "left_panda_joint"))
    duration = tomllib.loads(EXAMPLE.read_text())["path"]["line"]["duration"]
    assert 0.0 <= limit["t"] <= duration
    # The binding torque is the URDF's effort limit of that joint (the
    # envelope's stall torque) or the speed-reduced torque below it.
    assert 0.0 < abs(limit["torque"]) <= 87.0 + 1e-9


def test_what_only_the_scout_runs_names_the_layout():
    with pytest.raises(cooparm.CooparmError, match="2 arms of 7 joints"):
        cooparm.Osmc(str(EXAMPLE))
