"""MuJoCo replays an online Panda run (project issue #16, fixtures/mujoco/panda_online_run): the
logged torques of `hrc run --online scenarios/panda_handover.toml`, held per 1 ms tick, and the
logged human force at every RK4 stage reproduce the logged joint trajectory to <= 1e-3 rad over 4 s.
The committed log is checked against the current code by crates/hrc/tests/mujoco_online.rs.

The run with the change of mind (panda_handover_change.toml, 1 kg payload) is replayed as well, but
only what holds physically is asserted there: an open-loop torque replay of the arm amplifies its
rounding errors exponentially (~e^{7.5 t}), so it drifts to ~1.7e-2 rad at 4 s while the model
matches to rounding (the replay reset to the logged state every 0.5 s)."""
import json
import subprocess
import sys

import pytest

from conftest import FIXTURES, ROOT, hrc_cli

SCRIPT = FIXTURES / "mujoco" / "replay_mujoco.py"
RUN = FIXTURES / "mujoco" / "panda_online_run"
BOUND_RAD = 1e-3


def replay(log, out, payload_kg=0.0, resync=None):
    args = [sys.executable, str(SCRIPT), "replay", str(log), "--robot", "panda",
            "--payload-kg", repr(payload_kg), "--tf", "4", "--json", str(out)]
    if resync:
        args += ["--resync", repr(resync)]
    subprocess.run(args, check=True, capture_output=True, cwd=ROOT)
    return json.loads(out.read_text())


def online_run(scenario, out):
    subprocess.run([hrc_cli(), "run", "--online", str(ROOT / "scenarios" / scenario),
                    "--out", str(out), "--no-report"], check=True, capture_output=True)
    return out / "online.csv"


def test_mujoco_replays_the_committed_online_log(tmp_path):
    pytest.importorskip("mujoco")
    r = replay(RUN / "online_replay_log.csv", tmp_path / "r.json")
    committed = json.loads((RUN / "replay_result.json").read_text())
    assert r["samples"] == 4001 and r["duration_s"] == 4.0
    assert r["max_joint_deviation_rad"] <= BOUND_RAD, r["max_joint_deviation_rad"]
    # The same MuJoCo and numpy (pinned in scripts/python_ci.sh) give the committed number.
    assert r["max_joint_deviation_rad"] == pytest.approx(committed["max_joint_deviation_rad"], rel=1e-6)
    assert r["max_joint_deviation_first_1s_rad"] < 1e-13
    assert r["rk4_stage_callback"]["calls_per_step"] == 4.0
    assert r["ee_check"]["max_abs_err_position_vs_logged_x_m"] < 1e-14


def test_mujoco_replays_the_clis_online_csv_as_is(tmp_path):
    """`hrc run --online` writes everything the replay needs into online.csv."""
    pytest.importorskip("mujoco")
    r = replay(online_run("panda_handover.toml", tmp_path / "run"), tmp_path / "r.json")
    committed = json.loads((RUN / "replay_result.json").read_text())
    assert r["max_joint_deviation_rad"] <= BOUND_RAD, r["max_joint_deviation_rad"]
    assert r["max_joint_deviation_rad"] == pytest.approx(committed["max_joint_deviation_rad"], rel=1e-6)


def test_mujoco_replays_the_change_of_mind_run_to_rounding(tmp_path):
    """The online run of panda_handover_change.toml (re-sweeps, noise, delay, the scenario's 1 kg
    payload put at the end effector): reset to the logged state every 0.5 s MuJoCo follows it to
    rounding, open loop to <= 1e-6 rad over 2 s; the 4 s open-loop value is reported (the numbers
    docs/ONLINE.md §7.2 and fixtures/mujoco/README.md quote), not held to the 1e-3 bound."""
    pytest.importorskip("mujoco")
    log = online_run("panda_handover_change.toml", tmp_path / "run")
    r = replay(log, tmp_path / "r.json", payload_kg=1.0, resync=0.5)
    assert r["payload_kg"] == 1.0 and r["samples"] == 4001
    assert r["resync_0.5s"]["max_joint_deviation_rad"] <= 1e-12, r["resync_0.5s"]
    assert r["max_joint_deviation_first_2s_rad"] <= 1e-6, r["max_joint_deviation_first_2s_rad"]
    for key, quoted in [("max_joint_deviation_rad", 1.74e-2),
                        ("max_joint_deviation_first_2s_rad", 7.1e-9)]:
        assert r[key] == pytest.approx(quoted, rel=0.05), (key, r[key])
    assert r["resync_0.5s"]["max_joint_deviation_rad"] == pytest.approx(6.4e-15, rel=0.05)
