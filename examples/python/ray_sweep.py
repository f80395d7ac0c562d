"""A sharded hrc sweep over a local Ray cluster (docs/CLUSTER.md §4).

Each Ray task computes one shard `(i, k)` of the sweep with `hrc.sweep(sc, runs, seed, shard=(i, k))`
(run j depends only on (seed, j)); the driver checks that the shards are complete and contiguous and
concatenates them in shard order. The result equals the unsharded `hrc.sweep(sc, runs, seed)` row for
row, and its JSON serialization is byte-identical.

    python examples/python/ray_sweep.py [SCENARIO] [--runs 40] [--seed 3] [--shards 4]
"""
import argparse
import json
import os
import pathlib
import time

import ray

import hrc

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parents[1]
SCENARIO = ROOT / "scenarios" / "handover_change.toml"


def init_local_ray():
    """A local Ray cluster of 2 CPUs. One core per task: hrc's sweep is itself parallel (rayon), so
    each worker gets one rayon thread; the workers can import these examples (PYTHONPATH)."""
    path = os.pathsep.join(p for p in (str(HERE), os.environ.get("PYTHONPATH", "")) if p)
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False,
             runtime_env={"env_vars": {"RAYON_NUM_THREADS": "1", "PYTHONPATH": path}})


@ray.remote(num_cpus=1)
def sweep_shard(toml_text, runs, seed, index, count):
    """One shard: the rows of runs floor(i*runs/k) .. floor((i+1)*runs/k) - 1 (a list of dicts)."""
    sc = hrc.Scenario.from_toml(toml_text, "ray-shard.toml")
    return {"shard": (index, count), "rows": hrc.sweep(sc, runs, seed, shard=(index, count))}


def merge(shards, runs, count):
    """Concatenates shard results in shard order after checking every shard 0..k-1 is present once
    and the run indices are exactly 0..runs-1 (the checks of `hrc sweep merge`)."""
    by_index = {}
    for s in shards:
        i, k = s["shard"]
        if k != count:
            raise ValueError(f"foreign shard {i}/{k}: expected {count} shards")
        if i in by_index:
            raise ValueError(f"duplicate shard {i}/{k}")
        by_index[i] = s["rows"]
    missing = [i for i in range(count) if i not in by_index]
    if missing:
        raise ValueError(f"missing shards {missing} of {count}")
    rows = [r for i in range(count) for r in by_index[i]]
    runs_seen = [r["run"] for r in rows]
    if runs_seen != list(range(runs)):
        raise ValueError("run indices are not contiguous 0..runs-1")
    return rows


def sharded_sweep(toml_text, runs, seed, count):
    """The sweep as `count` Ray tasks, merged; returns (rows, wall seconds)."""
    t = time.perf_counter()
    futures = [sweep_shard.remote(toml_text, runs, seed, i, count) for i in range(count)]
    rows = merge(ray.get(futures), runs, count)
    return rows, time.perf_counter() - t


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", nargs="?", default=str(SCENARIO))
    ap.add_argument("--runs", type=int, default=40)
    ap.add_argument("--seed", type=int, default=3)
    ap.add_argument("--shards", type=int, default=4)
    a = ap.parse_args()
    init_local_ray()
    try:
        text = pathlib.Path(a.scenario).read_text()
        rows, wall = sharded_sweep(text, a.runs, a.seed, a.shards)
        whole = hrc.sweep(hrc.Scenario.from_toml(text, "whole.toml"), a.runs, a.seed)
        same = json.dumps(rows) == json.dumps(whole)
        ok = sum(r["success"] for r in rows)
        print(f"{a.shards} Ray shards of {a.runs} runs (seed {a.seed}) in {wall:.1f} s: "
              f"success {ok}/{a.runs}; identical to the unsharded sweep: {same}")
        if not same:
            raise SystemExit(1)
    finally:
        ray.shutdown()


if __name__ == "__main__":
    main()
