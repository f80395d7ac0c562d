//! The online controller handle: [`hrc_rt::OnlineController`] behind the C ABI.

use std::ffi::c_char;

use hrc_rt::{ControllerConfig, Mode, OnlineController, OnlineError, ParamChange, StepError};

use crate::scenario::{catch, HrcScenario};
use crate::{emit, expect_len, guard, input, non_null, output, string, Failure, HrcStatus};

/// An opaque online controller: observer → planner tick (and rare re-sweep) → IK reference → joint
/// controller → torque-rate limiter, with no plant. One handle per control thread: a handle must not
/// be used by two threads at the same time (it may move between threads between calls).
pub struct HrcOnline {
    pub(crate) ctl: OnlineController,
    /// The ISO/TS 15066 check of the last tick (`hrc_online_safety`).
    pub(crate) safety: crate::safety::SafetyState,
    /// The last tick's telemetry (`hrc_online_state`).
    pub(crate) telemetry: crate::telemetry::Telemetry,
}

/// Sizes and timing of an online handle. The caller sets `struct_size` to `sizeof(HrcOnlineInfo)`
/// before `hrc_online_info`; the library refuses another size with `HRC_STATUS_ERR_STRUCT_SIZE`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HrcOnlineInfo {
    /// `sizeof(HrcOnlineInfo)` as the caller was compiled (set by the caller, checked by hrc).
    pub struct_size: usize,
    /// Number of joints: the length of `q`, `dq` and `tau_out`.
    pub dof: usize,
    /// Task dimension `n_e`: the number of force components used from the wrench.
    pub task_dim: usize,
    /// The control period `dt` (s) the controller integrates with; call `hrc_online_step` at `1/dt`.
    pub dt: f64,
    /// Plan start `t0` (s): the time of the first tick.
    pub t0: f64,
    /// Plan end `tf` (s): after it the reference holds the goal.
    pub tf: f64,
}

impl Default for HrcOnlineInfo {
    /// Zeros, with `struct_size` set (what a Rust caller passes to [`hrc_online_info`]).
    fn default() -> Self {
        Self {
            struct_size: std::mem::size_of::<Self>(),
            dof: 0,
            task_dim: 0,
            dt: 0.0,
            t0: 0.0,
            tf: 0.0,
        }
    }
}

pub(crate) fn online_failure(e: OnlineError) -> Failure {
    let status = match &e {
        OnlineError::Unsupported(_) => HrcStatus::ErrUnsupported,
        OnlineError::UnknownParameter { .. } => HrcStatus::ErrUnknownParameter,
        OnlineError::Robot(_) => HrcStatus::ErrRobot,
        _ => HrcStatus::ErrScenario,
    };
    Failure::new(status, e.to_string())
}

/// Creates the online controller of `scenario` (its `[online]`, `[robot]`, `[controller]`, `[sim]`,
/// `[phases]` sections; `docs/ONLINE.md`) and writes the handle to `*out`. Plans the initial
/// trajectory (allocates; call before the real-time loop).
///
/// Errors: `ERR_NULL`, `ERR_SCENARIO` (invalid settings), `ERR_UNSUPPORTED` (neither the planar 2-link
/// arm with `n_e = 2` nor an arm with more than 3 joints and `n_e = 3`), `ERR_ROBOT`, `ERR_PLAN_FAILED`.
///
/// # Safety
/// `scenario` is NULL or a live scenario handle; `out` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn hrc_online_new(
    scenario: *const HrcScenario,
    out: *mut *mut HrcOnline,
) -> HrcStatus {
    guard(|| {
        non_null(scenario, "scenario")?;
        non_null(out, "out")?;
        // SAFETY: a live handle by contract.
        let s = unsafe { &(*scenario).scenario };
        let cfg = ControllerConfig::from_scenario(s).map_err(online_failure)?;
        let h = HrcOnline::build(s, &cfg)?;
        // SAFETY: `out` is non-NULL and writable by contract.
        unsafe { emit(out, h) };
        Ok(HrcStatus::Ok)
    })
}

