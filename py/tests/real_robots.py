"""The real robots the tests load: URDFs of the PyPI package
example-robot-data (installed by the test command), and a tree robot of the
repository's own test data."""

from importlib.metadata import PackageNotFoundError, distribution
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def erd_robots():
    try:
        dist = distribution("example-robot-data")
    except PackageNotFoundError:
        pytest.skip("example-robot-data is not installed")
    return Path(dist.locate_file("cmeel.prefix/share/example-robot-data/robots"))


# name: (URDF under robots/ or in the repository, end effectors, named locks)
ROBOTS = {
    "panda": ("panda_description/urdf/panda.urdf", ["panda_hand"], {}),
    "ur5": ("ur_description/urdf/ur5_robot.urdf", ["tool0"], {}),
    "baxter": ("baxter_description/urdf/baxter.urdf", ["left_gripper", "right_gripper"], {}),
    "tiago_dual": ("tiago_description/robots/tiago_dual.urdf", ["arm_left_tool_link", "arm_right_tool_link"], {}),
    "torso_tree": (REPO / "crates/scout-dyn/tests/data/torso_tree.urdf", ["l_tool", "r_tool"],
                   {"base_float": None, "head_pan": 0.4}),
}


def urdf_path(name):
    source = ROBOTS[name][0]
    return source if isinstance(source, Path) else erd_robots() / source
