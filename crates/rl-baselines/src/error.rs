//! The error types of this crate: configuration errors, found once when a learner is built, and step errors,
//! found on a call with bad arguments or when a value stops being finite.

/// A configuration value that a learner or tile coder does not accept.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// A number outside its allowed range (or not finite).
    #[error("{field} = {value} is outside its allowed range {range}")]
    OutOfRange {
        /// The dotted name of the field, e.g. `rate.constant` or `tiling.dimensions[1].high`.
        field: String,
        /// The value given.
        value: f64,
        /// The allowed range, written as an interval.
        range: &'static str,
    },
    /// A count outside its allowed range.
    #[error("{field} = {value} is outside its allowed range {range}")]
    CountOutOfRange {
        /// The dotted name of the field.
        field: String,
        /// The value given.
        value: u64,
        /// The allowed range, written as an interval.
        range: &'static str,
    },
    /// A range whose lower end is not below its upper end.
    #[error("{field}: low = {low} must be below high = {high}")]
    EmptyRange {
        /// The dotted name of the dimension.
        field: String,
        /// The lower end given.
        low: f64,
        /// The upper end given.
        high: f64,
    },
    /// A saved learner state that does not fit its own configuration (a table of the wrong length, a non-finite
    /// value, a trace of a weight out of range).
    #[error("the saved state's {field}: {reason}")]
    State {
        /// The field of the saved state.
        field: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// A table that would not fit in memory addressable here.
    #[error("{field}: {what} has more than {max} entries")]
    TooLarge {
        /// The dotted name of the field that makes it too large.
        field: String,
        /// What would be too large.
        what: &'static str,
        /// The largest number of entries allowed.
        max: u64,
    },
}

/// A learner call that cannot be carried out.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StepError {
    /// A state index at or above the number of states.
    #[error("state {state} is out of range: the space has {states} states")]
    StateOutOfRange {
        /// The state given.
        state: usize,
        /// The number of states.
        states: usize,
    },
    /// One feature of a situation at or above its size.
    #[error("feature {index} = {value} is out of range: that feature has {size} values")]
    FeatureOutOfRange {
        /// Which feature.
        index: usize,
        /// The value given.
        value: usize,
        /// The size of that feature.
        size: usize,
    },
    /// An action index at or above the number of actions.
    #[error("action {action} is out of range: there are {actions} actions")]
    ActionOutOfRange {
        /// The action given.
        action: usize,
        /// The number of actions.
        actions: usize,
    },
    /// An input vector (or feature vector) of the wrong length.
    #[error("{what} has {got} components, expected {expected}")]
    WrongLength {
        /// What was given: `input` or `features`.
        what: &'static str,
        /// The length given.
        got: usize,
        /// The length expected.
        expected: usize,
    },
    /// A reward or input component that is NaN or infinite.
    #[error("{what} must be finite, got {value}")]
    NonFinite {
        /// What was given, e.g. `reward` or `input[2]`.
        what: String,
        /// The value given.
        value: f64,
    },
    /// An update would have made a value non-finite: the learner diverged. Nothing was written.
    #[error(
        "the update diverged: the {what} would become {value}; the learner is unchanged by this step"
    )]
    Diverged {
        /// What would have become non-finite.
        what: &'static str,
        /// The value it would have taken.
        value: f64,
    },
}

/// `Ok` when `value` lies in `[low, high]` (finite), else [`ConfigError::OutOfRange`].
pub(crate) fn in_closed(
    field: &str,
    value: f64,
    low: f64,
    high: f64,
    range: &'static str,
) -> Result<(), ConfigError> {
    if value.is_finite() && (low..=high).contains(&value) {
        Ok(())
    } else {
        Err(ConfigError::OutOfRange {
            field: field.to_owned(),
            value,
            range,
        })
    }
}

/// `Ok` when `low < value <= high`, else [`ConfigError::OutOfRange`].
pub(crate) fn in_half_open(
    field: &str,
    value: f64,
    low: f64,
    high: f64,
    range: &'static str,
) -> Result<(), ConfigError> {
    if value.is_finite() && value > low && value <= high {
        Ok(())
    } else {
        Err(ConfigError::OutOfRange {
            field: field.to_owned(),
            value,
            range,
        })
    }
}

/// `Ok` when `low <= value <= high`, else [`ConfigError::CountOutOfRange`].
pub(crate) fn count_in(
    field: &str,
    value: usize,
    low: usize,
    high: usize,
    range: &'static str,
) -> Result<(), ConfigError> {
    if (low..=high).contains(&value) {
        Ok(())
    } else {
        Err(ConfigError::CountOutOfRange {
            field: field.to_owned(),
            value: value as u64,
            range,
        })
    }
}

/// `Ok` when `value` is finite, else [`StepError::NonFinite`] naming `what`.
pub(crate) fn finite(what: impl FnOnce() -> String, value: f64) -> Result<f64, StepError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(StepError::NonFinite {
            what: what(),
            value,
        })
    }
}

/// `Ok` when `action < actions`, else [`StepError::ActionOutOfRange`].
pub(crate) fn check_action(action: usize, actions: usize) -> Result<(), StepError> {
    if action < actions {
        Ok(())
    } else {
        Err(StepError::ActionOutOfRange { action, actions })
    }
}

/// The number of entries of a table of `rows × actions`, refused as [`ConfigError::TooLarge`] (naming `field` and
/// `what`) above `max`.
pub(crate) fn table_len(
    rows: usize,
    actions: usize,
    max: usize,
    field: &str,
    what: &'static str,
) -> Result<usize, ConfigError> {
    rows.checked_mul(actions)
        .filter(|&n| n <= max)
        .ok_or(ConfigError::TooLarge {
            field: field.to_owned(),
            what,
            max: max as u64,
        })
}
