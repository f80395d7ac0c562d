"""hrc.plan / hrc.run against the CLI (bit-identical arrays), summaries, writing, and the GIL."""
import csv
import json
import threading

import numpy as np

import hrc
from conftest import ROOT


def read_csv(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    header, body = rows[0], np.array([[float(v) for v in r] for r in rows[1:]])
    return {name: body[:, j] for j, name in enumerate(header)}


def test_plan_is_bit_identical_to_plan_csv(paper_cli_run):
    cli = read_csv(paper_cli_run / "plan.csv")
    p = hrc.plan(hrc.Scenario.paper(), dt=0.001)
    assert p.status == "converged" and len(p) == len(cli["t"])
    assert np.array_equal(p.t, cli["t"])
    for j in range(2):
        i = j + 1
        assert np.array_equal(p.x[:, j], cli[f"x{i}"])
        assert np.array_equal(p.v[:, j], cli[f"dx{i}"])
        assert np.array_equal(p.f[:, j], cli[f"f_h{i}"])
        assert np.array_equal(p.u[:, j], cli[f"u{i}"])


def test_plan_and_run_arrays_are_fresh_copies_and_run_plan_is_one_object():
    # The rows are kept after the first access (a loop over p.x[k] does not re-evaluate every
    # sample); each access still returns a fresh array, so writing into one changes no other.
    p = hrc.plan(hrc.Scenario.paper())
    x = p.x
    x[:] = 0.0
    again = p.x
    assert again is not x and np.abs(again).max() > 0.1
    cols = p.columns()
    assert np.array_equal(cols["x1"], again[:, 0]) and np.array_equal(cols["u2"], p.u[:, 1])
    # A run's plan is made once too: the same object at every access.
    r = hrc.run(hrc.Scenario.paper())
    assert r.plan is r.plan and np.array_equal(r.plan.x, again)
    # Its tables are kept as columns: every access gives new arrays of the same values.
    q1 = r.tracking["q1"]
    kept = q1.copy()
    q1[:] = 0.0
    assert r.tracking["q1"] is not q1 and np.array_equal(r.tracking["q1"], kept)
    assert np.array_equal(r.human_force["f_h1"], r.to_pandas("human_force")["f_h1"].to_numpy())


def test_run_tracking_is_bit_identical_to_tracking_csv(paper_cli_run):
    cli = read_csv(paper_cli_run / "tracking.csv")
    r = hrc.run(hrc.Scenario.paper())
    assert r.status == "ok"
    tr = r.tracking
    assert list(tr) == list(cli)
    for name, col in cli.items():
        assert tr[name].dtype == np.float64
        assert np.array_equal(tr[name], col), name
    hf = read_csv(paper_cli_run / "human_force.csv")
    for name, col in hf.items():
        assert np.array_equal(r.human_force[name], col), name
    # summary.json: the same keys and, but for the wall times, the same values.
    cli_summary = json.loads((paper_cli_run / "summary.json").read_text())
    s = r.summary
    # The file adds the columns of the files it wrote (docs/NOTATION.md, "Column names").
    assert set(s) | {"files"} == set(cli_summary)
    assert [c["name"] for c in cli_summary["files"]["tracking.csv"]] == list(cli)
    assert s["tracking"]["rms_error"] == cli_summary["tracking"]["rms_error"]
    assert s["final_ee_error_m"] == cli_summary["final_ee_error_m"]
    assert s["plan"]["cost"] == cli_summary["plan"]["cost"]


def test_run_write_writes_what_the_cli_writes(tmp_path, paper_cli_run):
    r = hrc.run(hrc.Scenario.paper())
    paths = r.write(tmp_path / "out", figures=False)
    names = sorted(p.name for p in map(__import__("pathlib").Path, paths))
    # The CLI's folder also holds hrc-io's hidden lock and manifest (not results).
    assert names == sorted(p.name for p in paper_cli_run.iterdir() if not p.name.startswith("."))
    for name in ("plan.csv", "tracking.csv", "human_force.csv"):
        assert (tmp_path / "out" / name).read_bytes() == (paper_cli_run / name).read_bytes()


def test_controller_override_and_compare():
    sc = hrc.Scenario.paper()
    rows = hrc.compare(sc)
    assert [r["controller"] for r in rows] == ["neuro_pid", "fixed_pid", "pd_gravity", "computed_torque"]
    ct = hrc.run(sc, controller="computed_torque")
    row = rows[3]
    assert ct.summary["tracking"]["controller"] == "computed_torque"
    assert ct.summary["tracking"]["rms_error"] == row["rms_error"]


def test_sweep_rows_and_shards_concatenate():
    sc = hrc.Scenario.load(ROOT / "scenarios" / "handover_change.toml")
    whole = hrc.sweep(sc, runs=4, seed=7)
    parts = hrc.sweep(sc, runs=4, seed=7, shard=(0, 2)) + hrc.sweep(sc, runs=4, seed=7, shard=(1, 2))
    assert [r["run"] for r in whole] == [0, 1, 2, 3]
    strip = lambda rows: [{k: v for k, v in r.items() if "time" not in k} for r in rows]
    assert strip(whole) == strip(parts)


def test_sweep_in_a_thread_leaves_the_main_thread_running():
    """hrc.sweep releases the GIL: while it runs in a thread, the main thread keeps executing Python
    (counted in iterations of a pure-Python loop)."""
    sc = hrc.Scenario.load(ROOT / "scenarios" / "handover_change.toml")
    out = {}
    th = threading.Thread(target=lambda: out.setdefault("rows", hrc.sweep(sc, runs=8, seed=3)))
    th.start()
    ticks = 0
    while th.is_alive():
        ticks += 1
        sum(range(100))
    th.join()
    assert len(out["rows"]) == 8
    # With the GIL held for the whole sweep the loop would run about once; released, it runs about
    # 10^5 times (both sides are CPU work, so the count does not depend on the machine's load much;
    # nothing is timed).
    assert ticks > 1000, ticks


def test_plan_eval_and_feedback():
    sc = hrc.Scenario.paper()
    p = hrc.plan(sc, dt=0.01)
    X = p.eval(p.t[100])
    assert X.shape == (6,)
    assert np.array_equal(X[:2], p.x[100]) and np.array_equal(X[4:], p.f[100])
    d = sc.to_dict()
    d["planner"] = {**d.get("planner", {}), "method": "backward"}
    pb = hrc.plan(hrc.Scenario.from_dict(d), dt=0.01)
    k = 300
    # On the optimal trajectory the feedback law gives back the open-loop input.
    assert np.allclose(pb.feedback(pb.t[k], pb.eval(pb.t[k])), pb.u[k], rtol=1e-6, atol=1e-8)
