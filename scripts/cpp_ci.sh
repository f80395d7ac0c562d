#!/usr/bin/env bash
# The C++ side of CI (issue #15): builds examples/cpp against the workspace's release hrc-ffi
# (staticlib and cdylib), runs them, and runs both under valgrind memcheck.
# Installs cmake, g++ and valgrind from Debian when missing. Writes target/cpp/rt_loop.json.
set -euo pipefail
cd "$(dirname "$0")/.."
missing=()
for tool in cmake g++ valgrind; do
  command -v "$tool" >/dev/null 2>&1 || missing+=("$tool")
done
if [ ${#missing[@]} -gt 0 ]; then
  apt-get update -qq
  apt-get install -y -qq "${missing[@]}"
fi
cargo build --release -p hrc-ffi
out=target/cpp
for link in static shared; do
  cmake -S examples/cpp -B "$out/$link" -DHRC_LINK="$link" >/dev/null
  cmake --build "$out/$link" -j2 >/dev/null
  "$out/$link/franka_style"
done
# The paced 1 kHz loop (jitter depends on the machine's load; recorded, not asserted).
"$out/static/rt_loop" scenarios/handover_change.toml 10 "$out/rt_loop.json"
vg=(valgrind --tool=memcheck --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite,indirect -q)
"${vg[@]}" "$out/static/rt_loop" scenarios/handover_change.toml 2 "$out/rt_loop_valgrind.json" --no-sleep
"${vg[@]}" "$out/shared/franka_style"
echo "cpp_ci: examples built (static and shared), ran, and valgrind memcheck is clean"
