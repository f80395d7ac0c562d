//! The crate's one error type.

use std::path::PathBuf;

/// Everything that can go wrong while building figures, the animation, the HTML report or writing
/// the files. Numerical outcomes of a run (diverged, saturated…) are not errors here: they reach the
/// report as [`crate::ReportInput::status`] and [`crate::ReportInput::warnings`].
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReportError {
    /// A series, a figure or a list that must hold data is empty.
    #[error("{what} is empty")]
    Empty {
        /// What was empty, e.g. `"plan.t"`.
        what: String,
    },
    /// Two sizes that must agree do not.
    #[error("dimension mismatch in {what}: expected {expected}, found {found}")]
    DimensionMismatch {
        /// What was checked, e.g. `"plan.x[1] (samples)"`.
        what: String,
        /// The expected length.
        expected: usize,
        /// The length found.
        found: usize,
    },
    /// A value is NaN or infinite while [`crate::NonFinitePolicy::Error`] is in force.
    #[error("non-finite value {value} in {what} at index {index}")]
    NonFinite {
        /// Which series, e.g. `"tracking.q[0]"`.
        what: String,
        /// Sample index of the first non-finite value.
        index: usize,
        /// The offending value (NaN, +inf or −inf).
        value: f64,
    },
    /// After dropping non-finite samples, nothing is left to draw.
    #[error("no finite data to plot in {what}")]
    NoFiniteData {
        /// The figure or panel.
        what: String,
    },
    /// The data span overflows `f64` (e.g. values near ±`f64::MAX`), so no axis can be drawn.
    #[error("the data range of {what} overflows f64")]
    RangeOverflow {
        /// The figure or panel.
        what: String,
    },
    /// A setting is out of its range; the field is named.
    #[error("invalid setting `{field}`: {reason}")]
    InvalidSetting {
        /// The field, e.g. `"FigureOptions::width"`.
        field: &'static str,
        /// Why it is invalid, with the number.
        reason: String,
    },
    /// The bundled font could not be registered with the plotting library.
    #[error("the bundled font could not be loaded")]
    Font,
    /// The plotting library failed while drawing.
    #[error("drawing failed: {0}")]
    Draw(String),
    /// PNG or GIF encoding failed.
    #[error("image encoding failed: {0}")]
    Encode(String),
    /// A report file name is not a plain file name (empty, `.`/`..`, or has a path separator).
    #[error("invalid report file name {name:?}")]
    InvalidFileName {
        /// The rejected name.
        name: String,
    },
    /// A file-system operation failed.
    #[error("I/O error on {path}: {source}")]
    Io {
        /// The path being written, renamed or created.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
}

/// Shorthand for `Result<T, ReportError>`.
pub type Result<T> = std::result::Result<T, ReportError>;

pub(crate) fn draw_err<E: std::fmt::Debug>(e: E) -> ReportError {
    ReportError::Draw(format!("{e:?}"))
}