impl HrcOnline {
    /// The handle of a resolved configuration `cfg` of scenario `s`: the controller with its
    /// initial plan, the safety check, empty telemetry.
    pub(crate) fn build(
        s: &hrc_scenario::Scenario,
        cfg: &ControllerConfig,
    ) -> Result<Self, Failure> {
        let ctl = OnlineController::new(cfg, Mode::Online).map_err(online_failure)?;
        let safety = crate::safety::SafetyState::new(s, cfg)?;
        if !ctl.plan_status().is_ok() {
            return Err(Failure::new(
                HrcStatus::ErrPlanFailed,
                format!("the initial plan did not converge: {:?}", ctl.plan_status()),
            ));
        }
        Ok(HrcOnline {
            ctl,
            safety,
            telemetry: Default::default(),
        })
    }
}

/// Frees an online handle (NULL is a no-op).
///
/// # Safety
/// `h` is NULL or a handle from `hrc_online_new` not freed before.
#[no_mangle]
pub unsafe extern "C" fn hrc_online_free(h: *mut HrcOnline) {
    if !h.is_null() {
        // SAFETY: a live handle from `Box::into_raw` by contract.
        let b = unsafe { Box::from_raw(h) };
        let _ = catch(move || drop(b));
    }
}

/// Writes the handle's sizes and timing to `*info`, whose `struct_size` the caller has set to
/// `sizeof(HrcOnlineInfo)`. Errors: `ERR_NULL`, `ERR_STRUCT_SIZE` (another size: nothing written).
///
/// # Safety
/// `h` is NULL or a live handle; `info` is NULL or points to a writable `HrcOnlineInfo` whose
/// `struct_size` is set.
#[no_mangle]
pub unsafe extern "C" fn hrc_online_info(
    h: *const HrcOnline,
    info: *mut HrcOnlineInfo,
) -> HrcStatus {
    guard(|| {
        non_null(h, "h")?;
        non_null(info, "info")?;
        // SAFETY: `info` is non-NULL and, by contract, starts with its `size_t struct_size` (the
        // first field of every version of the struct); only that field is read before the check.
        let size = unsafe { std::ptr::read(info.cast::<usize>()) };
        let want = std::mem::size_of::<HrcOnlineInfo>();
        if size != want {
            return Err(Failure::new(
                HrcStatus::ErrStructSize,
                format!("`info->struct_size` = {size}: expected sizeof(HrcOnlineInfo) = {want}"),
            ));
        }
        // SAFETY: a live handle by contract.
        let c = unsafe { &(*h).ctl };
        let horizon = c.horizon();
        // SAFETY: `info` is non-NULL and writable by contract.
        unsafe {
            *info = HrcOnlineInfo {
                struct_size: want,
                dof: c.dof(),
                task_dim: c.task_dim(),
                dt: c.dt(),
                t0: horizon.t0,
                tf: horizon.tf,
            }
        };
        Ok(HrcStatus::Ok)
    })
}

fn step_failure(e: StepError) -> Failure {
    let status = match e {
        StepError::Length { .. } => HrcStatus::ErrLength,
        StepError::NonFinite { .. } => HrcStatus::ErrNonFinite,
        StepError::Unreachable { .. } | StepError::NonFiniteTorque => HrcStatus::ErrDiverged,
    };
    Failure::new(status, e.to_string())
}

