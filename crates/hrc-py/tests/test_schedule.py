"""The doors agree on the run's time grid (hrc_sim::Schedule, summary.json `schedule`): the CLI's
summary and Python's give the same steps, dt and decimation, and the series have the sample count
the grid says, offline and online."""
import json
import subprocess

import hrc
from conftest import ROOT, hrc_cli

PLANAR = ROOT / "scenarios" / "handover_change.toml"


def test_the_cli_and_python_report_the_same_schedule(paper_cli_run):
    cli = json.loads((paper_cli_run / "summary.json").read_text())["schedule"]
    r = hrc.run(hrc.Scenario.paper())
    assert r.summary["schedule"] == cli
    assert cli == {"t0": 0.0, "dt": 0.001, "steps": 10000, "decimation": 1}
    assert len(r.tracking["t"]) == cli["steps"] // cli["decimation"] + 1


def test_the_online_schedule_is_the_same_through_both_doors(tmp_path):
    out = tmp_path / "online"
    subprocess.run([hrc_cli(), "run", str(PLANAR), "--online", "--out", str(out), "--no-report"],
                   check=True, capture_output=True)
    cli = json.loads((out / "summary.json").read_text())["schedule"]
    r = hrc.run(hrc.Scenario.load(PLANAR), online=True)
    assert r.summary["schedule"] == cli
    assert len(r.online["t"]) == cli["steps"] + 1 == 8001
