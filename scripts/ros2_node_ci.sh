#!/usr/bin/env bash
# DDS interop of `hrc ros2` on loopback only (tests/ros2/test_node.py): builds `hrc` and the C
# library, installs the CycloneDDS Python peer (tests/ros2/requirements-node.txt) in a venv under
# target/, and runs the test inside a new network namespace that holds only `lo` (unshare --net;
# no root needed where unprivileged user namespaces are allowed). Needs python3 and PyPI.
set -euo pipefail
cd "$(dirname "$0")/.."
target="${CARGO_TARGET_DIR:-target}"
case "$target" in /*) ;; *) target="$(pwd)/$target" ;; esac
# HRC_PREBUILT=1: the caller built them (.ci/run does, once, before the lanes)
[ "${HRC_PREBUILT:-}" = 1 ] || cargo build --release -j 2 -p hrc-cli -p hrc-ffi
venv="$target/ros2-node-venv"
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
"$venv/bin/pip" install -q -r tests/ros2/requirements-node.txt
export HRC_BIN="$target/release/hrc" HRC_FFI_LIB="$target/release/libhrc_ffi.so"
# -r: map to root inside the user namespace (needed for `ip`); the test skips itself when it sees
# any interface but lo.
unshare -r --net bash -c '
    set -euo pipefail
    ip link set lo up
    ip link set lo multicast on
    ip route add 224.0.0.0/4 dev lo
    timeout 90 "$0/bin/python" -m pytest -q -s -rs tests/ros2/test_node.py
' "$venv"
