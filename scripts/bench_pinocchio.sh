#!/usr/bin/env bash
# Twin benchmark: Pinocchio 4.1.0's C++ API (from the `pin==4.1.0` pip wheel) against hrc-robot,
# RNEA / CRBA / ABA on the Panda and on the 33-DOF random tree, at the states of
# crates/hrc-robot/benches/dynamics.rs, run interleaved (issue #29 item 1).
#
#   scripts/bench_pinocchio.sh
#
# Steps:
#  1. a venv in $PIN_VENV (default target/pin-venv) with pin==4.1.0, plus the header-only wheels
#     that the `pin` wheel needs to compile against but does not install (cmeel-eigen==3.4.1,
#     cmeel-urdfdom-headers==3.0.0, --no-deps); everything lands in site-packages/cmeel.prefix;
#  2. benches/pinocchio/twin.cpp compiled with g++ -O3 -march=x86-64 (no -march=native, like the
#     hrc side) against the wheel's precompiled algorithms (PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION,
#     what a CMake user of pinocchio::pinocchio gets), the flags of fixtures/robot/pinocchio_flags.sh;
#  3. the hrc twin, crates/hrc-robot/examples/twin.rs (release profile, same arguments, same
#     protocol, same output lines);
#  4. $ROUNDS rounds; each round runs both binaries on both models, alternating which goes first;
#     each run takes $SAMPLES samples of $CALLS calls per algorithm (after one warm-up sample).
# Prints, per model and algorithm, the min and median ns per call of each side over all samples,
# and hrc/Pinocchio for both. Timings are not asserted anywhere; the machine's load is printed.
#
# Short samples (about 1 ms) keep the min meaningful on a loaded machine: some samples run without
# being preempted. With HRC_BASELINE=<another build of the hrc twin> (e.g. one built at an older
# commit) that binary runs interleaved too, as "hrc-base", and the table gains its columns.
#
# With SCALING=1 the generated chains and branched trees of 7-60 DOF (fixtures/robot/scaling, the
# models of crates/hrc-robot/benches/scaling.rs) run too, at the tree state, 12000/DOF calls per
# sample, and a second table gives ns per DOF (issue #29 item 2).
#
# Environment: PIN_VENV, ROUNDS (default 5), SAMPLES (default 100), CALLS_PANDA (default 2000),
# CALLS_TREE (default 200), NICE (default 0), CXX (default g++), HRC_BASELINE (default none),
# SCALING (default 0).
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$PWD/target}
V=${PIN_VENV:-$CARGO_TARGET_DIR/pin-venv}
ROUNDS=${ROUNDS:-5}
SAMPLES=${SAMPLES:-100}
CALLS_PANDA=${CALLS_PANDA:-2000}
CALLS_TREE=${CALLS_TREE:-200}
NICE=${NICE:-0}
CXX=${CXX:-g++}
PANDA=crates/hrc-robot/models/panda.urdf
TREE=fixtures/robot/trees/urdf/tree100.urdf
# label, URDF, calls per sample, the twins' MODEL argument (the state formula).
models=("panda $PANDA $CALLS_PANDA panda" "tree $TREE $CALLS_TREE tree")
if [[ "${SCALING:-0}" == 1 ]]; then
    for kind in chain branch; do
        for n in 7 15 30 45 60; do
            models+=("$kind$n fixtures/robot/scaling/urdf/$kind$n.urdf $((12000 / n)) tree")
        done
    done
fi

if [[ ! -x "$V/bin/python" ]]; then
    python3 -m venv "$V"
fi
if ! "$V/bin/python" -c 'import pinocchio' 2>/dev/null; then
    "$V/bin/pip" install -q pin==4.1.0
fi
P=$(echo "$V"/lib/python3*/site-packages/cmeel.prefix)
if [[ ! -f "$P/include/eigen3/Eigen/Core" || ! -f "$P/include/urdfdom_headers/urdf_model/model.h" ]]; then
    "$V/bin/pip" install -q --no-deps cmeel-eigen==3.4.1 cmeel-urdfdom-headers==3.0.0
fi
EIGEN=$P/include/eigen3
URDFH=$P/include/urdfdom_headers
# shellcheck source=../fixtures/robot/pinocchio_flags.sh
. fixtures/robot/pinocchio_flags.sh
out=$CARGO_TARGET_DIR/bench-pinocchio
mkdir -p "$out"
pin_bin=$out/twin_pinocchio
if [[ ! -x "$pin_bin" || benches/pinocchio/twin.cpp -nt "$pin_bin" ]]; then
    echo "bench_pinocchio.sh: compiling benches/pinocchio/twin.cpp (a few minutes)" >&2
    # shellcheck disable=SC2086
    nice -n "$NICE" "$CXX" $COMMON -DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION benches/pinocchio/twin.cpp \
        -o "$pin_bin" $LIBS
