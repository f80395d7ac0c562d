//! The crate's single error type.

use thiserror::Error;

/// Every way a public function of `hrc-control` can reject its input.
///
/// Saturation is not an error: it is reported per step in [`crate::StepInfo`].
#[non_exhaustive]
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ControlError {
    /// A settings field is out of its valid range. `field` is the full path, e.g. `controller.zeta`.
    #[error("invalid setting `{field}` = {value}: expected {expected}")]
    InvalidSetting {
        /// Full field path, e.g. `"controller.rbf.width"`.
        field: String,
        /// The value found, printed.
        value: String,
        /// The valid range or rule.
        expected: String,
    },
    /// A vector argument has the wrong size.
    #[error("dimension mismatch for `{what}`: expected {expected}, found {found}")]
    DimensionMismatch {
        /// Name of the offending argument.
        what: String,
        /// Expected length.
        expected: usize,
        /// Length that was passed.
        found: usize,
    },
    /// The controller's robot model rejected a call.
    #[error("robot model: {0}")]
    Robot(#[from] hrc_robot::RobotError),
}

/// Shorthand for an [`ControlError::InvalidSetting`].
pub(crate) fn bad(
    field: impl Into<String>,
    value: impl ToString,
    expected: impl Into<String>,
) -> ControlError {
    ControlError::InvalidSetting {
        field: field.into(),
        value: value.to_string(),
        expected: expected.into(),
    }
}

/// `Result` with [`ControlError`].
pub type Result<T> = std::result::Result<T, ControlError>;
