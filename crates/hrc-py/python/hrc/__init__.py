"""hrc: physical human-robot collaboration in Python.

A thin layer over the hrc Rust crates: scenarios (``Scenario``), the iDRE planner (``plan``),
serial-arm dynamics (``Robot``), the closed loop (``run``, ``compare``, ``sweep``) and the pieces
to close your own loop (``Controller``, ``OnlinePlanner``). Arrays in and out are numpy float64,
SI units throughout (s, m, rad, N, N·m, kg).
"""
from ._hrc import *  # noqa: F401,F403
from ._hrc import __version__  # noqa: F401
from . import _hrc as _native

__all__ = [name for name in dir(_native) if not name.startswith("_")]
