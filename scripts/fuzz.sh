#!/usr/bin/env bash
# Long offline fuzz run (issue #12.8): the proptest targets of crates/hrc-cli/tests/fuzz.rs with
# FUZZ_CASES cases in all (default 100000: 50 % scenario parser + check, 45 % URDF loader + dynamics,
# 5 % command lines run through the binary). A case over FUZZ_HANG_S seconds (default 5) is a hang
# (exit 3, "HANG:"); a panic fails its test (input shrunk, kept under crates/hrc-cli/proptest-regressions/);
# a death by a signal is an abort. Prints one summary line; exit 0 only with 0 panics, hangs and aborts.
#   FUZZ_CASES=100000 scripts/fuzz.sh
set -u
cd "$(dirname "$0")/.."
export FUZZ_CASES="${FUZZ_CASES:-100000}" FUZZ_HANG_S="${FUZZ_HANG_S:-5}"
log="${FUZZ_LOG:-target/fuzz.log}"
mkdir -p "$(dirname "$log")"
start=$(date +%s)
cargo test --release -p hrc-cli --test suite fuzz:: -- --test-threads=1 >"$log" 2>&1
rc=$?
secs=$(( $(date +%s) - start ))
panics=$(grep -c "panicked" "$log" || true)
hangs=$(grep -c "^HANG:" "$log" || true)
aborts=0
if [ "$rc" -gt 128 ] || grep -q "signal:" "$log"; then aborts=1; fi
if [ "$rc" -ne 0 ] && [ "$panics" -eq 0 ] && [ "$hangs" -eq 0 ] && [ "$aborts" -eq 0 ]; then
  echo "fuzz: cargo test failed (exit $rc) for another reason, see $log"; exit "$rc"
fi
echo "fuzz: FUZZ_CASES=$FUZZ_CASES in ${secs} s: $panics panics, $hangs hangs over ${FUZZ_HANG_S} s, $aborts aborts (log $log)"
[ "$rc" -eq 0 ]
