//! Memory estimates of the entry points, checked against [`crate::memory_budget`] before anything
//! large is allocated: a request that does not fit is [`Error::OverBudget`] (bad input, exit 2).
//!
//! The estimates count the data a request holds at its peak — the planner's dense-output steps
//! ([`hrc_planner::solve_memory`]), samples, logged series, CSV text — measured on the paper
//! scenario and the Panda hand-over (docs/BENCHMARKS.md "Memory budget"); they are deliberately on
//! the high side. The functions take a `&Scenario` and plain numbers only.

use hrc_scenario::Scenario;
use serde::Serialize;

use crate::error::{Error, Result};
use hrc_io::MemoryBudget;

/// The memory budget of this process (`hrc_io::read_memory_budget`: the smallest of the cgroup
/// limit, `RLIMIT_AS`, `RLIMIT_DATA`, half the physical memory, or `HRC_MEMORY_BUDGET`), with a bad
/// `HRC_MEMORY_BUDGET` as [`Error::InvalidOption`]. The one function the CLI, Python
/// (`hrc.memory_budget()`) and the checks call; the C library calls the same
/// `hrc_io::read_memory_budget`.
pub fn memory_budget() -> Result<MemoryBudget> {
    Ok(hrc_io::read_memory_budget()?)
}

/// Bytes of text per CSV number (shortest round-trip form and a comma).
const CSV_NUMBER: f64 = 24.0;

/// A request and the memory it is estimated to need.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MemoryRequest {
    /// The request in words, naming the argument or key that makes it big
    /// (`--dt 1e-7: 1.000e8 plan samples`).
    pub what: String,
    /// Estimated peak bytes.
    pub bytes: f64,
}

impl MemoryRequest {
    /// Refuses the request when it does not fit in `budget`.
    pub fn check_against(&self, budget: &MemoryBudget) -> Result<()> {
        if self.bytes.is_finite() && self.bytes <= budget.bytes as f64 {
            return Ok(());
        }
        Err(Error::OverBudget {
            what: self.what.clone(),
            needed_bytes: self.bytes,
            budget_bytes: budget.bytes,
            limit: budget.describe(),
        })
    }

    /// Refuses the request when it does not fit in this process's [`memory_budget`].
    pub fn check(&self) -> Result<()> {
        self.check_against(&memory_budget()?)
    }
}

/// The planner's steps of `sc` per integration and their bytes ([`hrc_planner::solve_memory`]).
fn solve_memory(sc: &Scenario) -> hrc_planner::SolveMemory {
    let b = sc.boundary();
    let knots = sc.model().breakpoints(b.t0, b.tf).len();
    hrc_planner::solve_memory(sc.planner(), b.tf - b.t0, sc.model().task_dim(), knots)
}

/// `hrc plan` / the plan of `hrc run`: what the solve holds at its peak
/// ([`hrc_planner::SolveMemory::plan_bytes`]; the samples are not held: `plan.csv` and the figures
/// evaluate them from the plan as they go). `None` for a sample period the planner refuses (it
/// names `--dt`).
pub fn plan_memory(sc: &Scenario, dt: f64) -> Option<MemoryRequest> {
    if !(dt.is_finite() && dt > 0.0) {
        return None;
    }
    let solve = solve_memory(sc);
    Some(MemoryRequest {
        what: format!(
            "{:.3e} planner steps per integration (planner.{})",
            solve.steps_per_integration,
            step_key(sc)
        ),
        bytes: solve.plan_bytes,
    })
}

/// The planner key that sets the step count: `fixed_step` or `rtol`.
fn step_key(sc: &Scenario) -> String {
    match sc.planner().step {
        hrc_planner::StepControl::Fixed { h } => format!("fixed_step = {h} s"),
        hrc_planner::StepControl::Adaptive { rtol, .. } => format!("rtol = {rtol}"),
    }
}

