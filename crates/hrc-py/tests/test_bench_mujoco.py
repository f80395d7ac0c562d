"""benches/mujoco/closed_loop.py (issue #29 item 5, docs/BENCHMARKS.md "Closed loop against MuJoCo")
keeps working: one round, its plant check (MuJoCo's open-loop rollout of hrc's logged torques and
human force follows hrc's motion over the first 0.5 s; a wrong model, torque or force is off by
radians) and a complete, finite report. It times nothing that is asserted."""
import json
import math
import subprocess
import sys

import pytest

from conftest import ROOT

pytest.importorskip("mujoco")

SCRIPT = ROOT / "benches" / "mujoco" / "closed_loop.py"


def test_the_closed_loop_bench_runs_on_the_same_plant(tmp_path):
    out = tmp_path / "closed_loop.json"
    subprocess.run([sys.executable, str(SCRIPT), "--rounds", "1", "--json", str(out)],
                   check=True, capture_output=True, cwd=ROOT, timeout=300)
    r = json.loads(out.read_text())
    # Measured 6.1e-3 rad (the force held per step where hrc's plant takes it per RK4 stage).
    assert 0.0 < r["mujoco_vs_hrc_first_0_5_s_max_rad"] < 0.02
    for key in ("hrc_min", "hrc_median", "mujoco_min", "mujoco_median", "ratio_min", "ratio_median"):
        assert math.isfinite(r[key]) and r[key] > 0.0, key
    assert len(r["hrc_s"]) == len(r["mujoco_s"]) == 1


def test_bad_rounds_is_an_error_naming_the_flag():
    p = subprocess.run([sys.executable, str(SCRIPT), "--rounds", "0"], capture_output=True,
                       text=True, cwd=ROOT, timeout=60)
    assert p.returncode != 0
    assert "--rounds 0: expected at least 1" in p.stderr
