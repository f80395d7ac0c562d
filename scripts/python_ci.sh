#!/usr/bin/env bash
# The Python package's CI (issue #14), called by .ci/run after the cargo steps:
# creates a virtual environment, installs the pinned test dependencies, builds the abi3 wheel of
# crates/hrc-py reusing cargo's release target (scripts/python_wheel.sh, which also checks it in a
# venv without a Rust toolchain) and installs it, prints the overhead measurements of benches/python
# (a report, not a check: no test asserts a speed), and runs the pytest suite (which also runs the
# examples in examples/python).
#
# Offline once the registries' packages are cached (pip's cache, ~/.cargo/registry).
# Environment: HRC_PY_VENV (default target/python-venv), PYTHON (default python3).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
VENV=${HRC_PY_VENV:-$ROOT/target/python-venv}
PY=${PYTHON:-python3}
start=$(date +%s)

[ -x "$VENV/bin/python" ] || "$PY" -m venv "$VENV"
# Pinned (crates/hrc-py/requirements-ci.txt): the versions the fixtures and docs/BENCHMARKS.md were
# made with. Already installed when .ci/run's scripts/ci_prefetch.sh ran; then this is a no-op.
"$VENV/bin/pip" install -q --disable-pip-version-check -r "$ROOT/crates/hrc-py/requirements-ci.txt"

# One cargo target for everything: the CLI and the C library (libhrc_ffi.so, called through ctypes)
# that the bit-identity tests compare against, and the extension module (maturin builds hrc-py
# with the workspace's release profile and feature set into the same dir, so only hrc-py and pyo3
# compile here: scripts/feature_sets.sh).
export CARGO_TARGET_DIR="$ROOT/target"
export PATH="$VENV/bin:$PATH"   # the maturin backend runs the maturin executable
# HRC_PREBUILT=1: the caller built them (.ci/run does, once, before the lanes).
[ "${HRC_PREBUILT:-}" = 1 ] || cargo build --release -p hrc-cli -p hrc-ffi
# The abi3 wheel, built once: checked in a fresh venv with no Rust toolchain on PATH (the README's
# Python line), then installed here for the tests.
HRC_PY_VENV="$VENV" bash "$ROOT/scripts/python_wheel.sh"
"$VENV/bin/pip" install -q --disable-pip-version-check --force-reinstall --no-deps \
    "$ROOT"/target/wheels/hrc-*.whl
built=$(date +%s)

cd "$ROOT"
"$VENV/bin/python" -c "import hrc; print('hrc', hrc.__version__, 'from', hrc.__file__)"
# Measured, not asserted (docs/BENCHMARKS.md "Python"): the numbers go to the log and to JSON.
"$VENV/bin/python" benches/python/bench_overhead.py --json target/python-overhead.json
# The tests in two worker processes (pytest-xdist; a file's tests stay in one worker, so that its
# module fixtures, such as the local Ray cluster, start once): 45 s → 32 s here.
HRC_CLI="$ROOT/target/release/hrc" HRC_FFI_LIB="$ROOT/target/release/libhrc_ffi.so" MPLBACKEND=Agg "$VENV/bin/python" -m pytest -q -n 2 --dist loadfile crates/hrc-py/tests
end=$(date +%s)
echo "python CI: install $((built - start)) s, tests $((end - built)) s, total $((end - start)) s"
