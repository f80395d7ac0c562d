//! # hrc-ffi
//!
//! The C ABI of hrc (project issue #15), for a robot's real-time loop in C or C++ (a ros2_control
//! `update()`, a libfranka torque callback, a UR RTDE loop). The header is `include/hrc.h`, generated
//! by cbindgen 0.29 (`tests/header.rs` fails when it is out of date). Usage, thread-safety rules and
//! measured timing: `docs/EMBEDDING.md`.
//!
//! - Opaque handles: [`HrcScenario`], [`HrcOnline`] (the online controller side,
//!   [`hrc_rt::OnlineController`]), [`HrcRobot`] (kinematics and dynamics).
//! - Caller-owned buffers with explicit lengths.
//! - Every entry point catches panics; the result is an [`HrcStatus`] (0 ok, > 0 a warning, < 0 an
//!   error) and [`hrc_last_error`] gives the message of the last error on the calling thread.
//! - [`hrc_online_step`] does not allocate and does not lock, re-plan ticks included (time-sliced
//!   or background re-plans, [`hrc_online_set_replan_mode`]; see its documentation).

use std::cell::RefCell;
use std::ffi::{c_char, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

mod budget;
mod online;
mod online_sensor;
mod online_state;
mod online_urdf;
mod replan;
mod robot;
mod safety;
mod scenario;
mod telemetry;

pub use budget::{
    hrc_memory_budget, limit_code, limit_name, HrcMemoryBudget, HRC_MEMORY_LIMIT_CGROUP_V1,
    HRC_MEMORY_LIMIT_CGROUP_V2, HRC_MEMORY_LIMIT_OVERRIDE, HRC_MEMORY_LIMIT_PHYSICAL,
    HRC_MEMORY_LIMIT_RLIMIT_AS, HRC_MEMORY_LIMIT_RLIMIT_DATA,
};
pub use online::{
    hrc_online_free, hrc_online_info, hrc_online_new, hrc_online_reset, hrc_online_safety,
    hrc_online_set_param, hrc_online_step, HrcOnline, HrcOnlineInfo,
};
pub use online_sensor::{
    hrc_online_sensor, hrc_online_set_robot_compensates_gravity, hrc_online_set_sensor,
    HrcSensorSettings, HRC_WRENCH_FRAME_BASE, HRC_WRENCH_FRAME_SENSOR, HRC_WRENCH_FRAME_TOOL,
    HRC_WRENCH_SIGN_APPLIED, HRC_WRENCH_SIGN_REACTION,
};
pub use online_state::{
    hrc_online_state, HrcOnlineState, HRC_MAX_DOF, HRC_PHASE_HOLDING, HRC_PHASE_NOT_STARTED,
    HRC_PHASE_TRACKING,
};
pub use online_urdf::hrc_online_new_with_urdf;
pub use replan::{
    hrc_online_replan_in_progress, hrc_online_set_replan_mode, HRC_REPLAN_BACKGROUND,
    HRC_REPLAN_IN_TICK, HRC_REPLAN_TIME_SLICED,
};
pub use robot::{
    hrc_robot_dof, hrc_robot_ee_position, hrc_robot_forward_dynamics, hrc_robot_free,
    hrc_robot_gravity, hrc_robot_jacobian, hrc_robot_joint_name, hrc_robot_new,
    hrc_robot_new_reduced, hrc_robot_rnea, HrcRobot,
};
pub use safety::HrcSafety;
pub use scenario::{
    hrc_scenario_free, hrc_scenario_from_file, hrc_scenario_from_toml, HrcScenario,
};

/// The result of every `hrc_*` call: `HRC_STATUS_OK` (0), a warning (> 0: the call did its work and
/// reports something), or an error (< 0: nothing was written to the outputs, and `hrc_last_error()`
/// gives the message).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HrcStatus {
    /// Success.
    Ok = 0,
    /// `hrc_online_set_param` with `ramp_s = 0`: the change is applied as a step, so the commanded
    /// torque may jump (the ros2_controllers #1169 case); the rate limiter still bounds it.
    WarnUnramped = 1,
    /// `hrc_online_step`: the torque-rate limiter changed the torque in this tick.
    WarnRateLimited = 2,
    /// A required pointer (handle, buffer, string or output) is NULL.
    ErrNull = -1,
    /// A buffer length does not match (`n` against the number of joints, `n_wrench`, …).
    ErrLength = -2,
    /// An input (time, state, force) is NaN or infinite.
    ErrNonFinite = -3,
    /// `hrc_online_set_param`: no parameter has this name.
    ErrUnknownParameter = -4,
    /// A value out of its range (`hrc_online_set_param` values or `ramp_s`, an `HrcSensorSettings`
    /// field), or a setup call after the first tick (`hrc_online_set_sensor`,
    /// `hrc_online_set_robot_compensates_gravity`).
    ErrInvalidValue = -5,
    /// The scenario could not be read or is invalid (file, TOML, a section's keys).
    ErrScenario = -6,
    /// The scenario is valid but not supported here (the online controller runs the planar 2-link
    /// arm with `n_e = 2` and arms with more than 3 joints, such as the Panda, with `n_e = 3`).
    ErrUnsupported = -7,
    /// The initial plan did not converge.
    ErrPlanFailed = -8,
    /// The tick could not produce a torque (unreachable or singular reference, non-finite torque):
    /// stop the robot or `hrc_online_reset`.
    ErrDiverged = -9,
    /// The robot could not be built (unknown name, bad URDF) or a dynamics call failed.
    ErrRobot = -10,
    /// A string argument is not UTF-8.
    ErrUtf8 = -11,
    /// A panic inside hrc was caught (a bug: please report the message).
    ErrPanic = -12,
    /// An info struct's `struct_size` is not the size this library was built with (the caller was
    /// compiled against another `hrc.h`): set it to `sizeof(HrcOnlineInfo)`; nothing was written.
    ErrStructSize = -13,
}

