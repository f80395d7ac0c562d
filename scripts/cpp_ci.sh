#!/usr/bin/env bash
# The C++ side of CI (issue #15): builds examples/cpp against the workspace's release hrc-ffi
# (staticlib and cdylib), runs them, and runs both under valgrind memcheck; then installs the
# library (crates/hrc-ffi/cmake) to a temporary prefix and builds examples/cpp/consumer outside the
# tree against it: find_package(hrc) shared and static, and pkg-config (issue #26).
# Installs cmake, g++, valgrind and pkg-config from Debian when missing. Writes target/cpp/rt_loop.json
# and target/cpp/rt_panda.json.
set -euo pipefail
cd "$(dirname "$0")/.."
missing=()
for tool in cmake g++ valgrind pkg-config make readelf; do
  command -v "$tool" >/dev/null 2>&1 || missing+=("$tool")
done
if [ ${#missing[@]} -gt 0 ]; then
  apt-get update -qq
  apt-get install -y -qq "${missing[@]/readelf/binutils}"
fi
# The feature set of the other steps (scripts/feature_sets.sh). HRC_PREBUILT=1: the caller built them
# (.ci/run does, once, before the lanes).
[ "${HRC_PREBUILT:-}" = 1 ] || cargo build --release -p hrc-cli -p hrc-ffi
out=target/cpp
for link in static shared; do
  cmake -S examples/cpp -B "$out/$link" -DHRC_LINK="$link" >/dev/null
  cmake --build "$out/$link" -j2 >/dev/null
  "$out/$link/franka_style"
done
# The paced 1 kHz loop (jitter depends on the machine's load; recorded, not asserted).
"$out/static/rt_loop" scenarios/handover_change.toml 10 "$out/rt_loop.json"
# The Panda with background re-plans in a paced 1 kHz loop (clock_nanosleep to absolute deadlines;
# docs/BENCHMARKS.md): step-time percentiles printed and written to JSON, never checked (it fails
# only when a call fails, no re-sweep completes or the tool misses the moved target by > 5 cm).
"$out/static/rt_panda" scenarios/panda_handover_change.toml "$out/rt_panda.json" --mode background
vg=(valgrind --tool=memcheck --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite,indirect -q)
"${vg[@]}" "$out/static/rt_loop" scenarios/handover_change.toml 2 "$out/rt_loop_valgrind.json" --no-sleep
"${vg[@]}" "$out/shared/franka_style"
echo "cpp_ci: examples built (static and shared), ran, and valgrind memcheck is clean"

# The installed library, used from outside the tree.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
prefix="$tmp/prefix"
cmake -S crates/hrc-ffi/cmake -B "$out/install" -DCMAKE_INSTALL_PREFIX="$prefix" >/dev/null
cmake --install "$out/install" >/dev/null
for f in include/hrc.h lib/libhrc.a lib/libhrc.so lib/libhrc.so.0 lib/cmake/hrc/hrcConfig.cmake \
    lib/cmake/hrc/hrcConfigVersion.cmake lib/pkgconfig/hrc.pc; do
  [ -e "$prefix/$f" ] || { echo "cpp_ci: $prefix/$f was not installed" >&2; exit 1; }
done
soname=$(readelf -d "$prefix/lib/libhrc.so" | sed -n 's/.*Library soname: \[\(.*\)\]/\1/p')
[ "$soname" = libhrc.so.0 ] || { echo "cpp_ci: SONAME is '$soname', expected libhrc.so.0" >&2; exit 1; }
cp -r examples/cpp/consumer "$tmp/consumer"
scenario="$PWD/scenarios/handover_change.toml"
for link in shared static; do
  flag=$([ "$link" = static ] && echo ON || echo OFF)
  cmake -S "$tmp/consumer" -B "$tmp/build-$link" -DCMAKE_PREFIX_PATH="$prefix" \
    -DHRC_CONSUMER_STATIC="$flag" -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$tmp/build-$link" >/dev/null
  "$tmp/build-$link/hrc_consumer" "$scenario"
done
if readelf -d "$tmp/build-shared/hrc_consumer" | grep -q 'NEEDED.*\[libhrc.so.0\]'; then :; else
  echo "cpp_ci: the shared consumer does not load libhrc.so.0" >&2; exit 1
fi
"${vg[@]}" "$tmp/build-shared/hrc_consumer" "$scenario"
# The Panda through the same ABI (3-D online mode, n_e = 3), from the scenario's sim.q0.
"${vg[@]}" "$tmp/build-shared/hrc_consumer" "$PWD/scenarios/panda_handover_change.toml" panda \
  0.0,-0.785398,0.0,-2.356194,0.0,1.570796,0.785398
PKG_CONFIG_PATH="$prefix/lib/pkgconfig" make -s -C "$tmp/consumer" -f Makefile.pkgconfig
"$tmp/consumer/hrc_consumer_pc" "$scenario"
echo "cpp_ci: hrc installed (header, libhrc.a, libhrc.so.0, CMake package, hrc.pc); the consumer \
built with find_package(hrc) (shared, static) and pkg-config, ran 1000 ticks, valgrind clean"
