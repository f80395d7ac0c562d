"""The examples of examples/python run and say what they should."""
import runpy
import sys

import pytest

from conftest import EXAMPLES


def run_example(name, argv):
    old = sys.argv
    sys.argv = [str(EXAMPLES / name)] + argv
    try:
        return runpy.run_path(str(EXAMPLES / name), run_name="example")
    finally:
        sys.argv = old


def test_reproduce_fig4(tmp_path):
    ns = run_example("reproduce_fig4.py", [])
    out = tmp_path / "fig4.png"
    run = ns["main"](str(out))
    assert out.stat().st_size > 10_000
    assert run.status == "ok"


def test_pinocchio_check():
    pytest.importorskip("pinocchio")
    ns = run_example("pinocchio_check.py", [])
    assert ns["main"](50) is True


def test_mujoco_loop_matches_hrcs_own_simulator(tmp_path):
    """docs/PYTHON.md: MuJoCo closed through hrc.OnlinePlanner + hrc.Controller at 1 kHz stays
    within 1.9 mm (end effector) of hrc's own simulator on the Panda hand-over, and both end
    3.4-3.5 mm from the goal. The joints differ by up to 0.15 rad: the Python loop resolves the
    redundancy by IK from the previous q_d, hrc's reference stage by its null-space law."""
    pytest.importorskip("mujoco")
    ns = run_example("mujoco_loop.py", [])
    r = ns["compare"](str(tmp_path / "mujoco.json"))
    assert r["ticks"] == 4001
    assert r["max_ee_difference_m"] < 3e-3, r
    assert r["final_ee_error_mujoco_m"] < 4.5e-3, r
    assert abs(r["final_ee_error_hrc_m"] - r["hrc_summary_final_ee_error_m"]) < 1e-12, r
    assert r["max_joint_difference_rad"] < 0.25, r
