//! The range checks of the harness's configurations (a field, its value and the allowed range on error), and the
//! limits of the protocol's counts: each bounds a loop or an allocation of a run, checked when a configuration or
//! the command line is read (`docs/reliability.md` tabulates them).

use crate::error::BenchError;

/// Most training runs of one configuration (`protocol.runs`, `--runs`).
pub const MAX_RUNS: usize = 10_000;
/// Most iterations of one run (`protocol.iterations`, `--iterations`).
pub const MAX_ITERATIONS: u64 = 1_000_000_000;
/// Most windows of a run's reward curve (`protocol.iterations / protocol.reward_window`).
pub const MAX_REWARD_WINDOWS: u64 = 1_000_000;
/// Most evaluations of one run (`protocol.iterations / protocol.checkpoint_every`, plus the last).
pub const MAX_EVALUATIONS: u64 = 10_000;
/// Largest factor of `protocol.acceptable_factor`.
pub const MAX_ACCEPTABLE_FACTOR: f64 = 1e6;
/// A number as printed in messages: plain when short, in exponent form when very large or very small (`1e308`, not 309 digits).
pub fn num(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && a.is_finite() && !(1e-4..1e6).contains(&a) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// `value` if it is a number spelled in more than 24 characters, reprinted with [`num`]; else unchanged.
pub fn compact(value: &str) -> String {
    match value.parse::<f64>() {
        Ok(v) if value.len() > 24 => num(v),
        _ => value.to_string(),
    }
}

/// Checks `lo <= v <= hi` for a finite `v`; `unit` follows the range in the message.
///
/// # Errors
/// [`BenchError::Config`] naming `field`, the value and the range.
pub fn in_range(field: &str, v: f64, lo: f64, hi: f64, unit: &str) -> Result<(), BenchError> {
    if v.is_finite() && (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err(BenchError::config(
            field,
            num(v),
            format!("a number in [{}, {}]{unit}", num(lo), num(hi)),
        ))
    }
}

/// Checks `0 < v <= hi` for a finite `v`.
///
/// # Errors
/// [`BenchError::Config`] naming `field`, the value and the range.
pub fn positive_at_most(field: &str, v: f64, hi: f64, unit: &str) -> Result<(), BenchError> {
    if v.is_finite() && v > 0.0 && v <= hi {
        Ok(())
    } else {
        Err(BenchError::config(
            field,
            num(v),
            format!("a number in (0, {}]{unit}", num(hi)),
        ))
    }
}

/// Checks `lo <= v <= hi` for an integer.
///
/// # Errors
/// [`BenchError::Config`] naming `field`, the value and the range.
pub fn count_in(field: &str, v: u64, lo: u64, hi: u64) -> Result<(), BenchError> {
    if (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err(BenchError::config(
            field,
            v,
            format!("an integer in {lo}..={hi}"),
        ))
    }
}
