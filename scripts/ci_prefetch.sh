#!/usr/bin/env bash
# CI's first background step (.ci/run): creates the three Python venvs under target/ and installs
# their pinned packages while cargo builds, so that the ROS 2 and Python steps find them ready.
# The steps themselves still create and fill their venvs if this did not run (their `pip install`
# of what is installed is a no-op), so each script keeps working alone. Only pip runs here, at
# low priority: it is mostly unpacking and byte-compiling (57 CPU-s for the Python venv), which the
# build's two cores absorb. Byte-compiling stays: this machine sets PYTHONDONTWRITEBYTECODE=1, so
# without it every process compiles what it imports, every time (pip --no-compile saved 22 CPU-s
# here and cost the Python tests 4.6 s of their 32 s, 2026-12-24).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
target="${CARGO_TARGET_DIR:-$ROOT/target}"
mkdir -p "$target"
PIP="--disable-pip-version-check -q"
venv() { [ -x "$1/bin/python" ] || python3 -m venv "$1"; }
# The same pins as scripts/python_ci.sh, scripts/ros_ci.sh and scripts/ros2_node_ci.sh.
venv "$ROOT/target/python-venv"
nice -n 10 "$ROOT/target/python-venv/bin/pip" install $PIP -r "$ROOT/crates/hrc-py/requirements-ci.txt"
venv "$target/ros-venv"
nice -n 10 "$target/ros-venv/bin/pip" install $PIP -r "$ROOT/tests/ros2/requirements.txt"
venv "$target/ros2-node-venv"
nice -n 10 "$target/ros2-node-venv/bin/pip" install $PIP -r "$ROOT/tests/ros2/requirements-node.txt"
echo "ci_prefetch: venvs ready"
