#!/usr/bin/env python3
"""Issue #29 item 5, measured side by side: a 10 s offline Panda run of hrc (plan, redundancy
resolution, controller and plant at 1 kHz: `hrc.run`, the loop of `hrc run`) against MuJoCo's
rollout of the same model at the same rate (10 000 RK4 steps of 1 ms, the plant of
fixtures/mujoco/replay_mujoco.py: the vendored URDF, inertias from the URDF, no contacts, limits,
damping or friction), in one process, interleaved round by round.

MuJoCo's side is the plant alone: `mujoco.rollout.rollout` in C (no Python per step), open loop,
with hrc's logged torques plus the logged human force as `J(q_k)ᵀ f_k` (held over the step) as
`qfrc_applied` (control_spec = mjSTATE_QFRC_APPLIED), from hrc's initial state. It does no
planning, no redundancy resolution and no control, so it is a lower bound on what MuJoCo would need
for the same closed loop. Both sides run on one thread.

    python3 benches/mujoco/closed_loop.py [--rounds 15] [--json out.json]

Prints min and median of each side (s) and the ratio hrc / MuJoCo; a report, not a check: no test
times anything (docs/BENCHMARKS.md "Closed loop against MuJoCo"). Tested: mujoco 4.0.1, the hrc
wheel of this tree (scripts/python_ci.sh installs both into target/python-venv).
"""

import argparse
import json
import os
import statistics
import sys
import time

import numpy as np
import mujoco
from mujoco import rollout

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "fixtures", "mujoco"))
import replay_mujoco  # noqa: E402  (the shared MuJoCo plant of the cross-checks)

import hrc  # noqa: E402


