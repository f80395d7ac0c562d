//! The sensor and robot conventions of an online handle from C (issue #26, docs/SENSORS.md):
//! [`hrc_online_sensor`] / [`hrc_online_set_sensor`] (`[online.sensor]`) and
//! [`hrc_online_set_robot_compensates_gravity`] (`[controller] robot_compensates_gravity`). Both
//! setters are setup calls: allowed before the first `hrc_online_step` (after `hrc_online_new` or
//! `hrc_online_reset`), refused afterwards; `hrc_online_reset` keeps what they set.

use hrc_rt::{OnlineError, SensorSettings, WrenchFrame, WrenchSign};

use crate::online::HrcOnline;
use crate::online_state::check_struct_size;
use crate::{guard, non_null, Failure, HrcStatus};

/// `HrcSensorSettings::frame`: the wrench is in the robot's base axes (libfranka's `O_F_ext_hat_K`).
pub const HRC_WRENCH_FRAME_BASE: i32 = 0;
/// `HrcSensorSettings::frame`: the wrench is in the end-effector (tool) frame `robot.ee_frame`.
pub const HRC_WRENCH_FRAME_TOOL: i32 = 1;
/// `HrcSensorSettings::frame`: the wrench is in a sensor frame fixed to the tool frame by
/// `sensor_xyz`, `sensor_rpy`.
pub const HRC_WRENCH_FRAME_SENSOR: i32 = 2;
/// `HrcSensorSettings::sign`: the wrench the human applies on the robot (hrc's convention, a wrist
/// F/T sensor's).
pub const HRC_WRENCH_SIGN_APPLIED: i32 = 0;
/// `HrcSensorSettings::sign`: the reaction, the negative of the applied wrench (libfranka's
/// `O_F_ext_hat_K`).
pub const HRC_WRENCH_SIGN_REACTION: i32 = 1;

/// `[online.sensor]` as a C struct (docs/SENSORS.md): how the wrench passed to `hrc_online_step` is
/// to be read. The caller sets `struct_size` to `sizeof(HrcSensorSettings)`; fill it with
/// `hrc_online_sensor` and change the fields needed.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HrcSensorSettings {
    /// `sizeof(HrcSensorSettings)` as the caller was compiled (set by the caller, checked by hrc).
    pub struct_size: usize,
    /// `HRC_WRENCH_FRAME_BASE`, `HRC_WRENCH_FRAME_TOOL` or `HRC_WRENCH_FRAME_SENSOR` (`frame`).
    pub frame: i32,
    /// `HRC_WRENCH_SIGN_APPLIED` or `HRC_WRENCH_SIGN_REACTION` (`sign`).
    pub sign: i32,
    /// Position of the sensor frame in the tool frame, m (`sensor_xyz`; with the sensor frame).
    pub sensor_xyz: [f64; 3],
    /// Orientation of the sensor frame in the tool frame, rad, URDF roll-pitch-yaw (`sensor_rpy`).
    pub sensor_rpy: [f64; 3],
    /// Bias tare over the first N samples; 0: none (`tare_samples`, at most 1000000).
    pub tare_samples: usize,
    /// Mass of the tool beyond the sensor, kg ≥ 0: its weight is subtracted (`tool_mass_kg`).
    pub tool_mass_kg: f64,
    /// Centre of mass of the tool in the measurement frame, m (`tool_com`).
    pub tool_com: [f64; 3],
    /// Cut-off of the force low-pass, Hz ≥ 0; 0: no filter (`cutoff_hz`; replaces the old
    /// `online.filter_hz`).
    pub cutoff_hz: f64,
}

impl Default for HrcSensorSettings {
    /// The identity (base axes, applied sign, no tare, no tool, no filter), `struct_size` set.
    fn default() -> Self {
        to_c(&SensorSettings::default())
    }
}

fn to_c(s: &SensorSettings) -> HrcSensorSettings {
    HrcSensorSettings {
        struct_size: std::mem::size_of::<HrcSensorSettings>(),
        frame: match s.frame {
            WrenchFrame::Base => HRC_WRENCH_FRAME_BASE,
            WrenchFrame::Tool => HRC_WRENCH_FRAME_TOOL,
            WrenchFrame::Sensor => HRC_WRENCH_FRAME_SENSOR,
        },
        sign: match s.sign {
            WrenchSign::Applied => HRC_WRENCH_SIGN_APPLIED,
            WrenchSign::Reaction => HRC_WRENCH_SIGN_REACTION,
        },
        sensor_xyz: s.sensor_xyz,
        sensor_rpy: s.sensor_rpy,
        tare_samples: s.tare_samples,
        tool_mass_kg: s.tool_mass_kg,
        tool_com: s.tool_com,
        cutoff_hz: s.cutoff_hz,
    }
}

fn invalid(message: String) -> Failure {
    Failure::new(HrcStatus::ErrInvalidValue, message)
}

fn from_c(c: &HrcSensorSettings) -> Result<SensorSettings, Failure> {
    let frame = match c.frame {
        HRC_WRENCH_FRAME_BASE => WrenchFrame::Base,
        HRC_WRENCH_FRAME_TOOL => WrenchFrame::Tool,
        HRC_WRENCH_FRAME_SENSOR => WrenchFrame::Sensor,
        v => {
            return Err(invalid(format!(
            "`settings->frame` = {v}: expected HRC_WRENCH_FRAME_BASE (0), HRC_WRENCH_FRAME_TOOL \
                 (1) or HRC_WRENCH_FRAME_SENSOR (2)"
        )))
        }
    };
    let sign = match c.sign {
        HRC_WRENCH_SIGN_APPLIED => WrenchSign::Applied,
        HRC_WRENCH_SIGN_REACTION => WrenchSign::Reaction,
        v => {
            return Err(invalid(format!(
                "`settings->sign` = {v}: expected HRC_WRENCH_SIGN_APPLIED (0) or \
                 HRC_WRENCH_SIGN_REACTION (1)"
            )))
        }
    };
    Ok(SensorSettings {
        frame,
        sensor_xyz: c.sensor_xyz,
        sensor_rpy: c.sensor_rpy,
        sign,
        tare_samples: c.tare_samples,
        tool_mass_kg: c.tool_mass_kg,
        tool_com: c.tool_com,
        cutoff_hz: c.cutoff_hz,
    })
}

