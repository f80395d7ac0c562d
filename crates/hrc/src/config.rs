//! The later-stage sections of a scenario (`[robot]`, `[controller]`, `[sim]`), read and checked in
//! one place, and the resolved configuration written to `summary.json`.

use hrc_control::ControllerSettings;
use hrc_planner::RiccatiSettings;
use hrc_scenario::Scenario;
use hrc_sim::{RobotSettings, SimSettings};
use serde::Serialize;

use crate::error::{Error, Result};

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

/// Reads and checks `[robot]`, `[controller]` and `[sim]` of `sc`; an invalid value is an
/// [`Error::Scenario`] (a key of the wrong type) or an [`Error::Section`] whose message starts with `file:line:column` of the section.
pub fn resolve(sc: &Scenario) -> Result<ResolvedConfig> {
    let robot: RobotSettings = sc.section_as("robot")?;
    let controller: ControllerSettings = sc.section_as("controller")?;
    let sim: SimSettings = sc.section_as("sim")?;
    let locate = |name: &str, msg: String| Error::Section {
        message: match sc.section(name) {
            Some((_, l)) => format!("{}:{}:{}: {msg}", sc.file, l.line, l.column),
            None => format!("{}: {msg}", sc.file),
        },
    };
    controller
        .validate()
        .map_err(|e| locate("controller", e.to_string()))?;
    sim.validate().map_err(|e| locate("sim", e.to_string()))?;
    Ok(ResolvedConfig {
        planner: sc.planner,
        robot,
        controller,
        sim,
    })
}

/// Checks everything a run reads: the stage sections, that the robot builds, and the online
/// sections when present — so that a check passes exactly when a run would accept the file.
pub fn check(sc: &Scenario) -> Result<()> {
    let cfg = resolve(sc)?;
    cfg.robot.build().map_err(|e| Error::Section {
        message: format!("{}: {e}", sc.file),
    })?;
    if ["online", "human_agent", "phases"]
        .iter()
        .any(|n| sc.section(n).is_some())
    {
        let located = |e: hrc_online::OnlineError| Error::Section {
            message: format!("{}: {e}", sc.file),
        };
        let online = hrc_online::OnlineConfig::from_scenario(sc).map_err(located)?;
        online.validate().map_err(located)?;
    }
    Ok(())
}
