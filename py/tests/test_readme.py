"""The README's Python example runs as written: its fenced `python` blocks
are read from README.md when the test runs (no copy), so the README cannot
drift from the package."""

import re
from pathlib import Path

import numpy as np

README = Path(__file__).resolve().parents[2] / "README.md"


def python_blocks(text):
    """The bodies of the fenced code blocks marked `python`."""
    return re.findall(r"^```python[ \t]*\n(.*?)^```[ \t]*$", text, flags=re.MULTILINE | re.DOTALL)


def test_python_blocks_are_found():
    assert python_blocks("x\n```python\na = 1\n```\n```sh\nls\n```\n```python\nb = 2\n```\n") == \
        ["a = 1\n", "b = 2\n"]


def test_readme_python_example_runs():
    blocks = python_blocks(README.read_text(encoding="utf-8"))
    assert blocks, f"no ```python block in {README}"
    namespace = {"__name__": "readme"}
    for k, block in enumerate(blocks):
        exec(compile(block, f"{README}:python block {k + 1}", "exec"), namespace)
    # What the example computes is what it says (when it still names these).
    if "K" in namespace:
        K = np.asarray(namespace["K"])
        np.testing.assert_allclose(K, K.T, rtol=1e-10, atol=1e-10)
        assert np.all(np.linalg.eigvalsh((K + K.T) / 2) > 0)
    if "run" in namespace:
        assert {"t", "q", "torque"} <= set(namespace["run"])
