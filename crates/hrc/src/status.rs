//! The one set of status words of every `hrc` output: `summary.json`, CSVs and printed tables.

use serde::Serialize;

/// The outcome of an entry point, written as a lower-case word (`ok`, `plan_failed`, `diverged`)
/// in `summary.json`, `compare.csv` and every printed table. Details (the time and the reason of a
/// divergence, the planner's own status) sit next to it in a `status_detail` field.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Everything completed: the plan converged and the closed loop (if any) ran to the end.
    Ok,
    /// The plan did not converge or sampled to a non-finite value; nothing downstream ran.
    PlanFailed,
    /// The closed loop stopped early (`[sim.divergence]`: non-finite state, joint limits, velocity
    /// or force runaway; or a torque the controller could not compute).
    Diverged,
}

impl Status {
    /// The word written to files and tables.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::PlanFailed => "plan_failed",
            Status::Diverged => "diverged",
        }
    }

    /// True for [`Status::Ok`].
    pub fn is_ok(self) -> bool {
        self == Status::Ok
    }
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl From<&hrc_sim::RunStatus> for Status {
    fn from(s: &hrc_sim::RunStatus) -> Self {
        match s {
            hrc_sim::RunStatus::Completed => Status::Ok,
            hrc_sim::RunStatus::Diverged { .. } => Status::Diverged,
            hrc_sim::RunStatus::PlanFailed { .. } => Status::PlanFailed,
        }
    }
}
