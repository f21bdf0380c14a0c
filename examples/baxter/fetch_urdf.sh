#!/usr/bin/env bash
# Copies Baxter's URDF (Rethink Robotics, via example-robot-data) to
# examples/baxter/baxter.urdf, the file config.toml names.
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
exec "$HERE/../fetch_example_robot_data.sh" \
    baxter_description/urdf/baxter.urdf baxter_description/LICENSE "$HERE/baxter.urdf"
