#!/usr/bin/env bash
# Python bindings, from a fresh clone: venv, `pip install ./py` (builds the
# Rust extension with maturin), the test dependencies, the CLI (for the MCAP
# tests), then pytest on py/tests (which also executes the notebook and the
# README's Python example).
# Exits non-zero on any failure. Env: PYTHON (default python3), VENV
# (default target/py-venv), COOPARM_BIN (default: build target/release/cooparm).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT="$PWD"
PYTHON="${PYTHON:-python3}"
VENV="${VENV:-$ROOT/target/py-venv}"

if [ ! -x "$VENV/bin/python" ]; then
    "$PYTHON" -m venv "$VENV"
fi
PY="$VENV/bin/python"
"$PY" -m pip install --quiet --upgrade pip
# Test dependencies first (wheels only): the package's dependencies, the
# `test` extra and the `mujoco` extra of py/pyproject.toml, their one list
# (the second plant's tests run, never skipped). Then the package itself.
mapfile -t TEST_DEPS < <("$PY" -c '
import sys, tomllib
with open(sys.argv[1], "rb") as f:
    p = tomllib.load(f)["project"]
extras = p["optional-dependencies"]
print("\n".join(p["dependencies"] + extras["test"] + extras["mujoco"]))
' py/pyproject.toml)
"$PY" -m pip install --quiet --only-binary=:all: "${TEST_DEPS[@]}"
"$PY" -m pip install --quiet ./py

if [ -z "${COOPARM_BIN:-}" ]; then
    cargo build --release --bin cooparm
    COOPARM_BIN="${CARGO_TARGET_DIR:-$ROOT/target}/release/cooparm"
fi
export COOPARM_BIN
# The notebook test runs a coarser DLCC search unless told otherwise.
export COOPARM_NOTEBOOK_CONFIG="${COOPARM_NOTEBOOK_CONFIG:-$ROOT/py/notebooks/quick.toml}"
# A clean temporary directory, so pytest imports the installed package.
cd "$(mktemp -d)"
exec "$PY" -m pytest -p no:cacheprovider -q -rfEs --rootdir "$ROOT/py/tests" "$ROOT/py/tests"
