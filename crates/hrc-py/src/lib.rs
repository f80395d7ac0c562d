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
//! | `hrc.OnlinePlanner` | `hrc_planner::OnlinePlanner` |
//! | `hrc.ScenarioError`, `hrc.HrcError` | the crates' error enums |

mod arrays;
mod errors;
mod robot;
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
    Ok(())
}
