#!/usr/bin/env bash
# One feature set (docs/TESTING.md): every package selection that CI and the scripts build must
# resolve each dependency to a feature set that `cargo test --workspace` also builds, or cargo
# compiles that dependency (and everything above it) a second time. The selections: the README's
# `-p hrc-cli`, maturin's `-p hrc-py`, `-p hrc-cli -p hrc-ffi` (the C/C++, ROS 2 and Python steps).
# The examples that scripts/instructions.sh and scripts/bench_pinocchio.sh build use
# `--workspace`, so they resolve the workspace's set by construction. Fails naming the package and
# the features when a selection differs; the fix is a unification-only dependency in
# crates/hrc-model/Cargo.toml.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo tree --locked --workspace -e normal >/dev/null || { echo "feature_sets: cargo tree --locked failed (is Cargo.lock current?)" >&2; exit 1; }
tree() { cargo tree --locked -e normal,build,dev -f "{p} {f}" --prefix none "$@" 2>/dev/null | sed 's/ (\*)$//' | sort -u; }
ws=$(mktemp); sel=$(mktemp); trap 'rm -f "$ws" "$sel"' EXIT
tree --workspace >"$ws"
status=0
for selection in "-p hrc-cli" "-p hrc-py" "-p hrc-cli -p hrc-ffi"; do
  # shellcheck disable=SC2086
  cargo tree --locked -e normal,build -f "{p} {f}" --prefix none $selection 2>/dev/null | sed 's/ (\*)$//' | sort -u >"$sel"
  extra=$(comm -23 "$sel" "$ws")
  if [ -n "$extra" ]; then
    echo "feature_sets: '$selection' resolves feature sets that the workspace build does not:" >&2
    echo "$extra" | sed 's/^/  /' >&2
    status=1
  fi
done
[ "$status" = 0 ] && echo "feature_sets: -p hrc-cli, -p hrc-py and -p hrc-cli -p hrc-ffi resolve the workspace's feature sets"
exit "$status"
