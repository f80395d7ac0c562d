#!/usr/bin/env python3
"""hrc.Robot against Pinocchio (pin.rnea, pin.crba, pin.aba) on random states of the Panda and
the UR5, loaded by Pinocchio from the same vendored URDFs. Exits 1 if a relative error exceeds 1e-12.

Usage: python examples/python/pinocchio_check.py [n_states]   (default 200)
"""
import pathlib
import sys

import numpy as np
import pinocchio as pin

import hrc

MODELS = pathlib.Path(__file__).resolve().parents[2] / "crates" / "hrc-robot" / "models"
TOL = 1e-12


def rel(a, b):
    return np.linalg.norm(a - b) / max(np.linalg.norm(b), 1e-12)


def check(name, robot, n, seed=42):
    model = pin.buildModelFromUrdf(str(MODELS / f"{name}.urdf"))
    model.gravity.linear = np.array([0.0, 0.0, -9.81])
    data = model.createData()
    rng = np.random.default_rng(seed)
    Q = rng.uniform(robot.lower, robot.upper, (n, robot.dof))
    V = rng.uniform(-2, 2, (n, robot.dof))
    A = rng.uniform(-3, 3, (n, robot.dof))
    tau, M = robot.rnea(Q, V, A), robot.crba(Q)  # batches, one call each
    qdd = robot.aba(Q, V, tau)
    worst = {"rnea": 0.0, "crba": 0.0, "aba": 0.0}
    for k in range(n):
        worst["rnea"] = max(worst["rnea"], rel(tau[k], pin.rnea(model, data, Q[k], V[k], A[k])))
        Mp = pin.crba(model, data, Q[k])
        Mp = np.triu(Mp) + np.triu(Mp, 1).T
        worst["crba"] = max(worst["crba"], rel(M[k], Mp))
        worst["aba"] = max(worst["aba"], rel(qdd[k], pin.aba(model, data, Q[k], V[k], tau[k])))
    return worst


def main(n=200):
    ok = True
    for name in ("panda", "ur5"):
        worst = check(name, getattr(hrc.Robot, name)(), int(n))
        print(name, {k: f"{v:.1e}" for k, v in worst.items()})
        ok &= all(v <= TOL for v in worst.values())
    print("ok" if ok else f"FAILED: a relative error above {TOL}")
    return ok


if __name__ == "__main__":
    sys.exit(0 if main(*sys.argv[1:2]) else 1)
