"""The C ABI's telemetry hrc_online_state (issue #26), through ctypes on the cdylib of crates/hrc-ffi,
equals Python's hrc.OnlineController.state() bit for bit at every tick of the Panda's online run
(fed the (t, q, dq, f_meas) that `hrc run --online` logged), re-sweeps included."""
import ctypes
import subprocess

import numpy as np

import hrc
from conftest import ROOT, hrc_cli
from test_same_numbers_c import D, PD, ffi_lib, ok, read_csv

SCENARIO = ROOT / "scenarios" / "panda_handover_change.toml"
MAX_DOF = 8  # HRC_MAX_DOF
PHASE_TRACKING, PHASE_HOLDING = 1, 2


class HrcOnlineState(ctypes.Structure):
    """include/hrc.h's HrcOnlineState (struct_size first)."""
    _fields_ = [("struct_size", ctypes.c_size_t), ("ticks", ctypes.c_uint64), ("t", D),
                ("dof", ctypes.c_size_t), ("task_dim", ctypes.c_size_t),
                ("x", D * 3), ("x_ref", D * 3), ("v_ref", D * 3),
                ("q_d", D * MAX_DOF), ("dq_d", D * MAX_DOF),
                ("goal", D * 3), ("goal_estimate", D * 3),
                ("replans", ctypes.c_size_t), ("failed_replans", ctypes.c_size_t),
                ("task_phase", ctypes.c_size_t), ("phase", ctypes.c_int32),
                ("resweep_in_progress", ctypes.c_bool)]


def bits(a):
    return np.asarray(a, dtype=np.float64).view(np.uint64).tolist()


def test_c_state_equals_python_state_bit_for_bit(tmp_path):
    out = tmp_path / "cli"
    subprocess.run([hrc_cli(), "run", "--online", str(SCENARIO), "--out", str(out), "--no-report"],
                   check=True, capture_output=True)
    cols = read_csv(out / "online.csv")
    lib = ffi_lib()
    lib.hrc_online_state.argtypes = [ctypes.c_void_p, ctypes.POINTER(HrcOnlineState)]
    lib.hrc_online_state.restype = ctypes.c_int32
    sc_c, h = ctypes.c_void_p(), ctypes.c_void_p()
    ok(lib, lib.hrc_scenario_from_file(str(SCENARIO).encode(), ctypes.byref(sc_c)))
    ok(lib, lib.hrc_online_new(sc_c, ctypes.byref(h)))
    py = hrc.OnlineController(hrc.Scenario.load(SCENARIO))
    n, ne = py.dof, py.task_dim
    st = HrcOnlineState(struct_size=ctypes.sizeof(HrcOnlineState))
    ok(lib, lib.hrc_online_state(h, ctypes.byref(st)))
    assert st.ticks == 0 and st.phase == 0 and py.state()["last"] is None

    from test_online_controller import inputs
    t, q, dq, f = (np.ascontiguousarray(a) for a in inputs(cols, n, ne))
    tau = np.zeros(n)
    ptr = lambda a: a.ctypes.data_as(PD)
    in_progress = holding = 0
    for k in range(len(t)):
        py.step(float(t[k]), q[k], dq[k], f[k])
        ok(lib, lib.hrc_online_step(h, float(t[k]), ptr(q[k]), ptr(dq[k]), ptr(f[k]), ne, ptr(tau), n))
        ok(lib, lib.hrc_online_state(h, ctypes.byref(st)))
        s = py.state()
        last = s["last"]
        assert st.ticks == s["ticks"] == k + 1
        assert bits([st.t]) == bits([last["t"]])
        for name in ("x_ref", "v_ref", "x"):
            assert bits(list(getattr(st, name))[:ne]) == bits(last[name]), (name, k)
        for name in ("q_d", "dq_d"):
            assert bits(list(getattr(st, name))[:n]) == bits(last[name]), (name, k)
        assert bits(list(st.goal)[:ne]) == bits(s["goal"]), k
        assert bits(list(st.goal_estimate)[:ne]) == bits(s["goal_estimate"]), k
        assert (st.replans, st.failed_replans) == (s["replans"], s["failed_replans"])
        assert st.resweep_in_progress == s["replan_in_progress"], k
        assert st.phase == (PHASE_HOLDING if last["hold"] else PHASE_TRACKING)
        in_progress += st.resweep_in_progress
        holding += st.phase == PHASE_HOLDING
    # The run exercised the fields (so the comparison can fail).
    assert st.replans >= 1 and in_progress > 0 and holding > 0, (st.replans, in_progress, holding)
    lib.hrc_online_free(h)
    lib.hrc_scenario_free(sc_c)
