"""Shared fixtures: seeded generators, the Scout SDC problem."""

import numpy as np
import pytest

import cooparm


@pytest.fixture
def rng():
    return np.random.default_rng(20260613)


def scout_sdc(seed: int = 0):
    """The 12-state Scout SDC problem (eqs 48-50, 53-54) at a seeded state,
    with the paper's weights of Table IV (the default configuration)."""
    r = np.random.default_rng(seed)
    robot = cooparm.Robot.scout()
    lo, hi = robot.joint_limits
    q = r.uniform(np.maximum(lo, -2.0), np.minimum(hi, 2.0))
    qd = r.uniform(-1.0, 1.0, 6)
    A, B = robot.sdc(q, qd)
    c = cooparm.default_config()["controller"]
    # A weight list of one value applies to every state / input.
    Q = np.diag(np.broadcast_to(c["q"], A.shape[0]))
    R = np.diag(np.broadcast_to(c["r"], B.shape[1]))
    return A, B, Q, R
