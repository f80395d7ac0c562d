//! [`compare`]: the four controllers on the same plan.

use hrc_control::{ControllerKind, ControllerSettings};
use hrc_scenario::Scenario;
use serde::Serialize;

use crate::config::Resolved;
use crate::error::{Error, Result};
use crate::plan::{plan, PlanOptions, PlanReport};
use crate::run::ClosedLoop;
use crate::summary::{final_ee_error, TrackingSummary};
use crate::validate::resolve;

/// One controller's row of `compare.csv`: its tracking metrics (per-joint vectors have one entry
/// per joint) and the task-space end-effector error. Serialized flat.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CompareRow {
    /// The controller's metrics, as `tracking` in `summary.json`.
    #[serde(flatten)]
    pub tracking: TrackingSummary,
    /// Task-space end-effector distance from the plan's goal at the end of the run, mm.
    pub final_ee_error_mm: f64,
}

/// The four controllers ([`ControllerKind::ALL`]) on one plan.
#[derive(Debug, Clone)]
pub struct CompareReport {
    /// Scenario name.
    pub scenario: String,
    /// One row per controller, in the order of [`ControllerKind::ALL`].
    pub rows: Vec<CompareRow>,
    /// The runs, in the same order (series for the `compare_tracking` figure).
    pub runs: Vec<ClosedLoop>,
    /// The shared plan.
    pub plan: PlanReport,
}

impl Serialize for CompareReport {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        self.rows.serialize(s)
    }
}

/// Runs the four controllers on the scenario's plan, each built from the scenario's `[controller]`
/// with only `kind` changed. `progress` is called with each controller's name before its run.
/// A plan that does not converge is a runtime failure here (there is nothing to compare).
pub fn compare_with(sc: &Scenario, progress: &dyn Fn(&str)) -> Result<CompareReport> {
    compare_resolved(&resolve(sc)?, progress)
}

/// [`compare_with`] of an already [`resolve`]d scenario.
pub fn compare_resolved(res: &Resolved, progress: &dyn Fn(&str)) -> Result<CompareReport> {
    crate::validate::refuse_offline_robot_gravity(res)?;
    let (sc, cfg) = (&res.scenario, &res.config);
    let planned = plan(sc, &PlanOptions::default())?;
    if !planned.status().is_ok() {
        return Err(Error::Sim(hrc_sim::SimError::PlanNotConverged {
            status: planned.summary.status.clone(),
        }));
    }
    let mut rows = Vec::with_capacity(ControllerKind::ALL.len());
    let mut runs = Vec::with_capacity(ControllerKind::ALL.len());
    for kind in ControllerKind::ALL {
        progress(kind.name());
        let c = ControllerSettings {
            kind,
            ..cfg.controller.clone()
        };
        let r = hrc_sim::run_algorithm1(&planned.plan, &res.robot, &res.plant, &c, &cfg.sim)?;
        rows.push(CompareRow {
            tracking: TrackingSummary::new(&r),
            final_ee_error_mm: 1e3 * final_ee_error(sc, &res.robot, &r),
        });
        runs.push(ClosedLoop {
            model: res.robot.clone(),
            result: r,
        });
    }
    Ok(CompareReport {
        scenario: sc.name().to_owned(),
        rows,
        runs,
        plan: planned,
    })
}

/// [`compare_with`] without progress reports.
pub fn compare(sc: &Scenario) -> Result<CompareReport> {
    compare_with(sc, &|_| {})
}
