#!/usr/bin/env python3
"""Overhead of the hrc Python bindings, both sides measured in the same run (docs/BENCHMARKS.md,
"Python"):

1. one `robot.rnea(q, qd, qdd)` call from Python against one `pin.rnea(model, data, q, qd, qdd)`
   call (Pinocchio's Python bindings, the same vendored Panda URDF);
2. `robot.rnea` on a batch of 10 000 Panda states (`hrc_robot::rnea_batch` on rayon chunks, the
   numpy buffers read in place) against a Python loop over `pin.rnea`;
3. `robot.rnea` on the same (10 000, 7) batch against `pin.rneaInParallel` (Pinocchio's C++
   thread pool over a `ModelPool`) with the same thread count (`RAYON_NUM_THREADS`, default the
   CPU count; issue #29 item 6), both writing into preallocated outputs, timed alternately;
4. `hrc.plan(sc)` wall time from Python against the in-process solve time the plan reports
   (`Plan.solve_time_s`: the Rust wall time of the solve and the sampling).

Each figure is the minimum over `repeat` timings (timeit), the usual estimate of the cost without
the noise of other processes. Usage: python benches/python/bench_overhead.py [--json out.json]
"""
import argparse
import json
import os
import pathlib
import time
import timeit

import numpy as np

import hrc

ROOT = pathlib.Path(__file__).resolve().parents[2]
PANDA_URDF = ROOT / "crates" / "hrc-robot" / "models" / "panda.urdf"


def best(f, number, repeat):
    """Seconds per call: the minimum over `repeat` runs of `number` calls."""
    return min(timeit.repeat(f, number=number, repeat=repeat)) / number


def best_pair(f, g, number, repeat):
    """Seconds per call of f and of g, timed alternately (f, g, f, g, …) so that both see the same
    load of the machine; the minimum over `repeat` rounds of `number` calls each."""
    tf, tg = [], []
    for _ in range(repeat):
        tf.append(timeit.timeit(f, number=number))
        tg.append(timeit.timeit(g, number=number))
    return min(tf) / number, min(tg) / number


def best_pair_timed(f, g, repeat):
    """As `best_pair` with one call per round, where `f` times itself (returns seconds)."""
    tf, tg = [], []
    for _ in range(repeat):
        tf.append(f())
        tg.append(timeit.timeit(g, number=1))
    return min(tf), min(tg)


def measure(repeat=7, batch=10_000):
    import pinocchio as pin

    robot = hrc.Robot.panda()
    model = pin.buildModelFromUrdf(str(PANDA_URDF))
    data = model.createData()
    rng = np.random.default_rng(0)
    q = rng.uniform(robot.lower, robot.upper)
    qd, qdd = rng.uniform(-2, 2, 7), rng.uniform(-3, 3, 7)
    assert np.allclose(robot.rnea(q, qd, qdd), pin.rnea(model, data, q, qd, qdd), rtol=1e-12, atol=1e-12)
    single_hrc, single_pin = best_pair(lambda: robot.rnea(q, qd, qdd),
                                       lambda: pin.rnea(model, data, q, qd, qdd), 2_000, 10 * repeat)

    Q = rng.uniform(robot.lower, robot.upper, (batch, 7))
    V, A = rng.uniform(-2, 2, (batch, 7)), rng.uniform(-3, 3, (batch, 7))

    def loop():
        for k in range(batch):
            pin.rnea(model, data, Q[k], V[k], A[k])

    def batch_warm():
        # Steady-state throughput: three calls back to back, the best counts. The first call after
        # the 13 ms Python loop pays for waking rayon's workers and refilling the caches (a cold
        # call takes 0.67-0.85 ms against 0.45 ms warm on this machine); the loop's own warm-up is
        # negligible against its length.
        return min(timeit.timeit(lambda: robot.rnea(Q, V, A), number=1) for _ in range(3))

    batch_hrc, batch_pin = best_pair_timed(batch_warm, loop, repeat)

    # Pinocchio's batch API takes (nq, N) column-major matrices: the transposes of the C-ordered
    # (N, 7) arrays are exactly that, without a copy; the output is preallocated the same way.
    threads = int(os.environ.get("RAYON_NUM_THREADS", os.cpu_count()))
    pool = pin.ModelPool(model, threads)
    QT, VT, AT = Q.T, V.T, A.T
    tau_pin = np.zeros((batch, 7)).T
    tau_hrc = np.zeros((batch, 7))
    pin.rneaInParallel(threads, pool, QT, VT, AT, tau_pin)
    robot.rnea(Q, V, A, out=tau_hrc)
    assert np.allclose(tau_hrc, tau_pin.T, rtol=1e-12, atol=1e-9)
    par_hrc, par_pin = best_pair(lambda: robot.rnea(Q, V, A, out=tau_hrc),
                                 lambda: pin.rneaInParallel(threads, pool, QT, VT, AT, tau_pin),
                                 20, 3 * repeat)

    sc = hrc.Scenario.paper()
    walls, solves = [], []
    for _ in range(3 * repeat):
        t0 = time.perf_counter()
        p = hrc.plan(sc)
        walls.append(time.perf_counter() - t0)
        solves.append(p.solve_time_s)
    return {
        "rnea_single_hrc_us": single_hrc * 1e6,
        "rnea_single_pin_us": single_pin * 1e6,
        "rnea_single_ratio_hrc_over_pin": single_hrc / single_pin,
        "rnea_batch": batch,
        "rnea_batch_hrc_ms": batch_hrc * 1e3,
        "rnea_loop_pin_ms": batch_pin * 1e3,
        "rnea_batch_speedup": batch_pin / batch_hrc,
        "rnea_parallel_threads": threads,
        "rnea_batch_out_hrc_ms": par_hrc * 1e3,
        "rnea_in_parallel_pin_ms": par_pin * 1e3,
        "rnea_batch_ratio_hrc_over_pin_parallel": par_hrc / par_pin,
        "plan_python_ms": min(walls) * 1e3,
        "plan_in_process_ms": min(solves) * 1e3,
        "plan_ratio": min(walls) / min(solves),
        "load_average_1min": os.getloadavg()[0],
        "cpus": os.cpu_count(),
        "pinocchio": pin.__version__,
        "numpy": np.__version__,
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", help="also write the numbers to this file")
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    r = measure(args.repeat)
    print(json.dumps(r, indent=2))
    if args.json:
        pathlib.Path(args.json).write_text(json.dumps(r, indent=2) + "\n")


if __name__ == "__main__":
    main()