def panda10():
    """scenarios/panda_handover.toml with tf = 10 s (the instruction-count workload
    `panda_offline_10s` and the hrc-sim `sim` bench)."""
    src = open(os.path.join(ROOT, "scenarios", "panda_handover.toml")).read()
    if "tf = 4.0" not in src:
        sys.exit("closed_loop.py: scenarios/panda_handover.toml has no `tf = 4.0` to set to 10 s")
    return hrc.Scenario.from_toml(src.replace("tf = 4.0", "tf = 10.0", 1))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rounds", type=int, default=15, help="interleaved rounds (default 15)")
    ap.add_argument("--json", help="write the samples and the summary here")
    a = ap.parse_args()
    if a.rounds < 1:
        sys.exit("closed_loop.py: --rounds %d: expected at least 1" % a.rounds)

    sc = panda10()
    run = hrc.run(sc)
    if run.status != "ok":
        sys.exit("closed_loop.py: the hrc run ended with status %r" % run.status)
    tr = run.tracking
    n = 7
    t = np.asarray(tr["t"])
    q = np.stack([np.asarray(tr["q%d" % (i + 1)]) for i in range(n)], axis=1)
    dq = np.stack([np.asarray(tr["dq%d" % (i + 1)]) for i in range(n)], axis=1)
    tau = np.stack([np.asarray(tr["tau%d" % (i + 1)]) for i in range(n)], axis=1)
    steps = len(t) - 1  # torque k held on [t_k, t_k+1)
    if steps != 10_000:
        sys.exit("closed_loop.py: expected 10 000 steps of 1 ms, the run has %d" % steps)

    m = replay_mujoco.mujoco_model("panda")
    d = mujoco.MjData(m)
    if m.nv != n:
        sys.exit("closed_loop.py: the MuJoCo Panda has nv = %d, expected %d" % (m.nv, n))
    d.qpos[:] = q[0]
    d.qvel[:] = dq[0]
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    x0 = np.zeros(mujoco.mj_stateSize(m, spec))
    mujoco.mj_getState(m, d, x0, spec)
    ctrl_spec = mujoco.mjtState.mjSTATE_QFRC_APPLIED
    # The human force of the run (world axes, at the origin of panda_hand_tcp) as joint torques
    # J(q_k)ᵀ f_k held over the step (hrc's plant takes it per RK4 stage: O(dt) apart), with
    # MuJoCo's Jacobian at hrc's logged q_k, computed before the timing.
    hf = run.human_force
    f = np.stack([np.asarray(hf["f_h%d" % (c + 1)]) for c in range(3)], axis=1)
    body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, replay_mujoco.EE_BODY)
    jacp, jacr = np.zeros((3, n)), np.zeros((3, n))
    qfrc = tau[:steps].copy()
    for k in range(steps):
        d.qpos[:] = q[k]
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        mujoco.mj_jacBody(m, d, jacp, jacr, body)
        qfrc[k] += jacp.T @ f[k]
    d.qpos[:] = q[0]
    control = np.ascontiguousarray(qfrc[None, :, :])
    state_out = np.zeros((1, steps, x0.size))

    def mujoco_rollout():
        rollout.rollout(m, d, x0[None, :], control, control_spec=ctrl_spec, state=state_out,
                        skip_checks=False)

    # The rollout follows hrc's motion (a check that it is the same plant, torques and force): an
    # open-loop replay drifts (fixtures/mujoco/README.md), here also from the force held per step
    # instead of per RK4 stage, so only the first 0.5 s is compared (measured 6.1e-3 rad; a wrong
    # model, torque or force is off by radians).
    d.qpos[:] = q[0]
    d.qvel[:] = dq[0]
    mujoco.mj_getState(m, d, x0, spec)
    mujoco_rollout()
    qpos_idx = 1  # FULLPHYSICS state: time, then qpos
    q_mj = state_out[0, :, qpos_idx:qpos_idx + n]
    dev = float(np.max(np.abs(q_mj[:500] - q[1:501])))
    if not dev < 0.05:
        sys.exit("closed_loop.py: MuJoCo's motion is %.3g rad from hrc's within 0.5 s: not the "
                 "same plant" % dev)

    hrc_s, mj_s = [], []
    for _ in range(a.rounds):
        t0 = time.perf_counter()
        r = hrc.run(sc)
        hrc_s.append(time.perf_counter() - t0)
        if r.status != "ok":
            sys.exit("closed_loop.py: a timed hrc run ended with status %r" % r.status)
        t0 = time.perf_counter()
        mujoco_rollout()
        mj_s.append(time.perf_counter() - t0)

    out = {
        "hrc_s": hrc_s,
        "mujoco_s": mj_s,
        "hrc_min": min(hrc_s),
        "hrc_median": statistics.median(hrc_s),
        "mujoco_min": min(mj_s),
        "mujoco_median": statistics.median(mj_s),
        "ratio_min": min(hrc_s) / min(mj_s),
        "ratio_median": statistics.median(hrc_s) / statistics.median(mj_s),
        "mujoco_vs_hrc_first_0_5_s_max_rad": dev,
        "rounds": a.rounds,
        "mujoco": mujoco.__version__,
        "load_average": os.getloadavg(),
    }
    print("10 s Panda at 1 kHz, %d interleaved rounds, one thread each:" % a.rounds)
    print("  hrc.run (plan + redundancy + controller + plant): min %.4f s, median %.4f s"
          % (out["hrc_min"], out["hrc_median"]))
    print("  MuJoCo %s rollout (plant only, RK4, open loop):  min %.4f s, median %.4f s"
          % (mujoco.__version__, out["mujoco_min"], out["mujoco_median"]))
    print("  hrc / MuJoCo: %.2f (min), %.2f (median); target <= 0.2"
          % (out["ratio_min"], out["ratio_median"]))
    print("  MuJoCo's motion vs hrc's over the first 0.5 s: max %.1e rad" % dev)
    print("  load average %.1f %.1f %.1f" % out["load_average"])
    if a.json:
        with open(a.json, "w") as f:
            json.dump(out, f, indent=1)


if __name__ == "__main__":
    main()
