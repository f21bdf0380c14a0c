#!/usr/bin/env bash
# Copies Baxter's URDF (Rethink Robotics, via example-robot-data) to
# examples/baxter/baxter.urdf (with the meshes, for viewers); write
# `urdf = "baxter.urdf"` in config.toml to use that copy.
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
exec "$HERE/../fetch_example_robot_data.sh" \
    baxter_description/urdf/baxter.urdf baxter_description/LICENSE "$HERE/baxter.urdf"
