//! Robot handles: kinematics and dynamics of a built-in arm or a URDF (`hrc-robot`).

use std::ffi::c_char;

use hrc_robot::{
    forward_dynamics, frame_jacobian, frame_position, gravity, load_robot, rnea, LockedJoint,
    Reduction, RobotData, RobotModel,
};

use crate::scenario::catch;
use crate::{emit, expect_len, guard, input, non_null, output, string, Failure, HrcStatus};

/// An opaque robot model with its workspace. Create with `hrc_robot_new`, free with
/// `hrc_robot_free`. Calls write into the handle's workspace: one handle per thread.
pub struct HrcRobot {
    model: RobotModel,
    data: RobotData,
}

fn robot_failure(e: hrc_robot::RobotError) -> Failure {
    Failure::new(HrcStatus::ErrRobot, e.to_string())
}

/// The model of `spec`: a built-in name, a `.urdf` path or URDF XML text (starting with `<`).
fn load(spec: &str) -> Result<RobotModel, Failure> {
    if spec.trim_start().starts_with('<') {
        RobotModel::from_urdf_str(spec)
    } else {
        load_robot(spec)
    }
    .map_err(robot_failure)
}

/// Loads `name_or_urdf`, reduces it by `reduction` and writes a new handle to `*out`.
///
/// # Safety
/// `name_or_urdf` is NULL or a NUL-terminated string; `out` is NULL or writable.
unsafe fn new_robot(
    name_or_urdf: *const c_char,
    out: *mut *mut HrcRobot,
    reduction: &Reduction,
) -> Result<HrcStatus, Failure> {
    non_null(name_or_urdf, "name_or_urdf")?;
    non_null(out, "out")?;
    // SAFETY: non-NULL, NUL-terminated by the function's contract.
    let spec = unsafe { string(name_or_urdf, "name_or_urdf") }?;
    let model = load(spec)?.reduce(reduction).map_err(robot_failure)?.model;
    let data = RobotData::new(model.dof());
    // SAFETY: `out` is non-NULL and writable by the function's contract.
    unsafe { emit(out, HrcRobot { model, data }) };
    Ok(HrcStatus::Ok)
}

/// Builds a robot from `name_or_urdf`: `"planar2"` (the paper's 2-link arm), `"panda"`, `"ur5"`, a
/// path ending in `.urdf`, or URDF XML text (starting with `<`). A kinematic tree is kept whole
/// (every moving joint: the model of `hrc dynamics` and Python's `hrc.Robot.from_urdf`); use
/// `hrc_robot_new_reduced` for the control chain of an end effector. Writes the handle to `*out`.
/// Errors: `ERR_NULL`, `ERR_UTF8`, `ERR_ROBOT` (unknown name, unreadable or invalid URDF).
///
/// # Safety
/// `name_or_urdf` is NULL or a NUL-terminated string; `out` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn hrc_robot_new(
    name_or_urdf: *const c_char,
    out: *mut *mut HrcRobot,
) -> HrcStatus {
    // SAFETY: the arguments as this function's contract.
    guard(|| unsafe { new_robot(name_or_urdf, out, &Reduction::default()) })
}

