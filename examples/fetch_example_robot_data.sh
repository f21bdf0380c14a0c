#!/usr/bin/env bash
# Copies a robot's URDF from the PyPI package example-robot-data, the
# makers' files as Gepetto packages them, for an example's configuration.
#
# Usage: fetch_example_robot_data.sh SOURCE LICENCE DEST
#   SOURCE   the URDF, a path under the package's robots/ directory
#   LICENCE  its licence file, a path under robots/ as well
#   DEST     where the URDF goes; the licence goes beside it as LICENSE-<name>
#
# The package is installed with pip into a virtual environment (VENV, by
# default examples/.venv; PYTHON makes it, default python3). Both copies are
# gitignored. The meshes the URDF names (package://example-robot-data/...)
# stay in the virtual environment, under cmeel.prefix/share.
set -euo pipefail
if [ "$#" -ne 3 ]; then
    echo "usage: $0 SOURCE LICENCE DEST" >&2
    exit 2
fi
HERE="$(cd "$(dirname "$0")" && pwd)"
VENV="${VENV:-$HERE/.venv}"
PYTHON="${PYTHON:-python3}"
# The version whose files crates/scout-dyn/tests/data/example-robot-data holds.
VERSION=6.0.0
if [ ! -x "$VENV/bin/python" ]; then
    "$PYTHON" -m venv "$VENV"
fi
"$VENV/bin/python" -m pip install --quiet --only-binary=:all: "example-robot-data==$VERSION"
"$VENV/bin/python" - "$@" <<'PY'
import shutil
import sys
from importlib.metadata import distribution
from pathlib import Path

source, licence, dest = sys.argv[1:4]
robots = Path(distribution("example-robot-data").locate_file("cmeel.prefix/share/example-robot-data/robots"))
dest = Path(dest)
shutil.copyfile(robots / source, dest)
shutil.copyfile(robots / licence, dest.parent / f"LICENSE-{dest.stem}")
print(f"copied robots/{source} to {dest} (licence: {dest.parent / f'LICENSE-{dest.stem}'})")
PY
