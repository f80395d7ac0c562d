#!/usr/bin/env bash
# ROS 2 bag checks without a ROS install: builds `hrc`, writes run.mcap of the paper demo, the Panda
# hand-over and an online run, and reads them with rosbags and mcap + mcap-ros2-support (pinned in
# tests/ros2/requirements.txt) in a venv under target/. Needs python3 and PyPI.
set -euo pipefail
cd "$(dirname "$0")/.."
target="${CARGO_TARGET_DIR:-target}"
case "$target" in /*) ;; *) target="$(pwd)/$target" ;; esac
# HRC_PREBUILT=1: the caller built them (.ci/run does, once, before the lanes)
[ "${HRC_PREBUILT:-}" = 1 ] || cargo build --release -j 2 -p hrc-cli
venv="$target/ros-venv"
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
"$venv/bin/pip" install -q -r tests/ros2/requirements.txt
HRC_BIN="$target/release/hrc" "$venv/bin/python" -m pytest -q tests/ros2
