"""Type stubs of the hrc package (the native module hrc._hrc). SI units: s, m, rad, N, N·m, kg."""
from __future__ import annotations

import os
from typing import Any, Dict, List, Literal, Mapping, Optional, Tuple, TypedDict, Union

import numpy as np
import numpy.typing as npt

__version__: str

ArrayLike = npt.ArrayLike
F64 = npt.NDArray[np.float64]
PathLike = Union[str, "os.PathLike[str]"]

class ScenarioError(ValueError):
    """A scenario that cannot be read or is invalid."""
    file: str
    line: Optional[int]
    column: Optional[int]
    key: Optional[str]

class HrcError(RuntimeError):
    """A runtime failure (plan/IK/re-plan that did not converge, a failed write)."""

class Scenario:
    """A validated scenario (interaction model, task, planner, robot, controller, simulator)."""
    @staticmethod
    def paper() -> Scenario: ...
    @staticmethod
    def load(path: PathLike) -> Scenario: ...
    @staticmethod
    def from_toml(text: str, file: str = "<string>") -> Scenario: ...
    @staticmethod
    def from_dict(d: Dict[str, Any]) -> Scenario: ...
    def to_toml(self) -> str: ...
    def to_dict(self) -> Dict[str, Any]: ...
    @property
    def name(self) -> str: ...
    @property
    def file(self) -> str: ...
    @property
    def n_e(self) -> int:
        """Task-space dimension (1, 2 or 3)."""
    @property
    def t0(self) -> float:
        """Start time, s."""
    @property
    def tf(self) -> float:
        """Final time, s."""

# Typed results: the dicts of Plan.summary, Run.summary (= summary.json) and their parts.
class PlanStats(TypedDict):
    forward_steps: int
    backward_steps: int
    costate_steps: int
    rejected_steps: int
    rhs_evals: int
    max_condition: float

class PlanSummary(TypedDict):
    """Plan.summary and summary.json's "plan" (None for non-finite numbers)."""
    status: str
    cost: Optional[float]
    endpoint_error_start: Optional[float]
    endpoint_error_goal: Optional[float]
    free_costate_max: Optional[float]
    solve_time_s: float
    samples: int
    dt: float
    t0: float
    tf: float
    method: str
    stats: PlanStats

class TrackingSummary(TypedDict):
    """summary.json's "tracking" (per-joint lists in rad or N·m)."""
    controller: str
    status: str
    rms_error: List[float]
    max_error: List[float]
    final_error: List[float]
    rms_error_second_half: List[float]
    max_error_second_half: List[float]
    peak_torque: List[float]
    effort: float
    saturated_samples: int
    max_k_r: float
    max_theta_norm: float
    ec_norm_tail: float
    sim_time_s: float

class ReferenceSummary(TypedDict):
    """summary.json's "reference" (the IK / redundancy-resolution stage)."""
    min_singular_value: float
    damped_samples: int
    max_ik_residual_m: float
    joint_limit_violations: int
    min_joint_limit_margin_rad: Optional[float]
    redundancy_knot_every: int
    unreachable_samples: int
    max_unreachable_excess_m: float

class OnlineRunSummary(TypedDict):
    """summary.json's "online" and "offline" of an online run."""
    status: str
    final_distance_to_human_target_m: float
    final_distance_to_original_goal_m: float
    max_force_N: float
    final_force_N: float
    energy_exchanged_J: float
    replans: int
    replan_times_s: List[float]
    max_replan_time_s: float
    torque_rate_limited_ticks: int
    max_torque_step_Nm: float
    open_loop_ticks: int
    peak_torque_Nm: float
    max_torque_ratio: float
    torque_limit_ticks: int
    joint_limit_ticks: int

class Schedule(TypedDict):
    """The closed loop's time grid (summary.json `schedule`): start t0 and plant step dt (s), plant
    steps, and the controller's decimation (plant steps per controller period)."""
    t0: float
    dt: float
    steps: int
    decimation: int

