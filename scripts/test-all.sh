#!/usr/bin/env bash
# Every test of cooparm, from a fresh clone: formatting, lints, the firmware's
# host tests, the Rust suite (release build: the tests simulate), the
# instruction counts of the control steps and solvers against their budgets
# (callgrind), the Python bindings in a fresh virtual environment (against
# SciPy and Pinocchio, with the notebook), and the CLI's main job with its
# MCAP files read back by the official `mcap` package. The README's test command and .ci/run run exactly
# this script.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT="$PWD"
TARGET="${CARGO_TARGET_DIR:-$ROOT/target}"
# Free disk space, printed at the start and the end: a linker that runs out of
# it dies with a bus error rather than saying so.
disk_free() { echo "== free disk: $(df -h "$ROOT" | awk 'NR == 2 { print $4 }') on the checkout's filesystem"; }
disk_free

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

echo "== instruction counts (callgrind) against benches/instruction_budgets.toml"
if ! command -v valgrind >/dev/null; then
  apt_valgrind() { DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends valgrind >/dev/null; }
  apt_valgrind 2>/dev/null || { apt-get update -qq && apt_valgrind; }
fi
python3 scripts/insn_check.py
# The gate must be able to fail: a budget one instruction below the count
# just measured must make it exit non-zero and say so.
GATE_ID=sdre/psa_online
GATE_BUDGET=$(python3 -c 'import json, math, sys; print(math.ceil(json.load(open(sys.argv[1]))[sys.argv[2]]) - 1)' \
  "$TARGET/insn/counts.json" "$GATE_ID")
if python3 scripts/insn_check.py --only "$GATE_ID" --budget "$GATE_ID=$GATE_BUDGET" > "$TARGET/insn/over_budget.log" 2>&1; then
  cat "$TARGET/insn/over_budget.log"; echo "FAIL: insn_check.py passed with $GATE_ID budget $GATE_BUDGET"; exit 1
fi
if ! grep -q "OVER BUDGET" "$TARGET/insn/over_budget.log"; then
  cat "$TARGET/insn/over_budget.log"; echo "FAIL: insn_check.py with $GATE_ID budget $GATE_BUDGET failed without saying so"; exit 1
fi
echo "insn_check.py fails as it should with $GATE_ID budget $GATE_BUDGET:"
grep "OVER BUDGET" "$TARGET/insn/over_budget.log"

echo "== Python bindings"
cargo build --release --locked --bin cooparm
COOPARM_BIN="$TARGET/release/cooparm" bash scripts/test-python.sh
PY="${VENV:-$ROOT/target/py-venv}/bin/python"

echo "== the CLI: simulate and the main job (dlcc), MCAP read back, the two-Panda layout"
mkdir -p "$TARGET/ci"
"$TARGET/release/cooparm" simulate --controller osmc --payload 0.3 --out "$TARGET/ci/simulate.mcap"
"$PY" scripts/check_mcap.py "$TARGET/ci/simulate.mcap" --layout docs/foxglove-layout.json
"$TARGET/release/cooparm" dlcc --out "$TARGET/ci/dlcc.mcap"
"$PY" scripts/check_mcap.py "$TARGET/ci/dlcc.mcap"
# Another robot: the layout `cooparm layout` writes for it resolves in its recording.
"$TARGET/release/cooparm" simulate --config examples/two_pandas/config.toml --controller osmc --out "$TARGET/ci/pandas.mcap"
"$TARGET/release/cooparm" layout --config examples/two_pandas/config.toml --out "$TARGET/ci/pandas-layout.json"
"$PY" scripts/check_mcap.py "$TARGET/ci/pandas.mcap" --layout "$TARGET/ci/pandas-layout.json"
disk_free
echo "all test suites passed"