/// One control tick, the controller side of the loop: measured joint positions `q` (rad) and
/// velocities `dq` (rad/s), each of length `n` (= `dof`), and the measured human force in `wrench`
/// (N; `n_wrench` = `task_dim` components, or a 6-component wrench `[fx, fy, fz, tx, ty, tz]` of
/// which the first `task_dim` are used) in; the torque (N·m) for the next period written to
/// `tau_out` (length `n`). `t` is the scenario time (s): `t0` at the first tick, then `+dt` per tick.
///
/// Real-time safety: no allocation, no lock, no system call (other than reading the clock while a
/// re-plan runs, and, in background mode with `online.background_poll_period = 0`, waking the worker
/// once per re-plan; by default the worker polls), bounded time. A re-plan
/// decided by the intent observer runs time-sliced by default (`online.replan_mode`): each tick does
/// a bounded slice (Panda: worst tick about 6× a plain one, docs/BENCHMARKS.md "Worst-case tick")
/// and the plan takes effect about 60 ticks later; `HRC_REPLAN_BACKGROUND`
/// (`hrc_online_set_replan_mode`) moves it to a worker thread and the tick only looks whether it is
/// done; `HRC_REPLAN_IN_TICK` is the whole re-sweep in the deciding tick (about 1.2 ms on the Panda:
/// longer than a 1 kHz cycle).
///
/// Returns `OK`, or `WARN_RATE_LIMITED` when the torque-rate limiter changed the torque. Errors
/// (nothing written to `tau_out`): `ERR_NULL`, `ERR_LENGTH` (`n` ≠ dof, `n_wrench` ∉ {task_dim, 6}),
/// `ERR_NON_FINITE` (NaN or infinite `t`, `q`, `dq` or force: the state is unchanged),
/// `ERR_DIVERGED` (unreachable or singular reference, non-finite torque: stop or reset).
///
/// # Safety
/// `h` is NULL or a live handle used by no other thread during the call; `q`, `dq` are NULL or point
/// to `n` doubles, `wrench` to `n_wrench`, `tau_out` to `n` writable doubles not overlapping them.
#[no_mangle]
pub unsafe extern "C" fn hrc_online_step(
    h: *mut HrcOnline,
    t: f64,
    q: *const f64,
    dq: *const f64,
    wrench: *const f64,
    n_wrench: usize,
    tau_out: *mut f64,
    n: usize,
) -> HrcStatus {
    guard(|| {
        non_null(h, "h")?;
        non_null(q, "q")?;
        non_null(dq, "dq")?;
        non_null(wrench, "wrench")?;
        non_null(tau_out, "tau_out")?;
        // SAFETY: a live handle, not shared during the call, by contract.
        let hh = unsafe { &mut *h };
        let c = &mut hh.ctl;
        expect_len("n", n, c.dof())?;
        let ne = c.task_dim();
        if n_wrench != ne && n_wrench != 6 {
            expect_len("n_wrench", n_wrench, ne)?;
        }
        // SAFETY: non-NULL, lengths as documented by contract.
        let (q, dq, w, tau) = unsafe {
            (
                input(q, n),
                input(dq, n),
                input(wrench, n_wrench),
                output(tau_out, n),
            )
        };
        let tick = c.step_tick(t, q, dq, &w[..ne], tau);
        hh.telemetry.record(t, &tick);
        let tick = tick.map_err(step_failure)?;
        hh.safety.record(t, q, dq, &w[..ne]);
        Ok(if tick.limited {
            HrcStatus::WarnRateLimited
        } else {
            HrcStatus::Ok
        })
    })
}

/// Changes a parameter while running, blended from its current value to `values` (`n` doubles) over
/// `ramp_s` seconds (quintic smoothstep, from the last tick's time) so that the commanded torque does
/// not jump. Names and values (diagonal matrices take 1 value for all axes or `task_dim` values):
///
/// | name | unit | values |
/// |---|---|---|
/// | `impedance.m` | kg | > 0 |
/// | `impedance.b` | N·s/m | ≥ 0 |
/// | `impedance.k` | N/m | ≥ 0 |
/// | `human.kd` | s | > 0 |
/// | `human.kp` | 1 | ≥ 0 |
/// | `human.kh` | N/m | > 0 |
/// | `online.torque_rate_limit` | N·m/s | 1 value ≥ 0 (0: off) |
/// | `goal` | m | `task_dim` values |
///
/// Returns `OK`, or `WARN_UNRAMPED` for `ramp_s = 0` (applied as a step: the torque may jump, the
/// ros2_controllers #1169 case). Errors (nothing changed): `ERR_NULL`, `ERR_UTF8`,
/// `ERR_UNKNOWN_PARAMETER`, `ERR_LENGTH`, `ERR_INVALID_VALUE` (out of range, NaN, `ramp_s` < 0).
/// Allocation-free on success.
///
/// # Safety
/// `h` is NULL or a live handle used by no other thread during the call; `name` is NULL or a
/// NUL-terminated string; `values` is NULL or points to `n` doubles.
#[no_mangle]
pub unsafe extern "C" fn hrc_online_set_param(
    h: *mut HrcOnline,
    name: *const c_char,
    values: *const f64,
    n: usize,
    ramp_s: f64,
) -> HrcStatus {
    guard(|| {
        non_null(h, "h")?;
        non_null(name, "name")?;
        non_null(values, "values")?;
        // SAFETY: live handle, NUL-terminated name, `n` doubles, by contract.
        let (c, name, v) = unsafe { (&mut (*h).ctl, string(name, "name")?, input(values, n)) };
        let change = c.set_param(name, v, ramp_s).map_err(|e| {
            let status = match e {
                OnlineError::UnknownParameter { .. } => HrcStatus::ErrUnknownParameter,
                OnlineError::DimensionMismatch { .. } => HrcStatus::ErrLength,
                _ => HrcStatus::ErrInvalidValue,
            };
            Failure::new(status, e.to_string())
        })?;
        match change {
            ParamChange::Ramped => Ok(HrcStatus::Ok),
            ParamChange::Step => Err(Failure::new(
                HrcStatus::WarnUnramped,
                format!(
                    "`{name}` changed with ramp_s = 0: applied as a step, the commanded torque may \
                     jump (use ramp_s > 0)"
                ),
            )),
        }
    })
}

