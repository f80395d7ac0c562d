#!/usr/bin/env bash
# CI's first background step (.ci/run): creates the three Python venvs under target/ and installs
# their pinned packages while cargo builds, so that the ROS 2 and Python steps find them ready.
# The steps themselves still create and fill their venvs if this did not run (their `pip install`
# of what is installed is a no-op), so each script keeps working alone. The installer is uv (pinned
# below, from PyPI), at low priority: the three venvs took pip 87 CPU-s (90 s), uv 52 CPU-s (38 s,
# its own install included), with the same byte-compiling and the same versions (`pip freeze` of
# the Python venv equal, 2026-12-24), on the cores the build needs. pip does it when uv cannot be installed. Byte-compiling stays: this machine sets
# PYTHONDONTWRITEBYTECODE=1, so without it every process compiles what it imports, every time
# (pip --no-compile saved 22 CPU-s here and cost the Python tests 4.6 s of their 32 s).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
target="${CARGO_TARGET_DIR:-$ROOT/target}"
mkdir -p "$target"
PIP="--disable-pip-version-check -q"
venv() { [ -x "$1/bin/python" ] || python3 -m venv "$1"; }
UV_VERSION=0.13.15
uv=""
venv "$target/uv-venv"
if "$target/uv-venv/bin/pip" install $PIP "uv==$UV_VERSION"; then
  uv="$target/uv-venv/bin/uv"
else
  echo "ci_prefetch: uv $UV_VERSION could not be installed; pip installs the venvs" >&2
fi
# fill VENV REQUIREMENTS: the venv (made if absent) with the pinned packages.
fill() {
  venv "$1"
  if [ -n "$uv" ]; then
    nice -n 10 "$uv" pip install -q --python "$1/bin/python" --compile-bytecode -r "$2"
  else
    nice -n 10 "$1/bin/pip" install $PIP -r "$2"
  fi
}
# The same pins as scripts/python_ci.sh, scripts/ros_ci.sh and scripts/ros2_node_ci.sh.
fill "$ROOT/target/python-venv" "$ROOT/crates/hrc-py/requirements-ci.txt"
fill "$target/ros-venv" "$ROOT/tests/ros2/requirements.txt"
fill "$target/ros2-node-venv" "$ROOT/tests/ros2/requirements-node.txt"
echo "ci_prefetch: venvs ready"
