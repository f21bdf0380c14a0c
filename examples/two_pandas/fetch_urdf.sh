#!/usr/bin/env bash
# Copies the Franka Panda's URDF (via example-robot-data) to
# examples/two_pandas/panda.urdf. config.toml names the same file as committed
# in crates/scout-dyn/tests/data/example-robot-data; write
# `urdf = "panda.urdf"` in its arms to use this copy instead.
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
exec "$HERE/../fetch_example_robot_data.sh" \
    panda_description/urdf/panda.urdf panda_description/LICENSE "$HERE/panda.urdf"
