//! The one error type of scene loading: where (origin, field) and what went wrong, on one line.

use thiserror::Error;

/// A scene that could not be loaded: unreadable, malformed, mistyped or physically invalid.
///
/// Displays on one line as `{origin}: {field}: {message}`, or `{origin}: {message}` when the
/// error has no field (a missing file, a TOML syntax error), so it can be printed as it is.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("{origin}: {}{message}", field_prefix(.field))]
pub struct SceneError {
    /// The file path, `built-in scene NAME`, or the case name that was asked for.
    pub origin: String,
    /// Dotted path of the offending setting (`resolution.dx`, `fluid.blocks[1]`), or empty.
    pub field: String,
    /// What is wrong and what is allowed.
    pub message: String,
}

impl SceneError {
    /// An error; newlines in any part are folded so that the Display stays on one line.
    pub fn new(origin: impl Into<String>, field: impl Into<String>, message: impl Into<String>) -> Self {
        SceneError {
            origin: one_line(&origin.into()),
            field: one_line(&field.into()),
            message: one_line(&message.into()),
        }
    }
}

fn field_prefix(field: &str) -> String {
    if field.is_empty() { String::new() } else { format!("{field}: ") }
}

/// Joins the non-empty lines of `s` with "; ".
fn one_line(s: &str) -> String {
    if !s.contains(['\n', '\r']) {
        return s.to_string();
    }
    s.lines().map(str::trim).filter(|l| !l.is_empty()).collect::<Vec<_>>().join("; ")
}
