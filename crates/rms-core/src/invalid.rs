//! Inputs the core refuses: what each check finds wrong, as a value a caller can match
//! and a message a person can act on (it names the field, its value, unit and range).

use crate::range::OutOfRange;

/// JSON text that is not the type asked for: where, and serde's reason.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{message}", path.as_ref().map(|p| format!("`{p}`: ")).unwrap_or_default())]
pub struct JsonError {
    /// The path of the field where parsing failed (`servo.n`), if inside the document.
    pub path: Option<String>,
    /// serde's reason, with the line and column.
    pub message: String,
}

/// A value that breaks a rule of what it belongs to: a scenario, a setting, an operator
/// command, a fault or a fault's trigger.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Invalid {
    /// A number outside its range.
    #[error("{what} {error}")]
    Range {
        /// What it belongs to: `scenario`, `setting`, `operator command`, `fault`, `trigger`.
        what: &'static str,
        /// The field, its value and the range.
        error: OutOfRange,
    },
    /// A joint or axis index that is not 0, 1 or 2.
    #[error("{what} `{field}` = {value}: must be 0, 1 or 2")]
    Joint {
        /// What it belongs to: `fault` or `trigger`.
        what: &'static str,
        /// The field, e.g. `joint` or `axis`.
        field: &'static str,
        /// The index given.
        value: usize,
    },
    /// A scheduled fault with both a time and a condition.
    #[error("give `at` or `when`, not both")]
    AtAndWhen,
    /// Text that is not JSON of the type.
    #[error("invalid {what}: {error}")]
    Json {
        /// The type: `scenario`.
        what: &'static str,
        /// Where and why.
        error: JsonError,
    },
}

impl Invalid {
    /// A range error of a field of `what`, e.g. `.map_err(Invalid::range("scenario"))`.
    pub fn range(what: &'static str) -> impl Fn(OutOfRange) -> Invalid {
        move |error| Invalid::Range { what, error }
    }
}
