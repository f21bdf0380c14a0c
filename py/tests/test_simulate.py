"""Simulation from Python, the MCAP file of the CLI read with the official
`mcap` package and checked by scripts/check_mcap.py (every message against
its channel's JSON Schema), and GIL release."""

import importlib.util
import json
import os
import re
import subprocess
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import cooparm

ROOT = Path(__file__).resolve().parents[2]
# The SDRE baseline on the continuous loop: the quickest full run (about 1 s).
FAST = dict(controller="sdre", timing="continuous")


def cli():
    env = os.environ.get("COOPARM_BIN")
    path = Path(env) if env else ROOT / "target" / "release" / "cooparm"
    if not path.exists():
        if env:
            pytest.fail(f"COOPARM_BIN={env} does not exist")
        pytest.skip(f"the cooparm CLI is not built ({path}); build it with "
                    "`cargo build --release --bin cooparm` or set COOPARM_BIN")
    return path


def test_default_config_round_trip(tmp_path):
    c = cooparm.default_config()
    assert set(c) == {"robot", "path", "payload", "controller", "uncertainty", "simulation",
                      "dlcc", "output"}
    toml_text = cooparm.config_to_toml(c)
    f = tmp_path / "c.toml"
    f.write_text(toml_text)
    assert json.loads(cooparm._core.config_json(path=str(f))) == c
    assert json.loads(cooparm._core.config_json(json=json.dumps(c))) == c


def test_simulate_arrays():
    r = cooparm.simulate(**FAST)
    n = len(r["t"])
    assert n > 1000 and r["t"].dtype == np.float64
    for k in ("q", "qd", "q_des", "qd_des", "torque", "torque_unclipped", "s"):
        assert r[k].shape == (n, 6), k
    assert r["clipped"].dtype == bool
    assert r["ee_position"].shape == (n, 2, 3) and r["ee_error_norm"].shape == (n, 2)
    np.testing.assert_allclose(
        r["ee_error_norm"], np.linalg.norm(r["ee_position"] - r["ee_desired"], axis=2), atol=1e-12)
    np.testing.assert_allclose(r["load_share"].sum(axis=1), 100.0, atol=1e-6)
    assert np.all(np.abs(r["torque"]) <= np.maximum(np.abs(r["torque_min"]), np.abs(r["torque_max"])) + 1e-12)
    assert r["failure"] is None
    assert np.max(r["ee_error_norm"]) < 0.01  # the paper's 1 cm
    # A dict config changes the run: a slower recording rate.
    r2 = cooparm.simulate({"output": {"record_rate": 100.0}}, **FAST)
    assert abs(len(r2["t"]) - (n - 1) / 10 - 1) <= 1


def test_internal_force_is_the_pull_along_the_grip_line():
    """The run's internal force against its definition in numpy: half the
    difference of the gripper forces along the unit vector from the right
    to the left gripper; a hand-made pull of 2 N per gripper gives +2 N.
    Bad shapes are ShapeErrors."""
    run = cooparm.simulate(None, controller="osmc", payload=0.5)
    f, p = run["load_force"], run["ee_position"]
    e = p[:, 1] - p[:, 0]
    e /= np.linalg.norm(e, axis=1, keepdims=True)
    expected = 0.5 * np.einsum("ij,ij->i", f[:, 0] - f[:, 1], e)
    assert run["internal_force"].shape == (len(run["t"]),)
    np.testing.assert_allclose(run["internal_force"], expected, rtol=0, atol=1e-12)
    assert np.abs(run["internal_force"]).max() > 0.1  # eq (46) squeezes on this path
    line = np.array([[[0.0, -0.15, 0.3], [0.0, 0.15, 0.3]]])
    weight = np.array([0.3, 0.0, -4.0])
    pulled = np.array([[weight + [0.0, 2.0, 0.0], weight - [0.0, 2.0, 0.0]]])
    np.testing.assert_allclose(cooparm.internal_force(pulled, line), [2.0], atol=1e-12)
    with pytest.raises(cooparm.ShapeError, match="ee_position"):
        cooparm.internal_force(pulled, line[:, :1])


def test_simulate_osmc_default():
    """The paper's controller on the default scenario (the CLI's default run)."""
    r = cooparm.simulate()
    assert r["controller"] == "osmc" and r["failure"] is None
    assert np.max(r["ee_error_norm"]) < 0.01


def test_simulate_releases_the_gil():
    """A Python thread keeps running while simulate runs in another thread."""
    ticks = []
    done = threading.Event()

    def work():
        cooparm.simulate(**FAST)
        done.set()

    t = threading.Thread(target=work)
    start = time.perf_counter()
    t.start()
    while not done.is_set():
        ticks.append(time.perf_counter())
        time.sleep(0.001)
    t.join()
    total = time.perf_counter() - start
    gaps = np.diff([start] + ticks + [time.perf_counter()])
    assert total > 0.2, "the run was too short to tell"
    # With the GIL held the main thread would stall for the whole run.
    assert gaps.max() < 0.5 * total, (gaps.max(), total)
    assert len(ticks) > 20