/// Builds a robot as `hrc_robot_new`, reduced to the control chain of an end effector (the CLI's
/// `hrc dynamics --ee FRAME --lock NAME=VALUE,…`, Python's `ee_frame=`, `locked_joints=`):
/// `ee_frame` names the end-effector frame (NULL: the model's default); the `n_locks` joints
/// `lock_names[i]` are locked at `lock_values[i]` (rad or m; both may be NULL when `n_locks` is 0)
/// and every other moving joint off the root→`ee_frame` path at 0 (clamped into its limits).
/// Errors: `ERR_NULL`, `ERR_UTF8`, `ERR_NON_FINITE` (a lock value), `ERR_ROBOT` (as
/// `hrc_robot_new`, an unknown frame or joint, a lock value outside the limits).
///
/// # Safety
/// `name_or_urdf` and a non-NULL `ee_frame` are NUL-terminated strings; when `n_locks` > 0,
/// `lock_names` holds `n_locks` NUL-terminated strings and `lock_values` `n_locks` doubles; `out`
/// is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn hrc_robot_new_reduced(
    name_or_urdf: *const c_char,
    ee_frame: *const c_char,
    lock_names: *const *const c_char,
    lock_values: *const f64,
    n_locks: usize,
    out: *mut *mut HrcRobot,
) -> HrcStatus {
    guard(|| {
        let ee_frame = if ee_frame.is_null() {
            None
        } else {
            // SAFETY: non-NULL, NUL-terminated by contract.
            Some(unsafe { string(ee_frame, "ee_frame") }?.to_string())
        };
        let mut locks = Vec::with_capacity(n_locks);
        if n_locks > 0 {
            non_null(lock_names, "lock_names")?;
            non_null(lock_values, "lock_values")?;
            // SAFETY: `n_locks` doubles and `n_locks` string pointers by contract.
            let (names, values) = unsafe {
                (
                    std::slice::from_raw_parts(lock_names, n_locks),
                    input(lock_values, n_locks),
                )
            };
            finite("lock_values", values)?;
            for (i, (&p, &value)) in names.iter().zip(values).enumerate() {
                let what = format!("lock_names[{i}]");
                non_null(p, &what)?;
                // SAFETY: non-NULL, NUL-terminated by contract.
                let name = unsafe { string(p, &what) }?.to_string();
                locks.push(LockedJoint { name, value });
            }
        }
        let reduction = Reduction {
            ee_frame,
            locked_joints: Some(locks),
        };
        // SAFETY: the arguments as this function's contract.
        unsafe { new_robot(name_or_urdf, out, &reduction) }
    })
}

/// Frees a robot handle (NULL is a no-op).
///
/// # Safety
/// `r` is NULL or a handle from `hrc_robot_new` not freed before.
#[no_mangle]
pub unsafe extern "C" fn hrc_robot_free(r: *mut HrcRobot) {
    if !r.is_null() {
        // SAFETY: a live handle from `Box::into_raw` by contract.
        let b = unsafe { Box::from_raw(r) };
        let _ = catch(move || drop(b));
    }
}

/// Writes the number of joints to `*dof`. Errors: `ERR_NULL`.
///
/// # Safety
/// `r` is NULL or a live handle; `dof` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn hrc_robot_dof(r: *const HrcRobot, dof: *mut usize) -> HrcStatus {
    guard(|| {
        non_null(r, "r")?;
        non_null(dof, "dof")?;
        // SAFETY: live handle and writable output by contract.
        unsafe { *dof = (*r).model.dof() };
        Ok(HrcStatus::Ok)
    })
}

/// Writes the name of joint `index` (0-based, in the order of `q`) into `buf` as a NUL-terminated
/// UTF-8 string of at most `capacity` bytes, and its length in bytes (without the NUL) to
/// `*len_out`. Errors: `ERR_NULL`, `ERR_INVALID_VALUE` (`index` ≥ dof), `ERR_LENGTH` (`capacity`
/// ≤ the length; `*len_out` is still written, so the caller can retry with `*len_out + 1`).
///
/// # Safety
/// `r` is NULL or a live handle; `buf` is NULL or holds `capacity` writable bytes; `len_out` is
/// NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn hrc_robot_joint_name(
    r: *const HrcRobot,
    index: usize,
    buf: *mut c_char,
    capacity: usize,
    len_out: *mut usize,
) -> HrcStatus {
    guard(|| {
        non_null(r, "r")?;
        non_null(buf, "buf")?;
        non_null(len_out, "len_out")?;
        // SAFETY: a live handle by contract.
        let model = unsafe { &(*r).model };
        let Some(joint) = model.joints().get(index) else {
            return Err(Failure::new(
                HrcStatus::ErrInvalidValue,
                format!(
                    "`index` = {index}: expected a joint index below the dof {}",
                    model.dof()
                ),
            ));
        };
        let name = joint.name.as_bytes();
        // SAFETY: `len_out` is non-NULL and writable by contract.
        unsafe { *len_out = name.len() };
        if capacity <= name.len() {
            return Err(Failure::new(
                HrcStatus::ErrLength,
                format!(
                    "`capacity` = {capacity}: expected at least {} (the name and its NUL)",
                    name.len() + 1
                ),
            ));
        }
        // SAFETY: `buf` holds `capacity` > name.len() writable bytes by contract.
        let out = unsafe { std::slice::from_raw_parts_mut(buf.cast::<u8>(), capacity) };
        out[..name.len()].copy_from_slice(name);
        out[name.len()] = 0;
        Ok(HrcStatus::Ok)
    })
}

