#!/usr/bin/env bash
# Instruction-count regression check (issue #25): runs the fixed workloads of
# crates/hrc-sim/examples/instructions.rs and crates/hrc-robot/examples/dyn_instructions.rs
# (Panda CRBA and ABA, 33-DOF tree RNEA, CRBA and ABA, the 60-DOF chain and branched tree of
# fixtures/robot/scaling; issue #29) under valgrind's callgrind, counting only the
# instructions inside their `measured_*` functions (--toggle-collect), and compares the count per
# iteration with benches/instructions.json. Fails when a workload costs more than the baseline's
# tolerance (3 %) above it, and says so when one got cheaper by more than that (then --update).
#
#   scripts/instructions.sh            # check
#   scripts/instructions.sh --update   # rewrite benches/instructions.json from this build
#
# Instruction counts do not depend on the machine's load: the same binary on the same inputs
# executes the same instructions (one thread, fixed environment, no clock, no randomness in the
# workloads). They do depend on the compiler and the dependencies' versions: update the baseline
# after a toolchain or Cargo.lock change, in the same commit. Needs valgrind (Debian: valgrind).
set -euo pipefail
cd "$(dirname "$0")/.."
mode=check
case "${1:-}" in
  "") ;;
  --update) mode=update ;;
  *) echo "usage: $0 [--update]" >&2; exit 2 ;;
esac
command -v valgrind >/dev/null || { echo "instructions.sh: valgrind not found (apt-get install valgrind)" >&2; exit 2; }
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$PWD/target}
# --workspace: the feature set of `cargo test --workspace`, whose build this reuses (scripts/feature_sets.sh)
# HRC_PREBUILT=1: the caller built the two examples (.ci/run does, before running this
# beside the test suite, whose cargo holds the target directory's lock).
[ "${HRC_PREBUILT:-}" = 1 ] ||
  cargo build --release -q --workspace --example instructions --example dyn_instructions
bin="$CARGO_TARGET_DIR/release/examples/instructions"
robot_bin="$CARGO_TARGET_DIR/release/examples/dyn_instructions"
out="$CARGO_TARGET_DIR/instructions"
mkdir -p "$out"
online_workloads=(rnea panda_tick planar_tick planar_bench_tick panda_resweep_tick paper_plan paper_plan_1khz csv_rows panda_online_10s panda_offline_10s)
robot_workloads=(panda_crba panda_aba panda_taskinertia tree_rnea tree_crba tree_aba tree_taskinertia chain60_rnea chain60_crba chain60_aba branch60_rnea branch60_crba branch60_aba)
workloads=("${online_workloads[@]}" "${robot_workloads[@]}")
for w in "${workloads[@]}"; do
  b=$bin
  [[ " ${robot_workloads[*]} " == *" $w "* ]] && b=$robot_bin
  # A fixed environment (the workloads read none of it; rayon is held to one thread).
  env -i PATH=/usr/bin:/bin RAYON_NUM_THREADS=1 \
    valgrind --tool=callgrind --toggle-collect='*measured_*' --callgrind-out-file="$out/$w.callgrind" \
    -q "$b" "$w" >"$out/$w.txt"
done
python3 - "$mode" "$out" "${workloads[@]}" <<'EOF'
import json, pathlib, re, sys

mode, out, workloads = sys.argv[1], pathlib.Path(sys.argv[2]), sys.argv[3:]
path = pathlib.Path("benches/instructions.json")
measured = {}
for w in workloads:
    text = (out / f"{w}.callgrind").read_text()
    total = int(re.search(r"^summary: (\d+)", text, re.M).group(1))
    iters = int(re.search(r"iterations (\d+)", (out / f"{w}.txt").read_text()).group(1))
    measured[w] = {"iterations": iters, "instructions": total, "per_iteration": round(total / iters)}
ratio = measured["panda_online_10s"]["instructions"] / measured["panda_offline_10s"]["instructions"]
if mode == "update":
    old = json.loads(path.read_text()) if path.exists() else {}
    doc = {
        "about": "Instructions (callgrind Ir) per iteration of the workloads of "
                 "crates/hrc-sim/examples/instructions.rs; scripts/instructions.sh checks them, "
                 "--update rewrites this file.",
        "tolerance": old.get("tolerance", 0.03),
        "workloads": measured,
        "panda_online_over_offline": round(ratio, 3),
    }
    path.write_text(json.dumps(doc, indent=2) + "\n")
    print(f"instructions.sh: wrote {path}")
base = json.loads(path.read_text())
tol = base["tolerance"]
worse, better = [], []
print(f"{'workload':<20} {'baseline':>14} {'now':>14} {'change':>8}   (instructions per iteration)")
missing = [w for w in workloads if w not in base["workloads"]]
if missing:
    print(f"instructions.sh: no baseline for {', '.join(missing)} in {path} (--update records it)")
    sys.exit(1)
for w in workloads:
    b, n = base["workloads"][w]["per_iteration"], measured[w]["per_iteration"]
    change = n / b - 1.0
    print(f"{w:<20} {b:>14,} {n:>14,} {change:>+8.2%}")
    if change > tol:
        worse.append(f"{w}: {n:,} instructions per iteration, {change:+.2%} against the baseline {b:,}")
    elif change < -tol:
        better.append(w)
print(f"online / offline Panda 10 s run: {ratio:.3f} (baseline {base['panda_online_over_offline']})")
if better:
    print(f"cheaper than the baseline by more than {tol:.0%}: {', '.join(better)} "
          "(scripts/instructions.sh --update records it)")
if worse:
    print(f"instructions.sh: FAILED, more than {tol:.0%} above benches/instructions.json:")
    print("\n".join("  " + x for x in worse))
    sys.exit(1)
print(f"instructions.sh: every workload within {tol:.0%} of the baseline")
EOF
