"""The doors agree (issue #25): `hrc dynamics` (the CLI, a subprocess), `hrc.Robot.from_urdf`
(Python) and `hrc_robot_new` (the C ABI, ctypes on the cdylib of crates/hrc-ffi) load a URDF into
the same model by default, the full tree, and give equal DOF, joint names and tau, bit for bit, on
the upstream Panda with fingers (9 DOF), Baxter (19 DOF) and a 30-link random tree
(fixtures/robot/trees/random_tree.py 30 30). With ee_frame / --ee / hrc_robot_new_reduced they
reduce it the same way. Bit-equal: one loader, one RNEA, and the CLI prints each float in its
shortest round-trip form. Also: `Robot.info()` is the dict of `hrc robot info --format json`, and
`hrc.robot_scenario(...)["toml"]` is the file `hrc init --robot` writes, byte for byte."""
import ctypes
import json
import subprocess

import numpy as np
import pytest

import hrc
from conftest import FIXTURES, ROOT, hrc_cli
from test_same_numbers_c import ffi_lib, ok

TREES = FIXTURES / "robot" / "trees" / "urdf"
CASES = [("panda.urdf", 9), ("baxter.urdf", 19), ("tree30.urdf", 25)]
D = ctypes.c_double
PD = ctypes.POINTER(D)


def robot_lib():
    lib = ffi_lib()
    vp, sz = ctypes.c_void_p, ctypes.c_size_t
    lib.hrc_robot_new.argtypes = [ctypes.c_char_p, ctypes.POINTER(vp)]
    lib.hrc_robot_new_reduced.argtypes = [ctypes.c_char_p, ctypes.c_char_p,
                                          ctypes.POINTER(ctypes.c_char_p), PD, sz, ctypes.POINTER(vp)]
    lib.hrc_robot_free.argtypes = [vp]
    lib.hrc_robot_dof.argtypes = [vp, ctypes.POINTER(sz)]
    lib.hrc_robot_joint_name.argtypes = [vp, sz, ctypes.c_char_p, sz, ctypes.POINTER(sz)]
    lib.hrc_robot_rnea.argtypes = [vp, PD, PD, PD, PD, sz]
    for f in ("hrc_robot_new", "hrc_robot_new_reduced", "hrc_robot_dof", "hrc_robot_joint_name",
              "hrc_robot_rnea"):
        getattr(lib, f).restype = ctypes.c_int32
    return lib


def state(n, phase):
    return 0.9 * np.sin(np.arange(n) * 0.7 + phase)


def c_door(lib, handle, q, qd, qdd):
    """(dof, joint names, tau) through a C handle, which is freed."""
    try:
        n = ctypes.c_size_t()
        ok(lib, lib.hrc_robot_dof(handle, ctypes.byref(n)))
        names = []
        for i in range(n.value):
            buf, length = ctypes.create_string_buffer(64), ctypes.c_size_t()
            ok(lib, lib.hrc_robot_joint_name(handle, i, buf, 64, ctypes.byref(length)))
            names.append(buf.value.decode())
        tau = np.zeros(n.value)
        arr = [np.ascontiguousarray(a, float) for a in (q, qd, qdd)]
        ptr = [a.ctypes.data_as(PD) for a in arr] + [tau.ctypes.data_as(PD)]
        ok(lib, lib.hrc_robot_rnea(handle, *ptr, n.value))
        return n.value, names, tau
    finally:
        lib.hrc_robot_free(handle)


def cli_door(path, q, qd, qdd, *extra):
    fmt = lambda v: ",".join(repr(float(x)) for x in v)
    out = subprocess.run([hrc_cli(), "dynamics", "--robot", str(path), "--q", fmt(q), "--qd", fmt(qd),
                          "--qdd", fmt(qdd), *extra], check=True, capture_output=True, text=True)
    v = json.loads(out.stdout)
    return len(v["joint_names"]), v["joint_names"], np.array(v["tau"])


@pytest.mark.parametrize("file,dof", CASES)
def test_cli_python_and_c_load_the_full_tree(file, dof):
    lib = robot_lib()
    path = TREES / file
    robot = hrc.Robot.from_urdf(path)
    assert robot.dof == dof
    q, qd, qdd = state(dof, 0.1), state(dof, 1.3), state(dof, 2.9)
    py = (robot.dof, robot.joint_names, robot.rnea(q, qd, qdd))
    h = ctypes.c_void_p()
    ok(lib, lib.hrc_robot_new(str(path).encode(), ctypes.byref(h)))
    c = c_door(lib, h, q, qd, qdd)
    cli = cli_door(path, q, qd, qdd)
    for name, door in (("C", c), ("CLI", cli)):
        assert door[0] == py[0] and door[1] == py[1], name
        assert np.array_equal(door[2], py[2]), (name, np.max(np.abs(door[2] - py[2])))
    assert np.max(np.abs(py[2])) > 1e-3


def test_ee_frame_reduces_the_same_way_through_every_door():
    lib = robot_lib()
    path = TREES / "baxter.urdf"
    robot = hrc.Robot.from_urdf(path, ee_frame="left_gripper", locked_joints={"head_pan": 0.1})
    assert robot.dof == 7 and all(j.startswith("left_") for j in robot.joint_names)
    q, qd, qdd = state(7, 0.4), state(7, 1.1), state(7, 2.2)
    py = (robot.dof, robot.joint_names, robot.rnea(q, qd, qdd))
    h = ctypes.c_void_p()
    names = (ctypes.c_char_p * 1)(b"head_pan")
    values = (D * 1)(0.1)
    ok(lib, lib.hrc_robot_new_reduced(str(path).encode(), b"left_gripper", names, values, 1,
                                      ctypes.byref(h)))
    c = c_door(lib, h, q, qd, qdd)
    cli = cli_door(path, q, qd, qdd, "--ee", "left_gripper", "--lock", "head_pan=0.1")
    for door in (c, cli):
        assert door[:2] == py[:2] and np.array_equal(door[2], py[2])
    # ee_frame alone reduces too (as --ee): the right arm of Baxter.
    right = hrc.Robot.from_urdf(path, ee_frame="right_gripper")
    assert right.dof == 7 and right.joint_names == cli_door(path, q, qd, qdd, "--ee", "right_gripper")[1]


@pytest.mark.parametrize("robot", ["panda", str(TREES / "panda.urdf"), str(TREES / "baxter.urdf")])
def test_info_is_the_cli_json(robot):
    model = hrc.Robot.panda() if robot == "panda" else hrc.Robot.from_urdf(robot)
    out = subprocess.run([hrc_cli(), "robot", "info", robot, "--format", "json"], check=True,
                         capture_output=True, text=True)
    assert model.info() == json.loads(out.stdout)


@pytest.mark.parametrize("robot", ["panda", str(ROOT / "fixtures/robot/trees/urdf/xarm7.urdf")])
def test_robot_scenario_is_the_file_init_writes(robot, tmp_path):
    s = hrc.robot_scenario(robot)
    subprocess.run([hrc_cli(), "init", "--robot", robot, str(tmp_path / "s.toml")], check=True,
                   capture_output=True)
    assert (tmp_path / "s.toml").read_text() == s["toml"]
    p = s["poses"]
    assert len(p["q0"]) == len(s["joint_names"]) == len(p["joint_scale"])
    # The goal is the stated 0.3 m from the start.
    assert abs(np.linalg.norm(np.subtract(p["xf"], p["x0"])) - 0.3) < 1e-12
    with pytest.raises(ValueError, match="robot"):
        hrc.robot_scenario("kuka")
