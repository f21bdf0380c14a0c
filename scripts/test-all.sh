#!/usr/bin/env bash
# Every test of cooparm, from a fresh clone: formatting, lints, the firmware's
# host tests, the Rust suite (release build: the tests simulate), the Python
# bindings in a fresh virtual environment (against SciPy and Pinocchio, with
# the notebook), and the CLI's main job with its MCAP files read back by the
# official `mcap` package. The README's test command and .ci/run run exactly
# this script.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT="$PWD"
TARGET="${CARGO_TARGET_DIR:-$ROOT/target}"

echo "== cargo fmt --check"
cargo fmt --all -- --check

echo "== cargo clippy"
cargo clippy --workspace --all-targets --locked -- -D warnings

echo "== firmware host tests (plain C, gcc)"
make --no-print-directory -C firmware test
echo "== firmware on the Cortex-M3 (arm-none-eabi, QEMU mps2-an385)"
M3_PKGS="gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm"
if [ "$(dpkg-query -W -f='${db:Status-Status} ' $M3_PKGS 2>/dev/null)" != "installed installed installed " ]; then
  apt_install() { DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $M3_PKGS >/dev/null; }
  apt_install 2>/dev/null || { apt-get update -qq && apt_install; }
fi
make --no-print-directory -C firmware test-m3

echo "== cargo test (release)"
# The default members: every crate but cooparm-py, a Python extension module
# whose tests are the Python ones below (Cargo.toml). tests/dependency_boundaries.rs
# keeps the serial port and real-time scheduling out of dlcc and the wheel.
cargo test --release --locked

echo "== Python bindings"
cargo build --release --locked --bin cooparm
COOPARM_BIN="$TARGET/release/cooparm" bash scripts/test-python.sh
PY="${VENV:-$ROOT/target/py-venv}/bin/python"

echo "== the CLI: simulate and the main job (dlcc), MCAP read back"
mkdir -p "$TARGET/ci"
"$TARGET/release/cooparm" simulate --controller osmc --payload 0.3 --out "$TARGET/ci/simulate.mcap"
"$PY" scripts/check_mcap.py "$TARGET/ci/simulate.mcap" --layout docs/foxglove-layout.json
"$TARGET/release/cooparm" dlcc --out "$TARGET/ci/dlcc.mcap"
"$PY" scripts/check_mcap.py "$TARGET/ci/dlcc.mcap"
echo "all test suites passed"