class RunSummary(TypedDict, total=False):
    """Run.summary (= summary.json): the keys that apply to the run's mode are present (plan,
    tracking, reference, config offline; online, offline for an online run)."""
    scenario: str
    status: str
    schedule: Schedule
    plan: PlanSummary
    tracking: TrackingSummary
    start_mismatch_m: float
    final_ee_error_m: float
    reference: ReferenceSummary
    online: OnlineRunSummary
    offline: OnlineRunSummary
    safety: Dict[str, Any]
    warnings: List[str]
    config: Dict[str, Any]
    total_time_s: float

class Plan:
    """A solved plan sampled every dt: world positions (m), velocities (m/s), human force (N), input."""
    @property
    def t(self) -> F64:
        """(N,) sample times, s."""
    @property
    def x(self) -> F64:
        """(N, n_e) impedance position, m (world frame)."""
    @property
    def v(self) -> F64:
        """(N, n_e) velocity, m/s."""
    @property
    def f(self) -> F64:
        """(N, n_e) human force, N."""
    @property
    def u(self) -> F64:
        """(N, n_e) optimal input."""
    @property
    def n_e(self) -> int: ...
    @property
    def cost(self) -> Optional[float]: ...
    @property
    def status(self) -> str: ...
    @property
    def stats(self) -> PlanStats: ...
    @property
    def summary(self) -> PlanSummary: ...
    @property
    def solve_time_s(self) -> float:
        """In-process wall time of the solve and the sampling, s."""
    def eval(self, t: float) -> F64:
        """X(t) = [x (m), ẋ (m/s), f_h (N)], shape (3 n_e,)."""
    def feedback(self, t: float, X: ArrayLike) -> F64:
        """u(t, X) of the backward sweep, shape (n_e,)."""
    def columns(self) -> Dict[str, F64]:
        """The columns of plan.csv: t, x…, vx…, fx…, ux…."""
    def to_pandas(self) -> Any:
        """columns() as a pandas DataFrame (needs pandas)."""
    def __len__(self) -> int: ...

def plan(sc: Scenario, dt: float = 0.001) -> Plan:
    """Plans sc (iDRE) and samples it every dt seconds."""

def memory_budget() -> Dict[str, Any]:
    """The memory budget: {"bytes", "winner", "limits", "describe"}; the smallest of the cgroup
    limit, RLIMIT_AS, RLIMIT_DATA and half the physical memory, or HRC_MEMORY_BUDGET."""

def scenario_schema() -> Dict[str, Any]:
    """The JSON Schema (draft 2020-12) of the scenario format, as `hrc schema` prints it."""

def robot_scenario(robot: Union[PathLike, str]) -> Dict[str, Any]:
    """The 3-D hand-over scenario of `hrc init --robot` for a built-in name or a URDF path:
    {"robot", "ee_frame", "joint_names", "locked_joints", "poses": {"q0", "x0", "xf",
    "sigma_min_q0", "joint_scale"}, "toml"} ("toml": the file's text, byte for byte)."""

class Run:
    """A closed-loop run: plan, tracking series and summary.json."""
    @property
    def status(self) -> str:
        """ok, plan_failed or diverged."""
    @property
    def summary(self) -> RunSummary: ...
    @property
    def safety(self) -> Optional[Dict[str, Any]]:
        """The ISO/TS 15066 check (summary.json `safety`): per region the worst margin, when and where; None without [safety]."""
    @property
    def plan(self) -> Optional[Plan]: ...
    @property
    def tracking(self) -> Dict[str, F64]:
        """tracking.csv columns: t (s), q*, q_ref* (rad), dq*, dq_ref* (rad/s), e* (rad), ec* (rad/s), tau* (N·m), kR."""
    @property
    def human_force(self) -> Dict[str, F64]:
        """human_force.csv columns: t (s), f_h* (N), df_h* (N/s)."""
    @property
    def online(self) -> Dict[str, F64]:
        """online.csv columns of an online run (names as the library's header); {} offline."""
    @property
    def offline(self) -> Dict[str, F64]:
        """offline.csv columns (the replay of the initial plan) of an online run; {} offline."""
    def to_pandas(self, table: Optional[Literal["tracking", "human_force", "online", "offline"]] = None) -> Any:
        """A table as a pandas DataFrame (default: online for an online run, else tracking)."""
    def write(self, out_dir: PathLike, figures: bool = True) -> List["os.PathLike[str]"]:
        """Writes what `hrc run` writes; returns the paths (pathlib.Path)."""