/// What `hrc run` (offline) holds beyond the plan: unless the rows are `streamed` to disk, the
/// logged series and their CSV text (the reference, a redundant arm's knots included, is streamed in
/// windows of a few thousand samples, docs/BENCHMARKS.md "Memory of long runs"). Reads the resolved
/// configuration (nothing is built again).
pub fn run_memory(res: &crate::Resolved, streamed: bool) -> MemoryRequest {
    let (sc, cfg) = (&res.scenario, &res.config);
    let (n, ne) = (res.robot.dof() as f64, sc.model().task_dim() as f64);
    let sim = &cfg.sim;
    let horizon = sc.boundary().tf - sc.boundary().t0;
    let duration = sim.duration.unwrap_or(horizon);
    let steps = hrc_sim::Schedule::step_count(duration, sim.dt);
    let logged = steps / sim.steps_per_sample() as f64 + 1.0;
    let nodes = cfg.controller.rbf.nodes as f64;
    let held = if streamed { 0.0 } else { 1.0 };
    let series = held * logged * (4.0 + 8.0 * n + nodes + 2.0 * ne) * 8.0;
    let text = held * logged * (2.0 + 7.0 * n + 1.0 + 2.0 * ne) * CSV_NUMBER;
    MemoryRequest {
        what: format!(
            "sim.duration = {duration} s at sim.dt = {} s: {steps:.3e} steps",
            sim.dt
        ),
        bytes: series + text,
    }
}

/// The online planner's memory: its initial solve, then two plans each reserving twice the
/// initial step count ([`hrc_planner::DEFAULT_RESWEEP_CAPACITY`]) for the re-sweeps.
fn online_planner_bytes(sc: &Scenario) -> f64 {
    (1.0 + 2.0 * hrc_planner::DEFAULT_RESWEEP_CAPACITY) * solve_memory(sc).bytes
}

/// `hrc run --online`: the online planner, and the series of the online run and of its offline
/// replay, none when `streamed` (`--no-report`: the rows go to disk as they are computed).
/// `None` when the scenario has no valid online configuration (the run names the key).
pub fn online_memory(res: &crate::Resolved, streamed: bool) -> Option<MemoryRequest> {
    let sc = &res.scenario;
    let cfg = res.online_config().ok()?;
    let sim = &cfg.sim;
    let duration = sim.duration.unwrap_or(cfg.boundary.tf - cfg.boundary.t0);
    let ticks = hrc_sim::Schedule::step_count(duration, sim.dt) + 1.0;
    let runs = if streamed { 0.0 } else { 2.0 };
    let per_tick = std::mem::size_of::<hrc_sim::OnlineSample>() as f64;
    let solve = solve_memory(sc);
    Some(MemoryRequest {
        what: format!(
            "{:.3e} planner steps per integration (planner.{}), online sim.duration = {duration} s \
             at sim.dt = {} s: {ticks:.3e} ticks",
            solve.steps_per_integration,
            step_key(sc),
            sim.dt
        ),
        bytes: runs * ticks * per_tick + online_planner_bytes(sc),
    })
}

/// `hrc sweep`: the rows of this shard and their CSV text, and an online planner per worker thread
/// (`threads`, the rayon pool's size).
pub fn sweep_memory(sc: &Scenario, runs_in_shard: usize, threads: usize) -> MemoryRequest {
    let row = std::mem::size_of::<crate::SweepRow>() as f64 + 16.0 * CSV_NUMBER;
    MemoryRequest {
        what: format!("--runs: {runs_in_shard} runs in this shard"),
        bytes: runs_in_shard as f64 * row + threads.max(1) as f64 * online_planner_bytes(sc),
    }
}

/// [`plan_memory`], checked against the budget.
pub fn check_plan_memory(sc: &Scenario, dt: f64) -> Result<()> {
    plan_memory(sc, dt).map_or(Ok(()), |r| r.check())
}

/// The plan and [`run_memory`], checked against the budget.
pub fn check_run_memory(res: &crate::Resolved, dt: f64, streamed: bool) -> Result<()> {
    check_plan_memory(&res.scenario, dt)?;
    run_memory(res, streamed).check()
}

/// [`online_memory`], checked against the budget.
pub fn check_online_memory(res: &crate::Resolved, streamed: bool) -> Result<()> {
    online_memory(res, streamed).map_or(Ok(()), |r| r.check())
}

/// [`sweep_memory`] with the current rayon pool's size, checked against the budget.
pub fn check_sweep_memory(sc: &Scenario, runs_in_shard: usize) -> Result<()> {
    sweep_memory(sc, runs_in_shard, rayon::current_num_threads()).check()
}
