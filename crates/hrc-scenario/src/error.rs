//! Errors and warnings of a scenario, located at the key as the user wrote it.

use thiserror::Error;

/// A scenario that cannot be read or is invalid.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The file cannot be read, or is not a regular file of at most [`crate::MAX_SCENARIO_BYTES`].
    #[error("{path}: cannot read the scenario: {message}")]
    Io {
        /// The path given.
        path: String,
        /// What is wrong (the operating system's message, or the limit).
        message: String,
    },
    /// The text is not valid TOML and no key can be named.
    #[error("{file}:{line}:{column}: {message}")]
    Syntax {
        /// File name.
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What is wrong.
        message: String,
    },
    /// A key's value is invalid, duplicated, unknown, or of the wrong type.
    #[error("{file}:{line}:{column}: {key}: {message}")]
    Invalid {
        /// File name.
        file: String,
        /// 1-based line of the key as written (of its section, or 1, when the key is absent).
        line: usize,
        /// 1-based column.
        column: usize,
        /// Key path, e.g. `impedance.M`.
        key: String,
        /// What is wrong and what was expected.
        message: String,
    },
}

impl ScenarioError {
    /// The key path the error is about, if any.
    pub fn key(&self) -> Option<&str> {
        match self {
            ScenarioError::Invalid { key, .. } => Some(key),
            _ => None,
        }
    }

    /// The location in the file, if the error has one.
    pub fn location(&self) -> Option<Location> {
        match self {
            ScenarioError::Syntax { line, column, .. }
            | ScenarioError::Invalid { line, column, .. } => Some(Location {
                line: *line,
                column: *column,
            }),
            ScenarioError::Io { .. } => None,
        }
    }
}

/// A position in the source text.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Location {
    /// 1-based line.
    pub line: usize,
    /// 1-based column (in characters).
    pub column: usize,
}

/// A valid but doubtful setting, located at its key.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioWarning {
    /// Key path, e.g. `impedance.M`.
    pub key: String,
    /// Where the key is written.
    pub location: Location,
    /// What it means physically.
    pub message: String,
}

impl std::fmt::Display for ScenarioWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}:{}: {}: {}",
            self.location.line, self.location.column, self.key, self.message
        )
    }
}

/// The line and column of byte `offset` of `src`.
pub(crate) fn location(src: &str, offset: usize) -> Location {
    let mut offset = offset.min(src.len());
    while !src.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &src[..offset];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    Location { line, column }
}

/// The accepted forms of a serde "expected …" phrase, in the scenario's words.
fn accepted(expected: &str) -> String {
    let e = expected.trim();
    if ["f64", "f32", "a float"].contains(&e) {
        "a number without quotes (e.g. 10, 0.5 or 1e-3)".into()
    } else if e.starts_with('u') || e.starts_with('i') && e[1..].chars().all(|c| c.is_ascii_digit())
    {
        "an integer without quotes (e.g. 20)".into()
    } else if e == "a boolean" {
        "true or false (without quotes)".into()
    } else if e == "a sequence" {
        "an array, e.g. [0.5, 1.0]".into()
    } else if e == "a string" {
        "a string in quotes".into()
    } else if e.starts_with("struct ") || e == "a map" {
        "a table (a [section] or { key = value, ... })".into()
    } else if let Some(v) = e.strip_prefix("one of ") {
        format!("one of {v}")
    } else {
        e.to_string()
    }
}

/// Rewrites a serde/TOML message for a user who reads the key: the accepted forms of a wrong type,
/// the name of a duplicated key.
pub(crate) fn user_message(message: &str, key: Option<&str>) -> String {
    let m = message.trim().replace('\n', " ");
    if let Some(rest) = m.strip_prefix("invalid type: ") {
        if let Some((found, expected)) = rest.split_once(", expected ") {
            return format!("expected {}, found {found}", accepted(expected));
        }
    }
    if m.starts_with("duplicate key") {
        return match key {
            Some(k) => format!("duplicate key: `{k}` is set twice; keep one"),
            None => m,
        };
    }
    if let Some(rest) = m.strip_prefix("unknown variant ") {
        if let Some((found, expected)) = rest.split_once(", expected ") {
            return format!("expected {}, found {found}", accepted(expected));
        }
    }
    m
}