def run(sc: Scenario, controller: Optional[str] = None, online: bool = False, dt: float = 0.001) -> Run:
    """Algorithm 1 (or the online mode) on sc."""

def compare(sc: Scenario) -> List[Dict[str, Any]]:
    """The rows of compare.csv (four controllers on one plan)."""

def sweep(sc: Scenario, runs: int, seed: int = 0, shard: Tuple[int, int] = (0, 1)) -> List[Dict[str, Any]]:
    """The rows of sweep.csv for the shard (i, k); runs in parallel with the GIL released."""

class Robot:
    """A serial arm or a kinematic tree. Methods take (n,) or batches (N, n) and return (…) or (N, …)."""
    @staticmethod
    def panda() -> Robot: ...
    @staticmethod
    def ur5() -> Robot: ...
    @staticmethod
    def planar2(m1: float = 5.0, m2: float = 5.0, l1: float = 1.0, l2: float = 1.0,
                lc1: Optional[float] = None, lc2: Optional[float] = None,
                i1: Optional[float] = None, i2: Optional[float] = None,
                gravity: float = 9.81) -> Robot: ...
    @staticmethod
    def from_urdf(path_or_xml: Union[PathLike, str], ee_frame: Optional[str] = None,
                  locked_joints: Optional[Mapping[str, float]] = None) -> Robot:
        """A URDF file, or its XML text (a str starting with '<'); trees are kept whole (as
        `hrc dynamics` and C's hrc_robot_new). ee_frame or locked_joints reduces to the control
        chain of the end effector (the listed joints fixed at their values, other joints off the
        chain at 0), as the CLI's --ee/--lock."""
    @property
    def frames(self) -> List[str]:
        """All frame names (one per URDF link)."""
    @property
    def dof(self) -> int: ...
    @property
    def name(self) -> str: ...
    @property
    def joint_names(self) -> List[str]: ...
    @property
    def lower(self) -> F64:
        """(n,) lower joint limits, rad or m."""
    @property
    def upper(self) -> F64:
        """(n,) upper joint limits, rad or m."""
    @property
    def ee_frame(self) -> str: ...
    def info(self) -> Dict[str, Any]:
        """The kinematic tree, the same dict as `hrc robot info --format json` prints."""
    # out=: a writeable C-contiguous float64 array of the result's shape, filled and returned.
    def rnea(self, q: ArrayLike, dq: ArrayLike, ddq: ArrayLike, out: Optional[F64] = None) -> F64:
        """τ = M q̈ + C q̇ + G, N·m."""
    def crba(self, q: ArrayLike, out: Optional[F64] = None) -> F64:
        """M(q), (n, n)."""
    def mass_matrix(self, q: ArrayLike, out: Optional[F64] = None) -> F64:
        """M(q), (n, n) (= crba)."""
    def nonlinear_effects(self, q: ArrayLike, dq: ArrayLike, out: Optional[F64] = None) -> F64:
        """C(q, q̇) q̇ + G(q), N·m."""
    def frame_jdot_qdot(self, q: ArrayLike, dq: ArrayLike, frame: Optional[str] = None,
                        out: Optional[F64] = None) -> F64:
        """(6,) J̇ q̇ of a frame, world axes: classical linear (m/s²) then angular (rad/s²)."""
    def aba(self, q: ArrayLike, dq: ArrayLike, tau: ArrayLike, f_ee: Optional[ArrayLike] = None,
            out: Optional[F64] = None) -> F64:
        """q̈ = M⁻¹(τ + Jᵀ f_ee − C q̇ − G), rad/s²."""
    def gravity(self, q: ArrayLike, out: Optional[F64] = None) -> F64:
        """G(q), N·m."""
    def coriolis(self, q: ArrayLike, dq: ArrayLike, out: Optional[F64] = None) -> F64:
        """C(q, q̇), (n, n)."""
    def jacobian(self, q: ArrayLike, frame: Optional[str] = None, out: Optional[F64] = None) -> F64:
        """(6, n) world-aligned frame Jacobian (linear rows first)."""
    def fk(self, q: ArrayLike, frame: Optional[str] = None, out: Optional[F64] = None) -> F64:
        """(4, 4) homogeneous world placement (m)."""
    def ik(self, x: ArrayLike, q0: ArrayLike, tolerance: float = 1e-10, max_iterations: int = 200) -> F64:
        """Joint angles (rad) putting the end effector at x (m)."""

