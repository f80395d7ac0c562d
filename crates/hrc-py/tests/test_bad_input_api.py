"""Bad calls of the plan/run/control API (see test_bad_input.py for the rules)."""
import numpy as np
import pytest

import hrc
from test_bad_input import message

SC = hrc.Scenario.paper()

CASES = [
    ("plan_dt_zero", lambda: hrc.plan(SC, dt=0.0), ValueError, "dt"),
    ("plan_dt_nan", lambda: hrc.plan(SC, dt=float("nan")), ValueError, "dt"),
    ("plan_dt_str", lambda: hrc.plan(SC, dt="1ms"), TypeError, "dt"),
    ("plan_not_a_scenario", lambda: hrc.plan("paper"), TypeError, "sc"),
    ("run_unknown_controller", lambda: hrc.run(SC, controller="pid_deluxe"), ValueError, "pid_deluxe"),
    ("run_controller_not_str", lambda: hrc.run(SC, controller=3), TypeError, "controller"),
    ("sweep_bad_shard", lambda: hrc.sweep(SC, runs=4, seed=1, shard=(2, 1)), ValueError, "shard"),
    ("sweep_zero_runs", lambda: hrc.sweep(SC, runs=0, seed=1), ValueError, "runs"),
    ("sweep_negative_runs", lambda: hrc.sweep(SC, runs=-3, seed=1), (OverflowError, TypeError, ValueError), "runs"),
    ("controller_unknown", lambda: hrc.Controller(SC, controller="bar"), ValueError, "bar"),
    ("controller_step_shape", lambda: hrc.Controller(SC).step(0.0, np.zeros(3), np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2)), ValueError, "q"),
    ("controller_step_nan_t", lambda: hrc.Controller(SC).step(float("nan"), np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2)), ValueError, "t"),
    ("online_f_shape", lambda: hrc.OnlinePlanner(SC).tick(0.0, np.zeros(3)), ValueError, "f_measured"),
    ("online_dt_negative", lambda: hrc.OnlinePlanner(SC, dt=-1.0), ValueError, "dt"),
    ("online_goal_nan", lambda: hrc.OnlinePlanner(SC).replan(1.0, [np.nan, 0.0]), ValueError, "goal"),
    ("plan_feedback_shape", lambda: hrc.plan(SC, dt=0.01).feedback(1.0, np.zeros(2)), ValueError, "X"),
    ("plan_eval_nan", lambda: hrc.plan(SC, dt=0.01).eval(float("nan")), ValueError, "t"),
]


@pytest.mark.parametrize("call,exc,text", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_api_call_raises_the_documented_exception(call, exc, text):
    with pytest.raises(exc) as e:
        call()
    assert text in message(e.value), message(e.value)
