//! # hrc-py
//!
//! The Python package `hrc` (native part `hrc._hrc`): a thin layer of pyo3 classes and functions
//! over the hrc crates. Nothing here computes anything the Rust crates do not: arguments are
//! checked and converted (float64 numpy arrays in and out, errors naming the argument), batches are
//! looped in Rust with the GIL released, and results are handed back.
//!
//! | Python | Rust |
//! |---|---|
//! | `hrc.Scenario` | `hrc_scenario::Scenario` |
//! | `hrc.Robot` | `hrc_robot::RobotModel` and its algorithms |
//! | `hrc.plan`, `hrc.Plan` | `hrc::plan`, `hrc::PlanReport` |
//! | `hrc.run`, `hrc.Run`, `hrc.compare`, `hrc.sweep` | `hrc::run`, `hrc::write_run`, `hrc::compare`, `hrc::sweep` |
//! | `hrc.Controller` | `hrc_control::build_controller` |
//! | `hrc.OnlinePlanner` | `hrc_planner::OnlinePlanner` |
//! | `hrc.OnlineController` | `hrc_rt::OnlineController` (the C ABI's online handle) |
//! | `hrc.memory_budget` | `hrc::memory_budget` |
//! | `hrc.robot_scenario`, `hrc.Robot.info` | `hrc::robot_scenario`, `hrc_robot::robot_info` |
//! | `hrc.ScenarioError`, `hrc.HrcError` | the crates' error enums |

mod arrays;
mod control;
mod errors;
mod online;
mod plan;
mod robot;
mod robot_eval;
mod run;
mod scenario;

use pyo3::prelude::*;

/// hrc: physical human–robot collaboration (interaction model, iDRE planner, robot dynamics,
/// neuro-adaptive control, closed-loop simulation, online re-planning).
#[pymodule]
#[pyo3(name = "_hrc")]
fn hrc_native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("ScenarioError", py.get_type::<errors::ScenarioError>())?;
    m.add("HrcError", py.get_type::<errors::HrcError>())?;
    m.add_class::<scenario::Scenario>()?;
    m.add_class::<robot::Robot>()?;
    m.add_class::<plan::Plan>()?;
    m.add_class::<run::Run>()?;
    m.add_class::<control::Controller>()?;
    m.add_class::<control::OnlinePlanner>()?;
    m.add_class::<online::OnlineController>()?;
    m.add_function(wrap_pyfunction!(plan::plan, m)?)?;
    m.add_function(wrap_pyfunction!(plan::memory_budget, m)?)?;
    m.add_function(wrap_pyfunction!(plan::scenario_schema, m)?)?;
    m.add_function(wrap_pyfunction!(plan::robot_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_function(wrap_pyfunction!(run::compare, m)?)?;
    m.add_function(wrap_pyfunction!(run::sweep, m)?)?;
    Ok(())
}