class Controller:
    """The scenario's controller at the scenario's control period."""
    def __init__(self, sc: Scenario, controller: Optional[str] = None) -> None: ...
    def step(self, t: float, q: ArrayLike, dq: ArrayLike, q_ref: ArrayLike, dq_ref: ArrayLike,
             ddq_ref: ArrayLike) -> F64:
        """Torque τ (N·m), then the internal states advance one period."""
    def reset(self) -> None: ...
    @property
    def period(self) -> float: ...
    @property
    def dof(self) -> int: ...
    @property
    def name(self) -> str: ...

class OnlinePlanner:
    """Online re-optimization from the measured human force (backward sweep feedback law)."""
    def __init__(self, sc: Scenario, dt: float = 0.001) -> None: ...
    def tick(self, t: float, f_measured: ArrayLike) -> Dict[str, Any]:
        """{u, x_ref (m), dx_ref (m/s), ddx_ref (m/s²), f_h_ref (N), feedback (bool)}."""
    def replan(self, t: float, goal: ArrayLike) -> str: ...
    @property
    def dt(self) -> float: ...
    @property
    def n_e(self) -> int: ...


class TickState(TypedDict):
    """The last tick of an OnlineController (task vectors (n_e,), joint vectors (n,))."""
    t: float
    x: F64
    dx: F64
    x_ref: F64
    v_ref: F64
    next_x_ref: F64
    next_v_ref: F64
    u: F64
    q_d: F64
    dq_d: F64
    tau_raw: F64
    tau: F64
    raw_step: float
    step: float
    feedback: bool
    hold: bool
    limited: bool

class OnlineState(TypedDict):
    """OnlineController.state()."""
    ticks: int
    goal: F64
    goal_estimate: F64
    original_goal: F64
    replans: int
    failed_replans: int
    replan_times: F64
    plan_status: str
    replan_in_progress: bool
    last: Optional[TickState]

class OnlineController:
    """The online controller of a scenario (the C ABI's hrc_online_* handle): observer, planner
    tick, joint reference, joint controller, torque-rate limiter. Call step every dt from t0."""
    def __init__(self, sc: Scenario) -> None: ...
    def step(self, t: float, q: ArrayLike, dq: ArrayLike, wrench: ArrayLike,
             out: Optional[F64] = None) -> F64:
        """Torque τ (N·m, (n,)) for measured q (rad), dq (rad/s) and force (N, (n_e,) or (6,));
        written into out (returned) when given."""
    def state(self) -> OnlineState: ...
    def set_param(self, name: str, value: Union[float, ArrayLike], ramp_s: float) -> Literal["ramped", "step"]:
        """Ramped runtime change of impedance.m/b/k, human.kd/kp/kh, online.torque_rate_limit, goal."""
    def reset(self) -> None: ...
    @property
    def dof(self) -> int: ...
    @property
    def task_dim(self) -> int: ...
    @property
    def dt(self) -> float: ...
    @property
    def t0(self) -> float: ...
    @property
    def tf(self) -> float: ...
