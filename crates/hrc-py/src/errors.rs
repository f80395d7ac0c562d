//! The module's exceptions and the mapping of the library's errors onto them.

use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

create_exception!(
    hrc,
    ScenarioError,
    PyValueError,
    "A scenario that cannot be read or is invalid (a ValueError). Attributes: `file` (str), \
     `line` and `column` (1-based int, or None when unknown) and `key` (the key path such as \
     'impedance.M', or None)."
);
create_exception!(
    hrc,
    HrcError,
    PyRuntimeError,
    "A runtime failure of hrc (a RuntimeError): a plan that did not converge, a closed loop that \
     diverged, an IK that did not converge, a failed write."
);

/// Where a scenario error points.
#[derive(Debug, Clone, Default)]
pub struct ErrorPlace {
    /// File name used in messages.
    pub file: String,
    /// 1-based line.
    pub line: Option<usize>,
    /// 1-based column.
    pub column: Option<usize>,
    /// Key path.
    pub key: Option<String>,
}

/// A `hrc.ScenarioError` with its attributes set.
pub fn scenario_error(py: Python<'_>, message: String, place: ErrorPlace) -> PyErr {
    let err = ScenarioError::new_err(message);
    let value = err.value(py);
    let set = || -> PyResult<()> {
        value.setattr("file", place.file)?;
        value.setattr("line", place.line)?;
        value.setattr("column", place.column)?;
        value.setattr("key", place.key)?;
        Ok(())
    };
    match set() {
        Ok(()) => err,
        Err(e) => e,
    }
}

/// Maps `hrc_scenario::ScenarioError` onto `hrc.ScenarioError`.
pub fn from_scenario(py: Python<'_>, e: hrc_scenario::ScenarioError) -> PyErr {
    use hrc_scenario::ScenarioError as E;
    let message = e.to_string();
    let place = match &e {
        E::Io { path, .. } => ErrorPlace {
            file: path.clone(),
            ..Default::default()
        },
        E::Syntax {
            file, line, column, ..
        } => ErrorPlace {
            file: file.clone(),
            line: Some(*line),
            column: Some(*column),
            key: None,
        },
        E::Invalid {
            file,
            line,
            column,
            key,
            ..
        } => ErrorPlace {
            file: file.clone(),
            line: Some(*line),
            column: Some(*column),
            key: Some(key.clone()),
        },
        _ => ErrorPlace::default(),
    };
    scenario_error(py, message, place)
}

/// An input error of a lower crate, as `ValueError` (prefixed by what was called).
pub fn value_error(context: &str, e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(format!("{context}: {e}"))
}

/// A runtime failure, as `hrc.HrcError`.
pub fn runtime_error(context: &str, e: impl std::fmt::Display) -> PyErr {
    HrcError::new_err(format!("{context}: {e}"))
}
/// Maps an error of the `hrc` facade: a scenario error onto `hrc.ScenarioError`, other bad input
/// onto `ValueError`, a runtime failure onto `hrc.HrcError`.
pub fn facade_error(py: Python<'_>, context: &str, e: hrc::Error) -> PyErr {
    match e {
        hrc::Error::Scenario(s) => from_scenario(py, s),
        hrc::Error::Section { message } => scenario_error(
            py,
            message,
            ErrorPlace {
                file: String::new(),
                ..Default::default()
            },
        ),
        e if e.is_input() => value_error(context, e),
        e => runtime_error(context, e),
    }
}