def test_two_simulations_overlap():
    t0 = time.perf_counter()
    cooparm.simulate(**FAST)
    single = time.perf_counter() - t0
    spans = []

    def work():
        a = time.perf_counter()
        cooparm.simulate(**FAST)
        spans.append((a, time.perf_counter()))

    threads = [threading.Thread(target=work) for _ in range(2)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    (a0, a1), (b0, b1) = spans
    overlap = min(a1, b1) - max(a0, b0)
    assert overlap > 0.3 * single, (overlap, single)


def test_cli_mcap_matches_the_run(tmp_path):
    from mcap.reader import make_reader

    out = tmp_path / "run.mcap"
    p = subprocess.run([str(cli()), "simulate", "--controller", "sdre", "--timing", "continuous",
                        "--out", str(out)], capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    m = re.search(r"\((\d+) samples\)", p.stdout + p.stderr)
    assert m, p.stdout
    samples = int(m.group(1))
    run = cooparm.simulate(**FAST)
    assert samples == len(run["t"])
    expected_ns = np.round(run["t"] * 1e9).astype(np.int64)

    per_topic = {}
    with open(out, "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        summary = reader.get_summary()
        assert summary is not None and summary.statistics is not None
        for schema, channel, message in reader.iter_messages():
            assert channel.message_encoding == "json"
            body = json.loads(message.data)  # every message decodes
            assert isinstance(body, dict)
            if "timestamp" in body:
                ts = body["timestamp"]
                assert ts["sec"] * 1_000_000_000 + ts["nsec"] == message.log_time
            per_topic.setdefault(channel.topic, []).append(message.log_time)
        assert sum(summary.statistics.channel_message_counts.values()) == \
            sum(len(v) for v in per_topic.values())
    step_topics = ["/joint_states", "/joints", "/end_effector", "/torque", "/sliding_surface",
                   "/load_share"]
    for topic in step_topics:
        assert topic in per_topic, sorted(per_topic)
        assert len(per_topic[topic]) == samples, topic
        np.testing.assert_array_equal(np.sort(per_topic[topic]), expected_ns)

    # Values: the same run; the CLI and the extension are separate builds, so
    # allow rounding-level drift of the closed loop (the counts and time
    # stamps above are exact).
    close = dict(rtol=1e-6, atol=1e-8)
    data = cooparm.read_mcap(out)
    for topic in step_topics:
        np.testing.assert_array_equal(data[topic]["log_time"], expected_ns)
    np.testing.assert_allclose(data["/joints"]["q"], run["q"], **close)
    np.testing.assert_allclose(data["/torque"]["applied"], run["torque"], **close)
    np.testing.assert_allclose(data["/end_effector"]["right.position"], run["ee_position"][:, 0],
                               **close)
    np.testing.assert_allclose(data["/end_effector"]["left.error_norm"], run["ee_error_norm"][:, 1],
                               **close)
    assert data["/joint_states"]["joints.position"].shape == (samples, 6)


def check_mcap():
    """scripts/check_mcap.py as a module."""
    pytest.importorskip("mcap")
    pytest.importorskip("jsonschema")
    spec = importlib.util.spec_from_file_location("check_mcap", ROOT / "scripts" / "check_mcap.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def one_channel_file(path, topic, schema, messages):
    """An MCAP file of one channel with `schema` (an mcap Schema record),
    carrying `messages` (dicts) at 1 ms intervals."""
    from mcap.writer import Writer

    with open(path, "wb") as f:
        w = Writer(f)
        w.start()
        sid = w.register_schema(name=schema.name, encoding=schema.encoding, data=schema.data)
        cid = w.register_channel(topic=topic, message_encoding="json", schema_id=sid)
        for k, m in enumerate(messages):
            ns = k * 1_000_000
            body = dict(m, timestamp={"sec": 0, "nsec": ns})
            w.add_message(channel_id=cid, log_time=ns, publish_time=ns,
                          data=json.dumps(body).encode())
        w.finish()


def test_cli_mcap_messages_match_their_schemas(tmp_path, capsys):
    """Every message of the CLI's recording is valid against its channel's
    schema (and the rest of check_mcap.py holds); the check fails on a
    message that violates the schema it came with."""
    from mcap.reader import make_reader

    checker = check_mcap()
    out = tmp_path / "run.mcap"
    p = subprocess.run([str(cli()), "simulate", "--controller", "sdre", "--timing", "continuous",
                        "--out", str(out)], capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert checker.check(out, ["/joints", "/torque"], ROOT / "docs" / "foxglove-layout.json") == []

    with open(out, "rb") as f:
        schema, _, message = next(make_reader(f).iter_messages(topics=["/joints"]))
    valid = json.loads(message.data)
    bad = dict(valid, q=["not a number"] + valid["q"][1:])
    missing = {k: v for k, v in valid.items() if k != "q_error"}

    def schema_problems(messages):
        path = tmp_path / "one.mcap"
        one_channel_file(path, "/joints", schema, messages)
        return [p for p in checker.check(path, []) if "violate" in p]

    assert schema_problems([valid]) == []
    for wrong, where in [(bad, "/q/0"), (missing, "'q_error' is a required property")]:
        problems = schema_problems([valid, wrong])
        assert len(problems) == 1, problems
        assert problems[0].startswith("/joints: message 2 violates schema cooparm.Joints"), problems
        assert where in problems[0], problems
    capsys.readouterr()


def test_read_mcap_rejects_a_corrupt_file(tmp_path):
    pytest.importorskip("mcap")
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(b"\x89MCAP0\r\n" + b"\x00" * 64)
    with pytest.raises(Exception):
        cooparm.read_mcap(bad)


def test_a_bad_name_gives_one_message_everywhere(tmp_path):
    """``controller=``, ``timing=`` and the configuration's named keys are read
    by the one parser in dlcc: Python, the CLI and a TOML file refuse a bad
    name with the same message, listing the same accepted names."""
    cases = [
        (dict(controller="pid"), ["simulate", "--controller", "pid"],
         "controller must be one of 'osmc', 'sdre' (got 'pid')"),
        (dict(timing="hourly"), ["simulate", "--timing", "hourly"],
         "timing must be one of 'continuous', 'sampled' (got 'hourly')"),
    ]
    for kwargs, args, message in cases:
        with pytest.raises(cooparm.InvalidInputError) as e:
            cooparm.simulate(**kwargs)
        assert str(e.value) == message
        p = subprocess.run([str(cli()), *args], capture_output=True, text=True, timeout=60)
        assert p.returncode != 0 and message in p.stderr, p.stderr

    message = "torque criterion must be one of 'clip', 'envelope', 'saturation_time' (got 'max')"
    with pytest.raises(cooparm.ConfigError) as e:
        cooparm.simulate({"dlcc": {"torque_criterion": "max"}})
    assert message in str(e.value)
    bad = tmp_path / "bad.toml"
    bad.write_text('[dlcc]\ntorque_criterion = "max"\n')
    with pytest.raises(cooparm.ConfigError) as e:
        cooparm.dlcc(bad)
    assert message in str(e.value)
    p = subprocess.run([str(cli()), "config", "--check", str(bad)], capture_output=True,
                       text=True, timeout=60)
    assert p.returncode != 0 and message in p.stderr, p.stderr


def test_discrete_design_is_taken_from_the_configuration():
    """``controller.design`` reaches the run through the one configuration:
    the SDRE with Table IV's weights leaves the 1 cm tolerance in the sampled
    1 kHz loop with the paper's continuous-time gain and stays within it with
    the discrete-time (DARE) gain; a bad name lists the accepted ones."""
    base = {"simulation": {"control": "sampled"}}
    cont = cooparm.simulate(base, controller="sdre", payload=0.0)
    disc = cooparm.simulate({**base, "controller": {"design": "discrete"}},
                            controller="sdre", payload=0.0)
    assert (cont["design"], disc["design"]) == ("continuous", "discrete")
    assert cont["timing"] == disc["timing"] == "sampled"
    assert max(cont["max_error"]) > 0.01
    assert max(disc["max_error"]) < 0.01
    with pytest.raises(cooparm.ConfigError) as e:
        cooparm.simulate({"controller": {"design": "hybrid"}})
    assert "gain design must be one of 'continuous', 'discrete' (got 'hybrid')" in str(e.value)


def test_payload_search_walks_the_grid_of_fig_8():
    """The DLCC search's walk against a known capacity of 850.4 g: raised
    by the default 100 g from 0 until 900 g fails, then bisected in whole
    grams to 850 g; a wider round (a k-section) ends at the same answer."""

    def walk(width, capacity=0.8504):
        s = cooparm.PayloadSearch(None, width=width)
        tried = []
        while not s.done:
            round_ = s.round()
            used = s.report([m <= capacity for m in round_])
            tried += round_[:used]
        return s, tried

    s, tried = walk(1)
    assert tried[:12] == pytest.approx([0.1 * k for k in range(10)] + [0.85, 0.875])
    assert s.last_pass == pytest.approx(0.85) and s.first_fail == pytest.approx(0.851)
    for width in (2, 3, 7):
        assert walk(width)[0].last_pass == pytest.approx(0.85)
    # Everything up to dlcc.max_payload passes: no failure, the DLCC is the max.
    s, _ = walk(2, capacity=10.0)
    assert s.last_pass == pytest.approx(3.0) and s.first_fail is None
    with pytest.raises(cooparm.ShapeError):
        cooparm.PayloadSearch(None).report([True, False])
    with pytest.raises(cooparm.ConfigError, match="width"):
        cooparm.PayloadSearch(None, width=0)
    with pytest.raises(cooparm.ConfigError, match="dlcc.step"):
        cooparm.PayloadSearch({"dlcc": {"step": -0.1}})
