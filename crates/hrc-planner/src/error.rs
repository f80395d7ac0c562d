//! The error type of the planner crate.

use thiserror::Error;

/// Bad input to the planner. Numerical outcomes (not converged, ill-conditioned) are not errors: they are
/// a [`crate::PlanStatus`] in the [`crate::Plan`].
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum PlanError {
    /// The interaction model or the boundary conditions are invalid.
    #[error(transparent)]
    Model(#[from] hrc_model::ModelError),
    /// A setting is out of range.
    #[error("{what}: expected {expected}, found {found}")]
    InvalidSetting {
        /// Key path of the setting.
        what: String,
        /// Allowed range.
        expected: String,
        /// Value given.
        found: String,
    },
    /// Sizes do not agree.
    #[error("{what}: expected {expected}, found {found}")]
    DimensionMismatch {
        /// What was checked.
        what: String,
        /// Expected size.
        expected: usize,
        /// Size given.
        found: usize,
    },
    /// A sampling request is invalid.
    #[error("{what}: expected {expected}, found {found}")]
    InvalidSampling {
        /// The argument.
        what: String,
        /// Allowed range.
        expected: String,
        /// Value given.
        found: String,
    },
}
