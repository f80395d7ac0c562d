#!/usr/bin/env bash
# CI's first background step (.ci/run): creates the three Python venvs under target/ and installs
# their pinned packages while cargo builds, so that the ROS 2 and Python steps find them ready.
# The steps themselves still create and fill their venvs if this did not run (their `pip install`
# of what is installed is a no-op), so each script keeps working alone. The installer is uv (pinned
# below, from PyPI), at low priority: the three venvs took pip 87 CPU-s (90 s), uv 52 CPU-s (38 s,
# its own install included), with the same versions (`pip freeze` of the Python venv equal, also
# with uv's seeded venvs, 2026-12-24), on the cores the build needs. pip does it when uv cannot be installed.
# No byte-compiling here: compiling every module of the 1.2 GB Python venv took uv 24.7 CPU-s of
# the build's cores, for the few the tests import. .ci/run lets the lanes' processes write the
# bytecode of what they import, once, under target/pycache (PYTHONPYCACHEPREFIX). Without that,
# this machine's PYTHONDONTWRITEBYTECODE=1 would make every process compile its imports again
# (pip --no-compile alone cost the Python tests 4.6 s of their 32 s).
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
# fill VENV REQUIREMENTS: the venv (made if absent) with the pinned packages. uv makes it with pip
# seeded (the scripts' own `pip install -r` then finds everything installed): 0.4 CPU-s against
# `python3 -m venv`'s 5.4 (ensurepip) here.
fill() {
  if [ -n "$uv" ]; then
    [ -x "$1/bin/python" ] || "$uv" venv -q --seed --python python3 "$1"
    nice -n 10 "$uv" pip install -q --python "$1/bin/python" -r "$2"
  else
    venv "$1"
    nice -n 10 "$1/bin/pip" install $PIP --no-compile -r "$2"
  fi
}
# The same pins as scripts/python_ci.sh, scripts/ros_ci.sh and scripts/ros2_node_ci.sh.
fill "$ROOT/target/python-venv" "$ROOT/crates/hrc-py/requirements-ci.txt"
fill "$target/ros-venv" "$ROOT/tests/ros2/requirements.txt"
fill "$target/ros2-node-venv" "$ROOT/tests/ros2/requirements-node.txt"
echo "ci_prefetch: venvs ready"
