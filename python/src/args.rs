//! Integer arguments from Python, bounded before they reach Rust: a value of the wrong type or out of its range is
//! refused with the argument's name and range, never converted with a wrap, a rounding or a panic.

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyFloat};

use crate::errors::ConfigError;

/// The longest episode, reference or stream from Python, in control periods: the harness's bound on an
/// evaluation's length (`MAX_EVAL_STEPS`, about 14 hours of the arm at 50 ms).
pub const MAX_STEPS: u64 = 1_000_000;

/// The most training iterations of one call: the harness's bound on a run's iterations (`MAX_ITERATIONS`).
pub const MAX_ITERATIONS: u64 = 1_000_000_000;

/// The integer `value` of the argument `name`, in `lo..=hi`.
///
/// # Errors
/// `TypeError` if `value` is not an integer (a `bool` or a `float` included: `3.7` is not rounded), `ConfigError`
/// naming the argument, its value and its range if it is outside `lo..=hi`.
pub fn int_in(value: &Bound<'_, PyAny>, name: &str, lo: u64, hi: u64) -> PyResult<u64> {
    if value.is_instance_of::<PyBool>() || value.is_instance_of::<PyFloat>() {
        return Err(PyTypeError::new_err(format!(
            "{name} = {} is invalid: must be an int in {lo}..={hi}",
            repr(value)
        )));
    }
    let index = value.call_method0("__index__").map_err(|_| {
        PyTypeError::new_err(format!(
            "{name} = {} is invalid: must be an int in {lo}..={hi}",
            repr(value)
        ))
    })?;
    match index.extract::<i128>() {
        Ok(v) if v >= i128::from(lo) && v <= i128::from(hi) => Ok(v as u64),
        _ => Err(ConfigError::new_err(format!(
            "{name} = {} is out of range: must be an int in {lo}..={hi}",
            repr(&index)
        ))),
    }
}

/// A seed: any integer of 64 bits without sign.
///
/// # Errors
/// As [`int_in`].
pub fn seed(value: &Bound<'_, PyAny>, name: &str) -> PyResult<u64> {
    int_in(value, name, 0, u64::MAX)
}

/// An optional count of control periods in `1..=MAX_STEPS`.
///
/// # Errors
/// As [`int_in`].
pub fn steps(value: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<Option<usize>> {
    value
        .filter(|v| !v.is_none())
        .map(|v| int_in(v, name, 1, MAX_STEPS).map(|s| s as usize))
        .transpose()
}

/// The `repr` of a value, shortened to 60 characters.
fn repr(value: &Bound<'_, PyAny>) -> String {
    let text = value
        .repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "?".into());
    if text.chars().count() > 60 {
        format!("{}…", text.chars().take(59).collect::<String>())
    } else {
        text
    }
}