/// A failed call: its status and message.
pub(crate) struct Failure {
    status: HrcStatus,
    message: String,
}

impl Failure {
    pub(crate) fn new(status: HrcStatus, message: impl Into<String>) -> Self {
        Self {
            status,
            message: message.into(),
        }
    }
}

pub(crate) type CallResult = Result<HrcStatus, Failure>;

thread_local! {
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

fn set_last_error(message: &str) {
    let c = CString::new(message.replace('\0', " ")).unwrap_or_default();
    LAST_ERROR.with(|e| *e.borrow_mut() = c);
}

/// Runs one entry point: a panic becomes `HRC_STATUS_ERR_PANIC`, a failure its status; both set the
/// thread's last error. The success path neither allocates nor touches the message.
pub(crate) fn guard(f: impl FnOnce() -> CallResult) -> HrcStatus {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(s)) => s,
        Ok(Err(e)) => {
            set_last_error(&e.message);
            e.status
        }
        Err(p) => {
            let what = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            set_last_error(&format!("panic inside hrc: {what}"));
            HrcStatus::ErrPanic
        }
    }
}

/// A NULL check naming the argument.
pub(crate) fn non_null<T>(p: *const T, what: &str) -> Result<(), Failure> {
    if p.is_null() {
        Err(Failure::new(
            HrcStatus::ErrNull,
            format!("`{what}` is NULL: expected a valid pointer"),
        ))
    } else {
        Ok(())
    }
}

/// A length check naming the argument.
pub(crate) fn expect_len(what: &str, n: usize, expected: usize) -> Result<(), Failure> {
    if n == expected {
        Ok(())
    } else {
        Err(Failure::new(
            HrcStatus::ErrLength,
            format!("`{what}` = {n}: expected {expected}"),
        ))
    }
}

/// A caller's input buffer of `n` doubles as a slice.
///
/// # Safety
/// `p` is non-NULL (checked by the caller) and points to `n` readable doubles that stay valid and
/// unmodified for the duration of the call (the C contract of every `hrc_*` function).
pub(crate) unsafe fn input<'a>(p: *const f64, n: usize) -> &'a [f64] {
    // SAFETY: the function's contract.
    unsafe { std::slice::from_raw_parts(p, n) }
}