/// The settings' error with the C field named (`settings->tool_mass_kg`) beside the TOML key.
fn sensor_failure(e: OnlineError) -> Failure {
    match &e {
        OnlineError::InvalidSetting {
            what,
            expected,
            found,
        } if what.starts_with("online.sensor.") => invalid(format!(
            "`settings->{}` = {found}: expected {expected} (the key {what})",
            &what["online.sensor.".len()..]
        )),
        _ => invalid(e.to_string()),
    }
}

/// Refuses a setup call after the first tick.
fn before_first_step(h: &HrcOnline, call: &str) -> Result<(), Failure> {
    if h.telemetry.started() {
        return Err(invalid(format!(
            "{call} after hrc_online_step: expected a call before the first tick (after \
             hrc_online_new or hrc_online_reset), when the controller has seen no measurement"
        )));
    }
    Ok(())
}

/// Writes the handle's sensor settings to `*out` (whose `struct_size` the caller has set to
/// `sizeof(HrcSensorSettings)`): the scenario's `[online.sensor]`, or what `hrc_online_set_sensor`
/// set; `cutoff_hz` is the force filter's cut-off in effect (`online.sensor.cutoff_hz`, else the
/// old `online.filter_hz`). Errors (nothing written): `ERR_NULL`, `ERR_STRUCT_SIZE`.
///
/// # Safety
/// `h` is NULL or a live handle; `out` is NULL or points to a writable `HrcSensorSettings` whose
/// `struct_size` is set.
#[no_mangle]
pub unsafe extern "C" fn hrc_online_sensor(
    h: *const HrcOnline,
    out: *mut HrcSensorSettings,
) -> HrcStatus {
    guard(|| {
        non_null(h, "h")?;
        non_null(out, "out")?;
        let want = std::mem::size_of::<HrcSensorSettings>();
        // SAFETY: `out` is non-NULL and starts with its `size_t struct_size` by contract.
        unsafe { check_struct_size(out, "out", want) }?;
        // SAFETY: a live handle and a writable `out` by contract.
        unsafe { *out = to_c(&(*h).ctl.sensor_settings()) };
        Ok(HrcStatus::Ok)
    })
}

/// Replaces the handle's sensor settings (`[online.sensor]`, docs/SENSORS.md) with `*settings`,
/// validated as the TOML keys are: the error names the field (`settings->tool_mass_kg`) and the
/// key. `cutoff_hz` becomes the one force filter (the scenario's `online.filter_hz` no longer
/// applies). Takes effect at the first tick: the tare counts its samples from there. A setup call
/// (allocates): only before the first `hrc_online_step` after `hrc_online_new` or
/// `hrc_online_reset`; `hrc_online_reset` keeps the new settings.
///
/// Errors (nothing changed): `ERR_NULL`, `ERR_STRUCT_SIZE`, `ERR_INVALID_VALUE` (a field out of
/// range, or called after the first tick).
///
/// # Safety
/// `h` is NULL or a live handle used by no other thread during the call; `settings` is NULL or
/// points to a readable `HrcSensorSettings` whose `struct_size` is set.
#[no_mangle]
pub unsafe extern "C" fn hrc_online_set_sensor(
    h: *mut HrcOnline,
    settings: *const HrcSensorSettings,
) -> HrcStatus {
    guard(|| {
        non_null(h, "h")?;
        non_null(settings, "settings")?;
        let want = std::mem::size_of::<HrcSensorSettings>();
        // SAFETY: `settings` is non-NULL and starts with its `size_t struct_size` by contract.
        unsafe { check_struct_size(settings, "settings", want) }?;
        // SAFETY: checked size; readable by contract.
        let s = from_c(unsafe { &*settings })?;
        // SAFETY: a live handle, not shared during the call, by contract.
        let hh = unsafe { &mut *h };
        before_first_step(hh, "hrc_online_set_sensor")?;
        hh.ctl.set_sensor(&s).map_err(sensor_failure)?;
        Ok(HrcStatus::Ok)
    })
}

/// Sets `[controller] robot_compensates_gravity` (docs/SENSORS.md): with `true` the torque
/// `hrc_online_step` writes excludes `G(q)` (the controller's model), for torque interfaces that
/// add gravity themselves (libfranka's `Robot::control`, UR direct torque). A setup call: only
/// before the first `hrc_online_step` after `hrc_online_new` or `hrc_online_reset`;
/// `hrc_online_reset` keeps it.
///
/// Errors (nothing changed): `ERR_NULL`, `ERR_INVALID_VALUE` (called after the first tick).
///
/// # Safety
/// `h` is NULL or a live handle used by no other thread during the call.
#[no_mangle]
pub unsafe extern "C" fn hrc_online_set_robot_compensates_gravity(
    h: *mut HrcOnline,
    on: bool,
) -> HrcStatus {
    guard(|| {
        non_null(h, "h")?;
        // SAFETY: a live handle, not shared during the call, by contract.
        let hh = unsafe { &mut *h };
        before_first_step(hh, "hrc_online_set_robot_compensates_gravity")?;
        hh.ctl.set_robot_compensates_gravity(on);
        Ok(HrcStatus::Ok)
    })
}