/// Checks the handle and a state buffer `q` of length `n` (= dof, finite).
fn robot_and_state<'a>(
    r: *mut HrcRobot,
    q: *const f64,
    n: usize,
) -> Result<&'a mut HrcRobot, Failure> {
    non_null(r, "r")?;
    non_null(q, "q")?;
    // SAFETY: a live handle, used by no other thread during the call, by contract.
    let r = unsafe { &mut *r };
    expect_len("n", n, r.model.dof())?;
    Ok(r)
}

fn finite(what: &str, v: &[f64]) -> Result<(), Failure> {
    match v.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(i) => Err(Failure::new(
            HrcStatus::ErrNonFinite,
            format!("`{what}[{i}]` = {}: expected a finite number", v[i]),
        )),
    }
}

/// Inverse dynamics (RNEA) `τ = M(q)q̈ + C(q,q̇)q̇ + G(q)`: `q` (rad), `dq` (rad/s), `ddq` (rad/s²)
/// of length `n` (= dof) in, `tau_out` (N·m) of length `n` out. Allocation-free.
/// Errors: `ERR_NULL`, `ERR_LENGTH`, `ERR_NON_FINITE`.
///
/// # Safety
/// `r` is NULL or a live handle used by no other thread during the call; each buffer is NULL or
/// holds `n` doubles (`tau_out` writable, not overlapping the inputs).
#[no_mangle]
pub unsafe extern "C" fn hrc_robot_rnea(
    r: *mut HrcRobot,
    q: *const f64,
    dq: *const f64,
    ddq: *const f64,
    tau_out: *mut f64,
    n: usize,
) -> HrcStatus {
    guard(|| {
        let r = robot_and_state(r, q, n)?;
        non_null(dq, "dq")?;
        non_null(ddq, "ddq")?;
        non_null(tau_out, "tau_out")?;
        // SAFETY: non-NULL buffers of `n` doubles by contract.
        let (q, dq, ddq, out) =
            unsafe { (input(q, n), input(dq, n), input(ddq, n), output(tau_out, n)) };
        for (w, v) in [("q", q), ("dq", dq), ("ddq", ddq)] {
            finite(w, v)?;
        }
        let tau = rnea(&r.model, &mut r.data, q, dq, ddq).map_err(robot_failure)?;
        out.copy_from_slice(tau.as_slice());
        Ok(HrcStatus::Ok)
    })
}

/// Forward dynamics (ABA) `q̈ = M(q)⁻¹(τ − C(q,q̇)q̇ − G(q))`: `q`, `dq`, `tau` of length `n` in,
/// `ddq_out` (rad/s²) of length `n` out. For a caller's plant model. Allocation-free.
/// Errors: `ERR_NULL`, `ERR_LENGTH`, `ERR_NON_FINITE`.
///
/// # Safety
/// As `hrc_robot_rnea`.
#[no_mangle]
pub unsafe extern "C" fn hrc_robot_forward_dynamics(
    r: *mut HrcRobot,
    q: *const f64,
    dq: *const f64,
    tau: *const f64,
    ddq_out: *mut f64,
    n: usize,
) -> HrcStatus {
    guard(|| {
        let r = robot_and_state(r, q, n)?;
        non_null(dq, "dq")?;
        non_null(tau, "tau")?;
        non_null(ddq_out, "ddq_out")?;
        // SAFETY: non-NULL buffers of `n` doubles by contract.
        let (q, dq, tau, out) =
            unsafe { (input(q, n), input(dq, n), input(tau, n), output(ddq_out, n)) };
        for (w, v) in [("q", q), ("dq", dq), ("tau", tau)] {
            finite(w, v)?;
        }
        let ddq = forward_dynamics(&r.model, &mut r.data, q, dq, tau).map_err(robot_failure)?;
        out.copy_from_slice(ddq.as_slice());
        Ok(HrcStatus::Ok)
    })
}

