//! The error type of the model crate.

use thiserror::Error;

/// Bad input to the interaction model. Every variant names the offending field (as a key path such as
/// `impedance.M`) and carries the values involved, so that a message can be acted on without a debugger.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ModelError {
    /// A matrix or vector has the wrong shape.
    #[error("{what}: expected {expected}, found {found}")]
    DimensionMismatch {
        /// Key path of the field.
        what: String,
        /// The expected shape, e.g. `a 2×2 matrix`.
        expected: String,
        /// What was given, e.g. `3 rows`.
        found: String,
    },
    /// A value is NaN or infinite.
    #[error("{what}: value {value} at {location} is not finite")]
    NonFinite {
        /// Key path of the field.
        what: String,
        /// The value.
        value: f64,
        /// Where in the field, e.g. `row 1, column 0`.
        location: String,
    },
    /// A matrix that must be invertible is (numerically) singular.
    #[error(
        "{what}: must be invertible, but at t = {t} s its condition number is {condition:.3e}"
    )]
    Singular {
        /// Key path of the field.
        what: String,
        /// Time at which the matrix was checked, in seconds.
        t: f64,
        /// 1-norm condition number found (infinite when exactly singular).
        condition: f64,
    },
    /// A matrix that must be symmetric is not.
    #[error("{what}: must be symmetric, but at t = {t} s max |A - Aᵀ| = {asymmetry:.3e}")]
    NotSymmetric {
        /// Key path of the field.
        what: String,
        /// Time at which the matrix was checked, in seconds.
        t: f64,
        /// Largest absolute asymmetry.
        asymmetry: f64,
    },
    /// A matrix that must be positive (semi)definite is not.
    #[error("{what}: must be {expected}, but at t = {t} s its smallest eigenvalue is {min_eigenvalue:.6e}")]
    NotDefinite {
        /// Key path of the field.
        what: String,
        /// `positive definite` or `positive semidefinite`.
        expected: &'static str,
        /// Time at which the matrix was checked, in seconds.
        t: f64,
        /// The smallest eigenvalue found.
        min_eigenvalue: f64,
    },
    /// The horizon is empty, reversed or not finite.
    #[error("task.tf: must be greater than task.t0 = {t0} s, found {tf} s")]
    InvalidHorizon {
        /// Start time, in seconds.
        t0: f64,
        /// End time, in seconds.
        tf: f64,
    },
    /// A time-varying schedule is malformed.
    #[error("{what}: {reason}")]
    InvalidSchedule {
        /// Key path of the field.
        what: String,
        /// What is wrong.
        reason: String,
    },
    /// A value is outside its allowed range or set.
    #[error("{what}: expected {expected}, found {found}")]
    InvalidValue {
        /// Key path of the field.
        what: String,
        /// What was expected.
        expected: String,
        /// What was found.
        found: String,
    },
    /// The pair (A, B) cannot steer the state to the goal.
    #[error("the interaction model is not controllable at t = {t} s: the controllability matrix has rank {rank}, expected {expected}; {hint}")]
    Uncontrollable {
        /// Time at which the rank was checked, in seconds.
        t: f64,
        /// Rank found.
        rank: usize,
        /// Rank needed (the state dimension).
        expected: usize,
        /// The likely cause, naming a field.
        hint: String,
    },
}

impl ModelError {
    /// The key path of the field the error is about (e.g. `impedance.M`), for locating it in a file.
    pub fn key(&self) -> &str {
        match self {
            ModelError::DimensionMismatch { what, .. }
            | ModelError::NonFinite { what, .. }
            | ModelError::Singular { what, .. }
            | ModelError::NotSymmetric { what, .. }
            | ModelError::NotDefinite { what, .. }
            | ModelError::InvalidSchedule { what, .. }
            | ModelError::InvalidValue { what, .. } => what,
            ModelError::InvalidHorizon { .. } => "task.tf",
            ModelError::Uncontrollable { .. } => "human.ke",
        }
    }
}
