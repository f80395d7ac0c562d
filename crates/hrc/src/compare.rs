//! [`compare`]: the four controllers on the same plan.

use hrc_control::{ControllerKind, ControllerSettings};
use hrc_scenario::Scenario;
use serde::Serialize;

use crate::config::resolve;
use crate::error::{Error, Result};
use crate::plan::{plan, PlanOptions, PlanReport};
use crate::run::ClosedLoop;
use crate::status::Status;
use crate::summary::final_ee_error;

/// One controller's row of `compare.csv` (per-joint vectors have one entry per joint).
/// Units: rad, N·m, mm, N²·m²·s, s.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CompareRow {
    /// Controller name (`neuro_pid`, `fixed_pid`, `pd_gravity`, `computed_torque`).
    pub controller: String,
    /// `ok` or `diverged`.
    pub status: Status,
    /// RMS of `e_i` over the run, rad.
    pub rms_error: Vec<f64>,
    /// RMS of `e_i` over the second half, rad.
    pub rms_error_second_half: Vec<f64>,
    /// `max |e_i|`, rad.
    pub max_error: Vec<f64>,
    /// `|e_i|` at the last sample, rad.
    pub final_error: Vec<f64>,
    /// `max |τ_i|`, N·m.
    pub peak_torque: Vec<f64>,
    /// Task-space end-effector distance from the plan's goal at the end of the run, mm.
    pub final_ee_error_mm: f64,
    /// Control effort `∫ ‖τ‖² dt`, N²·m²·s.
    pub effort: f64,
    /// Samples with at least one saturated joint.
    pub saturated_samples: usize,
    /// `max k_R` (eq. `kappa`).
    pub max_k_r: f64,
    /// Wall time of the closed loop, s.
    pub sim_time_s: f64,
}

/// The four controllers ([`ControllerKind::ALL`]) on one plan.
#[derive(Clone)]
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
    let cfg = resolve(sc)?;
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
        let (model, r) = hrc_sim::run_algorithm1(&planned.plan, &cfg.robot, &c, &cfg.sim)?;
        let m = &r.metrics;
        rows.push(CompareRow {
            controller: m.controller.clone(),
            status: Status::from(&r.status),
            rms_error: m.rms_error.clone(),
            rms_error_second_half: m.rms_error_second_half.clone(),
            max_error: m.max_error.clone(),
            final_error: m.final_error.clone(),
            peak_torque: m.peak_torque.clone(),
            final_ee_error_mm: 1e3 * final_ee_error(sc, &model, &r),
            effort: m.effort,
            saturated_samples: m.saturated_samples,
            max_k_r: m.max_k_r,
            sim_time_s: m.sim_time_s,
        });
        runs.push(ClosedLoop { model, result: r });
    }
    Ok(CompareReport {
        scenario: sc.name.clone(),
        rows,
        runs,
        plan: planned,
    })
}

/// [`compare_with`] without progress reports.
pub fn compare(sc: &Scenario) -> Result<CompareReport> {
    compare_with(sc, &|_| {})
}
