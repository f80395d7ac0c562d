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
