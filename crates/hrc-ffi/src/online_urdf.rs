//! [`hrc_online_new_with_urdf`]: the online controller on a robot given as URDF text (issue #26).

use std::ffi::c_char;

use hrc_robot::RobotModel;
use hrc_rt::{robot_settings, ControllerConfig, LoopSettings};
use hrc_scenario::Scenario;

use crate::online::{online_failure, HrcOnline};
use crate::{emit, guard, non_null, string, Failure, HrcStatus};

fn scenario_failure(e: impl std::fmt::Display) -> Failure {
    Failure::new(HrcStatus::ErrScenario, format!("`scenario_toml`: {e}"))
}

/// The configuration of scenario `s` on the robot of URDF text `xml`, with end-effector frame
/// `ee_frame` (else the scenario's `robot.ee_frame`, else the URDF's default).
fn config(s: &Scenario, xml: &str, ee_frame: Option<&str>) -> Result<ControllerConfig, Failure> {
    let mut robot = robot_settings(s).map_err(scenario_failure)?;
    if let Some(f) = ee_frame {
        robot.ee_frame = Some(f.to_owned());
    }
    let model = RobotModel::from_urdf_str(xml)
        .map_err(|e| Failure::new(HrcStatus::ErrRobot, format!("`urdf_xml`: {e}")))?;
    let model = robot.build_with(model).map_err(|e| {
        let what = match ee_frame {
            Some(f) => format!("`ee_frame` = {f:?}"),
            None => "`urdf_xml` with the scenario's [robot]".to_owned(),
        };
        Failure::new(HrcStatus::ErrRobot, format!("{what}: {e}"))
    })?;
    let controller = s.section_as("controller").map_err(scenario_failure)?;
    let sim = LoopSettings::from_scenario(s).map_err(scenario_failure)?;
    ControllerConfig::from_parts(s, model, controller, sim).map_err(online_failure)
}

/// Creates the online controller of scenario text `scenario_toml` (as `hrc_scenario_from_toml`
/// reads it) on the robot of URDF text `urdf_xml` (XML, not a path) and writes the handle to
/// `*out`. The URDF replaces the scenario's `robot.model`; the scenario's other `[robot]` keys
/// apply (`locked_joints`; the planar-arm keys `m1` … are refused). `ee_frame` names the
/// end-effector frame; NULL takes the scenario's `robot.ee_frame`, else the URDF's last link. The
/// model is reduced to the root→`ee_frame` chain as for a scenario's URDF. Plans the initial
/// trajectory (allocates; call before the real-time loop). The same URDF text as the built-in
/// `panda` gives the same controller as `robot.model = "panda"`, torques bit for bit.
///
/// Errors (the message names the argument): `ERR_NULL`, `ERR_UTF8`, `ERR_SCENARIO`
/// (`scenario_toml`: TOML or a section's keys), `ERR_ROBOT` (`urdf_xml`: invalid URDF;
/// `ee_frame`: no such frame), `ERR_UNSUPPORTED` (the task and the robot do not fit the online
/// controller), `ERR_PLAN_FAILED`.
///
/// # Safety
/// `scenario_toml` and `urdf_xml` are NULL or NUL-terminated strings; `ee_frame` is NULL or a
/// NUL-terminated string; `out` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn hrc_online_new_with_urdf(
    scenario_toml: *const c_char,
    urdf_xml: *const c_char,
    ee_frame: *const c_char,
    out: *mut *mut HrcOnline,
) -> HrcStatus {
    guard(|| {
        non_null(scenario_toml, "scenario_toml")?;
        non_null(urdf_xml, "urdf_xml")?;
        non_null(out, "out")?;
        // SAFETY: non-NULL, NUL-terminated by contract.
        let (text, xml) = unsafe {
            (
                string(scenario_toml, "scenario_toml")?,
                string(urdf_xml, "urdf_xml")?,
            )
        };
        let ee = if ee_frame.is_null() {
            None
        } else {
            // SAFETY: non-NULL, NUL-terminated by contract.
            Some(unsafe { string(ee_frame, "ee_frame") }?)
        };
        let s = Scenario::from_toml_str(text, "<memory>").map_err(scenario_failure)?;
        let cfg = config(&s, xml, ee)?;
        let h = HrcOnline::build(&s, &cfg)?;
        // SAFETY: `out` is non-NULL and writable by contract.
        unsafe { emit(out, h) };
        Ok(HrcStatus::Ok)
    })
}
