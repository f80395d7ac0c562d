"""Shared paths and helpers of the hrc Python tests."""
import os
import pathlib
import shutil
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]
FIXTURES = ROOT / "fixtures"
EXAMPLES = ROOT / "examples" / "python"
PAPER_TOML = ROOT / "crates" / "hrc-scenario" / "scenarios" / "paper.toml"


def rel(a, b):
    """Norm-wise relative error ||a - b|| / max(||b||, 1e-12) (as crates/hrc-robot/tests/pinocchio.rs)."""
    import numpy as np

    a, b = np.asarray(a, float).ravel(), np.asarray(b, float).ravel()
    return float(np.linalg.norm(a - b) / max(np.linalg.norm(b), 1e-12))


def hrc_cli():
    """The `hrc` binary: $HRC_CLI, else target/release/hrc of this workspace (built by
    scripts/python_ci.sh). Without it the CLI comparison fails (set HRC_CLI) rather than passing."""
    path = os.environ.get("HRC_CLI") or str(ROOT / "target" / "release" / "hrc")
    if not os.path.exists(path):
        pytest.fail(f"the hrc CLI is needed at {path} (cargo build --release -p hrc-cli, or set HRC_CLI)")
    return path


@pytest.fixture(scope="session")
def paper_cli_run(tmp_path_factory):
    """`hrc run PAPER --no-report` of the paper scenario file (the same text as
    hrc.Scenario.paper(); without a file `hrc run` runs the two-configuration demo), into a
    temporary folder."""
    out = tmp_path_factory.mktemp("cli_paper")
    subprocess.run([hrc_cli(), "run", str(PAPER_TOML), "--out", str(out), "--no-report"],
                   check=True, capture_output=True)
    return out
