"""MuJoCo replays an online Panda run (project issue #16, fixtures/mujoco/panda_online_run): the
logged torques held per 1 ms tick, the logged human force at every RK4 stage and the scenario's
1 kg payload at the end effector reproduce the logged joint trajectory to <= 1e-3 rad over 4 s.
The committed log is checked against the current code by crates/hrc/tests/mujoco_online.rs."""
import json
import subprocess
import sys

import pytest

from conftest import FIXTURES, ROOT, hrc_cli

SCRIPT = FIXTURES / "mujoco" / "replay_mujoco.py"
RUN = FIXTURES / "mujoco" / "panda_online_run"
BOUND_RAD = 1e-3


def replay(log, out):
    subprocess.run([sys.executable, str(SCRIPT), "replay", str(log), "--robot", "panda",
                    "--payload-kg", "1.0", "--tf", "4", "--json", str(out)],
                   check=True, capture_output=True, cwd=ROOT)
    return json.loads(out.read_text())


def test_mujoco_replays_the_committed_online_log(tmp_path):
    pytest.importorskip("mujoco")
    r = replay(RUN / "online_replay_log.csv", tmp_path / "r.json")
    committed = json.loads((RUN / "replay_result.json").read_text())
    assert r["samples"] == 4001 and r["duration_s"] == 4.0
    assert r["max_joint_deviation_rad"] <= BOUND_RAD, r["max_joint_deviation_rad"]
    # The same MuJoCo and numpy (pinned in scripts/python_ci.sh) give the committed number.
    assert r["max_joint_deviation_rad"] == pytest.approx(committed["max_joint_deviation_rad"], rel=1e-6)
    assert r["max_joint_deviation_first_1s_rad"] < 1e-12
    assert r["rk4_stage_callback"]["calls_per_step"] == 4.0
    assert r["ee_check"]["max_abs_err_position_vs_logged_x_m"] < 1e-14


def test_mujoco_replays_the_clis_online_csv_as_is(tmp_path):
    """`hrc run --online` writes everything the replay needs into online.csv."""
    pytest.importorskip("mujoco")
    out = tmp_path / "run"
    subprocess.run([hrc_cli(), "run", "--online", str(ROOT / "scenarios" / "panda_handover_change.toml"),
                    "--out", str(out), "--no-report"], check=True, capture_output=True)
    r = replay(out / "online.csv", tmp_path / "r.json")
    committed = json.loads((RUN / "replay_result.json").read_text())
    assert r["max_joint_deviation_rad"] <= BOUND_RAD, r["max_joint_deviation_rad"]
    assert r["max_joint_deviation_rad"] == pytest.approx(committed["max_joint_deviation_rad"], rel=1e-6)