/// Returns the controller to its state right after `hrc_online_new` (initial plan, observer,
/// controller states; runtime parameter changes undone). Plans anew: allocates, call it outside the
/// real-time loop. Errors: `ERR_NULL`, `ERR_PLAN_FAILED`.
///
/// # Safety
/// `h` is NULL or a live handle used by no other thread during the call.
#[no_mangle]
pub unsafe extern "C" fn hrc_online_reset(h: *mut HrcOnline) -> HrcStatus {
    guard(|| {
        non_null(h, "h")?;
        // SAFETY: a live handle, not shared during the call, by contract.
        let hh = unsafe { &mut *h };
        hh.safety.reset();
        hh.telemetry = Default::default();
        let c = &mut hh.ctl;
        c.reset()
            .map_err(|e| Failure::new(HrcStatus::ErrPlanFailed, e.to_string()))?;
        Ok(HrcStatus::Ok)
    })
}

/// Checks the last tick's measured `q`, `dq` and force (as passed to `hrc_online_step`) against
/// ISO/TS 15066 and writes the result to `*out`, whose `struct_size` the caller has set to
/// `sizeof(HrcSafety)`. A negative margin is a result (`violated`), not an error. Allocation-free
/// (about one mass matrix and one 3×3 eigen-decomposition; call it at the control rate or slower).
///
/// Errors (nothing written): `ERR_NULL`, `ERR_STRUCT_SIZE`, `ERR_INVALID_VALUE` (no tick since
/// `hrc_online_new` or `hrc_online_reset`), `ERR_ROBOT` (a mass matrix that is not positive definite).
///
/// # Safety
/// `h` is NULL or a live handle used by no other thread during the call; `out` is NULL or points to
/// a writable `HrcSafety` whose `struct_size` is set.
#[no_mangle]
pub unsafe extern "C" fn hrc_online_safety(
    h: *mut HrcOnline,
    out: *mut crate::safety::HrcSafety,
) -> HrcStatus {
    guard(|| {
        non_null(h, "h")?;
        non_null(out, "out")?;
        // SAFETY: `out` is non-NULL and, by contract, starts with its `size_t struct_size`; only
        // that field is read before the check.
        let size = unsafe { std::ptr::read(out.cast::<usize>()) };
        let want = std::mem::size_of::<crate::safety::HrcSafety>();
        if size != want {
            return Err(Failure::new(
                HrcStatus::ErrStructSize,
                format!("`out->struct_size` = {size}: expected sizeof(HrcSafety) = {want}"),
            ));
        }
        // SAFETY: a live handle, not shared during the call, by contract.
        let result = unsafe { &mut (*h).safety }.last(want)?;
        // SAFETY: `out` is non-NULL and writable by contract.
        unsafe { *out = result };
        Ok(HrcStatus::Ok)
    })
}
