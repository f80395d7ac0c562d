#!/usr/bin/env bash
# Per-DOF growth by instruction count (issue #29 item 2): runs the dyn_instructions workloads of the
# generated scaling models (fixtures/robot/scaling: chainN, branchN, N in 7 15 30 45 60) under
# callgrind, like scripts/instructions.sh, and prints per model and algorithm the instructions per
# call, per DOF, and for CRBA per "entry" (n + P, P = the number of (body, ancestor) pairs, i.e.
# the non-zeros of M's strict upper triangle: CRBA's column fill is one 6-vector dot product per
# pair). Deterministic (load-independent); needs valgrind. Prints a markdown table.
#
#   scripts/scaling_instructions.sh
set -euo pipefail
cd "$(dirname "$0")/.."
command -v valgrind >/dev/null || { echo "scaling_instructions.sh: valgrind not found" >&2; exit 2; }
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$PWD/target}
cargo build --release -q --workspace --example dyn_instructions   # the workspace feature set
bin="$CARGO_TARGET_DIR/release/examples/dyn_instructions"
out="$CARGO_TARGET_DIR/instructions-scaling"
mkdir -p "$out"
for kind in chain branch; do
  for n in 7 15 30 45 60; do
    for alg in rnea crba aba; do
      w=$kind${n}_$alg
      env -i PATH=/usr/bin:/bin RAYON_NUM_THREADS=1 \
        valgrind --tool=callgrind --toggle-collect='*measured_*' --callgrind-out-file="$out/$w.callgrind" \
        -q "$bin" "$w" >"$out/$w.txt"
    done
  done
done
python3 - "$out" <<'PY'
import pathlib, re, sys
import xml.etree.ElementTree as ET

out = pathlib.Path(sys.argv[1])
root = pathlib.Path("fixtures/robot/scaling/urdf")

def pairs(kind, n):
    """(DOF, P) of the URDF: P = sum over moving joints of the moving joints above them."""
    t = ET.parse(root / f"{kind}{n}.urdf").getroot()
    parent = {j.find("child").get("link"): (j.find("parent").get("link"), j.get("type"))
              for j in t.findall("joint")}
    dof, p = 0, 0
    for child, (_, kind_) in parent.items():
        if kind_ == "fixed":
            continue
        dof += 1
        link = parent[child][0]
        while link in parent:
            link, k = parent[link]
            p += k != "fixed"
    return dof, p

print("model | DOF | pairs P | RNEA instr/DOF | CRBA instr/DOF | CRBA instr/(n+P) | ABA instr/DOF")
print("---|---:|---:|---:|---:|---:|---:")
for kind in ("chain", "branch"):
    for n in (7, 15, 30, 45, 60):
        dof, p = pairs(kind, n)
        per = {}
        for alg in ("rnea", "crba", "aba"):
            w = f"{kind}{n}_{alg}"
            total = int(re.search(r"^summary: (\d+)", (out / f"{w}.callgrind").read_text(), re.M).group(1))
            iters = int(re.search(r"iterations (\d+)", (out / f"{w}.txt").read_text()).group(1))
            per[alg] = total / iters
        print(f"{kind}{n} | {dof} | {p} | {per['rnea'] / dof:.0f} | {per['crba'] / dof:.0f} | "
              f"{per['crba'] / (dof + p):.0f} | {per['aba'] / dof:.0f}")
PY
