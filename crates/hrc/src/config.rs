//! The later-stage sections of a scenario (`[robot]`, `[controller]`, `[sim]`), read and checked in
//! one place, and the resolved configuration written to `summary.json`.

use hrc_control::ControllerSettings;
use hrc_planner::RiccatiSettings;
use hrc_scenario::Scenario;
use hrc_sim::{RobotSettings, SimSettings};
use serde::Serialize;

use crate::error::Result;

/// The configuration a run used, every default filled in: `config` in `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResolvedConfig {
    /// `[planner]`.
    pub planner: RiccatiSettings,
    /// `[robot]`.
    pub robot: RobotSettings,
    /// `[controller]` (with a caller's controller override applied).
    pub controller: ControllerSettings,
    /// `[sim]`.
    pub sim: SimSettings,
}

/// Reads and checks `[robot]`, `[controller]` and `[sim]` of `sc` exactly as a run uses them
/// (sizes against the robot's DOF, the task dimension, the plant and the controller as built, and
/// the online sections when present; see `validate.rs`). An invalid value is an
/// [`crate::Error::Scenario`] located at the key as written (`file:line:column: key: …`).
pub fn resolve(sc: &Scenario) -> Result<ResolvedConfig> {
    let stages = crate::validate::resolve(sc)?;
    Ok(ResolvedConfig {
        planner: *sc.planner(),
        robot: stages.robot,
        controller: stages.controller,
        sim: stages.sim,
    })
}

/// Checks everything a run reads, with the same function ([`resolve`]) — so that a check passes
/// exactly when a run accepts the file.
pub fn check(sc: &Scenario) -> Result<()> {
    resolve(sc).map(|_| ())
}