/// A caller's output buffer of `n` doubles as a slice.
///
/// # Safety
/// `p` is non-NULL (checked by the caller) and points to `n` writable doubles, not aliased by any
/// input of the call, valid for its duration.
pub(crate) unsafe fn output<'a>(p: *mut f64, n: usize) -> &'a mut [f64] {
    // SAFETY: the function's contract.
    unsafe { std::slice::from_raw_parts_mut(p, n) }
}

/// A caller's NUL-terminated UTF-8 string.
///
/// # Safety
/// `p` is non-NULL (checked by the caller) and points to a NUL-terminated string valid for the call.
pub(crate) unsafe fn string<'a>(p: *const c_char, what: &str) -> Result<&'a str, Failure> {
    // SAFETY: the function's contract.
    let c = unsafe { CStr::from_ptr(p) };
    c.to_str()
        .map_err(|e| Failure::new(HrcStatus::ErrUtf8, format!("`{what}` is not UTF-8: {e}")))
}

/// Moves `value` to the heap and writes its pointer to `out` (the caller frees it with the matching
/// `hrc_*_free`).
///
/// # Safety
/// `out` is non-NULL (checked by the caller) and writable.
pub(crate) unsafe fn emit<T>(out: *mut *mut T, value: T) {
    // SAFETY: the function's contract.
    unsafe { *out = Box::into_raw(Box::new(value)) };
}

/// The message of the last error on the calling thread (empty if none), as a NUL-terminated UTF-8
/// string owned by hrc. It stays valid until the next failing `hrc_*` call on the same thread. Never
/// NULL.
#[no_mangle]
pub extern "C" fn hrc_last_error() -> *const c_char {
    LAST_ERROR.with(|e| e.borrow().as_ptr())
}

/// The short name of a status code (`"ok"`, `"err_null"`, …; `"unknown"` for other values), a
/// static string.
#[no_mangle]
pub extern "C" fn hrc_status_name(status: i32) -> *const c_char {
    let s: &'static CStr = match status {
        0 => c"ok",
        1 => c"warn_unramped",
        2 => c"warn_rate_limited",
        -1 => c"err_null",
        -2 => c"err_length",
        -3 => c"err_non_finite",
        -4 => c"err_unknown_parameter",
        -5 => c"err_invalid_value",
        -6 => c"err_scenario",
        -7 => c"err_unsupported",
        -8 => c"err_plan_failed",
        -9 => c"err_diverged",
        -10 => c"err_robot",
        -11 => c"err_utf8",
        -12 => c"err_panic",
        -13 => c"err_struct_size",
        _ => c"unknown",
    };
    s.as_ptr()
}

/// Major version of hrc (`0.1.0` → 0). Compare with [`hrc_abi_version`] to check that the library
/// loaded at run time matches the header compiled against.
pub const HRC_VERSION_MAJOR: u32 = 0;
/// Minor version of hrc. Before 1.0 a new minor version may change the ABI (the SONAME is
/// `libhrc.so.0`; see `docs/EMBEDDING.md`).
pub const HRC_VERSION_MINOR: u32 = 1;
/// Patch version of hrc.
pub const HRC_VERSION_PATCH: u32 = 0;

/// The version of the library's ABI as `major * 10000 + minor * 100 + patch` (0.1.0 → 100): a
/// program checks it against `HRC_VERSION_MAJOR * 10000 + HRC_VERSION_MINOR * 100 +
/// HRC_VERSION_PATCH` of the header it was compiled with.
#[no_mangle]
pub extern "C" fn hrc_abi_version() -> u32 {
    HRC_VERSION_MAJOR * 10_000 + HRC_VERSION_MINOR * 100 + HRC_VERSION_PATCH
}

/// The version of hrc (`"0.1.0"`), a static string.
#[no_mangle]
pub extern "C" fn hrc_version() -> *const c_char {
    static V: &CStr =
        match CStr::from_bytes_with_nul(concat!(env!("CARGO_PKG_VERSION"), "\0").as_bytes()) {
            Ok(c) => c,
            Err(_) => c"unknown",
        };
    V.as_ptr()
}
