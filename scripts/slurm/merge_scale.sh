#!/usr/bin/env bash
# Cost of `hrc sweep merge` against the sweep size (docs/CLUSTER.md): synthesizes K shard CSVs of N
# rows in total from a real 40-run sweep (the rows repeated with their run index rewritten; the merge
# checks metadata, order and completeness, and does not re-simulate), merges them, and prints the
# wall time and peak RSS per size.
#
#   scripts/slurm/merge_scale.sh [K] [N...]        # default: K = 100, N = 100000 300000 1000000
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
hrc=${HRC_BIN:-$root/target/release/hrc}
k=${1:-100}
shift || true
sizes=("${@:-100000 300000 1000000}")
read -r -a sizes <<<"${sizes[*]}"
tmp=$(mktemp -d /tmp/hrc-merge-scale.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
per_row=()
"$hrc" sweep "$root/scenarios/handover_change.toml" --runs 40 --seed 1 --out "$tmp/seed" --quiet >/dev/null
meta=$(head -n 1 "$tmp/seed/sweep.csv")
for n in "${sizes[@]}"; do
    rm -rf "$tmp/shards" && mkdir -p "$tmp/shards"
    awk -v n="$n" -v k="$k" -v meta="$meta" -v dir="$tmp/shards" '
        NR == 2 { header = $0 }
        NR > 2 { rows[m++] = substr($0, index($0, ",")) }
        END {
            sub(/runs=[0-9]+ shard=[0-9]+\/[0-9]+/, "runs=" n " shard=0/1", meta)
            for (i = 0; i < k; i++) {
                f = sprintf("%s/sweep_%d_of_%d.csv", dir, i, k)
                line = meta; sub(/shard=0\/1/, "shard=" i "/" k, line)
                print line > f; print header > f
                lo = int(i * n / k); hi = int((i + 1) * n / k)
                for (j = lo; j < hi; j++) print j rows[j % m] > f
                close(f)
            }
        }' "$tmp/seed/sweep.csv"
    bytes=$(cat "$tmp"/shards/*.csv | wc -c)
    /usr/bin/time -f "%e %M" -o "$tmp/time" "$hrc" sweep merge "$tmp"/shards/*.csv --out "$tmp/merged.csv" --quiet >/dev/null
    read -r secs rss <"$tmp/time"
    rows=$(($(wc -l <"$tmp/merged.csv") - 2))
    [[ $rows == "$n" ]] || { echo "merged $rows rows, expected $n" >&2; exit 1; }
    awk -v n="$n" -v k="$k" -v b="$bytes" -v s="$secs" -v r="$rss" 'BEGIN {
        printf "merge of %d shards, %d rows (%.0f MB): %.2f s, %.2f us/row, peak RSS %.0f MB\n", k, n, b / 1e6, s, 1e6 * s / n, r / 1024 }'
    per_row+=("$(awk -v n="$n" -v s="$secs" 'BEGIN { print s / n }')")
done
# Linear: the per-row time of the largest size is within 3x of the smallest's (noise on a shared
# machine; a quadratic merge would grow with the size ratio, 10x here).
awk -v a="${per_row[0]}" -v b="${per_row[-1]}" 'BEGIN {
    r = (a > 0) ? b / a : 1
    printf "per-row time, largest / smallest size: %.2f (linear: <= 3)\n", r
    exit !(r <= 3) }' || { echo "merge_scale: the merge is not linear" >&2; exit 1; }
