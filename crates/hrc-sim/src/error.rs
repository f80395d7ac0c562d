//! The crate's single error type.

use thiserror::Error;

hrc_control::input_error_enum! {
    /// Every way a public function of `hrc-sim` can reject its input: a setting out of range
    /// (`sim.dt`, …) or sizes that do not fit together (robot dof, task dimension, controller
    /// dof, …), the two variants it shares with `hrc_control::ControlError`
    /// (`hrc_control::input_error_enum!`), and the run's own failures below.
    ///
    /// Divergence of a run is not an error: it is a [`crate::RunStatus`] in the result.
    #[non_exhaustive]
    #[derive(Debug, Error)]
    pub enum SimError {
        /// The plan did not converge, so there is no trustworthy reference.
        #[error("the plan is not usable: status {status}")]
        PlanNotConverged {
            /// The plan's status, printed.
            status: String,
        },
        /// The reference could not be computed (e.g. an unreachable plan point).
        #[error("reference at t = {t} s: {message}")]
        Reference {
            /// Time of the failing sample (s).
            t: f64,
            /// What went wrong.
            message: String,
        },
        /// A result that did not complete was passed to a writer.
        #[error("refusing to write a run that did not complete: {status}")]
        NotCompleted {
            /// The run's status, printed.
            status: String,
        },
        /// A robot-model call failed.
        #[error("robot model: {0}")]
        Robot(#[from] hrc_robot::RobotError),
        /// A controller could not be built.
        #[error("controller: {0}")]
        Control(#[from] hrc_control::ControlError),
        /// Writing a file failed.
        #[error("cannot write {path}: {message}")]
        Io {
            /// The file.
            path: String,
            /// The OS or CSV message.
            message: String,
        },
    }
}

impl SimError {
    /// A controller-crate input error ([`hrc_control::ControlError`], e.g. of `[reference]` or
    /// `[robot]`) as this crate's: the shared variants keep their kind and message, the rest wrap.
    pub fn from_input(e: hrc_control::ControlError) -> SimError {
        match e {
            hrc_control::ControlError::InvalidSetting {
                field,
                value,
                expected,
            } => SimError::InvalidSetting {
                field,
                value,
                expected,
            },
            hrc_control::ControlError::DimensionMismatch {
                what,
                expected,
                found,
            } => SimError::DimensionMismatch {
                what,
                expected,
                found,
            },
            hrc_control::ControlError::Robot(r) => SimError::Robot(r),
            other => SimError::Control(other),
        }
    }
}

pub(crate) fn bad(
    field: impl Into<String>,
    value: impl std::fmt::Debug,
    expected: impl Into<String>,
) -> SimError {
    SimError::InvalidSetting {
        field: field.into(),
        value: format!("{value:?}"),
        expected: expected.into(),
    }
}