/// Generalized gravity `G(q)` (N·m): `q` of length `n` in, `g_out` of length `n` out.
/// Allocation-free. Errors: `ERR_NULL`, `ERR_LENGTH`, `ERR_NON_FINITE`.
///
/// # Safety
/// As `hrc_robot_rnea`.
#[no_mangle]
pub unsafe extern "C" fn hrc_robot_gravity(
    r: *mut HrcRobot,
    q: *const f64,
    g_out: *mut f64,
    n: usize,
) -> HrcStatus {
    guard(|| {
        let r = robot_and_state(r, q, n)?;
        non_null(g_out, "g_out")?;
        // SAFETY: non-NULL buffers of `n` doubles by contract.
        let (q, out) = unsafe { (input(q, n), output(g_out, n)) };
        finite("q", q)?;
        let g = gravity(&r.model, &mut r.data, q).map_err(robot_failure)?;
        out.copy_from_slice(g.as_slice());
        Ok(HrcStatus::Ok)
    })
}

/// End-effector frame Jacobian (6×n, column-major, LOCAL_WORLD_ALIGNED: rows 0–2 the linear velocity
/// of the frame origin in m/s, rows 3–5 the angular velocity in rad/s, world axes): `q` of length `n`
/// in, `jac_out` of length `n_jac` = 6·n out. Allocation-free.
/// Errors: `ERR_NULL`, `ERR_LENGTH`, `ERR_NON_FINITE`.
///
/// # Safety
/// As `hrc_robot_rnea`, with `jac_out` holding `n_jac` writable doubles.
#[no_mangle]
pub unsafe extern "C" fn hrc_robot_jacobian(
    r: *mut HrcRobot,
    q: *const f64,
    n: usize,
    jac_out: *mut f64,
    n_jac: usize,
) -> HrcStatus {
    guard(|| {
        let r = robot_and_state(r, q, n)?;
        non_null(jac_out, "jac_out")?;
        expect_len("n_jac", n_jac, 6 * n)?;
        // SAFETY: non-NULL buffers of `n` and `n_jac` doubles by contract.
        let (q, out) = unsafe { (input(q, n), output(jac_out, n_jac)) };
        finite("q", q)?;
        let ee = r.model.ee_frame();
        let j = frame_jacobian(&r.model, &mut r.data, q, ee).map_err(robot_failure)?;
        out.copy_from_slice(j.as_slice());
        Ok(HrcStatus::Ok)
    })
}

/// End-effector frame position (m, world): `q` of length `n` in, `p_out` of 3 doubles out.
/// Allocation-free. Errors: `ERR_NULL`, `ERR_LENGTH`, `ERR_NON_FINITE`.
///
/// # Safety
/// As `hrc_robot_rnea`, with `p_out` holding 3 writable doubles.
#[no_mangle]
pub unsafe extern "C" fn hrc_robot_ee_position(
    r: *mut HrcRobot,
    q: *const f64,
    n: usize,
    p_out: *mut f64,
) -> HrcStatus {
    guard(|| {
        let r = robot_and_state(r, q, n)?;
        non_null(p_out, "p_out")?;
        // SAFETY: non-NULL buffers of `n` and 3 doubles by contract.
        let (q, out) = unsafe { (input(q, n), output(p_out, 3)) };
        finite("q", q)?;
        let ee = r.model.ee_frame();
        let p = frame_position(&r.model, &mut r.data, q, ee).map_err(robot_failure)?;
        out.copy_from_slice(p.as_slice());
        Ok(HrcStatus::Ok)
    })
}
