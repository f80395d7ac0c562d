//! The one error type of the `hrc` API, telling bad input from runtime failure.

use std::path::PathBuf;

use thiserror::Error;

/// Every way an `hrc` entry point can fail.
///
/// Numerical outcomes (a plan that does not converge, a closed loop that diverges) are **not**
/// errors: they are statuses in the report ([`crate::Status`]). [`Error::is_input`] tells a problem
/// with the caller's input (the CLI's exit code 2) from a failure at run time (exit code 1).
#[non_exhaustive]
#[derive(Debug, Error)]
pub enum Error {
    /// The scenario file could not be read or is invalid.
    #[error(transparent)]
    Scenario(#[from] hrc_scenario::ScenarioError),
    /// A scenario section (`[robot]`, `[controller]`, `[sim]`) is invalid; the message carries the
    /// file and the location.
    #[error("{message}")]
    Section {
        /// `file:line:column: what is wrong`.
        message: String,
    },
    /// A robot could not be loaded or reduced, or a robot computation refused its input
    /// (`robot_scenario`: an unknown name, an invalid URDF, no reachable hand-over goal).
    #[error(transparent)]
    Robot(#[from] hrc_robot::RobotError),
    /// The planner rejected its input (settings, sizes, the sample period).
    #[error(transparent)]
    Plan(#[from] hrc_planner::PlanError),
    /// The reference stage or the simulator rejected its input, or failed.
    #[error(transparent)]
    Sim(#[from] hrc_sim::SimError),
    /// The online stage rejected its input, or failed.
    #[error(transparent)]
    Online(#[from] hrc_rt::OnlineError),
    /// An option of an entry point is out of range (e.g. `runs = 0`, a shard `3/2`).
    #[error("{option}: expected {expected}, found `{found}`")]
    InvalidOption {
        /// The option, as the caller names it (`--runs`, `shard`, …).
        option: String,
        /// What is accepted.
        expected: String,
        /// The value found, printed.
        found: String,
    },
    /// A request's estimated memory exceeds the memory budget ([`crate::memory_budget`]): refused
    /// before anything large is allocated.
    #[error(
        "{what}: needs an estimated {:.0} MiB of memory, over the budget of {:.0} MiB ({limit})",
        needed_bytes / 1048576.0,
        *budget_bytes as f64 / 1048576.0
    )]
    OverBudget {
        /// The request in words, naming the argument or key that makes it big.
        what: String,
        /// The estimate, bytes.
        needed_bytes: f64,
        /// The budget, bytes.
        budget_bytes: u64,
        /// Which limit set the budget ([`crate::MemoryBudget::describe`]).
        limit: String,
    },
    /// The ISO/TS 15066 check failed on a sample (e.g. a mass matrix that is not positive
    /// definite); a negative margin is a status, never this error.
    #[error("safety: {0}")]
    Safety(#[from] hrc_safety::SafetyError),
    /// Drawing a figure, the animation or the report failed.
    #[error("report: {0}")]
    Report(#[from] hrc_report::ReportError),
    /// Building the ROS 2 bag (`run.mcap`) failed.
    #[error("run.mcap: {0}")]
    Ros(#[from] hrc_ros::RosError),
    /// Writing a result file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The folder or file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
}

impl Error {
    /// True when the caller's input is at fault (exit code 2); false for a runtime failure
    /// (exit code 1: I/O, drawing, a writer refusing a run that did not complete).
    pub fn is_input(&self) -> bool {
        match self {
            Error::Scenario(_) | Error::Section { .. } | Error::Robot(_) => true,
            // An allocation the allocator refused is a runtime failure; the rest is bad input.
            Error::Plan(e) => !e.is_out_of_memory(),
            Error::InvalidOption { .. } | Error::OverBudget { .. } => true,
            Error::Sim(e) => !matches!(
                e,
                hrc_sim::SimError::Io { .. }
                    | hrc_sim::SimError::NotCompleted { .. }
                    | hrc_sim::SimError::PlanNotConverged { .. }
            ),
            // Every OnlineError is about the input (settings, sizes, scenario) except a write.
            Error::Online(e) => !matches!(e, hrc_rt::OnlineError::Io { .. }),
            Error::Report(_) | Error::Ros(_) | Error::Io { .. } | Error::Safety(_) => false,
        }
    }

    /// The process exit code for this error: 2 for bad input, 1 for a runtime failure.
    pub fn exit_code(&self) -> u8 {
        if self.is_input() {
            2
        } else {
            1
        }
    }

    pub(crate) fn io(path: &std::path::Path) -> impl Fn(std::io::Error) -> Error + '_ {
        move |source| Error::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}

/// `Result` with [`enum@Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl From<hrc_io::BadBudgetEnv> for Error {
    fn from(e: hrc_io::BadBudgetEnv) -> Self {
        Error::InvalidOption {
            option: hrc_io::BUDGET_ENV.into(),
            expected: "a positive size in bytes with an optional K, M or G suffix".into(),
            found: e.found,
        }
    }
}