fi
nice -n "$NICE" cargo build --release -q --workspace --example twin
# A copy, so that a rebuild during the run does not change what runs.
cp "$CARGO_TARGET_DIR/release/examples/twin" "$out/twin_hrc"
hrc_bin=$out/twin_hrc
base=${HRC_BASELINE:-}

log=$out/samples.txt
: >"$log"
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)" | tee -a "$log"
for ((r = 1; r <= ROUNDS; r++)); do
    order=("$pin_bin" "$hrc_bin" ${base:+"$base"})
    ((r % 2)) || order=(${base:+"$base"} "$hrc_bin" "$pin_bin")
    for b in "${order[@]}"; do
        for m in "${models[@]}"; do
            read -r name urdf calls mode <<<"$m"
            side=
            [[ "$b" == "$base" ]] && side=hrc-base
            nice -n "$NICE" "$b" "$mode" "$urdf" "$SAMPLES" "$calls" |
                sed "s/^\(SAMPLE\|CHECK\) \([a-z]*\) $mode /\1 \2 $name /" |
                if [[ -n "$side" ]]; then sed 's/^\(SAMPLE\|CHECK\) hrc /\1 hrc-base /'; else cat; fi >>"$log"
        done
    done
    echo "round $r of $ROUNDS done" >&2
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)" | tee -a "$log"
python3 - "$log" <<'PY'
import statistics, sys
samples, checks = {}, {}
for line in open(sys.argv[1]):
    w = line.split()
    if w and w[0] == "SAMPLE":
        samples.setdefault((w[2], w[3], w[1]), []).extend(float(x) for x in w[5:])
    elif w and w[0] == "CHECK":
        checks[(w[2], w[1])] = [float(x) for x in w[3:]]
bad = []
models = list(dict.fromkeys(k[0] for k in samples))
for model in models:
    a, b = checks.get((model, "hrc")), checks.get((model, "pinocchio"))
    if a is None or b is None:
        bad.append(f"{model}: a side printed no CHECK line")
        continue
    for name, x, y in zip(("rnea tau[0]", "crba M[0,0]", "aba qdd[0]"), a, b):
        if abs(x - y) > 1e-9 * max(1.0, abs(y)):
            bad.append(f"{model} {name}: hrc {x!r} vs pinocchio {y!r}")
has_base = any(k[2] == "hrc-base" for k in samples)
head = "model | algorithm | Pinocchio min | Pinocchio median | hrc min | hrc median | hrc/Pinocchio (min) | hrc/Pinocchio (median)"
if has_base:
    head += " | hrc-base min | hrc-base median | hrc/hrc-base (min) | hrc/hrc-base (median)"
print(head)
print("|".join(["---"] * 2 + ["---:"] * (10 if has_base else 6)))
def label(model):
    if model in ("panda", "tree"):
        return "Panda (7 DOF)" if model == "panda" else "tree100 (33 DOF)"
    return f"{model} ({model.lstrip('chainbr')} DOF)"
for model in models:
    for alg in ("rnea", "crba", "aba"):
        p, h = samples[(model, alg, "pinocchio")], samples[(model, alg, "hrc")]
        pm, pmed, hm, hmed = min(p), statistics.median(p), min(h), statistics.median(h)
        name = label(model)
        row = (f"{name} | {alg.upper()} | {pm:.0f} ns | {pmed:.0f} ns | {hm:.0f} ns | {hmed:.0f} ns | "
               f"{hm / pm:.2f} | {hmed / pmed:.2f}")
        if has_base:
            b = samples[(model, alg, "hrc-base")]
            bm, bmed = min(b), statistics.median(b)
            row += f" | {bm:.0f} ns | {bmed:.0f} ns | {hm / bm:.2f} | {hmed / bmed:.2f}"
        print(row)
scaling = [m for m in models if m not in ("panda", "tree")]
if scaling:
    print()
    print("model | DOF | " + " | ".join(f"{a} Pinocchio ns/DOF | {a} hrc ns/DOF | {a} hrc/Pinocchio"
                                      for a in ("RNEA", "CRBA", "ABA")))
    print("|".join(["---"] + ["---:"] * 10))
    for model in scaling:
        dof = int(model.lstrip("chainbr"))
        row = f"{model} | {dof}"
        for alg in ("rnea", "crba", "aba"):
            pm, hm = min(samples[(model, alg, "pinocchio")]), min(samples[(model, alg, "hrc")])
            row += f" | {pm / dof:.1f} | {hm / dof:.1f} | {hm / pm:.2f}"
        print(row)
n = len(next(iter(samples.values())))
print(f"({n} samples of each; results of both sides agree to 1e-9)" if not bad else "")
if bad:
    print("bench_pinocchio.sh: the two sides disagree:\n  " + "\n  ".join(bad), file=sys.stderr)
    sys.exit(1)
PY
