#!/usr/bin/env bash
# The Python package `quadctl` (quadctl-py/): a fresh venv, the package installed from the
# repository as a user would (`pip install ./quadctl-py`, an abi3 wheel built by maturin),
# the CLI built as the tests' bit-for-bit oracle, then pytest. With CI=true a test that needs
# the CLI fails instead of skipping.
#
# Optional: QUADCTL_PY_EXAMPLE=1 also installs RotorPy into the venv and flies the example
# (examples/python/rotorpy_fly.py) for one second per case, as a smoke test.
set -euo pipefail
cd "$(dirname "$0")/.."
root="$PWD"

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
python3 -m venv "$work/venv"
py="$work/venv/bin/python"
"$py" -m pip install --quiet --upgrade pip
"$py" -m pip install --quiet maturin numpy pytest
"$py" -m pip install --quiet ./quadctl-py

if [ -z "${QUADCTL_BIN:-}" ]; then
  cargo build --release --quiet -p quadctl
  export QUADCTL_BIN="$root/target/release/quadctl"
fi

# From the tests' folder: the installed package is imported, not the source tree's.
(cd quadctl-py && "$py" -m pytest -q tests)

if [ "${QUADCTL_PY_EXAMPLE:-0}" = 1 ]; then
  "$py" -m pip install --quiet rotorpy
  "$py" examples/python/rotorpy_fly.py --duration 1 --cases hover-wind,circle
fi
