//! The error type of this crate.

use crate::scores::Cell;

/// What was wrong with the input of a statistics call.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum EvalStatsError {
    /// An input with nothing in it.
    #[error("{what} is empty: at least one {item} is needed")]
    Empty {
        /// Which input.
        what: &'static str,
        /// What it must contain at least one of.
        item: &'static str,
    },
    /// Rows of unequal length: every run must score every reference, every seed must have as many runs.
    #[error("ragged {what}: {item} {index} has {found} entries, {item} 0 has {expected}")]
    Ragged {
        /// Which input.
        what: &'static str,
        /// The kind of row.
        item: &'static str,
        /// The first row whose length differs.
        index: usize,
        /// Its length.
        found: usize,
        /// The length of row 0.
        expected: usize,
    },
    /// A score that is NaN or infinite.
    #[error("the score at {cell} is {value}: scores must be finite")]
    NonFinite {
        /// Where the score is.
        cell: Cell,
        /// The value given.
        value: f64,
    },
    /// A baseline score that cannot divide: not finite or not positive.
    #[error("baseline[{reference}] is {value}: a baseline score must be finite and > 0")]
    Baseline {
        /// The reference of the baseline score.
        reference: usize,
        /// The value given.
        value: f64,
    },
    /// Two inputs that must have the same shape do not.
    #[error("{what}: expected {expected}, found {found}")]
    Shape {
        /// Which input, and which of its dimensions.
        what: String,
        /// The expected size.
        expected: usize,
        /// The size given.
        found: usize,
    },
    /// A parameter outside its allowed range.
    #[error("{name} is {value}, allowed: {allowed}")]
    Parameter {
        /// Which parameter.
        name: String,
        /// The value given.
        value: f64,
        /// The allowed range.
        allowed: &'static str,
    },
}

pub(crate) fn finite_parameter(name: impl Into<String>, value: f64) -> Result<f64, EvalStatsError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(EvalStatsError::Parameter {
            name: name.into(),
            value,
            allowed: "a finite number",
        })
    }
}
